// The Learner implementations: bad input leaves the policy untouched, sampling is rt's, PoWER is
// PePPcEr with W → 0, PPCA initialisation recovers a known model, and the learners learn.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lsps/learner/cmaes_learner.hpp"
#include "lsps/learner/peppcer.hpp"
#include "lsps/learner/power.hpp"
#include "lsps/learner/ppca.hpp"
#include "lsps/learner/rt_bridge.hpp"
#include "lsps/rt/sampling.hpp"
#include "reference.hpp"

namespace lsps::learner {
namespace {

using test::random_matrix;

Eigen::MatrixXd features(int p, int t) {
  rt::FeatureSettings fs;
  fs.features = p;
  fs.steps = t;
  rt::FeatureTable<Cap> table;
  EXPECT_TRUE(rt::ok(table.init(fs)));
  return feature_matrix(table);
}

// A toy task: reward exp(−‖a_t − target_t‖²) per step; Θ* = target gives the maximum.
struct Toy {
  Eigen::MatrixXd phi, target_theta;
  Rollout run(const EpisodeParams& ep) const {
    Rollout r;
    r.theta = ep.theta;
    r.latent_z = ep.latent_z;
    r.noise_e = ep.noise_e;
    r.episode_id = ep.episode_id;
    const Eigen::MatrixXd diff = (r.theta - target_theta) * phi;
    r.rewards = (-diff.colwise().squaredNorm().array()).exp().matrix().transpose();
    return r;
  }
  double error(const Eigen::MatrixXd& theta) const { return ((theta - target_theta) * phi).norm(); }
};

RolloutBatch batch_of(Learner& l, const Toy& toy, rt::Rng& rng, int n) {
  RolloutBatch b;
  EpisodeParams ep;
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(l.propose(rng, ep).ok);
    b.push_back(toy.run(ep));
  }
  return b;
}

PeppcerOptions peppcer_options() {
  PeppcerOptions o;
  o.common.weighting.transform = RewardTransform::kExponential;
  o.common.rollouts_per_update = 20;
  return o;
}

TEST(Learners, ProposeUsesRtSampleEpisode) {
  const Eigen::MatrixXd phi = features(5, 10);
  rt::Rng init(3);
  Peppcer l(phi, random_initial_policy(random_matrix(init, 4, 5), 2, 0.04, 0.3, 9), peppcer_options());
  rt::PolicyParams<Cap> rp;
  ASSERT_TRUE(rt::ok(rp.resize({4, 5, 2})));
  rp.mean = l.policy().mean;
  rp.projection = l.policy().projection;
  rp.variance = l.policy().variance;
  rt::Rng a(77), b(77);
  EpisodeParams from_learner, from_rt;
  ASSERT_TRUE(l.propose(a, from_learner).ok);
  ASSERT_TRUE(rt::ok(rt::sample_episode(rp, b, 1, from_rt)));
  EXPECT_EQ(from_learner.theta, from_rt.theta);
  EXPECT_EQ(from_learner.latent_z, from_rt.latent_z);
}

TEST(Learners, BadInputLeavesPolicyUntouched) {
  const Eigen::MatrixXd phi = features(4, 8);
  rt::Rng rng(5);
  const Toy toy{phi, random_matrix(rng, 3, 4)};
  Peppcer l(phi, random_initial_policy(Eigen::MatrixXd::Zero(3, 4), 2, 0.1, 0.3, 1), peppcer_options());
  const LatentPolicy before = l.policy();
  const RolloutBatch good = batch_of(l, toy, rng, 6);
  auto expect_rejected = [&](RolloutBatch b, const char* what) {
    const Result r = l.update(b);
    EXPECT_FALSE(r.ok) << what;
    EXPECT_FALSE(r.error.empty()) << what;
    EXPECT_EQ(l.policy().mean, before.mean) << what;
    EXPECT_EQ(l.policy().projection, before.projection) << what;
    EXPECT_EQ(l.policy().variance, before.variance) << what;
    EXPECT_EQ(l.version(), 0u) << what;
  };
  RolloutBatch b = good;
  b[2].rewards(3) = std::nan("");
  expect_rejected(b, "NaN reward");
  b = good;
  b[1].rewards(0) = std::numeric_limits<double>::infinity();
  expect_rejected(b, "Inf reward");
  b = good;
  b[0].theta(0, 0) = std::nan("");
  expect_rejected(b, "NaN theta");
  b = good;
  b[0].rewards.resize(3);
  expect_rejected(b, "wrong length");
  expect_rejected({}, "empty batch");
  b = good;
  for (Rollout& r : b) r.aborted = true;
  expect_rejected(b, "all aborted");
  // Negative rewards are an error without a transform.
  PeppcerOptions none = peppcer_options();
  none.common.weighting.transform = RewardTransform::kNone;
  Peppcer strict(phi, before, none);
  b = good;
  b[3].rewards(2) = -100.0;  // makes Q_0..Q_2 negative
  const Result neg = strict.update(b);
  EXPECT_FALSE(neg.ok);
  EXPECT_EQ(strict.policy().mean, before.mean);
  // One aborted rollout is dropped and counted; the rest is used.
  b = good;
  b[4].aborted = true;
  const Result ok = l.update(b);
  EXPECT_TRUE(ok.ok) << ok.error;
  EXPECT_EQ(ok.rejected_rollouts, 1);
  EXPECT_EQ(l.version(), 1u);
}

TEST(Learners, ZeroInitialProjectionIsRejected) {
  const Eigen::MatrixXd phi = features(4, 8);
  LatentPolicy p = random_initial_policy(Eigen::MatrixXd::Zero(3, 4), 2, 0.1, 0.0, 1);
  EXPECT_THROW(Peppcer(phi, p, peppcer_options()), std::invalid_argument);
}

// with_initial_synergies: W's first k columns become the directions at the given norm, by hand
// here (3-4-5 triangle); the other columns, M and σ² are the random policy's.
TEST(Learners, InitialSynergiesReplaceWsFirstColumnsAtTheirNorm) {
  const LatentPolicy p = random_initial_policy(Eigen::MatrixXd::Constant(4, 3, 0.5), 3, 0.1, 0.2, 7);
  Eigen::MatrixXd d(4, 1);
  d << 3.0, 0.0, -4.0, 0.0;
  const LatentPolicy q = with_initial_synergies(p, d, 0.5);
  EXPECT_NEAR(q.projection(0, 0), 0.3, 1e-15);
  EXPECT_EQ(q.projection(1, 0), 0.0);
  EXPECT_NEAR(q.projection(2, 0), -0.4, 1e-15);
  EXPECT_EQ(q.projection(3, 0), 0.0);
  EXPECT_EQ(q.projection.rightCols(2), p.projection.rightCols(2));
  EXPECT_EQ(q.mean, p.mean);
  EXPECT_EQ(q.variance, p.variance);
  EXPECT_EQ(with_initial_synergies(p, Eigen::MatrixXd(4, 0), 0.5).projection, p.projection);
  Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(4, 1), nan = d;
  nan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(with_initial_synergies(p, Eigen::MatrixXd::Ones(5, 1), 0.5), std::invalid_argument);
  EXPECT_THROW(with_initial_synergies(p, Eigen::MatrixXd::Ones(4, 4), 0.5), std::invalid_argument);
  EXPECT_THROW(with_initial_synergies(p, zero, 0.5), std::invalid_argument);
  EXPECT_THROW(with_initial_synergies(p, nan, 0.5), std::invalid_argument);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity()})
    EXPECT_THROW(with_initial_synergies(p, d, bad), std::invalid_argument) << bad;
}

TEST(Learners, PowerAdaptiveEqualsPeppcerDiagonalAsWVanishes) {
  const Eigen::MatrixXd phi = features(5, 12);
  rt::Rng rng(8);
  const Toy toy{phi, random_matrix(rng, 4, 5)};
  PeppcerOptions po = peppcer_options();
  PowerOptions wo;
  wo.common = po.common;
  wo.adaptive_variance = true;
  Peppcer pe(phi, random_initial_policy(Eigen::MatrixXd::Zero(4, 5), 2, 0.05, 1e-9, 3), po);
  Power pw(phi, Eigen::MatrixXd::Zero(4, 5), Eigen::VectorXd::Constant(4, 0.05), wo);
  const RolloutBatch b = batch_of(pw, toy, rng, 20);
  ASSERT_TRUE(pe.update(b).ok);
  ASSERT_TRUE(pw.update(b).ok);
  EXPECT_LT((pe.policy().mean - pw.policy().mean).norm(), 1e-12);  // the mean step is the same
  EXPECT_LT((pe.policy().variance - pw.policy().variance).norm(), 1e-9 * pw.policy().variance.norm());
  EXPECT_FALSE((pw.policy().variance.array() == 0.05).all());  // it adapted
}

