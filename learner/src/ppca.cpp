#include "lsps/learner/ppca.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

namespace lsps::learner {

Result fit_ppca_zero_mean(const Eigen::MatrixXd& x, int latent, PpcaFit& out) {
  const Eigen::Index d = x.rows();
  if (x.cols() < 1) return Result::failure("PPCA: no samples");
  if (latent < 1 || latent >= d) return Result::failure("PPCA: need 1 <= latent < dimension");
  if (!x.allFinite()) return Result::failure("PPCA: non-finite sample");
  const Eigen::MatrixXd s = x * x.transpose() / static_cast<double>(x.cols());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s);
  if (eig.info() != Eigen::Success) return Result::failure("PPCA: eigendecomposition failed");
  // Eigen sorts ascending: the principal directions are the last `latent` columns.
  const Eigen::VectorXd ev = eig.eigenvalues();
  const Eigen::Index n = latent;
  const double sigma2 = ev.head(d - n).mean();
  PpcaFit fit;
  fit.variance = sigma2;
  fit.projection.resize(d, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index k = d - 1 - i;  // i-th largest
    fit.projection.col(i) = eig.eigenvectors().col(k) * std::sqrt(std::max(0.0, ev(k) - sigma2));
  }
  out = std::move(fit);
  return Result::success();
}

Result ppca_from_demonstrations(const std::vector<Eigen::MatrixXd>& demos, const Eigen::MatrixXd& features,
                                int latent, double variance_floor, LatentPolicy& out) {
  if (demos.empty()) return Result::failure("PPCA init: no demonstrations");
  if (!(variance_floor > 0.0)) return Result::failure("PPCA init: variance_floor must be > 0");
  WeightedActions data;
  data.features = features;
  data.actions = demos;
  data.weights = Eigen::MatrixXd::Ones(static_cast<Eigen::Index>(demos.size()), features.cols());
  if (Result r = validate(data); !r) return Result::failure("PPCA init: " + r.error);
  const Eigen::Index joints = demos.front().rows(), t_steps = features.cols();
  LatentPolicy p;
  if (Result r = update_mean(data, Eigen::MatrixXd::Zero(joints, features.rows()), 1e-9, p.mean); !r)
    return Result::failure("PPCA init: " + r.error);
  const Eigen::RowVectorXd inv_norm = features.colwise().norm().cwiseInverse();
  Eigen::MatrixXd samples(joints, static_cast<Eigen::Index>(demos.size()) * t_steps);
  const Eigen::MatrixXd mean_phi = p.mean * features;
  for (std::size_t i = 0; i < demos.size(); ++i)
    samples.middleCols(static_cast<Eigen::Index>(i) * t_steps, t_steps) =
        (demos[i] - mean_phi).array().rowwise() * inv_norm.array();
  PpcaFit fit;
  if (Result r = fit_ppca_zero_mean(samples, latent, fit); !r) return Result::failure("PPCA init: " + r.error);
  p.variance = Eigen::VectorXd::Constant(joints, std::max(fit.variance, variance_floor));
  p.projection = fit.projection;
  for (Eigen::Index c = 0; c < p.projection.cols(); ++c) {
    const double norm = p.projection.col(c).norm();
    const double min_norm = std::sqrt(variance_floor);
    if (norm < min_norm) {
      // A demonstration set with no spread along this direction would give W = 0 (a fixed point):
      // keep the principal direction at the floor's scale so the EM can grow it.
      if (norm > 0.0) {
        p.projection.col(c) *= min_norm / norm;
      } else {
        p.projection.col(c).setZero();
        p.projection(c % joints, c) = min_norm;
      }
    }
  }
  out = std::move(p);
  return Result::success();
}

}  // namespace lsps::learner
