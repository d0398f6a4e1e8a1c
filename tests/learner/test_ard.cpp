// The ARD (Bayesian PCA) M-step of PePPcEr against independent references written here:
// - a brute-force coordinate maximisation (golden section per parameter) of the penalised EM bound
//   with posterior moments from dense Gaussian conditioning (one W step, then the variance step);
// - the same brute force on the penalised weighted MARGINAL log-likelihood (dense covariances, no
//   E-step at all): the EM fixed point at fixed α must be its maximiser;
// - Bishop's Bayesian PCA iteration (Bishop 1999) written from the paper on unweighted data, and
//   its known result: data from a 2-dim subspace in 6 dims, started at n = 5, keeps 2 directions;
// - the penalised objective with α re-estimated never decreases over updates.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>

#include "lsps/learner/ard.hpp"
#include "lsps/learner/em_steps.hpp"
#include "lsps/learner/peppcer.hpp"
#include "reference.hpp"

namespace lsps::learner {
namespace {

using test::random_matrix;
constexpr double kPi = 3.14159265358979323846;

WeightedActions random_data(rt::Rng& rng, int d, int p, int t, int h) {
  WeightedActions data;
  data.features = random_matrix(rng, p, t).cwiseAbs();
  for (int i = 0; i < h; ++i) data.actions.push_back(random_matrix(rng, d, t, 1.5));
  data.weights.resize(h, t);
  for (int i = 0; i < h; ++i)
    for (int k = 0; k < t; ++k) data.weights(i, k) = 0.1 + rng.uniform01();
  return data;
}

// N = Kish's effective size of the weights × min(P, T)/T, computed here from its definition.
double data_count_reference(const WeightedActions& d) {
  double sum = 0.0, sq = 0.0;
  for (Eigen::Index i = 0; i < d.weights.rows(); ++i)
    for (Eigen::Index k = 0; k < d.weights.cols(); ++k) {
      sum += d.weights(i, k);
      sq += d.weights(i, k) * d.weights(i, k);
    }
  const double p = static_cast<double>(d.features.rows()), t = static_cast<double>(d.features.cols());
  return sum * sum / sq * std::min(p, t) / t;
}

// Maximises f over x by cyclic coordinate golden-section searches in [x_i − step, x_i + step],
// shrinking the step when a sweep stops improving. Slow and simple: it shares nothing with the EM.
Eigen::VectorXd coordinate_maximise(const std::function<double(const Eigen::VectorXd&)>& f, Eigen::VectorXd x,
                                    double step, int sweeps) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double best = f(x);
  for (int s = 0; s < sweeps && step > 1e-13; ++s) {
    const double before = best;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      double lo = x(i) - step, hi = x(i) + step;
      Eigen::VectorXd y = x;
      auto at = [&](double v) {
        y(i) = v;
        return f(y);
      };
      double c = hi - g * (hi - lo), e = lo + g * (hi - lo);
      double fc = at(c), fe = at(e);
      for (int it = 0; it < 80; ++it) {
        if (fc > fe) {
          hi = e;
          e = c;
          fe = fc;
          c = hi - g * (hi - lo);
          fc = at(c);
        } else {
          lo = c;
          c = e;
          fc = fe;
          e = lo + g * (hi - lo);
          fe = at(e);
        }
      }
      const double v = 0.5 * (lo + hi), fv = at(v);
      if (fv > best) {
        best = fv;
        x(i) = v;
      }
    }
    if (best - before < 1e-14 * (1.0 + std::abs(best))) step *= 0.5;
  }
  return x;
}

// Posterior of y = Zᵀφ given a by conditioning the joint Gaussian of (y, a) (dense inverse).
void conditioned_moments(const LatentPolicy& pol, const Eigen::VectorXd& phi, const Eigen::VectorXd& a,
                         Eigen::VectorXd& mean, Eigen::MatrixXd& second) {
  const double s = phi.squaredNorm();
  Eigen::MatrixXd cov_a = pol.projection * pol.projection.transpose();
  cov_a.diagonal() += pol.variance;
  cov_a *= s;
  const Eigen::MatrixXd cov_ya = s * pol.projection.transpose();
  const Eigen::MatrixXd inv = cov_a.inverse();
  mean = cov_ya * inv * (a - pol.mean * phi);
  const Eigen::MatrixXd cov = s * Eigen::MatrixXd::Identity(pol.latent(), pol.latent()) - cov_ya * inv * cov_ya.transpose();
  second = cov + mean * mean.transpose();
}

