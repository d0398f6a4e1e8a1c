// Adaptive PoWER as Kober & Peters define it (a variance per parameter): both M-steps against a
// brute-force reference built from the formulas with explicit loops, the reduction to eq. 19 when
// all variances are equal, per-parameter sampling, importance sampling of the best k, and
// all-or-nothing updates.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "lsps/learner/em_steps.hpp"
#include "lsps/learner/power.hpp"
#include "lsps/learner/rt_bridge.hpp"
#include "lsps/rt/features.hpp"
#include "reference.hpp"

namespace lsps::learner {
namespace {

using test::random_matrix;

Eigen::MatrixXd features(int p, int t) {
  rt::FeatureSettings fs;
  fs.features = p;
  fs.steps = t;
  rt::FeatureTable<Cap> table;
  EXPECT_TRUE(rt::ok(table.init(fs)));
  return feature_matrix(table);
}

// Σ_h Σ_t Σ_j q_ht (θ_hj·φ_t − m_j·φ_t)² / (φ_tᵀ diag(v_j) φ_t): the negative weighted
// log-likelihood (up to constants) that Kober & Peters' mean step minimises.
double objective(const Eigen::MatrixXd& phi, const std::vector<Eigen::MatrixXd>& th, const Eigen::MatrixXd& q,
                 const Eigen::MatrixXd& m, const Eigen::MatrixXd& v) {
  double sum = 0.0;
  for (std::size_t h = 0; h < th.size(); ++h)
    for (Eigen::Index t = 0; t < phi.cols(); ++t)
      for (Eigen::Index j = 0; j < m.rows(); ++j) {
        double s = 0.0, r = 0.0;
        for (Eigen::Index k = 0; k < m.cols(); ++k) {
          s += v(j, k) * phi(k, t) * phi(k, t);
          r += (th[h](j, k) - m(j, k)) * phi(k, t);
        }
        sum += q(static_cast<Eigen::Index>(h), t) * r * r / s;
      }
  return sum;
}

// The normal equations of `objective` in vec(M) (index j·P + k), assembled entry by entry, solved
// by a full-pivot LU: no per-joint split, no ε form, nothing shared with power.cpp.
Eigen::MatrixXd brute_force_mean(const Eigen::MatrixXd& phi, const std::vector<Eigen::MatrixXd>& th,
                                 const Eigen::MatrixXd& q, const Eigen::MatrixXd& v) {
  const Eigen::Index d = v.rows(), p = v.cols();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(d * p, d * p);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(d * p);
  for (std::size_t h = 0; h < th.size(); ++h)
    for (Eigen::Index t = 0; t < phi.cols(); ++t)
      for (Eigen::Index j = 0; j < d; ++j) {
        double s = 0.0, act = 0.0;
        for (Eigen::Index k = 0; k < p; ++k) {
          s += v(j, k) * phi(k, t) * phi(k, t);
          act += th[h](j, k) * phi(k, t);
        }
        const double w = q(static_cast<Eigen::Index>(h), t) / s;
        for (Eigen::Index k = 0; k < p; ++k) {
          b(j * p + k) += w * act * phi(k, t);
          for (Eigen::Index l = 0; l < p; ++l) a(j * p + k, j * p + l) += w * phi(k, t) * phi(l, t);
        }
      }
  const Eigen::VectorXd x = a.fullPivLu().solve(b);
  Eigen::MatrixXd m(d, p);
  for (Eigen::Index j = 0; j < d; ++j)
    for (Eigen::Index k = 0; k < p; ++k) m(j, k) = x(j * p + k);
  return m;
}

struct TinyCase {
  Eigen::MatrixXd phi, q, mean, variance;
  std::vector<Eigen::MatrixXd> thetas;
};
TinyCase tiny_case(std::uint64_t seed, bool equal_variances = false) {
  rt::Rng rng(seed);
  TinyCase c;
  const int d = 2, p = 3, t = 6, h = 4;
  c.phi = features(p, t);
  c.mean = random_matrix(rng, d, p, 0.5);
  c.variance = equal_variances ? Eigen::MatrixXd::Constant(d, p, 0.04)
                               : Eigen::MatrixXd(0.01 + 0.5 * random_matrix(rng, d, p).array().abs());
  for (int i = 0; i < h; ++i) {
    const Eigen::MatrixXd e = random_matrix(rng, d, p).cwiseProduct(c.variance.cwiseSqrt());
    c.thetas.push_back(c.mean + e);
  }
  c.q = (random_matrix(rng, h, t).array().abs() + 0.05).matrix();
  return c;
}

TEST(PowerPerParameter, MeanStepIsTheBruteForceWeightedMaximumLikelihood) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const TinyCase c = tiny_case(seed);
    Eigen::MatrixXd m;
    ASSERT_TRUE(power_parameter_mean_step(c.phi, c.thetas, c.q, c.mean, c.variance, m).ok);
    const Eigen::MatrixXd ref = brute_force_mean(c.phi, c.thetas, c.q, c.variance);
    EXPECT_LT((m - ref).cwiseAbs().maxCoeff(), 1e-12) << "seed " << seed;
    // And it is a minimum: every nearby M is worse.
    rt::Rng rng(100 + seed);
    const double f0 = objective(c.phi, c.thetas, c.q, m, c.variance);
    for (int i = 0; i < 20; ++i)
      EXPECT_GT(objective(c.phi, c.thetas, c.q, m + random_matrix(rng, 2, 3, 1e-3), c.variance), f0);
  }
}

