// Clocks for the periodic loop. Both give nanoseconds on one monotonic time line.
//   SteadyClock  — CLOCK_MONOTONIC, absolute-deadline sleeps with clock_nanosleep(TIMER_ABSTIME)
//                  (no drift: each deadline is start + k·period, not "now + period").
//   VirtualClock — simulated time: sleep_until() jumps to the deadline at once, so the same loop
//                  runs faster than real time and in lockstep with a simulator. advance() lets a
//                  test (or a plant) spend virtual time inside a tick, e.g. to provoke overruns.
#pragma once

#include <cstdint>
#include <ctime>

#include <cerrno>

namespace lsps::rt {

class SteadyClock {
 public:
  static std::int64_t now_ns() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  static void sleep_until_ns(std::int64_t deadline_ns) noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
    // Restart after signals: the deadline is absolute, so a restart cannot drift.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
};

class VirtualClock {
 public:
  explicit VirtualClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}
  std::int64_t now_ns() const noexcept { return now_; }
  void sleep_until_ns(std::int64_t deadline_ns) noexcept {
    if (deadline_ns > now_) now_ = deadline_ns;
  }
  void advance_ns(std::int64_t dt_ns) noexcept { now_ += dt_ns; }

 private:
  std::int64_t now_;
};

}  // namespace lsps::rt
