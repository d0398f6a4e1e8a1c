// The lsps command: `lsps train | update | play | settings` (see apps/README.md). Under mpirun
// (with OpenMPI built in), `lsps train` is spread over the job's ranks (apps/src/mpi_job.cpp).
#include "lsps/apps/commands.hpp"
#ifdef LSPS_APPS_HAVE_MPI
#include "lsps/run/mpi/distributed_run.hpp"
#endif

int main(int argc, char** argv) {
#ifdef LSPS_APPS_HAVE_MPI
  if (lsps::run::mpi::launched_by_mpirun()) return lsps::apps::run_cli_in_mpi_job(argc, argv);
#endif
  return lsps::apps::run_cli(argc, argv);
}