TEST(Learners, StaticPowerKeepsItsVariance) {
  const Eigen::MatrixXd phi = features(5, 12);
  rt::Rng rng(9);
  const Toy toy{phi, random_matrix(rng, 4, 5)};
  PowerOptions wo;
  wo.common.weighting.transform = RewardTransform::kExponential;
  Power pw(phi, Eigen::MatrixXd::Zero(4, 5), Eigen::VectorXd::Constant(4, 0.05), wo);
  ASSERT_TRUE(pw.update(batch_of(pw, toy, rng, 20)).ok);
  EXPECT_TRUE((pw.policy().variance.array() == 0.05).all());
}

TEST(Learners, VarianceLimitsHold) {
  const Eigen::MatrixXd phi = features(5, 12);
  rt::Rng rng(10);
  const Toy toy{phi, random_matrix(rng, 4, 5, 0.01)};
  PeppcerOptions o = peppcer_options();
  o.common.variance_floor = 1e-3;
  o.common.variance_ceiling = 2e-3;
  Peppcer pe(phi, random_initial_policy(Eigen::MatrixXd::Zero(4, 5), 2, 0.5, 0.1, 3), o);
  EXPECT_TRUE((pe.policy().variance.array() <= 2e-3).all());  // clamped at construction
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(pe.update(batch_of(pe, toy, rng, 20)).ok);
  EXPECT_TRUE((pe.policy().variance.array() >= 1e-3).all());
  EXPECT_TRUE((pe.policy().variance.array() <= 2e-3).all());
}

TEST(Learners, AllLearnersImproveAToyTask) {
  const Eigen::MatrixXd phi = features(5, 20);
  rt::Rng rng(12);
  const Toy toy{phi, random_matrix(rng, 4, 5, 0.5)};
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(4, 5);
  PeppcerOptions po = peppcer_options();
  PowerOptions wo;
  wo.common = po.common;
  CmaesOptions co;
  co.sigma0 = 0.3;
  co.lambda = 20;
  std::vector<std::unique_ptr<Learner>> ls;
  ls.push_back(std::make_unique<Peppcer>(phi, random_initial_policy(zero, 2, 0.09, 0.3, 1), po));
  po.noise = NoiseModel::kIsotropic;
  ls.push_back(std::make_unique<Peppcer>(phi, random_initial_policy(zero, 2, 0.09, 0.3, 1), po));
  ls.push_back(std::make_unique<Power>(phi, zero, Eigen::VectorXd::Constant(4, 0.01), wo));  // static σ = 0.1
  ls.push_back(std::make_unique<CmaesLearner>(zero, co));
  for (auto& l : ls) {
    const double e0 = toy.error(l->mean_theta());
    for (int i = 0; i < 60; ++i) {
      const Result r = l->update(batch_of(*l, toy, rng, l->rollouts_per_update()));
      ASSERT_TRUE(r.ok) << l->name() << ": " << r.error;
    }
    EXPECT_LT(toy.error(l->mean_theta()), 0.2 * e0) << l->name();
  }
}

// The update borrows the actions rollouts carry and stores the Θ φ products of those that carry
// none: a batch with every rollout's actions, the same batch without any, and a mix give the same
// policy, bit for bit, and that policy is the EM steps' on the actions held in a copy.
TEST(Learners, AnUpdateGivesTheSameWhetherRolloutsCarryTheirActionsOrNot) {
  const Eigen::MatrixXd phi = features(4, 12);
  rt::Rng rng(17);
  const Toy toy{phi, random_matrix(rng, 3, 4, 0.5)};
  PeppcerOptions o = peppcer_options();
  o.noise = NoiseModel::kDiagonal;
  o.common.rollouts_per_update = 8;
  o.common.variance_floor = 1e-300;  // the limits stay out of the comparison
  const LatentPolicy init = random_initial_policy(Eigen::MatrixXd::Zero(3, 4), 2, 0.05, 0.1, 3);
  Peppcer proposer(phi, init, o);
  RolloutBatch without = batch_of(proposer, toy, rng, 8);
  RolloutBatch with = without, mixed = without;
  for (Rollout& r : with) r.actions = r.theta * phi;
  for (std::size_t i = 0; i < mixed.size(); i += 2) mixed[i].actions = mixed[i].theta * phi;
  Peppcer a(phi, init, o), b(phi, init, o), c(phi, init, o);
  ASSERT_TRUE(a.update(with).ok);
  ASSERT_TRUE(b.update(without).ok);
  ASSERT_TRUE(c.update(mixed).ok);
  EXPECT_EQ(a.policy().mean, b.policy().mean);
  EXPECT_EQ(a.policy().projection, b.policy().projection);
  EXPECT_EQ(a.policy().variance, b.policy().variance);
  EXPECT_EQ(a.policy().mean, c.policy().mean);
  EXPECT_EQ(a.policy().projection, c.policy().projection);
  EXPECT_EQ(a.policy().variance, c.policy().variance);
  // The reference: the steps on a copy that holds the actions (Peppcer::step's order, one sweep).
  WeightedActions held;
  held.features = phi;
  for (const Rollout& r : with) held.actions.push_back(r.actions);
  std::vector<const Rollout*> ptrs;
  for (const Rollout& r : with) ptrs.push_back(&r);
  ASSERT_TRUE(compute_weights(ptrs, o.common.weighting, held.weights).ok);
  Eigen::MatrixXd mean;
  ASSERT_TRUE(update_mean(held, init.mean, o.common.ridge_relative, mean).ok);
  LatentPolicy work = init, next;
  work.mean = mean;
  ASSERT_TRUE(update_projection_and_variance(held, NoiseModel::kDiagonal, work, next).ok);
  EXPECT_EQ(a.policy().mean, mean);
  EXPECT_EQ(a.policy().projection, next.projection);
  EXPECT_EQ(a.policy().variance, next.variance.cwiseMax(o.common.variance_floor).cwiseMin(o.common.variance_ceiling));
}

TEST(Learners, ImportanceSamplingUsesTheBestK) {
  const Eigen::MatrixXd phi = features(4, 10);
  rt::Rng rng(13);
  const Toy toy{phi, random_matrix(rng, 3, 4, 0.5)};
  PowerOptions wo;
  wo.common.weighting.importance_best_k = 3;
  Power pw(phi, Eigen::MatrixXd::Zero(3, 4), Eigen::VectorXd::Constant(3, 0.05), wo);
  RolloutBatch b = batch_of(pw, toy, rng, 10);
  // Reference: the weighted least-squares mean of only the three highest-return rollouts.
  std::vector<std::size_t> idx(b.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return b[x].total_return() > b[y].total_return(); });
  RolloutBatch best{b[idx[0]], b[idx[1]], b[idx[2]]};
  PowerOptions plain = wo;
  plain.common.weighting.importance_best_k = 0;
  Power ref(phi, Eigen::MatrixXd::Zero(3, 4), Eigen::VectorXd::Constant(3, 0.05), plain);
  ASSERT_TRUE(pw.update(b).ok);
  ASSERT_TRUE(ref.update(best).ok);
  EXPECT_LT((pw.policy().mean - ref.policy().mean).norm(), 1e-12);
}

// The toy of the guard's ranking tests: 3 joints, 5 features, batches of 8, the guard at half the best.
struct GuardToy {
  Eigen::MatrixXd phi = features(5, 10);
  rt::Rng init{4};
  Toy toy{phi, random_matrix(init, 3, 5)};
  PeppcerOptions o = [] {
    PeppcerOptions p = peppcer_options();
    p.common.rollouts_per_update = 8;
    p.common.guard_fraction = 0.5;
    return p;
  }();
  LatentPolicy start = random_initial_policy(Eigen::MatrixXd::Zero(3, 5), 2, 0.05, 0.2, 5);
};

// The guard sent `l` back: its next update on `batch` is, bit for bit, the update of a learner
// started afresh from `record` (the toy's plain options) on the same batch.
void expect_next_update_from(Peppcer& l, const GuardToy& t, const LatentPolicy& record, const RolloutBatch& batch) {
  Peppcer from_record(t.phi, record, t.o);
  ASSERT_TRUE(from_record.update(batch).ok);
  ASSERT_TRUE(l.update(batch).ok);
  EXPECT_EQ(l.policy().mean, from_record.policy().mean);
  EXPECT_EQ(l.policy().projection, from_record.policy().projection);
  EXPECT_EQ(l.policy().variance, from_record.policy().variance);
}

