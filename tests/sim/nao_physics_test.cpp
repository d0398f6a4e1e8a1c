// Physics of the NAO plant: standing still, collapsing when limp, and the reference one-leg motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lsps/sim/nao_plant.hpp"
#include "lsps/sim/one_leg_stand.hpp"

namespace lsps::sim {
namespace {

TEST(NaoPhysics, StandInitHeldTenSecondsDoesNotDriftOrSlip) {
  NaoPlant plant;
  const NaoSensors& s = plant.sensors();
  const double z0 = s.torso_position_m[2];
  const auto left0 = s.left_sole_m, right0 = s.right_sole_m;
  const hal::JointCommand hold = plant.hold_command(kStandInit);
  double max_drift = 0.0, max_slip = 0.0;
  for (int k = 0; k < 1000; ++k) {
    plant.step(hold);
    max_drift = std::max(max_drift, std::abs(s.torso_position_m[2] - z0));
    max_slip = std::max({max_slip, std::hypot(s.left_sole_m[0] - left0[0], s.left_sole_m[1] - left0[1]),
                         std::hypot(s.right_sole_m[0] - right0[0], s.right_sole_m[1] - right0[1])});
  }
  EXPECT_NEAR(s.time_s, 10.0, 1e-9);
  EXPECT_LT(max_drift, 0.01);
  EXPECT_LT(max_slip, 0.005);
  // Gravity is carried by the soles: total normal force = m g.
  EXPECT_NEAR(s.left_sole_force_N + s.right_sole_force_N, 5.30535 * 9.81, 0.5);
}

TEST(NaoPhysics, LimpServosCollapseTheRobot) {
  NaoPlant plant;
  const double head0 = plant.sensors().head_height_m;
  const hal::JointCommand limp = plant.limp_command();
  for (int k = 0; k < 300; ++k) plant.step(limp);
  EXPECT_LT(plant.sensors().head_height_m, 0.5 * head0);
  EXPECT_GT(plant.sensors().head_height_m, 0.0);  // the body spheres stop it at the floor
}

TEST(NaoPhysics, ResetRestoresStandInitBitForBit) {
  NaoPlant plant;
  const NaoSensors first = plant.sensors();
  for (int k = 0; k < 50; ++k) plant.step(plant.limp_command());
  plant.reset();
  EXPECT_EQ(plant.sensors().head_height_m, first.head_height_m);
  EXPECT_EQ(plant.sensors().time_s, 0.0);
  // Deterministic: the same commands give the same trajectory after a reset.
  const hal::JointCommand hold = plant.hold_command(kStandInit);
  for (int k = 0; k < 30; ++k) plant.step(hold);
  const double a = plant.sensors().com_m[2];
  plant.reset();
  for (int k = 0; k < 30; ++k) plant.step(hold);
  EXPECT_EQ(plant.sensors().com_m[2], a);
}

TEST(NaoPhysics, ServoTorqueIsClampedToTheJointLimit) {
  NaoPlant plant;
  hal::JointCommand cmd = plant.hold_command(kStandInit);
  cmd.joint[kHeadYaw].position_rad = 1.5;  // far target: the unclamped torque would be 8 * 1.5 = 12 N·m
  plant.step(cmd);
  EXPECT_NEAR(std::abs(plant.sensors().tau_Nm[kHeadYaw]), plant.max_torque_Nm()[kHeadYaw], 1e-9);
  EXPECT_NEAR(plant.max_torque_Nm()[kHeadYaw], 1.547, 1e-9);
}

TEST(NaoPhysics, ReferenceWeightShiftAndLiftRaisesTheRightFootAndStaysUp) {
  OneLegStandRunner runner;
  const int steps = runner.settings().steps;
  double left_force_min = 1e9;
  runner.set_observer([&](int t, const NaoPlant& p) {
    if (t > steps * 0.85) left_force_min = std::min(left_force_min, p.sensors().left_sole_force_N);
  });
  const OneLegStandResult r =
      runner.run_targets(steps, [&](int t) { return reference_one_leg_targets(t, steps); });
  EXPECT_GE(r.right_foot_min_m, 0.02);  // the whole right sole is 2 cm or more above the floor
  EXPECT_LT(r.left_foot_m, 0.002);      // the left sole stays down
  EXPECT_FALSE(r.fallen);
  EXPECT_GT(r.min_head_height_m, 0.95 * runner.standinit_head_height_m());
  // The whole weight is on the left foot at the end.
  EXPECT_NEAR(left_force_min, 5.30535 * 9.81, 3.0);
}

}  // namespace
}  // namespace lsps::sim
