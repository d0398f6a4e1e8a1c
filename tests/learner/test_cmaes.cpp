// CMA-ES reaches f < 1e-8 on the 10-D sphere, ellipsoid (cond. 1e6) and Rosenbrock within the
// evaluation counts of the literature for default λ = 10: Hansen & Ostermeier 2001 (Evol. Comput.
// 9(2)) report ≈1.1e3–1.3e3 (sphere), ≈5e3–6e3 (ellipsoid), ≈6e3 (Rosenbrock) at n = 10; Debian's
// python3-cmaes needs 1282 / 4101 / 5163 (median of 11 seeds, bench/learner/cmaes_reference.py).
// Bounds here: median of 7 seeds ≤ 1.5 × the python3-cmaes median.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include "functions.hpp"
#include "lsps/learner/cmaes.hpp"

namespace lsps::learner {
namespace {

using Fn = std::function<double(const Eigen::VectorXd&)>;

// Evaluations until f < 1e-8 (counting every candidate), or -1 after max_evals.
long evals_to_target(const Fn& f, double x0, bool separable, std::uint64_t seed, long max_evals = 60000) {
  CmaesOptions o;
  o.sigma0 = 0.5;
  o.separable = separable;
  Cmaes es(Eigen::VectorXd::Constant(10, x0), o);
  rt::Rng rng(seed);
  long evals = 0;
  while (evals < max_evals) {
    const Eigen::MatrixXd x = es.ask(rng);
    Eigen::VectorXd fx(x.cols());
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      fx(k) = f(x.col(k));
      ++evals;
      if (fx(k) < 1e-8) return evals;
    }
    const Result r = es.tell(x, fx);
    EXPECT_TRUE(r.ok) << r.error;
    if (!r.ok) return -1;
  }
  return -1;
}

long median_evals(const Fn& f, double x0, bool separable, int seeds, int* failures) {
  std::vector<long> v;
  *failures = 0;
  for (int s = 0; s < seeds; ++s) {
    const long e = evals_to_target(f, x0, separable, 1000 + static_cast<std::uint64_t>(s));
    if (e < 0) ++*failures; else v.push_back(e);
  }
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(Cmaes, DefaultPopulationAndWeights) {
  CmaesOptions o;
  o.sigma0 = 1.0;
  Cmaes es(Eigen::VectorXd::Zero(10), o);
  EXPECT_EQ(es.lambda(), 10);  // 4 + ⌊3 ln 10⌋
  EXPECT_EQ(es.mu(), 5);
  EXPECT_THROW(Cmaes(Eigen::VectorXd::Zero(3), CmaesOptions{}), std::invalid_argument);  // σ₀ required
}

TEST(Cmaes, Sphere10D) {
  int fail = 0;
  const long m = median_evals(test::sphere, 0.5, false, 7, &fail);
  EXPECT_EQ(fail, 0);
  EXPECT_GT(m, 0);
  EXPECT_LE(m, 1.5 * 1282);
  RecordProperty("median_evals", static_cast<int>(m));
}

TEST(Cmaes, Ellipsoid10D) {
  int fail = 0;
  const long m = median_evals(test::ellipsoid, 0.5, false, 7, &fail);
  EXPECT_EQ(fail, 0);
  EXPECT_GT(m, 0);
  EXPECT_LE(m, 1.5 * 4101);
  RecordProperty("median_evals", static_cast<int>(m));
}

TEST(Cmaes, Rosenbrock10D) {
  int fail = 0;
  const long m = median_evals(test::rosenbrock, 0.0, false, 7, &fail);
  EXPECT_LE(fail, 1);  // CMA-ES occasionally ends in Rosenbrock's local minimum
  EXPECT_GT(m, 0);
  EXPECT_LE(m, 1.5 * 5163);
  RecordProperty("median_evals", static_cast<int>(m));
}

TEST(Cmaes, SeparableOnSeparableFunctions) {
  int fail = 0;
  const long s = median_evals(test::sphere, 0.5, true, 5, &fail);
  EXPECT_EQ(fail, 0);
  EXPECT_LE(s, 1.5 * 1079);  // python3-cmaes SepCMA medians: sphere 1079, ellipsoid 2515
  const long e = median_evals(test::ellipsoid, 0.5, true, 5, &fail);
  EXPECT_EQ(fail, 0);
  EXPECT_LE(e, 1.5 * 2515);
}

// One generation of the reference trace (tests/learner/cmaes_reference_trace.py, python3-cmaes).
struct TraceGeneration {
  std::vector<double> x;     // n × λ candidates, column-major
  std::vector<double> f;     // their fitness
  std::vector<double> mean;  // state after tell()
  double sigma;
  std::vector<double> c;     // n × n
};
struct TraceCase {
  int n, lambda, mu, generations;
  std::vector<double> mean0;
  double sigma0;
  std::vector<double> weights;
  double mueff, c1, cmu, cc, cs, damps;
  std::vector<TraceGeneration> gens;
};
const std::vector<TraceCase>& reference_trace() {
  static const std::vector<TraceCase> trace = {
#include "cmaes_reference_trace.inc"
  };
  return trace;
}

double max_rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

// Hansen's 2016 defaults (Table 1, negative weights) and updates (eqs. 41–47), generation by
// generation against python3-cmaes told the same candidates: constants to 1e-15, mean, σ and C to
// 1e-12 (relative to their largest entry) after every generation.
TEST(Cmaes, MatchesPython3CmaesGenerationByGeneration) {
  ASSERT_EQ(reference_trace().size(), 3u);
  for (const TraceCase& tc : reference_trace()) {
    SCOPED_TRACE("n = " + std::to_string(tc.n) + ", lambda = " + std::to_string(tc.lambda));
    const Eigen::Map<const Eigen::VectorXd> mean0(tc.mean0.data(), tc.n);
    CmaesOptions o;
    o.sigma0 = tc.sigma0;
    o.lambda = tc.lambda;
    o.decomposition_gap = 0.0;  // python3-cmaes decomposes C after every generation
    Cmaes es(mean0, o);
    ASSERT_EQ(es.lambda(), tc.lambda);
    ASSERT_EQ(es.mu(), tc.mu);
    const Eigen::Map<const Eigen::VectorXd> w(tc.weights.data(), tc.lambda);
    EXPECT_LT((es.weights() - w).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(es.mueff(), tc.mueff, 1e-15 * tc.mueff);
    EXPECT_NEAR(es.c1(), tc.c1, 1e-15 * tc.c1);
    EXPECT_NEAR(es.cmu(), tc.cmu, 1e-15 * tc.cmu);
    EXPECT_NEAR(es.cc(), tc.cc, 1e-15 * tc.cc);
    EXPECT_NEAR(es.cs(), tc.cs, 1e-15 * tc.cs);
    EXPECT_NEAR(es.damps(), tc.damps, 1e-15 * tc.damps);
    ASSERT_EQ(tc.gens.size(), static_cast<std::size_t>(tc.generations));
    for (std::size_t g = 0; g < tc.gens.size(); ++g) {
      SCOPED_TRACE("generation " + std::to_string(g));
      const TraceGeneration& tg = tc.gens[g];
      const Eigen::Map<const Eigen::MatrixXd> x(tg.x.data(), tc.n, tc.lambda);
      const Eigen::Map<const Eigen::VectorXd> f(tg.f.data(), tc.lambda);
      const Result r = es.tell(x, f);
      ASSERT_TRUE(r.ok) << r.error;
      const Eigen::Map<const Eigen::VectorXd> mean(tg.mean.data(), tc.n);
      const Eigen::Map<const Eigen::MatrixXd> c(tg.c.data(), tc.n, tc.n);
      EXPECT_LT(max_rel_diff(es.mean(), mean), 1e-12);
      EXPECT_NEAR(es.sigma(), tg.sigma, 1e-12 * tg.sigma);
      EXPECT_LT(max_rel_diff(es.covariance(), c), 1e-12);
    }
  }
  // The first case runs at Hansen's default λ = 4 + ⌊3 ln 4⌋ = 8.
  CmaesOptions d;
  d.sigma0 = 1.0;
  EXPECT_EQ(Cmaes(Eigen::VectorXd::Zero(4), d).lambda(), reference_trace().front().lambda);
}

// Without the active update the λ − μ worst candidates get weight 0 and the rest is unchanged.
TEST(Cmaes, PositiveOnlyWeightsWhenNotActive) {
  CmaesOptions o;
  o.sigma0 = 1.0;
  o.lambda = 12;
  Cmaes active(Eigen::VectorXd::Zero(30), o);
  o.active = false;
  Cmaes positive(Eigen::VectorXd::Zero(30), o);
  EXPECT_LT(active.weights().tail(6).maxCoeff(), 0.0);
  EXPECT_EQ(positive.weights().tail(6), Eigen::VectorXd::Zero(6));
  EXPECT_EQ(positive.weights().head(6), active.weights().head(6));
  EXPECT_NEAR(positive.weights().sum(), 1.0, 1e-15);
}

TEST(Cmaes, BadTellKeepsState) {
  CmaesOptions o;
  o.sigma0 = 0.3;
  Cmaes es(Eigen::VectorXd::Ones(4), o);
  rt::Rng rng(1);
  const Eigen::MatrixXd x = es.ask(rng);
  Eigen::VectorXd f = Eigen::VectorXd::Ones(x.cols());
  f(2) = std::nan("");
  EXPECT_FALSE(es.tell(x, f).ok);
  EXPECT_FALSE(es.tell(x.leftCols(2), f.head(2)).ok);
  EXPECT_EQ(es.generation(), 0u);
  EXPECT_DOUBLE_EQ(es.sigma(), 0.3);
  EXPECT_EQ(es.mean(), Eigen::VectorXd::Ones(4));
}

// The two eigensolvers against each other: fed the same candidates and fitness, two CMA-ES that
// differ only in the solver keep the same state to rounding (their B may differ in the signs and
// order of equal eigenvalues' vectors, which the update never sees: it uses B D^-1 B^T), and each
// decomposition reproduces its C.
TEST(Cmaes, LapackAndEigenSolversAgree) {
  if (!lapack_eigensolver_available()) GTEST_SKIP() << "this build has no LAPACKE (a cross build)";
  CmaesOptions o;
  o.sigma0 = 0.5;
  o.lambda = 12;
  o.eigensolver = Eigensolver::kEigen;
  o.decomposition_gap = 0.0;  // decompose after every generation
  const int n = 12;
  Cmaes a(Eigen::VectorXd::Constant(n, 1.0), o);
  o.eigensolver = Eigensolver::kLapack;
  Cmaes b(Eigen::VectorXd::Constant(n, 1.0), o);
  rt::Rng rng(3);
  for (int g = 0; g < 80; ++g) {
    const Eigen::MatrixXd x = a.ask(rng);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(x.cols());  // summed into below (was uninitialised)
    for (Eigen::Index k = 0; k < x.cols(); ++k)  // an ellipsoid: C must become anisotropic
      for (int i = 0; i < n; ++i) f(k) += std::pow(10.0, 3.0 * i / (n - 1)) * x(i, k) * x(i, k);
    ASSERT_TRUE(a.tell(x, f).ok);
    ASSERT_TRUE(b.tell(x, f).ok);
  }
  EXPECT_NEAR(a.sigma(), b.sigma(), 1e-10 * a.sigma());
  EXPECT_LT((a.mean() - b.mean()).norm(), 1e-10 * a.mean().norm());
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-9 * a.covariance().norm());
  EXPECT_GT(a.condition(), 20.0);  // far from the identity: the eigenvectors matter
  EXPECT_NEAR(a.condition(), b.condition(), 1e-6 * a.condition());
  for (const Cmaes* es : {&a, &b}) {
    const Eigen::MatrixXd& B = es->eigenvectors();
    const Eigen::VectorXd d2 = es->axis_lengths().cwiseAbs2();
    EXPECT_LT((B.transpose() * B - Eigen::MatrixXd::Identity(n, n)).norm(), 1e-12);
    EXPECT_LT((B * d2.asDiagonal() * B.transpose() - es->covariance()).norm(), 1e-12 * es->covariance().norm());
  }
}

// The lazy rule, against its closed form: with κ the decomposition is redone at the first generation
// g after the last one at g0 for which (g − g0) λ > κ λ / ((c1 + cμ) N), so every ⌊κ/((c1+cμ) N)⌋ + 1
// generations; κ = 0 decomposes after every generation. Seen from outside: D (the axis lengths)
// changes exactly at those generations and is left as it was in between.
TEST(Cmaes, LazyDecompositionFollowsHansensGap) {
  const int n = 40;
  for (const double kappa : {0.0, kPycmaDecompositionGap, kPurecmaDecompositionGap}) {
    SCOPED_TRACE("kappa = " + std::to_string(kappa));
    CmaesOptions o;
    o.sigma0 = 0.5;
    o.lambda = 12;
    o.decomposition_gap = kappa;
    Cmaes es(Eigen::VectorXd::Constant(n, 1.0), o);
    const double gap_evaluations = kappa * es.lambda() / ((es.c1() + es.cmu()) * n);
    const int period = static_cast<int>(std::floor(gap_evaluations / es.lambda())) + 1;
    if (kappa == 0.0) {
      EXPECT_EQ(period, 1);
    }
    if (kappa == kPurecmaDecompositionGap) {
      EXPECT_GT(period, 3);  // the case must tell the rules apart
    }
    rt::Rng rng(5);
    int changes = 0;
    for (int g = 1; g <= 4 * period + 1; ++g) {
      const Eigen::VectorXd d_before = es.axis_lengths();
      const Eigen::MatrixXd x = es.ask(rng);
      Eigen::VectorXd f(x.cols());
      for (Eigen::Index k = 0; k < x.cols(); ++k) f(k) = x.col(k).squaredNorm() + 9.0 * x(0, k) * x(0, k);
      ASSERT_TRUE(es.tell(x, f).ok);
      const bool changed = es.axis_lengths() != d_before;
      EXPECT_EQ(changed, g % period == 0) << "generation " << g << ", period " << period;
      changes += changed ? 1 : 0;
    }
    EXPECT_EQ(changes, (4 * period + 1) / period);
  }
  CmaesOptions bad;
  bad.sigma0 = 0.5;
  for (const double kappa : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    bad.decomposition_gap = kappa;
    EXPECT_THROW(Cmaes(Eigen::VectorXd::Ones(3), bad), std::invalid_argument);
  }
}

TEST(Cmaes, LapackSolverRefusedWhereNotBuilt) {
  CmaesOptions o;
  o.sigma0 = 0.3;
  o.eigensolver = Eigensolver::kLapack;
  if (lapack_eigensolver_available()) {
    EXPECT_NO_THROW(Cmaes(Eigen::VectorXd::Ones(3), o));
  } else {
    EXPECT_THROW(Cmaes(Eigen::VectorXd::Ones(3), o), std::invalid_argument);
  }
}

}  // namespace
}  // namespace lsps::learner