// guard_prefers_success: the guard ranks a successful evaluation above every failed one, whatever
// the returns (the one-leg stand's fall that returned 4 times its stand, seed 104), and by return
// within each class; off, the success flag changes nothing.
TEST(Learners, GuardPrefersSuccessRanksASuccessfulEvaluationAboveAnyFailedOne) {
  const GuardToy t;
  const Eigen::MatrixXd& phi = t.phi;
  const Toy& toy = t.toy;
  const PeppcerOptions& o = t.o;
  PeppcerOptions prefers_options = o;
  prefers_options.common.guard_prefers_success = true;
  const LatentPolicy& start = t.start;
  Peppcer plain(phi, start, o), prefers(phi, start, prefers_options);
  rt::Rng rng_a(8), rng_b(8);
  // Version 0 fails with a high return; the update's policy succeeds with a quarter of it.
  EXPECT_FALSE(plain.observe_evaluation(0.056, false, false));
  EXPECT_FALSE(prefers.observe_evaluation(0.056, false, false));
  ASSERT_TRUE(plain.update(batch_of(plain, toy, rng_a, 8)).ok);
  ASSERT_TRUE(prefers.update(batch_of(prefers, toy, rng_b, 8)).ok);
  const LatentPolicy success = prefers.policy();
  EXPECT_TRUE(plain.observe_evaluation(0.015, true, false));     // < 0.5 x 0.056: the success is rejected
  EXPECT_FALSE(prefers.observe_evaluation(0.015, true, false));  // a success outranks the failure: the record
  // A failure after it, whatever it returns, is rejected, and the next update starts from the success.
  ASSERT_TRUE(prefers.update(batch_of(prefers, toy, rng_b, 8)).ok);
  EXPECT_TRUE(prefers.observe_evaluation(1.0, false, false));
  expect_next_update_from(prefers, t, success, batch_of(prefers, toy, rng_b, 8));
  EXPECT_EQ(prefers.guard_restores(), 1u);
  // Among successes, by return: within the fraction kept, under it rejected, above it the record.
  EXPECT_FALSE(prefers.observe_evaluation(0.008, true, false));  // >= 0.5 x 0.015
  ASSERT_TRUE(prefers.update(batch_of(prefers, toy, rng_b, 8)).ok);
  EXPECT_TRUE(prefers.observe_evaluation(0.007, true, false));   // < 0.5 x 0.015
  ASSERT_TRUE(prefers.update(batch_of(prefers, toy, rng_b, 8)).ok);
  EXPECT_FALSE(prefers.observe_evaluation(0.02, true, false));   // the record now
  ASSERT_TRUE(prefers.update(batch_of(prefers, toy, rng_b, 8)).ok);
  EXPECT_TRUE(prefers.observe_evaluation(0.0099, true, true));   // < 0.5 x 0.02, at the run's end: back at once
  EXPECT_EQ(prefers.guard_restores(), 3u);
  // Off: the two-argument form and a success flag judge alike.
  Peppcer off_a(phi, start, o), off_b(phi, start, o);
  EXPECT_FALSE(off_a.observe_evaluation(1.0, false));
  EXPECT_FALSE(off_b.observe_evaluation(1.0, true, false));
  rt::Rng rng_c(9), rng_d(9);
  ASSERT_TRUE(off_a.update(batch_of(off_a, toy, rng_c, 8)).ok);
  ASSERT_TRUE(off_b.update(batch_of(off_b, toy, rng_d, 8)).ok);
  EXPECT_TRUE(off_a.observe_evaluation(0.4, true));
  EXPECT_TRUE(off_b.observe_evaluation(0.4, true, true));
}

// guard_prefers_standing: an evaluation whose fall_metric is below the bar is a fall, ranked below every
// one that is not (a fall that returned 4 times a stand, seed 1022 of stop 39, is rejected and the
// next update starts from the stand), a success above both; within a class by return; a NaN metric
// is a fall, a missing one is not; off, the metrics change nothing.
TEST(Learners, GuardPrefersStandingRanksAFallBelowEveryStandAndASuccessAboveBoth) {
  const GuardToy t;
  const Eigen::MatrixXd& phi = t.phi;
  const Toy& toy = t.toy;
  const PeppcerOptions& o = t.o;
  PeppcerOptions fall_options = o;
  fall_options.common.fall_metric = "head_fraction";
  fall_options.common.fall_below = 0.9;
  fall_options.common.guard_prefers_standing = true;
  fall_options.common.guard_prefers_success = true;
  const auto stand = [](double r, double head) { return EvaluationOutcome{r, false, {{"x", 7.0}, {"head_fraction", head}}}; };
  const LatentPolicy& start = t.start;
  Peppcer plain(phi, start, o), guarded(phi, start, fall_options);
  rt::Rng rng_a(8), rng_b(8);
  EXPECT_FALSE(plain.observe_evaluation(stand(0.0025, 1.0), false));
  EXPECT_FALSE(guarded.observe_evaluation(stand(0.0025, 1.0), false));
  ASSERT_TRUE(plain.update(batch_of(plain, toy, rng_a, 8)).ok);
  ASSERT_TRUE(guarded.update(batch_of(guarded, toy, rng_b, 8)).ok);
  const LatentPolicy stood = guarded.policy();
  // A stand at the bar is no fall; it returns within the fraction: kept, the record (more return).
  EXPECT_FALSE(guarded.observe_evaluation(stand(0.003, 0.9), false));
  ASSERT_TRUE(plain.update(batch_of(plain, toy, rng_a, 8)).ok);
  ASSERT_TRUE(guarded.update(batch_of(guarded, toy, rng_b, 8)).ok);
  // A fall returning 4 times the stand: without the metric the record, with it rejected.
  EXPECT_FALSE(plain.observe_evaluation(stand(0.011, 0.4), false));
  EXPECT_TRUE(guarded.observe_evaluation(stand(0.011, 0.4), false));
  expect_next_update_from(guarded, t, stood, batch_of(guarded, toy, rng_b, 8));
  EXPECT_EQ(guarded.guard_restores(), 1u);
  // A NaN metric is a fall; a missing one is not (and 0.0016 >= 0.5 x 0.003 is kept).
  EXPECT_TRUE(guarded.observe_evaluation(stand(1.0, std::nan("")), false));
  ASSERT_TRUE(guarded.update(batch_of(guarded, toy, rng_b, 8)).ok);
  EXPECT_FALSE(guarded.observe_evaluation(EvaluationOutcome{0.0016, false, {{"x", 0.0}}}, false));
  ASSERT_TRUE(guarded.update(batch_of(guarded, toy, rng_b, 8)).ok);
  EXPECT_TRUE(guarded.observe_evaluation(stand(0.0014, 0.95), false));  // < 0.5 x 0.003: by return
  ASSERT_TRUE(guarded.update(batch_of(guarded, toy, rng_b, 8)).ok);
  // A success outranks the stands, even one returning less and under the head bar's class rule
  // (the task's success is its own judgement); after it a stand is rejected.
  EXPECT_FALSE(guarded.observe_evaluation(EvaluationOutcome{0.001, true, {{"head_fraction", 0.5}}}, false));
  ASSERT_TRUE(guarded.update(batch_of(guarded, toy, rng_b, 8)).ok);
  EXPECT_TRUE(guarded.observe_evaluation(stand(0.5, 1.0), true));  // at the run's end: back at once
  EXPECT_EQ(guarded.guard_restores(), 4u);
  // Without guard_prefers_standing the metrics change nothing: the outcome and the two-argument form agree.
  Peppcer off_a(phi, start, o), off_b(phi, start, o);
  EXPECT_FALSE(off_a.observe_evaluation(1.0, false));
  EXPECT_FALSE(off_b.observe_evaluation(stand(1.0, 0.1), false));
  rt::Rng rng_c(9), rng_d(9);
  ASSERT_TRUE(off_a.update(batch_of(off_a, toy, rng_c, 8)).ok);
  ASSERT_TRUE(off_b.update(batch_of(off_b, toy, rng_d, 8)).ok);
  EXPECT_FALSE(off_a.observe_evaluation(0.6, false));
  EXPECT_FALSE(off_b.observe_evaluation(stand(0.6, 0.1), false));
}

