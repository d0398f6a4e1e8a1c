// Initialisation from demonstrations by probabilistic PCA (Tipping & Bishop 1999, closed form), the
// option the paper names (Sec. IV-C). The mean M is the least-squares fit of the demonstrated
// actions on the features (eq. 19 with unit weights); the scaled residuals (a_t − Mφ_t)/‖φ_t‖ have
// covariance W Wᵀ + σ² I under the model (eq. 12), so W and σ² are their PPCA ML solution.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lsps/learner/em_steps.hpp"
#include "lsps/learner/result.hpp"

namespace lsps::learner {

struct PpcaFit {
  Eigen::MatrixXd projection;  // W = U_n (Λ_n − σ² I)^{1/2} (defined up to a rotation)
  double variance = 0.0;       // σ² = mean of the d − n discarded eigenvalues
};

// Closed-form PPCA of zero-mean samples (columns of `samples`, d × N): eigendecomposition of
// S = (1/N) Σ x xᵀ. Needs 1 <= latent < d.
Result fit_ppca_zero_mean(const Eigen::MatrixXd& samples, int latent, PpcaFit& out);

// M, W, σ² from demonstrations (each D × T on the learner's features Φ, P × T). σ² is floored at
// `variance_floor`, and each column of W at sqrt(variance_floor) so that W ≠ 0 (a fixed point).
Result ppca_from_demonstrations(const std::vector<Eigen::MatrixXd>& demonstrations,
                                const Eigen::MatrixXd& features, int latent, double variance_floor,
                                LatentPolicy& out);

}  // namespace lsps::learner
