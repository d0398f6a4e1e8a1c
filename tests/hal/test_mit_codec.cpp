// MitCodec: configuration checks, per-joint ranges, and the classification of received frames.
#include <gtest/gtest.h>

#include <cmath>

#include "lsps/hal/can/mit_codec.hpp"

namespace can = lsps::hal::can;
namespace mit = lsps::hal::can::mit;

namespace {
can::MitCodecConfig two_joints() {
  can::MitCodecConfig c;
  c.joints = 2;
  c.joint[0].address = {0, 1, 0};
  c.joint[1].address = {0, 2, 0};
  c.joint[1].ranges.position_min_rad = -1.0;  // a narrower joint: finer position resolution
  c.joint[1].ranges.position_max_rad = 3.0;
  return c;
}
can::Frame reply_frame(std::uint32_t id, std::uint8_t node, std::uint8_t len = 6) {
  can::Frame f = can::make_frame(id, len);
  mit::pack_reply({node, 0x8000, 0x800, 0x800}, f.data);
  return f;
}
}  // namespace

TEST(MitCommand, TheImpedanceLawByHandAndTheFiniteCheck) {
  const lsps::hal::MitCommand c{0.5, -1.0, 20.0, 0.25, 0.125};
  // 20 (0.5 - 0.1) + 0.25 (-1 - 2) + 0.125 = 8 - 0.75 + 0.125
  EXPECT_DOUBLE_EQ(lsps::hal::mit_torque_Nm(c, 0.1, 2.0), 7.375);
  EXPECT_EQ(lsps::hal::mit_torque_Nm(lsps::hal::MitCommand{}, 3.0, -4.0), 0.0) << "a default command is limp";
  EXPECT_TRUE(lsps::hal::all_finite(c));
  lsps::hal::MitCommand bad = c;
  bad.kd_Nm_s_per_rad = std::nan("");
  EXPECT_FALSE(lsps::hal::all_finite(bad));
}

TEST(MitCodec, RejectsBadConfigurations) {
  can::MitCodec codec;
  can::MitCodecConfig c = two_joints();
  c.joints = 0;
  EXPECT_NE(codec.configure(c), nullptr);
  c = two_joints();
  c.joint[1].address.node_id = 1;
  EXPECT_NE(codec.configure(c), nullptr) << "duplicate node id";
  c = two_joints();
  c.joint[0].address.node_id = 0;
  EXPECT_NE(codec.configure(c), nullptr) << "node id 0";
  c = two_joints();
  c.joint[0].ranges.kp_max_Nm_per_rad = c.joint[0].ranges.kp_min_Nm_per_rad;
  EXPECT_NE(codec.configure(c), nullptr) << "empty range";
  c = two_joints();
  c.joint[0].ranges.torque_max_Nm = std::nan("");
  EXPECT_NE(codec.configure(c), nullptr) << "NaN range";
  c = two_joints();
  c.joint[0].address.reply_can_id = 2;
  EXPECT_NE(codec.configure(c), nullptr) << "reply id equals node 2's command id";
  c = two_joints();
  c.joint[0].address.interface = 4;
  EXPECT_NE(codec.configure(c), nullptr);
  EXPECT_EQ(codec.configure(two_joints()), nullptr);
}