TEST(Learners, GuardStartsTheNextUpdateFromTheBestEvaluatedPolicyWhenAnEvaluationFallsBelowItsFraction) {
  const Eigen::MatrixXd phi = features(5, 10);
  rt::Rng init(4);
  const Toy toy{phi, random_matrix(init, 3, 5)};
  PeppcerOptions o = peppcer_options();
  o.common.rollouts_per_update = 8;
  o.common.weighting.importance_best_k = 4;  // the memory goes back with the policy
  PeppcerOptions off_options = o;
  o.common.guard_fraction = 0.5;
  Peppcer l(phi, random_initial_policy(Eigen::MatrixXd::Zero(3, 5), 2, 0.05, 0.2, 5), o);
  const LatentPolicy start = l.policy();
  rt::Rng rng(8);
  EXPECT_FALSE(l.observe_evaluation(1.0, false));  // the first evaluation is the record
  ASSERT_TRUE(l.update(batch_of(l, toy, rng, 8)).ok);
  EXPECT_FALSE(l.observe_evaluation(0.6, false));  // worse, but within the fraction: kept
  ASSERT_TRUE(l.update(batch_of(l, toy, rng, 8)).ok);
  const LatentPolicy after_two = l.policy();
  ASSERT_EQ(l.version(), 2u);
  EXPECT_TRUE(l.observe_evaluation(0.4, false));   // < 0.5 × 1.0: rejected ...
  EXPECT_EQ(l.policy().mean, after_two.mean);       // ... but sampling stays on it until the update
  EXPECT_EQ(l.version(), 2u);
  EXPECT_EQ(l.guard_restores(), 0u);
  // The next update is the update of the version-0 policy with its (empty) memory — an unguarded
  // learner started there — from this batch, sampled around the rejected policy.
  const RolloutBatch batch = batch_of(l, toy, rng, 8);
  Peppcer from_start(phi, start, off_options);
  ASSERT_TRUE(from_start.update(batch).ok);
  ASSERT_TRUE(l.update(batch).ok);
  EXPECT_EQ(l.version(), 3u);
  EXPECT_EQ(l.guard_restores(), 1u);
  EXPECT_EQ(l.policy().mean, from_start.policy().mean);
  EXPECT_EQ(l.policy().projection, from_start.policy().projection);
  EXPECT_EQ(l.policy().variance, from_start.policy().variance);
  Peppcer from_after_two(phi, after_two, off_options);
  ASSERT_TRUE(from_after_two.update(batch).ok);
  EXPECT_NE(l.policy().mean, from_after_two.policy().mean);
  // `now` (the end of a run): back at once, a new version, sampled from.
  EXPECT_TRUE(l.observe_evaluation(0.2, true));
  EXPECT_EQ(l.version(), 4u);
  EXPECT_EQ(l.guard_restores(), 2u);
  EXPECT_EQ(l.policy().mean, start.mean);
  EXPECT_EQ(l.policy().projection, start.projection);
  EXPECT_EQ(l.policy().variance, start.variance);
  rt::PolicyParams<Cap> rp;
  ASSERT_TRUE(rt::ok(rp.resize({3, 5, 2})));
  rp.mean = start.mean;
  rp.projection = start.projection;
  rp.variance = start.variance;
  rt::Rng a(21), b(21);
  EpisodeParams from_learner, from_rt;
  ASSERT_TRUE(l.propose(a, from_learner).ok);
  ASSERT_TRUE(rt::ok(rt::sample_episode(rp, b, 1, from_rt)));
  EXPECT_EQ(from_learner.theta, from_rt.theta);
  // A lower re-measurement of the restored policy lowers the record; it is not rejected again.
  EXPECT_FALSE(l.observe_evaluation(0.3, false));
  ASSERT_TRUE(l.update(batch_of(l, toy, rng, 8)).ok);
  EXPECT_EQ(l.guard_restores(), 2u);
  EXPECT_FALSE(l.observe_evaluation(0.2, false));  // 0.2 >= 0.5 × 0.3
  EXPECT_TRUE(l.observe_evaluation(0.1, false));   // < 0.5 × 0.3
  // A failed update changes nothing, the rejection stays pending.
  const LatentPolicy before_failure = l.policy();
  EXPECT_FALSE(l.update(RolloutBatch{}).ok);
  EXPECT_EQ(l.policy().mean, before_failure.mean);
  EXPECT_EQ(l.guard_restores(), 2u);
  ASSERT_TRUE(l.update(batch_of(l, toy, rng, 8)).ok);
  EXPECT_EQ(l.guard_restores(), 3u);
  // Off (the default): never rejects.
  Peppcer off(phi, start, off_options);
  EXPECT_FALSE(off.observe_evaluation(1.0, false));
  ASSERT_TRUE(off.update(batch_of(off, toy, rng, 8)).ok);
  EXPECT_FALSE(off.observe_evaluation(1e-9, true));
  EXPECT_EQ(off.version(), 1u);
  o.common.guard_fraction = 1.5;
  EXPECT_THROW(Peppcer(phi, start, o), std::invalid_argument);
}

// exploration_rate η: the same batch through an undamped learner (η = 1, the paper's EM) gives the
// EM's candidate; the damped learner's policy must be that candidate with each joint's total
// variance v = ψ + ‖W_j‖² moved geometrically, v = v_old^(1−η) v_EM^η, and the EM's shape kept
// (ψ_j / ‖W_j‖² and W_j's direction), the mean untouched. Checked by the closed form per joint.
TEST(Learners, ExplorationRateMovesEachJointsExplorationVarianceGeometricallyAndKeepsTheEmShape) {
  const Eigen::MatrixXd phi = features(5, 10);
  rt::Rng init(6);
  const Toy toy{phi, random_matrix(init, 4, 5)};
  PeppcerOptions o = peppcer_options();
  o.common.rollouts_per_update = 10;
  const LatentPolicy start = random_initial_policy(Eigen::MatrixXd::Zero(4, 5), 2, 0.05, 0.2, 7);
  for (const double eta : {0.25, 0.5}) {
    Peppcer paper(phi, start, o);
    PeppcerOptions damped_options = o;
    damped_options.common.exploration_rate = eta;
    Peppcer damped(phi, start, damped_options);
    rt::Rng rng(9);
    const RolloutBatch batch = batch_of(paper, toy, rng, 10);
    ASSERT_TRUE(paper.update(batch).ok);
    ASSERT_TRUE(damped.update(batch).ok);
    const LatentPolicy& em = paper.policy();
    const LatentPolicy& got = damped.policy();
    EXPECT_EQ(got.mean, em.mean);
    bool any_moved = false;
    for (Eigen::Index j = 0; j < 4; ++j) {
      const double v_old = start.variance(j) + start.projection.row(j).squaredNorm();
      const double v_em = em.variance(j) + em.projection.row(j).squaredNorm();
      const double v_got = got.variance(j) + got.projection.row(j).squaredNorm();
      EXPECT_NEAR(std::log(v_got), (1.0 - eta) * std::log(v_old) + eta * std::log(v_em), 1e-12) << "joint " << j;
      EXPECT_NEAR(got.variance(j) / v_got, em.variance(j) / v_em, 1e-12);
      const Eigen::RowVectorXd dir_em = em.projection.row(j).normalized();
      EXPECT_NEAR((got.projection.row(j).normalized() - dir_em).norm(), 0.0, 1e-12);
      if (std::abs(std::log(v_got / v_em)) > 1e-3) any_moved = true;
    }
    EXPECT_TRUE(any_moved) << "the EM's estimate should differ from the start on this batch";
  }
  // η = 1 is the paper's update, bit for bit; outside (0, 1] is refused.
  PeppcerOptions one = o;
  one.common.exploration_rate = 1.0;
  Peppcer a(phi, start, o), b(phi, start, one);
  rt::Rng r1(3), r2(3);
  ASSERT_TRUE(a.update(batch_of(a, toy, r1, 10)).ok);
  ASSERT_TRUE(b.update(batch_of(b, toy, r2, 10)).ok);
  EXPECT_EQ(a.policy().variance, b.policy().variance);
  EXPECT_EQ(a.policy().projection, b.policy().projection);
  for (const double bad : {0.0, -0.1, 1.5, std::nan("")}) {
    one.common.exploration_rate = bad;
    EXPECT_THROW(Peppcer(phi, start, one), std::invalid_argument) << bad;
  }
}

// The elitist tests' toy: D = 4, P = 5, n = 2, batches of 10, residuals about the sampling mean
// (so that W and the variances do not depend on the mean step).
struct ElitistToy {
  Eigen::MatrixXd phi = features(5, 10);
  rt::Rng init{8};
  Toy toy{phi, random_matrix(init, 4, 5)};
  PeppcerOptions o = [] {
    PeppcerOptions p = peppcer_options();
    p.common.rollouts_per_update = 10;
    p.common.residual_mean = ResidualMean::kSampling;
    return p;
  }();
  LatentPolicy start = random_initial_policy(Eigen::MatrixXd::Zero(4, 5), 2, 0.05, 0.2, 7);
  PeppcerOptions elitist_options = [this] {
    PeppcerOptions p = o;
    p.common.elitist_mean = true;
    return p;
  }();
  // The elitist options with elite_miss_shrink = f about a successful elite, its bar half the
  // elite's return.
  PeppcerOptions miss_shrink_options(double f) const {
    PeppcerOptions p = elitist_options;
    p.common.elitist_prefers_success = true;
    p.common.guard_fraction = 0.5;
    p.common.elite_miss_shrink = f;
    return p;
  }
};

// Gives a rollout the total return `total`, spread evenly over its steps.
void set_total_return(Rollout& r, double total) {
  r.rewards.setConstant(total / static_cast<double>(r.rewards.size()));
  r.terminal_reward = 0.0;
}

