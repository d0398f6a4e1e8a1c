// DampedInertiaPlant against the closed-form response of the linear closed loop
//   I q'' + (b + kd) q' + kp q = kp q*,  q(0) = q0, q'(0) = 0  (underdamped),
// and the torque clamp / disabled drive against first principles.
#include <gtest/gtest.h>

#include <cmath>

#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"

using lsps::sim::DampedInertiaJoint;
using lsps::sim::DampedInertiaPlant;
using lsps::sim::ServoTarget;

TEST(DampedInertiaPlant, MatchesTheClosedFormStepResponse) {
  const double I = 0.02, b = 0.05, kp = 40.0, kd = 0.3, q_star = 0.7, q0 = -0.2;
  DampedInertiaJoint j;
  j.inertia_kg_m2 = I;
  j.damping_Nm_s_per_rad = b;
  j.position_rad = q0;
  DampedInertiaPlant plant(1, j);
  ServoTarget t;
  t.command.position_rad = q_star;
  t.command.kp_Nm_per_rad = kp;
  t.command.kd_Nm_s_per_rad = kd;
  t.enabled = true;
  const double wn = std::sqrt(kp / I), zeta = (b + kd) / (2 * std::sqrt(kp * I));
  ASSERT_LT(zeta, 1.0);
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  double worst = 0;
  for (int k = 1; k <= 300; ++k) {
    plant.step(&t, 0.001);
    const double time = k * 0.001;
    const double e = (q0 - q_star) * std::exp(-zeta * wn * time) *
                     (std::cos(wd * time) + zeta * wn / wd * std::sin(wd * time));
    worst = std::fmax(worst, std::fabs(plant.position_rad(0) - (q_star + e)));
  }
  EXPECT_LT(worst, 1e-8) << "RK4 at 0.1 ms sub-steps";
}

TEST(DampedInertiaPlant, TorqueClampGivesConstantAcceleration) {
  DampedInertiaJoint j;
  j.inertia_kg_m2 = 0.5;
  j.damping_Nm_s_per_rad = 0.0;
  DampedInertiaPlant plant(1, j);
  ServoTarget t;
  t.command.position_rad = 100.0;  // far away: the servo saturates at the clamp for the whole run
  t.command.kp_Nm_per_rad = 500.0;
  t.torque_min_Nm = -2.0;
  t.torque_max_Nm = 2.0;
  t.enabled = true;
  for (int k = 0; k < 100; ++k) plant.step(&t, 0.001);
  EXPECT_NEAR(plant.position_rad(0), 0.5 * (2.0 / 0.5) * 0.1 * 0.1, 1e-12);
  EXPECT_NEAR(plant.velocity_rad_s(0), (2.0 / 0.5) * 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(plant.effort_Nm(0), 2.0);
}

TEST(DampedInertiaPlant, DisabledDriveOnlyDamps) {
  DampedInertiaJoint j;
  j.inertia_kg_m2 = 0.1;
  j.damping_Nm_s_per_rad = 0.2;
  j.velocity_rad_s = 1.0;
  DampedInertiaPlant plant(1, j);
  ServoTarget t;
  t.command.kp_Nm_per_rad = 100;  // ignored while disabled
  t.command.position_rad = 5;
  for (int k = 0; k < 500; ++k) plant.step(&t, 0.001);
  // v(t) = v0 exp(-b t / I), q(t) = v0 I / b (1 - exp(-b t / I))
  EXPECT_NEAR(plant.velocity_rad_s(0), std::exp(-0.2 * 0.5 / 0.1), 1e-10);
  EXPECT_NEAR(plant.position_rad(0), 0.1 / 0.2 * (1 - std::exp(-0.2 * 0.5 / 0.1)), 1e-10);
  EXPECT_EQ(plant.effort_Nm(0), 0.0);
}