TEST(PowerPerParameter, MeanStepIsEquation19WhenAllVariancesAreEqual) {
  const TinyCase c = tiny_case(4, true);
  Eigen::MatrixXd m;
  ASSERT_TRUE(power_parameter_mean_step(c.phi, c.thetas, c.q, c.mean, c.variance, m).ok);
  WeightedActions data;
  data.features = c.phi;
  data.weights = c.q;
  for (const Eigen::MatrixXd& th : c.thetas) data.actions.push_back(th * c.phi);
  Eigen::MatrixXd m19;
  ASSERT_TRUE(update_mean(data, c.mean, 0.0, m19).ok);
  EXPECT_LT((m - m19).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PowerPerParameter, VarianceStepIsTheRewardToGoWeightedMeanOfSquaredExploration) {
  const TinyCase c = tiny_case(5);
  Eigen::MatrixXd v;
  ASSERT_TRUE(power_parameter_variance_step(c.thetas, c.q, c.mean, v).ok);
  // σ²_jk = Σ_h Σ_t ε²_hjk q_ht / Σ_h Σ_t q_ht, literally.
  for (Eigen::Index j = 0; j < 2; ++j)
    for (Eigen::Index k = 0; k < 3; ++k) {
      double num = 0.0, den = 0.0;
      for (std::size_t h = 0; h < c.thetas.size(); ++h)
        for (Eigen::Index t = 0; t < c.q.cols(); ++t) {
          const double eps = c.thetas[h](j, k) - c.mean(j, k);
          num += eps * eps * c.q(static_cast<Eigen::Index>(h), t);
          den += c.q(static_cast<Eigen::Index>(h), t);
        }
      EXPECT_NEAR(v(j, k), num / den, 1e-14 * num / den) << j << "," << k;
    }
}

TEST(PowerPerParameter, ExplorationIsDrawnPerParameter) {
  const Eigen::MatrixXd phi = features(3, 5);
  Eigen::MatrixXd var(2, 3);
  var << 0.01, 0.04, 0.09, 0.16, 0.25, 0.36;
  PowerParameterVarianceOptions o;
  PowerParameterVariance pw(phi, Eigen::MatrixXd::Ones(2, 3), var, o);
  rt::Rng rng(6);
  EpisodeParams ep;
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(2, 3), sq = Eigen::MatrixXd::Zero(2, 3);
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(pw.propose(rng, ep).ok);
    const Eigen::MatrixXd th = ep.theta, e = ep.noise_e;
    EXPECT_EQ(th, (Eigen::MatrixXd::Ones(2, 3) + e).eval());
    sum += e;
    sq += e.cwiseAbs2();
  }
  // Sample variance of E_jk within 4 standard errors (√(2/n) relative) of σ²_jk.
  const Eigen::MatrixXd emp = sq / n - (sum / n).cwiseAbs2();
  for (Eigen::Index j = 0; j < 2; ++j)
    for (Eigen::Index k = 0; k < 3; ++k) EXPECT_NEAR(emp(j, k), var(j, k), 4.0 * std::sqrt(2.0 / n) * var(j, k));
  EXPECT_EQ(ep.latent_z.cols(), 0);
}

