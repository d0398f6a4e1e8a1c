#include "lsps/learner/cmaes.hpp"

#include "blas_products.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#if LSPS_HAVE_LAPACKE
#include <lapacke.h>
#endif

namespace lsps::learner {

#if LSPS_HAVE_LAPACKE
bool lapack_eigensolver_available() { return true; }
Eigensolver default_eigensolver() { return Eigensolver::kLapack; }
#else
bool lapack_eigensolver_available() { return false; }
Eigensolver default_eigensolver() { return Eigensolver::kEigen; }
#endif


Cmaes::Cmaes(Eigen::VectorXd mean0, CmaesOptions options)
    : options_(options), mean_(std::move(mean0)), sigma_(options.sigma0) {
  const Eigen::Index n_index = mean_.size();
  if (n_index < 1 || !mean_.allFinite()) throw std::invalid_argument("CMA-ES: mean must be finite, N >= 1");
  if (!(options_.sigma0 > 0.0) || !std::isfinite(options_.sigma0))
    throw std::invalid_argument("CMA-ES: sigma0 is required and must be > 0");
  const double n = static_cast<double>(n_index);
  lambda_ = options_.lambda > 0 ? options_.lambda : 4 + static_cast<int>(std::floor(3.0 * std::log(n)));
  if (lambda_ < 2) throw std::invalid_argument("CMA-ES: lambda must be >= 2");
  if (options_.eigensolver == Eigensolver::kLapack && !lapack_eigensolver_available())
    throw std::invalid_argument("CMA-ES: the LAPACK eigensolver is not in this build (no LAPACKE)");
  if (!(options_.decomposition_gap >= 0.0) || !std::isfinite(options_.decomposition_gap))
    throw std::invalid_argument("CMA-ES: decomposition_gap must be finite and >= 0");
  mu_ = lambda_ / 2;
  // w'_i = ln((λ+1)/2) − ln i for all λ (tutorial eq. 49); μ_eff over the positive ones, μ_eff⁻
  // (for eq. 51) over the rest.
  Eigen::VectorXd w_prime(lambda_);
  for (int i = 0; i < lambda_; ++i)
    w_prime(i) = std::log((lambda_ + 1) / 2.0) - std::log(static_cast<double>(i + 1));
  const Eigen::VectorXd w_pos = w_prime.head(mu_), w_neg = w_prime.tail(lambda_ - mu_);
  mueff_ = w_pos.sum() * w_pos.sum() / w_pos.squaredNorm();
  const double mueff_neg = w_neg.squaredNorm() > 0.0 ? w_neg.sum() * w_neg.sum() / w_neg.squaredNorm() : 0.0;

  cc_ = (4.0 + mueff_ / n) / (n + 4.0 + 2.0 * mueff_ / n);
  cs_ = (mueff_ + 2.0) / (n + mueff_ + 5.0);
  c1_ = 2.0 / ((n + 1.3) * (n + 1.3) + mueff_);
  cmu_ = std::min(1.0 - c1_, 2.0 * (mueff_ - 2.0 + 1.0 / mueff_) / ((n + 2.0) * (n + 2.0) + mueff_));
  if (options_.separable) {
    // Ros & Hansen 2008: a diagonal C has N instead of N²/2 degrees of freedom: learn faster.
    const double factor = (n + 2.0) / 3.0;
    c1_ = std::min(1.0, c1_ * factor);
    cmu_ = std::min(1.0 - c1_, cmu_ * factor);
  }
  // Eq. 53: positive weights sum to 1; the negative ones (active CMA, full C only) are scaled so
  // that they neither outweigh the positive update (α_μ⁻, α_μeff⁻) nor can make C indefinite
  // (α_posdef⁻). Without them the λ − μ worst get weight 0 (the pre-2016 default).
  weights_ = Eigen::VectorXd::Zero(lambda_);
  weights_.head(mu_) = w_pos / w_pos.sum();
  const double neg_sum = -w_neg.sum();  // Σ |w'_i| over the non-positive ones
  if (options_.active && !options_.separable && neg_sum > 0.0 && cmu_ > 0.0) {
    const double alpha = std::min({1.0 + c1_ / cmu_, 1.0 + 2.0 * mueff_neg / (mueff_ + 2.0),
                                   (1.0 - c1_ - cmu_) / (n * cmu_)});
    weights_.tail(lambda_ - mu_) = alpha / neg_sum * w_neg;
  }
  damps_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mueff_ - 1.0) / (n + 1.0)) - 1.0) + cs_;
  chi_n_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));

  pc_ = Eigen::VectorXd::Zero(n_index);
  ps_ = Eigen::VectorXd::Zero(n_index);
  d_ = Eigen::VectorXd::Ones(n_index);
  if (options_.separable) {
    c_diag_ = Eigen::VectorXd::Ones(n_index);
  } else {
    c_ = Eigen::MatrixXd::Identity(n_index, n_index);
    b_ = Eigen::MatrixXd::Identity(n_index, n_index);
    lazy_gap_evaluations_ = options_.decomposition_gap * static_cast<double>(lambda_) / ((c1_ + cmu_) * n);
  }
  best_fitness_ = std::numeric_limits<double>::infinity();
  best_x_ = mean_;
}

