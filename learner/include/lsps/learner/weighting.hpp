// Reward weighting shared by the reward-weighted learners (PePPcEr, PoWER): which rollouts take part
// (importance sampling: the best k seen so far), and the weight q_{h,t} ≥ 0 of step t of rollout h —
// reward-to-go Q_t (paper eq. 5, estimated by the single rollout) or the whole return, optionally
// transformed so that it is a non-negative improper probability (paper Sec. III-B).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "lsps/learner/result.hpp"
#include "lsps/learner/rollout.hpp"

namespace lsps::learner {

enum class WeightMode {
  kRewardToGo,  // q_t = Σ_{t' ≥ t} r_{t'} + r_{T+1}  (the paper)
  kReturn,      // q_t = R for every t (episodic tasks with a terminal reward)
};

enum class RewardTransform {
  kNone,         // weights used as they are; a negative one is an error
  kShiftMin,     // q − min over the rollouts at that step (the worst rollout gets weight 0)
  kExponential,  // exp(β (q − max) / (max − min)) over the rollouts at that step
  // CMA-ES's rank weights over the rollouts at that step: the i-th best (i = 1..μ) gets
  // ln(μ + 1/2) − ln i, the rest 0 (tied values share their weights equally). Depends only on the
  // order of the rewards, so the update's greediness is the same whatever the reward's scale: eq. 25's
  // exp(β·rf) otherwise makes the weights nearly equal while the foot is down and a single rollout's
  // once the clearance spreads over centimetres.
  kRank,
};

struct WeightingOptions {
  WeightMode mode = WeightMode::kRewardToGo;
  RewardTransform transform = RewardTransform::kNone;
  double beta = 10.0;          // kExponential only; > 0
  int rank_mu = 0;             // kRank only: rollouts with a weight (0: half of those used, rounded up)
  int importance_best_k = 0;   // > 0: update from the best k rollouts seen so far; 0 = current batch
};

Result validate(const WeightingOptions& options);

// Raw q (before any transform), H × T, for the given rollouts (each must have T rewards).
Result raw_weights(const std::vector<const Rollout*>& rollouts, WeightMode mode, Eigen::MatrixXd& q);

// Transformed weights q_{h,t} ≥ 0, H × T. Fails on non-finite values, negative weights under
// kNone, or weights that are zero everywhere.
Result compute_weights(const std::vector<const Rollout*>& rollouts, const WeightingOptions& options,
                       Eigen::MatrixXd& q);

// The importance-sampling memory: keeps copies of the best k rollouts (by return) seen so far.
class EliteMemory {
 public:
  explicit EliteMemory(int best_k = 0) : best_k_(best_k) {}

  // The rollouts an update should use: the batch itself (k = 0), or the best k of memory ∪ batch.
  std::vector<const Rollout*> select(const std::vector<const Rollout*>& batch) const;

  // After a successful update: remember the best k of memory ∪ batch.
  void commit(const std::vector<const Rollout*>& batch);

  int best_k() const { return best_k_; }
  std::size_t size() const { return kept_.size(); }

 private:
  int best_k_;
  std::vector<Rollout> kept_;
};

}  // namespace lsps::learner
