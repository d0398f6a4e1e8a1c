// Decoding of SocketCAN error frames (CAN_ERR_FLAG, <linux/can/error.h>) into counters and the
// controller state (error-active / warning / passive / bus-off) of one interface.
#pragma once

#include <cstdint>

#include "lsps/hal/can/frame.hpp"

namespace lsps::hal::can {

enum class ControllerState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };
const char* to_string(ControllerState s) noexcept;

struct CanErrorCounters {
  std::uint64_t error_frames = 0;      // every error frame received
  std::uint64_t tx_timeout = 0;        // CAN_ERR_TX_TIMEOUT
  std::uint64_t lost_arbitration = 0;  // CAN_ERR_LOSTARB
  std::uint64_t controller = 0;        // CAN_ERR_CRTL (any controller problem)
  std::uint64_t rx_overflow = 0;       //   CAN_ERR_CRTL_RX_OVERFLOW
  std::uint64_t tx_overflow = 0;       //   CAN_ERR_CRTL_TX_OVERFLOW
  std::uint64_t error_warning = 0;     //   CAN_ERR_CRTL_{RX,TX}_WARNING
  std::uint64_t error_passive = 0;     //   CAN_ERR_CRTL_{RX,TX}_PASSIVE
  std::uint64_t protocol = 0;          // CAN_ERR_PROT (bit, form, stuff errors ...)
  std::uint64_t transceiver = 0;       // CAN_ERR_TRX
  std::uint64_t no_ack = 0;            // CAN_ERR_ACK
  std::uint64_t bus_off = 0;           // CAN_ERR_BUSOFF
  std::uint64_t bus_error = 0;         // CAN_ERR_BUSERROR
  std::uint64_t restarted = 0;         // CAN_ERR_RESTARTED
};

// The error classes SocketCanBus subscribes to by default (all of them).
inline constexpr std::uint32_t kDefaultErrorMask = CAN_ERR_MASK;

// Counts one error frame and updates the interface's controller state. Frames without
// CAN_ERR_FLAG are ignored (returns false).
bool count_error_frame(const Frame& f, CanErrorCounters& counters, ControllerState& state) noexcept;

}  // namespace lsps::hal::can