Eigen::MatrixXd Cmaes::ask(rt::Rng& rng) const {
  const Eigen::Index n = mean_.size();
  Eigen::MatrixXd z(n, lambda_);
  for (Eigen::Index k = 0; k < lambda_; ++k)
    for (Eigen::Index i = 0; i < n; ++i) z(i, k) = rng.normal();
  Eigen::MatrixXd y = d_.asDiagonal() * z;  // D z
  if (!options_.separable) {
    Eigen::MatrixXd bdz;
    detail::gemm(sigma_, b_, false, y, false, 0.0, bdz);  // σ B D z
    return bdz.colwise() + mean_;
  }
  return (sigma_ * y).colwise() + mean_;
}

Result Cmaes::tell(const Eigen::MatrixXd& x, const Eigen::VectorXd& fitness) {
  const Eigen::Index n = mean_.size();
  if (x.rows() != n || x.cols() != lambda_ || fitness.size() != lambda_)
    return Result::failure("CMA-ES tell: expected " + std::to_string(lambda_) + " candidates of size " +
                           std::to_string(n));
  if (!x.allFinite() || !fitness.allFinite()) return Result::failure("CMA-ES tell: non-finite candidate or fitness");

  std::vector<Eigen::Index> order(static_cast<std::size_t>(lambda_));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return fitness(a) < fitness(b); });

  // Steps y_i = (x_i:λ − m) / σ of all λ, best first; the mean moves along the μ best.
  Eigen::MatrixXd y(n, lambda_);
  for (int i = 0; i < lambda_; ++i) y.col(i) = (x.col(order[static_cast<std::size_t>(i)]) - mean_) / sigma_;
  const Eigen::VectorXd y_w = y.leftCols(mu_) * weights_.head(mu_);

  // C^{-1/2} v = B D⁻¹ Bᵀ v (from the last decomposition, as in the lazy-update scheme).
  const auto c_inv_sqrt = [&](const Eigen::MatrixXd& v) -> Eigen::MatrixXd {
    if (options_.separable) return d_.cwiseInverse().asDiagonal() * v;
    return b_ * (d_.cwiseInverse().asDiagonal() * (b_.transpose() * v));
  };
  const Eigen::VectorXd c_inv_sqrt_yw = c_inv_sqrt(y_w);
  const Eigen::VectorXd ps = (1.0 - cs_) * ps_ + std::sqrt(cs_ * (2.0 - cs_) * mueff_) * c_inv_sqrt_yw;
  const double gen = static_cast<double>(generation_ + 1);
  const double ps_norm = ps.norm();
  const bool hsig = ps_norm / std::sqrt(1.0 - std::pow(1.0 - cs_, 2.0 * gen)) / chi_n_ <
                    1.4 + 2.0 / (static_cast<double>(n) + 1.0);
  const Eigen::VectorXd pc = (1.0 - cc_) * pc_ + (hsig ? std::sqrt(cc_ * (2.0 - cc_) * mueff_) : 0.0) * y_w;
  const double delta_h = hsig ? 0.0 : cc_ * (2.0 - cc_);
  // Eq. 47: C ← (1 + c1 δ(h_σ) − c1 − cμ Σ_j w_j) C + c1 p_c p_cᵀ + cμ Σ_i w°_i y_i y_iᵀ.
  const double decay = 1.0 - c1_ - cmu_ * weights_.sum() + c1_ * delta_h;
  // Eq. 46: w°_i = w_i for w_i ≥ 0, w_i N / ‖C^{-1/2} y_i‖² otherwise (a long bad step must not
  // shrink C more than a short one).
  Eigen::VectorXd w_circ = weights_;
  if (weights_.tail(lambda_ - mu_).minCoeff() < 0.0) {
    // ‖C^{-1/2} y‖ = ‖B D⁻¹ Bᵀ y‖ = ‖D⁻¹ Bᵀ y‖ (B orthogonal): one product instead of two.
    Eigen::MatrixXd z;
    if (options_.separable) {
      z = c_inv_sqrt(y.rightCols(lambda_ - mu_));
    } else {
      detail::gemm(1.0, b_, true, y.rightCols(lambda_ - mu_), false, 0.0, z);
      z = d_.cwiseInverse().asDiagonal() * z;
    }
    for (int i = mu_; i < lambda_; ++i)
      if (weights_(i) < 0.0) {
        const double len2 = z.col(i - mu_).squaredNorm();
        if (!(len2 > 0.0)) return Result::failure("CMA-ES tell: a candidate equals the mean");
        w_circ(i) = weights_(i) * static_cast<double>(n) / len2;
      }
  }

  const double sigma = sigma_ * std::exp(cs_ / damps_ * (ps_norm / chi_n_ - 1.0));
  if (!std::isfinite(sigma) || !(sigma > 0.0) || !pc.allFinite() || !ps.allFinite())
    return Result::failure("CMA-ES tell: degenerate state (step size or paths not finite)");

  if (options_.separable) {
    Eigen::VectorXd c = decay * c_diag_ + c1_ * pc.cwiseAbs2() + cmu_ * (y.cwiseAbs2() * w_circ);
    if (!c.allFinite() || (c.array() <= 0.0).any()) return Result::failure("CMA-ES tell: covariance degenerate");
    c_diag_ = std::move(c);
  } else {
    Eigen::MatrixXd c = decay * c_;
    c.noalias() += c1_ * pc * pc.transpose();
    const Eigen::MatrixXd y_weighted = y * w_circ.asDiagonal();
    detail::gemm(cmu_, y_weighted, false, y, true, 1.0, c);  // + cμ Σ w°_i y_i y_iᵀ
    if (!c.allFinite()) return Result::failure("CMA-ES tell: covariance not finite");
    c_ = std::move(c);
  }
  mean_ = mean_ + sigma_ * y_w;  // c_m = 1
  sigma_ = sigma;
  ps_ = ps;
  pc_ = pc;
  ++generation_;
  if (fitness(order[0]) < best_fitness_) {
    best_fitness_ = fitness(order[0]);
    best_x_ = x.col(order[0]);
  }
  if (options_.separable) {
    d_ = c_diag_.cwiseSqrt();
  } else if (static_cast<double>((generation_ - last_decomposition_) * static_cast<std::uint64_t>(lambda_)) >
             lazy_gap_evaluations_) {
    decompose();
  }
  return Result::success();
}

