// The per-tick glue of a learning run: bus.read → task.observe → rt::Executor::tick → task's command
// → bus.write. The same code runs in our RT thread (lsps::run) and in a foreign real-time callback
// (a ros2_control update(), a libfranka control callback) that already holds the state and sends
// the command itself: step() is the tick without the bus I/O, cycle() the tick with it.
//
// RT rules: noexcept, no allocation, no lock; the only wait is the bus read up to its deadline.
#pragma once

#include <cstdint>

#include "lsps/hal/control_task.hpp"
#include "lsps/hal/joint_bus.hpp"
#include "lsps/rt/executor.hpp"

namespace lsps::hal {

using RunExecutor = rt::Executor<RunCapacity>;

// How the bus answered, tick by tick (each failure path counted).
struct ControlStepCounters {
  std::uint64_t ticks = 0;
  std::uint64_t bus_partial = 0;   // some joints stale or faulted
  std::uint64_t bus_timeouts = 0;  // no joint answered by the deadline
  std::uint64_t bus_errors = 0;    // transport error or closed bus
  std::uint64_t write_errors = 0;  // the command could not be sent
  std::uint64_t metrics_dropped = 0;  // the learner did not drain the metrics channel
};

class ControlStep {
 public:
  // All three must outlive the step; the executor is initialised by the caller.
  ControlStep(ControlTask& task, RunExecutor& executor, MetricsChannel& metrics) noexcept
      : task_(task), exec_(executor), metrics_(metrics) {}

  // One tick without the bus I/O: `state` as read this period (with `read_status`), the command to
  // send in `cmd`. Returns the executor's status (kEpisodeStarted: the task was told so).
  rt::TickStatus step(const JointState& state, BusStatus read_status, JointCommand& cmd) noexcept;

  // One tick with the bus: read (waiting at most until read_deadline_ns, CLOCK_MONOTONIC), step,
  // write.
  rt::TickStatus cycle(JointBus& bus, std::int64_t read_deadline_ns) noexcept;

  const ControlStepCounters& counters() const noexcept { return counters_; }
  const RunExecutor& executor() const noexcept { return exec_; }

 private:
  struct Reward {
    ControlTask* task;
    double step_reward(int t, const JointVector& q_cmd, const JointVector& q_meas) noexcept {
      return task->step_reward(t, q_cmd, q_meas);
    }
    double terminal_reward(const JointVector& q_meas) noexcept { return task->terminal_reward(q_meas); }
  };

  ControlTask& task_;
  RunExecutor& exec_;
  MetricsChannel& metrics_;
  JointState state_{};
  JointCommand cmd_{};
  JointVector q_meas_ = JointVector::Zero(0);
  JointVector q_cmd_ = JointVector::Zero(0);
  ControlStepCounters counters_{};
};

}  // namespace lsps::hal
