// The run summary: RT statistics (deadline misses, wake-up latency, learner-late ticks, heap
// allocations in the RT thread — must be 0), the learner's counters and the result, written as
// summary.json (machine-readable) and summary.txt (for people) into the run folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "lsps/learner/learning_session.hpp"

namespace lsps::run {

struct RtReport {
  std::string clock;
  double control_rate_hz = 0.0;
  std::string realtime;  // what make_current_thread_realtime was asked and granted (or "not requested")
  std::uint64_t ticks = 0;
  std::uint64_t deadline_misses = 0;  // ticks that overran into the next period
  std::uint64_t missed_periods = 0;   // periods skipped because of overruns
  std::int64_t latency_min_ns = 0, latency_max_ns = 0;
  double latency_mean_ns = 0.0, latency_p99_us = 0.0, latency_p999_us = 0.0;
  std::uint64_t learner_late_ticks = 0;
  std::uint64_t rollout_backpressure_ticks = 0;
  std::uint64_t params_rejected = 0;
  std::uint64_t episodes_started = 0, episodes_completed = 0, episodes_aborted = 0;
  std::uint64_t fault_ticks = 0, position_clamps = 0, velocity_clamps = 0;
  std::uint64_t nonfinite_actions = 0, nonfinite_rewards = 0;
  std::uint64_t bus_timeouts = 0, bus_errors = 0, bus_partial = 0;
  std::uint64_t rt_heap_allocations = 0;
  std::uint64_t loop_runs = 0;        // RT loop starts: 1 + re-activations after a fault
  std::uint64_t reactivations = 0;    // the drives re-activated after a lasting fault
  std::uint64_t reactivation_failures = 0;  // ... that did not bring them back
};

// A run whose episodes ran in other processes (lsps::run::mpi): how many, and what crossed the wire.
struct TransferReport {
  int workers = 0;  // 0: the episodes ran in this process
  std::uint64_t episodes_sent = 0, results_received = 0;
  std::uint64_t bytes_to_workers = 0, bytes_from_workers = 0;
};

// Time to skill: the first evaluation whose mean policy the task calls a success (the episode metric
// hal::kSuccessMetric >= 0.5; the nao-stand task reports one, see sim/nao/README.md). Run-wide: the
// wall time and the rollouts count every session of a resumed run.
struct FirstSuccess {
  bool reached = false;
  int iteration = 0;    // updates done when the successful policy was evaluated
  int rollouts = 0;     // usable sample rollouts spent until then
  double wall_s = 0.0;  // run wall time at that evaluation
};

// The first successful evaluation in `history` (not reached when the task has no `success` metric).
FirstSuccess find_first_success(const std::vector<learner::IterationPoint>& history);

struct RunSummary {
  std::string command;  // train, play
  std::string task, algorithm, backend;
  bool finished = false;
  int sessions = 1;             // 1 + resumes
  double wall_s = 0.0;          // this session
  double run_wall_s = 0.0;      // over all sessions
  RtReport rt;                  // this session
  learner::SessionCounters counters;
  std::vector<std::pair<std::string, std::uint64_t>> learner_counters;  // Learner::counters()
  std::uint64_t replayed_episodes = 0;
  std::uint64_t dropped_tail_bytes = 0;
  std::uint64_t damaged_regions = 0;   // stretches of the log the reader skipped (resume)
  std::uint64_t salvaged_records = 0;  // intact records after a damage, kept in rollouts.salvaged-*.lsrl
  double first_eval_return = 0.0, final_eval_return = 0.0, best_return = 0.0;
  std::vector<std::pair<std::string, double>> final_metrics;
  FirstSuccess first_success;
  int iterations_done = 0;
  std::vector<std::pair<std::string, std::uint64_t>> bus_counters;  // Rig::bus_counters (CAN, the plant bus)
  TransferReport transfer;  // summary.json's "workers" section when workers > 0
};

std::string summary_json(const RunSummary& s);
std::string summary_text(const RunSummary& s);
void write_summary(const std::filesystem::path& dir, const RunSummary& s);

}  // namespace lsps::run
