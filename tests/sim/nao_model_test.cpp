// Validation of the NAO model against the reference data (independent of the code's own output):
// total mass from the tables' documented sum, forward kinematics at the zero pose against the
// documented link lengths (geometry.md §1), the StandInit CoM against geometry.md §4.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {
namespace {

NaoPlantConfig quick_config() {
  NaoPlantConfig c;
  c.settle_s = 0.2;
  return c;
}

TEST(NaoModel, TotalMassIsTheDocumentedV5Sum) {
  NaoPlant plant(quick_config());
  // geometry.md §2: 5.30535 kg (the 2e-6 kg dummies dropped).
  EXPECT_NEAR(plant.total_mass_kg(), 5.30535, 1e-5);
}

TEST(NaoModel, V6HeadAddsTheDocumentedMass) {
  NaoPlantConfig c = quick_config();
  c.v6_head = true;
  NaoPlant plant(c);
  EXPECT_NEAR(plant.total_mass_kg(), 5.35975, 1e-5);
}

TEST(NaoModel, ZeroPoseSolesAndHandsMatchDocumentedLinkLengths) {
  NaoPlant plant(quick_config());
  std::array<double, kNaoJoints> zero{};
  const NaoKeyPoints k = plant.key_points_in_torso(zero);
  // Soles: HipOffsetY 50, HipOffsetZ 85, Thigh 100, Tibia 102.9, FootHeight 45.11 (mm).
  const double sole_z = -(0.085 + 0.100 + 0.1029 + 0.04511);
  EXPECT_NEAR(k.left_sole_m[0], 0.0, 1e-9);
  EXPECT_NEAR(k.left_sole_m[1], 0.050, 1e-9);
  EXPECT_NEAR(k.left_sole_m[2], sole_z, 1e-9);
  EXPECT_NEAR(k.right_sole_m[1], -0.050, 1e-9);
  EXPECT_NEAR(k.right_sole_m[2], sole_z, 1e-9);
  // Hands (arms forward): ShoulderOffsetY 98 + ElbowOffsetY 15, ShoulderOffsetZ 100,
  // UpperArm 105 + LowerArm 55.95 + HandOffsetX 57.75 forward, HandOffsetZ 12.31 down.
  EXPECT_NEAR(k.left_hand_m[0], 0.105 + 0.05595 + 0.05775, 1e-9);
  EXPECT_NEAR(k.left_hand_m[1], 0.098 + 0.015, 1e-9);
  EXPECT_NEAR(k.left_hand_m[2], 0.100 - 0.01231, 1e-9);
  EXPECT_NEAR(k.right_hand_m[0], 0.105 + 0.05595 + 0.05775, 1e-9);
  EXPECT_NEAR(k.right_hand_m[1], -(0.098 + 0.015), 1e-9);
  EXPECT_NEAR(k.right_hand_m[2], 0.100 - 0.01231, 1e-9);
  // NeckOffsetZ 126.5.
  EXPECT_NEAR(k.head_pitch_axis_m[2], 0.1265, 1e-9);
}

TEST(NaoModel, KneeBendMovesTheSoleOnTheThighTibiaCircle) {
  NaoPlant plant(quick_config());
  std::array<double, kNaoJoints> q{};
  q[kLKneePitch] = 1.0;  // knee forward-bent by 1 rad about +y: the shank swings backwards
  const NaoKeyPoints k = plant.key_points_in_torso(q);
  const double shank = 0.1029 + 0.04511;
  // Rotation about +y by θ maps (0,0,−L) to (−L sinθ, 0, −L cosθ).
  EXPECT_NEAR(k.left_sole_m[0], -shank * std::sin(1.0), 1e-9);
  EXPECT_NEAR(k.left_sole_m[2], -0.085 - 0.100 - shank * std::cos(1.0), 1e-9);
}

TEST(NaoModel, StandInitCentreOfMassMatchesTheDerivedReference) {
  // The placed (not yet settled) StandInit: soles level, sphere bottoms 0.5 mm above the floor.
  NaoPlantConfig c = quick_config();
  c.settle_s = 0.0;
  NaoPlant plant(c);
  const NaoSensors& s = plant.sensors();
  // geometry.md §4 (derived from the tables with rigid feet on the floor): CoM 23.1 mm ahead of
  // the ankles, 271.4 mm above the floor, y = 0; torso origin 320.28 mm up; torso 5.73° forward.
  EXPECT_NEAR(s.com_m[0] - s.left_sole_m[0], 0.0231, 3e-4);
  EXPECT_NEAR(s.com_m[1], 0.0, 1e-4);
  EXPECT_NEAR(s.com_m[2] - 0.0005, 0.2714, 3e-4);
  EXPECT_NEAR(s.torso_position_m[2] - 0.0005, 0.32028, 1e-4);
  EXPECT_NEAR(s.torso_pitch_rad, 0.10, 1e-6);
  EXPECT_NEAR(s.left_sole_m[2], 0.0005, 1e-9);
}

TEST(NaoModel, SettledStandInitSagsOnlyByServoAndContactCompliance) {
  NaoPlant plant(quick_config());
  const NaoSensors& s = plant.sensors();
  EXPECT_NEAR(s.com_m[2], 0.2714, 3e-3);
  EXPECT_NEAR(s.torso_pitch_rad, 0.10, 0.03);
  EXPECT_LT(s.left_sole_m[2], 0.0);  // the soles sit in the compliant contact
  EXPECT_GT(s.left_sole_m[2], -0.002);
}

TEST(NaoModel, BrokenDataFolderIsAClearError) {
  NaoPlantConfig c = quick_config();
  c.data_dir = "/nonexistent/nao";
  try {
    NaoPlant plant(c);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nao_h25_joints.csv"), std::string::npos) << e.what();
  }
}

TEST(NaoModel, RejectsNonFiniteCommandsAndHolds) {
  NaoPlant plant(quick_config());
  hal::JointCommand cmd = plant.hold_command(kStandInit);
  cmd.joint[kLKneePitch].position_rad = std::nan("");
  for (int k = 0; k < 20; ++k) plant.step(cmd);
  EXPECT_EQ(plant.rejected_commands(), 20);
  EXPECT_GT(plant.sensors().head_height_m, 0.43);
}

// kLateralSway is a motion the double-support chain allows: moved along it by δ from StandInit,
// both soles shift sideways together in the torso frame (the torso goes over the left foot), and
// the right sole's place relative to the left one changes only at second order in δ. One hip roll
// alone, the same size of step, moves the soles apart at first order.
TEST(NaoModel, TheLateralSwayMovesTheBodyOverBothSolesWithoutMovingThemApart) {
  NaoPlant plant(quick_config());
  const double step_rad = 1e-3;
  auto moved = [&](const std::array<double, kNaoJoints>& direction) {
    std::array<double, kNaoJoints> q = kStandInit;
    for (int j = 0; j < kNaoJoints; ++j) q[j] += step_rad * direction[j] / 2.0;  // |direction| = 2
    return plant.key_points_in_torso(q);
  };
  auto apart = [](const NaoKeyPoints& k, int axis) { return k.right_sole_m[axis] - k.left_sole_m[axis]; };
  const NaoKeyPoints at = plant.key_points_in_torso(kStandInit);
  const NaoKeyPoints sway = moved(kLateralSway);
  std::array<double, kNaoJoints> hip_roll{};
  hip_roll[kLHipRoll] = -2.0;
  const NaoKeyPoints hip = moved(hip_roll);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(std::abs(apart(sway, axis) - apart(at, axis)), 2e-7) << "axis " << axis;
  }
  double hip_apart_m = 0.0;
  for (int axis = 0; axis < 3; ++axis) hip_apart_m += std::pow(apart(hip, axis) - apart(at, axis), 2);
  EXPECT_GT(std::sqrt(hip_apart_m), 1e-4);
  // The shift: each leg, hip roll axis to ankle roll axis, turns by δ / 2 (the ankle roll turns the
  // foot back): StandInit's thigh (0.100 m) is 0.45 rad off the vertical, its tibia (0.1029 m)
  // 0.25 rad, so the axes are 0.1897 m apart vertically and the soles move −y by that × δ / 2.
  const double lever_m = 0.100 * std::cos(0.45) + 0.1029 * std::cos(0.25);
  const double left_dy_m = sway.left_sole_m[1] - at.left_sole_m[1];
  EXPECT_NEAR(left_dy_m, -lever_m * step_rad / 2.0, 0.01 * lever_m * step_rad / 2.0);
  EXPECT_NEAR(sway.right_sole_m[1] - at.right_sole_m[1], left_dy_m, 2e-7);
  EXPECT_LT(std::abs(sway.left_sole_m[2] - at.left_sole_m[2]), 0.05 * std::abs(left_dy_m));
}

}  // namespace
}  // namespace lsps::sim
