#include "lsps/learner/experiments/algorithms.hpp"

#include "lsps/learner/cmaes_learner.hpp"
#include "lsps/learner/peppcer.hpp"
#include "lsps/learner/power.hpp"

namespace lsps::learner::experiments {

std::string to_string(Algorithm a) {
  switch (a) {
    case Algorithm::kPeppcerIsotropic: return "PePPcEr (isotropic)";
    case Algorithm::kPeppcerDiagonal: return "PePPcEr (diagonal)";
    case Algorithm::kPowerStatic: return "PoWER (static sigma)";
    case Algorithm::kPowerAdaptive: return "PoWER (adaptive per parameter)";
    case Algorithm::kPowerAdaptiveJoint: return "PoWER (adaptive per joint)";
    case Algorithm::kCmaes: return "CMA-ES (Hansen default lambda)";
    case Algorithm::kCmaesLambda: return "CMA-ES (lambda set by --cmaes-lambda)";
    case Algorithm::kSepCmaes: return "sep-CMA-ES";
  }
  return "?";
}

std::string short_name(Algorithm a) {
  switch (a) {
    case Algorithm::kPeppcerIsotropic: return "peppcer_iso";
    case Algorithm::kPeppcerDiagonal: return "peppcer_diag";
    case Algorithm::kPowerStatic: return "power_static";
    case Algorithm::kPowerAdaptive: return "power_adaptive";
    case Algorithm::kPowerAdaptiveJoint: return "power_adaptive_joint";
    case Algorithm::kCmaes: return "cmaes";
    case Algorithm::kCmaesLambda: return "cmaes_lambda";
    case Algorithm::kSepCmaes: return "sep_cmaes";
  }
  return "?";
}

bool parse_algorithm(const std::string& s, Algorithm& out) {
  for (Algorithm a : {Algorithm::kPeppcerIsotropic, Algorithm::kPeppcerDiagonal, Algorithm::kPowerStatic,
                      Algorithm::kPowerAdaptive, Algorithm::kPowerAdaptiveJoint, Algorithm::kCmaes,
                      Algorithm::kCmaesLambda, Algorithm::kSepCmaes})
    if (s == short_name(a)) {
      out = a;
      return true;
    }
  return false;
}

std::unique_ptr<learner::Learner> make_learner(Algorithm a, const AlgorithmSettings& s,
                                               const Eigen::MatrixXd& features, int joints,
                                               std::uint64_t seed) {
  const Eigen::MatrixXd mean0 = Eigen::MatrixXd::Zero(joints, features.rows());
  learner::RewardWeightedOptions common;
  common.weighting = s.weighting;
  common.residual_mean = s.residual_mean;
  common.variance_floor = s.variance_floor;
  common.variance_ceiling = s.variance_ceiling;
  common.rollouts_per_update = s.rollouts;
  const double var0 = s.initial_sigma * s.initial_sigma;
  switch (a) {
    case Algorithm::kPeppcerIsotropic:
    case Algorithm::kPeppcerDiagonal: {
      learner::PeppcerOptions o;
      o.common = common;
      o.noise = a == Algorithm::kPeppcerIsotropic ? learner::NoiseModel::kIsotropic : learner::NoiseModel::kDiagonal;
      o.ard.enabled = s.ard;
      o.ard.prune_precision = s.ard_prune;
      o.ard.data_scale = s.ard_data_scale;
      return std::make_unique<learner::Peppcer>(
          features, learner::random_initial_policy(mean0, s.latent, var0, s.w_scale, seed), o);
    }
    case Algorithm::kPowerAdaptive: {
      learner::PowerParameterVarianceOptions o;
      o.weighting = s.weighting;
      o.weighting.importance_best_k = s.power_best_k;
      o.variance_floor = s.variance_floor;
      o.variance_ceiling = s.variance_ceiling;
      o.rollouts_per_update = s.rollouts;
      return std::make_unique<learner::PowerParameterVariance>(
          features, mean0, Eigen::MatrixXd::Constant(joints, features.rows(), var0), o);
    }
    case Algorithm::kPowerStatic:
    case Algorithm::kPowerAdaptiveJoint: {
      learner::PowerOptions o;
      o.common = common;
      o.adaptive_variance = a == Algorithm::kPowerAdaptiveJoint;
      const double sigma = a == Algorithm::kPowerStatic ? s.power_static_sigma : s.initial_sigma;
      return std::make_unique<learner::Power>(features, mean0, Eigen::VectorXd::Constant(joints, sigma * sigma), o);
    }
    case Algorithm::kCmaes:
    case Algorithm::kCmaesLambda:
    case Algorithm::kSepCmaes: {
      learner::CmaesOptions o;
      o.sigma0 = s.cmaes_sigma0;
      o.lambda = a == Algorithm::kCmaes ? 0 : s.cmaes_lambda;
      o.separable = a == Algorithm::kSepCmaes;
      o.eigensolver = s.cmaes_eigensolver;
      o.decomposition_gap = s.cmaes_decomposition_gap;
      return std::make_unique<learner::CmaesLearner>(mean0, o);
    }
  }
  return nullptr;
}

}  // namespace lsps::learner::experiments
