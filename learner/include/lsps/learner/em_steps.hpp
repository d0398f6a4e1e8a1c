// The EM steps of PePPcEr (paper Sec. IV-B) on weighted action data, as free functions so that
// tests can check each against an independent reference. PoWER uses the mean step and the W = 0
// variance step of the same code (W = 0 is a fixed point: then PePPcEr is PoWER).
//
// Model (eq. 9): a_t = W y_t + M φ_t + E φ_t with y_t = Zᵀ φ_t ~ N(0, s_t I), E φ_t ~ N(0, s_t Ψ),
// s_t = φ_tᵀ φ_t, Ψ = σ² I (isotropic) or diag(σ_j²) (diagonal, per joint).
//
// Which M the W and σ² steps use: the NEW one. Eq. 19 maximises the weighted marginal likelihood
// Σ q log p(a) in M for any W and Ψ (the covariance factors out of the stationarity condition), so
// the mean step is exact on its own; the E-step is then taken at (M_new, W_old, Ψ_old) and the W/Ψ
// step is an ordinary EM step with the mean held fixed. This is the ECM/AECM order: every stage
// increases the weighted likelihood, so the update can never decrease it (eq. 7), and with equal
// weights it is exactly Tipping & Bishop's PPCA EM (mean = ML mean), whose fixed point is the
// closed-form PPCA solution. Using M_old there would mix two means in one complete-data likelihood
// and lose the monotonicity guarantee.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lsps/learner/result.hpp"

namespace lsps::learner {

enum class NoiseModel {
  kIsotropic,  // Ψ = σ² I, C = (σ² I + WᵀW)⁻¹ (paper eqs. 15–17, 23)
  kDiagonal,   // Ψ = diag(σ_j²), factor-analysis form C = (I + WᵀΨ⁻¹W)⁻¹
};

// Parameters of the action distribution (the learner's view of rt::PolicyParams).
struct LatentPolicy {
  Eigen::MatrixXd mean;        // M, D × P
  Eigen::MatrixXd projection;  // W, D × N (N = 0: no latent exploration)
  Eigen::VectorXd variance;    // Ψ_jj = σ_j², D

  int joints() const { return static_cast<int>(mean.rows()); }
  int features() const { return static_cast<int>(mean.cols()); }
  int latent() const { return static_cast<int>(projection.cols()); }
};

Result validate(const LatentPolicy& policy);

// The weighted data of one update: H rollouts of T steps sharing the features.
// The actions are either held (`actions`: tests, PPCA, a user's own data) or borrowed
// (`action_views`: a learner's update points at its rollouts' own D × T matrices instead of copying
// them, 240 kB per update at Fig. 3's size; the rollouts outlive the call). When action_views is
// non-empty it is the data and `actions` is only storage the views may point into (the Θ φ products
// of rollouts that came without their actions). The steps read them through rollouts() / action(h).
struct WeightedActions {
  Eigen::MatrixXd features;              // Φ, P × T, column t is φ_t
  std::vector<Eigen::MatrixXd> actions;  // H matrices D × T, column t is a_t
  Eigen::MatrixXd weights;               // q, H × T, ≥ 0, not all zero
  std::vector<const Eigen::MatrixXd*> action_views;  // non-owning; see above

  std::size_t rollouts() const { return action_views.empty() ? actions.size() : action_views.size(); }
  const Eigen::MatrixXd& action(std::size_t h) const {
    return action_views.empty() ? actions[h] : *action_views[h];
  }
};

// Sizes agree, everything finite, q ≥ 0 with Σ q > 0, every φ_t non-zero.
Result validate(const WeightedActions& data);
// The same, with the pass over the actions' values left out (kChecked) for a caller that checked
// each action matrix as it built the data (their sizes are still checked).
enum class ActionValues { kCheck, kChecked };
Result validate(const WeightedActions& data, ActionValues action_values);

// Whether a step checks its data first. kTrusted: the caller had validate(data) succeed on this
// very data and has not changed it since (a learner's update validates once, then runs its EM
// steps on it; the check is a pass over every action, a fifth of an update at the paper's size).
enum class DataCheck { kValidate, kTrusted };

// Eq. 19: M = [Σ q a φᵀ / φᵀφ] [Σ q φ φᵀ / φᵀφ]⁻¹. When Σ q φφᵀ/φᵀφ is ill-conditioned (weight on
// few steps, features that never fire) a ridge λ pulls the solution toward `previous_mean`:
// M = (A + λ M_prev)(B + λ I)⁻¹, λ = max(ridge_relative · tr(B)/P, λ_max(B)·1e-10 − λ_min(B)).
Result update_mean(const WeightedActions& data, const Eigen::MatrixXd& previous_mean,
                   double ridge_relative, Eigen::MatrixXd& mean, DataCheck check = DataCheck::kValidate);

// Posterior moments of y = Zᵀφ given one action (eqs. 15–17 or the factor-analysis form).
struct PosteriorMoments {
  Eigen::VectorXd mean;           // E[y | a]
  Eigen::MatrixXd second_moment;  // E[y yᵀ | a]
};
PosteriorMoments posterior_moments(const LatentPolicy& policy, NoiseModel noise,
                                   const Eigen::VectorXd& phi, const Eigen::VectorXd& action);

// E-step at `current` (its mean is the one the residuals use) and the M-steps of W (eq. 21) and the
// variance (eq. 23; per joint for kDiagonal). `next` gets current.mean, the new W and the new Ψ
// (unclamped: variance limits are the caller's policy). Fails on a singular system.
Result update_projection_and_variance(const WeightedActions& data, NoiseModel noise,
                                      const LatentPolicy& current, LatentPolicy& next,
                                      DataCheck check = DataCheck::kValidate);

// The ARD prior on the columns of W (Bishop's Bayesian PCA) at fixed precisions, for the W step:
// p(W | α) = Π_k N(w_k; 0, α_k⁻¹ I_D), and the weights read as `data_count` samples (the data term
// is scaled by data_count / Σq). Derivation and the choice of data_count: lsps/learner/ard.hpp.
struct ArdPrior {
  Eigen::VectorXd precision;  // α_k, one per column of W; +inf: the column is pruned and stays 0
  double data_count = 1.0;    // N > 0
};

// As above, with the W step maximising the bound plus log p(W | α):
// row j of W = S_rz,j (K + ρ Ψ_jj A)⁻¹, A = diag(α), ρ = Σq / N (isotropic: Ψ_jj = σ² for all j).
// The variance step is eq. 23 at the new W, unchanged.
Result update_projection_and_variance(const WeightedActions& data, NoiseModel noise,
                                      const LatentPolicy& current, const ArdPrior& prior,
                                      LatentPolicy& next, DataCheck check = DataCheck::kValidate);

// Σ_{h,t} q log N(a_{h,t}; M φ_t, φ_tᵀφ_t (W Wᵀ + Ψ)): the weighted marginal log-likelihood
// (left side of eq. 7) that every update must not decrease.
double weighted_log_likelihood(const WeightedActions& data, const LatentPolicy& policy);

// Clamps every σ_j² into [floor, ceiling].
void apply_variance_limits(Eigen::VectorXd& variance, double floor, double ceiling);

}  // namespace lsps::learner
