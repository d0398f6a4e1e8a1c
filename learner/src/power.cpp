#include "lsps/learner/power.hpp"

namespace lsps::learner {
namespace {
LatentPolicy no_latent(const Eigen::MatrixXd& mean, const Eigen::VectorXd& variance) {
  LatentPolicy p;
  p.mean = mean;
  p.projection.resize(mean.rows(), 0);
  p.variance = variance;
  return p;
}
}  // namespace

Power::Power(Eigen::MatrixXd features, const Eigen::MatrixXd& initial_mean,
             const Eigen::VectorXd& initial_variance, PowerOptions options)
    : RewardWeightedLearner(std::move(features), no_latent(initial_mean, initial_variance),
                            options.common),
      options_(options) {}

std::string Power::name() const {
  return options_.adaptive_variance ? "PoWER (adaptive)" : "PoWER (static)";
}

Result Power::step(const WeightedActions& data, const LatentPolicy& current, LatentPolicy& next) {
  LatentPolicy work = current;
  Eigen::MatrixXd new_mean;
  if (Result r = update_mean(data, current.mean, common_options().ridge_relative, new_mean); !r) return r;
  if (options_.adaptive_variance) {
    if (common_options().residual_mean == ResidualMean::kUpdated) work.mean = new_mean;
    LatentPolicy out;
    if (Result r = update_projection_and_variance(data, NoiseModel::kDiagonal, work, out); !r) return r;
    work = std::move(out);
  }
  work.mean = std::move(new_mean);
  next = std::move(work);
  return Result::success();
}

}  // namespace lsps::learner
