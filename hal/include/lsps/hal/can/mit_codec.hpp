// hal::can::MitCodec: the MIT-mode drive protocol (mit_protocol.hpp) for a configured set of
// joints, each with its own address and value ranges. Built once at set-up (configure() validates);
// the encode/decode calls are RT-safe.
#pragma once

#include <array>
#include <cstdint>

#include "lsps/hal/can/joint_codec.hpp"
#include "lsps/hal/can/mit_protocol.hpp"
#include "lsps/hal/joint_bus.hpp"

namespace lsps::hal::can {

struct MitJointConfig {
  JointAddress address;
  mit::Ranges ranges;
};

struct MitCodecConfig {
  int joints = 0;
  std::array<MitJointConfig, kMaxJoints> joint{};
};

class MitCodec final : public JointCodec {
 public:
  MitCodec() = default;
  // Validates the map (joints in [1, kMaxJoints], interfaces in range, node ids 1..255 unique per
  // interface, ranges valid, reply ids 11-bit and never equal to a node's command id on the same
  // interface). Returns nullptr on success or a static message naming the problem.
  const char* configure(const MitCodecConfig& config) noexcept;

  int joints() const noexcept override { return config_.joints; }
  JointAddress address(int joint) const noexcept override { return config_.joint[joint].address; }
  const mit::Ranges& ranges(int joint) const noexcept { return config_.joint[joint].ranges; }
  int reply_ids(int iface, std::uint32_t* ids, int capacity) const noexcept override;

  EncodeStatus encode_command(int joint, const MitCommand& cmd, Frame& out) const noexcept override;
  EncodeStatus encode_special(int joint, SpecialCommand s, Frame& out) const noexcept override;
  DecodeStatus decode_reply(int iface, const Frame& in, int& joint,
                            DriveReply& reply) const noexcept override;

 private:
  MitCodecConfig config_{};
  // joint index of (interface, node id), -1 where none: decode is one table look-up.
  std::array<std::array<std::int8_t, 256>, kMaxInterfaces> joint_of_{};
  // reply CAN ids per interface (distinct), for the filter and the id check in decode.
  std::array<std::array<std::uint32_t, kMaxJoints>, kMaxInterfaces> reply_ids_{};
  std::array<int, kMaxInterfaces> reply_id_count_{};
};

}  // namespace lsps::hal::can
