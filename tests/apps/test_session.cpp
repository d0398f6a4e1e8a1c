// The learning session (the learner thread's bookkeeping), without threads: episodes are simulated
// offline on the planar arm. A replay of any prefix of a run's episodes, then continuing live,
// ends in exactly the same policy as the uninterrupted run (what --resume relies on); a NaN reward
// is rejected, counted and replaced and the learner never sees it.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <limits>

#include "lsps/apps/learner_factory.hpp"
#include "lsps/learner/learning_session.hpp"
#include "lsps/learner/reward_weighted.hpp"
#include "lsps/apps/rig.hpp"
#include "lsps/sim/circle_tracking.hpp"

using namespace lsps::apps;
using namespace lsps::learner;
using EpisodeParams = LearningSession::EpisodeParams;

namespace {

Settings small_arm(const std::string& algorithm = "peppcer") {
  Settings s;
  s.run.task = "arm-ik";
  s.run.algorithm = algorithm;
  s.run.iterations = 5;
  s.run.rollouts_per_iteration = 8;
  s.run.seed = 42;
  s.arm.joints = 6;
  s.arm.steps = 20;
  s.policy.features = 5;
  s.policy.latent = 2;
  s.policy.initial_variance = 0.02;
  return s;
}

// The arm episode as the executor runs it in absolute mode on the kinematic plant (no clamps are
// reached at these scales): a_t = Θ φ_t, r_t = exp(−D_t).
LoggedEpisode simulate(const EpisodeParams& ep, const TaskShape& shape, bool nan_reward = false,
                       bool only_evaluations_succeed = false) {
  const lsps::sim::CircleTracking tracking(lsps::sim::PlanarArm(shape.joints),
                                           lsps::sim::CircleSettings{0.4, 0.3, 0.2, shape.steps});
  LoggedEpisode e;
  e.kind = ep.evaluation ? EpisodeKind::kEvaluation : EpisodeKind::kSample;
  e.completed = true;
  e.episode_id = ep.episode_id;
  e.policy_version = ep.policy_version;
  e.theta = ep.theta.cast<double>();
  e.latent_z = ep.latent_z.cast<double>();
  e.noise_e = ep.noise_e.cast<double>();
  e.actions = e.theta * shape.features_pt;  // D × T
  e.q_cmd_rad = e.actions.transpose();      // T × D
  e.q_meas_rad = e.q_cmd_rad;
  e.rewards.resize(shape.steps);
  double sum = 0.0;
  for (int t = 0; t < shape.steps; ++t) {
    const Eigen::VectorXd q = e.actions.col(t);
    const double d = (tracking.arm().end_effector_m(q) - tracking.target_m(t)).norm();
    sum += d;
    e.rewards(t) = lsps::sim::CircleTracking::reward(d);
  }
  if (nan_reward) e.rewards(shape.steps / 2) = std::nan("");
  e.reward_nonfinite = nan_reward;
  // A made-up judgement, for learner.elitist_prefers_success: every fifth episode "succeeds".
  // With only_evaluations_succeed, no sample does (for learner.elite_from_evaluations).
  const bool success = ep.episode_id % 5 == 2 && (ep.evaluation || !only_evaluations_succeed);
  // And, for learner.fall_metric, every fourth episode "falls".
  e.metrics = {{"sum_distance_m", sum}, {"success", success ? 1.0 : 0.0}, {"upright", ep.episode_id % 4 == 3 ? 0.0 : 1.0}};
  return e;
}

LearningSession make_session(const Settings& s, const TaskShape& shape,
                             SampleOrder order = SampleOrder::kWithEvaluation) {
  return LearningSession(make_learner(s, shape), s.run.iterations, s.run.evaluate,
                         static_cast<std::uint64_t>(s.run.seed), order);
}

// Runs `session` live to the end: propose everything that can be decided, run the oldest, repeat.
// Sample number `nan_every` (1-based, 0 = never) gets a NaN reward. Appends to `episodes`.
// Evaluation number k (1-based) in `abort_evaluations` is aborted (a bus fault), as on a robot.
void run_live(LearningSession& session, const TaskShape& shape, std::vector<LoggedEpisode>& episodes,
              int nan_every = 0, const std::vector<int>& abort_evaluations = {},
              bool only_evaluations_succeed = false) {
  std::deque<EpisodeParams> queue;
  auto ep = std::make_unique<EpisodeParams>();
  int samples = 0, evaluations = 0;
  for (const auto& e : episodes) {
    samples += e.kind == EpisodeKind::kSample;
    evaluations += e.kind == EpisodeKind::kEvaluation;
  }
  while (!session.done()) {
    while (session.next_episode(*ep)) queue.push_back(*ep);
    ASSERT_FALSE(queue.empty()) << "the session waits for nothing";
    const EpisodeParams front = queue.front();
    queue.pop_front();
    const bool sample = !front.evaluation;
    if (sample) ++samples;
    LoggedEpisode e =
        simulate(front, shape, sample && nan_every > 0 && samples % nan_every == 0, only_evaluations_succeed);
    if (!sample && std::count(abort_evaluations.begin(), abort_evaluations.end(), ++evaluations) > 0) {
      e.aborted = true;
      e.completed = false;
    }
    session.accept(e);
    episodes.push_back(e);
  }
}

void expect_same_number(double a, double b, std::size_t i) {
  if (std::isnan(a)) EXPECT_TRUE(std::isnan(b)) << i;
  else EXPECT_EQ(a, b) << i;
}

void expect_same_history(const LearningSession& a, const LearningSession& b) {
  ASSERT_EQ(a.history().size(), b.history().size());
  for (std::size_t i = 0; i < a.history().size(); ++i) {
    expect_same_number(a.history()[i].eval_return, b.history()[i].eval_return, i);
    expect_same_number(a.history()[i].batch_mean_return, b.history()[i].batch_mean_return, i);
    EXPECT_EQ(a.history()[i].rollouts, b.history()[i].rollouts) << i;
  }
}

}  // namespace

