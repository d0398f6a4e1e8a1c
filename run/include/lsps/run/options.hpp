// How a run is driven: the run folder, the schedule, the RT loop. Everything a task or a robot
// does not decide. apps/ fills this in from its settings; a control stack from its own.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "lsps/learner/learning_session.hpp"
#include "lsps/rt/realtime.hpp"

namespace lsps::run {

struct LoopOptions {
  bool steady_clock = false;         // CLOCK_MONOTONIC at the control rate; false: virtual (lockstep)
  double control_rate_hz = 100.0;
  double read_budget_fraction = 0.5; // steady clock: a read's deadline is this fraction of the period
  double bus_timeout_s = 0.5;        // the silent-bus check at start, and the lockstep read deadline
  bool request_realtime = false;     // SCHED_FIFO / affinity / mlockall (steady clock only)
  rt::RealtimeRequest realtime;
};

// What a training run does when the drives fault (a latched drive fault, a silent bus, a plant that
// failed): the executor aborts the episode in flight (counted; the schedule rejects it and runs it
// again) and holds the last commanded posture. A fault that lasts `reenable_after_s` makes the RT
// loop hand the bus back; the run re-activates the drives (hal::JointBus::activate: clear latched
// faults, enable) and, when they answer, starts the RT loop again. After `max_reenables_in_a_row`
// re-activations without a completed episode in between, or faults adding up to `max_fault_s`
// without one, the run stops with RunError (kRun, exit code 4 in the lsps command); the run folder
// stays resumable.
struct FaultPolicy {
  double reenable_after_s = 0.2;
  int max_reenables_in_a_row = 5;
  double max_fault_s = 30.0;
};

struct RunOptions {
  std::filesystem::path folder;      // the run folder (created; must not hold another run)
  bool resume = false;               // continue the run in `folder` (replays its rollout log)
  int iterations = 100;              // policy updates in total
  bool evaluate = true;              // run the noise-free mean policy after every update (the curve)
  // When a round's samples are proposed: alongside its evaluation, or once it is in (then a round
  // whose policy the guard rejects samples around the best evaluated policy); LearningSession.
  learner::SampleOrder sample_order = learner::SampleOrder::kWithEvaluation;
  std::uint64_t seed = 1;            // the sampling stream of the schedule
  // Written as settings.toml of a new run (the caller's own settings, whatever they are; lsps
  // reads it back on --resume). Empty: none written.
  std::string settings_text;
  // Names for the policy files, the summary and the curve's title.
  std::string task_name = "task", algorithm_name = "learner", backend_name = "bus";
  // Where the bus is, for the silent-bus message (e.g. "on can0 (is the drive powered?)").
  std::string bus_hint;
  LoopOptions loop;
  FaultPolicy faults;
  // Set from anywhere (a signal handler: a lock-free atomic store is async-signal-safe) to stop
  // the run: the RT loop ends at the next episode boundary (or at once while faulted), the drives
  // are deactivated, and train() throws RunError (kRun) naming the stop. The folder stays resumable.
  const std::atomic<bool>* stop_request = nullptr;
  bool quiet = false;                // no progress line on stderr
  bool plot = true;                  // curve.png with gnuplot (the CSV is always written)
  // Called on the learner thread after every evaluated policy (for a host's own progress display).
  std::function<void(const learner::IterationPoint&)> on_iteration;
};

}  // namespace lsps::run
