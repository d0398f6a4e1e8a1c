// The NAO's constants from the data tables (no plant) against a built NaoPlant: the CAN rig's
// executor model and task get exactly what the in-process plant would have told them.
#include <gtest/gtest.h>

#include "lsps/sim/nao_constants.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {
namespace {

TEST(NaoConstants, TheTablesGiveThePlantsLimitsAndGains) {
  const NaoPlant plant;
  const NaoPlantConstants tables = constants_from_tables();
  EXPECT_EQ(tables.lower_rad, plant.lower_limits_rad());
  EXPECT_EQ(tables.upper_rad, plant.upper_limits_rad());
  EXPECT_EQ(tables.max_velocity_rad_s, plant.max_velocity_rad_s());
  EXPECT_EQ(tables.gains.kp_Nm_per_rad, plant.config().gains.kp_Nm_per_rad);
  EXPECT_EQ(tables.gains.kd_Nm_s_per_rad, plant.config().gains.kd_Nm_s_per_rad);
  const NaoPlantConstants measured = constants_of(plant);
  EXPECT_EQ(measured.lower_rad, tables.lower_rad);
  EXPECT_EQ(measured.upper_rad, tables.upper_rad);
  EXPECT_EQ(measured.max_velocity_rad_s, tables.max_velocity_rad_s);
  // Not a table value: kept by hand, so a changed plant must change the constant with it (1 nm:
  // the digits are the plant's own, to the last bit in the release build).
  EXPECT_NEAR(tables.standinit_head_m, plant.sensors().head_height_m, 1e-9);
  EXPECT_EQ(measured.standinit_head_m, plant.sensors().head_height_m);
}

TEST(NaoConstants, TheHeadHeightHoldsForTheControlPeriodsARigMayRun) {
  // The CAN rig's period comes from rt.control_rate_hz; the constant is the 10 ms plant's. The
  // header states how far other periods move it; check the claim at both ends of the range.
  for (double period_s : {0.002, 0.02}) {
    NaoPlantConfig config;
    config.control_period_s = period_s;
    const NaoPlant plant(config);
    EXPECT_NEAR(kSettledStandInitHeadHeight_m, plant.sensors().head_height_m, 4e-8) << period_s;
    EXPECT_EQ(constants_from_tables(config).lower_rad, plant.lower_limits_rad()) << period_s;
  }
}

TEST(NaoConstants, ABrokenDataFolderIsAClearError) {
  NaoPlantConfig config;
  config.data_dir = "/nonexistent/nao";
  EXPECT_THROW(constants_from_tables(config), std::runtime_error);
}

}  // namespace
}  // namespace lsps::sim
