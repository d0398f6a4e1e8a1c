// nao-stand through the whole RT path: the Simbody NAO in its own thread behind a lockstep
// JointBus, the executor in increment mode from StandInit, the one-leg-stand reward at the end.
// Short episodes keep it fast; the checks are physics and bookkeeping, not learning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/apps/commands.hpp"
#include "lsps/learner/store/rollout_log.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/sim/nao_joints.hpp"
#include "lsps/sim/one_leg_stand.hpp"

namespace fs = std::filesystem;
using namespace lsps::apps;
using namespace lsps::learner;
using namespace lsps::learner::store;

namespace {

Settings nao_settings(const fs::path& out) {
  Settings s;
  s.run.task = "nao-stand";
  s.run.algorithm = "peppcer-diag";
  s.run.iterations = 1;
  s.run.rollouts_per_iteration = 3;
  s.run.output = out.string();
  s.policy.features = 4;
  s.policy.latent = 2;
  s.policy.initial_variance = 1e-6;
  s.policy.w_scale = 0.001;
  s.learner.weighting = "return";
  s.nao.episode_s = 0.3;
  s.rt.bus_timeout_s = 5.0;  // the lockstep wall-clock deadline per step (ASan on a loaded machine)
  return s;
}

// A fresh folder for one test's run (removed first), named by `tag` and the process id.
fs::path fresh_dir(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / ("lsps_nao_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// A quiet `lsps train` of the tiny run above into `out`.
TrainOptions tiny_train(const fs::path& out) {
  TrainOptions o;
  o.settings = nao_settings(out);
  o.quiet = true;
  return o;
}

// The offline runner (sim::OneLegStandRunner: its own executor and plant, no RT loop) of the tiny
// runs above (T = 30, 4 features), holding `hold_steps` ticks with the reward's hold share.
lsps::sim::OneLegStandRunner tiny_runner(int hold_steps, double hold_mean_share) {
  lsps::sim::OneLegStandSettings ols;
  ols.steps = 30;
  ols.features = 4;
  ols.hold_steps = hold_steps;
  ols.hold_mean_share = hold_mean_share;
  return lsps::sim::OneLegStandRunner(ols);
}

// Each logged reward is `same`'s for its episode's Θ; returns how many differ from `other`'s (the
// setting under test changed them).
int expect_rewards_of(const RolloutLogScan& scan, lsps::sim::OneLegStandRunner& same,
                      lsps::sim::OneLegStandRunner& other) {
  int changed = 0;
  for (const LoggedEpisode& e : scan.episodes) {
    EXPECT_NEAR(same.run(e.theta).reward, e.terminal_reward, 1e-9 * e.terminal_reward) << e.episode_id;
    changed += std::abs(other.run(e.theta).reward - e.terminal_reward) > 1e-6 * e.terminal_reward;
  }
  return changed;
}

// lsps play of a run folder's policy, with its settings.toml, ends as the run's last episode did.
void expect_play_repeats_the_last_episode(const fs::path& run, const RolloutLogScan& scan) {
  PlayOptions po;
  po.settings = load_settings_file(run / "settings.toml");
  po.policy = run / "policy.lsps";
  const PlayReport r = play(po);
  ASSERT_EQ(r.returns.size(), 1u);
  EXPECT_EQ(r.returns[0], scan.episodes.back().total_return());
}

}  // namespace

TEST(NaoStand, TrainsThroughTheRtLoopOnTheSimulatedPlantWithoutRtAllocations) {
  {  // the one plant bus (sim::PlantBus)
    const fs::path dir = fs::temp_directory_path() / ("lsps_nao_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    TrainOptions o;
    o.settings = nao_settings(dir);
    o.quiet = true;
    const RunSummary sum = train(o);
    EXPECT_TRUE(sum.finished);
    EXPECT_EQ(sum.rt.rt_heap_allocations, 0u);  // Simbody allocates, but on the plant's thread
    EXPECT_EQ(sum.rt.bus_timeouts, 0u);
    EXPECT_EQ(sum.rt.episodes_completed, 5u);  // eval, 3 samples, eval
    const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
    ASSERT_EQ(scan.episodes.size(), 5u);
    const LoggedEpisode& first = scan.episodes[0];  // the mean policy: Θ = 0, hold StandInit
    ASSERT_EQ(first.kind, EpisodeKind::kEvaluation);
    EXPECT_EQ(first.q_cmd_rad.rows(), 30);
    for (int j = 0; j < 25; ++j) EXPECT_EQ(first.q_cmd_rad(29, j), lsps::sim::kStandInit[static_cast<std::size_t>(j)]);
    // Standing still: the head stays at the StandInit height, both feet on the floor.
    EXPECT_NEAR(first.metric("head_fraction"), 1.0, 0.01);
    EXPECT_LT(first.metric("right_foot_min_m"), 0.005);
    EXPECT_GT(first.metric("head_height_m"), 0.40);
    EXPECT_LT(first.metric("head_height_m"), 0.47);
    // The measured joints follow the commands (servo tracking within a few degrees at StandInit).
    EXPECT_LT((first.q_meas_rad.row(29) - first.q_cmd_rad.row(29)).cwiseAbs().maxCoeff(), 0.1);
    // The terminal reward is the task's R <= 1 and positive.
    EXPECT_GT(first.terminal_reward, 0.0);
    EXPECT_LE(first.terminal_reward, 1.0);
    // Samples explore: their Θ differ from the mean and from each other.
    EXPECT_GT(scan.episodes[1].theta.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT((scan.episodes[1].theta - scan.episodes[2].theta).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(NaoStand, SimulatedRunsAreBitReproducibleAndPlayMatchesTheLastEvaluation) {
  const fs::path base = fs::temp_directory_path() / ("lsps_nao_repro_" + std::to_string(::getpid()));
  fs::remove_all(base);
  for (const char* name : {"a", "b"}) {
    TrainOptions o;
    o.settings = nao_settings(base / name);
    o.quiet = true;
    train(o);
  }
  EXPECT_EQ(read_whole_file(base / "a" / "policy.lsps"), read_whole_file(base / "b" / "policy.lsps"));
  const RolloutLogScan a = scan_rollout_log(base / "a" / "rollouts.lsrl");
  const RolloutLogScan b = scan_rollout_log(base / "b" / "rollouts.lsrl");
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  // Row 0 of q_meas is measured in the tick the episode began, before the plant's reset to the
  // saved StandInit state (it depends on how long the executor held); every later row is the
  // episode's own, and must be bit-identical.
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    const auto& qa = a.episodes[i].q_meas_rad;
    const auto& qb = b.episodes[i].q_meas_rad;
    ASSERT_EQ(qa.rows(), qb.rows());
    EXPECT_EQ(qa.bottomRows(qa.rows() - 1), qb.bottomRows(qb.rows() - 1)) << "episode " << i;
    EXPECT_EQ(a.episodes[i].terminal_reward, b.episodes[i].terminal_reward) << "episode " << i;
    EXPECT_EQ(a.episodes[i].metrics, b.episodes[i].metrics) << "episode " << i;
  }
  PlayOptions po;
  po.settings = load_settings_file(base / "a" / "settings.toml");
  po.policy = base / "a" / "policy.lsps";
  const PlayReport r = play(po);
  ASSERT_EQ(r.returns.size(), 1u);
  EXPECT_EQ(r.returns[0], a.episodes.back().total_return());
  EXPECT_EQ(r.rt.rt_heap_allocations, 0u);
}

// The reward's settings reach the task: with nao.head_max_m below the standing head (0.40 m against
// StandInit's 0.445 m), the head term is clipped there, so the standing robot's reward is
// exp(β (rf − rf_max) − γ lf), recomputed here from the logged heights with the task's defaults.
TEST(NaoStand, TheHeadClipSettingReachesTheReward) {
  const fs::path dir = fresh_dir("hclip");
  TrainOptions o = tiny_train(dir);
  o.settings.nao.head_max_m = 0.40;
  ASSERT_TRUE(train(o).finished);
  const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
  ASSERT_FALSE(scan.episodes.empty());
  const LoggedEpisode& first = scan.episodes[0];
  ASSERT_GT(first.metric("head_height_m"), 0.42);  // standing: above the clip
  const double beta = 50.0, gamma = 50.0, rf_max = 0.08;
  const double rf = std::min(std::max(first.metric("right_foot_m"), 0.0), rf_max);
  const double lf = std::max(first.metric("left_foot_m"), 0.0);
  EXPECT_NEAR(first.terminal_reward, std::exp(beta * (rf - rf_max) - gamma * lf), 1e-12);
  fs::remove_all(dir);
}

// nao.head_low_m and nao.alpha_low reach the reward: with the bar above the standing head (0.50 m),
// every episode pays alpha_low per metre below it, and each logged reward equals the closed form
// recomputed from its logged heights with the task's other defaults.
TEST(NaoStand, TheLowHeadSettingsReachTheReward) {
  const fs::path dir = fresh_dir("hlow");
  TrainOptions o = tiny_train(dir);
  o.settings.nao.head_low_m = 0.50;
  o.settings.nao.alpha_low = 40.0;
  ASSERT_TRUE(train(o).finished);
  const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
  ASSERT_FALSE(scan.episodes.empty());
  const double alpha = 30.0, beta = 50.0, gamma = 50.0, rf_max = 0.08, h_max = 0.46;
  for (const LoggedEpisode& e : scan.episodes) {
    const double h = std::max(e.metric("head_height_m"), 0.0);
    ASSERT_LT(h, 0.50);
    const double rf = std::min(std::max(e.metric("right_foot_m"), 0.0), rf_max);
    const double lf = std::max(e.metric("left_foot_m"), 0.0);
    const double expect = std::exp(alpha * (std::min(h, h_max) - h_max) - 40.0 * (0.50 - h) + beta * (rf - rf_max) -
                                   gamma * lf);
    EXPECT_NEAR(e.terminal_reward, expect, 1e-12 * std::max(expect, 1e-300)) << e.episode_id;
  }
  fs::remove_all(dir);
}

// nao.hold_s through lsps train and play: every episode runs its T actions and then holds the last
// command for hold_s (20 periods) before the reward. The logged actions are the run without the
// hold's, each reward is the offline runner's with the same hold (and not, for some, without it),
// and play of the run's policy ends as the run's last evaluation did (play reads the hold from the
// run's settings.toml).
TEST(NaoStand, TheHoldSettingHoldsEveryEpisodeBeforeItsRewardThroughTrainAndPlay) {
  const fs::path base = fs::temp_directory_path() / ("lsps_nao_hold_" + std::to_string(::getpid()));
  fs::remove_all(base);
  TrainOptions o;
  o.settings = nao_settings(base / "none");
  o.quiet = true;
  const RunSummary none = train(o);
  o.settings = nao_settings(base / "held");
  o.settings.nao.hold_s = 0.2;
  const RunSummary held = train(o);
  ASSERT_TRUE(none.finished && held.finished);
  EXPECT_EQ(held.rt.rt_heap_allocations, 0u);
  ASSERT_EQ(none.rt.episodes_completed, 5u);
  ASSERT_EQ(held.rt.episodes_completed, 5u);
  const RolloutLogScan a = scan_rollout_log(base / "none" / "rollouts.lsrl");
  const RolloutLogScan b = scan_rollout_log(base / "held" / "rollouts.lsrl");
  ASSERT_EQ(a.episodes.size(), 5u);
  ASSERT_EQ(b.episodes.size(), 5u);
  // Before the update (the first evaluation and the 3 samples) the two runs send the same Θ: the
  // same actions, recorded alike (T rows; the hold is not recorded).
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(a.episodes[i].theta, b.episodes[i].theta) << "episode " << i;
    EXPECT_EQ(a.episodes[i].q_cmd_rad, b.episodes[i].q_cmd_rad) << "episode " << i;
  }
  // The offline runner with the same hold gives each logged reward.
  lsps::sim::OneLegStandRunner runner = tiny_runner(20, 0.0), at_once = tiny_runner(0, 0.0);
  EXPECT_GT(expect_rewards_of(b, runner, at_once), 0) << "the hold changed no reward: the test would pass without it";
  EXPECT_EQ(load_settings_file(base / "held" / "settings.toml").nao.hold_s, 0.2);
  expect_play_repeats_the_last_episode(base / "held", b);
  fs::remove_all(base);
}

// nao.hold_mean_share through lsps train and play: with it at 1 each logged reward is the offline
// runner's with the same hold and share (R's mean over the hold), some differ from R at the hold's
// end alone (the share acts on the RT loop's task, not only offline), and play of the policy ends
// as the run's last evaluation did (play reads the share from the run's settings.toml).
TEST(NaoStand, TheHoldMeanShareReachesTheRunsTaskThroughTrainAndPlay) {
  const fs::path base = fresh_dir("hold_mean");
  TrainOptions o = tiny_train(base);
  o.settings.nao.hold_s = 0.2;
  o.settings.nao.hold_mean_share = 1.0;
  const RunSummary run = train(o);
  ASSERT_TRUE(run.finished);
  EXPECT_EQ(run.rt.rt_heap_allocations, 0u);
  const RolloutLogScan scan = scan_rollout_log(base / "rollouts.lsrl");
  ASSERT_EQ(scan.episodes.size(), 5u);
  lsps::sim::OneLegStandRunner mean_over_hold = tiny_runner(20, 1.0), at_hold_end = tiny_runner(20, 0.0);
  EXPECT_GT(expect_rewards_of(scan, mean_over_hold, at_hold_end), 0)
      << "the share changed no reward: the test would pass without it";
  EXPECT_EQ(load_settings_file(base / "settings.toml").nao.hold_mean_share, 1.0);
  expect_play_repeats_the_last_episode(base, scan);
  fs::remove_all(base);
}

// nao.load_share_weight through lsps train and play: each logged reward is the offline runner's
// with the same term (from the plant's sole forces), some differ from eq. 25 alone (the term acts
// on the RT loop's task), and play reads the weight from the run's settings.toml.
TEST(NaoStand, TheLoadShareWeightReachesTheRunsTaskThroughTrainAndPlay) {
  const fs::path base = fresh_dir("load_share");
  TrainOptions o = tiny_train(base);
  o.settings.nao.load_share_weight = 5.0;
  const RunSummary run = train(o);
  ASSERT_TRUE(run.finished);
  EXPECT_EQ(run.rt.rt_heap_allocations, 0u);
  const RolloutLogScan scan = scan_rollout_log(base / "rollouts.lsrl");
  ASSERT_EQ(scan.episodes.size(), 5u);
  lsps::sim::OneLegStandSettings ols;
  ols.steps = 30;
  ols.features = 4;
  ols.reward.load_share_weight = 5.0;
  lsps::sim::OneLegStandRunner with_term(ols), without = tiny_runner(0, 0.0);
  EXPECT_GT(expect_rewards_of(scan, with_term, without), 0) << "the term changed no reward: the test would pass without it";
  EXPECT_EQ(load_settings_file(base / "settings.toml").nao.load_share_weight, 5.0);
  expect_play_repeats_the_last_episode(base, scan);
  fs::remove_all(base);
}

// policy.initial_synergy = "lateral-sway" reaches the samples of `lsps train`: with the synergy's
// column 10× the noise's σ, the first batch's Θ in the four roll joints lies along kLateralSway
// (without it those four would spread over all their directions about equally).
TEST(NaoStand, TheLateralSwaySynergyShapesTheFirstBatchThroughTrain) {
  const fs::path base = fresh_dir("sway");
  TrainOptions o = tiny_train(base);
  o.settings.policy.initial_synergy = "lateral-sway";
  o.settings.policy.synergy_scale = 0.01;
  const RunSummary run = train(o);
  ASSERT_TRUE(run.finished);
  EXPECT_EQ(run.rt.rt_heap_allocations, 0u);
  const RolloutLogScan scan = scan_rollout_log(base / "rollouts.lsrl");
  ASSERT_GE(scan.episodes.size(), 3u);
  using namespace lsps::sim;
  const int rolls[4] = {kLHipRoll, kRHipRoll, kLAnkleRoll, kRAnkleRoll};
  double along = 0.0, across = 0.0;
  int samples = 0;
  for (const LoggedEpisode& e : scan.episodes) {
    if (e.kind != EpisodeKind::kSample || e.iteration != 0) continue;  // the first batch: about M = 0
    ++samples;
    const Eigen::MatrixXd& theta = e.theta;
    for (Eigen::Index k = 0; k < theta.cols(); ++k) {
      Eigen::Vector4d v, u;
      for (int i = 0; i < 4; ++i) {
        v[i] = theta(rolls[i], k);
        u[i] = kLateralSway[rolls[i]] / 2.0;
      }
      along += std::pow(v.dot(u), 2);
      across += (v - v.dot(u) * u).squaredNorm();
    }
  }
  EXPECT_EQ(samples, 3);
  // Along: (0.01 z)² per feature; across: 3 directions × (σ² + W's random column²) = 6e-6, so
  // about 17 to 1 in expectation; without the synergy it is 1 to 3.
  EXPECT_GT(along, 10.0 * across);
  EXPECT_EQ(load_settings_file(base / "settings.toml").policy.initial_synergy, "lateral-sway");
  fs::remove_all(base);
}
