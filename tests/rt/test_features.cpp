#include <gtest/gtest.h>

#include <cmath>

#include "lsps/rt/features.hpp"
#include "lsps_test/capacities.hpp"

using lsps::rt::FeatureSettings;
using lsps::rt::FeatureTable;
using lsps::rt::Status;
using Cap = lsps::rt::DefaultCapacity;

TEST(Features, PaperArmSettingsGiveNormalisedGaussians) {
  FeatureTable<Cap> table;
  FeatureSettings s;  // 19 features over 50 steps, width = centre spacing
  ASSERT_EQ(table.init(s), Status::kOk);
  EXPECT_EQ(table.features(), 19);
  EXPECT_EQ(table.steps(), 50);
  for (int t = 0; t < 50; ++t) {
    EXPECT_NEAR(table.row(t).sum(), 1.0, 1e-12);
    EXPECT_TRUE((table.row(t).array() > 0).all());
  }
  // Closed form at t = 0 (phase 0): g_k = exp(-0.5 (k spacing / spacing)^2) = exp(-k^2/2).
  double norm = 0;
  for (int k = 0; k < 19; ++k) norm += std::exp(-0.5 * k * k);
  for (int k = 0; k < 19; ++k) EXPECT_NEAR(table.row(0)(k), std::exp(-0.5 * k * k) / norm, 1e-14);
  // The first feature dominates at the start, the last at the end.
  Eigen::Index arg;
  table.row(0).maxCoeff(&arg);
  EXPECT_EQ(arg, 0);
  table.row(49).maxCoeff(&arg);
  EXPECT_EQ(arg, 18);
}

TEST(Features, UnnormalisedPeaksAreOneAtTheCentres) {
  FeatureTable<Cap> table;
  FeatureSettings s;
  s.features = 3;
  s.steps = 5;  // phases 0, .25, .5, .75, 1 ; centres 0, .5, 1
  s.normalise = false;
  s.width = 0.1;
  ASSERT_EQ(table.init(s), Status::kOk);
  EXPECT_DOUBLE_EQ(table.row(0)(0), 1.0);
  EXPECT_DOUBLE_EQ(table.row(2)(1), 1.0);
  EXPECT_DOUBLE_EQ(table.row(4)(2), 1.0);
  EXPECT_NEAR(table.row(1)(0), std::exp(-0.5 * 2.5 * 2.5), 1e-15);
}

TEST(Features, BadSettingsAreConfigurationErrors) {
  FeatureTable<lsps_test::SmallCap> table;
  FeatureSettings s;
  s.features = 9;  // capacity is 8
  s.steps = 10;
  EXPECT_EQ(table.init(s), Status::kExceedsCapacity);
  s.features = 4;
  s.steps = 65;  // capacity 64
  EXPECT_EQ(table.init(s), Status::kExceedsCapacity);
  s.steps = 1;
  EXPECT_EQ(table.init(s), Status::kInvalidSize);
  s.steps = 10;
  s.width = std::nan("");
  EXPECT_EQ(table.init(s), Status::kInvalidSetting);
  s.width = 0.2;
  s.first_centre = 1.0;
  s.last_centre = 0.0;
  EXPECT_EQ(table.init(s), Status::kInvalidSetting);
  s.first_centre = 0.0;
  s.last_centre = 1.0;
  s.width = 1e-200;  // every Gaussian underflows between centres
  s.steps = 11;
  s.features = 2;
  EXPECT_EQ(table.init(s), Status::kInvalidSetting);
}
