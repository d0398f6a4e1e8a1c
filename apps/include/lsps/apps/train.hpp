// `lsps train`: the command's settings → a rig (task × backend) and a learner → run::train (the
// library runs the RT thread, the learner thread and the run folder). `--resume DIR` reads DIR's
// settings.toml and lets run::Run replay the rollout log.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "lsps/apps/rig.hpp"
#include "lsps/apps/settings.hpp"
#include "lsps/learner/learner.hpp"
#include "lsps/run/error.hpp"
#include "lsps/run/rig.hpp"
#include "lsps/run/options.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::apps {

using run::RunSummary;

// An error the command reports with a message and a non-zero exit code.
struct CommandError : std::runtime_error {
  CommandError(int code, const std::string& what) : std::runtime_error(what), exit_code(code) {}
  int exit_code;
};
inline constexpr int kExitUsage = 2;    // bad command line, settings, config or policy file
inline constexpr int kExitBackend = 3;  // the bus is silent or the backend cannot start
inline constexpr int kExitRun = 4;      // the run failed (I/O, a log of other settings, the task)

// The exit code of a library error.
int exit_code_of(const run::RunError& e);

// One run over the ranks of an MPI job, without apps/ seeing MPI (apps/src/mpi_job.cpp fills it in
// from lsps::run::mpi). Rank 0 resolves the settings and shares them; every other rank builds its
// rig from them and serves episodes.
struct DistributedTrain {
  bool worker = false;  // this rank serves episodes; rank 0 learns
  // Rank 0: send the settings text (ok false: there is no run). Workers: receive it; false: no run.
  std::function<bool(std::string& settings_text, bool ok)> share_settings;
  std::function<RunSummary(run::Rig&, std::unique_ptr<learner::Learner>, const run::RunOptions&,
                           double worker_silence_s)>
      train;
  std::function<void(run::Rig&, const run::RunOptions&)> serve;
};

struct TrainOptions {
  Settings settings;                 // a new run (ignored with resume_dir)
  std::filesystem::path resume_dir;  // continue this run
  int extend_iterations = 0;         // > 0: with resume, run this many iterations in total
  bool quiet = false;                // no progress line
  RigFactory rig_factory;            // empty: make_rig
  const std::atomic<bool>* stop_request = nullptr;  // set by SIGINT / SIGTERM: stop at the next episode boundary
  // Called on the learner thread after every evaluated policy (a host's own progress display: the
  // Python module's callback). Empty: none.
  std::function<void(const learner::IterationPoint&)> on_iteration;
  const DistributedTrain* distributed = nullptr;  // under mpirun with K >= 2 ranks; null: one process
};

// Throws CommandError.
RunSummary train(const TrainOptions& options);

// The library's loop options from the command's settings.
run::LoopOptions loop_options(const Settings& s);

// Where the bus is, for the silent-bus message.
std::string backend_hint(const Settings& s);

}  // namespace lsps::apps
