// Classic CAN frames as the kernel defines them (struct can_frame from <linux/can.h>), plus the
// few predicates every layer needs. The same struct travels over PF_CAN sockets and over the
// socketpair(AF_UNIX, SOCK_SEQPACKET) test double, so there is exactly one frame type.
#pragma once

#include <linux/can.h>
#include <linux/can/error.h>

#include <cstdint>

namespace lsps::hal::can {

using Frame = ::can_frame;

inline constexpr int kMaxInterfaces = 4;  // CAN interfaces one bus object serves

constexpr bool is_error_frame(const Frame& f) noexcept { return (f.can_id & CAN_ERR_FLAG) != 0; }
constexpr bool is_remote_frame(const Frame& f) noexcept { return (f.can_id & CAN_RTR_FLAG) != 0; }
constexpr bool is_extended_frame(const Frame& f) noexcept { return (f.can_id & CAN_EFF_FLAG) != 0; }
// The 11-bit identifier of a standard data frame.
constexpr std::uint32_t standard_id(const Frame& f) noexcept { return f.can_id & CAN_SFF_MASK; }

inline Frame make_frame(std::uint32_t can_id, std::uint8_t len) noexcept {
  Frame f{};
  f.can_id = can_id;
  f.len = len;
  return f;
}

}  // namespace lsps::hal::can
