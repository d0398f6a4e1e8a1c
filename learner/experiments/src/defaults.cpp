// The settings the committed Fig. 3/4 results were produced with (docs/results/README.md explains each).
#include "lsps/learner/experiments/figures.hpp"

namespace lsps::learner::experiments {

ArmConfig default_fig3_config() {
  ArmConfig c;
  c.links = 20;
  c.steps = 50;
  c.features = 19;
  c.feature_width = 0.0;  // centre spacing
  c.iterations = 500;
  c.seeds = 10;
  c.threads = 2;
  AlgorithmSettings& s = c.algorithm;
  s.latent = 5;
  s.rollouts = 30;
  s.initial_sigma = 0.1;       // rad, per entry of E (and CMA-ES σ0, static PoWER σ): one scale for all
  s.power_static_sigma = 0.1;
  s.w_scale = 0.1;             // W_ij ~ N(0, 0.1²): latent exploration of the same order as E's
  s.cmaes_sigma0 = 0.1;
  s.cmaes_lambda = 30;         // cmaes_lambda: the paper's 30 rollouts per iteration (cmaes: Hansen's λ)
  s.power_best_k = 0;          // power_adaptive: importance sampling off (see docs/results)
  s.variance_floor = 1e-4;     // σ_j >= 0.01 rad: without it the adaptive variances collapse
  s.variance_ceiling = 1.0;
  s.weighting.mode = learner::WeightMode::kRewardToGo;
  s.weighting.transform = learner::RewardTransform::kExponential;
  s.weighting.beta = 5.0;
  s.weighting.importance_best_k = 0;
  return c;
}

ArmConfig default_fig4_config() {
  ArmConfig c = default_fig3_config();
  c.links = 12;
  return c;
}

}  // namespace lsps::learner::experiments
