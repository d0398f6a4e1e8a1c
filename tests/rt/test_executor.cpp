// Executor behaviour: the action modes against an independent computation, clamping, non-finite
// rejection, rewards, learner-late holding, back-pressure, faults, parameter checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "lsps/rt/executor.hpp"
#include "lsps/rt/sampling.hpp"
#include "lsps_test/capacities.hpp"

namespace rt = lsps::rt;
using Cap = lsps_test::SmallCap;
using Exec = rt::Executor<Cap>;
using JV = Cap::JointVector;
using rt::Status;
using rt::TickStatus;

namespace {

// Reward = step index for steps, 100 at the end; optionally NaN at one step.
struct IndexReward {
  int nan_at = -1;
  double step_reward(int t, const JV&, const JV&) noexcept {
    return t == nan_at ? std::nan("") : static_cast<double>(t);
  }
  double terminal_reward(const JV&) noexcept { return 100.0; }
};

struct Fixture {
  rt::ExecutorModel<Cap> model;
  std::unique_ptr<Exec::ParamsChannel> params = std::make_unique<Exec::ParamsChannel>();
  std::unique_ptr<Exec::RolloutChannel> rollouts = std::make_unique<Exec::RolloutChannel>();
  std::unique_ptr<Exec> exec = std::make_unique<Exec>();
  IndexReward reward;
  JV q_meas, q_cmd;

  Fixture(int d, int p, int steps, rt::ActionMode mode, rt::ResetMode reset = rt::ResetMode::kJumpToStart) {
    rt::FeatureSettings fs;
    fs.features = p;
    fs.steps = steps;
    EXPECT_EQ(model.init({d, p, 1}, fs, 0.01), Status::kOk);
    model.action_mode = mode;
    model.reset_mode = reset;
    q_meas.setZero(d);
    q_cmd.setZero(d);
    EXPECT_EQ(exec->init(model, *params, *rollouts, q_meas), Status::kOk);
  }
  rt::EpisodeParams<Cap> episode(std::uint64_t id, double value) {
    rt::EpisodeParams<Cap> ep;
    ep.resize(model.size);
    ep.episode_id = id;
    ep.theta.setConstant(value);
    return ep;
  }
  // Plans a_t = Θ φ_t on this side, as a learner does, and queues the episode. The plan of a
  // non-finite Θ is refused and left empty, so the executor must reject it.
  bool push(rt::EpisodeParams<Cap> ep) {
    ep.plan_actions(model.features);
    return params->try_push(ep);
  }
  TickStatus tick(bool ok = true) { return exec->tick(q_meas, ok, reward, q_cmd); }
};

}  // namespace

TEST(Executor, AbsoluteModeCommandsThetaPhiAndRecordsEverything) {
  Fixture f(3, 4, 10, rt::ActionMode::kAbsolute);
  auto ep = f.episode(7, 0.0);
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 4; ++k) ep.theta(j, k) = 0.1 * j + 0.02 * k;
  ASSERT_TRUE(f.push(ep));
  EXPECT_EQ(f.tick(), TickStatus::kReturning);  // jump to start, then hold
  for (int t = 0; t < 10; ++t) {
    EXPECT_EQ(f.tick(), t == 0 ? TickStatus::kEpisodeStarted : TickStatus::kRunning);
    // Independent computation of a_t = Θ φ_t from the table row.
    for (int j = 0; j < 3; ++j) {
      double a = 0;
      for (int k = 0; k < 4; ++k) a += ep.theta(j, k) * f.model.features.row(t)(k);
      EXPECT_NEAR(f.q_cmd(j), a, 1e-15);
    }
    f.q_meas = f.q_cmd;  // an ideal plant
  }
  EXPECT_EQ(f.tick(), TickStatus::kEpisodeDone);
  auto* r = f.rollouts->try_peek();
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->completed);
  EXPECT_FALSE(r->aborted);
  EXPECT_EQ(r->episode_id, 7u);
  EXPECT_EQ(r->steps, 10);
  for (int t = 0; t < 10; ++t) EXPECT_DOUBLE_EQ(r->rewards(t), t);
  EXPECT_DOUBLE_EQ(r->terminal_reward, 100.0);
  EXPECT_DOUBLE_EQ(r->total_return(), 45.0 + 100.0);
  EXPECT_EQ(f.exec->counters().episodes_completed, 1u);
}

