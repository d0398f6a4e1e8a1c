#include "lsps/learner/em_steps.hpp"

#include "blas_products.hpp"
#include "lsps/rt/finite.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace lsps::learner {
namespace {

// Σ_h Σ_t q_{h,t}/s_t over each step: the per-step weight the mean step gives φ_t φ_tᵀ.
Eigen::VectorXd step_weight_over_s(const WeightedActions& data, const Eigen::VectorXd& s) {
  return data.weights.colwise().sum().transpose().cwiseQuotient(s);
}

// Whether the symmetric `b` certainly has λ_min(b) > ratio · λ_max(b), by one Cholesky instead of
// its eigenvalues (the mean step's ridge needs them only when this fails). u = max_i Σ_j |b_ij|
// bounds λ_max from above (Gershgorin); b − 2 ratio u I positive definite (its Cholesky succeeds,
// a test that rounding can upset only at the level of ε‖b‖, far below ratio · u) then gives
// λ_min(b) > 2 ratio u − O(ε‖b‖) > ratio λ_max(b). Then the ridge's second term,
// ratio λ_max − λ_min, is negative and λ = ridge_relative tr/P exactly as the eigenvalues give it.
bool conditioned_beyond(const Eigen::MatrixXd& b, double ratio) {
  const double upper = b.cwiseAbs().rowwise().sum().maxCoeff();
  if (!(upper > 0.0) || !std::isfinite(upper)) return false;
  Eigen::MatrixXd shifted = b;
  shifted.diagonal().array() -= 2.0 * ratio * upper;
  const Eigen::LLT<Eigen::MatrixXd> llt(shifted);
  return llt.info() == Eigen::Success;
}

Eigen::VectorXd squared_norms(const Eigen::MatrixXd& features) {
  return features.colwise().squaredNorm().transpose();
}

// Posterior covariance of y for s = 1 and the gain G with E[y|a] = G (a − Mφ).
struct Gain {
  Eigen::MatrixXd cov_unit;  // Cov[y | a] / s
  Eigen::MatrixXd gain;      // N × D
};

bool posterior_gain(const LatentPolicy& p, NoiseModel noise, Gain& out) {
  const Eigen::Index n = p.projection.cols();
  const Eigen::MatrixXd& w = p.projection;
  if (noise == NoiseModel::kIsotropic) {
    // Paper eq. 15: C = (σ² I + WᵀW)⁻¹, E[y|a] = C Wᵀ (a − Mφ), Cov = σ² s C.
    const double sigma2 = p.variance.mean();
    Eigen::MatrixXd m = w.transpose() * w;
    m.diagonal().array() += sigma2;
    Eigen::LLT<Eigen::MatrixXd> llt(m);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd c = llt.solve(Eigen::MatrixXd::Identity(n, n));
    out.gain = c * w.transpose();
    out.cov_unit = sigma2 * c;
  } else {
    // Factor analysis: C = (I + WᵀΨ⁻¹W)⁻¹, E[y|a] = C WᵀΨ⁻¹ (a − Mφ), Cov = s C.
    const Eigen::MatrixXd w_over_psi = p.variance.cwiseInverse().asDiagonal() * w;  // Ψ⁻¹W
    Eigen::MatrixXd m = w.transpose() * w_over_psi;
    m.diagonal().array() += 1.0;
    Eigen::LLT<Eigen::MatrixXd> llt(m);
    if (llt.info() != Eigen::Success) return false;
    out.cov_unit = llt.solve(Eigen::MatrixXd::Identity(n, n));
    out.gain = out.cov_unit * w_over_psi.transpose();
  }
  return rt::all_finite(out.gain) && rt::all_finite(out.cov_unit);
}

}  // namespace

