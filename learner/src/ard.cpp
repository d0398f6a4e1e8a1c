#include "lsps/learner/ard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lsps::learner {

Eigen::VectorXd ard_precisions(const Eigen::MatrixXd& w) {
  Eigen::VectorXd alpha(w.cols());
  const double d = static_cast<double>(w.rows());
  for (Eigen::Index k = 0; k < w.cols(); ++k) {
    const double sq = w.col(k).squaredNorm();
    alpha(k) = sq > 0.0 ? d / sq : std::numeric_limits<double>::infinity();
  }
  return alpha;
}

double ard_data_count(const WeightedActions& data) {
  const double sum = data.weights.sum();
  const double sum_sq = data.weights.squaredNorm();
  const double steps = static_cast<double>(data.features.cols());
  const double independent = std::min(static_cast<double>(data.features.rows()), steps);
  if (!(sum_sq > 0.0)) return 0.0;
  return sum * sum / sum_sq * independent / steps;
}

void ard_prune(Eigen::MatrixXd& w, const Eigen::VectorXd& variance, double prune_precision) {
  const double noise = variance.mean();
  const Eigen::VectorXd alpha = ard_precisions(w);
  for (Eigen::Index k = 0; k < w.cols(); ++k)
    if (!(alpha(k) * noise <= prune_precision)) w.col(k).setZero();
}

int effective_latent(const Eigen::MatrixXd& w) {
  int n = 0;
  for (Eigen::Index k = 0; k < w.cols(); ++k) n += w.col(k).isZero(0.0) ? 0 : 1;
  return n;
}

}  // namespace lsps::learner