// The brute-force record the elitist learner must match: the highest return over every rollout
// told so far, and its Θ (the first of equal returns).
void track_best(const RolloutBatch& batch, double& best, Eigen::MatrixXd& best_theta) {
  for (const Rollout& r : batch)
    if (r.total_return() > best) {
      best = r.total_return();
      best_theta = r.theta;
    }
}

// elitist_mean: after each update the mean is the Θ of the highest-return rollout seen so far
// (found here by brute force over every rollout told), W and the variances exactly the paper EM's
// from the same batches (residuals about the sampling mean, so the mean step does not feed them);
// a later batch that is worse everywhere leaves the mean where it was. Both learners are told the
// same rollouts (drawn around the elitist learner's mean).
TEST(Learners, ElitistMeanIsTheBestRolloutSoFarAndLeavesTheEmsExploration) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  const Toy& toy = t.toy;
  const PeppcerOptions& o = t.o;
  const LatentPolicy& start = t.start;
  Peppcer elitist(phi, start, t.elitist_options);
  rt::Rng rng(21);
  double best = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd best_theta;
  LatentPolicy before = start;
  for (int update = 0; update < 4; ++update) {
    RolloutBatch batch = batch_of(elitist, toy, rng, 10);
    if (update == 3) {  // every rollout of this batch worse than the best so far
      for (Rollout& r : batch) r.rewards.setConstant(best / static_cast<double>(r.rewards.size()) - 1.0);
    }
    track_best(batch, best, best_theta);
    Peppcer paper(phi, before, o);  // the paper's EM from the same policy and batch
    ASSERT_TRUE(paper.update(batch).ok);
    ASSERT_TRUE(elitist.update(batch).ok);
    EXPECT_EQ(elitist.policy().mean, best_theta) << "update " << update;
    EXPECT_NE(paper.policy().mean, best_theta) << "the weighted mean must differ for the test to mean anything";
    EXPECT_EQ(elitist.policy().projection, paper.policy().projection) << "update " << update;
    EXPECT_EQ(elitist.policy().variance, paper.policy().variance) << "update " << update;
    EXPECT_EQ(elitist.elite_return(), best);
    // The mean policy, run noise-free on this deterministic task, returns the best return so far.
    const Eigen::MatrixXd diff = (elitist.policy().mean - toy.target_theta) * phi;
    EXPECT_NEAR((-diff.colwise().squaredNorm().array()).exp().sum(), best, 1e-12 * std::abs(best));
    before = elitist.policy();
  }
}

// elitist_min_return: while no rollout has returned at least the threshold the elitist learner is
// the paper's EM, bit for bit (mean, W, variances of an elitist-off learner told the same batches);
// the update after the first rollout at or above it puts the mean on the best rollout so far (a
// brute-force argmax over every rollout told, including the ones before the threshold was met),
// and from then on it stays elitist.
TEST(Learners, ElitistMinReturnKeepsThePapersEmUntilARolloutReachesIt) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  const Toy& toy = t.toy;
  const PeppcerOptions& o = t.o;
  const LatentPolicy& start = t.start;
  // The threshold: above every return of the first two batches (drawn here once to find it); the
  // third batch is made to contain one rollout that returns it exactly.
  PeppcerOptions elitist_options = t.elitist_options;
  Peppcer paper(phi, start, o);
  rt::Rng rng(21);
  double best = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd best_theta;
  std::vector<RolloutBatch> batches;
  for (int update = 0; update < 2; ++update) {
    batches.push_back(batch_of(paper, toy, rng, 10));
    ASSERT_TRUE(paper.update(batches.back()).ok);
    for (const Rollout& r : batches.back())
      if (r.total_return() > best) best = r.total_return();
  }
  const double threshold = best + 1e-3;
  elitist_options.common.elitist_min_return = threshold;
  Peppcer gated(phi, start, elitist_options);
  Peppcer reference(phi, start, o);
  best = -std::numeric_limits<double>::infinity();
  for (int update = 0; update < 4; ++update) {
    RolloutBatch batch = update < 2 ? batches[static_cast<std::size_t>(update)] : batch_of(gated, toy, rng, 10);
    if (update == 2) {  // one rollout of this batch returns the threshold exactly
      Rollout& r = batch[3];
      r.rewards.setZero();
      r.rewards(0) = threshold;
      ASSERT_EQ(r.total_return(), threshold);
    }
    track_best(batch, best, best_theta);
    Peppcer paper_step(phi, gated.policy(), o);  // the paper's EM from the gated learner's policy
    ASSERT_TRUE(paper_step.update(batch).ok);
    ASSERT_TRUE(gated.update(batch).ok);
    if (update < 2) {
      ASSERT_TRUE(reference.update(batch).ok);
      EXPECT_EQ(gated.policy().mean, reference.policy().mean) << "update " << update;
      EXPECT_NE(gated.policy().mean, best_theta) << "update " << update;
    } else {
      EXPECT_EQ(gated.policy().mean, best_theta) << "update " << update;
    }
    EXPECT_EQ(gated.policy().projection, paper_step.policy().projection) << "update " << update;
    EXPECT_EQ(gated.policy().variance, paper_step.policy().variance) << "update " << update;
    EXPECT_EQ(gated.elite_return(), best) << "update " << update;
  }
  // The options are checked.
  PeppcerOptions bad = elitist_options;
  bad.common.elitist_min_return = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Peppcer(phi, start, bad), std::invalid_argument);
  bad.common.elitist_min_return = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Peppcer(phi, start, bad), std::invalid_argument);
}

// elitist_prefers_success: a rollout the task called a success (Rollout::task_success) outranks every
// other, and a successful elite is the mean whatever its return. Three learners are told the same
// batches (no success in the first two, then successes that are never a batch's best return):
// - with a threshold above every return, it is the paper's EM bit for bit until the first success,
//   then the mean is the best-returning *successful* rollout so far (brute force over every rollout
//   told), not the best-returning one; W and the variances are the paper's EM step throughout;
// - with no threshold, it is the plain elitist learner bit for bit until the first success, then
//   the same successful rollout.
TEST(Learners, ElitistPrefersSuccessTakesTheBestSuccessfulRolloutOnceThereIsOne) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  const PeppcerOptions& o = t.o;
  PeppcerOptions prefers = t.elitist_options;
  prefers.common.elitist_prefers_success = true;
  PeppcerOptions prefers_high = prefers;
  prefers_high.common.elitist_min_return = 1e300;
  Peppcer gated(phi, t.start, prefers_high), ungated(phi, t.start, prefers), plain(phi, t.start, t.elitist_options);
  Peppcer reference(phi, t.start, o);
  rt::Rng rng(21);
  double best_success = -std::numeric_limits<double>::infinity(), best_any = best_success;
  Eigen::MatrixXd best_success_theta, best_any_theta;
  bool elite_was_not_the_best = false;
  for (int update = 0; update < 5; ++update) {
    RolloutBatch batch = batch_of(gated, t.toy, rng, 10);
    std::size_t batch_best = 0;
    for (std::size_t i = 1; i < batch.size(); ++i)
      if (batch[i].total_return() > batch[batch_best].total_return()) batch_best = i;
    for (std::size_t i = 0; i < batch.size(); ++i) batch[i].task_success = update >= 2 && i % 3 == 1 && i != batch_best;
    track_best(batch, best_any, best_any_theta);
    for (const Rollout& r : batch)
      if (r.task_success && r.total_return() > best_success) {
        best_success = r.total_return();
        best_success_theta = r.theta;
      }
    Peppcer paper_step(phi, gated.policy(), o);
    ASSERT_TRUE(paper_step.update(batch).ok);
    ASSERT_TRUE(gated.update(batch).ok);
    ASSERT_TRUE(ungated.update(batch).ok);
    ASSERT_TRUE(plain.update(batch).ok);
    if (update < 2) {
      ASSERT_TRUE(reference.update(batch).ok);
      EXPECT_EQ(gated.policy().mean, reference.policy().mean) << "update " << update;
      EXPECT_EQ(ungated.policy().mean, plain.policy().mean) << "update " << update;
      EXPECT_EQ(ungated.policy().mean, best_any_theta) << "update " << update;
      EXPECT_FALSE(gated.elite_is_success());
    } else {
      EXPECT_EQ(gated.policy().mean, best_success_theta) << "update " << update;
      EXPECT_EQ(ungated.policy().mean, best_success_theta) << "update " << update;
      EXPECT_EQ(gated.elite_return(), best_success) << "update " << update;
      EXPECT_TRUE(gated.elite_is_success());
      elite_was_not_the_best = elite_was_not_the_best || best_success < best_any;
    }
    EXPECT_EQ(gated.policy().projection, paper_step.policy().projection) << "update " << update;
    EXPECT_EQ(gated.policy().variance, paper_step.policy().variance) << "update " << update;
  }
  EXPECT_TRUE(elite_was_not_the_best) << "the best successful rollout must differ from the best one for the test to mean anything";
  EXPECT_EQ(plain.policy().mean, best_any_theta);  // without the option: the best return
}

