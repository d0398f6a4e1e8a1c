// PoWER (Kober & Peters 2011) with parameter-space exploration Θ = M + E, E_jk ~ N(0, σ_j²): the
// mean step is eq. 19 (identical to PePPcEr's); the variance is static, or adapted per joint as the
// reward-weighted mean of the squared residuals (PePPcEr's diagonal variance step with W = 0, so
// the two differ only in the latent exploration).
#pragma once

#include "lsps/learner/reward_weighted.hpp"

namespace lsps::learner {

struct PowerOptions {
  RewardWeightedOptions common;
  bool adaptive_variance = false;  // false: σ² stays at its initial value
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

}  // namespace lsps::learner
