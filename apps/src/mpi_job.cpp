// `mpirun -n K lsps train …`: the lsps command as one rank of an MPI job (lsps::run::mpi). Rank 0
// learns and owns the run folder; ranks 1..K−1 build the same rig from the settings rank 0 sends
// and run its episodes. With K = 1 the command runs as in one process.
#include <cstdio>

#include "lsps/apps/commands.hpp"
#include "lsps/run/mpi/distributed_run.hpp"

namespace lsps::apps {

int run_cli_in_mpi_job(int argc, char** argv) {
  namespace mpi = run::mpi;
  mpi::Job job(&argc, &argv);
  if (job.size() < 2) return run_cli(argc, argv);
  DistributedTrain d;
  d.worker = job.rank() != 0;
  d.share_settings = [&job](std::string& text, bool ok) { return mpi::share_text(job, text, ok); };
  d.train = [&job](run::Rig& rig, std::unique_ptr<learner::Learner> l, const run::RunOptions& o,
                   double worker_silence_s) {
    mpi::TransferCounters tc;
    mpi::DistributedOptions dist;
    dist.worker_silence_s = worker_silence_s;
    RunSummary sum = mpi::train_rank0(job, rig, std::move(l), o, dist, &tc);
    if (!o.quiet)
      std::fprintf(stderr, "lsps: %d worker ranks: %llu episodes out (%.1f kB), %llu results back (%.1f kB)\n",
                   tc.workers, static_cast<unsigned long long>(tc.episodes_sent), static_cast<double>(tc.bytes_to_workers) / 1e3,
                   static_cast<unsigned long long>(tc.results_received), static_cast<double>(tc.bytes_from_workers) / 1e3);
    return sum;
  };
  d.serve = [&job](run::Rig& rig, const run::RunOptions& o) { mpi::serve_episodes(job, rig, o); };
  const int code = run_cli(argc, argv, {}, &d);
  // A rank that failed while the others wait (a worker whose backend could not start has told rank
  // 0; rank 0 has told the workers) leaves normally; MPI_Finalize is skipped where a rank is gone.
  return code;
}

}  // namespace lsps::apps
