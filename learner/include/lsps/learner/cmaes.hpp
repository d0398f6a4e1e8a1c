// CMA-ES with the default settings of Hansen, "The CMA Evolution Strategy: A Tutorial" (2016,
// arXiv:1604.00772), Table 1 and Appendix A: λ = 4 + ⌊3 ln N⌋, μ = ⌊λ/2⌋, weights
// w'_i = ln((λ+1)/2) − ln i for all λ candidates — the μ positive ones normalised to sum 1, the
// negative ones ("active" CMA) scaled by min(1 + c1/cμ, 1 + 2μ_eff⁻/(μ_eff + 2), (1 − c1 − cμ)/(N cμ))
// and, in the rank-μ update, by N/‖C^{-1/2} y_i‖² — c_m = 1, c_σ = (μ_eff+2)/(N+μ_eff+5),
// d_σ = 1 + 2 max(0, √((μ_eff−1)/(N+1)) − 1) + c_σ, c_c = (4+μ_eff/N)/(N+4+2μ_eff/N),
// c1 = 2/((N+1.3)² + μ_eff), cμ = min(1 − c1, 2(μ_eff − 2 + 1/μ_eff)/((N+2)² + μ_eff)), h_σ with
// the threshold (1.4 + 2/(N+1)) E‖N(0,I)‖. The eigendecomposition of C is lazy: redone once more
// than κ λ/((c1 + cμ) N) evaluations have passed since the last one (keeps it O(N²) per
// candidate); the step-size path and the active weights use that last B, D. κ = 0.1 (the default)
// is Hansen's pycma (lazy_update_gap = 1/((c1 + cμ) N 10) generations) and the tutorial's
// purecmaes.m; κ = 0.5 his teaching code purecma.py ("chosen such that eig takes 2 times the time
// of tell in >= 20-D"); κ = 0 a decomposition after every generation (as python3-cmaes does).
// Checked against Debian's python3-cmaes (CyberAgent's `cmaes`, which implements Table 1) in
// tests/learner/test_cmaes.cpp. `active = false` is the older positive-weights-only default (the
// tutorial's 2005–2011 versions). Separable CMA-ES (Ros & Hansen 2008: diagonal C, learning rates
// × (N+2)/3, positive weights only) is for hundreds of parameters. Minimises.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "lsps/learner/result.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::learner {

// The symmetric eigensolver of the (lazy) decomposition C = B D² Bᵀ. LAPACK's divide-and-conquer
// dsyevd (through LAPACKE, with Debian's OpenBLAS: a blocked tridiagonalisation) is several times
// faster than Eigen's SelfAdjointEigenSolver at the hundreds of parameters of Fig. 3
// (bench/learner: BM_CmaesDecompose); both give C to rounding, but rounding (and the sign of each
// eigenvector) differs, so a run's samples, and with them a seed's results, differ between the two.
enum class Eigensolver { kEigen, kLapack };
// kLapack where this build has LAPACKE (LSPS_HAVE_LAPACKE), else kEigen.
Eigensolver default_eigensolver();
bool lapack_eigensolver_available();

// κ of Hansen's pycma and purecmaes.m (the default), and of his purecma.py.
inline constexpr double kPycmaDecompositionGap = 0.1;
inline constexpr double kPurecmaDecompositionGap = 0.5;

struct CmaesOptions {
  double sigma0 = 0.0;     // initial step size: required, > 0
  int lambda = 0;          // population size; 0 = Hansen's default 4 + ⌊3 ln N⌋
  bool separable = false;  // sep-CMA-ES: diagonal covariance (always positive weights only)
  bool active = true;      // negative weights for the worst λ − μ (the 2016 default)
  // kLapack in a build without LAPACKE is refused (std::invalid_argument) by the constructor.
  Eigensolver eigensolver = default_eigensolver();
  // κ of the lazy decomposition (above): >= 0 and finite, else std::invalid_argument.
  double decomposition_gap = kPycmaDecompositionGap;
};

class Cmaes {
 public:
  // Throws std::invalid_argument on an empty or non-finite mean, sigma0 <= 0, lambda in [1, 2), a
  // negative or non-finite decomposition_gap.
  Cmaes(Eigen::VectorXd mean0, CmaesOptions options);

  // λ new candidates, one per column (N × λ), drawn from N(m, σ² C).
  Eigen::MatrixXd ask(rt::Rng& rng) const;

  // One generation from λ evaluated candidates (columns) and their fitness (lower is better).
  // Candidates need not be the ones ask() returned (e.g. clamped on the robot): the update uses
  // y = (x − m)/σ. On error (sizes, NaN/Inf, a degenerate state) nothing changes.
  Result tell(const Eigen::MatrixXd& candidates, const Eigen::VectorXd& fitness);

  const Eigen::VectorXd& mean() const { return mean_; }
  double sigma() const { return sigma_; }
  int lambda() const { return lambda_; }
  int mu() const { return mu_; }
  // Recombination weights w_1..w_λ (sorted best first), the learning rates and constants.
  const Eigen::VectorXd& weights() const { return weights_; }
  double mueff() const { return mueff_; }
  double c1() const { return c1_; }
  double cmu() const { return cmu_; }
  double cc() const { return cc_; }
  double cs() const { return cs_; }
  double damps() const { return damps_; }
  // The covariance C (full; the diagonal as a matrix when separable), as of the last tell.
  Eigen::MatrixXd covariance() const;
  int dimension() const { return static_cast<int>(mean_.size()); }
  std::uint64_t generation() const { return generation_; }
  std::uint64_t evaluations() const { return generation_ * static_cast<std::uint64_t>(lambda_); }
  // Best fitness told so far and its candidate.
  double best_fitness() const { return best_fitness_; }
  const Eigen::VectorXd& best_candidate() const { return best_x_; }
  // max/min eigenvalue ratio of C (as of the last decomposition).
  double condition() const;
  // The last decomposition C = B D² Bᵀ: B's columns (orthonormal eigenvectors) and D's diagonal
  // (the square roots of the eigenvalues, ascending); the identity and σ-free ones when separable.
  const Eigen::MatrixXd& eigenvectors() const { return b_; }
  const Eigen::VectorXd& axis_lengths() const { return d_; }
  bool separable() const { return options_.separable; }
  const CmaesOptions& options() const { return options_; }

 private:
  void decompose();

  CmaesOptions options_;
  Eigen::VectorXd mean_;
  double sigma_;
  int lambda_, mu_;
  Eigen::VectorXd weights_;  // λ weights: μ positive (sum 1), then ≤ 0 (zero unless active)
  double mueff_, cc_, cs_, c1_, cmu_, damps_, chi_n_;
  Eigen::VectorXd pc_, ps_;
  Eigen::MatrixXd c_;        // full C (empty when separable)
  Eigen::VectorXd c_diag_;   // diagonal C (separable)
  Eigen::MatrixXd b_;        // eigenvectors of C (full)
  Eigen::VectorXd d_;        // sqrt of the eigenvalues of C (or of the diagonal)
  std::uint64_t generation_ = 0, last_decomposition_ = 0;
  double lazy_gap_evaluations_ = 0.0;  // κ λ / ((c1 + cμ) N)
  double best_fitness_;
  Eigen::VectorXd best_x_;
};

}  // namespace lsps::learner
