// The experiment library: runs are deterministic per seed and independent of the thread count.
#include <gtest/gtest.h>

#include <filesystem>

#include "lsps/apps/experiments/figures.hpp"

namespace lsps::apps::experiments {
namespace {

TEST(Experiments, Fig3IsDeterministicAndThreadIndependent) {
  ArmConfig c = default_fig3_config();
  c.links = 6;
  c.iterations = 4;
  c.seeds = 2;
  c.algorithm.rollouts = 8;
  const std::string dir = testing::TempDir() + "/lsps_fig3_test";
  const std::vector<Algorithm> algs = {Algorithm::kPeppcerDiagonal, Algorithm::kPowerStatic, Algorithm::kCmaes};
  c.threads = 1;
  const Fig3Result a = run_fig3(c, algs, dir);
  c.threads = 2;
  const Fig3Result b = run_fig3(c, algs, dir);
  ASSERT_EQ(a.curves.size(), 3u);
  for (std::size_t i = 0; i < a.curves.size(); ++i) {
    EXPECT_EQ(a.curves[i].runs, b.curves[i].runs) << a.curves[i].name;
    EXPECT_EQ(a.curves[i].mean.size(), 5u);
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig3_curves.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig3_table.csv"));
}

// A learner whose batch is not the iteration's budget (CMA-ES at Hansen's λ) is compared at equal
// rollouts: value i is its mean after the last generation that ended within i · budget rollouts.
TEST(Experiments, HansenLambdaIsComparedAtEqualRollouts) {
  ArmConfig c = default_fig3_config();
  c.links = 6;
  c.iterations = 7;
  c.seeds = 1;
  c.threads = 1;
  c.algorithm.rollouts = 8;
  const std::string dir = testing::TempDir() + "/lsps_fig3_lambda_test";
  const Fig3Result r = run_fig3(c, {Algorithm::kCmaes}, dir);
  const std::vector<double>& curve = r.curves.front().runs.front();
  ASSERT_EQ(curve.size(), 8u);
  // N = 6 · 19 = 114: λ = 4 + ⌊3 ln 114⌋ = 18 rollouts; 8 per iteration → first update in iteration 3.
  EXPECT_EQ(curve[1], curve[0]);
  EXPECT_EQ(curve[2], curve[0]);
  EXPECT_NE(curve[3], curve[0]);
  // Generation k ends after 18k rollouts: 18 ≤ 24 (iteration 3), 36 ≤ 40 (5), 54 ≤ 56 (7).
  EXPECT_EQ(curve[4], curve[3]);
  EXPECT_NE(curve[5], curve[4]);
  EXPECT_EQ(curve[6], curve[5]);
  EXPECT_NE(curve[7], curve[6]);
}

TEST(Experiments, Fig4WritesItsBaselines) {
  ArmConfig c = default_fig4_config();
  c.links = 4;
  c.iterations = 3;
  c.seeds = 2;
  c.algorithm.rollouts = 8;
  const std::string dir = testing::TempDir() + "/lsps_fig4_test";
  const Fig4Result r = run_fig4(c, Algorithm::kPeppcerDiagonal, 2, 2, dir,
                                {Algorithm::kPowerAdaptive, Algorithm::kPowerStatic});
  ASSERT_EQ(r.points.size(), 2u);
  ASSERT_EQ(r.baselines.size(), 2u);
  EXPECT_EQ(r.baselines[0].short_name, "power_adaptive");
  EXPECT_GT(r.baselines[0].mean, 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig4_baselines.csv"));
}

}  // namespace
}  // namespace lsps::apps::experiments
