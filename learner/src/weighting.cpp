#include "lsps/learner/weighting.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace lsps::learner {

Result validate(const WeightingOptions& o) {
  if (o.transform == RewardTransform::kExponential && !(o.beta > 0.0 && std::isfinite(o.beta)))
    return Result::failure("weighting: beta must be finite and > 0");
  if (o.importance_best_k < 0) return Result::failure("weighting: importance_best_k must be >= 0");
  if (o.rank_mu < 0) return Result::failure("weighting: rank_mu must be >= 0");
  return Result::success();
}

Result raw_weights(const std::vector<const Rollout*>& rollouts, WeightMode mode, Eigen::MatrixXd& q) {
  if (rollouts.empty()) return Result::failure("empty batch: no rollouts to learn from");
  const Eigen::Index t_steps = rollouts.front()->rewards.size();
  if (t_steps == 0) return Result::failure("rollout 0 has no rewards");
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rollouts.size()), t_steps);
  for (std::size_t h = 0; h < rollouts.size(); ++h) {
    const Rollout& r = *rollouts[h];
    if (r.rewards.size() != t_steps)
      return Result::failure("rollout " + std::to_string(h) + " has " +
                             std::to_string(r.rewards.size()) + " rewards, expected " +
                             std::to_string(t_steps));
    if (!r.rewards.allFinite() || !std::isfinite(r.terminal_reward))
      return Result::failure("rollout " + std::to_string(h) + " (episode " +
                             std::to_string(r.episode_id) + "): non-finite reward");
    const auto row = static_cast<Eigen::Index>(h);
    if (mode == WeightMode::kReturn) {
      out.row(row).setConstant(r.total_return());
    } else {
      double to_go = r.terminal_reward;
      for (Eigen::Index t = t_steps - 1; t >= 0; --t) {
        to_go += r.rewards(t);
        out(row, t) = to_go;
      }
    }
  }
  q = std::move(out);
  return Result::success();
}

Result compute_weights(const std::vector<const Rollout*>& rollouts, const WeightingOptions& o,
                       Eigen::MatrixXd& q) {
  if (Result r = validate(o); !r) return r;
  Eigen::MatrixXd raw;
  if (Result r = raw_weights(rollouts, o.mode, raw); !r) return r;
  switch (o.transform) {
    case RewardTransform::kNone:
      if ((raw.array() < 0.0).any())
        return Result::failure("negative weight: rewards must be >= 0 without a transform");
      break;
    case RewardTransform::kShiftMin:
      raw.rowwise() -= raw.colwise().minCoeff();
      break;
    case RewardTransform::kExponential:
      for (Eigen::Index t = 0; t < raw.cols(); ++t) {
        const double hi = raw.col(t).maxCoeff(), lo = raw.col(t).minCoeff();
        const double range = hi - lo;
        // All rollouts equal at this step: equal weights (the step carries no preference).
        if (!(range > 0.0)) {
          raw.col(t).setOnes();
          continue;
        }
        raw.col(t) = ((raw.col(t).array() - hi) * (o.beta / range)).exp().matrix();
      }
      break;
    case RewardTransform::kRank: {
      const Eigen::Index h = raw.rows();
      const Eigen::Index mu = o.rank_mu > 0 ? std::min<Eigen::Index>(o.rank_mu, h) : (h + 1) / 2;
      // w_i for rank i = 1..h (0 beyond μ), then each run of tied values gets the mean of its ranks' w.
      Eigen::VectorXd by_rank = Eigen::VectorXd::Zero(h);
      for (Eigen::Index i = 0; i < mu; ++i)
        by_rank(i) = std::log(static_cast<double>(mu) + 0.5) - std::log(static_cast<double>(i + 1));
      std::vector<Eigen::Index> order(static_cast<std::size_t>(h));
      for (Eigen::Index t = 0; t < raw.cols(); ++t) {
        std::iota(order.begin(), order.end(), Eigen::Index{0});
        const auto col = raw.col(t);
        std::stable_sort(order.begin(), order.end(),
                         [&](Eigen::Index a, Eigen::Index b) { return col(a) > col(b); });
        Eigen::VectorXd w(h);
        for (Eigen::Index i = 0; i < h;) {
          Eigen::Index j = i + 1;
          while (j < h && col(order[static_cast<std::size_t>(j)]) == col(order[static_cast<std::size_t>(i)])) ++j;
          const double shared = by_rank.segment(i, j - i).mean();
          for (Eigen::Index k = i; k < j; ++k) w(order[static_cast<std::size_t>(k)]) = shared;
          i = j;
        }
        raw.col(t) = w;
      }
      break;
    }
  }
  if (!raw.allFinite()) return Result::failure("non-finite weight after the reward transform");
  if (!(raw.sum() > 0.0)) return Result::failure("all weights are zero");
  q = std::move(raw);
  return Result::success();
}

namespace {
std::vector<const Rollout*> best_of(const std::vector<Rollout>& kept,
                                    const std::vector<const Rollout*>& batch, int k) {
  std::vector<const Rollout*> all;
  all.reserve(kept.size() + batch.size());
  for (const Rollout& r : kept) all.push_back(&r);
  all.insert(all.end(), batch.begin(), batch.end());
  // Stable: among equal returns the older rollout (memory first) wins, deterministically.
  std::stable_sort(all.begin(), all.end(), [](const Rollout* a, const Rollout* b) {
    return a->total_return() > b->total_return();
  });
  if (static_cast<int>(all.size()) > k) all.resize(static_cast<std::size_t>(k));
  return all;
}
}  // namespace

std::vector<const Rollout*> EliteMemory::select(const std::vector<const Rollout*>& batch) const {
  if (best_k_ <= 0) return batch;
  return best_of(kept_, batch, best_k_);
}

void EliteMemory::commit(const std::vector<const Rollout*>& batch) {
  if (best_k_ <= 0) return;
  std::vector<Rollout> next;
  for (const Rollout* r : best_of(kept_, batch, best_k_)) next.push_back(*r);
  kept_ = std::move(next);
}

}  // namespace lsps::learner
