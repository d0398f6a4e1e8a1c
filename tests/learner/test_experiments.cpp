// The experiment library: runs are deterministic per seed and independent of the thread count.
#include <gtest/gtest.h>

#include <filesystem>

#include "lsps/apps/circle_task.hpp"
#include "lsps/learner/experiments/episode_runner.hpp"
#include "lsps/learner/experiments/figures.hpp"
#include "lsps/learner/rt_bridge.hpp"

namespace lsps::learner::experiments {
namespace {

TEST(Experiments, Fig3IsDeterministicAndThreadIndependent) {
  ArmConfig c = default_fig3_config();
  c.make_task = lsps::apps::circle_task;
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

// Refuses every third update (as the EM does on a singular posterior system); otherwise moves
// its mean by a fixed step. Its policy stays as it was on a refusal (the Learner contract).
class FailsEveryThirdUpdate final : public learner::Learner {
 public:
  FailsEveryThirdUpdate(int joints, int features) : mean_(Eigen::MatrixXd::Zero(joints, features)) {}
  learner::Result propose(rt::Rng& rng, learner::EpisodeParams& out) override {
    if (!rt::ok(out.resize({static_cast<int>(mean_.rows()), static_cast<int>(mean_.cols()), 0})))
      return learner::Result::failure("size");
    out.theta = mean_;
    out.theta(0, 0) += 0.01 * rng.normal();
    return learner::Result::success();
  }
  learner::Result update(const learner::RolloutBatch& batch) override {
    ++calls_;
    if (batch.empty()) return learner::Result::failure("empty");
    if (calls_ % 3 == 0) return learner::Result::failure("E-step: singular posterior system");
    mean_.array() += 0.01;
    ++version_;
    return learner::Result::success();
  }
  Eigen::MatrixXd mean_theta() const override { return mean_; }
  int rollouts_per_update() const override { return 4; }
  std::string name() const override { return "fails every third update"; }
  std::uint64_t version() const override { return version_; }

 private:
  Eigen::MatrixXd mean_;
  int calls_ = 0;
  std::uint64_t version_ = 0;
};

TEST(Experiments, AFailedUpdateKeepsThePolicyAndTheRunGoesOn) {
  const int links = 4, steps = 10, features = 5, iterations = 9;
  const OfflineTask task = lsps::apps::circle_task(links, steps);
  rt::FeatureSettings fs;
  fs.features = features;
  fs.steps = steps;
  rt::FeatureTable<learner::Cap> table;
  ASSERT_TRUE(rt::ok(table.init(fs)));
  const Eigen::MatrixXd phi = learner::feature_matrix(table);
  FailsEveryThirdUpdate l(links, features);
  rt::Rng rng(1);
  RunStats stats;
  const std::vector<double> curve = run_learning(l, task, phi, rng, iterations, 0, &stats);
  ASSERT_EQ(curve.size(), static_cast<std::size_t>(iterations + 1));  // every iteration ran
  EXPECT_EQ(stats.update_failures, 3);
  EXPECT_EQ(l.version(), 6u);
  EXPECT_NE(stats.first_failure.find("update 3: E-step: singular posterior system"), std::string::npos)
      << stats.first_failure;
  // After a refused update the mean policy, and so the metric, is the one before it.
  for (int it : {3, 6, 9}) EXPECT_EQ(curve[static_cast<std::size_t>(it)], curve[static_cast<std::size_t>(it - 1)]) << it;
  EXPECT_NE(curve[2], curve[1]);
}

TEST(Experiments, Fig4WithArdReportsTheEffectiveLatentDimension) {
  ArmConfig c = default_fig4_config();
  c.make_task = lsps::apps::circle_task;
  c.links = 6;
  c.iterations = 6;
  c.seeds = 2;
  c.algorithm.rollouts = 8;
  c.algorithm.ard = true;
  const std::string dir = testing::TempDir() + "/lsps_fig4_ard_test";
  const Fig4Result r = run_fig4(c, Algorithm::kPeppcerDiagonal, 5, 5, dir, {}, 5);
  ASSERT_EQ(r.points.size(), 1u);
  EXPECT_EQ(r.points[0].latent, 5);
  EXPECT_GE(r.points[0].effective_latent_min, 0);
  EXPECT_LE(r.points[0].effective_latent_max, 5);
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig4.csv"));
}

// A learner whose batch is not the iteration's budget (CMA-ES at Hansen's λ) is compared at equal
// rollouts: value i is its mean after the last generation that ended within i · budget rollouts.
TEST(Experiments, HansenLambdaIsComparedAtEqualRollouts) {
  ArmConfig c = default_fig3_config();
  c.make_task = lsps::apps::circle_task;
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
  c.make_task = lsps::apps::circle_task;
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
}  // namespace lsps::learner::experiments