TEST(MitCodec, EncodesWithEachJointsRanges) {
  can::MitCodec codec;
  ASSERT_EQ(codec.configure(two_joints()), nullptr);
  lsps::hal::MitCommand cmd;
  cmd.position_rad = 1.0;
  cmd.kp_Nm_per_rad = 250.0;
  cmd.kd_Nm_s_per_rad = 5.0;
  cmd.torque_ff_Nm = -18.0;
  can::Frame f;
  ASSERT_EQ(codec.encode_command(1, cmd, f), can::EncodeStatus::kOk);
  EXPECT_EQ(f.can_id, 2U);
  EXPECT_EQ(f.len, 8);
  const mit::CommandCodes c = mit::unpack_command(f.data);
  EXPECT_EQ(c.position, static_cast<std::uint32_t>(std::lround((1.0 + 1.0) / 4.0 * 65535)));
  EXPECT_EQ(c.velocity, 2048U);  // 0 in ±65: 0.5 * 4095 = 2047.5 -> 2048
  EXPECT_EQ(c.kp, 2048U);        // 250 of 500
  EXPECT_EQ(c.kd, 4095U);
  EXPECT_EQ(c.torque, 0U);
  cmd.velocity_rad_s = std::nan("");
  EXPECT_EQ(codec.encode_command(0, cmd, f), can::EncodeStatus::kNonFinite);
  cmd.velocity_rad_s = 0;
  cmd.torque_ff_Nm = INFINITY;
  EXPECT_EQ(codec.encode_command(0, cmd, f), can::EncodeStatus::kNonFinite);
  EXPECT_EQ(codec.encode_command(2, lsps::hal::MitCommand{}, f), can::EncodeStatus::kBadJoint);
  ASSERT_EQ(codec.encode_special(0, can::SpecialCommand::kSetZero, f), can::EncodeStatus::kOk);
  EXPECT_EQ(f.can_id, 1U);
  EXPECT_EQ(mit::special_of(f), mit::Special::kSetZero);
}

TEST(MitCodec, ClassifiesReceivedFrames) {
  can::MitCodec codec;
  ASSERT_EQ(codec.configure(two_joints()), nullptr);
  int joint = -1;
  can::DriveReply r;
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0, 2), joint, r), can::DecodeStatus::kReply);
  EXPECT_EQ(joint, 1);
  // Joint 1's position range is [-1, 3]: code 0x8000 -> -1 + 32768 * 4 / 65535.
  EXPECT_NEAR(r.position_rad, -1.0 + 32768.0 * 4.0 / 65535.0, 1e-12);
  EXPECT_NEAR(r.velocity_rad_s, -65.0 + 2048.0 * 130.0 / 4095.0, 1e-12);
  EXPECT_NEAR(r.effort_Nm, -18.0 + 2048.0 * 36.0 / 4095.0, 1e-12);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0, 3), joint, r), can::DecodeStatus::kUnknownDrive);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0, 1, 8), joint, r), can::DecodeStatus::kWrongLength);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0, 1, 5), joint, r), can::DecodeStatus::kWrongLength);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0x123, 1), joint, r), can::DecodeStatus::kUnknownId);
  EXPECT_EQ(codec.decode_reply(1, reply_frame(0, 1), joint, r), can::DecodeStatus::kUnknownId)
      << "no joint on interface 1";
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0 | CAN_RTR_FLAG, 1), joint, r), can::DecodeStatus::kRemoteFrame);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0 | CAN_EFF_FLAG, 1), joint, r), can::DecodeStatus::kExtendedId);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, 1), joint, r),
            can::DecodeStatus::kErrorFrame);
  std::uint32_t ids[4];
  EXPECT_EQ(codec.reply_ids(0, ids, 4), 1);
  EXPECT_EQ(ids[0], 0U);
  EXPECT_EQ(codec.reply_ids(1, ids, 4), 0);
}

TEST(MitCodec, SameNodeIdOnTwoInterfacesMapsByInterface) {
  can::MitCodecConfig c;
  c.joints = 2;
  c.joint[0].address = {0, 5, 0};
  c.joint[1].address = {1, 5, 0x10};
  can::MitCodec codec;
  ASSERT_EQ(codec.configure(c), nullptr);
  int joint = -1;
  can::DriveReply r;
  EXPECT_EQ(codec.decode_reply(1, reply_frame(0x10, 5), joint, r), can::DecodeStatus::kReply);
  EXPECT_EQ(joint, 1);
  EXPECT_EQ(codec.decode_reply(0, reply_frame(0, 5), joint, r), can::DecodeStatus::kReply);
  EXPECT_EQ(joint, 0);
  EXPECT_EQ(codec.decode_reply(1, reply_frame(0, 5), joint, r), can::DecodeStatus::kUnknownId);
}