// The learner: importance sampling selects the best k of memory ∪ batch by return, then both steps
// run from ε = Θ − M_old with the transformed weights of exactly those rollouts.
TEST(PowerPerParameter, UpdateUsesTheBestKAndBothSteps) {
  const Eigen::MatrixXd phi = features(4, 10);
  rt::Rng rng(7);
  const Eigen::MatrixXd target = random_matrix(rng, 3, 4, 0.5);
  const auto run = [&](const EpisodeParams& ep) {
    Rollout r;
    r.theta = ep.theta;
    r.noise_e = ep.noise_e;
    r.episode_id = ep.episode_id;
    r.rewards = (-((r.theta - target) * phi).colwise().squaredNorm().array()).exp().matrix().transpose();
    return r;
  };
  PowerParameterVarianceOptions o;
  o.weighting.transform = RewardTransform::kExponential;
  o.weighting.beta = 5.0;
  o.weighting.importance_best_k = 4;
  o.variance_floor = 1e-6;
  PowerParameterVariance pw(phi, Eigen::MatrixXd::Zero(3, 4), Eigen::MatrixXd::Constant(3, 4, 0.05), o);
  std::vector<Rollout> seen;
  for (int update = 0; update < 3; ++update) {
    RolloutBatch b;
    EpisodeParams ep;
    for (int i = 0; i < 6; ++i) {
      ASSERT_TRUE(pw.propose(rng, ep).ok);
      b.push_back(run(ep));
    }
    // Reference selection: memory (the best 4 so far, older first on ties) then the batch.
    std::vector<Rollout> pool = seen;
    pool.insert(pool.end(), b.begin(), b.end());
    std::stable_sort(pool.begin(), pool.end(),
                     [](const Rollout& x, const Rollout& y) { return x.total_return() > y.total_return(); });
    pool.resize(4);
    std::vector<const Rollout*> ptr;
    std::vector<Eigen::MatrixXd> th;
    for (const Rollout& r : pool) {
      ptr.push_back(&r);
      th.push_back(r.theta);
    }
    Eigen::MatrixXd q, m_ref, v_ref;
    ASSERT_TRUE(compute_weights(ptr, o.weighting, q).ok);
    const Eigen::MatrixXd m_old = pw.mean_theta(), v_old = pw.parameter_variance();
    ASSERT_TRUE(power_parameter_mean_step(phi, th, q, m_old, v_old, m_ref).ok);
    ASSERT_TRUE(power_parameter_variance_step(th, q, m_old, v_ref).ok);
    ASSERT_TRUE(pw.update(b).ok);
    EXPECT_LT((pw.mean_theta() - m_ref).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((pw.parameter_variance() - v_ref.cwiseMax(1e-6)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(pw.version(), static_cast<std::uint64_t>(update + 1));
    seen = pool;
  }
}

TEST(PowerPerParameter, BadInputLeavesEverythingUntouched) {
  const Eigen::MatrixXd phi = features(3, 6);
  PowerParameterVarianceOptions o;
  o.weighting.importance_best_k = 2;
  PowerParameterVariance pw(phi, Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Constant(2, 3, 0.1), o);
  rt::Rng rng(8);
  RolloutBatch b;
  EpisodeParams ep;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(pw.propose(rng, ep).ok);
    Rollout r;
    r.theta = ep.theta;
    r.rewards = Eigen::VectorXd::Constant(6, 0.5 + i);
    b.push_back(r);
  }
  RolloutBatch bad = b;
  bad[1].theta(0, 0) = std::nan("");
  EXPECT_FALSE(pw.update(bad).ok);
  bad = b;
  bad[2].rewards.resize(5);
  EXPECT_FALSE(pw.update(bad).ok);
  EXPECT_EQ(pw.version(), 0u);
  EXPECT_EQ(pw.mean_theta(), Eigen::MatrixXd::Zero(2, 3));
  EXPECT_EQ(pw.parameter_variance(), Eigen::MatrixXd::Constant(2, 3, 0.1));
  // An aborted rollout is dropped and counted; the rest still updates.
  b[0].aborted = true;
  const Result r = pw.update(b);
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.rejected_rollouts, 1);
  EXPECT_THROW(PowerParameterVariance(phi, Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 3), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace lsps::learner