TEST(Executor, IncrementModeIntegratesActionsFromTheStartPosture) {
  Fixture f(2, 3, 8, rt::ActionMode::kIncrement);
  f.model.start_posture_rad << 0.5, -0.25;
  ASSERT_EQ(f.exec->init(f.model, *f.params, *f.rollouts, f.q_meas), Status::kOk);
  auto ep = f.episode(1, 0.01);
  ep.theta(1, 2) = -0.03;
  ASSERT_TRUE(f.push(ep));
  f.tick();
  double q0 = 0.5, q1 = -0.25;
  for (int t = 0; t < 8; ++t) {
    ASSERT_EQ(f.tick(), t == 0 ? TickStatus::kEpisodeStarted : TickStatus::kRunning);
    const auto phi = f.model.features.row(t);
    q0 += 0.01 * (phi(0) + phi(1) + phi(2));
    q1 += 0.01 * (phi(0) + phi(1)) - 0.03 * phi(2);
    EXPECT_NEAR(f.q_cmd(0), q0, 1e-14);
    EXPECT_NEAR(f.q_cmd(1), q1, 1e-14);
  }
}

TEST(Executor, ClampsToPositionAndVelocityLimitsAndCountsEachClamp) {
  Fixture f(2, 3, 5, rt::ActionMode::kAbsolute);
  f.model.position_max_rad << 0.3, 10.0;
  f.model.velocity_max_rad_s << 1000.0, 2.0;  // joint 1: at most 0.02 rad per 10 ms tick
  ASSERT_EQ(f.exec->init(f.model, *f.params, *f.rollouts, f.q_meas), Status::kOk);
  ASSERT_TRUE(f.push(f.episode(1, 1.0)));  // a_t = 1 rad on both joints
  f.tick();
  for (int t = 0; t < 5; ++t) {
    f.tick();
    EXPECT_DOUBLE_EQ(f.q_cmd(0), 0.3);                  // position clamp
    EXPECT_NEAR(f.q_cmd(1), 0.02 * (t + 1), 1e-15);     // rate limit
  }
  const auto& c = f.exec->counters();
  EXPECT_EQ(c.position_clamps, 5u);
  EXPECT_EQ(c.velocity_clamps, 5u);
  f.tick();
  EXPECT_EQ(f.rollouts->try_peek()->position_clamps, 5u);
}

TEST(Executor, NonFiniteActionsAreRejectedPerJointAndCounted) {
  // Unnormalised, wide Gaussians sum to > 1, so Θ = DBL_MAX overflows to +inf in Θ φ.
  rt::ExecutorModel<Cap> model;
  rt::FeatureSettings fs;
  fs.features = 4;
  fs.steps = 6;
  fs.normalise = false;
  fs.width = 10.0;
  ASSERT_EQ(model.init({2, 4, 1}, fs, 0.01), Status::kOk);
  model.reset_mode = rt::ResetMode::kJumpToStart;
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  auto exec = std::make_unique<Exec>();
  JV q = JV::Zero(2), cmd = JV::Zero(2);
  ASSERT_EQ(exec->init(model, *params, *rollouts, q), Status::kOk);
  rt::EpisodeParams<Cap> ep;
  ep.resize(model.size);
  ep.theta.row(0).setConstant(std::numeric_limits<double>::max());
  ep.theta.row(1).setConstant(0.1);
  ASSERT_EQ(ep.plan_actions(model.features), Status::kOk);  // Θ is finite; Θ φ is not
  ASSERT_TRUE(params->try_push(ep));
  rt::NoReward<Cap> none;
  exec->tick(q, true, none, cmd);
  for (int t = 0; t < 6; ++t) {
    exec->tick(q, true, none, cmd);
    EXPECT_TRUE(std::isfinite(cmd(0)));
    EXPECT_DOUBLE_EQ(cmd(0), 0.0);  // held
    EXPECT_GT(cmd(1), 0.0);         // the other joint still moves
  }
  EXPECT_EQ(exec->counters().nonfinite_actions, 6u);
}

TEST(Executor, NonFiniteRewardFlagsTheRolloutAndIsCounted) {
  Fixture f(2, 3, 5, rt::ActionMode::kAbsolute);
  f.reward.nan_at = 2;
  ASSERT_TRUE(f.push(f.episode(1, 0.1)));
  for (int i = 0; i < 7; ++i) f.tick();
  auto* r = f.rollouts->try_peek();
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->reward_nonfinite);
  EXPECT_EQ(f.exec->counters().nonfinite_rewards, 1u);
}

