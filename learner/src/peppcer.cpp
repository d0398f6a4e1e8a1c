#include "lsps/learner/peppcer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "lsps/rt/rng.hpp"

namespace lsps::learner {

Peppcer::Peppcer(Eigen::MatrixXd features, LatentPolicy initial, PeppcerOptions options)
    : RewardWeightedLearner(std::move(features), std::move(initial), options.common),
      options_(options) {
  if (policy().latent() < 1) throw std::invalid_argument("PePPcEr needs at least one latent dimension");
  if (policy().projection.isZero(0.0) && !options_.ard.enabled)
    throw std::invalid_argument("PePPcEr: W = 0 is a fixed point of the EM; initialise W randomly");
  if (options_.em_iterations < 1) throw std::invalid_argument("em_iterations must be >= 1");
  if (options_.ard.enabled && !(options_.ard.prune_precision > 1.0))
    throw std::invalid_argument("ARD prune_precision must be > 1");
  if (options_.ard.enabled && !(options_.ard.data_scale > 0.0 && std::isfinite(options_.ard.data_scale)))
    throw std::invalid_argument("ARD data_scale must be > 0");
}

std::string Peppcer::name() const {
  const std::string ard = options_.ard.enabled ? ", ARD" : "";
  return options_.noise == NoiseModel::kIsotropic ? "PePPcEr (isotropic" + ard + ")" : "PePPcEr (diagonal" + ard + ")";
}

Result Peppcer::step(const WeightedActions& data, const LatentPolicy& current, LatentPolicy& next) {
  Eigen::MatrixXd new_mean;
  // Eq. 19 first (exact for any W, Ψ), then the E-step and eqs. 21/23 about the chosen mean.
  // `data` is prepare_weighted_actions' output, validated there: the steps do not check it again.
  if (Result r = update_mean(data, current.mean, common_options().ridge_relative, new_mean, DataCheck::kTrusted); !r)
    return r;
  LatentPolicy work = current;
  if (common_options().residual_mean == ResidualMean::kUpdated) work.mean = new_mean;
  for (int i = 0; i < options_.em_iterations; ++i) {
    LatentPolicy out;
    if (options_.ard.enabled) {
      // α from the current W (α_k = D/‖w_k‖², the α step of the previous update), then the MAP
      // W step and eq. 23; the new α is implied by the new W. Prune against the limited variance
      // that the next episodes will explore with.
      const ArdPrior prior{ard_precisions(work.projection), options_.ard.data_scale * ard_data_count(data)};
      if (Result r = update_projection_and_variance(data, options_.noise, work, prior, out, DataCheck::kTrusted); !r)
        return r;
      limit_variance(out.variance);
      ard_prune(out.projection, out.variance, options_.ard.prune_precision);
    } else {
      if (Result r = update_projection_and_variance(data, options_.noise, work, out, DataCheck::kTrusted); !r)
        return r;
      limit_variance(out.variance);
    }
    work = std::move(out);
  }
  work.mean = std::move(new_mean);
  next = std::move(work);
  return Result::success();
}

LatentPolicy random_initial_policy(const Eigen::MatrixXd& initial_mean, int latent, double variance,
                                   double w_scale, std::uint64_t seed) {
  LatentPolicy p;
  p.mean = initial_mean;
  p.variance = Eigen::VectorXd::Constant(initial_mean.rows(), variance);
  p.projection.resize(initial_mean.rows(), latent);
  rt::Rng rng(seed);
  for (Eigen::Index c = 0; c < p.projection.cols(); ++c)
    for (Eigen::Index r = 0; r < p.projection.rows(); ++r) p.projection(r, c) = w_scale * rng.normal();
  return p;
}

LatentPolicy with_initial_synergies(LatentPolicy policy, const Eigen::MatrixXd& directions,
                                    double column_norm) {
  if (directions.rows() != policy.projection.rows() || directions.cols() > policy.projection.cols())
    throw std::invalid_argument("initial synergies: " + std::to_string(directions.rows()) + " x " +
                                std::to_string(directions.cols()) + " directions for a W of " +
                                std::to_string(policy.projection.rows()) + " x " +
                                std::to_string(policy.projection.cols()));
  if (!(column_norm > 0.0) || !std::isfinite(column_norm))
    throw std::invalid_argument("initial synergies: the column norm must be > 0 and finite");
  for (Eigen::Index c = 0; c < directions.cols(); ++c) {
    const double norm = directions.col(c).norm();
    if (!(norm > 0.0) || !std::isfinite(norm))
      throw std::invalid_argument("initial synergies: direction " + std::to_string(c) + " is zero or not finite");
    policy.projection.col(c) = directions.col(c) * (column_norm / norm);
  }
  return policy;
}

}  // namespace lsps::learner