Result validate(const LatentPolicy& p) {
  if (p.mean.size() == 0) return Result::failure("policy: empty mean");
  if (p.projection.rows() != p.mean.rows() && p.projection.cols() > 0)
    return Result::failure("policy: W has " + std::to_string(p.projection.rows()) +
                           " rows, M has " + std::to_string(p.mean.rows()));
  if (p.variance.size() != p.mean.rows()) return Result::failure("policy: variance size != joints");
  if (!rt::all_finite(p.mean) || !rt::all_finite(p.projection) || !rt::all_finite(p.variance))
    return Result::failure("policy: non-finite parameter");
  if ((p.variance.array() <= 0.0).any()) return Result::failure("policy: variance must be > 0");
  return Result::success();
}

Result validate(const WeightedActions& d) { return validate(d, ActionValues::kCheck); }

Result validate(const WeightedActions& d, ActionValues action_values) {
  const Eigen::Index p = d.features.rows(), t = d.features.cols();
  const Eigen::Index h = static_cast<Eigen::Index>(d.rollouts());
  if (h == 0) return Result::failure("empty batch: no rollouts to learn from");
  if (p == 0 || t == 0) return Result::failure("no features");
  if (d.weights.rows() != h || d.weights.cols() != t)
    return Result::failure("weights are " + std::to_string(d.weights.rows()) + "x" +
                           std::to_string(d.weights.cols()) + ", expected " + std::to_string(h) +
                           "x" + std::to_string(t));
  if (!rt::all_finite(d.features)) return Result::failure("non-finite features");
  if ((d.features.colwise().squaredNorm().array() <= 0.0).any())
    return Result::failure("a feature vector is zero (phi^T phi = 0)");
  for (std::size_t i = 0; i < d.action_views.size(); ++i)
    if (d.action_views[i] == nullptr) return Result::failure("rollout " + std::to_string(i) + ": no actions (null view)");
  const Eigen::Index joints = d.action(0).rows();
  for (Eigen::Index i = 0; i < h; ++i) {
    const Eigen::MatrixXd& a = d.action(static_cast<std::size_t>(i));
    if (a.rows() != joints || a.cols() != t)
      return Result::failure("rollout " + std::to_string(i) + ": actions have the wrong size");
    if (action_values == ActionValues::kCheck && !rt::all_finite(a))
      return Result::failure("rollout " + std::to_string(i) + ": non-finite action");
  }
  if (!rt::all_finite(d.weights)) return Result::failure("non-finite weight (NaN/Inf reward?)");
  if ((d.weights.array() < 0.0).any()) return Result::failure("negative weight");
  if (!(d.weights.sum() > 0.0)) return Result::failure("all weights are zero");
  return Result::success();
}

