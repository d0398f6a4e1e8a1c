// The common frame of the reward-weighted EM learners (PePPcEr, PoWER): checks and selects the
// rollouts, computes the weights, runs the algorithm's M-steps, applies variance limits, and only
// then replaces the policy, so a failed update leaves everything as it was.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "lsps/learner/em_steps.hpp"
#include "lsps/learner/learner.hpp"
#include "lsps/learner/weighting.hpp"
#include "lsps/rt/policy_params.hpp"

namespace lsps::learner {

// Which mean the residuals a − Mφ of the W and variance steps are taken about (see em_steps.hpp).
enum class ResidualMean {
  kUpdated,   // M_new: the ECM order; the weighted likelihood provably never decreases
  kSampling,  // M_old, the mean the samples were drawn around (θ_old in eq. 15; PoWER's ε)
};

struct RewardWeightedOptions {
  ResidualMean residual_mean = ResidualMean::kUpdated;
  WeightingOptions weighting;
  double variance_floor = 1e-12;  // σ_j² never below (against collapse of exploration)
  double variance_ceiling = std::numeric_limits<double>::infinity();  // nor above (blow-up)
  double ridge_relative = 1e-9;   // mean step ridge, relative to tr(Σ q φφᵀ/φᵀφ)/P
  int rollouts_per_update = 30;
  // Guard against an update that makes the mean policy worse (0 = off): when an evaluation returns
  // less than guard_fraction × the best evaluated return so far, the next update starts from that
  // best policy (M, W, Ψ) and the importance-sampling memory it had, instead of the rejected one:
  // the elites kept since produced the rejected average, and would produce it again. One bad EM
  // step (weights on rollouts whose average falls: balance is a narrow ridge) then costs one batch
  // instead of the rest of the run.
  double guard_fraction = 0.0;
  // With guard_fraction > 0: the guard ranks an evaluation the task called a success above every
  // one it did not, whatever their returns (within each class, by return as without it). So a
  // successful evaluation is never rejected for a better-returning failure, and once one has
  // been a success, one that is not is rejected (the next update starts from the success). Why:
  // on the one-leg stand a mean policy that topples over sideways can lift the right sole 19 cm on
  // the way down, and with nao.hold_mean_share = 1 it returned 0.056 against a stand's 0.015. The
  // guard kept that fall as its record and rejected the stand at every later evaluation, and the
  // run (seed 104) went back to the fall at its end.
  bool guard_prefers_success = false;
  // A fall, as the task reports it: an episode whose metric of this name is below fall_below (or
  // NaN; an episode without the metric is no fall; "" = no falls). Read only by
  // guard_prefers_standing and elitist_prefers_standing. Why: with nao.hold_mean_share = 1 a fall
  // that lifts the right sole on its way down returns more than a stand with the foot still down
  // (it scores the part of the hold before it toppled: 0.032 with the head ending at 0.13 of
  // standing), so by return alone the guard kept such falls as its record and the elitist mean
  // took one as the mean (stop 40: 22 of 80 runs had a mean that did not stand returning more than
  // elitist_min_return before their first success; their median first success 190, against 100).
  std::string fall_metric;
  double fall_below = 0.0;
  // With guard_fraction > 0 and a fall_metric: the guard ranks an evaluation that stood above every
  // one that fell, whatever their returns (a success, with guard_prefers_success, above both;
  // within each class by return). So a fall never displaces a record that stood, and once one has
  // stood a fall is rejected whatever it returned.
  bool guard_prefers_standing = false;
  // Learning rate of the exploration's size, η in (0, 1] (1 = the paper's EM, which replaces it
  // with each update's estimate). Below 1, each joint's total exploration variance
  // v_j = ψ_j + Σ_k W_jk² moves only part of the way, geometrically: v_new = v_old^(1−η) v_EM^η,
  // with the EM's W row and ψ_j scaled together (the shape the EM found is kept). Why: from a
  // posture that is a local optimum (StandInit), the best few rollouts of a batch are the ones
  // that strayed least, so the EM's estimate shrinks the exploration by ~0.8 per update before
  // any rollout has found the task's reward (CMA-ES damps its covariance step, c_μ < 1, for the
  // same reason).
  double exploration_rate = 1.0;
  // Elitist mean (off = the paper's EM): after each update the mean is the Θ of the best rollout
  // (highest return R) seen so far, not the weighted average; W and the variances are the EM's as
  // always. A rollout's Θ is a policy that has run (Θ = M + W Zᵀ + E: the noise is per episode), so
  // on a deterministic plant the mean policy's evaluation returns what that rollout returned and
  // never falls below it. Why: on the one-leg stand the weighted average of the best few rollouts
  // fell where each of them stood (balance is a narrow ridge: averaging two good postures can tip
  // over), and the guard could only restore after the evaluation had fallen. On a plant whose
  // returns are noisy it follows a lucky rollout: keep it off there.
  bool elitist_mean = false;
  // With elitist_mean: the best rollout replaces the EM's mean only once its return is at least
  // this (−inf = from the first update). Before that the mean is the EM's weighted average, the
  // search exactly as without elitism; the best rollout is recorded from the first batch on. Why:
  // from the first update on, the elite of a task whose start is a local optimum (StandInit) is a
  // rollout that happened to stray least or a crouch that paid, and a mean pinned there stops the
  // search (two one-leg-stand seeds never lifted the foot); once a rollout has done the task (the
  // return of a success), keeping it is what makes every later evaluation stand.
  double elitist_min_return = -std::numeric_limits<double>::infinity();
  // With elitist_mean: a rollout the task called a success (Rollout::task_success) outranks every
  // rollout it did not, whatever their returns (among successes, and among the others, the higher
  // return wins), and a successful elite is the mean whatever its return (elitist_min_return
  // holds back only an elite that is not a success). So from the update after the first success
  // the mean is the best-returning successful rollout's Θ, and on a deterministic plant every
  // later evaluation is a success; before it the elitist mean works as without this option. Why:
  // a return threshold only approximates the task's own judgement. On the one-leg stand a tilted
  // sole with the head kept can return more than a flat sole 5 cm up with the head at the success
  // bar, so the elite of the best return alone sat a few millimetres of head under the bar (7 of
  // 60 runs), and a success returning under the threshold made the mean wait for a later one.
  bool elitist_prefers_success = false;
  // With elitist_prefers_success: an evaluation the task called a success (observe_evaluation with
  // task_success) is an elite candidate like a rollout, ranked as they are (it is a run of Θ = M,
  // the mean policy in force), so from the next update on the mean is that policy or a successful
  // rollout that returned more. Nothing changes before the first success. Why: on the one-leg
  // stand the EM's weighted average can be a success while no rollout of the batch is (seed 834:
  // first at 100 rollouts); the elite was then a rollout returning elitist_min_return that had
  // fallen (with nao.hold_mean_share = 1 a fall that lifts the sole on the way down returns more
  // than a stand), and the mean went from the success to three falls in a row.
  bool elite_from_evaluations = false;
  // With elitist_mean and a fall_metric: a rollout that stood outranks every one that fell (a
  // success, with elitist_prefers_success, above both), and an elite that fell is never the mean
  // whatever its return: the mean stays the EM's average until a rollout that stood returns
  // elitist_min_return (or one succeeds).
  bool elitist_prefers_standing = false;
  // With elitist_mean, once the mean is the elite (with elitist_prefers_success: a successful
  // elite): an update whose batch has no usable rollout returning at least guard_fraction × the
  // elite's return (a miss: every sample about the elite did much worse than it) does not take the
  // EM's exploration; it keeps the previous one scaled by this factor (σ² × f and W × √f, then the
  // variance limits), so the search narrows about an elite that its samples keep falling off.
  // Returns are taken as non-negative, as the EM's weights need (the bar is a fraction of the
  // elite's). 1 = off (the EM's exploration after every update); needs guard_fraction > 0. Why: on the
  // one-leg stand a first success can be a posture from which nearly every sample falls, and the
  // EM kept its exploration, estimated from the best-ranked of those falls and of older rollouts
  // far from the elite: one run of 100 (seed 403) stayed at that posture, 5.5 cm up, for 20 updates.
  double elite_miss_shrink = 1.0;
  // With elite_miss_shrink < 1: the share of a batch's usable rollouts that must return at least
  // guard_fraction × the elite's return for the update not to count as a miss. 0 (the default):
  // one such rollout is enough; else in [0, 1], and a miss is fewer than max(1, ⌈share × N⌉) of
  // them. Why: on the one-leg stand a successful elite leans to the edge of the left sole, and
  // samples 1 mrad wide about it fall: 83 % of the post-success samples of three low-ending runs
  // ended with the head under 0.9 of standing, while 1 sample in 20 near the elite kept the batch
  // from counting as a miss, so the EM's exploration (W about 1 mrad per parameter) stayed, and
  // those runs climbed about 1 cm in 20 updates. Perturbed
  // 1e-4 per parameter, seed 101's final policy is a success 11 times in 20; 1e-5, 20 times. Not in the
  // nao-stand preset: share 0.25 gave 55 of 60 runs meeting issue 10's bar (51 without) on the
  // seeds it was picked on and 37 of 40 (38) on others, and more final policies fell in a 5 s hold
  // (docs/results/nao_seeds.md, stop 33).
  double elite_hit_share = 0.0;
  // With elitist_mean, once the mean is the elite (with elitist_prefers_success: a successful
  // elite), every update's variances are floored at this instead of variance_floor (0, the
  // default: variance_floor throughout; else in (0, variance_ceiling]). Why: the floor is what
  // keeps a search going before anything has been found (on the one-leg stand σ falls to it within
  // five updates, and runs with a lower one stalled before lifting the foot), but about a
  // successful elite it is what keeps the samples wide: with the stand's 1 s hold, 14 of 80 runs
  // ended 5.1–7.5 cm up, and in those read (seed 612: 15 updates at 5.9 cm) every σ sat at the
  // floor while nearly every sample about the elite fell, elite_miss_shrink narrowing only W. A
  // lower floor here lets the search narrow about what it has found.
  double elite_variance_floor = 0.0;
  // Mirrored (antithetic) sampling (off = the paper's independent draws): every second proposal of
  // a policy is the mirror of the one before it, Z → −Z and E → −E (rt::mirror_episode), so a batch
  // is pairs Θ = M ± (W Zᵀ + E). Each sample is still a draw of eq. 9's Gaussian, so the EM's
  // weighted steps and the importance sampling are unchanged; what changes is that each direction
  // is tried both ways, and the better side of it wins the weight (Brockhoff et al., "Mirrored
  // sampling and sequential selection for evolution strategies", 2010). A pair is never split
  // across an update: the first proposal after one is a fresh draw.
  bool mirrored_sampling = false;
};

// The damped exploration step of RewardWeightedOptions::exploration_rate on one candidate: scales
// row j of `projection` by √f_j and variance(j) by f_j, f_j = (v_old,j / v_EM,j)^(1−η), where v is
// ψ + the row's squared norm of W (projection may have 0 columns: PoWER). η = 1 changes nothing.
void damp_exploration(const Eigen::VectorXd& old_total_variance, double rate, Eigen::MatrixXd& projection,
                      Eigen::VectorXd& variance);
// ψ_j + Σ_k W_jk²: the exploration variance of joint j per unit feature (diag(W Wᵀ + Ψ)).
Eigen::VectorXd total_exploration_variance(const Eigen::MatrixXd& projection, const Eigen::VectorXd& variance);

class RewardWeightedLearner : public Learner {
 public:
  // features: Φ, P × T (column t is φ_t); initial: M, W, σ² to start from. Throws
  // std::invalid_argument on sizes beyond the rt capacity or invalid options.
  RewardWeightedLearner(Eigen::MatrixXd features, LatentPolicy initial, RewardWeightedOptions options);