TEST(Executor, HoldsThePostureAndCountsLearnerLateWhenNothingIsQueued) {
  Fixture f(2, 3, 4, rt::ActionMode::kAbsolute);
  f.model.start_posture_rad << 0.2, -0.1;
  ASSERT_EQ(f.exec->init(f.model, *f.params, *f.rollouts, f.q_meas), Status::kOk);
  f.tick();  // jump to start
  for (int i = 0; i < 25; ++i) {
    EXPECT_EQ(f.tick(), TickStatus::kHolding);
    EXPECT_DOUBLE_EQ(f.q_cmd(0), 0.2);
    EXPECT_DOUBLE_EQ(f.q_cmd(1), -0.1);
  }
  EXPECT_EQ(f.exec->counters().learner_late_ticks, 25u);
  ASSERT_TRUE(f.push(f.episode(3, 0.0)));
  EXPECT_EQ(f.tick(), TickStatus::kEpisodeStarted);  // starts in the same tick the params arrive
}

TEST(Executor, FullRolloutChannelHoldsInsteadOfLosingData) {
  Fixture f(2, 3, 2, rt::ActionMode::kAbsolute);
  for (int e = 0; e < 6; ++e) ASSERT_TRUE(f.push(f.episode(e, 0.0)));
  for (int i = 0; i < 60; ++i) f.tick();
  // 4 rollout slots: 4 episodes completed and kept; the 5th waits, counted, never overwritten.
  EXPECT_EQ(f.exec->counters().episodes_completed, 4u);
  EXPECT_GT(f.exec->counters().rollout_backpressure_ticks, 0u);
  for (std::uint64_t e = 0; e < 4; ++e) {
    rt::RolloutRecord<Cap>* r = f.rollouts->try_peek();
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->episode_id, e);
    f.rollouts->release();
  }
  for (int i = 0; i < 10; ++i) f.tick();
  EXPECT_EQ(f.exec->counters().episodes_completed, 6u);
}

TEST(Executor, WrongSizedNonFiniteOrUnplannedParamsAreRejectedNeverRun) {
  Fixture f(3, 4, 5, rt::ActionMode::kAbsolute);
  rt::EpisodeParams<Cap> wrong;
  wrong.resize({2, 4, 1});  // another robot (planned: P matches, D does not)
  ASSERT_TRUE(f.push(wrong));
  auto nan_ep = f.episode(2, 0.1);
  nan_ep.theta(1, 1) = std::nan("");
  ASSERT_TRUE(f.push(nan_ep));  // its plan is refused
  ASSERT_TRUE(f.params->try_push(f.episode(4, 0.1)));  // never planned
  rt::FeatureTable<Cap> longer;  // planned for another episode length
  rt::FeatureSettings fs = f.model.features.settings();
  fs.steps = 7;
  ASSERT_EQ(longer.init(fs), Status::kOk);
  auto other_length = f.episode(5, 0.1);
  ASSERT_EQ(other_length.plan_actions(longer), Status::kOk);
  ASSERT_TRUE(f.params->try_push(other_length));
  ASSERT_TRUE(f.push(f.episode(3, 0.1)));
  f.tick();
  EXPECT_EQ(f.tick(), TickStatus::kEpisodeStarted);
  EXPECT_EQ(f.exec->episode_id(), 3u);
  EXPECT_EQ(f.exec->counters().params_rejected, 4u);
}

TEST(Executor, PlanActionsIsThetaPhiPerStepAndRefusesWhatCannotRun) {
  Fixture f(3, 4, 6, rt::ActionMode::kAbsolute);
  auto ep = f.episode(1, 0.0);
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 4; ++k) ep.theta(j, k) = std::sin(1.0 + j + 3.0 * k);
  ASSERT_EQ(ep.plan_actions(f.model.features), Status::kOk);
  ASSERT_EQ(ep.actions.rows(), 6);
  ASSERT_EQ(ep.actions.cols(), 3);
  for (int t = 0; t < 6; ++t)
    for (int j = 0; j < 3; ++j) {
      double a = 0;  // independent: the sum written out
      for (int k = 0; k < 4; ++k) a += ep.theta(j, k) * f.model.features.row(t)(k);
      EXPECT_NEAR(ep.actions(t, j), a, 1e-15);
    }
  rt::FeatureTable<Cap> other;
  rt::FeatureSettings fs;
  fs.features = 5;
  fs.steps = 6;
  ASSERT_EQ(other.init(fs), Status::kOk);
  EXPECT_EQ(ep.plan_actions(other), Status::kInvalidSize);  // P = 5 against Θ's 4 columns
  EXPECT_EQ(ep.actions.rows(), 0);
  ep.theta(2, 3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ep.plan_actions(f.model.features), Status::kNonFinite);
  EXPECT_EQ(ep.actions.rows(), 0);
  EXPECT_FALSE(ep.planned_for(3, 4, 6));
}