TEST(LearningSession, ReplayingAnyPrefixThenContinuingGivesExactlyTheUninterruptedRun) {
  for (const std::string algorithm : {"peppcer", "power-adaptive", "cmaes"}) {
    SCOPED_TRACE(algorithm);
    const Settings s = small_arm(algorithm);
    const TaskShape shape = task_shape(s);
    LearningSession reference = make_session(s, shape);
    std::vector<LoggedEpisode> log;
    run_live(reference, shape, log, 11);
    ASSERT_TRUE(reference.done());
    EXPECT_EQ(reference.round(), s.run.iterations);
    EXPECT_GT(reference.counters().rejected_nonfinite, 0u);
    EXPECT_EQ(reference.counters().samples_used,
              static_cast<std::uint64_t>(s.run.iterations * s.run.rollouts_per_iteration));
    for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{9}, std::size_t{23}, log.size() / 2,
                            log.size() - 1, log.size()}) {
      SCOPED_TRACE("cut after " + std::to_string(cut) + " episodes");
      LearningSession resumed = make_session(s, shape);
      std::vector<LoggedEpisode> episodes(log.begin(), log.begin() + static_cast<std::ptrdiff_t>(cut));
      for (LoggedEpisode e : episodes) resumed.replay(e);
      run_live(resumed, shape, episodes, 11);
      ASSERT_EQ(episodes.size(), log.size());
      const Eigen::MatrixXd a = reference.learner().mean_theta(), b = resumed.learner().mean_theta();
      EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(resumed.learner().version(), reference.learner().version());
      expect_same_history(reference, resumed);
      EXPECT_EQ(resumed.counters().rejected_nonfinite, reference.counters().rejected_nonfinite);
      for (std::size_t i = 0; i < log.size(); ++i) EXPECT_EQ(episodes[i].theta, log[i].theta) << "episode " << i;
    }
  }
}

