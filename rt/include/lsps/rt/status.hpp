// Status codes returned by everything in rt/ (no exceptions on the RT path).
#pragma once

#include <cstdint>

namespace lsps::rt {

enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidSize,       // a size is zero, negative, or inconsistent with another
  kExceedsCapacity,   // a size is larger than the compile-time capacity
  kInvalidSetting,    // a setting is out of its documented range
  kNonFinite,         // NaN or Inf where a finite value is required
  kNotInitialised,    // used before init()
  kChannelFull,       // a lock-free channel had no free slot
  kChannelEmpty,      // a lock-free channel had nothing to take
  kPermissionDenied,  // the OS refused a real-time request (SCHED_FIFO, mlockall)
  kSystemError,       // another OS call failed (errno is reported separately)
};

constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidSize: return "invalid size";
    case Status::kExceedsCapacity: return "size exceeds the compile-time capacity";
    case Status::kInvalidSetting: return "invalid setting";
    case Status::kNonFinite: return "non-finite value";
    case Status::kNotInitialised: return "not initialised";
    case Status::kChannelFull: return "channel full";
    case Status::kChannelEmpty: return "channel empty";
    case Status::kPermissionDenied: return "permission denied";
    case Status::kSystemError: return "system error";
  }
  return "unknown status";
}

constexpr bool ok(Status s) noexcept { return s == Status::kOk; }

}  // namespace lsps::rt
