#include "lsps/hal/can/mit_codec.hpp"

#include <cmath>

namespace lsps::hal::can {

const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kReply: return "reply";
    case DecodeStatus::kErrorFrame: return "error frame";
    case DecodeStatus::kRemoteFrame: return "remote frame";
    case DecodeStatus::kExtendedId: return "extended id";
    case DecodeStatus::kUnknownId: return "unknown id";
    case DecodeStatus::kWrongLength: return "wrong length";
    case DecodeStatus::kUnknownDrive: return "unknown drive";
  }
  return "unknown decode status";
}

const char* MitCodec::configure(const MitCodecConfig& c) noexcept {
  if (c.joints < 1 || c.joints > kMaxJoints) return "MitCodec: joints must be in [1, 32]";
  std::array<std::array<std::int8_t, 256>, kMaxInterfaces> table{};
  for (auto& row : table) row.fill(-1);
  std::array<std::array<std::uint32_t, kMaxJoints>, kMaxInterfaces> ids{};
  std::array<int, kMaxInterfaces> counts{};
  for (int j = 0; j < c.joints; ++j) {
    const MitJointConfig& jc = c.joint[j];
    const JointAddress& a = jc.address;
    if (a.interface < 0 || a.interface >= kMaxInterfaces) return "MitCodec: interface index out of range";
    if (a.node_id == 0) return "MitCodec: node id 0 is reserved (host id)";
    if (a.reply_can_id > CAN_SFF_MASK) return "MitCodec: reply CAN id must be an 11-bit id";
    if (!jc.ranges.valid()) return "MitCodec: a joint's ranges are not finite with min < max";
    if (table[a.interface][a.node_id] != -1) return "MitCodec: node id used twice on one interface";
    table[a.interface][a.node_id] = static_cast<std::int8_t>(j);
    bool known = false;
    for (int k = 0; k < counts[a.interface]; ++k) known = known || ids[a.interface][k] == a.reply_can_id;
    if (!known) ids[a.interface][counts[a.interface]++] = a.reply_can_id;
  }
  // A reply id that is also some drive's command id would make drives answer each other.
  for (int j = 0; j < c.joints; ++j) {
    const JointAddress& a = c.joint[j].address;
    if (a.reply_can_id <= 0xFF && table[a.interface][a.reply_can_id] != -1)
      return "MitCodec: a reply CAN id equals a node's command id on the same interface";
  }
  config_ = c;
  joint_of_ = table;
  reply_ids_ = ids;
  reply_id_count_ = counts;
  return nullptr;
}

int MitCodec::reply_ids(int iface, std::uint32_t* ids, int capacity) const noexcept {
  if (iface < 0 || iface >= kMaxInterfaces) return 0;
  const int n = reply_id_count_[iface];
  for (int k = 0; k < n && k < capacity; ++k) ids[k] = reply_ids_[iface][k];
  return n;
}

EncodeStatus MitCodec::encode_command(int joint, const MitCommand& cmd, Frame& out) const noexcept {
  if (joint < 0 || joint >= config_.joints) return EncodeStatus::kBadJoint;
  if (!all_finite(cmd)) return EncodeStatus::kNonFinite;
  const mit::Ranges& r = config_.joint[joint].ranges;
  mit::CommandCodes codes;
  codes.position = mit::quantise(cmd.position_rad, r.position_min_rad, r.position_max_rad, mit::kPositionBits);
  codes.velocity = mit::quantise(cmd.velocity_rad_s, r.velocity_min_rad_s, r.velocity_max_rad_s, mit::kVelocityBits);
  codes.kp = mit::quantise(cmd.kp_Nm_per_rad, r.kp_min_Nm_per_rad, r.kp_max_Nm_per_rad, mit::kGainBits);
  codes.kd = mit::quantise(cmd.kd_Nm_s_per_rad, r.kd_min_Nm_s_per_rad, r.kd_max_Nm_s_per_rad, mit::kGainBits);
  codes.torque = mit::quantise(cmd.torque_ff_Nm, r.torque_min_Nm, r.torque_max_Nm, mit::kTorqueBits);
  out = make_frame(config_.joint[joint].address.node_id, mit::kCommandLength);
  mit::pack_command(codes, out.data);
  return EncodeStatus::kOk;
}

EncodeStatus MitCodec::encode_special(int joint, SpecialCommand s, Frame& out) const noexcept {
  if (joint < 0 || joint >= config_.joints) return EncodeStatus::kBadJoint;
  out = make_frame(config_.joint[joint].address.node_id, mit::kCommandLength);
  const mit::Special m = s == SpecialCommand::kEnable    ? mit::Special::kEnable
                         : s == SpecialCommand::kDisable ? mit::Special::kDisable
                                                         : mit::Special::kSetZero;
  mit::pack_special(m, out.data);
  return EncodeStatus::kOk;
}

DecodeStatus MitCodec::decode_reply(int iface, const Frame& in, int& joint,
                                    DriveReply& reply) const noexcept {
  if (is_error_frame(in)) return DecodeStatus::kErrorFrame;
  if (is_extended_frame(in)) return DecodeStatus::kExtendedId;
  if (iface < 0 || iface >= kMaxInterfaces) return DecodeStatus::kUnknownId;
  const std::uint32_t id = standard_id(in);
  bool is_reply_id = false;
  for (int k = 0; k < reply_id_count_[iface]; ++k) is_reply_id = is_reply_id || reply_ids_[iface][k] == id;
  if (!is_reply_id) return DecodeStatus::kUnknownId;
  if (is_remote_frame(in)) return DecodeStatus::kRemoteFrame;
  if (in.len != mit::kReplyLength) return DecodeStatus::kWrongLength;
  const mit::ReplyCodes codes = mit::unpack_reply(in.data);
  const int j = joint_of_[iface][codes.node_id];
  if (j < 0 || config_.joint[j].address.reply_can_id != id) return DecodeStatus::kUnknownDrive;
  const mit::Ranges& r = config_.joint[j].ranges;
  joint = j;
  reply.position_rad = mit::dequantise(codes.position, r.position_min_rad, r.position_max_rad, mit::kPositionBits);
  reply.velocity_rad_s = mit::dequantise(codes.velocity, r.velocity_min_rad_s, r.velocity_max_rad_s, mit::kVelocityBits);
  reply.effort_Nm = mit::dequantise(codes.torque, r.torque_min_Nm, r.torque_max_Nm, mit::kTorqueBits);
  return DecodeStatus::kReply;
}

}  // namespace lsps::hal::can
