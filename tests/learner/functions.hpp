// The CMA-ES test functions (10-D in the tests): sphere, ellipsoid with condition 1e6, Rosenbrock.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace lsps::learner::test {

inline double sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

inline double ellipsoid(const Eigen::VectorXd& x) {
  const Eigen::Index n = x.size();
  double f = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    f += std::pow(10.0, 6.0 * static_cast<double>(i) / static_cast<double>(n - 1)) * x(i) * x(i);
  return f;
}

inline double rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double a = x(i) * x(i) - x(i + 1), b = x(i) - 1.0;
    f += 100.0 * a * a + b * b;
  }
  return f;
}

}  // namespace lsps::learner::test