  Result propose(rt::Rng& rng, EpisodeParams& out) override;
  Result update(const RolloutBatch& batch) override;
  Eigen::MatrixXd mean_theta() const override { return policy_.mean; }
  int rollouts_per_update() const override { return options_.rollouts_per_update; }
  std::uint64_t version() const override { return version_; }
  bool observe_evaluation(double eval_return, bool now) override { return observe_evaluation(eval_return, false, now); }
  bool observe_evaluation(double eval_return, bool task_success, bool now) override {
    return observe_evaluation(EvaluationOutcome{eval_return, task_success, {}}, now);
  }
  bool observe_evaluation(const EvaluationOutcome& evaluation, bool now) override;
  bool restore_now() override;
  std::uint64_t guard_restores() const { return guard_restores_; }
  // Updates whose exploration elite_miss_shrink narrowed (a batch that missed the elite).
  std::uint64_t elite_misses() const { return elite_misses_; }
  // guard_restores and elite_misses, for the run summary.
  std::vector<std::pair<std::string, std::uint64_t>> counters() const override {
    return {{"guard_restores", guard_restores_}, {"elite_misses", elite_misses_}};
  }
  // The best rollout seen (elitist_mean; a successful one first with elitist_prefers_success): its
  // return (−inf before the first update), its Θ and whether the task called it a success. It is
  // the mean once elite_return() >= elitist_min_return (or, with elitist_prefers_success, once it
  // is a success).
  double elite_return() const { return elite_return_; }
  const Eigen::MatrixXd& elite_theta() const { return elite_theta_; }
  bool elite_is_success() const { return elite_class_ == 2; }

