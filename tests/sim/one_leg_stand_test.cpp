// The one-leg-stand reward and the offline runners.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "lsps/rt/rng.hpp"
#include "lsps/sim/one_leg_stand.hpp"

namespace lsps::sim {
namespace {

TEST(OneLegStandReward, IsOneAtTheBestReachableValuesAndBelowElsewhere) {
  OneLegStandReward r;
  EXPECT_NEAR(r(r.head_max_m, r.right_foot_max_m, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(r(1.0, 1.0, -0.01), 1.0, 1e-12);  // clipped: never above 1
  // Closed form at a standing robot: exp(α(h − h_max) − β rf_max).
  EXPECT_NEAR(r(0.44, 0.0, 0.0), std::exp(30.0 * (0.44 - 0.46) - 50.0 * 0.08), 1e-12);
  EXPECT_LT(r(0.44, 0.05, 0.0), r(0.44, 0.06, 0.0));
  EXPECT_LT(r(0.44, 0.05, 0.01), r(0.44, 0.05, 0.0));
  EXPECT_LT(r(0.10, 0.08, 0.0), r(0.44, 0.0, 0.0));  // falling with the foot up is worse than standing
  EXPECT_TRUE(std::isnan(r(std::nan(""), 0.0, 0.0)));
}

// head_low_m / alpha_low_per_m: above head_low the reward is the default's exactly; below it each
// metre costs alpha_low more, in closed form; R stays <= 1, and a crouch that lifts the foot higher
// no longer pays (it does under the single slope).
TEST(OneLegStandReward, TheLowHeadTermMakesACrouchBelowTheBarCostMore) {
  OneLegStandReward one_slope;
  one_slope.alpha_per_m = 60.0;
  one_slope.right_foot_max_m = 0.12;
  OneLegStandReward two_slope = one_slope;
  two_slope.head_low_m = 0.42;
  two_slope.alpha_low_per_m = 200.0;
  EXPECT_EQ(two_slope(0.43, 0.05, 0.0), one_slope(0.43, 0.05, 0.0));  // above the bar: unchanged
  EXPECT_EQ(two_slope(0.42, 0.05, 0.0), one_slope(0.42, 0.05, 0.0));
  const double lambda = 60.0 * 0.46 + 50.0 * 0.12;
  EXPECT_NEAR(two_slope(0.41, 0.05, 0.0), std::exp(60.0 * 0.41 - 200.0 * 0.01 + 50.0 * 0.05 - lambda), 1e-12);
  EXPECT_NEAR(two_slope(-0.1, 0.0, 0.0), std::exp(-200.0 * 0.42 - lambda), 1e-300);  // h clipped at 0 in both terms
  EXPECT_LE(two_slope(1.0, 1.0, 0.0), 1.0);
  // Standing at 0.43 with 7 cm of lift against crouching to 0.415 for 9 cm: 1.5 cm of head costs
  // 60 x 0.015 = 0.9, 2 cm of lift buys 1.0; below the bar the 0.5 cm costs 200 x 0.005 = 1.0 more.
  EXPECT_GT(one_slope(0.415, 0.09, 0.0), one_slope(0.43, 0.07, 0.0));
  EXPECT_LT(two_slope(0.415, 0.09, 0.0), two_slope(0.43, 0.07, 0.0));
}

TEST(OneLegStandReward, TheLowestCornerShareMakesATiltedSolePayLess) {
  NaoSensors tilted;  // heel up: corners mean 12 cm, lowest 5 cm
  tilted.head_height_m = 0.44;
  tilted.right_foot_mean_height_m = 0.12;
  tilted.right_foot_height_m = 0.05;
  NaoSensors flat = tilted;  // the whole sole at 9 cm: a lower mean, a higher lowest corner
  flat.right_foot_mean_height_m = 0.09;
  flat.right_foot_height_m = 0.09;
  OneLegStandReward mean_only;
  mean_only.right_foot_max_m = 0.12;
  EXPECT_DOUBLE_EQ(mean_only.right_foot_m(tilted), 0.12);
  EXPECT_GT(mean_only(tilted), mean_only(flat));  // the default pays for the tilt
  OneLegStandReward blended = mean_only;
  blended.right_foot_lowest_share = 0.5;
  EXPECT_DOUBLE_EQ(blended.right_foot_m(tilted), 0.085);
  EXPECT_DOUBLE_EQ(blended.right_foot_m(flat), 0.09);
  EXPECT_LT(blended(tilted), blended(flat));
  // Closed form: exp(α(h − h_max) + β(rf − rf_max)).
  EXPECT_NEAR(blended(flat), std::exp(30.0 * (0.44 - 0.46) + 50.0 * (0.09 - 0.12)), 1e-12);
  // A sole that sinks into the floor (negative lowest corner) counts as 0, not below.
  NaoSensors pressed = tilted;
  pressed.right_foot_mean_height_m = 0.01;
  pressed.right_foot_height_m = -0.001;
  EXPECT_DOUBLE_EQ(blended.right_foot_m(pressed), 0.005);
}

// load_share_weight w: R = eq. 25 × exp(w (s_L − 1)) in closed form, s_L = F_L / (F_L + F_R); a
// one-leg stand on the left foot (F_R = 0) scores exactly as eq. 25; both feet off the floor counts
// as s_L = 0; a non-finite force is NaN (rejected) only when the term is on; w = 0 ignores forces.
TEST(OneLegStandReward, TheLoadShareTermSeesTheWeightShiftAndLeavesAOneLegStandAsEq25) {
  OneLegStandReward eq25;
  eq25.right_foot_max_m = 0.12;
  OneLegStandReward loaded = eq25;
  loaded.load_share_weight = 5.0;
  NaoSensors both;  // both feet down, 30 N on the left, 10 N on the right
  both.head_height_m = 0.44;
  both.left_sole_force_N = 30.0;
  both.right_sole_force_N = 10.0;
  EXPECT_DOUBLE_EQ(OneLegStandReward::left_load_share(both), 0.75);
  const double at_eq25 = std::exp(30.0 * (0.44 - 0.46) - 50.0 * 0.12);
  EXPECT_NEAR(eq25(both), at_eq25, 1e-15);
  EXPECT_NEAR(loaded(both), at_eq25 * std::exp(5.0 * (0.75 - 1.0)), 1e-15);
  NaoSensors over_left = both;  // the weight shifted further over the left foot pays more
  over_left.left_sole_force_N = 38.0;
  over_left.right_sole_force_N = 2.0;
  EXPECT_GT(loaded(over_left), loaded(both));
  EXPECT_EQ(eq25(over_left), eq25(both));  // eq. 25 does not see the shift
  NaoSensors stand = both;  // the right foot 6 cm up: all the load on the left sole
  stand.right_foot_height_m = stand.right_foot_mean_height_m = 0.06;
  stand.left_sole_force_N = 40.0;
  stand.right_sole_force_N = 0.0;
  EXPECT_EQ(loaded(stand), eq25(stand));
  NaoSensors airborne = both;
  airborne.left_sole_force_N = airborne.right_sole_force_N = 0.0;
  EXPECT_EQ(OneLegStandReward::left_load_share(airborne), 0.0);
  EXPECT_NEAR(loaded(airborne), eq25(airborne) * std::exp(-5.0), 1e-18);
  NaoSensors broken = both;
  broken.right_sole_force_N = std::nan("");
  EXPECT_TRUE(std::isnan(loaded(broken)));
  EXPECT_EQ(eq25(broken), eq25(both));
  loaded.load_share_weight = 1000.0;  // R stays in [0, 1] however large w is
  EXPECT_GE(loaded(both), 0.0);
  EXPECT_LE(loaded(stand), 1.0);
}

TEST(OneLegStandRunner, ZeroPolicyStandsStill) {
  OneLegStandRunner runner;
  NaoTheta theta = NaoTheta::Zero(kNaoJoints, runner.settings().features);
  const OneLegStandResult r = runner.run(theta);
  EXPECT_FALSE(r.fallen);
  EXPECT_NEAR(r.head_height_m, runner.standinit_head_height_m(), 0.003);
  EXPECT_LT(r.right_foot_m, 0.002);
  EXPECT_EQ(r.position_clamps, 0);
}

TEST(OneLegStandRunner, MeanIncrementsIntegrateToTheTargetPosture) {
  // Θ with one constant row: normalised features sum to 1 per step, so the knee target moves by
  // exactly Θ per step and the final knee angle tracks StandInit + T·Θ.
  OneLegStandRunner runner;
  const int T = runner.settings().steps;
  NaoTheta theta = NaoTheta::Zero(kNaoJoints, runner.settings().features);
  theta.row(kHeadYaw).setConstant(0.3 / T);
  runner.run(theta);
  EXPECT_NEAR(runner.plant().sensors().q_rad[kHeadYaw], 0.3, 0.02);
}

// A push into the ankles in the last of 10 features: the robot is still up when the actions end
// (it has only begun to tip) and on the floor after a 1 s hold.
NaoTheta push_in_the_last_feature() {
  NaoTheta push = NaoTheta::Zero(kNaoJoints, 10);
  push(kLAnklePitch, 9) = push(kRAnklePitch, 9) = 0.04;
  push(kLHipPitch, 9) = push(kRHipPitch, 9) = -0.04;
  return push;
}

// The preset's features (10 Gaussians of width 0.2), the last command held `hold_steps` ticks.
OneLegStandSettings preset_features(int hold_steps) {
  OneLegStandSettings s;
  s.features = 10;
  s.feature_width = 0.2;
  s.hold_steps = hold_steps;
  return s;
}

// A push into the ankles in the episode's last feature: at the episode's end the robot is still up
// (it has only begun to tip), and a hold of the last command shows where that goes: the floor.
// The hold runs in the executor (rt::ExecutorModel::hold_steps), on the same path as training.
TEST(OneLegStandRunner, AHoldAfterTheActionsScoresAPostureThatIsFallingAsFallen) {
  const NaoTheta push = push_in_the_last_feature();
  const OneLegStandSettings at_once = preset_features(0);
  const OneLegStandSettings held = preset_features(100);  // 1 s
  OneLegStandRunner a(at_once), b(held);
  const OneLegStandResult end = a.run(push), after_hold = b.run(push);
  EXPECT_FALSE(end.fallen);
  EXPECT_GT(end.head_height_m, 0.9 * a.standinit_head_height_m());
  EXPECT_TRUE(after_hold.fallen);
  EXPECT_LT(after_hold.head_height_m, 0.5 * b.standinit_head_height_m());
  EXPECT_LT(after_hold.reward, 1e-3 * end.reward);
  // The actions and their record are the same: the hold only adds ticks holding the last command.
  EXPECT_EQ(a.last_record().q_cmd_rad, b.last_record().q_cmd_rad);
  // The zero policy holds StandInit through the hold, as it does without.
  const OneLegStandResult still = b.run(NaoTheta::Zero(kNaoJoints, 10));
  EXPECT_FALSE(still.fallen);
  EXPECT_NEAR(still.head_height_m, b.standinit_head_height_m(), 0.003);
}

// OneLegStandSettings::hold_mean_share κ: the reward is (1 − κ)·R at the hold's end + κ·R's mean
// over the ticks from the last action's to the hold's end. Recomputed here from the plant's sensors
// tick by tick (the runner's observer sees them after each tick's plant period; the next tick's
// task reads those), for the push above, which falls during the hold, and the zero policy, which
// stands through it.
TEST(OneLegStandRunner, TheHoldMeanShareAveragesTheRewardOverTheHold) {
  const NaoTheta push = push_in_the_last_feature();
  const OneLegStandSettings held = preset_features(100);
  double push_at_end = 0.0, push_mean = 0.0;
  for (const double share : {0.0, 0.5, 1.0}) {
    OneLegStandSettings s = held;
    s.hold_mean_share = share;
    OneLegStandRunner runner(s);
    std::vector<double> window;  // R after the last action's tick and after each tick of the hold
    runner.set_observer([&](int t, const NaoPlant& p) {
      if (t >= s.steps - 1) window.push_back(s.reward(p.sensors()));
    });
    for (const NaoTheta& theta : {push, NaoTheta(NaoTheta::Zero(kNaoJoints, 10))}) {
      window.clear();
      const OneLegStandResult r = runner.run(theta);
      ASSERT_EQ(window.size(), static_cast<std::size_t>(s.hold_steps + 1));
      double sum = 0.0;
      for (const double w : window) sum += w;
      const double mean = sum / static_cast<double>(window.size());
      const double expect = (1.0 - share) * window.back() + share * mean;
      EXPECT_NEAR(r.reward, expect, 1e-12 * expect) << "share " << share;
      if (!theta.isZero() && share == 1.0) {
        push_at_end = window.back();
        push_mean = mean;
      }
    }
  }
  // The push tips late in the hold: the mean keeps the share of the reward it held, far above the
  // fallen end's (so the test would fail if the share were ignored).
  EXPECT_GT(push_mean, 100.0 * push_at_end);
  EXPECT_THROW(OneLegStandRunner([&] {
                 OneLegStandSettings bad = held;
                 bad.hold_mean_share = 1.5;
                 return bad;
               }()),
               std::invalid_argument);
}

// The load term through the runner, from the plant's own sole forces: the reward at the episode's
// end is eq. 25 of that tick's sensors times exp(w (F_L / (F_L + F_R) − 1)), computed here from the
// forces; at StandInit each sole carries about half of the weight (so the term is about e^(-w/2)).
TEST(OneLegStandRunner, TheLoadShareTermUsesThePlantsSoleForces) {
  OneLegStandSettings s;
  s.steps = 30;
  s.features = 4;
  s.reward.load_share_weight = 5.0;
  OneLegStandRunner runner(s);
  NaoSensors last{};
  runner.set_observer([&](int, const NaoPlant& p) { last = p.sensors(); });
  OneLegStandReward eq25 = s.reward;
  eq25.load_share_weight = 0.0;
  const OneLegStandResult r = runner.run(NaoTheta::Zero(kNaoJoints, s.features));
  const double total_N = last.left_sole_force_N + last.right_sole_force_N;
  ASSERT_GT(total_N, 0.0);
  const double share = last.left_sole_force_N / total_N;
  EXPECT_GT(share, 0.35);
  EXPECT_LT(share, 0.65);
  EXPECT_NEAR(r.reward, eq25(last) * std::exp(5.0 * (share - 1.0)), 1e-12 * r.reward);
  EXPECT_LT(r.reward, 0.5 * eq25(last));  // the term acted
}

TEST(OneLegStandPool, TwoWorkersGiveTheSameResultsAsOneRunner) {
  OneLegStandSettings settings;
  settings.steps = 60;
  OneLegStandPool pool(2, settings);
  OneLegStandRunner single(settings);
  rt::Rng rng(7);
  std::vector<NaoTheta> batch;
  for (int e = 0; e < 4; ++e) {
    NaoTheta t(kNaoJoints, settings.features);
    for (int j = 0; j < kNaoJoints; ++j)
      for (int k = 0; k < settings.features; ++k) t(j, k) = 0.002 * rng.normal();
    batch.push_back(t);
  }
  const auto results = pool.evaluate(batch);
  ASSERT_EQ(results.size(), batch.size());
  for (std::size_t e = 0; e < batch.size(); ++e)
    EXPECT_EQ(results[e].reward, single.run(batch[e]).reward) << "episode " << e;
}

}  // namespace
}  // namespace lsps::sim
