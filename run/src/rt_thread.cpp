#include "rt_thread.hpp"

#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "lsps/alloc_probe.hpp"
#include "lsps/run/error.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/rt/clock.hpp"
#include "lsps/rt/periodic_loop.hpp"

namespace lsps::run {
namespace {

template <class Clock>
RtExit loop_with(Clock& clock, const LoopOptions& cfg, std::int64_t period_ns, hal::JointBus& bus,
                 hal::ControlStep& step, const std::atomic<bool>& stop, const std::atomic<bool>& abort,
                 std::int64_t fault_ticks_limit, rt::LoopStats& stats_out) noexcept {
  RtExit exit = RtExit::kStopped;
  std::int64_t faulted_ticks = 0;
  rt::PeriodicLoop<Clock> loop(clock, period_ns);
  const auto budget_ns = static_cast<std::int64_t>(cfg.read_budget_fraction * static_cast<double>(period_ns));
  const auto lockstep_timeout_ns = static_cast<std::int64_t>(cfg.bus_timeout_s * 1e9);
  loop.run(
      [&](const rt::TickInfo& info) noexcept {
        if (abort.load(std::memory_order_relaxed)) {
          exit = RtExit::kAborted;
          return false;
        }
        const std::int64_t deadline = cfg.steady_clock ? info.deadline_ns + budget_ns
                                                       : hal::monotonic_ns() + lockstep_timeout_ns;
        step.cycle(bus, deadline);
        const rt::Phase phase = step.executor().phase();
        faulted_ticks = phase == rt::Phase::kFault ? faulted_ticks + 1 : 0;
        if (fault_ticks_limit > 0 && faulted_ticks >= fault_ticks_limit) {
          exit = RtExit::kFaultedTooLong;  // the run re-activates the drives (not RT) and comes back
          return false;
        }
        // No episode in flight: a stop may end the loop here (holding, or faulted drives).
        if (phase == rt::Phase::kHolding || phase == rt::Phase::kFault) {
          if (stop.load(std::memory_order_acquire)) return false;
          if (!cfg.steady_clock && phase == rt::Phase::kHolding) {
            // Virtual time runs as fast as the plant: give the learner the CPU while we hold.
            timespec pause{0, 20'000};
            ::nanosleep(&pause, nullptr);
          }
        }
        return true;
      },
      0, nullptr);
  stats_out = loop.stats();
  return exit;
}

}  // namespace

void start_executor(hal::RunExecutor& exec, const rt::ExecutorModel<hal::RunCapacity>& model,
                    hal::RunExecutor::ParamsChannel& params, hal::RunExecutor::RolloutChannel& rollouts,
                    const hal::JointState& now) {
  const int d = model.size.joints;
  if (now.joints != d)
    throw RunError(ErrorKind::kBackend, "the bus reports " + std::to_string(now.joints) + " joints, the task has " +
                                            std::to_string(d));
  hal::JointVector q0(d);
  for (int j = 0; j < d; ++j) q0(j) = now.position_rad[static_cast<std::size_t>(j)];
  if (const rt::Status st = exec.init(model, params, rollouts, q0); !rt::ok(st))
    throw RunError(ErrorKind::kBackend, std::string("cannot start the executor: ") + rt::to_string(st) +
                                            " (is the robot's posture inside the joint limits?)");
}

void fill_counters(const hal::ControlStep& step, RtReport& report) noexcept {
  const rt::ExecutorCounters& c = step.executor().counters();
  report.learner_late_ticks = c.learner_late_ticks;
  report.rollout_backpressure_ticks = c.rollout_backpressure_ticks;
  report.params_rejected = c.params_rejected;
  report.episodes_started = c.episodes_started;
  report.episodes_completed = c.episodes_completed;
  report.episodes_aborted = c.episodes_aborted;
  report.fault_ticks = c.fault_ticks;
  report.position_clamps = c.position_clamps;
  report.velocity_clamps = c.velocity_clamps;
  report.nonfinite_actions = c.nonfinite_actions;
  report.nonfinite_rewards = c.nonfinite_rewards;
  const hal::ControlStepCounters& b = step.counters();
  report.bus_timeouts = b.bus_timeouts;
  report.bus_errors = b.bus_errors;
  report.bus_partial = b.bus_partial;
  if (report.ticks == 0) report.ticks = b.ticks;
}

RtExit run_rt_thread(const LoopOptions& cfg, hal::JointBus& bus, hal::ControlStep& step,
                     const std::atomic<bool>& stop, const std::atomic<bool>& abort, RtReport& report,
                     std::int64_t fault_ticks_limit) noexcept {
  report.clock = cfg.steady_clock ? "steady" : "virtual";
  report.control_rate_hz = cfg.control_rate_hz;
  if (cfg.steady_clock && cfg.request_realtime) {
    const rt::RealtimeReport granted = rt::make_current_thread_realtime(cfg.realtime);
    char text[512];
    granted.describe(text, sizeof text);
    report.realtime = text;
    if (!granted.all_granted()) std::fprintf(stderr, "lsps: warning: %s\n", text);
  } else {
    report.realtime = cfg.steady_clock ? "SCHED_FIFO not requested" : "virtual clock (lockstep), not real-time";
  }
  // Lockstep: the bus read waits for the plant in µs; the default 50 µs timer slack would stretch
  // every one of those waits.
  if (!cfg.steady_clock) ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg.control_rate_hz));
  // The histograms (2 × 80 kB) live on the heap, allocated before the probe is armed.
  auto stats_holder = std::make_unique<rt::LoopStats>();
  rt::LoopStats& stats = *stats_holder;
  lsps::alloc_probe::arm_this_thread();  // counts from 0 for this loop run
  RtExit exit = RtExit::kStopped;
  if (cfg.steady_clock) {
    rt::SteadyClock clock;
    exit = loop_with(clock, cfg, period_ns, bus, step, stop, abort, fault_ticks_limit, stats);
  } else {
    rt::VirtualClock clock(hal::monotonic_ns());
    exit = loop_with(clock, cfg, period_ns, bus, step, stop, abort, fault_ticks_limit, stats);
  }
  lsps::alloc_probe::disarm_this_thread();
  const bool first = report.loop_runs == 0;
  ++report.loop_runs;
  report.rt_heap_allocations += lsps::alloc_probe::this_thread_count();
  report.ticks += stats.ticks;
  report.deadline_misses += stats.overruns;
  report.missed_periods += stats.missed_periods;
  if (stats.ticks > 0) {
    report.latency_min_ns = first ? stats.wake_latency.min_ns() : std::min(report.latency_min_ns, stats.wake_latency.min_ns());
    report.latency_max_ns = std::max(report.latency_max_ns, stats.wake_latency.max_ns());
    report.latency_mean_ns = stats.wake_latency.mean_ns();
    report.latency_p99_us = std::max(report.latency_p99_us, stats.wake_latency.percentile_us(0.99));
    report.latency_p999_us = std::max(report.latency_p999_us, stats.wake_latency.percentile_us(0.999));
  }
  const std::uint64_t ticks = report.ticks;
  fill_counters(step, report);
  report.ticks = ticks;
  return exit;
}

}  // namespace lsps::run
