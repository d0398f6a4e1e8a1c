// Making the calling thread real-time: SCHED_FIFO priority, CPU affinity, mlockall and a stack
// prefault. Called once at set-up, never per tick. Each request that the OS refuses (no
// CAP_SYS_NICE, a container, a CPU that does not exist) is reported, not fatal: the loop still runs,
// with a clear warning, as an ordinary thread.
#pragma once

#include <cstddef>

#include "lsps/rt/status.hpp"

namespace lsps::rt {

struct RealtimeRequest {
  int fifo_priority = 80;                       // 1..99; 0 = leave the scheduling policy alone
  int cpu = -1;                                 // pin to this CPU; -1 = no affinity
  bool lock_memory = true;                      // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 256 * 1024; // touch this much stack so it is resident
};

struct RealtimeReport {
  Status scheduling = Status::kOk;  // kPermissionDenied: not permitted, the thread stays SCHED_OTHER
  Status affinity = Status::kOk;
  Status memory_lock = Status::kOk;
  int scheduling_errno = 0;
  int affinity_errno = 0;
  int memory_lock_errno = 0;
  bool all_granted() const noexcept {
    return ok(scheduling) && ok(affinity) && ok(memory_lock);
  }
  // A one-paragraph, human-readable description (warnings included) into `buffer`.
  void describe(char* buffer, std::size_t size) const noexcept;
};

RealtimeReport make_current_thread_realtime(const RealtimeRequest& request) noexcept;

}  // namespace lsps::rt
