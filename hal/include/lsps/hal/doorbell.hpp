// A futex doorbell beside a lock-free mailbox: the producer rings after it publishes, the consumer
// sleeps in the kernel until rung or until an absolute CLOCK_MONOTONIC deadline. Lets the RT
// thread's bus read wait for the simulated plant's reply without polling (a bus read blocking up to
// its deadline is allowed on the RT path; no allocation, no lock).
#pragma once

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstdint>
#include <ctime>

namespace lsps::hal {

class Doorbell {
 public:
  // Read the count BEFORE checking the mailbox, then wait(count, …) if it was empty: a ring in
  // between changes the count and the wait returns at once (no lost wake-up).
  std::uint32_t count() const noexcept { return count_.load(std::memory_order_acquire); }

  void ring() noexcept {
    count_.fetch_add(1, std::memory_order_acq_rel);
    ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&count_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr,
              nullptr, 0);
  }

  // Sleeps while the count is still `seen`, at most until deadline_ns (CLOCK_MONOTONIC).
  void wait(std::uint32_t seen, std::int64_t deadline_ns) noexcept {
    if (deadline_ns < 0) deadline_ns = 0;
    timespec ts;
    ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
    ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&count_), FUTEX_WAIT_BITSET_PRIVATE, seen, &ts,
              nullptr, FUTEX_BITSET_MATCH_ANY);
  }

 private:
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t), "futex word");
  std::atomic<std::uint32_t> count_{0};
};

}  // namespace lsps::hal
