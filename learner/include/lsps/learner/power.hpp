// PoWER (Kober & Peters, "Policy search for motor primitives in robotics", NIPS 2008 / Machine
// Learning 84, 2011) with parameter-space exploration Θ = M + E, constant over the episode.
//
// Two classes:
// - `PowerParameterVariance` is adaptive PoWER as Kober & Peters define it: one variance per
//   parameter (σ²_jk for every entry of Θ, D × P), exploration E_jk ~ N(0, σ²_jk), and, from
//   ε_h = Θ_h − M_old of the rollouts chosen by importance sampling (the best k so far),
//     mean:     M_j ← M_j + [Σ_h Σ_t q_ht ε_hj φ_t φ_tᵀ / s_jt] [Σ_h Σ_t q_ht φ_t φ_tᵀ / s_jt]⁻¹,
//               s_jt = φ_tᵀ Σ̂_j φ_t, Σ̂_j = diag(σ²_j1 … σ²_jP)   (their W_t = φφᵀ(φᵀΣ̂φ)⁻¹, per joint j)
//     variance: σ²_jk ← Σ_h Σ_t q_ht ε²_hjk / Σ_h Σ_t q_ht       (their σ²_ij update),
//   q_ht the reward-to-go Q^π (or a transform of it, see weighting.hpp). With equal σ²_jk the mean
//   step is eq. 19 of the PePPcEr paper (φφᵀ/φᵀφ): the two agree exactly (tested).
// - `Power` is static PoWER (σ² fixed) and the per-joint action-space variant "power-adaptive-
//   joint": σ_j² per joint from the residuals of the actions (PePPcEr's diagonal variance step with
//   W = 0, the same code), so it differs from PePPcEr only in the latent exploration.
#pragma once

#include <limits>
#include <vector>

#include "lsps/learner/reward_weighted.hpp"

namespace lsps::learner {

struct PowerOptions {
  RewardWeightedOptions common;
  bool adaptive_variance = false;  // false: σ² stays at its initial value; true: per joint (W = 0)
};

class Power final : public RewardWeightedLearner {
 public:
  // initial.projection is ignored (PoWER has no latent space).
  Power(Eigen::MatrixXd features, const Eigen::MatrixXd& initial_mean,
        const Eigen::VectorXd& initial_variance, PowerOptions options);
  std::string name() const override;

 protected:
  Result step(const WeightedActions& data, const LatentPolicy& current, LatentPolicy& next) override;

 private:
  PowerOptions options_;
};

struct PowerParameterVarianceOptions {
  // Kober & Peters' importance sampling is weighting.importance_best_k (> 0: the best k rollouts
  // of memory ∪ batch by return); 0 uses only the current batch.
  WeightingOptions weighting;
  double variance_floor = 1e-12;  // every σ²_jk is clamped into [floor, ceiling] after an update
  double variance_ceiling = std::numeric_limits<double>::infinity();
  int rollouts_per_update = 30;
  bool adaptive_variance = true;  // false: σ²_jk stay at their initial values
};

// The two M-steps as free functions (tests check them against a brute-force reference).
// thetas: the H parameter matrices Θ_h (D × P); q: H × T weights; features Φ: P × T.
// The mean step solves each joint's weighted normal equations; if one is singular or
// ill-conditioned (reciprocal condition < 1e-12: features that never fire under the weights) it
// adds a ridge of 1e-9·tr/P that pulls that joint's step toward zero (the old mean).
Result power_parameter_mean_step(const Eigen::MatrixXd& features, const std::vector<Eigen::MatrixXd>& thetas,
                                 const Eigen::MatrixXd& q, const Eigen::MatrixXd& old_mean,
                                 const Eigen::MatrixXd& variance, Eigen::MatrixXd& new_mean);
Result power_parameter_variance_step(const std::vector<Eigen::MatrixXd>& thetas, const Eigen::MatrixXd& q,
                                     const Eigen::MatrixXd& old_mean, Eigen::MatrixXd& new_variance);

class PowerParameterVariance final : public Learner {
 public:
  // initial_variance: D × P, > 0. Throws std::invalid_argument on sizes beyond the rt capacity,
  // non-finite values or invalid options.
  PowerParameterVariance(Eigen::MatrixXd features, Eigen::MatrixXd initial_mean, Eigen::MatrixXd initial_variance,
                         PowerParameterVarianceOptions options);

  // Θ = M + E, E_jk = σ_jk · N(0, 1) drawn column by column (rt::sample_episode's order); Z empty.
  Result propose(rt::Rng& rng, EpisodeParams& out) override;
  // Drops aborted rollouts (counted), checks the rest, selects the best k, then both M-steps from
  // ε = Θ − M_old; on any failure nothing changes (mean, variances, memory, version).
  Result update(const RolloutBatch& batch) override;
  Eigen::MatrixXd mean_theta() const override { return mean_; }
  int rollouts_per_update() const override { return options_.rollouts_per_update; }
  std::string name() const override;
  std::uint64_t version() const override { return version_; }

  const Eigen::MatrixXd& parameter_variance() const { return variance_; }
  const Eigen::MatrixXd& features() const { return features_; }

 private:
  Eigen::MatrixXd features_, mean_, variance_;
  PowerParameterVarianceOptions options_;
  EliteMemory memory_;
  WeightedActions workspace_;  // each update's prepared data, kept so that its storage is reused
  std::uint64_t version_ = 0;
  std::uint64_t next_episode_id_ = 1;
};

}  // namespace lsps::learner
