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

}  // namespace
}  // namespace lsps::apps::experiments
