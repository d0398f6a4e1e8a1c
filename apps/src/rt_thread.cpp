#include "lsps/apps/rt_thread.hpp"

#include <sys/prctl.h>
#include <time.h>

#include <cstdio>
#include <memory>

#include "lsps/alloc_probe.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/rt/clock.hpp"
#include "lsps/rt/periodic_loop.hpp"

namespace lsps::apps {
namespace {

struct TaskReward {
  RtTask* task;
  double step_reward(int t, const JointVector& q_cmd, const JointVector& q_meas) noexcept {
    return task->step_reward(t, q_cmd, q_meas);
  }
  double terminal_reward(const JointVector& q_meas) noexcept { return task->terminal_reward(q_meas); }
};

template <class Clock>
void loop_with(Clock& clock, const RtThreadConfig& cfg, hal::JointBus& bus, RtTask& task, Executor& exec,
               MetricsChannel& metrics, const std::atomic<bool>& stop, const std::atomic<bool>& abort,
               RtReport& report, rt::LoopStats& stats_out) noexcept {
  rt::PeriodicLoop<Clock> loop(clock, cfg.period_ns);
  const int joints = bus.joints();
  hal::JointState state{};
  hal::JointCommand cmd{};
  JointVector q_meas = JointVector::Zero(joints), q_cmd = JointVector::Zero(joints);
  TaskReward reward{&task};
  const auto budget_ns = static_cast<std::int64_t>(cfg.read_budget_fraction * static_cast<double>(cfg.period_ns));
  loop.run(
      [&](const rt::TickInfo& info) noexcept {
        if (abort.load(std::memory_order_relaxed)) return false;
        const std::int64_t deadline = cfg.steady_clock ? info.deadline_ns + budget_ns
                                                       : hal::monotonic_ns() + cfg.lockstep_timeout_ns;
        const hal::BusStatus bs = bus.read(state, deadline);
        switch (bs) {
          case hal::BusStatus::kOk: break;
          case hal::BusStatus::kPartial: ++report.bus_partial; break;
          case hal::BusStatus::kTimeout: ++report.bus_timeouts; break;
          default: ++report.bus_errors; break;
        }
        const bool joints_ok = !state.any_fault() && bs != hal::BusStatus::kError && bs != hal::BusStatus::kClosed;
        for (int j = 0; j < joints; ++j) q_meas(j) = state.position_rad[static_cast<std::size_t>(j)];
        task.observe(state);
        const rt::TickStatus ts = exec.tick(q_meas, joints_ok, reward, q_cmd);
        if (ts == rt::TickStatus::kRunning && exec.step() == 1) task.episode_started();
        if (ts == rt::TickStatus::kEpisodeDone) {
          if (EpisodeMetrics* m = metrics.try_claim()) {
            m->episode_id = exec.episode_id();
            m->count = task.episode_metrics(m->values, kMaxMetrics);
            metrics.publish();
          }
          task.episode_finished();
        }
        task.fill_command(q_cmd, cmd);
        bus.write(cmd);
        if (exec.phase() == rt::Phase::kHolding) {
          if (stop.load(std::memory_order_acquire)) return false;
          if (!cfg.steady_clock) {
            // Virtual time runs as fast as the plant: give the learner the CPU while we hold.
            timespec pause{0, 20'000};
            ::nanosleep(&pause, nullptr);
          }
        }
        return true;
      },
      0, nullptr);
  stats_out = loop.stats();
}

}  // namespace

void run_rt_thread(const RtThreadConfig& cfg, hal::JointBus& bus, RtTask& task, Executor& exec,
                   MetricsChannel& metrics, const std::atomic<bool>& stop, const std::atomic<bool>& abort,
                   RtReport& report) noexcept {
  if (cfg.steady_clock && cfg.request_realtime) {
    const rt::RealtimeReport granted = rt::make_current_thread_realtime(cfg.realtime);
    char text[512];
    granted.describe(text, sizeof text);
    report.realtime = text;
    if (!granted.all_granted()) std::fprintf(stderr, "lsps: warning: %s\n", text);
  } else {
    report.realtime = cfg.steady_clock ? "SCHED_FIFO not requested" : "virtual clock (lockstep), not real-time";
  }
  // Lockstep: the bus read polls the plant with µs sleeps; the default 50 µs timer slack would
  // stretch every one of them.
  if (!cfg.steady_clock) ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  // The histograms (2 × 80 kB) live on the heap, allocated before the probe is armed.
  auto stats_holder = std::make_unique<rt::LoopStats>();
  rt::LoopStats& stats = *stats_holder;
  lsps::alloc_probe::arm_this_thread();
  if (cfg.steady_clock) {
    rt::SteadyClock clock;
    loop_with(clock, cfg, bus, task, exec, metrics, stop, abort, report, stats);
  } else {
    rt::VirtualClock clock(hal::monotonic_ns());
    loop_with(clock, cfg, bus, task, exec, metrics, stop, abort, report, stats);
  }
  lsps::alloc_probe::disarm_this_thread();
  report.rt_heap_allocations = lsps::alloc_probe::this_thread_count();
  report.ticks = stats.ticks;
  report.deadline_misses = stats.overruns;
  report.missed_periods = stats.missed_periods;
  report.latency_min_ns = stats.wake_latency.min_ns();
  report.latency_max_ns = stats.wake_latency.max_ns();
  report.latency_mean_ns = stats.wake_latency.mean_ns();
  report.latency_p99_us = stats.wake_latency.percentile_us(0.99);
  report.latency_p999_us = stats.wake_latency.percentile_us(0.999);
  const rt::ExecutorCounters& c = exec.counters();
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
}

}  // namespace lsps::apps
