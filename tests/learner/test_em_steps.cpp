// PePPcEr's EM steps against independent references: closed-form PPCA (eigendecomposition),
// weighted least squares (QR), brute-force Gaussian conditioning, and the weighted likelihood.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "lsps/learner/em_steps.hpp"
#include "reference.hpp"

namespace lsps::learner {
namespace {

using test::random_matrix;

// Data from a known PPCA model x = W z + μ + ε; as PePPcEr data: P = 1, φ_t = 1 for all t.
WeightedActions ppca_data(rt::Rng& rng, int d, int n, int samples, Eigen::MatrixXd& x) {
  // Orthogonal columns of norms 3, 2: a clear eigengap over the noise.
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(random_matrix(rng, d, n)).householderQ() *
                            Eigen::MatrixXd::Identity(d, n);
  Eigen::MatrixXd w_true = q;
  for (int k = 0; k < n; ++k) w_true.col(k) *= 3.0 - k;
  const Eigen::VectorXd mu = random_matrix(rng, d, 1, 2.0);
  x = (w_true * random_matrix(rng, n, samples)).colwise() + mu;
  // Noise variance 1, comparable to the signal: PPCA EM contracts by ≈ 1 − 2σ²/λ per iteration in
  // the amplitude of W, so a small σ² would need thousands of iterations (a property of EM).
  x += random_matrix(rng, d, samples, 1.0);
  WeightedActions data;
  data.features = Eigen::MatrixXd::Ones(1, samples);
  data.actions = {x};
  data.weights = Eigen::MatrixXd::Ones(1, samples);
  return data;
}

LatentPolicy start_policy(rt::Rng& rng, int d, int n, int p) {
  LatentPolicy s;
  s.mean = Eigen::MatrixXd::Zero(d, p);
  s.projection = random_matrix(rng, d, n, 0.5);
  s.variance = Eigen::VectorXd::Constant(d, 1.0);
  return s;
}

LatentPolicy run_em(const WeightedActions& data, NoiseModel noise, LatentPolicy p, int iterations) {
  Eigen::MatrixXd mean;
  EXPECT_TRUE(update_mean(data, p.mean, 0.0, mean).ok);
  p.mean = mean;
  for (int i = 0; i < iterations; ++i) {
    LatentPolicy next;
    const Result r = update_projection_and_variance(data, noise, p, next);
    EXPECT_TRUE(r.ok) << r.error;
    p = next;
  }
  return p;
}

TEST(EmSteps, IsotropicConvergesToClosedFormPpca) {
  rt::Rng rng(11);
  const int d = 6, n = 2, samples = 1000;
  Eigen::MatrixXd x;
  const WeightedActions data = ppca_data(rng, d, n, samples, x);
  const LatentPolicy p = run_em(data, NoiseModel::kIsotropic, start_policy(rng, d, n, 1), 300);
  const test::PpcaReference ref = test::closed_form_ppca(x, Eigen::VectorXd::Ones(samples), n);
  EXPECT_LT((p.mean.col(0) - ref.mean).norm(), 1e-10);
  const Eigen::MatrixXd wwt = p.projection * p.projection.transpose();
  EXPECT_LT((wwt - ref.wwt).norm() / ref.wwt.norm(), 1e-7);
  EXPECT_NEAR(p.variance(0), ref.sigma2, 1e-8 * ref.sigma2);
  EXPECT_TRUE((p.variance.array() == p.variance(0)).all());
}

TEST(EmSteps, WeightedIsotropicConvergesToWeightedPpca) {
  rt::Rng rng(12);
  const int d = 5, n = 2, samples = 1000;
  Eigen::MatrixXd x;
  WeightedActions data = ppca_data(rng, d, n, samples, x);
  for (int i = 0; i < samples; ++i) data.weights(0, i) = rng.uniform01() * 2.0;
  const LatentPolicy p = run_em(data, NoiseModel::kIsotropic, start_policy(rng, d, n, 1), 300);
  const test::PpcaReference ref = test::closed_form_ppca(x, data.weights.row(0).transpose(), n);
  EXPECT_LT((p.mean.col(0) - ref.mean).norm(), 1e-10);
  EXPECT_LT((p.projection * p.projection.transpose() - ref.wwt).norm() / ref.wwt.norm(), 1e-7);
  EXPECT_NEAR(p.variance(0), ref.sigma2, 1e-8 * ref.sigma2);
}

TEST(EmSteps, DiagonalFixedPointSatisfiesFactorAnalysisConditions) {
  // No closed form for factor analysis; its ML stationarity conditions are (S = sample covariance,
  // Σ = WWᵀ + Ψ): S Σ⁻¹ W = W and Ψ = diag(S − W Wᵀ).
  rt::Rng rng(13);
  const int d = 6, n = 2, samples = 1000;
  Eigen::MatrixXd x;
  WeightedActions data = ppca_data(rng, d, n, samples, x);
  for (int j = 0; j < d; ++j) data.actions[0].row(j) *= 1.0 + 0.3 * j;  // unequal noise per joint
  const Eigen::MatrixXd xs = data.actions[0];
  const LatentPolicy p = run_em(data, NoiseModel::kDiagonal, start_policy(rng, d, n, 1), 1000);
  const Eigen::VectorXd mu = xs.rowwise().mean();
  const Eigen::MatrixXd c = xs.colwise() - mu;
  const Eigen::MatrixXd s = c * c.transpose() / samples;
  Eigen::MatrixXd sigma = p.projection * p.projection.transpose();
  sigma.diagonal() += p.variance;
  const Eigen::MatrixXd lhs = s * sigma.inverse() * p.projection;
  EXPECT_LT((lhs - p.projection).norm() / p.projection.norm(), 1e-6);
  const Eigen::VectorXd psi_expected = (s - p.projection * p.projection.transpose()).diagonal();
  EXPECT_LT((p.variance - psi_expected).norm() / psi_expected.norm(), 1e-6);
}

TEST(EmSteps, MeanStepEqualsIndependentWeightedLeastSquares) {
  rt::Rng rng(21);
  const int d = 3, p = 4, t = 7, h = 5;
  WeightedActions data;
  data.features = random_matrix(rng, p, t);
  for (int i = 0; i < h; ++i) data.actions.push_back(random_matrix(rng, d, t));
  data.weights.resize(h, t);
  for (int i = 0; i < h; ++i)
    for (int k = 0; k < t; ++k) data.weights(i, k) = rng.uniform01();
  Eigen::MatrixXd mean;
  ASSERT_TRUE(update_mean(data, Eigen::MatrixXd::Zero(d, p), 0.0, mean).ok);
  // Reference: per joint, minimise Σ (q/φᵀφ)(a_j − m_j·φ)² by QR on the √w-scaled design matrix.
  Eigen::MatrixXd design(h * t, p);
  Eigen::VectorXd sqrt_w(h * t);
  for (int i = 0; i < h; ++i)
    for (int k = 0; k < t; ++k) {
      const Eigen::VectorXd phi = data.features.col(k);
      sqrt_w(i * t + k) = std::sqrt(data.weights(i, k) / phi.squaredNorm());
      design.row(i * t + k) = sqrt_w(i * t + k) * phi.transpose();
    }
  for (int j = 0; j < d; ++j) {
    Eigen::VectorXd rhs(h * t);
    for (int i = 0; i < h; ++i)
      for (int k = 0; k < t; ++k) rhs(i * t + k) = sqrt_w(i * t + k) * data.actions[static_cast<std::size_t>(i)](j, k);
    const Eigen::VectorXd m_ref = design.colPivHouseholderQr().solve(rhs);
    EXPECT_LT((mean.row(j).transpose() - m_ref).norm(), 1e-10 * (1.0 + m_ref.norm()));
  }
}

TEST(EmSteps, MeanStepRegularisesDeadFeatureTowardPreviousMean) {
  rt::Rng rng(22);
  const int d = 2, p = 3, t = 10;
  WeightedActions data;
  data.features = random_matrix(rng, p, t).cwiseAbs();
  data.features.row(2).setZero();  // a feature that never fires: Σ q φφᵀ is singular
  data.actions = {random_matrix(rng, d, t), random_matrix(rng, d, t)};
  data.weights = Eigen::MatrixXd::Ones(2, t);
  const Eigen::MatrixXd previous = random_matrix(rng, d, p);
  Eigen::MatrixXd mean;
  const Result r = update_mean(data, previous, 1e-9, mean);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_TRUE(mean.allFinite());
  EXPECT_LT((mean.col(2) - previous.col(2)).norm(), 1e-12);
}

// The ridge's rule λ = max(ridge_relative · tr(B)/P, 1e-10 λ_max(B) − λ_min(B)) on either side of a
// condition of 1e-10, against the closed form: features that are two orthonormal directions
// (rotated by 30°), so B = R diag(2, 2c) Rᵀ with the weight c on the second direction's steps, and
// the reference M = (A + λ M_prev)(B + λ I)⁻¹ solved by full-pivot LU with λ from the known
// eigenvalues 2 and 2c. c spans well conditioned (λ = 0 without a relative ridge), near the
// threshold and beyond it (λ > 0).
TEST(EmSteps, MeanStepRidgeFollowsTheEigenvalueRuleAroundTheConditionThreshold) {
  rt::Rng rng(23);
  const double angle = 3.14159265358979323846 / 6.0;
  Eigen::Matrix2d rot;
  rot << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  for (const double c : {1e-6, 1e-9, 3e-10, 1.5e-10, 4e-11, 1e-11, 1e-13})
    for (const double relative : {0.0, 1e-12}) {
      WeightedActions data;
      data.features.resize(2, 4);
      data.features << rot.col(0), rot.col(0) * 3.0, rot.col(1) * 0.5, rot.col(1);  // φφᵀ/s: scale-free
      data.actions = {random_matrix(rng, 2, 4)};
      data.weights.resize(1, 4);
      data.weights << 1.0, 1.0, c, c;
      const Eigen::MatrixXd previous = random_matrix(rng, 2, 2);
      Eigen::MatrixXd mean;
      ASSERT_TRUE(update_mean(data, previous, relative, mean).ok) << "c = " << c;
      const Eigen::Matrix2d b = rot * Eigen::Vector2d(2.0, 2.0 * c).asDiagonal() * rot.transpose();
      Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
      for (int t = 0; t < 4; ++t) {
        const Eigen::Vector2d phi = data.features.col(t);
        a += data.weights(0, t) / phi.squaredNorm() * data.actions[0].col(t) * phi.transpose();
      }
      const double lambda = std::max(relative * (2.0 + 2.0 * c) / 2.0, 1e-10 * 2.0 - 2.0 * c);
      const Eigen::Matrix2d reference =
          (Eigen::Matrix2d::Identity() * lambda + b).transpose().fullPivLu().solve((a + lambda * previous).transpose()).transpose();
      EXPECT_LT((mean - reference).norm(), 1e-5 * reference.norm()) << "c = " << c << ", relative ridge " << relative;
    }
}

TEST(EmSteps, PosteriorMomentsEqualBruteForceConditioning) {
  rt::Rng rng(31);
  const int d = 5, n = 3, p = 4;
  for (NoiseModel noise : {NoiseModel::kIsotropic, NoiseModel::kDiagonal}) {
    LatentPolicy pol;
    pol.mean = random_matrix(rng, d, p);
    pol.projection = random_matrix(rng, d, n);
    pol.variance = (random_matrix(rng, d, 1).array().abs() + 0.1).matrix();
    if (noise == NoiseModel::kIsotropic) pol.variance.setConstant(0.7);
    const Eigen::VectorXd phi = random_matrix(rng, p, 1);
    const Eigen::VectorXd a = random_matrix(rng, d, 1, 2.0);
    const double s = phi.squaredNorm();
    // Joint of (y, a): y ~ N(0, sI), a = W y + Mφ + ε, ε ~ N(0, sΨ). Condition a on the joint.
    Eigen::MatrixXd joint(n + d, n + d);
    joint.topLeftCorner(n, n) = s * Eigen::MatrixXd::Identity(n, n);
    joint.topRightCorner(n, d) = s * pol.projection.transpose();
    joint.bottomLeftCorner(d, n) = s * pol.projection;
    Eigen::MatrixXd psi = pol.variance.asDiagonal();
    joint.bottomRightCorner(d, d) = s * (pol.projection * pol.projection.transpose() + psi);
    const Eigen::MatrixXd saa_inv = joint.bottomRightCorner(d, d).inverse();
    const Eigen::VectorXd mean_ref = joint.topRightCorner(n, d) * saa_inv * (a - pol.mean * phi);
    const Eigen::MatrixXd cov_ref =
        joint.topLeftCorner(n, n) - joint.topRightCorner(n, d) * saa_inv * joint.bottomLeftCorner(d, n);
    const PosteriorMoments m = posterior_moments(pol, noise, phi, a);
    ASSERT_EQ(m.mean.size(), n);
    EXPECT_LT((m.mean - mean_ref).norm(), 1e-10 * (1.0 + mean_ref.norm()));
    const Eigen::MatrixXd second_ref = cov_ref + mean_ref * mean_ref.transpose();
    EXPECT_LT((m.second_moment - second_ref).norm(), 1e-10 * (1.0 + second_ref.norm()));
  }
}

// Σ q log N(a; Mφ, φᵀφ(WWᵀ + Ψ)) computed directly (dense covariance per step).
double reference_weighted_ll(const WeightedActions& d, const LatentPolicy& p) {
  Eigen::MatrixXd unit = p.projection * p.projection.transpose();
  unit.diagonal() += p.variance;
  double total = 0.0;
  for (std::size_t h = 0; h < d.actions.size(); ++h)
    for (Eigen::Index t = 0; t < d.features.cols(); ++t) {
      const Eigen::VectorXd phi = d.features.col(t);
      total += d.weights(static_cast<Eigen::Index>(h), t) *
               test::log_normal_density(d.actions[h].col(t), p.mean * phi, phi.squaredNorm() * unit);
    }
  return total;
}

TEST(EmSteps, UpdatesNeverDecreaseTheWeightedLikelihood) {
  rt::Rng rng(41);
  const int d = 6, n = 2, p = 5, t = 12, h = 8;
  for (NoiseModel noise : {NoiseModel::kIsotropic, NoiseModel::kDiagonal}) {
    WeightedActions data;
    data.features = random_matrix(rng, p, t).cwiseAbs();
    for (int i = 0; i < h; ++i) data.actions.push_back(random_matrix(rng, d, t, 1.5));
    data.weights.resize(h, t);
    for (int i = 0; i < h; ++i)
      for (int k = 0; k < t; ++k) data.weights(i, k) = rng.uniform01();
    LatentPolicy pol = start_policy(rng, d, n, p);
    pol.mean = random_matrix(rng, d, p);
    double previous = reference_weighted_ll(data, pol);
    EXPECT_NEAR(weighted_log_likelihood(data, pol), previous, 1e-9 * std::abs(previous));
    for (int it = 0; it < 30; ++it) {
      LatentPolicy next = pol;
      ASSERT_TRUE(update_mean(data, pol.mean, 0.0, next.mean).ok);
      const double after_mean = reference_weighted_ll(data, next);
      EXPECT_GE(after_mean, previous - 1e-9 * std::abs(previous)) << "mean step, iteration " << it;
      LatentPolicy out;
      ASSERT_TRUE(update_projection_and_variance(data, noise, next, out).ok);
      const double after = reference_weighted_ll(data, out);
      EXPECT_GE(after, after_mean - 1e-9 * std::abs(after_mean)) << "W/variance step, iteration " << it;
      previous = after;
      pol = out;
    }
  }
}

TEST(EmSteps, ProjectionStepMaximisesTheExpectedCompleteDataBound) {
  // The right side of eq. 7 with q(y|a) fixed at the current posterior: the new W, Ψ must beat
  // random perturbations of themselves.
  rt::Rng rng(42);
  const int d = 4, n = 2, p = 3, t = 9, h = 6;
  WeightedActions data;
  data.features = random_matrix(rng, p, t).cwiseAbs();
  for (int i = 0; i < h; ++i) data.actions.push_back(random_matrix(rng, d, t));
  data.weights = (random_matrix(rng, h, t).array().abs()).matrix();
  LatentPolicy cur = start_policy(rng, d, n, p);
  cur.variance = (random_matrix(rng, d, 1).array().abs() + 0.2).matrix();
  auto bound = [&](const LatentPolicy& th) {
    // Σ q E_q[log N(a; W y + Mφ, sΨ)] with moments of q from `cur`, evaluated directly.
    double total = 0.0;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < h; ++i)
      for (int k = 0; k < t; ++k) {
        const Eigen::VectorXd phi = data.features.col(k);
        const double s = phi.squaredNorm();
        const Eigen::VectorXd a = data.actions[static_cast<std::size_t>(i)].col(k);
        const PosteriorMoments m = posterior_moments(cur, NoiseModel::kDiagonal, phi, a);
        const Eigen::VectorXd r = a - th.mean * phi;
        double e = 0.0;
        for (int j = 0; j < d; ++j) {
          const Eigen::RowVectorXd wj = th.projection.row(j);
          const double sq = r(j) * r(j) - 2.0 * r(j) * wj.dot(m.mean) + (wj * m.second_moment * wj.transpose())(0, 0);
          e += -0.5 * (std::log(2.0 * pi * s * th.variance(j)) + sq / (s * th.variance(j)));
        }
        total += data.weights(i, k) * e;
      }
    return total;
  };
  LatentPolicy best;
  ASSERT_TRUE(update_projection_and_variance(data, NoiseModel::kDiagonal, cur, best).ok);
  const double b0 = bound(best);
  for (int trial = 0; trial < 20; ++trial) {
    LatentPolicy other = best;
    other.projection += random_matrix(rng, d, n, 0.05);
    other.variance = (other.variance.array() * (1.0 + 0.1 * random_matrix(rng, d, 1).array()).abs()).matrix();
    EXPECT_GT(b0, bound(other));
  }
}

TEST(EmSteps, ZeroProjectionIsAFixedPoint) {
  rt::Rng rng(51);
  WeightedActions data;
  data.features = random_matrix(rng, 3, 6).cwiseAbs();
  data.actions = {random_matrix(rng, 4, 6)};
  data.weights = Eigen::MatrixXd::Ones(1, 6);
  LatentPolicy p;
  p.mean = Eigen::MatrixXd::Zero(4, 3);
  p.projection = Eigen::MatrixXd::Zero(4, 2);
  p.variance = Eigen::VectorXd::Ones(4);
  LatentPolicy next;
  ASSERT_TRUE(update_projection_and_variance(data, NoiseModel::kDiagonal, p, next).ok);
  EXPECT_TRUE(next.projection.isZero(0.0));
}

TEST(EmSteps, RejectsBadData) {
  rt::Rng rng(61);
  WeightedActions good;
  good.features = random_matrix(rng, 3, 5).cwiseAbs();
  good.actions = {random_matrix(rng, 2, 5)};
  good.weights = Eigen::MatrixXd::Ones(1, 5);
  Eigen::MatrixXd mean;
  const Eigen::MatrixXd prev = Eigen::MatrixXd::Zero(2, 3);
  WeightedActions bad = good;
  bad.weights(0, 2) = std::nan("");
  EXPECT_FALSE(update_mean(bad, prev, 0.0, mean).ok);
  bad = good;
  bad.weights(0, 1) = -1.0;
  EXPECT_FALSE(update_mean(bad, prev, 0.0, mean).ok);
  bad = good;
  bad.weights.setZero();
  EXPECT_FALSE(update_mean(bad, prev, 0.0, mean).ok);
  bad = good;
  bad.actions[0](1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(update_mean(bad, prev, 0.0, mean).ok);
  bad = good;
  bad.actions.clear();
  bad.weights.resize(0, 5);
  EXPECT_FALSE(update_mean(bad, prev, 0.0, mean).ok);
  EXPECT_EQ(mean.size(), 0);  // never written on failure
}

// Borrowed actions (action_views, as a learner's update passes them) give what the same actions
// held give, and a null view is refused.
TEST(EmSteps, BorrowedActionsGiveWhatHeldActionsGive) {
  rt::Rng rng(62);
  WeightedActions held;
  held.features = random_matrix(rng, 3, 6).cwiseAbs();
  for (int h = 0; h < 4; ++h) held.actions.push_back(random_matrix(rng, 2, 6));
  held.weights = random_matrix(rng, 4, 6).cwiseAbs();
  WeightedActions borrowed;
  borrowed.features = held.features;
  borrowed.weights = held.weights;
  for (const Eigen::MatrixXd& a : held.actions) borrowed.action_views.push_back(&a);
  borrowed.actions = {random_matrix(rng, 2, 6)};  // storage only: ignored while views are set
  const Eigen::MatrixXd prev = Eigen::MatrixXd::Zero(2, 3);
  Eigen::MatrixXd mean_held, mean_borrowed;
  ASSERT_TRUE(update_mean(held, prev, 1e-9, mean_held).ok);
  ASSERT_TRUE(update_mean(borrowed, prev, 1e-9, mean_borrowed).ok);
  EXPECT_EQ(mean_held, mean_borrowed);
  LatentPolicy p{mean_held, random_matrix(rng, 2, 1, 0.3), Eigen::VectorXd::Constant(2, 0.5)};
  LatentPolicy next_held, next_borrowed;
  ASSERT_TRUE(update_projection_and_variance(held, NoiseModel::kDiagonal, p, next_held).ok);
  ASSERT_TRUE(update_projection_and_variance(borrowed, NoiseModel::kDiagonal, p, next_borrowed).ok);
  EXPECT_EQ(next_held.projection, next_borrowed.projection);
  EXPECT_EQ(next_held.variance, next_borrowed.variance);
  EXPECT_EQ(weighted_log_likelihood(held, p), weighted_log_likelihood(borrowed, p));
  borrowed.action_views[2] = nullptr;
  EXPECT_FALSE(validate(borrowed).ok);
  EXPECT_FALSE(update_mean(borrowed, prev, 1e-9, mean_borrowed).ok);
}

}  // namespace
}  // namespace lsps::learner
