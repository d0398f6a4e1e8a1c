// The periodic loop: wakes at start + k·period (absolute deadlines), measures the wake-up latency,
// and calls the user's control callback once per period — the way libfranka hands a control
// callback to its loop. The callback is a template parameter (no std::function, no heap).
//
// Overrun policy: when a callback ends after the next deadline, the tick is counted as an overrun,
// the deadlines that already passed are skipped (counted as missed periods) and the loop resumes
// on the next future deadline of the original grid, so the phase of the grid never drifts and the
// loop never runs a burst of late ticks back to back.
#pragma once

#include <atomic>
#include <cstdint>

#include "lsps/rt/latency_stats.hpp"

namespace lsps::rt {

struct TickInfo {
  std::uint64_t index = 0;       // ticks run so far (0-based)
  std::int64_t deadline_ns = 0;  // when this tick should have started
  std::int64_t wake_ns = 0;      // when it did
};

struct LoopStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;        // callbacks that ended after the next deadline
  std::uint64_t missed_periods = 0;  // deadlines skipped because of overruns
  LatencyStats wake_latency;         // wake_ns − deadline_ns
};

template <class Clock>
class PeriodicLoop {
 public:
  PeriodicLoop(Clock& clock, std::int64_t period_ns) noexcept : clock_(clock), period_ns_(period_ns) {}

  std::int64_t period_ns() const noexcept { return period_ns_; }
  const LoopStats& stats() const noexcept { return stats_; }
  void reset_stats() noexcept { stats_ = LoopStats{}; }

  // Runs until the callback returns false, `max_ticks` ticks ran (0 = no limit) or `stop` is set.
  // The callback: bool(const TickInfo&) noexcept.
  template <class Callback>
  void run(Callback&& callback, std::uint64_t max_ticks = 0,
           const std::atomic<bool>* stop = nullptr) noexcept {
    const std::int64_t start_ns = clock_.now_ns() + period_ns_;
    std::int64_t k = 0;
    for (;;) {
      if (stop != nullptr && stop->load(std::memory_order_relaxed)) return;
      if (max_ticks != 0 && stats_.ticks >= max_ticks) return;
      const std::int64_t deadline = start_ns + k * period_ns_;
      clock_.sleep_until_ns(deadline);
      TickInfo info;
      info.index = stats_.ticks;
      info.deadline_ns = deadline;
      info.wake_ns = clock_.now_ns();
      stats_.wake_latency.add(info.wake_ns - deadline);
      ++stats_.ticks;
      const bool keep_going = callback(static_cast<const TickInfo&>(info));
      const std::int64_t end_ns = clock_.now_ns();
      const std::int64_t next_deadline = deadline + period_ns_;
      if (end_ns > next_deadline) {
        ++stats_.overruns;
        // First grid deadline strictly after end_ns.
        const std::int64_t next_k = (end_ns - start_ns) / period_ns_ + 1;
        stats_.missed_periods += static_cast<std::uint64_t>(next_k - (k + 1));
        k = next_k;
      } else {
        ++k;
      }
      if (!keep_going) return;
    }
  }

 private:
  Clock& clock_;
  std::int64_t period_ns_;
  LoopStats stats_{};
};

}  // namespace lsps::rt
