// PePPcEr (paper Alg. 1): reward-weighted EM over the mean M, the synergy projection W and the
// exploration variance (isotropic σ² or per joint σ_j²). See em_steps.hpp for the update order.
#pragma once

#include "lsps/learner/ard.hpp"
#include "lsps/learner/reward_weighted.hpp"

namespace lsps::learner {

struct PeppcerOptions {
  RewardWeightedOptions common;
  NoiseModel noise = NoiseModel::kDiagonal;
  int em_iterations = 1;  // inner E/M sweeps of W and σ² per policy update (the paper: 1)
  // ARD prior on W's columns (ard.hpp): start at n_max, prune the directions the data do not
  // support. Off: the paper's maximum-likelihood W step.
  ArdOptions ard;
};

class Peppcer final : public RewardWeightedLearner {
 public:
  // initial.projection must not be all zero (W = 0 is a fixed point of the EM): use
  // random_initial_policy() or ppca_from_demonstrations(). With ARD on, W = 0 is accepted (every
  // direction pruned: a policy file of a run that pruned them all).
  Peppcer(Eigen::MatrixXd features, LatentPolicy initial, PeppcerOptions options);
  std::string name() const override;

  // Latent directions in use: the columns of W not pruned (= latent() without ARD, unless W has
  // zero columns).
  int effective_latent() const { return lsps::learner::effective_latent(policy().projection); }
  const PeppcerOptions& options() const { return options_; }

 protected:
  Result step(const WeightedActions& data, const LatentPolicy& current, LatentPolicy& next) override;

 private:
  PeppcerOptions options_;
};

// M = initial_mean, W_ij ~ N(0, w_scale²) from an rt::Rng seeded with `seed`, σ_j² = variance.
LatentPolicy random_initial_policy(const Eigen::MatrixXd& initial_mean, int latent, double variance,
                                   double w_scale, std::uint64_t seed);

// `policy` with W's first k columns replaced by the k columns of `directions` (D × k, k ≤ N), each
// scaled to Euclidean norm `column_norm` (σ-like units: per unit latent, per unit feature weight):
// a prior synergy the exploration starts along, e.g. a motion the robot's kinematics allow, instead
// of one the seed draws. W's other columns, M and σ² are kept. Throws std::invalid_argument on a
// shape mismatch, a zero or non-finite direction, or a column_norm that is not > 0 and finite.
LatentPolicy with_initial_synergies(LatentPolicy policy, const Eigen::MatrixXd& directions,
                                    double column_norm);

}  // namespace lsps::learner