// (N/Σq) Σ q log N(a; Mφ, s(WWᵀ + Ψ)) − ½ Σ_k α_k ‖w_k‖²: the penalised weighted marginal
// log-likelihood at fixed α (dense covariance per step).
double penalised_marginal(const WeightedActions& d, const LatentPolicy& p, const Eigen::VectorXd& alpha) {
  Eigen::MatrixXd unit = p.projection * p.projection.transpose();
  unit.diagonal() += p.variance;
  // log N(a; Mφ, s Σ) = −½ (D log 2π + D log s + log|Σ| + rᵀΣ⁻¹r / s), Σ factored once (dense LU).
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(unit);
  const Eigen::MatrixXd inv = lu.inverse();
  const double log_det = std::log(lu.determinant());
  const double dims = static_cast<double>(p.joints());
  const double scale = data_count_reference(d) / d.weights.sum();
  double total = 0.0;
  for (std::size_t h = 0; h < d.actions.size(); ++h)
    for (Eigen::Index t = 0; t < d.features.cols(); ++t) {
      const Eigen::VectorXd phi = d.features.col(t);
      const double s = phi.squaredNorm();
      const Eigen::VectorXd r = d.actions[h].col(t) - p.mean * phi;
      const double log_p = -0.5 * (dims * std::log(2.0 * kPi * s) + log_det + r.dot(inv * r) / s);
      total += scale * d.weights(static_cast<Eigen::Index>(h), t) * log_p;
    }
  for (Eigen::Index k = 0; k < alpha.size(); ++k) total -= 0.5 * alpha(k) * p.projection.col(k).squaredNorm();
  return total;
}

// The same objective for a fixed mean M, from the data's sufficient statistics: with
// S = Σ w r rᵀ / s (r = a − Mφ) the sum over the (h, t) terms is
// −½ (D Σ w log 2πs + Σw · log|Σ| + tr(Σ⁻¹ S)). Independent of the EM code as the direct form is;
// hundreds of times faster, which the brute-force search needs (it evaluates ~10⁵ points), and
// checked against the direct form where it is used.
struct MarginalTerms {
  Eigen::MatrixXd scatter;
  double weight_sum = 0.0, log_term = 0.0, scale = 0.0;
  Eigen::MatrixXd mean;
};

MarginalTerms marginal_terms(const WeightedActions& d, const Eigen::MatrixXd& mean) {
  MarginalTerms m;
  const Eigen::Index dims = mean.rows();
  m.mean = mean;
  m.scatter = Eigen::MatrixXd::Zero(dims, dims);
  m.scale = data_count_reference(d) / d.weights.sum();
  for (std::size_t h = 0; h < d.actions.size(); ++h)
    for (Eigen::Index t = 0; t < d.features.cols(); ++t) {
      const Eigen::VectorXd phi = d.features.col(t);
      const double s = phi.squaredNorm(), w = d.weights(static_cast<Eigen::Index>(h), t);
      const Eigen::VectorXd r = d.actions[h].col(t) - mean * phi;
      m.scatter += (w / s) * r * r.transpose();
      m.weight_sum += w;
      m.log_term += w * static_cast<double>(dims) * std::log(2.0 * kPi * s);
    }
  return m;
}

double penalised_marginal(const MarginalTerms& m, const LatentPolicy& p, const Eigen::VectorXd& alpha) {
  Eigen::MatrixXd unit = p.projection * p.projection.transpose();
  unit.diagonal() += p.variance;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(unit);
  double total = -0.5 * m.scale * (m.log_term + m.weight_sum * std::log(lu.determinant()) +
                                   (lu.inverse() * m.scatter).trace());
  for (Eigen::Index k = 0; k < alpha.size(); ++k) total -= 0.5 * alpha(k) * p.projection.col(k).squaredNorm();
  return total;
}

