// CMA-ES as a Learner over x = vec(Θ) (column-major D × P): propose() hands out the λ candidates of
// the current generation one by one (as Θ with Z = 0, E = 0); update() takes exactly λ completed
// rollouts, fitness = −return, and matches each to its Θ.
#pragma once

#include "lsps/learner/cmaes.hpp"
#include "lsps/learner/learner.hpp"

namespace lsps::learner {

class CmaesLearner final : public Learner {
 public:
  CmaesLearner(const Eigen::MatrixXd& initial_theta, CmaesOptions options);

  Result propose(rt::Rng& rng, EpisodeParams& out) override;
  Result update(const RolloutBatch& batch) override;
  Eigen::MatrixXd mean_theta() const override;
  int rollouts_per_update() const override { return cmaes_.lambda(); }
  std::string name() const override;
  std::uint64_t version() const override { return cmaes_.generation(); }
  const Cmaes& cmaes() const { return cmaes_; }

 private:
  Eigen::Index rows_, cols_;
  Cmaes cmaes_;
  Eigen::MatrixXd pending_;  // candidates of this generation not yet proposed
  Eigen::Index next_candidate_ = 0;
  std::uint64_t next_episode_id_ = 1;
};

}  // namespace lsps::learner
