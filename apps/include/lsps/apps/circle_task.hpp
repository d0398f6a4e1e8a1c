// The paper's inverse-kinematics task (sim::CircleTracking on the d-link planar arm: the tip
// tracks a circle) as the experiments' OfflineTask: wiring between sim/arm and
// learner/experiments, which may not include each other.
#pragma once

#include "lsps/learner/experiments/episode_runner.hpp"
#include "lsps/sim/circle_tracking.hpp"

namespace lsps::apps {

inline learner::experiments::OfflineTask circle_task(int links, int steps) {
  const auto task = std::make_shared<const sim::CircleTracking>(sim::PlanarArm(links),
                                                                sim::CircleSettings{0.4, 0.3, 0.2, steps});
  learner::experiments::OfflineTask t;
  t.steps = steps;
  t.rewards = [task](const Eigen::MatrixXd& angles, Eigen::VectorXd& rewards) {
    task->distances(angles, rewards);
    rewards = rewards.unaryExpr(&sim::CircleTracking::reward);
  };
  t.cost = [task](const Eigen::MatrixXd& angles) {
    Eigen::VectorXd d(task->steps());
    task->distances(angles, d);
    return d.sum();  // Σ_t D_t, the metric of Fig. 3 / Fig. 4
  };
  return t;
}

}  // namespace lsps::apps