Result update_mean(const WeightedActions& d, const Eigen::MatrixXd& previous_mean,
                   double ridge_relative, Eigen::MatrixXd& mean, DataCheck check) {
  if (check == DataCheck::kValidate)
    if (Result r = validate(d); !r) return r;
  const Eigen::Index p = d.features.rows();
  const Eigen::Index joints = d.action(0).rows();
  if (previous_mean.rows() != joints || previous_mean.cols() != p)
    return Result::failure("mean step: previous mean has the wrong size");
  const Eigen::VectorXd s = squared_norms(d.features);
  // B = Φ diag(Σ_h q_ht / s_t) Φᵀ; A = Σ_h a_h diag(q_h / s) Φᵀ.
  const Eigen::VectorXd b_weight = step_weight_over_s(d, s);
  Eigen::MatrixXd b = d.features * b_weight.asDiagonal() * d.features.transpose();
  // Φ is shared by all rollouts, so A = [Σ_h a_h diag(q_h / s)] Φᵀ: one product instead of H.
  Eigen::MatrixXd weighted_actions = Eigen::MatrixXd::Zero(joints, d.features.cols());
  const Eigen::RowVectorXd inv_s = s.cwiseInverse().transpose();
  // Each rollout's q_h / s once, contiguous (a row of q is strided: H × T column-major).
  Eigen::RowVectorXd scale(d.features.cols());
  for (std::size_t h = 0; h < d.rollouts(); ++h) {
    scale = d.weights.row(static_cast<Eigen::Index>(h)).cwiseProduct(inv_s);
    // Column by column (an axpy Eigen vectorises; the rowwise-broadcast form compiled to a scalar
    // loop): the same multiply and add per entry, so the same result.
    const Eigen::MatrixXd& a_h = d.action(h);
    for (Eigen::Index t = 0; t < a_h.cols(); ++t) weighted_actions.col(t) += scale(t) * a_h.col(t);
  }
  Eigen::MatrixXd a = weighted_actions * d.features.transpose();
  b = 0.5 * (b + b.transpose());
  const double lambda_relative = ridge_relative * b.trace() / static_cast<double>(p);
  double lambda = lambda_relative;
  if (!conditioned_beyond(b, 1e-10)) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b, Eigen::EigenvaluesOnly);
    if (eig.info() != Eigen::Success) return Result::failure("mean step: eigen solver failed");
    const double ev_min = eig.eigenvalues().minCoeff(), ev_max = eig.eigenvalues().maxCoeff();
    if (!(ev_max > 0.0)) return Result::failure("mean step: singular system (sum of q phi phi^T = 0)");
    lambda = std::max(lambda_relative, ev_max * 1e-10 - ev_min);
  }
  Eigen::MatrixXd rhs = a;
  if (lambda > 0.0) {
    b.diagonal().array() += lambda;
    rhs += lambda * previous_mean;
  }
  Eigen::LLT<Eigen::MatrixXd> llt(b);
  if (llt.info() != Eigen::Success) return Result::failure("mean step: singular system");
  Eigen::MatrixXd m = llt.solve(rhs.transpose()).transpose();  // B symmetric: M = rhs B⁻¹
  if (!rt::all_finite(m)) return Result::failure("mean step: non-finite result");
  mean = std::move(m);
  return Result::success();
}

PosteriorMoments posterior_moments(const LatentPolicy& policy, NoiseModel noise,
                                   const Eigen::VectorXd& phi, const Eigen::VectorXd& action) {
  Gain g;
  PosteriorMoments out;
  if (!posterior_gain(policy, noise, g)) return out;
  const double s = phi.squaredNorm();
  out.mean = g.gain * (action - policy.mean * phi);
  out.second_moment = s * g.cov_unit + out.mean * out.mean.transpose();
  return out;
}