// elitist_prefers_standing: a rollout whose fall_metric is under the bar never becomes the elite.
// Told batches whose best-returning rollout always falls, the mean is the best-returning rollout
// that stood (brute force over every rollout told), and while none has stood, the EM's own step
// (the paper's, from the same policy and batch); without the option, the best-returning fall.
TEST(Learners, ElitistPrefersStandingNeverTakesAFallAsTheMean) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  PeppcerOptions standing = t.elitist_options;
  standing.common.fall_metric = "head_fraction";
  standing.common.fall_below = 0.9;
  standing.common.elitist_prefers_standing = true;
  Peppcer prefers(phi, t.start, standing), plain(phi, t.start, t.elitist_options);
  rt::Rng rng(23);
  double best_stand = -std::numeric_limits<double>::infinity(), best_any = best_stand;
  Eigen::MatrixXd best_stand_theta, best_any_theta;
  for (int update = 0; update < 5; ++update) {
    RolloutBatch batch = batch_of(prefers, t.toy, rng, 10);
    std::size_t batch_best = 0;
    for (std::size_t i = 1; i < batch.size(); ++i)
      if (batch[i].total_return() > batch[batch_best].total_return()) batch_best = i;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const bool fell = update == 0 || i == batch_best || i % 4 == 0;
      batch[i].metrics = {{"head_fraction", fell ? 0.2 : 1.0}};
      if (!fell && batch[i].total_return() > best_stand) {
        best_stand = batch[i].total_return();
        best_stand_theta = batch[i].theta;
      }
    }
    track_best(batch, best_any, best_any_theta);
    Peppcer paper_step(phi, prefers.policy(), t.o);
    ASSERT_TRUE(paper_step.update(batch).ok);
    ASSERT_TRUE(prefers.update(batch).ok);
    ASSERT_TRUE(plain.update(batch).ok);
    if (update == 0) {
      EXPECT_EQ(prefers.policy().mean, paper_step.policy().mean);  // nothing stood: no elite
      EXPECT_EQ(prefers.elite_return(), -std::numeric_limits<double>::infinity());
    } else {
      EXPECT_EQ(prefers.policy().mean, best_stand_theta) << "update " << update;
      EXPECT_EQ(prefers.elite_return(), best_stand) << "update " << update;
      EXPECT_LT(best_stand, best_any) << "update " << update;
    }
    EXPECT_EQ(prefers.policy().projection, paper_step.policy().projection) << "update " << update;
    EXPECT_EQ(prefers.policy().variance, paper_step.policy().variance) << "update " << update;
    EXPECT_EQ(plain.policy().mean, best_any_theta) << "update " << update;  // without it: the best fall
  }
}

// elite_from_evaluations: a successful evaluation of the mean policy is an elite candidate. Told
// the same batches (no rollout a success until the fourth), a learner with it keeps the evaluated
// mean as its mean from the update after the evaluation, although every later rollout returns more
// (without it the mean is the best-returning rollout's Θ); a failed evaluation, and a successful one
// returning less than the elite, change nothing; a successful rollout returning more replaces it.
TEST(Learners, EliteFromEvaluationsKeepsASuccessfulEvaluationAsTheMean) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  PeppcerOptions prefers = t.elitist_options;
  prefers.common.elitist_prefers_success = true;
  PeppcerOptions from_evals = prefers;
  from_evals.common.elite_from_evaluations = true;
  Peppcer with(phi, t.start, from_evals);
  rt::Rng rng(31);
  ASSERT_TRUE(with.update(batch_of(with, t.toy, rng, 10)).ok);  // an ordinary elitist step first
  // `with` is evaluated a success at a return below every rollout it will be told.
  const Eigen::MatrixXd evaluated = with.policy().mean;
  EXPECT_FALSE(with.observe_evaluation(-1e6, false, false));  // a failure: not a candidate
  EXPECT_FALSE(with.elite_is_success());
  EXPECT_FALSE(with.observe_evaluation(-1e3, true, false));
  EXPECT_TRUE(with.elite_is_success());
  EXPECT_EQ(with.elite_theta(), evaluated);
  EXPECT_EQ(with.elite_return(), -1e3);
  EXPECT_FALSE(with.observe_evaluation(-2e3, true, false));  // a lower success: the elite stays
  EXPECT_EQ(with.elite_return(), -1e3);
  EXPECT_FALSE(with.observe_evaluation(-999.0, true, false));  // a higher one (a re-measurement): the elite
  EXPECT_EQ(with.elite_return(), -999.0);
  for (int update = 0; update < 4; ++update) {
    RolloutBatch batch = batch_of(with, t.toy, rng, 10);
    double best = -std::numeric_limits<double>::infinity();
    Eigen::MatrixXd best_theta;
    track_best(batch, best, best_theta);
    ASSERT_GT(best, -999.0);
    if (update == 3) {
      for (Rollout& r : batch) r.task_success = r.total_return() == best;
    }
    Peppcer told_without(phi, with.policy(), prefers);  // the same batch without the option
    ASSERT_TRUE(told_without.update(batch).ok);
    ASSERT_TRUE(with.update(batch).ok);
    if (update < 3) {
      EXPECT_EQ(with.policy().mean, evaluated) << "update " << update;
      EXPECT_EQ(told_without.policy().mean, best_theta) << "update " << update;
    } else {
      EXPECT_EQ(with.policy().mean, best_theta);  // a successful rollout returning more
      EXPECT_EQ(with.elite_return(), best);
    }
    // W and the variances are the EM's either way.
    EXPECT_EQ(with.policy().projection, told_without.policy().projection) << "update " << update;
    EXPECT_EQ(with.policy().variance, told_without.policy().variance) << "update " << update;
  }
  // The option needs the elitist mean that prefers success.
  PeppcerOptions bad = t.elitist_options;
  bad.common.elite_from_evaluations = true;
  EXPECT_THROW(Peppcer(phi, t.start, bad), std::invalid_argument);
}

// elite_miss_shrink: with the elitist mean on a successful elite, an update whose batch has no
// rollout returning guard_fraction × the elite's return or more keeps the previous exploration
// times the factor (σ² × f, W × √f: checked against the policy before the update, not against the
// learner's own arithmetic); every other update's exploration is the paper EM's from the same
// policy and batch, bit for bit (before the first success even a batch that misses, and after it a
// batch with one rollout over the bar). The mean stays the elite throughout, and the misses are
// counted.
TEST(Learners, EliteMissShrinkNarrowsTheExplorationOnlyWhenABatchMissesASuccessfulElite) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  Peppcer l(phi, t.start, t.miss_shrink_options(0.25));
  rt::Rng rng(23);
  double elite = -std::numeric_limits<double>::infinity();
  for (int update = 0; update < 5; ++update) {
    RolloutBatch batch = batch_of(l, t.toy, rng, 10);
    if (update == 2) batch[4].task_success = true;  // the first success
    const double success_return = update == 2 ? batch[4].total_return() : elite;
    // Updates 1 and 3 miss: every rollout under half the record, one just under (update 1's record is
    // not a success).
    const double record = update == 1 ? l.elite_return() : success_return;
    if (update == 1 || update == 3) {
      for (std::size_t i = 0; i < batch.size(); ++i) set_total_return(batch[i], 0.1 * record * (1.0 + 0.01 * static_cast<double>(i)));
      set_total_return(batch[7], 0.49 * record);  // just under the bar
    }
    if (update == 4) {  // one rollout just over the bar, the rest far under it
      for (std::size_t i = 0; i < batch.size(); ++i) set_total_return(batch[i], 0.1 * elite * (1.0 + 0.01 * static_cast<double>(i)));
      set_total_return(batch[7], 0.51 * elite);
    }
    if (update >= 2) elite = success_return;
    const LatentPolicy before = l.policy();
    PeppcerOptions paper_options = t.o;
    Peppcer paper(phi, before, paper_options);
    ASSERT_TRUE(paper.update(batch).ok);
    ASSERT_TRUE(l.update(batch).ok);
    if (update == 3) {
      EXPECT_EQ(l.policy().variance, (before.variance * 0.25).eval());
      EXPECT_EQ(l.policy().projection, (before.projection * 0.5).eval());
      EXPECT_NE(l.policy().variance, paper.policy().variance) << "the EM's estimate must differ for the test to mean anything";
    } else {
      EXPECT_EQ(l.policy().projection, paper.policy().projection) << "update " << update;
      EXPECT_EQ(l.policy().variance, paper.policy().variance) << "update " << update;
    }
    if (update >= 2) {
      EXPECT_TRUE(l.elite_is_success());
      EXPECT_EQ(l.elite_return(), elite);
      EXPECT_EQ(l.policy().mean, l.elite_theta());
    }
    EXPECT_EQ(l.elite_misses(), update >= 3 ? 1u : 0u) << "update " << update;
    const auto counters = l.counters();  // what the run summary writes
    ASSERT_EQ(counters.size(), 2u);
    EXPECT_EQ(counters[1], std::make_pair(std::string("elite_misses"), l.elite_misses()));
  }
}