// Parameter vector of the brute force: vec(W), then log Ψ_jj (or log σ² once, isotropic).
Eigen::VectorXd pack(const LatentPolicy& p, NoiseModel noise) {
  const Eigen::Index wn = p.projection.size();
  const Eigen::Index vn = noise == NoiseModel::kIsotropic ? 1 : p.variance.size();
  Eigen::VectorXd x(wn + vn);
  x.head(wn) = Eigen::Map<const Eigen::VectorXd>(p.projection.data(), wn);
  if (noise == NoiseModel::kIsotropic) x(wn) = std::log(p.variance(0));
  else x.tail(vn) = p.variance.array().log().matrix();
  return x;
}
LatentPolicy unpack(const LatentPolicy& shape, NoiseModel noise, const Eigen::VectorXd& x) {
  LatentPolicy p = shape;
  const Eigen::Index wn = p.projection.size();
  p.projection = Eigen::Map<const Eigen::MatrixXd>(x.data(), p.projection.rows(), p.projection.cols());
  if (noise == NoiseModel::kIsotropic) p.variance.setConstant(std::exp(x(wn)));
  else p.variance = x.tail(p.variance.size()).array().exp().matrix();
  return p;
}

TEST(Ard, DataCountIsKishTimesIndependentDrawsPerStep) {
  rt::Rng rng(1);
  const WeightedActions d = random_data(rng, 3, 2, 5, 4);
  EXPECT_NEAR(ard_data_count(d), data_count_reference(d), 1e-12);
  WeightedActions equal = d;
  equal.weights.setConstant(0.37);
  EXPECT_NEAR(ard_data_count(equal), 4.0 * 2.0, 1e-12);  // H · min(P, T)
}

TEST(Ard, WStepThenVarianceStepMaximiseThePenalisedBound) {
  rt::Rng rng(2);
  const int d = 3, n = 2, p = 2, t = 5, h = 4;
  for (NoiseModel noise : {NoiseModel::kIsotropic, NoiseModel::kDiagonal}) {
    const WeightedActions data = random_data(rng, d, p, t, h);
    LatentPolicy cur;
    cur.mean = random_matrix(rng, d, p, 0.5);
    cur.projection = random_matrix(rng, d, n, 0.8);
    cur.variance = (random_matrix(rng, d, 1).array().abs() + 0.3).matrix();
    if (noise == NoiseModel::kIsotropic) cur.variance.setConstant(0.6);
    const Eigen::VectorXd alpha = (Eigen::VectorXd(n) << 0.7, 4.0).finished();
    const double count = data_count_reference(data);
    // Moments of q(y | a) at `cur`, by conditioning.
    std::vector<Eigen::VectorXd> ey;
    std::vector<Eigen::MatrixXd> eyy;
    for (int i = 0; i < h; ++i)
      for (int k = 0; k < t; ++k) {
        Eigen::VectorXd m;
        Eigen::MatrixXd s2;
        conditioned_moments(cur, data.features.col(k), data.actions[static_cast<std::size_t>(i)].col(k), m, s2);
        ey.push_back(m);
        eyy.push_back(s2);
      }
    // (N/Σq) Σ q E_q[log N(a; W y + Mφ, sΨ)] − ½ Σ α_k ‖w_k‖², evaluated entry by entry.
    const double scale = count / data.weights.sum();
    auto bound = [&](const LatentPolicy& th) {
      double total = 0.0;
      for (int i = 0; i < h; ++i)
        for (int k = 0; k < t; ++k) {
          const Eigen::VectorXd phi = data.features.col(k);
          const double s = phi.squaredNorm();
          const Eigen::VectorXd r = data.actions[static_cast<std::size_t>(i)].col(k) - th.mean * phi;
          const Eigen::VectorXd& m = ey[static_cast<std::size_t>(i * t + k)];
          const Eigen::MatrixXd& s2 = eyy[static_cast<std::size_t>(i * t + k)];
          double e = 0.0;
          for (int j = 0; j < d; ++j) {
            const Eigen::RowVectorXd wj = th.projection.row(j);
            const double sq = r(j) * r(j) - 2.0 * r(j) * wj.dot(m) + (wj * s2 * wj.transpose())(0, 0);
            e += -0.5 * (std::log(2.0 * kPi * s * th.variance(j)) + sq / (s * th.variance(j)));
          }
          total += scale * data.weights(i, k) * e;
        }
      for (int c = 0; c < n; ++c) total -= 0.5 * alpha(c) * th.projection.col(c).squaredNorm();
      return total;
    };
    LatentPolicy got;
    const Result r = update_projection_and_variance(data, noise, cur, ArdPrior{alpha, count}, got);
    ASSERT_TRUE(r.ok) << r.error;
    // W step: maximise over W at Ψ = Ψ_old.
    const Eigen::VectorXd w0 = Eigen::Map<const Eigen::VectorXd>(cur.projection.data(), d * n);
    const Eigen::VectorXd w_bf = coordinate_maximise(
        [&](const Eigen::VectorXd& x) {
          LatentPolicy th = cur;
          th.projection = Eigen::Map<const Eigen::MatrixXd>(x.data(), d, n);
          return bound(th);
        },
        w0, 1.0, 400);
    const Eigen::MatrixXd w_ref = Eigen::Map<const Eigen::MatrixXd>(w_bf.data(), d, n);
    EXPECT_LT((got.projection - w_ref).norm(), 1e-6 * (1.0 + w_ref.norm())) << "W, noise " << static_cast<int>(noise);
    // The plain ML step differs (the prior matters in this case).
    LatentPolicy ml;
    ASSERT_TRUE(update_projection_and_variance(data, noise, cur, ml).ok);
    EXPECT_GT((ml.projection - w_ref).norm(), 1e-3);
    // Variance step at the new W: maximise over log Ψ.
    LatentPolicy at_w = cur;
    at_w.projection = got.projection;
    const Eigen::VectorXd v_bf = coordinate_maximise(
        [&](const Eigen::VectorXd& x) {
          LatentPolicy th = at_w;
          if (noise == NoiseModel::kIsotropic) th.variance.setConstant(std::exp(x(0)));
          else th.variance = x.array().exp().matrix();
          return bound(th);
        },
        noise == NoiseModel::kIsotropic ? Eigen::VectorXd::Constant(1, std::log(0.6))
                                        : Eigen::VectorXd(cur.variance.array().log().matrix()),
        1.0, 400);
    const Eigen::VectorXd var_ref = noise == NoiseModel::kIsotropic ? Eigen::VectorXd::Constant(d, std::exp(v_bf(0)))
                                                                    : Eigen::VectorXd(v_bf.array().exp().matrix());
    EXPECT_LT((got.variance - var_ref).norm(), 1e-6 * var_ref.norm()) << "variance, noise " << static_cast<int>(noise);
  }
}