namespace {

Result projection_and_variance(const WeightedActions& d, NoiseModel noise, const LatentPolicy& current,
                               const ArdPrior* prior, LatentPolicy& next, DataCheck check) {
  if (check == DataCheck::kValidate)
    if (Result r = validate(d); !r) return r;
  if (Result r = validate(current); !r) return r;
  const Eigen::Index joints = current.mean.rows();
  const Eigen::Index n = current.projection.cols();
  if (d.action(0).rows() != joints || d.features.rows() != current.mean.cols())
    return Result::failure("projection step: data and policy sizes differ");
  if (prior != nullptr) {
    if (prior->precision.size() != n) return Result::failure("ARD: one precision per column of W needed");
    if ((prior->precision.array().isNaN()).any() || (prior->precision.array() <= 0.0).any())
      return Result::failure("ARD: precisions must be > 0");
    if (!(prior->data_count > 0.0) || !std::isfinite(prior->data_count))
      return Result::failure("ARD: data count must be > 0");
  }
  Gain g;
  if (n > 0 && !posterior_gain(current, noise, g))
    return Result::failure("E-step: singular posterior system");
  const Eigen::VectorXd s = squared_norms(d.features);

  // Sufficient statistics over (h, t) with w = q / s and the residual r = a − Mφ:
  //   S_rz = Σ w r E[y]ᵀ, S_zz = Σ w E[y]E[y]ᵀ, S_rr = Σ w r∘r, Σ w s Cov_unit = (Σ q) Cov_unit.
  // With E[y] = G r all three come from the weighted scatter of the residuals, S = Σ w r rᵀ
  // (D × D): S_rr = diag S, S_rz = S Gᵀ, S_zz = G S Gᵀ. S is one symmetric rank-k update over
  // every step of every rollout (the residuals side by side, scaled by √w; w ≥ 0 is validated),
  // through the BLAS where the build has it (blas_products.hpp), instead of 3 H small products.
  // A rollout whose weights are all 0 adds nothing and is left out.
  const double sum_q = d.weights.sum();
  const Eigen::Index steps = d.features.cols();
  const Eigen::MatrixXd mean_phi = current.mean * d.features;  // D × T
  std::vector<Eigen::Index> weighted;  // the rollouts with a weight above 0
  for (Eigen::Index h = 0; h < d.weights.rows(); ++h)
    if ((d.weights.row(h).array() > 0.0).any()) weighted.push_back(h);
  const auto used = static_cast<Eigen::Index>(weighted.size());
  // Kept per thread between calls (grown, never shrunk): 240 kB at Fig. 3's size is above malloc's
  // mmap threshold, and fresh pages every update (faults, the unmap) cost more than the products.
  thread_local Eigen::MatrixXd scaled_store;
  if (scaled_store.size() < joints * used * steps) scaled_store.resize(joints * used * steps, 1);
  Eigen::Map<Eigen::MatrixXd> scaled(scaled_store.data(), joints, used * steps);
  for (Eigen::Index c = 0; c < used; ++c) {
    const Eigen::Index h = weighted[static_cast<std::size_t>(c)];
    const Eigen::ArrayXd sqrt_w = (d.weights.row(h).transpose().array() / s.array()).sqrt();
    // Column by column (Eigen vectorises it; the rowwise-broadcast form compiled to a scalar loop):
    // the same subtraction and product per entry.
    const Eigen::MatrixXd& a_h = d.action(static_cast<std::size_t>(h));
    for (Eigen::Index t = 0; t < steps; ++t)
      scaled.col(c * steps + t) = (a_h.col(t) - mean_phi.col(t)) * sqrt_w(t);
  }
  Eigen::MatrixXd scatter;
  detail::syrk_lower(1.0, scaled, 0.0, scatter);
  scatter.triangularView<Eigen::StrictlyUpper>() = scatter.transpose();
  const Eigen::VectorXd s_rr = scatter.diagonal();
  Eigen::MatrixXd s_rz = Eigen::MatrixXd::Zero(joints, n), s_zz = Eigen::MatrixXd::Zero(n, n);
  if (n > 0) {
    s_rz.noalias() = scatter * g.gain.transpose();  // D × N
    s_zz.noalias() = g.gain * s_rz;                 // N × N
  }
  next.mean = current.mean;
  Eigen::MatrixXd k;  // Σ w E[y yᵀ] (eq. 17 summed)
  if (n > 0) {
    k = s_zz + sum_q * g.cov_unit;
    k = 0.5 * (k + k.transpose());
    if (prior == nullptr) {
      Eigen::LLT<Eigen::MatrixXd> llt(k);
      if (llt.info() != Eigen::Success) return Result::failure("W step: singular system");
      next.projection = llt.solve(s_rz.transpose()).transpose();  // eq. 21
    } else {
      // MAP W step (ard.hpp): row j = S_rz,j (K + ρ Ψ_jj A)⁻¹ over the active columns; a pruned
      // column (α = ∞) is 0. Ψ is the current one: a conditional maximisation (ECM), so the
      // penalised bound still never decreases.
      std::vector<Eigen::Index> active;
      for (Eigen::Index c = 0; c < n; ++c)
        if (std::isfinite(prior->precision(c))) active.push_back(c);
      const Eigen::Index m = static_cast<Eigen::Index>(active.size());
      Eigen::MatrixXd k_act(m, m), s_act(joints, m);
      Eigen::VectorXd alpha_act(m);
      for (Eigen::Index a = 0; a < m; ++a) {
        alpha_act(a) = prior->precision(active[static_cast<std::size_t>(a)]);
        s_act.col(a) = s_rz.col(active[static_cast<std::size_t>(a)]);
        for (Eigen::Index b = 0; b < m; ++b)
          k_act(a, b) = k(active[static_cast<std::size_t>(a)], active[static_cast<std::size_t>(b)]);
      }
      const double rho = sum_q / prior->data_count;
      const double sigma2 = current.variance.mean();
      next.projection = Eigen::MatrixXd::Zero(joints, n);
      Eigen::MatrixXd normal;
      for (Eigen::Index j = 0; j < joints && m > 0; ++j) {
        const double psi_j = noise == NoiseModel::kIsotropic ? sigma2 : current.variance(j);
        normal = k_act;
        normal.diagonal() += rho * psi_j * alpha_act;
        Eigen::LLT<Eigen::MatrixXd> llt(normal);
        if (llt.info() != Eigen::Success) return Result::failure("W step: singular system");
        const Eigen::VectorXd row = llt.solve(s_act.row(j).transpose());
        for (Eigen::Index a = 0; a < m; ++a) next.projection(j, active[static_cast<std::size_t>(a)]) = row(a);
      }
    }
    if (!rt::all_finite(next.projection)) return Result::failure("W step: non-finite result");
  } else {
    next.projection.resize(joints, 0);
  }
  // Eq. 23 per joint: Σ w (r_j² − 2 r_j W_j E[y] + W_j E[yyᵀ] W_jᵀ) / Σ q.
  Eigen::VectorXd psi = s_rr;
  if (n > 0) {
    const Eigen::MatrixXd& wn = next.projection;
    psi -= 2.0 * wn.cwiseProduct(s_rz).rowwise().sum();
    psi += (wn * k).cwiseProduct(wn).rowwise().sum();
  }
  psi /= sum_q;
  if (noise == NoiseModel::kIsotropic) psi.setConstant(psi.mean());
  if (!rt::all_finite(psi)) return Result::failure("variance step: non-finite result");
  // Round-off can leave a tiny negative value when the residuals vanish; the floor handles > 0.
  psi = psi.cwiseMax(0.0);
  next.variance = std::move(psi);
  return Result::success();
}

}  // namespace

