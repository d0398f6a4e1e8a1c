// A listener for every frame a bus sends or receives (the candump logger). Called on the RT
// thread: implementations must be non-blocking and allocation-free (CandumpLog queues the frame).
#pragma once

#include <cstdint>

#include "lsps/hal/can/frame.hpp"

namespace lsps::hal::can {

class FrameTap {
 public:
  virtual ~FrameTap() = default;
  // `iface`: index into the bus's interface list; `stamp_realtime_ns`: kernel receive time (RX) or
  // send time (TX), CLOCK_REALTIME as candump prints it.
  virtual void on_frame(int iface, const Frame& f, std::int64_t stamp_realtime_ns, bool tx) noexcept = 0;
};

}  // namespace lsps::hal::can
