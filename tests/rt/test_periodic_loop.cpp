#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "lsps/rt/clock.hpp"
#include "lsps/rt/periodic_loop.hpp"

using lsps::rt::PeriodicLoop;
using lsps::rt::SteadyClock;
using lsps::rt::TickInfo;
using lsps::rt::VirtualClock;

TEST(PeriodicLoop, VirtualClockTicksOnAnAbsoluteGrid) {
  VirtualClock clock(1'000);
  PeriodicLoop<VirtualClock> loop(clock, 1'000'000);
  std::vector<std::int64_t> deadlines;
  loop.run([&](const TickInfo& info) noexcept {
    deadlines.push_back(info.deadline_ns);
    EXPECT_EQ(info.wake_ns, info.deadline_ns);
    return true;
  }, 100);
  ASSERT_EQ(deadlines.size(), 100u);
  for (std::size_t i = 0; i < deadlines.size(); ++i)
    EXPECT_EQ(deadlines[i], 1'000 + 1'000'000 * static_cast<std::int64_t>(i + 1));
  EXPECT_EQ(loop.stats().overruns, 0u);
  EXPECT_EQ(loop.stats().wake_latency.max_ns(), 0);
}

TEST(PeriodicLoop, OverrunIsCountedAndMissedDeadlinesAreSkippedOnTheGrid) {
  VirtualClock clock(0);
  const std::int64_t period = 1'000'000;
  PeriodicLoop<VirtualClock> loop(clock, period);
  std::vector<std::int64_t> deadlines;
  loop.run([&](const TickInfo& info) noexcept {
    deadlines.push_back(info.deadline_ns);
    if (info.index == 5) clock.advance_ns(period * 5 / 2);  // this tick takes 2.5 periods
    return true;
  }, 10);
  EXPECT_EQ(loop.stats().overruns, 1u);
  EXPECT_EQ(loop.stats().missed_periods, 2u);
  // Tick 5 ran at deadline 6·T and ended at 8.5·T: the next tick is at 9·T (7·T and 8·T skipped).
  EXPECT_EQ(deadlines[5], 6 * period);
  EXPECT_EQ(deadlines[6], 9 * period);
  EXPECT_EQ(deadlines[7], 10 * period);
}

TEST(PeriodicLoop, LateWakeUpIsMeasuredAsLatency) {
  // A clock that always wakes 30 µs late.
  struct LateClock {
    std::int64_t now = 0;
    std::int64_t now_ns() const noexcept { return now; }
    void sleep_until_ns(std::int64_t t) noexcept { now = t + 30'000; }
  } clock;
  PeriodicLoop<LateClock> loop(clock, 1'000'000);
  loop.run([](const TickInfo&) noexcept { return true; }, 50);
  EXPECT_EQ(loop.stats().wake_latency.min_ns(), 30'000);
  EXPECT_EQ(loop.stats().wake_latency.max_ns(), 30'000);
  EXPECT_DOUBLE_EQ(loop.stats().wake_latency.percentile_us(0.99), 31.0);
}

TEST(PeriodicLoop, StopsOnCallbackFalseAndOnStopFlag) {
  VirtualClock clock;
  PeriodicLoop<VirtualClock> loop(clock, 1000);
  loop.run([](const TickInfo& info) noexcept { return info.index < 9; });
  EXPECT_EQ(loop.stats().ticks, 10u);
  std::atomic<bool> stop{false};
  PeriodicLoop<VirtualClock> loop2(clock, 1000);
  loop2.run([&](const TickInfo& info) noexcept {
    if (info.index == 4) stop.store(true);
    return true;
  }, 0, &stop);
  EXPECT_EQ(loop2.stats().ticks, 5u);
}

TEST(PeriodicLoop, SteadyClockKeepsTheRateOverTime) {
  SteadyClock clock;
  PeriodicLoop<SteadyClock> loop(clock, 1'000'000);
  const std::int64_t t0 = SteadyClock::now_ns();
  loop.run([](const TickInfo&) noexcept { return true; }, 50);
  const std::int64_t elapsed = SteadyClock::now_ns() - t0;
  // 50 absolute deadlines 1 ms apart starting one period after t0: at least 50 ms must pass.
  EXPECT_GE(elapsed, 50'000'000);
  EXPECT_EQ(loop.stats().ticks, 50u);
}
