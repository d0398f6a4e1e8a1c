// The RT thread of a run: rt::PeriodicLoop (SteadyClock at the control rate, or VirtualClock in
// lockstep with a simulated plant) calling rt::Executor::tick against a hal::JointBus. Per tick:
// read the bus (deadline: a fraction of the period, or the lockstep timeout), let the task observe
// the state, tick the executor, write the command. It never waits for the learner: the executor
// holds the posture and counts "learner late". The allocation probe is armed for the whole loop.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "lsps/apps/rig.hpp"
#include "lsps/apps/run_summary.hpp"
#include "lsps/rt/executor.hpp"
#include "lsps/rt/realtime.hpp"
#include "lsps/rt/spsc_queue.hpp"

namespace lsps::apps {

using Executor = rt::Executor<Cap>;

struct EpisodeMetrics {
  std::uint64_t episode_id = 0;
  int count = 0;
  double values[kMaxMetrics]{};
};
using MetricsChannel = rt::SpscQueue<EpisodeMetrics, 64>;

struct RtThreadConfig {
  bool steady_clock = false;
  std::int64_t period_ns = 10'000'000;
  double read_budget_fraction = 0.5;
  std::int64_t lockstep_timeout_ns = 500'000'000;
  rt::RealtimeRequest realtime;  // steady clock only
  bool request_realtime = false;
};

// Runs until `stop` is set and the executor holds (no episode in flight), or `abort` is set.
// Fills `report`. Everything it touches per tick is preallocated by the caller.
void run_rt_thread(const RtThreadConfig& config, hal::JointBus& bus, RtTask& task, Executor& exec,
                   MetricsChannel& metrics, const std::atomic<bool>& stop, const std::atomic<bool>& abort,
                   RtReport& report) noexcept;

}  // namespace lsps::apps
