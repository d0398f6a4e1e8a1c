// Real-time set-up of the calling thread (see realtime.hpp). Runs once before the loop starts.
#include "lsps/rt/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace lsps::rt {
namespace {

Status from_errno(int err) noexcept {
  return (err == EPERM || err == EACCES) ? Status::kPermissionDenied : Status::kSystemError;
}

// Touches `bytes` of stack so that page faults happen now, not in the first ticks.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) noexcept {
  constexpr std::size_t kChunk = 4096;
  volatile unsigned char probe[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 64) probe[i] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  (void)probe[0];
}

}  // namespace

RealtimeReport make_current_thread_realtime(const RealtimeRequest& request) noexcept {
  RealtimeReport report;
  if (request.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    report.memory_lock_errno = errno;
    report.memory_lock = from_errno(errno);
  }
  if (request.prefault_stack_bytes > 0) prefault_stack(request.prefault_stack_bytes);
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err != 0) {
      report.affinity_errno = err;
      report.affinity = from_errno(err);
    }
  }
  if (request.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = request.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err != 0) {
      report.scheduling_errno = err;
      report.scheduling = from_errno(err);
    }
  }
  return report;
}

void RealtimeReport::describe(char* buffer, std::size_t size) const noexcept {
  if (size == 0) return;
  if (all_granted()) {
    std::snprintf(buffer, size, "real-time: SCHED_FIFO, affinity and mlockall granted");
    return;
  }
  std::snprintf(buffer, size,
                "real-time WARNING: %s%s%s%s%s%s- the loop runs, but wake-up latency is not "
                "bounded (run as root or grant CAP_SYS_NICE / CAP_IPC_LOCK and rtprio/memlock limits)",
                ok(scheduling) ? "" : "SCHED_FIFO refused (",
                ok(scheduling) ? "" : std::strerror(scheduling_errno),
                ok(scheduling) ? "" : ") ", ok(affinity) ? "" : "CPU affinity refused ",
                ok(memory_lock) ? "" : "mlockall refused (",
                ok(memory_lock) ? "" : "see memlock limit) ");
}

}  // namespace lsps::rt
