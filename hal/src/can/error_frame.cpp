#include "lsps/hal/can/error_frame.hpp"

namespace lsps::hal::can {

const char* to_string(ControllerState s) noexcept {
  switch (s) {
    case ControllerState::kErrorActive: return "error-active";
    case ControllerState::kErrorWarning: return "error-warning";
    case ControllerState::kErrorPassive: return "error-passive";
    case ControllerState::kBusOff: return "bus-off";
  }
  return "unknown";
}

bool count_error_frame(const Frame& f, CanErrorCounters& c, ControllerState& state) noexcept {
  if (!is_error_frame(f)) return false;
  const std::uint32_t cls = f.can_id & CAN_ERR_MASK;
  // data[1] (controller details) is only meaningful when the frame has a payload byte there.
  const std::uint8_t ctrl = f.len > 1 ? f.data[1] : 0;
  ++c.error_frames;
  if (cls & CAN_ERR_TX_TIMEOUT) ++c.tx_timeout;
  if (cls & CAN_ERR_LOSTARB) ++c.lost_arbitration;
  if (cls & CAN_ERR_CRTL) {
    ++c.controller;
    if (ctrl & CAN_ERR_CRTL_RX_OVERFLOW) ++c.rx_overflow;
    if (ctrl & CAN_ERR_CRTL_TX_OVERFLOW) ++c.tx_overflow;
    if (ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      ++c.error_warning;
      if (state == ControllerState::kErrorActive) state = ControllerState::kErrorWarning;
    }
    if (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      ++c.error_passive;
      if (state != ControllerState::kBusOff) state = ControllerState::kErrorPassive;
    }
    if (ctrl & CAN_ERR_CRTL_ACTIVE) {
      if (state != ControllerState::kBusOff) state = ControllerState::kErrorActive;
    }
  }
  if (cls & CAN_ERR_PROT) ++c.protocol;
  if (cls & CAN_ERR_TRX) ++c.transceiver;
  if (cls & CAN_ERR_ACK) ++c.no_ack;
  if (cls & CAN_ERR_BUSERROR) ++c.bus_error;
  if (cls & CAN_ERR_BUSOFF) {
    ++c.bus_off;
    state = ControllerState::kBusOff;
  }
  if (cls & CAN_ERR_RESTARTED) {
    ++c.restarted;
    state = ControllerState::kErrorActive;
  }
  return true;
}

}  // namespace lsps::hal::can