TEST(Ard, FixedPointAtFixedPrecisionsMaximisesThePenalisedMarginalLikelihood) {
  rt::Rng rng(3);
  const int d = 3, n = 2, p = 2, t = 6, h = 12;
  for (NoiseModel noise : {NoiseModel::kIsotropic, NoiseModel::kDiagonal}) {
    // Actions from a factor model with clear unique variances (no Heywood case, where some Ψ_jj → 0
    // and EM creeps toward the boundary), so that the maximiser is interior.
    WeightedActions data = random_data(rng, d, p, t, h);
    const Eigen::MatrixXd w_true = random_matrix(rng, d, 1, 1.5);
    for (auto& a : data.actions) {
      a = w_true * random_matrix(rng, 1, t) + random_matrix(rng, d, t, 1.0);
      for (int j = 0; j < d; ++j) a.row(j) *= 0.8 + 0.2 * j;
      a = (a.array() * data.features.colwise().norm().replicate(d, 1).array()).matrix();  // scale s_t
    }
    LatentPolicy pol;
    pol.mean = Eigen::MatrixXd::Zero(d, p);
    ASSERT_TRUE(update_mean(data, pol.mean, 0.0, pol.mean).ok);  // exact for any W, Ψ (no prior on M)
    pol.projection = random_matrix(rng, d, n, 0.5);
    pol.variance = Eigen::VectorXd::Constant(d, 1.0);
    const Eigen::VectorXd alpha = (Eigen::VectorXd(n) << 0.5, 2.0).finished();
    const ArdPrior prior{alpha, data_count_reference(data)};
    int em_steps = 0;
    for (; em_steps < 20000; ++em_steps) {
      LatentPolicy next;
      ASSERT_TRUE(update_projection_and_variance(data, noise, pol, prior, next).ok);
      const double change = (next.projection - pol.projection).norm() + (next.variance - pol.variance).norm();
      pol = next;
      if (change < 1e-15) break;  // at the fixed point (about 1,400 steps here)
    }
    ASSERT_GT(pol.variance.minCoeff(), 0.05) << "boundary maximiser: pick other data";
    const double f_em = penalised_marginal(data, pol, alpha);
    const MarginalTerms terms = marginal_terms(data, pol.mean);  // the brute force varies W, Ψ only
    ASSERT_NEAR(penalised_marginal(terms, pol, alpha), f_em, 1e-12 * std::abs(f_em));
    auto f = [&](const Eigen::VectorXd& x) { return penalised_marginal(terms, unpack(pol, noise, x), alpha); };
    // From the EM point: no coordinate improves it.
    const Eigen::VectorXd x_em = pack(pol, noise);
    const Eigen::VectorXd x_local = coordinate_maximise(f, x_em, 0.1, 60);
    EXPECT_LT(f(x_local) - f_em, 1e-8 * std::abs(f_em)) << "noise " << static_cast<int>(noise);
    EXPECT_LT((x_local - x_em).norm(), 1e-3);
    // From an unrelated start, the brute force reaches the same maximum.
    LatentPolicy other = pol;
    other.projection = random_matrix(rng, d, n, 1.0);
    other.variance.setConstant(0.5);
    const Eigen::VectorXd x_far = coordinate_maximise(f, pack(other, noise), 1.0, 300);
    EXPECT_NEAR(f(x_far), f_em, 1e-6 * std::abs(f_em)) << "noise " << static_cast<int>(noise);
  }
}

