// The RT thread of a run (internal to lsps::run): rt::PeriodicLoop on the steady clock at the
// control rate, or on the virtual clock in lockstep with a simulated plant, calling
// hal::ControlStep::cycle (bus.read → task → executor.tick → bus.write) once per period. It never
// waits for the learner: the executor holds the posture and counts "learner late". The allocation
// probe is armed for the whole loop.
#pragma once

#include <atomic>
#include <cstdint>

#include "lsps/hal/control_step.hpp"
#include "lsps/run/options.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::run {

enum class RtExit : std::uint8_t {
  kStopped,         // `stop` while no episode was in flight
  kAborted,         // `abort`
  kFaultedTooLong,  // the executor stayed faulted for `fault_ticks_limit` ticks: re-activate the bus
};

// Runs until `stop` is set while the executor holds or is faulted (no episode in flight), until
// `abort` is set, or until the executor has been faulted for `fault_ticks_limit` ticks in a row
// (<= 0: never). Adds to `report` (loop statistics, executor and bus counters, RT allocations), so
// a run that restarts its RT loop after a re-activation reports the sum.
RtExit run_rt_thread(const LoopOptions& loop, hal::JointBus& bus, hal::ControlStep& step,
                     const std::atomic<bool>& stop, const std::atomic<bool>& abort, RtReport& report,
                     std::int64_t fault_ticks_limit = 0) noexcept;

// Deactivates a bus once: at now(), or when it goes out of scope (an exception included).
class DeactivateOnExit {
 public:
  explicit DeactivateOnExit(hal::JointBus& bus) : bus_(bus) {}
  ~DeactivateOnExit() { now(); }
  DeactivateOnExit(const DeactivateOnExit&) = delete;
  DeactivateOnExit& operator=(const DeactivateOnExit&) = delete;
  void now() noexcept {
    if (!done_) bus_.deactivate();
    done_ = true;
  }

 private:
  hal::JointBus& bus_;
  bool done_ = false;
};

// Starts `exec` on `model` and its channels from the posture a bus read returned (`now`). Throws
// RunError (kBackend) when the joint count differs or the posture is outside the limits / not finite.
// Run::start and RolloutWorker::start both begin here.
void start_executor(hal::RunExecutor& exec, const rt::ExecutorModel<hal::RunCapacity>& model,
                    hal::RunExecutor::ParamsChannel& params, hal::RunExecutor::RolloutChannel& rollouts,
                    const hal::JointState& now);

// The executor's and the step's counters into `report` (also for a step-wise run).
void fill_counters(const hal::ControlStep& step, RtReport& report) noexcept;

}  // namespace lsps::run
