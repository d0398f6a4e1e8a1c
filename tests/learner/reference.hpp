// Independent reference computations for the learner tests: written from the textbook formulas
// directly (explicit covariances, dense inverses, eigendecompositions), sharing no code with learner/.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "lsps/rt/rng.hpp"

namespace lsps::learner::test {

inline Eigen::MatrixXd random_matrix(lsps::rt::Rng& rng, Eigen::Index r, Eigen::Index c, double scale = 1.0) {
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = scale * rng.normal();
  return m;
}

// log N(x; mu, cov) by a full-pivot LU determinant and a dense inverse.
inline double log_normal_density(const Eigen::VectorXd& x, const Eigen::VectorXd& mu, const Eigen::MatrixXd& cov) {
  const double pi = 3.14159265358979323846;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(cov);
  const Eigen::VectorXd r = x - mu;
  return -0.5 * (static_cast<double>(x.size()) * std::log(2.0 * pi) + std::log(lu.determinant()) +
                 r.dot(lu.inverse() * r));
}

// Closed-form PPCA ML (Tipping & Bishop 1999, eqs. 7–8) of weighted samples (columns): weighted
// mean, weighted covariance S, σ² = mean of the d − n smallest eigenvalues, W Wᵀ = U(Λ − σ²)Uᵀ.
struct PpcaReference {
  Eigen::VectorXd mean;
  Eigen::MatrixXd wwt;
  double sigma2;
};
inline PpcaReference closed_form_ppca(const Eigen::MatrixXd& x, const Eigen::VectorXd& w, int n) {
  const double wsum = w.sum();
  PpcaReference ref;
  ref.mean = x * w / wsum;
  const Eigen::MatrixXd c = x.colwise() - ref.mean;
  const Eigen::MatrixXd s = c * w.asDiagonal() * c.transpose() / wsum;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s);
  const Eigen::Index d = x.rows();
  ref.sigma2 = eig.eigenvalues().head(d - n).mean();
  const Eigen::MatrixXd u = eig.eigenvectors().rightCols(n);
  const Eigen::VectorXd lam = eig.eigenvalues().tail(n).array() - ref.sigma2;
  ref.wwt = u * lam.asDiagonal() * u.transpose();
  return ref;
}

}  // namespace lsps::learner::test