// elite_hit_share: about a successful elite, a batch counts as a miss when fewer than
// max(1, ⌈share × N⌉) of its rollouts return guard_fraction × the elite's return or more. Two
// learners see the same batches, one with the share (0.3 of 10: 3 hits needed) and one without (one
// hit is enough). A batch with 2 hits narrows the first one's exploration by the factor (checked
// against the policy before the update) and leaves the second's the paper EM's; a batch with 3
// hits gives both the paper EM's exploration, bit for bit.
TEST(Learners, EliteHitShareCountsABatchWithTooFewRolloutsNearTheEliteAsAMiss) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  PeppcerOptions sharing = t.miss_shrink_options(0.25);
  sharing.common.elite_hit_share = 0.3;
  Peppcer one_hit(phi, t.start, t.miss_shrink_options(0.25)), share_of_hits(phi, t.start, sharing);
  rt::Rng rng(29);
  // Update 0 holds the first success (return 1) and 3 rollouts near it; update 1 has 2 near it,
  // update 2 has 3. The others return a tenth of it, so the elite stays rollout 4 of update 0.
  const int near_elite[] = {3, 2, 3};
  for (int update = 0; update < 3; ++update) {
    RolloutBatch batch = batch_of(one_hit, t.toy, rng, 10);
    for (std::size_t i = 0; i < batch.size(); ++i) set_total_return(batch[i], 0.1 * (1.0 + 0.01 * static_cast<double>(i)));
    for (int i = 0; i < near_elite[update]; ++i) set_total_return(batch[static_cast<std::size_t>(i)], 0.6);
    if (update == 0) {
      batch[4].task_success = true;
      set_total_return(batch[4], 1.0);
    }
    const LatentPolicy before_one = one_hit.policy(), before_share = share_of_hits.policy();
    Peppcer paper_one(phi, before_one, t.o), paper_share(phi, before_share, t.o);
    ASSERT_TRUE(paper_one.update(batch).ok);
    ASSERT_TRUE(paper_share.update(batch).ok);
    ASSERT_TRUE(one_hit.update(batch).ok);
    ASSERT_TRUE(share_of_hits.update(batch).ok);
    EXPECT_EQ(one_hit.policy().projection, paper_one.policy().projection) << "update " << update;
    EXPECT_EQ(one_hit.policy().variance, paper_one.policy().variance) << "update " << update;
    if (update == 1) {
      EXPECT_EQ(share_of_hits.policy().variance, (before_share.variance * 0.25).eval());
      EXPECT_EQ(share_of_hits.policy().projection, (before_share.projection * 0.5).eval());
      EXPECT_NE(share_of_hits.policy().variance, paper_share.policy().variance)
          << "the EM's estimate must differ for the test to mean anything";
    } else {
      EXPECT_EQ(share_of_hits.policy().projection, paper_share.policy().projection) << "update " << update;
      EXPECT_EQ(share_of_hits.policy().variance, paper_share.policy().variance) << "update " << update;
    }
    EXPECT_TRUE(share_of_hits.elite_is_success());
    EXPECT_EQ(share_of_hits.elite_return(), 1.0);
    EXPECT_EQ(share_of_hits.policy().mean, share_of_hits.elite_theta());
    EXPECT_EQ(one_hit.elite_misses(), 0u) << "update " << update;
    EXPECT_EQ(share_of_hits.elite_misses(), update >= 1 ? 1u : 0u) << "update " << update;
  }
}

TEST(Learners, EliteHitShareIsCheckedAtConstruction) {
  ElitistToy t;
  PeppcerOptions o = t.elitist_options;
  o.common.guard_fraction = 0.5;
  o.common.elite_miss_shrink = 0.5;
  for (double bad : {-0.1, 1.1, std::nan("")}) {
    o.common.elite_hit_share = bad;
    EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument) << bad;
  }
  o.common.elite_hit_share = 1.0;
  EXPECT_NO_THROW(Peppcer(t.phi, t.start, o));
  o.common.elite_miss_shrink = 1.0;  // the share says what a miss is; without the shrink it would do nothing
  EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument);
}

TEST(Learners, EliteMissShrinkIsCheckedAtConstruction) {
  ElitistToy t;
  PeppcerOptions o = t.elitist_options;
  o.common.guard_fraction = 0.5;
  for (double bad : {0.0, -0.5, 1.5, std::nan("")}) {
    o.common.elite_miss_shrink = bad;
    EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument) << bad;
  }
  o.common.elite_miss_shrink = 0.5;
  EXPECT_NO_THROW(Peppcer(t.phi, t.start, o));
  o.common.guard_fraction = 0.0;  // the bar is guard_fraction × the elite's return
  EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument);
  o.common.guard_fraction = 0.5;
  o.common.elitist_mean = false;
  EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument);
}

// elite_variance_floor: before the first success the variances are floored at variance_floor, from
// the update whose batch holds it on at elite_variance_floor instead; each update's W and variances are checked
// against the paper EM (no elitism) stepped from the same policy with the same batch and that
// update's floor. The floor is set above the EM's estimates, so the test sees the floor act: the
// variances sit at variance_floor before the success and go below it after.
TEST(Learners, EliteVarianceFloorTakesOverOnceTheMeanIsASuccessfulElite) {
  ElitistToy t;
  const Eigen::MatrixXd& phi = t.phi;
  const double floor = 0.5, elite_floor = 1e-6;  // the toy's EM estimates lie between the two
  PeppcerOptions o = t.elitist_options;
  o.common.elitist_prefers_success = true;
  o.common.variance_floor = floor;
  o.common.elite_variance_floor = elite_floor;
  Peppcer l(phi, t.start, o);
  rt::Rng rng(29);
  bool went_below_floor = false;
  for (int update = 0; update < 5; ++update) {
    RolloutBatch batch = batch_of(l, t.toy, rng, 10);
    if (update == 2) batch[3].task_success = true;  // the first success
    const LatentPolicy before = l.policy();
    PeppcerOptions paper_options = t.o;
    paper_options.common.variance_floor = update >= 2 ? elite_floor : floor;
    Peppcer paper(phi, before, paper_options);
    ASSERT_TRUE(paper.update(batch).ok);
    ASSERT_TRUE(l.update(batch).ok);
    EXPECT_EQ(l.policy().variance, paper.policy().variance) << "update " << update;
    EXPECT_EQ(l.policy().projection, paper.policy().projection) << "update " << update;
    EXPECT_EQ(l.elite_is_success(), update >= 2) << "update " << update;
    if (update < 2) {
      EXPECT_EQ(l.policy().variance.minCoeff(), floor) << "update " << update;
    } else {
      went_below_floor = went_below_floor || l.policy().variance.minCoeff() < floor;
    }
  }
  EXPECT_TRUE(went_below_floor) << "the EM's estimates must lie under variance_floor for the test to mean anything";
}

TEST(Learners, EliteVarianceFloorIsCheckedAtConstruction) {
  ElitistToy t;
  PeppcerOptions o = t.elitist_options;
  o.common.variance_ceiling = 1.0;
  for (double bad : {-1e-6, std::nan(""), 2.0, std::numeric_limits<double>::infinity()}) {
    o.common.elite_variance_floor = bad;
    EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument) << bad;
  }
  o.common.elite_variance_floor = 1e-9;
  EXPECT_NO_THROW(Peppcer(t.phi, t.start, o));
  o.common.elitist_mean = false;
  EXPECT_THROW(Peppcer(t.phi, t.start, o), std::invalid_argument);
}

