#include "lsps/hal/joint_bus.hpp"

namespace lsps::hal {

const char* to_string(BusStatus s) noexcept {
  switch (s) {
    case BusStatus::kOk: return "ok";
    case BusStatus::kPartial: return "partial (some joints stale or faulted)";
    case BusStatus::kTimeout: return "timeout (no joint answered)";
    case BusStatus::kError: return "transport error";
    case BusStatus::kClosed: return "closed";
  }
  return "unknown bus status";
}

}  // namespace lsps::hal