  const LatentPolicy& policy() const { return policy_; }
  const Eigen::MatrixXd& features() const { return features_; }
  const RewardWeightedOptions& common_options() const { return options_; }

 protected:
  // The algorithm's M-steps from the prepared data (validated by prepare_weighted_actions, so the
  // steps may take it as DataCheck::kTrusted); writes the candidate policy (unclamped).
  virtual Result step(const WeightedActions& data, const LatentPolicy& current, LatentPolicy& next) = 0;
  // Clamps into [the floor in force, variance_ceiling]: variance_floor, or elite_variance_floor
  // during an update whose mean is the elite (the steps clamp between their EM sweeps with it).
  void limit_variance(Eigen::VectorXd& v) const;

 private:
  void refresh_rt_policy();

  Eigen::MatrixXd features_;
  LatentPolicy policy_;
  RewardWeightedOptions options_;
  double variance_floor_in_force_;  // options_.variance_floor, or elite_variance_floor (limit_variance)
  EliteMemory memory_;
  rt::PolicyParams<Cap> rt_policy_;
  std::uint64_t version_ = 0;
  std::uint64_t next_episode_id_ = 1;
  // mirrored_sampling: the last fresh draw's Z and E, and the version of the policy it was drawn
  // from while its mirror is still to be proposed (only while that policy is in force; empty once
  // proposed).
  Cap::FeatureByLatent mirror_z_;
  Cap::JointByFeature mirror_e_;
  std::optional<std::uint64_t> mirror_of_version_;
  // The guard's record: the best evaluated policy and its return; at_best_ while the policy in force
  // is that one (recorded or restored, no update since), so that a lower re-measurement of it (noise
  // on a robot) lowers the record instead of rejecting the same policy; restore_pending_ after a
  // rejection until the next successful update (or an immediate restore).
  void restore_best();
  bool has_best_ = false;
  bool at_best_ = false;
  bool restore_pending_ = false;
  double best_eval_return_ = 0.0;
  int best_eval_class_ = 1;  // the record's class: guard_class() of its evaluation
  // The classes of the ranking the guard and the elite share (higher outranks lower whatever the
  // returns): 2 a success (where success is preferred), 0 a fall (where standing is), 1 otherwise.
  int guard_class(const EvaluationOutcome& evaluation) const;
  int elite_class(const Rollout& r) const;
  LatentPolicy best_policy_;
  EliteMemory best_memory_;
  std::uint64_t guard_restores_ = 0;
  std::uint64_t elite_misses_ = 0;
  // Fewer than max(1, ⌈elite_hit_share × N⌉) of the batch's N usable rollouts returned
  // guard_fraction × elite_return or more.
  bool batch_missed_elite(const std::vector<const Rollout*>& batch_rollouts, double elite_return) const;
  WeightedActions workspace_;  // each update's prepared data, kept so that its storage is reused
  double elite_return_ = -std::numeric_limits<double>::infinity();  // elitist_mean's record
  Eigen::MatrixXd elite_theta_;
  int elite_class_ = 1;  // elite_class() of the elite (2: a success)
};

// Turns a batch into the weighted data of one update: drops aborted rollouts (counted in
// `rejected`), checks the rest (sizes, finiteness), applies importance sampling and the weighting.
// `used` receives the rollouts the data came from (for the memory). `data` is written in place (pass
// the same one every update to reuse its storage); after a failure its content is unspecified.
Result prepare_weighted_actions(const RolloutBatch& batch, const Eigen::MatrixXd& features,
                                int joints, const EliteMemory& memory, const WeightingOptions& weighting,
                                WeightedActions& data, std::vector<const Rollout*>& valid,
                                int& rejected);

}  // namespace lsps::learner