// mirrored_sampling: proposals come in pairs whose Z and E are exact negatives (Θ₁ + Θ₂ = 2M to
// rounding), the first of each pair is what the unmirrored learner draws with the same generator
// state, an odd batch's unpaired draw is not mirrored after the update (the pair would straddle two
// policies), and ids stay unique. Over many pairs each sample's spread is eq. 9's: the empirical
// covariance of one Θ entry against W Wᵀ + σ² I's.
TEST(Learners, MirroredSamplingProposesPairsAboutTheMeanAndNeverAcrossAnUpdate) {
  const Eigen::MatrixXd phi = features(5, 10);
  rt::Rng init(5);
  const Toy toy{phi, random_matrix(init, 4, 5)};
  PeppcerOptions o = peppcer_options();
  o.common.rollouts_per_update = 7;
  const LatentPolicy start = random_initial_policy(random_matrix(init, 4, 5), 2, 0.3, 0.2, 11);
  PeppcerOptions mirrored_options = o;
  mirrored_options.common.mirrored_sampling = true;
  Peppcer mirrored(phi, start, mirrored_options), plain(phi, start, o);
  rt::Rng a(31), b(31);
  EpisodeParams first, second, fresh;
  ASSERT_TRUE(mirrored.propose(a, first).ok);
  ASSERT_TRUE(plain.propose(b, fresh).ok);
  EXPECT_EQ(first.theta, fresh.theta);  // the first of a pair is the ordinary draw
  const rt::Rng before_mirror = a;
  ASSERT_TRUE(mirrored.propose(a, second).ok);
  rt::Rng untouched = before_mirror;
  EXPECT_EQ(a.normal(), untouched.normal()) << "a mirror draws no random numbers";
  EXPECT_EQ(second.latent_z, (-first.latent_z).eval());
  EXPECT_EQ(second.noise_e, (-first.noise_e).eval());
  EXPECT_LT((first.theta + second.theta - 2.0 * start.mean).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_GT((second.theta - first.theta).norm(), 0.1);
  EXPECT_EQ(second.episode_id, first.episode_id + 1);
  EXPECT_FALSE(second.evaluation);

  // An odd batch: 3 pairs and one unpaired draw, then an update; the next proposal is a fresh draw
  // from the new policy (its Z is not the negative of the unpaired one's).
  RolloutBatch batch;
  batch.push_back(toy.run(first));
  batch.push_back(toy.run(second));
  EpisodeParams ep, unpaired;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(mirrored.propose(a, ep).ok);
    batch.push_back(toy.run(ep));
  }
  unpaired = ep;
  ASSERT_TRUE(mirrored.update(batch).ok);
  EpisodeParams after;
  ASSERT_TRUE(mirrored.propose(a, after).ok);
  EXPECT_NE(after.latent_z, (-unpaired.latent_z).eval());
  EXPECT_EQ(after.episode_id, unpaired.episode_id + 1);
  EpisodeParams after_mirror;
  ASSERT_TRUE(mirrored.propose(a, after_mirror).ok);
  EXPECT_EQ(after_mirror.latent_z, (-after.latent_z).eval());

  // Each sample, first or second of its pair, is a draw of N(M, W Wᵀ + σ² I) per column of Θ: the
  // covariance of entries (0, 0) and (1, 0) over the seconds alone against the closed form.
  const LatentPolicy& pol = mirrored.policy();
  const double cov00 = pol.projection.row(0).squaredNorm() + pol.variance(0);
  const double cov01 = pol.projection.row(0).dot(pol.projection.row(1));
  const int pairs = 40000;
  double s00 = 0.0, s01 = 0.0;
  for (int i = 0; i < pairs; ++i) {
    ASSERT_TRUE(mirrored.propose(a, first).ok);
    ASSERT_TRUE(mirrored.propose(a, second).ok);
    const double x0 = second.theta(0, 0) - pol.mean(0, 0), x1 = second.theta(1, 0) - pol.mean(1, 0);
    s00 += x0 * x0;
    s01 += x0 * x1;
  }
  // 5 standard errors of a variance estimate (√(2/n) σ²) and of a covariance (√((σ₀²σ₁² + c²)/n)).
  const double cov11 = pol.projection.row(1).squaredNorm() + pol.variance(1);
  EXPECT_NEAR(s00 / pairs, cov00, 5.0 * std::sqrt(2.0 / pairs) * cov00);
  EXPECT_NEAR(s01 / pairs, cov01, 5.0 * std::sqrt((cov00 * cov11 + cov01 * cov01) / pairs));
}

TEST(Learners, PpcaInitialisationRecoversAKnownModel) {
  const int d = 6, p = 5, t = 40, n = 2, demos = 400;
  const Eigen::MatrixXd phi = features(p, t);
  rt::Rng rng(14);
  rt::PolicyParams<Cap> truth;
  ASSERT_TRUE(rt::ok(truth.resize({d, p, n})));
  truth.mean = random_matrix(rng, d, p);
  truth.projection = random_matrix(rng, d, n, 0.5);
  truth.variance.setConstant(0.01);
  std::vector<Eigen::MatrixXd> trajectories;
  rt::EpisodeParams<Cap> ep;
  for (int i = 0; i < demos; ++i) {
    ASSERT_TRUE(rt::ok(rt::sample_episode(truth, rng, 1, ep)));
    trajectories.push_back(Eigen::MatrixXd(ep.theta) * phi);
  }
  LatentPolicy fit;
  const Result r = ppca_from_demonstrations(trajectories, phi, n, 1e-8, fit);
  ASSERT_TRUE(r.ok) << r.error;
  const Eigen::MatrixXd mean_true = truth.mean;
  const Eigen::MatrixXd w_true = truth.projection;
  EXPECT_LT((fit.mean - mean_true).norm() / mean_true.norm(), 0.05);
  // Per-step covariance W Wᵀ + σ² I of the scaled residuals, within sampling error.
  Eigen::MatrixXd cov_true = w_true * w_true.transpose();
  cov_true.diagonal().array() += 0.01;
  Eigen::MatrixXd cov_fit = fit.projection * fit.projection.transpose();
  cov_fit.diagonal() += fit.variance;
  EXPECT_LT((cov_fit - cov_true).norm() / cov_true.norm(), 0.25);
  EXPECT_FALSE(fit.projection.isZero(0.0));
}

TEST(Learners, RolloutRecordConversionJoinsWhatWasSentByEpisodeId) {
  // What the learner sent: Θ, Z, E of episodes 41, 42, 43 (41's record never comes: rejected).
  EpisodesInFlight in_flight;
  for (std::uint64_t id = 41; id <= 43; ++id) {
    rt::EpisodeParams<Cap> p;
    ASSERT_EQ(p.resize({3, 4, 2}), rt::Status::kOk);
    p.episode_id = id;
    p.theta.setConstant(0.5 + static_cast<double>(id));
    p.latent_z.setConstant(0.1);
    p.noise_e.setConstant(0.2);
    p.actions.resize(5, 3);  // the plan (T = 5 steps × D = 3), as plan_actions leaves it
    for (int t = 0; t < 5; ++t)
      for (int j = 0; j < 3; ++j) p.actions(t, j) = 10.0 * t + j + (id == 42 ? 0.0 : 1000.0);
    in_flight.sent(p);
  }
  rt::RolloutRecord<Cap> rec;  // what the RT side published for 42
  rec.size = {3, 4, 2};
  rec.steps = 5;
  rec.rewards.resize(5);
  rec.rewards << 1, 2, 3, 4, 5;
  rec.terminal_reward = 7.0;
  rec.completed = true;
  rec.episode_id = 42;
  const Rollout r = to_rollout(in_flight.take(42), rec);
  ASSERT_EQ(r.actions.rows(), 3);
  ASSERT_EQ(r.actions.cols(), 5);
  EXPECT_DOUBLE_EQ(r.actions(2, 4), 42.0);  // joint 2, step 4 of 42's plan
  EXPECT_DOUBLE_EQ(r.total_return(), 22.0);
  EXPECT_EQ(r.episode_id, 42u);
  ASSERT_EQ(r.theta.rows(), 3);
  EXPECT_DOUBLE_EQ(r.theta(2, 3), 42.5);  // 42's Θ, not 41's
  EXPECT_DOUBLE_EQ(r.latent_z(3, 1), 0.1);
  EXPECT_DOUBLE_EQ(r.noise_e(0, 0), 0.2);
  EXPECT_EQ(in_flight.size(), 1u);  // 41 skipped, 43 still out
  EXPECT_THROW(in_flight.take(7), std::runtime_error);  // never sent
  EXPECT_THROW(to_rollout(SentEpisode{}, rec), std::invalid_argument);  // joined with another episode
}

TEST(Learners, CmaesLearnerRejectsBadBatchesAndKeepsState) {
  CmaesOptions co;
  co.sigma0 = 0.5;
  co.lambda = 6;
  CmaesLearner l(Eigen::MatrixXd::Zero(2, 3), co);
  rt::Rng rng(15);
  const Toy toy{features(3, 5), Eigen::MatrixXd::Ones(2, 3)};
  RolloutBatch b = batch_of(l, toy, rng, 6);
  const Eigen::MatrixXd before = l.mean_theta();
  RolloutBatch bad = b;
  bad[1].rewards(0) = std::nan("");
  EXPECT_FALSE(l.update(bad).ok);
  bad = b;
  bad.pop_back();
  EXPECT_FALSE(l.update(bad).ok);
  EXPECT_FALSE(l.update({}).ok);
  EXPECT_EQ(l.mean_theta(), before);
  EXPECT_DOUBLE_EQ(l.cmaes().sigma(), 0.5);
  EXPECT_TRUE(l.update(b).ok);
  EXPECT_EQ(l.version(), 1u);
}

}  // namespace
}  // namespace lsps::learner