void Cmaes::decompose() {
  c_ = 0.5 * (c_ + c_.transpose());  // keep it exactly symmetric
  // Round-off can make a tiny eigenvalue negative; it is clamped to keep sampling well-defined. A
  // failed decomposition keeps the last B, D (the next lazy update tries again).
#if LSPS_HAVE_LAPACKE
  if (options_.eigensolver == Eigensolver::kLapack) {
    const auto n = static_cast<lapack_int>(c_.rows());
    Eigen::MatrixXd vectors = c_;  // dsyevd overwrites it with the eigenvectors (column-major)
    Eigen::VectorXd values(c_.rows());
    lapack_int info = 0;
    detail::lapack_call([&] { info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'L', n, vectors.data(), n, values.data()); });
    if (info == 0 && vectors.allFinite() && values.allFinite()) {
      b_ = std::move(vectors);
      d_ = values.cwiseMax(1e-300).cwiseSqrt();
    }
    last_decomposition_ = generation_;
    return;
  }
#endif
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c_);
  if (eig.info() == Eigen::Success) {
    b_ = eig.eigenvectors();
    d_ = eig.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
  }
  last_decomposition_ = generation_;
}

Eigen::MatrixXd Cmaes::covariance() const {
  if (options_.separable) return c_diag_.asDiagonal();
  return c_;
}

double Cmaes::condition() const {
  const double mx = d_.maxCoeff(), mn = d_.minCoeff();
  return (mx * mx) / (mn * mn);
}

}  // namespace lsps::learner