// The session hands the learner each sample's task_success from its "success" metric, live and in a
// replay: with learner.elitist_prefers_success the final mean is the best-returning sample among
// those the (made-up) metric calls a success, found here by brute force over the log, and not the
// best-returning sample overall (which the elitist mean alone would take).
TEST(LearningSession, TheSuccessMetricReachesTheElitistLearnerLiveAndInAReplay) {
  Settings s = small_arm("peppcer");
  s.learner.elitist_mean = true;
  s.learner.elitist_prefers_success = true;
  const TaskShape shape = task_shape(s);
  LearningSession live = make_session(s, shape);
  std::vector<LoggedEpisode> log;
  run_live(live, shape, log);
  double best_success = -std::numeric_limits<double>::infinity(), best_any = best_success;
  Eigen::MatrixXd best_success_theta;
  for (const LoggedEpisode& e : log) {
    if (e.kind != EpisodeKind::kSample) continue;
    best_any = std::max(best_any, e.total_return());
    if (e.metric("success") >= 0.5 && e.total_return() > best_success) {
      best_success = e.total_return();
      best_success_theta = e.theta;
    }
  }
  ASSERT_LT(best_success, best_any) << "the best sample must not be a success for the test to mean anything";
  const auto& learner = dynamic_cast<const RewardWeightedLearner&>(live.learner());
  EXPECT_EQ(learner.elite_return(), best_success);
  EXPECT_EQ(live.learner().mean_theta(), best_success_theta);
  LearningSession replayed = make_session(s, shape);
  for (LoggedEpisode e : log) {
    e.task_success = false;  // as a log reader that did not derive it would hand it over
    replayed.replay(e);
  }
  EXPECT_EQ(replayed.learner().mean_theta(), best_success_theta);
}

// The session hands the learner each evaluation's success too: with learner.elite_from_evaluations,
// and a made-up metric that calls some evaluations and no sample a success, the elite at the end is
// a success returning what the best successful evaluation returned (brute force over the log), live
// and in a replay, and the mean is its policy.
TEST(LearningSession, TheSuccessOfEvaluationsReachesTheLearnerLiveAndInAReplay) {
  Settings s = small_arm("peppcer");
  s.learner.elitist_mean = true;
  s.learner.elitist_prefers_success = true;
  s.learner.elite_from_evaluations = true;
  s.learner.guard_fraction = 0.5;
  s.learner.guard_prefers_success = true;
  const TaskShape shape = task_shape(s);
  LearningSession live = make_session(s, shape);
  std::vector<LoggedEpisode> log;
  run_live(live, shape, log, 0, {}, true);
  double best = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd best_theta;
  int successful_evaluations = 0;
  for (const LoggedEpisode& e : log) {
    if (e.metric("success") < 0.5) continue;
    EXPECT_EQ(e.kind, EpisodeKind::kEvaluation);
    ++successful_evaluations;
    if (e.total_return() > best) {
      best = e.total_return();
      best_theta = e.theta;
    }
  }
  ASSERT_GT(successful_evaluations, 0);
  const auto& learner = dynamic_cast<const RewardWeightedLearner&>(live.learner());
  EXPECT_TRUE(learner.elite_is_success());
  EXPECT_EQ(learner.elite_return(), best);
  EXPECT_EQ(learner.elite_theta(), best_theta);
  LearningSession replayed = make_session(s, shape);
  for (LoggedEpisode e : log) {
    e.task_success = false;  // as a log reader that did not derive it would hand it over
    replayed.replay(e);
  }
  const auto& replayed_learner = dynamic_cast<const RewardWeightedLearner&>(replayed.learner());
  EXPECT_EQ(replayed_learner.elite_return(), best);
  EXPECT_EQ(replayed.learner().mean_theta(), live.learner().mean_theta());
}

