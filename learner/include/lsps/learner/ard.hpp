// Automatic relevance determination (ARD) of the latent directions inside PePPcEr's EM: the paper's
// open problem "identifying the dimensionality of the task" (Sec. VI), solved as Bishop's Bayesian
// PCA (Bishop 1999, "Bayesian PCA", NIPS 11) solves it for PPCA. A run starts at n_max columns of W;
// the directions the reward-weighted data do not support shrink to zero and are pruned.
//
// Derivation for PePPcEr's weighted likelihood (notation of em_steps.hpp; r = a − Mφ, s = φᵀφ,
// y = Zᵀφ, w̄ = q/s, row j of W is w_jᵀ, column k is w_k):
//   Prior  p(W | α) = Π_k (α_k / 2π)^{D/2} exp(−α_k ‖w_k‖² / 2), one precision per latent direction.
//   Objective (what the update increases):
//     F(M, W, Ψ, α) = (N/Σq) Σ_{h,t} q log N(a; Mφ, s (WWᵀ + Ψ)) + Σ_k [(D/2) log α_k − α_k ‖w_k‖²/2].
//   The weights q are an improper probability defined only up to a factor (the update without the
//   prior is invariant to q → c q); the prior is not, so the weighted data must be read as some
//   number N of samples: the data term is rescaled to weigh N samples. We take
//     N = (Σq)² / Σq² · min(P, T) / T,
//   Kish's effective sample size of the step weights times the independent draws per step: a
//   rollout's T steps carry only P independent latent draws (the rows z_p of Z: the columns of
//   Θ = M + W Zᵀ + E are θ_p = m_p + W z_p + e_p), not T. With equal weights N = H·min(P, T), and
//   with P = T = 1 (one independent sample per rollout) F is exactly Bishop's log posterior with
//   N samples.
//   EM bound (eq. 7 with the prior added): with the moments ⟨y⟩, ⟨yyᵀ⟩ of eqs. 16/17 at the current
//   parameters and S_rz = Σ w̄ r⟨y⟩ᵀ, K = Σ w̄ ⟨yyᵀ⟩, S_rr = Σ w̄ r∘r, ρ = Σq/N, multiplied by ρ:
//     G = −½ Σ_j [Σq log Ψ_jj + (S_rr,j − 2 w_jᵀ S_rz,jᵀ + w_jᵀ K w_j) / Ψ_jj]
//         + ρ Σ_k [(D/2) log α_k − α_k ‖w_k‖²/2] + const.
//   M step (eq. 19): the prior does not involve M, so it is unchanged (exact for any W, Ψ).
//   W step at the current Ψ (ECM): ∂G/∂w_j = (S_rz,jᵀ − K w_j)/Ψ_jj − ρ A w_j = 0 with A = diag(α):
//     w_jᵀ = S_rz,j (K + ρ Ψ_jj A)⁻¹                       (diagonal noise: one n × n solve per joint)
//     W    = S_rz (K + ρ σ² A)⁻¹                            (isotropic: Bishop's BPCA W step; ρ = 1
//                                                           for unweighted data)
//   Ψ step at the new W: eq. 23 (per joint for diagonal noise), unchanged.
//   α step at the new W: ∂G/∂α_k = ρ (D/(2α_k) − ‖w_k‖²/2) = 0  ⇒  α_k = D / ‖w_k‖².
//   Every stage maximises G (or F) in its own block with the others fixed, so F never decreases
//   (tested). α_k depends only on the current w_k, so α needs no state of its own: it is recomputed
//   from W at the start of every update (a policy file therefore carries everything).
// Pruning: the fixed point of a direction the data do not support is w_k = 0, α_k = ∞, which EM
// approaches only geometrically; a column is pruned — set to zero, excluded from later W steps, so
// it stays zero — when α_k · mean(Ψ) > prune_precision, i.e. when it adds less than
// 1/prune_precision of the mean noise variance to each joint (‖w_k‖²/D < mean(Ψ)/prune_precision).
// The effective latent dimension is the number of columns not pruned.
#pragma once

#include <Eigen/Core>

#include "lsps/learner/em_steps.hpp"

namespace lsps::learner {

struct ArdOptions {
  bool enabled = false;
  double prune_precision = 1e4;  // prune when α_k · mean(Ψ) exceeds this (> 1)
  // N used = data_scale × ard_data_count(data). 1: the derivation's sample count. < 1 reads the
  // batch as fewer samples, i.e. a stronger prior (an empirical knob, not part of the derivation).
  double data_scale = 1.0;
};

// α_k = D / ‖w_k‖² per column (+inf for a zero column: pruned).
Eigen::VectorXd ard_precisions(const Eigen::MatrixXd& projection);

// N = (Σq)² / Σq² · min(P, T) / T (see above).
double ard_data_count(const WeightedActions& data);

// Zeroes every column with α_k · mean(variance) > prune_precision (α from the column itself).
void ard_prune(Eigen::MatrixXd& projection, const Eigen::VectorXd& variance, double prune_precision);

// Columns of W that are not exactly zero.
int effective_latent(const Eigen::MatrixXd& projection);

}  // namespace lsps::learner