Result update_projection_and_variance(const WeightedActions& d, NoiseModel noise,
                                      const LatentPolicy& current, LatentPolicy& next, DataCheck check) {
  return projection_and_variance(d, noise, current, nullptr, next, check);
}

Result update_projection_and_variance(const WeightedActions& d, NoiseModel noise,
                                      const LatentPolicy& current, const ArdPrior& prior,
                                      LatentPolicy& next, DataCheck check) {
  return projection_and_variance(d, noise, current, &prior, next, check);
}

double weighted_log_likelihood(const WeightedActions& d, const LatentPolicy& p) {
  const Eigen::Index joints = p.mean.rows();
  Eigen::MatrixXd cov = p.projection * p.projection.transpose();
  cov.diagonal() += p.variance;
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd l = llt.matrixL();
  const double log_det_unit = 2.0 * l.diagonal().array().log().sum();
  const double log_2pi = std::log(2.0 * 3.14159265358979323846);
  const Eigen::VectorXd s = squared_norms(d.features);
  const Eigen::MatrixXd mean_phi = p.mean * d.features;
  double total = 0.0;
  for (std::size_t h = 0; h < d.rollouts(); ++h) {
    const Eigen::MatrixXd r = d.action(h) - mean_phi;
    const Eigen::MatrixXd white = llt.matrixL().solve(r);  // L⁻¹ r
    for (Eigen::Index t = 0; t < r.cols(); ++t) {
      const double q = d.weights(static_cast<Eigen::Index>(h), t);
      const double st = s(t);
      const double maha = white.col(t).squaredNorm() / st;
      const double log_det = log_det_unit + static_cast<double>(joints) * std::log(st);
      total += q * -0.5 * (static_cast<double>(joints) * log_2pi + log_det + maha);
    }
  }
  return total;
}

void apply_variance_limits(Eigen::VectorXd& variance, double floor, double ceiling) {
  variance = variance.cwiseMax(floor).cwiseMin(ceiling);
}

}  // namespace lsps::learner