namespace lsps::learner {
namespace {

// One CMA-ES run on a rotated ellipsoid, as lsps-experiment runs one seed; its final mean.
Eigen::VectorXd run_ellipsoid(Eigensolver solver, int n, int generations) {
  CmaesOptions o;
  o.sigma0 = 0.5;
  o.lambda = 16;
  o.eigensolver = solver;
  Cmaes es(Eigen::VectorXd::Constant(n, 1.0), o);
  rt::Rng rng(7);
  for (int g = 0; g < generations; ++g) {
    const Eigen::MatrixXd x = es.ask(rng);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(x.cols());
    for (Eigen::Index k = 0; k < x.cols(); ++k)
      for (int i = 0; i < n; ++i) {
        const double y = x(i, k) + 0.5 * x((i + 1) % n, k);
        f(k) += std::pow(10.0, 3.0 * i / (n - 1)) * y * y;
      }
    if (!es.tell(x, f).ok) break;
  }
  return es.mean();
}

// lsps-experiment runs one seed per thread. Two CMA-ES decomposing at the same time on two threads
// must each give what it gives alone: Debian's serial OpenBLAS keeps shared work buffers, and
// concurrent dsyevd calls made runs irreproducible (Fig. 3's CMA-ES rows changed from run to run)
// until the calls were serialised.
TEST(Cmaes, ConcurrentRunsOnTwoThreadsGiveWhatEachGivesAlone) {
  if (!lapack_eigensolver_available()) GTEST_SKIP() << "this build has no LAPACKE (a cross build)";
  const int n = 150, generations = 60;
  const Eigen::VectorXd alone = run_ellipsoid(Eigensolver::kLapack, n, generations);
  for (int round = 0; round < 3; ++round) {
    Eigen::VectorXd a, b;
    std::thread ta([&] { a = run_ellipsoid(Eigensolver::kLapack, n, generations); });
    std::thread tb([&] { b = run_ellipsoid(Eigensolver::kLapack, n, generations); });
    ta.join();
    tb.join();
    EXPECT_TRUE(a == alone) << "round " << round << ": |a - alone| = " << (a - alone).norm();
    EXPECT_TRUE(b == alone) << "round " << round << ": |b - alone| = " << (b - alone).norm();
  }
}

}  // namespace
}  // namespace lsps::learner
