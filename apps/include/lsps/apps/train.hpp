// `lsps train`: one learning run. The main thread prepares the run folder and the rig, then runs
// two threads — the RT thread (rt_thread.hpp) and the learner thread (this file: drains finished
// rollouts lock-free, logs them, updates, publishes the next EpisodeParams) — and writes the
// learning curve and the summary at the end. `--resume DIR` replays DIR's rollout log through a
// fresh learning session (same settings, same seed), which rebuilds the interrupted state exactly,
// and continues from there.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "lsps/apps/rig.hpp"
#include "lsps/apps/run_summary.hpp"
#include "lsps/apps/settings.hpp"

namespace lsps::apps {

// An error the command reports with a message and a non-zero exit code.
struct CommandError : std::runtime_error {
  CommandError(int code, const std::string& what) : std::runtime_error(what), exit_code(code) {}
  int exit_code;
};
inline constexpr int kExitUsage = 2;    // bad command line, settings, config or policy file
inline constexpr int kExitBackend = 3;  // the bus is silent or the backend cannot start
inline constexpr int kExitRun = 4;      // the run failed (I/O, a log of other settings, the task)

// Run-folder file names.
inline constexpr const char* kSettingsFile = "settings.toml";
inline constexpr const char* kRolloutLogFile = "rollouts.lsrl";
inline constexpr const char* kPolicyDir = "policies";
inline constexpr const char* kLatestPolicyFile = "policy.lsps";
inline constexpr const char* kEventsFile = "events.log";

std::filesystem::path policy_path(const std::filesystem::path& dir, std::uint64_t version);

struct TrainOptions {
  Settings settings;                 // a new run (ignored with resume_dir)
  std::filesystem::path resume_dir;  // continue this run
  int extend_iterations = 0;         // > 0: with resume, run this many iterations in total
  bool quiet = false;                // no progress line
  RigFactory rig_factory;            // empty: make_rig
};

// Throws CommandError.
RunSummary train(const TrainOptions& options);

// Checks at start that the bus answers: one read with the settings' timeout. Throws CommandError
// (kExitBackend) naming the backend when no joint answered.
void require_live_bus(hal::JointBus& bus, const Settings& s, hal::JointState& state);

}  // namespace lsps::apps