// The session hands the guard each evaluation's metrics: with learner.guard_prefers_standing on a
// made-up "upright" metric, the rejections are those of the rule applied by hand to the log (a fall
// ranks below every stand, then by return against half the record; a re-evaluation of the record's
// own policy, or of the one the guard went back to at the end, replaces it), some of them falls that returned enough to pass the fraction; a replay
// ends where the live run did.
TEST(LearningSession, TheMetricsOfEvaluationsReachTheGuardLiveAndInAReplay) {
  Settings s = small_arm("peppcer");
  s.run.iterations = 12;
  s.learner.guard_fraction = 0.5;
  s.learner.fall_metric = "upright";
  s.learner.fall_below = 0.5;
  s.learner.guard_prefers_standing = true;
  const TaskShape shape = task_shape(s);
  LearningSession live = make_session(s, shape);
  std::vector<LoggedEpisode> log;
  run_live(live, shape, log);
  std::uint64_t expected = 0, by_class = 0;
  bool has_record = false;
  bool record_fell = false;
  double record_return = 0.0;
  std::uint64_t record_version = 0;
  std::uint64_t previous_iteration = ~std::uint64_t{0};
  for (const LoggedEpisode& e : log) {
    if (e.kind != EpisodeKind::kEvaluation || !e.usable()) continue;
    // The round's evaluation again: the policy the guard went back to at the run's end.
    const bool again = e.iteration == previous_iteration;
    previous_iteration = e.iteration;
    const bool fell = e.metric("upright") < 0.5;
    const double r = e.total_return();
    const bool outranks = record_fell != fell ? !fell : r >= record_return;
    if (!has_record || outranks || again || e.policy_version == record_version) {
      has_record = true;
      record_fell = fell;
      record_return = r;
      record_version = e.policy_version;
      continue;
    }
    const bool worse_class = fell && !record_fell;
    if (!worse_class && r >= 0.5 * record_return) continue;
    ++expected;
    by_class += worse_class && r >= 0.5 * record_return;
  }
  EXPECT_EQ(live.counters().guard_rejections, expected);
  EXPECT_GT(by_class, 0u);
  LearningSession replayed = make_session(s, shape);
  for (LoggedEpisode e : log) replayed.replay(e);
  EXPECT_EQ(replayed.counters().guard_rejections, expected);
  EXPECT_EQ(replayed.learner().mean_theta(), live.learner().mean_theta());
  EXPECT_EQ(replayed.learner().version(), live.learner().version());
}