TEST(Executor, TheRunningEpisodeHoldsItsParameterSlotUntilItsRolloutIsPublished) {
  Fixture f(2, 3, 4, rt::ActionMode::kAbsolute);
  ASSERT_TRUE(f.push(f.episode(1, 0.2)));
  f.tick();  // jump to start
  EXPECT_EQ(f.tick(), TickStatus::kEpisodeStarted);
  // Nothing was copied out of the slot: it stays queued (and unwritable) while the episode runs.
  EXPECT_EQ(f.params->size_approx(), 1u);
  for (int t = 1; t < 4; ++t) EXPECT_EQ(f.tick(), TickStatus::kRunning);
  EXPECT_EQ(f.params->size_approx(), 1u);
  EXPECT_EQ(f.tick(), TickStatus::kEpisodeDone);
  EXPECT_EQ(f.params->size_approx(), 0u);
  ASSERT_NE(f.rollouts->try_peek(), nullptr);
  f.rollouts->release();
  // An aborted episode frees its slot too.
  ASSERT_TRUE(f.push(f.episode(2, 0.2)));
  f.tick();
  EXPECT_EQ(f.tick(), TickStatus::kEpisodeStarted);
  EXPECT_EQ(f.tick(false), TickStatus::kFault);
  EXPECT_EQ(f.params->size_approx(), 0u);
  ASSERT_NE(f.rollouts->try_peek(), nullptr);
  EXPECT_TRUE(f.rollouts->try_peek()->aborted);
}

TEST(Executor, BusFaultAbortsTheEpisodeHoldsAndRecovers) {
  Fixture f(2, 3, 10, rt::ActionMode::kAbsolute, rt::ResetMode::kRampToStart);
  f.model.velocity_max_rad_s.setConstant(1.0);
  ASSERT_EQ(f.exec->init(f.model, *f.params, *f.rollouts, f.q_meas), Status::kOk);
  ASSERT_TRUE(f.push(f.episode(1, 0.5)));
  f.tick();
  for (int i = 0; i < 4; ++i) ASSERT_EQ(f.tick(), i == 0 ? TickStatus::kEpisodeStarted : TickStatus::kRunning);
  const JV held = f.q_cmd;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f.tick(false), TickStatus::kFault);
    EXPECT_EQ(f.q_cmd, held);
  }
  auto* r = f.rollouts->try_peek();
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->aborted);
  EXPECT_FALSE(r->completed);
  EXPECT_EQ(r->steps, 4);
  EXPECT_EQ(f.exec->counters().episodes_aborted, 1u);
  EXPECT_EQ(f.exec->counters().fault_ticks, 3u);
  // Joints back: ramp to the start posture at the velocity limit (0.01 rad per tick).
  EXPECT_EQ(f.tick(), TickStatus::kReturning);
  EXPECT_NEAR(f.q_cmd(0), held(0) - 0.01, 1e-15);
}

TEST(Executor, InvalidModelIsASetupErrorNotATickFailure) {
  rt::ExecutorModel<Cap> model;
  rt::FeatureSettings fs;
  fs.features = 3;
  fs.steps = 5;
  EXPECT_EQ(model.init({9, 3, 1}, fs, 0.01), Status::kExceedsCapacity);
  EXPECT_EQ(model.init({2, 4, 1}, fs, 0.01), Status::kInvalidSize);  // P ≠ feature count
  EXPECT_EQ(model.init({2, 3, 1}, fs, -1.0), Status::kInvalidSetting);
  ASSERT_EQ(model.init({2, 3, 1}, fs, 0.01), Status::kOk);
  model.position_min_rad(0) = 1.0;
  model.position_max_rad(0) = 0.5;
  EXPECT_EQ(model.validate(), Status::kInvalidSetting);
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  Exec exec;
  JV q = JV::Zero(2), cmd = JV::Zero(2);
  EXPECT_EQ(exec.init(model, *params, *rollouts, q), Status::kInvalidSetting);
  rt::NoReward<Cap> none;
  EXPECT_EQ(exec.tick(q, true, none, cmd), TickStatus::kNotInitialised);
}

