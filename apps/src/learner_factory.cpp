#include "lsps/apps/learner_factory.hpp"

#include "lsps/apps/rig.hpp"
#include "lsps/learner/cmaes_learner.hpp"
#include "lsps/learner/peppcer.hpp"
#include "lsps/learner/power.hpp"

namespace lsps::apps {
namespace {

learner::RewardWeightedOptions common_options(const Settings& s) {
  learner::RewardWeightedOptions o;
  o.weighting.mode = s.learner.weighting == "return" ? learner::WeightMode::kReturn
                                                     : learner::WeightMode::kRewardToGo;
  if (s.learner.transform == "shift-min") o.weighting.transform = learner::RewardTransform::kShiftMin;
  else if (s.learner.transform == "exp") o.weighting.transform = learner::RewardTransform::kExponential;
  else if (s.learner.transform == "rank") o.weighting.transform = learner::RewardTransform::kRank;
  else o.weighting.transform = learner::RewardTransform::kNone;
  o.weighting.beta = s.learner.beta;
  o.weighting.rank_mu = s.learner.rank_mu;
  o.weighting.importance_best_k = s.learner.importance_best_k;
  o.variance_floor = s.learner.variance_floor;
  o.variance_ceiling = s.learner.variance_ceiling;
  o.ridge_relative = s.learner.mean_ridge;
  o.rollouts_per_update = s.run.rollouts_per_iteration;
  o.guard_fraction = s.learner.guard_fraction;
  o.guard_prefers_success = s.learner.guard_prefers_success;
  o.fall_metric = s.learner.fall_metric;
  o.fall_below = s.learner.fall_below;
  o.guard_prefers_standing = s.learner.guard_prefers_standing;
  o.elitist_prefers_standing = s.learner.elitist_prefers_standing;
  o.exploration_rate = s.learner.exploration_rate;
  o.elitist_mean = s.learner.elitist_mean;
  o.elitist_min_return = s.learner.elitist_min_return;
  o.elitist_prefers_success = s.learner.elitist_prefers_success;
  o.elite_from_evaluations = s.learner.elite_from_evaluations;
  o.elite_miss_shrink = s.learner.elite_miss_shrink;
  o.elite_hit_share = s.learner.elite_hit_share;
  o.elite_variance_floor = s.learner.elite_variance_floor;
  o.mirrored_sampling = s.learner.mirrored_sampling;
  // Two spellings each ("updated" / "sampling" as issue10-ard names them): one option.
  o.residual_mean = s.learner.residual_mean == "old" || s.learner.residual_mean == "sampling"
                        ? learner::ResidualMean::kSampling
                        : learner::ResidualMean::kUpdated;
  return o;
}

// The W initialisation has its own stream, derived from the run seed, so that it does not shift
// the sampling stream.
std::uint64_t w_seed(const Settings& s) { return static_cast<std::uint64_t>(s.run.seed) ^ 0x57a11ce5eedULL; }

}  // namespace

// power-adaptive (a variance per parameter) is not: its D × P variances do not fit a policy file.
bool is_reward_weighted(const std::string& a) {
  return a == "peppcer" || a == "peppcer-diag" || a == "power" || a == "power-adaptive-joint";
}

std::unique_ptr<learner::Learner> make_learner(const Settings& s, const learner::TaskShape& shape,
                                               const learner::LatentPolicy* start) {
  const std::string& a = s.run.algorithm;
  const Eigen::MatrixXd& mean0 = start ? start->mean : shape.initial_mean;
  if (a == "peppcer" || a == "peppcer-diag") {
    learner::PeppcerOptions o;
    o.common = common_options(s);
    o.noise = a == "peppcer" ? learner::NoiseModel::kIsotropic : learner::NoiseModel::kDiagonal;
    o.em_iterations = s.learner.em_iterations;
    o.ard.enabled = s.learner.ard;
    o.ard.prune_precision = s.learner.ard_prune;
    o.ard.data_scale = s.learner.ard_data_scale;
    learner::LatentPolicy init =
        start ? *start
              : learner::with_initial_synergies(
                    learner::random_initial_policy(mean0, s.policy.latent, s.policy.initial_variance,
                                                   s.policy.w_scale, w_seed(s)),
                    initial_synergies(s), s.policy.synergy_scale);
    return std::make_unique<learner::Peppcer>(shape.features_pt, std::move(init), o);
  }
  if (a == "power-adaptive") {
    const learner::RewardWeightedOptions c = common_options(s);
    learner::PowerParameterVarianceOptions o;
    o.weighting = c.weighting;
    o.variance_floor = c.variance_floor;
    o.variance_ceiling = c.variance_ceiling;
    o.rollouts_per_update = c.rollouts_per_update;
    // From a policy file (per-joint variances): every parameter of joint j starts at σ_j².
    const Eigen::MatrixXd var =
        start ? Eigen::MatrixXd(start->variance.replicate(1, shape.features_pt.rows()))
              : Eigen::MatrixXd::Constant(shape.joints, shape.features_pt.rows(), s.policy.initial_variance);
    return std::make_unique<learner::PowerParameterVariance>(shape.features_pt, mean0, var, o);
  }
  if (a == "power" || a == "power-adaptive-joint") {
    learner::PowerOptions o;
    o.common = common_options(s);
    o.adaptive_variance = a == "power-adaptive-joint";
    const Eigen::VectorXd var =
        start ? start->variance : Eigen::VectorXd::Constant(shape.joints, s.policy.initial_variance);
    return std::make_unique<learner::Power>(shape.features_pt, mean0, var, o);
  }
  if (a == "cmaes") {
    learner::CmaesOptions o;
    o.sigma0 = s.learner.cmaes_sigma0;
    o.lambda = s.run.rollouts_per_iteration;  // the same rollout budget as the EM learners
    o.separable = s.learner.cmaes_separable;
    o.decomposition_gap = s.learner.cmaes_decomposition_gap;
    return std::make_unique<learner::CmaesLearner>(mean0, o);
  }
  throw SettingsError("unknown algorithm " + a);
}


}  // namespace lsps::apps