TEST(LearningSession, ANanRewardIsRejectedCountedReplacedAndNeverLearnedFrom) {
  Settings s = small_arm("peppcer");
  s.run.rollouts_per_iteration = 4;
  s.run.evaluate = false;
  const TaskShape shape = task_shape(s);
  LearningSession session = make_session(s, shape);
  auto ep = std::make_unique<EpisodeParams>();
  std::vector<EpisodeParams> proposed;
  while (session.next_episode(*ep)) proposed.push_back(*ep);
  ASSERT_EQ(proposed.size(), 4u);
  lsps::learner::RolloutBatch usable;
  for (std::size_t i = 0; i < proposed.size(); ++i) {
    LoggedEpisode e = simulate(proposed[i], shape, i == 1);
    const auto ev = session.accept(e);
    EXPECT_EQ(ev.rejected, i == 1);
    EXPECT_FALSE(ev.updated);
    EXPECT_EQ(e.rejected, i == 1);
    if (i != 1) usable.push_back(e.rollout());
  }
  EXPECT_EQ(session.counters().rejected_nonfinite, 1u);
  EXPECT_EQ(session.learner().version(), 0u);  // the policy stays
  ASSERT_TRUE(session.next_episode(*ep));       // a replacement
  EXPECT_FALSE(ep->evaluation);
  LoggedEpisode e = simulate(*ep, shape);
  usable.push_back(e.rollout());
  const auto ev = session.accept(e);
  EXPECT_TRUE(ev.updated);
  EXPECT_TRUE(ev.update_ok);
  EXPECT_EQ(session.learner().version(), 1u);
  // Independently: a fresh learner updated with only the four usable rollouts.
  auto direct = make_learner(s, shape);
  ASSERT_TRUE(direct->update(usable).ok);
  EXPECT_EQ((direct->mean_theta() - session.learner().mean_theta()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(LearningSession, ALogOfOtherSettingsIsRefused) {
  const Settings s = small_arm("peppcer");
  const TaskShape shape = task_shape(s);
  LearningSession a = make_session(s, shape);
  std::vector<LoggedEpisode> log;
  run_live(a, shape, log);
  Settings other = s;
  other.run.seed = 43;
  LearningSession b = make_session(other, shape);
  bool refused = false;
  try {
    for (LoggedEpisode e : log) b.replay(e);
  } catch (const std::runtime_error& e) {
    refused = std::string(e.what()).find("other settings") != std::string::npos;
  }
  EXPECT_TRUE(refused);
  Settings fewer = s;
  fewer.run.iterations = 2;
  LearningSession c = make_session(fewer, shape);
  EXPECT_THROW(
      {
        for (LoggedEpisode e : log) c.replay(e);
      },
      std::runtime_error);
}

TEST(LearningSession, TheGuardEndsTheRunOnTheBestEvaluatedPolicyAndReplaysExactly) {
  // guard_fraction = 1: every evaluation below the best so far is rejected (the next update starts
  // from the best evaluated policy); a rejected last update sends the learner back at once and the
  // restored policy is evaluated again, so on this deterministic task the final evaluation is the
  // best of the run.
  Settings s = small_arm("peppcer");
  s.run.iterations = 12;
  s.policy.initial_variance = 0.2;  // large steps: some updates make the mean policy worse
  s.learner.guard_fraction = 1.0;
  const TaskShape shape = task_shape(s);
  LearningSession reference = make_session(s, shape);
  std::vector<LoggedEpisode> log;
  run_live(reference, shape, log);
  ASSERT_TRUE(reference.done());
  const std::uint64_t rejections = reference.counters().guard_rejections;
  EXPECT_GT(rejections, 0u);
  std::size_t evaluations = 0;
  double best = -1e300;
  for (const auto& e : log)
    if (e.kind == EpisodeKind::kEvaluation) {
      ++evaluations;
      best = std::max(best, e.total_return());
    }
  const auto& h = reference.history();
  ASSERT_EQ(h.size(), static_cast<std::size_t>(s.run.iterations + 1));
  EXPECT_EQ(h.back().eval_return, best);
  EXPECT_EQ(h.back().policy_version, reference.learner().version());
  const bool final_restore = evaluations == h.size() + 1;
  EXPECT_TRUE(final_restore || evaluations == h.size());
  EXPECT_EQ(reference.learner().version(), static_cast<std::uint64_t>(s.run.iterations) + (final_restore ? 1u : 0u));
  // Without the guard the same run ends below its best (else this test proves nothing).
  Settings off = s;
  off.learner.guard_fraction = 0.0;
  LearningSession unguarded = make_session(off, shape);
  std::vector<LoggedEpisode> log_off;
  run_live(unguarded, shape, log_off);
  EXPECT_EQ(unguarded.counters().guard_rejections, 0u);
  double best_off = -1e300;
  for (const auto& p : unguarded.history()) best_off = std::max(best_off, p.eval_return);
  EXPECT_LT(unguarded.history().back().eval_return, best_off);
  // A replay of a prefix, then live, rebuilds the guarded run exactly.
  for (std::size_t cut : {log.size() / 3, log.size() / 2, log.size() - 1}) {
    LearningSession resumed = make_session(s, shape);
    std::vector<LoggedEpisode> episodes(log.begin(), log.begin() + static_cast<std::ptrdiff_t>(cut));
    for (LoggedEpisode e : episodes) resumed.replay(e);
    run_live(resumed, shape, episodes);
    ASSERT_EQ(episodes.size(), log.size());
    EXPECT_EQ(resumed.learner().mean_theta(), reference.learner().mean_theta());
    EXPECT_EQ(resumed.counters().guard_rejections, rejections);
    expect_same_history(reference, resumed);
  }
}

// A finished run that ended on the guard's restore (its last update's policy rejected, the learner
// back at once, the restored policy evaluated again) goes on with more iterations, in both sample
// orders: the replay ends on the policy the shorter run ended with (the best evaluation's Θ, from
// its log), the new samples come from that version, and a resume of the longer run, cut anywhere,
// rebuilds it exactly. Without the restore in the replay the extra evaluation's Θ is not the
// mean (the replay throws).
TEST(LearningSession, ARunThatEndedOnTheGuardsRestoreGoesOnFromThatPolicyWithMoreIterations) {
  for (const SampleOrder order : {SampleOrder::kWithEvaluation, SampleOrder::kAfterEvaluation}) {
    SCOPED_TRACE(order == SampleOrder::kWithEvaluation ? "samples with the evaluation" : "samples after it");
    Settings s = small_arm("peppcer");
    s.policy.initial_variance = 0.2;  // large steps: some updates make the mean policy worse
    s.learner.guard_fraction = 1.0;   // every evaluation below the best so far is rejected
    const TaskShape shape = task_shape(s);
    // The shortest run of this seed that ends on a restore: one more evaluation than rounds.
    std::vector<LoggedEpisode> log;
    int short_iterations = 0;
    std::uint64_t short_version = 0;
    Eigen::MatrixXd short_mean;
    for (int n = 1; n <= 12 && short_iterations == 0; ++n) {
      s.run.iterations = n;
      LearningSession run = make_session(s, shape, order);
      log.clear();
      run_live(run, shape, log);
      const auto evaluations = std::count_if(log.begin(), log.end(), [](const LoggedEpisode& e) {
        return e.kind == EpisodeKind::kEvaluation;
      });
      if (evaluations == n + 2) {
        short_iterations = n;
        short_version = run.learner().version();
        short_mean = run.learner().mean_theta();
      }
    }
    ASSERT_GT(short_iterations, 0) << "no run of up to 12 iterations ended on a restore";
    // From the log alone: the run ended on its best evaluation's Θ.
    double best = -1e300;
    Eigen::MatrixXd best_theta;
    for (const auto& e : log)
      if (e.kind == EpisodeKind::kEvaluation && e.total_return() > best) {
        best = e.total_return();
        best_theta = e.theta;
      }
    EXPECT_EQ(short_mean, best_theta);
    EXPECT_EQ(log.back().kind, EpisodeKind::kEvaluation);
    EXPECT_EQ(log.back().theta, best_theta);

    s.run.iterations = short_iterations + 3;
    LearningSession longer = make_session(s, shape, order);
    std::vector<LoggedEpisode> episodes;
    int continued = 0;
    for (LoggedEpisode e : log) {
      LearningSession::Event ev;
      ASSERT_NO_THROW(ev = longer.replay(e)) << "episode " << e.episode_id;
      continued += ev.continued_after_restore;
      episodes.push_back(e);
    }
    EXPECT_EQ(continued, 1);
    EXPECT_EQ(longer.learner().mean_theta(), short_mean);
    EXPECT_EQ(longer.learner().version(), short_version);
    run_live(longer, shape, episodes);
    ASSERT_TRUE(longer.done());
    EXPECT_EQ(longer.round(), short_iterations + 3);
    ASSERT_GT(episodes.size(), log.size());
    EXPECT_EQ(episodes[log.size()].kind, EpisodeKind::kSample);
    EXPECT_EQ(episodes[log.size()].policy_version, short_version);
    // The longer run resumes exactly, cut where it went on from the shorter one or later. (Cut
    // before the shorter run's last evaluation, a resume is the run a larger N from the start gives.)
    for (std::size_t cut : {log.size(), log.size() + 3, episodes.size() - 1}) {
      SCOPED_TRACE("cut after " + std::to_string(cut) + " episodes");
      LearningSession resumed = make_session(s, shape, order);
      std::vector<LoggedEpisode> again(episodes.begin(), episodes.begin() + static_cast<std::ptrdiff_t>(cut));
      for (LoggedEpisode e : again) ASSERT_NO_THROW(resumed.replay(e));
      run_live(resumed, shape, again);
      ASSERT_EQ(again.size(), episodes.size());
      EXPECT_EQ(resumed.learner().mean_theta(), longer.learner().mean_theta());
      EXPECT_EQ(resumed.learner().version(), longer.learner().version());
      expect_same_history(longer, resumed);
    }
    // A log that does not end on a restore still refuses an evaluation nobody expects.
    std::vector<LoggedEpisode> forged(episodes.begin(), episodes.begin() + static_cast<std::ptrdiff_t>(log.size() + 1));
    forged.push_back(log.back());  // an evaluation in the middle of a round's samples
    LearningSession refuses = make_session(s, shape, order);
    std::size_t k = 0;
    for (; k + 1 < forged.size(); ++k) refuses.replay(forged[k]);
    EXPECT_THROW(refuses.replay(forged[k]), std::runtime_error);
  }
}

// SampleOrder::kAfterEvaluation: no sample of a round is proposed before the round's evaluation is
// in, and a round whose policy the guard rejects is sampled around the best evaluated policy (a
// new version, the learner went back at once). Each round's samples carry the version its
// evaluation left (from the log), and after a rejection the learner's mean is the best
// evaluation's Θ (from the log). The order replays exactly, and it changes the run (else this test
// would prove nothing). tests/apps/test_train.cpp checks each sample's Θ against the policy files.
TEST(LearningSession, SamplesAfterTheEvaluationComeFromTheBestPolicyAfterARejectionAndReplayExactly) {
  Settings s = small_arm("peppcer");
  s.run.iterations = 12;
  s.policy.initial_variance = 0.2;  // large steps: some updates make the mean policy worse
  s.learner.guard_fraction = 1.0;   // every evaluation below the best so far is rejected
  const TaskShape shape = task_shape(s);
  LearningSession reference = make_session(s, shape, SampleOrder::kAfterEvaluation);
  std::vector<LoggedEpisode> log;
  run_live(reference, shape, log);
  ASSERT_TRUE(reference.done());
  ASSERT_GT(reference.counters().guard_rejections, 1u);
  double best = -1e300;
  std::uint64_t expected_version = 0;
  int rejected_rounds = 0, samples_checked = 0;
  bool after_evaluation = false;
  for (const LoggedEpisode& e : log) {
    if (e.kind == EpisodeKind::kEvaluation) {
      after_evaluation = true;
      const bool rejected = e.total_return() < best;
      if (!rejected) best = e.total_return();
      expected_version = rejected ? e.policy_version + 1 : e.policy_version;
      rejected_rounds += rejected && static_cast<int>(e.iteration) < s.run.iterations;
      continue;
    }
    ASSERT_TRUE(after_evaluation) << "sample " << e.episode_id << " before its round's evaluation";
    EXPECT_EQ(e.policy_version, expected_version) << "sample " << e.episode_id;
    ++samples_checked;
  }
  EXPECT_GT(rejected_rounds, 0);
  EXPECT_EQ(samples_checked, s.run.iterations * s.run.rollouts_per_iteration);
  // The samples of a rejected round come from the policy the learner went back to: its mean is
  // the best evaluation's Θ. The learner's memory of earlier versions is not in the log, so this
  // is checked on a second session driven to the same point: after each rejected evaluation,
  // mean_theta() is the best Θ.
  {
    LearningSession probe = make_session(s, shape, SampleOrder::kAfterEvaluation);
    double probe_best = -1e300;
    Eigen::MatrixXd probe_best_theta;
    int restores_seen = 0;
    for (LoggedEpisode e : log) {
      const LearningSession::Event ev = probe.replay(e);
      if (e.kind != EpisodeKind::kEvaluation) continue;
      if (ev.guard_rejected) {
        EXPECT_TRUE(ev.guard_restored);
        EXPECT_EQ(probe.learner().mean_theta(), probe_best_theta) << "episode " << e.episode_id;
        ++restores_seen;
      } else if (e.total_return() >= probe_best) {
        probe_best = e.total_return();
        probe_best_theta = e.theta;
      }
    }
    EXPECT_EQ(static_cast<std::uint64_t>(restores_seen), reference.counters().guard_rejections);
  }
  // Alongside the evaluation (the default), the same seed runs differently after the first rejection.
  LearningSession alongside = make_session(s, shape);
  std::vector<LoggedEpisode> log_alongside;
  run_live(alongside, shape, log_alongside);
  EXPECT_NE(alongside.learner().mean_theta(), reference.learner().mean_theta());
  // A replay of a prefix, then live, rebuilds the run exactly.
  for (std::size_t cut : {std::size_t{1}, log.size() / 3, log.size() / 2, log.size() - 1}) {
    SCOPED_TRACE("cut after " + std::to_string(cut) + " episodes");
    LearningSession resumed = make_session(s, shape, SampleOrder::kAfterEvaluation);
    std::vector<LoggedEpisode> episodes(log.begin(), log.begin() + static_cast<std::ptrdiff_t>(cut));
    for (LoggedEpisode e : episodes) ASSERT_NO_THROW(resumed.replay(e));
    run_live(resumed, shape, episodes);
    ASSERT_EQ(episodes.size(), log.size());
    EXPECT_EQ(resumed.learner().mean_theta(), reference.learner().mean_theta());
    EXPECT_EQ(resumed.counters().guard_rejections, reference.counters().guard_rejections);
    expect_same_history(reference, resumed);
  }
}

// An evaluation aborted by a bus fault is run again after the samples already handed out (the
// executor runs what it was given in order). The update waits for that retry: policy k is
// evaluated before update k + 1, and the replay of the log — which proposes episodes only as the
// log asks for them — takes the same decisions. (The soak found the old behaviour: the update ran
// first, the retry evaluated policy k but was booked for round k + 1, and --resume refused the log.)
TEST(LearningSession, AnAbortedEvaluationIsRunAgainBeforeTheNextUpdateAndReplaysExactly) {
  const Settings s = small_arm("peppcer");
  const TaskShape shape = task_shape(s);
  LearningSession reference = make_session(s, shape);
  std::vector<LoggedEpisode> log;
  run_live(reference, shape, log, 0, {2, 4, 5});  // evaluations 4 and 5: one round, twice
  ASSERT_TRUE(reference.done());
  EXPECT_EQ(reference.counters().rejected_aborted, 3u);
  EXPECT_EQ(reference.counters().samples_used,
            static_cast<std::uint64_t>(s.run.iterations * s.run.rollouts_per_iteration));
  int recorded = 0;
  for (const LoggedEpisode& e : log) {
    if (e.kind != EpisodeKind::kEvaluation || e.aborted) continue;
    ++recorded;
    EXPECT_EQ(e.policy_version, e.iteration) << "episode " << e.episode_id << ": policy " << e.policy_version
                                             << " evaluated for round " << e.iteration;
  }
  EXPECT_EQ(recorded, s.run.iterations + 1);
  for (const auto& p : reference.history()) EXPECT_TRUE(std::isfinite(p.eval_return)) << "round " << p.iteration;
  // The whole log, and prefixes of it continued live with the same faults, replay exactly.
  for (std::size_t cut : {log.size(), log.size() / 2, std::size_t{10}}) {
    SCOPED_TRACE("cut after " + std::to_string(cut) + " episodes");
    LearningSession resumed = make_session(s, shape);
    std::vector<LoggedEpisode> episodes(log.begin(), log.begin() + static_cast<std::ptrdiff_t>(cut));
    for (LoggedEpisode e : episodes) ASSERT_NO_THROW(resumed.replay(e));
    run_live(resumed, shape, episodes, 0, {2, 4, 5});
    ASSERT_EQ(episodes.size(), log.size());
    EXPECT_EQ((reference.learner().mean_theta() - resumed.learner().mean_theta()).cwiseAbs().maxCoeff(), 0.0);
    expect_same_history(reference, resumed);
    // The same samples in the same order and the same evaluations in the same order. Where a
    // retry falls among the samples may differ: after a resume the retry is handed out before the
    // rest of the batch, in the live run it came behind the samples already handed out.
    for (const EpisodeKind kind : {EpisodeKind::kSample, EpisodeKind::kEvaluation}) {
      std::vector<Eigen::MatrixXd> want, got;
      for (const auto& e : log)
        if (e.kind == kind) want.push_back(e.theta);
      for (const auto& e : episodes)
        if (e.kind == kind) got.push_back(e.theta);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(got[i], want[i]) << "episode " << i << " of its kind";
    }
  }
}
