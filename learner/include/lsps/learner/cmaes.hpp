// CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016): (μ/μ_w, λ) with positive
// recombination weights, rank-one and rank-μ covariance updates, cumulative step-size adaptation;
// and separable CMA-ES (Ros & Hansen 2008: diagonal C, learning rates × (N+2)/3) for hundreds of
// parameters. Minimises. The eigendecomposition of C is updated lazily, every
// max(1, ⌊0.5 / ((c1 + cμ) N)⌋ generations (the gap pycma/purecma use), to keep it O(N²) amortised.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "lsps/learner/result.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::learner {

struct CmaesOptions {
  double sigma0 = 0.0;     // initial step size: required, > 0
  int lambda = 0;          // population size; 0 = 4 + ⌊3 ln N⌋
  bool separable = false;  // sep-CMA-ES: diagonal covariance
};

class Cmaes {
 public:
  // Throws std::invalid_argument on an empty or non-finite mean, sigma0 <= 0, lambda in [1, 2).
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
  int dimension() const { return static_cast<int>(mean_.size()); }
  std::uint64_t generation() const { return generation_; }
  std::uint64_t evaluations() const { return generation_ * static_cast<std::uint64_t>(lambda_); }
  // Best fitness told so far and its candidate.
  double best_fitness() const { return best_fitness_; }
  const Eigen::VectorXd& best_candidate() const { return best_x_; }
  // max/min eigenvalue ratio of C (as of the last decomposition).
  double condition() const;
  bool separable() const { return options_.separable; }

 private:
  void decompose();

  CmaesOptions options_;
  Eigen::VectorXd mean_;
  double sigma_;
  int lambda_, mu_;
  Eigen::VectorXd weights_;  // μ positive weights, sum 1
  double mueff_, cc_, cs_, c1_, cmu_, damps_, chi_n_;
  Eigen::VectorXd pc_, ps_;
  Eigen::MatrixXd c_;        // full C (empty when separable)
  Eigen::VectorXd c_diag_;   // diagonal C (separable)
  Eigen::MatrixXd b_;        // eigenvectors of C (full)
  Eigen::VectorXd d_;        // sqrt of the eigenvalues of C (or of the diagonal)
  std::uint64_t generation_ = 0, last_decomposition_ = 0, decomposition_gap_ = 1;
  double best_fitness_;
  Eigen::VectorXd best_x_;
};

}  // namespace lsps::learner