// Bishop (1999), "Bayesian PCA", from the paper: ⟨x⟩ = M⁻¹Wᵀ(t − μ), ⟨xxᵀ⟩ = σ²M⁻¹ + ⟨x⟩⟨x⟩ᵀ with
// M = WᵀW + σ²I; W = [Σ (t − μ)⟨x⟩ᵀ][Σ ⟨xxᵀ⟩ + σ²A]⁻¹; σ² = (1/Nd) Σ {‖t − μ‖² − 2⟨x⟩ᵀWᵀ(t − μ) +
// tr(⟨xxᵀ⟩WᵀW)} with the new W; α_i = d/‖w_i‖².
struct Bpca {
  Eigen::MatrixXd w;
  double sigma2;
};
Bpca bishop_step(const Eigen::MatrixXd& x, const Eigen::VectorXd& mu, const Bpca& in) {
  const Eigen::Index d = x.rows(), q = in.w.cols(), nn = x.cols();
  Eigen::MatrixXd m = in.w.transpose() * in.w + in.sigma2 * Eigen::MatrixXd::Identity(q, q);
  const Eigen::MatrixXd minv = m.inverse();
  Eigen::MatrixXd sum_txt = Eigen::MatrixXd::Zero(d, q), sum_xxt = Eigen::MatrixXd::Zero(q, q);
  std::vector<Eigen::VectorXd> ex;
  for (Eigen::Index i = 0; i < nn; ++i) {
    const Eigen::VectorXd c = x.col(i) - mu;
    ex.push_back(minv * in.w.transpose() * c);
    sum_txt += c * ex.back().transpose();
    sum_xxt += in.sigma2 * minv + ex.back() * ex.back().transpose();
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(q, q);
  for (Eigen::Index k = 0; k < q; ++k) a(k, k) = static_cast<double>(d) / in.w.col(k).squaredNorm();
  Bpca out;
  out.w = sum_txt * (sum_xxt + in.sigma2 * a).inverse();
  double s = 0.0;
  for (Eigen::Index i = 0; i < nn; ++i) {
    const Eigen::VectorXd c = x.col(i) - mu;
    const Eigen::MatrixXd exx = in.sigma2 * minv + ex[static_cast<std::size_t>(i)] * ex[static_cast<std::size_t>(i)].transpose();
    s += c.squaredNorm() - 2.0 * ex[static_cast<std::size_t>(i)].dot(out.w.transpose() * c) +
         (exx * out.w.transpose() * out.w).trace();
  }
  out.sigma2 = s / static_cast<double>(nn * d);
  return out;
}

// Unweighted PePPcEr data with one independent sample per rollout: P = T = 1, φ = 1.
WeightedActions samples_as_rollouts(const Eigen::MatrixXd& x) {
  WeightedActions data;
  data.features = Eigen::MatrixXd::Ones(1, 1);
  for (Eigen::Index i = 0; i < x.cols(); ++i) data.actions.push_back(x.col(i));
  data.weights = Eigen::MatrixXd::Ones(x.cols(), 1);
  return data;
}

TEST(Ard, EqualsBishopsBayesianPcaAndKeepsTheTrueDimension) {
  rt::Rng rng(4);
  const int d = 6, n_true = 2, n_max = 5, samples = 400;
  const Eigen::MatrixXd basis = Eigen::HouseholderQR<Eigen::MatrixXd>(random_matrix(rng, d, n_true)).householderQ() *
                                Eigen::MatrixXd::Identity(d, n_true);
  Eigen::MatrixXd w_true = basis;
  w_true.col(0) *= 3.0;
  w_true.col(1) *= 2.0;
  const Eigen::VectorXd mu = random_matrix(rng, d, 1, 2.0);
  Eigen::MatrixXd x = (w_true * random_matrix(rng, n_true, samples)).colwise() + mu;
  x += random_matrix(rng, d, samples, 0.5);
  const WeightedActions data = samples_as_rollouts(x);
  ASSERT_NEAR(ard_data_count(data), samples, 1e-9);  // unweighted: N is the sample count

  LatentPolicy pol;
  pol.mean = Eigen::MatrixXd::Zero(d, 1);
  ASSERT_TRUE(update_mean(data, pol.mean, 0.0, pol.mean).ok);
  ASSERT_LT((pol.mean.col(0) - x.rowwise().mean()).norm(), 1e-10);
  pol.projection = random_matrix(rng, d, n_max, 1.0);
  pol.variance = Eigen::VectorXd::Constant(d, 1.0);
  Bpca ref{pol.projection, 1.0};
  // Step by step against Bishop's iteration (no pruning while the comparison runs).
  for (int it = 0; it < 50; ++it) {
    LatentPolicy next;
    ASSERT_TRUE(update_projection_and_variance(data, NoiseModel::kIsotropic, pol,
                                               ArdPrior{ard_precisions(pol.projection), ard_data_count(data)}, next).ok);
    ref = bishop_step(x, pol.mean.col(0), ref);
    ASSERT_LT((next.projection - ref.w).norm(), 1e-9 * ref.w.norm()) << "iteration " << it;
    ASSERT_NEAR(next.variance(0), ref.sigma2, 1e-10 * ref.sigma2) << "iteration " << it;
    pol = next;
  }
  // Run on with pruning (the learner's rule): the three noise directions go, the two true stay.
  const double prune = ArdOptions{}.prune_precision;
  int pruned_at = -1;
  for (int it = 0; it < 5000 && pruned_at < 0; ++it) {
    LatentPolicy next;
    ASSERT_TRUE(update_projection_and_variance(data, NoiseModel::kIsotropic, pol,
                                               ArdPrior{ard_precisions(pol.projection), ard_data_count(data)}, next).ok);
    ard_prune(next.projection, next.variance, prune);
    pol = next;
    if (effective_latent(pol.projection) == n_true) pruned_at = it;
  }
  ASSERT_GE(pruned_at, 0) << "effective n stayed " << effective_latent(pol.projection);
  for (int it = 0; it < 500; ++it) {  // and stays there, the pruned columns exactly zero
    LatentPolicy next;
    ASSERT_TRUE(update_projection_and_variance(data, NoiseModel::kIsotropic, pol,
                                               ArdPrior{ard_precisions(pol.projection), ard_data_count(data)}, next).ok);
    ard_prune(next.projection, next.variance, prune);
    pol = next;
  }
  EXPECT_EQ(effective_latent(pol.projection), n_true);
  // The kept subspace is the true one; σ² ≈ the noise 0.25.
  Eigen::MatrixXd kept(d, 0);
  for (Eigen::Index k = 0; k < n_max; ++k)
    if (!pol.projection.col(k).isZero(0.0)) {
      kept.conservativeResize(d, kept.cols() + 1);
      kept.col(kept.cols() - 1) = pol.projection.col(k);
    }
  const Eigen::MatrixXd proj_true = basis * basis.transpose();
  const Eigen::MatrixXd q_kept = Eigen::HouseholderQR<Eigen::MatrixXd>(kept).householderQ() * Eigen::MatrixXd::Identity(d, n_true);
  EXPECT_LT((q_kept * q_kept.transpose() - proj_true).norm(), 0.1);
  EXPECT_NEAR(pol.variance(0), 0.25, 0.05);
}

TEST(Ard, PenalisedObjectiveWithReestimatedPrecisionsNeverDecreases) {
  rt::Rng rng(5);
  const int d = 5, n = 4, p = 3, t = 8, h = 6;
  for (NoiseModel noise : {NoiseModel::kIsotropic, NoiseModel::kDiagonal}) {
    WeightedActions data = random_data(rng, d, p, t, h);
    const Eigen::MatrixXd mix = random_matrix(rng, d, d);
    for (auto& a : data.actions) a = mix * a;
    LatentPolicy pol;
    pol.mean = random_matrix(rng, d, p);
    pol.projection = random_matrix(rng, d, n, 0.7);
    pol.variance = Eigen::VectorXd::Constant(d, 1.0);
    // F(W, Ψ, α) at α = D/‖w‖² (its maximiser): the marginal term − ½ Σ D + (D/2) Σ log α_k, over
    // the columns in `live`. A direction the data do not support collapses (F → +∞ as w_k → 0: the
    // joint MAP in W and α rewards it) until it underflows to exactly 0; such a column's terms are
    // left out of both sides of a comparison.
    auto objective = [&](const LatentPolicy& q, const std::vector<int>& live) {
      Eigen::VectorXd alpha = Eigen::VectorXd::Zero(n);
      double log_prior = 0.0;
      for (int k : live) {
        alpha(k) = d / q.projection.col(k).squaredNorm();
        log_prior += 0.5 * d * std::log(alpha(k));
      }
      return penalised_marginal(data, q, alpha) + log_prior;
    };
    auto live_in = [&](const LatentPolicy& q) {
      std::vector<int> live;
      for (int k = 0; k < n; ++k)
        if (q.projection.col(k).squaredNorm() > 1e-200) live.push_back(k);
      return live;
    };
    int collapsed = 0;
    for (int it = 0; it < 40; ++it) {
      LatentPolicy next = pol;
      ASSERT_TRUE(update_mean(data, pol.mean, 0.0, next.mean).ok);
      LatentPolicy out;
      ASSERT_TRUE(update_projection_and_variance(data, noise, next,
                                                 ArdPrior{ard_precisions(next.projection), ard_data_count(data)}, out).ok);
      const std::vector<int> live = live_in(out);
      const double before = objective(pol, live), after_mean = objective(next, live), after = objective(out, live);
      ASSERT_TRUE(std::isfinite(before) && std::isfinite(after_mean) && std::isfinite(after)) << it;
      EXPECT_GE(after_mean, before - 1e-9 * std::abs(before)) << "mean step " << it;
      EXPECT_GE(after, after_mean - 1e-9 * std::abs(after_mean)) << "W/variance/alpha step " << it;
      collapsed = n - static_cast<int>(live.size());
      pol = out;
    }
    EXPECT_LT(collapsed, n);  // the data support at least one direction
  }
}

TEST(Ard, PrunedDirectionsStayZeroAndAnAllPrunedPolicyIsAccepted) {
  rt::Rng rng(6);
  const int d = 4, p = 3, t = 10;
  rt::Rng feat(7);
  const Eigen::MatrixXd phi = random_matrix(feat, p, t).cwiseAbs();
  PeppcerOptions o;
  o.ard.enabled = true;
  o.common.rollouts_per_update = 8;
  LatentPolicy init = random_initial_policy(Eigen::MatrixXd::Zero(d, p), 3, 0.05, 0.2, 3);
  init.projection.col(1).setZero();  // pruned before: must stay zero
  Peppcer l(phi, init, o);
  EXPECT_EQ(l.effective_latent(), 2);
  EXPECT_NE(l.name().find("ARD"), std::string::npos);
  RolloutBatch batch(8);
  for (int it = 0; it < 5; ++it) {
    for (Rollout& r : batch) {
      EpisodeParams e;
      ASSERT_TRUE(l.propose(rng, e).ok);
      r.theta = e.theta;
      r.rewards = Eigen::VectorXd::Constant(t, 0.0);
      for (int k = 0; k < t; ++k) r.rewards(k) = std::exp(-(r.theta * phi.col(k)).squaredNorm());
    }
    const Result u = l.update(batch);
    ASSERT_TRUE(u.ok) << u.error;
    EXPECT_TRUE(l.policy().projection.col(1).isZero(0.0));
  }
  LatentPolicy none = init;
  none.projection.setZero();
  EXPECT_NO_THROW(Peppcer(phi, none, o));
  o.ard.enabled = false;
  EXPECT_THROW(Peppcer(phi, none, o), std::invalid_argument);
}

}  // namespace
}  // namespace lsps::learner
