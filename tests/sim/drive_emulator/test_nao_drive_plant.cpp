// Plant "nao" (sim/drive_emulator/src/nao_drive_plant.cpp) against a sim::NaoPlant driven directly
// with the same commands: the adapter passes targets, states and sensors through unchanged, a
// disabled drive is limp (the robot collapses), reset returns to StandInit, and bad options are refused.
#include <gtest/gtest.h>

#include <string>

#include "lsps/sim/drive_emulator/plant_factory.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace sim = lsps::sim;

namespace {
sim::PlantOptions nao_options() {
  sim::PlantOptions o;
  o.joints = sim::kNaoJoints;
  o.dt_s = 0.01;
  return o;
}
}  // namespace

TEST(NaoDrivePlant, MatchesNaoPlantDrivenDirectly) {
  std::string error;
  auto plant = sim::make_plant("nao", nao_options(), error);
  ASSERT_NE(plant, nullptr) << error;
  sim::NaoPlant direct;
  const lsps::hal::JointCommand hold = direct.hold_command(sim::kStandInit);
  sim::ServoTarget targets[sim::kNaoJoints];
  for (int j = 0; j < sim::kNaoJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    targets[j] = sim::ServoTarget{hold.joint[k], -18.0, 18.0, true};
  }
  targets[sim::kRKneePitch].command.position_rad += 0.2;  // something moves
  lsps::hal::JointCommand cmd = hold;
  cmd.joint[sim::kRKneePitch].position_rad += 0.2;
  for (int step = 0; step < 30; ++step) {
    plant->step(targets, 0.01);
    direct.step(cmd);
  }
  lsps::hal::JointState s;
  direct.read(s);
  for (int j = 0; j < sim::kNaoJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    EXPECT_EQ(plant->position_rad(j), s.position_rad[k]) << j;
    EXPECT_EQ(plant->velocity_rad_s(j), s.velocity_rad_s[k]) << j;
    EXPECT_EQ(plant->effort_Nm(j), s.effort_Nm[k]) << j;
  }
  lsps::sim::sensor::Readings r;
  ASSERT_TRUE(plant->sensor_readings(r));
  EXPECT_EQ(r.head_height_m, direct.sensors().head_height_m);
  EXPECT_EQ(r.right_sole_mean_m, direct.sensors().right_foot_mean_height_m);
  EXPECT_EQ(r.left_sole_min_m, direct.sensors().left_foot_height_m);
  EXPECT_EQ(r.com_height_m, direct.sensors().com_m[2]);
  EXPECT_EQ(r.right_sole_force_N, direct.sensors().right_sole_force_N);

  ASSERT_TRUE(plant->reset());
  direct.reset();
  ASSERT_TRUE(plant->sensor_readings(r));
  EXPECT_EQ(r.head_height_m, direct.sensors().head_height_m);
  EXPECT_NEAR(r.head_height_m, 0.445, 0.005);  // settled StandInit
}

TEST(NaoDrivePlant, DisabledDrivesAreLimp) {
  std::string error;
  auto plant = sim::make_plant("nao", nao_options(), error);
  ASSERT_NE(plant, nullptr) << error;
  lsps::sim::sensor::Readings r;
  ASSERT_TRUE(plant->sensor_readings(r));
  const double head0 = r.head_height_m;
  sim::ServoTarget targets[sim::kNaoJoints];  // default: disabled (no torque)
  for (int step = 0; step < 150; ++step) plant->step(targets, 0.01);
  ASSERT_TRUE(plant->sensor_readings(r));
  EXPECT_LT(r.head_height_m, 0.5 * head0);
}

TEST(NaoDrivePlant, RefusesWrongJointCountAndPeriod) {
  std::string error;
  sim::PlantOptions o = nao_options();
  o.joints = 24;
  EXPECT_EQ(sim::make_plant("nao", o, error), nullptr);
  EXPECT_NE(error.find("25"), std::string::npos) << error;
  o = nao_options();
  o.dt_s = 0.003;
  EXPECT_EQ(sim::make_plant("nao", o, error), nullptr);
  o = nao_options();
  o.model_file = "/nonexistent/nao-data";
  EXPECT_EQ(sim::make_plant("nao", o, error), nullptr);
  EXPECT_FALSE(error.empty());
}
