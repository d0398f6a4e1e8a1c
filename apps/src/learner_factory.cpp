#include "lsps/apps/learner_factory.hpp"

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
  else o.weighting.transform = learner::RewardTransform::kNone;
  o.weighting.beta = s.learner.beta;
  o.weighting.importance_best_k = s.learner.importance_best_k;
  o.variance_floor = s.learner.variance_floor;
  o.variance_ceiling = s.learner.variance_ceiling;
  o.residual_mean = s.learner.residual_mean == "sampling" ? learner::ResidualMean::kSampling
                                                          : learner::ResidualMean::kUpdated;
  o.ridge_relative = s.learner.mean_ridge;
  o.rollouts_per_update = s.run.rollouts_per_iteration;
  return o;
}

// The W initialisation has its own stream, derived from the run seed, so that it does not shift
// the sampling stream.
std::uint64_t w_seed(const Settings& s) { return static_cast<std::uint64_t>(s.run.seed) ^ 0x57a11ce5eedULL; }

}  // namespace

bool is_reward_weighted(const std::string& a) {
  return a == "peppcer" || a == "peppcer-diag" || a == "power" || a == "power-adaptive";
}

std::unique_ptr<learner::Learner> make_learner(const Settings& s, const TaskShape& shape,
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
              : learner::random_initial_policy(mean0, s.policy.latent, s.policy.initial_variance,
                                               s.policy.w_scale, w_seed(s));
    return std::make_unique<learner::Peppcer>(shape.features_pt, std::move(init), o);
  }
  if (a == "power" || a == "power-adaptive") {
    learner::PowerOptions o;
    o.common = common_options(s);
    o.adaptive_variance = a == "power-adaptive";
    const Eigen::VectorXd var =
        start ? start->variance : Eigen::VectorXd::Constant(shape.joints, s.policy.initial_variance);
    return std::make_unique<learner::Power>(shape.features_pt, mean0, var, o);
  }
  if (a == "cmaes") {
    learner::CmaesOptions o;
    o.sigma0 = s.learner.cmaes_sigma0;
    o.lambda = s.run.rollouts_per_iteration;  // the same rollout budget as the EM learners
    o.separable = s.learner.cmaes_separable;
    return std::make_unique<learner::CmaesLearner>(mean0, o);
  }
  throw SettingsError("unknown algorithm " + a);
}

PolicyFile policy_snapshot(const learner::Learner& l, const Settings& s) {
  PolicyFile p;
  p.task = s.run.task;
  p.algorithm = s.run.algorithm;
  p.version = l.version();
  if (const auto* rw = dynamic_cast<const learner::RewardWeightedLearner*>(&l)) {
    p.policy = rw->policy();
    if (s.run.algorithm == "power" || s.run.algorithm == "power-adaptive")
      p.policy.projection.resize(p.policy.mean.rows(), 0);
  } else {
    p.policy.mean = l.mean_theta();
    p.policy.projection.resize(p.policy.mean.rows(), 0);
    p.policy.variance = Eigen::VectorXd::Zero(p.policy.mean.rows());
  }
  return p;
}

}  // namespace lsps::apps