namespace {

// Terminal reward = the measured position of joint 0 when it is taken: shows which tick took it.
struct MeasuredAtTheEnd {
  double step_reward(int t, const JV&, const JV&) noexcept { return static_cast<double>(t); }
  double terminal_reward(const JV& q_meas) noexcept { return q_meas(0); }
};

}  // namespace

TEST(Executor, AHoldAfterTheActionsKeepsTheLastCommandAndTakesTheTerminalRewardAtItsEnd) {
  Fixture f(2, 3, 6, rt::ActionMode::kIncrement);
  f.model.hold_steps = 4;
  ASSERT_EQ(f.exec->init(f.model, *f.params, *f.rollouts, f.q_meas), Status::kOk);
  ASSERT_TRUE(f.push(f.episode(3, 0.01)));
  MeasuredAtTheEnd reward;
  JV last;
  ASSERT_EQ(f.exec->tick(f.q_meas, true, reward, f.q_cmd), TickStatus::kReturning);
  for (int t = 0; t < 6; ++t) {
    ASSERT_EQ(f.exec->tick(f.q_meas, true, reward, f.q_cmd), t == 0 ? TickStatus::kEpisodeStarted : TickStatus::kRunning);
    last = f.q_cmd;
  }
  EXPECT_NEAR(last(0), 6 * 0.01, 1e-14);  // Σ_t Θ φ_t = 0.01 per tick: the rows of φ sum to 1
  // The hold: 4 ticks that command the last posture, while the "plant" keeps moving (so the
  // terminal reward shows the tick it was taken at).
  for (int h = 0; h < 4; ++h) {
    f.q_meas(0) = 1.0 + h;
    ASSERT_EQ(f.exec->tick(f.q_meas, true, reward, f.q_cmd), TickStatus::kRunning) << "hold tick " << h;
    EXPECT_EQ(f.q_cmd, last);
    EXPECT_EQ(f.rollouts->try_peek(), nullptr) << "published before the hold ended";
  }
  f.q_meas(0) = 42.0;
  ASSERT_EQ(f.exec->tick(f.q_meas, true, reward, f.q_cmd), TickStatus::kEpisodeDone);
  const auto* r = f.rollouts->try_peek();
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->completed);
  EXPECT_EQ(r->steps, 6);  // the T rows of the actions; the hold is not recorded
  EXPECT_DOUBLE_EQ(r->terminal_reward, 42.0);
  for (int t = 0; t < 6; ++t) EXPECT_DOUBLE_EQ(r->rewards(t), t);
  EXPECT_EQ(f.exec->counters().ticks, 1u + 6u + 4u + 1u);
}

TEST(Executor, ABusFaultDuringTheHoldAbortsTheEpisode) {
  Fixture f(2, 3, 6, rt::ActionMode::kIncrement);
  f.model.hold_steps = 10;
  ASSERT_EQ(f.exec->init(f.model, *f.params, *f.rollouts, f.q_meas), Status::kOk);
  ASSERT_TRUE(f.push(f.episode(1, 0.01)));
  f.tick();
  for (int t = 0; t < 6 + 3; ++t) ASSERT_NE(f.tick(), TickStatus::kEpisodeDone);
  EXPECT_EQ(f.tick(false), TickStatus::kFault);
  const auto* r = f.rollouts->try_peek();
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->aborted);
  EXPECT_FALSE(r->completed);
  EXPECT_EQ(f.exec->counters().episodes_aborted, 1u);
}

TEST(Executor, ANegativeHoldIsASetupError) {
  Fixture f(2, 3, 6, rt::ActionMode::kIncrement);
  f.model.hold_steps = -1;
  EXPECT_EQ(f.model.validate(), Status::kInvalidSetting);
  f.model.hold_steps = rt::kMaxHoldSteps + 1;
  EXPECT_EQ(f.model.validate(), Status::kInvalidSetting);
  f.model.hold_steps = 0;
  EXPECT_EQ(f.model.validate(), Status::kOk);
}
