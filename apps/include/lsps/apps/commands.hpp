// The lsps subcommands besides train: one offline EM update from logged rollouts, and playing the
// mean policy of a policy file on a backend. And the command line itself.
#pragma once

#include <filesystem>
#include <string>

#include "lsps/apps/rig.hpp"
#include "lsps/run/play.hpp"
#include "lsps/run/summary.hpp"
#include "lsps/apps/settings.hpp"
#include "lsps/apps/train.hpp"

namespace lsps::apps {

struct UpdateOptions {
  Settings settings;                // must describe the run the rollouts came from
  std::filesystem::path rollouts;   // a rollout log
  std::filesystem::path policy;     // the policy to update
  std::filesystem::path out;        // the updated policy (written atomically)
  bool all_rollouts = false;        // false: only the samples drawn from this policy's version
};
struct UpdateReport {
  int rollouts_used = 0;
  int rollouts_skipped = 0;  // other versions, evaluations, rejected
  int damaged_regions = 0;   // stretches of the log that were damaged (each costs its record only)
  double mean_return = 0.0;
  std::uint64_t new_version = 0;
};
UpdateReport offline_update(const UpdateOptions& o);  // throws CommandError

struct PlayOptions {
  Settings settings;
  std::filesystem::path policy;
  int episodes = 1;
  std::string filmstrip;  // "": none
  RigFactory rig_factory; // empty: make_rig
  double timeout_s_per_episode = 60.0;  // no episode finished within this: the bus is dead, play stops
};
using run::PlayReport;
PlayReport play(const PlayOptions& o);  // throws CommandError

// The lsps command line (main() calls this; tests call it with their own rig factory).
// `distributed`: this process is one rank of an MPI job (apps/src/mpi_job.cpp), null: one process.
int run_cli(int argc, const char* const* argv, const RigFactory& rig_factory = {},
            const DistributedTrain* distributed = nullptr);

// main() under mpirun (with OpenMPI built in): `lsps train` spread over the job's ranks.
int run_cli_in_mpi_job(int argc, char** argv);

}  // namespace lsps::apps
