// The offline arm runner: episodes of a Learner on the circle-tracking task, sampled with the same
// rt code the robot uses (rt::sample_episode inside the EM learners, rt::FeatureTable for φ_t).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lsps/learner/learner.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/sim/circle_tracking.hpp"

namespace lsps::apps::experiments {

// Σ_t D_t of Θ on the task (the paper's metric for Fig. 3/4), Φ as P × T.
double tracking_cost(const sim::CircleTracking& task, const Eigen::MatrixXd& features, const Eigen::MatrixXd& theta);

// Runs `iterations` updates of `rollouts_per_update` episodes each. Returns the metric of the
// noise-free mean policy before the first update and after each update (iterations + 1 values).
// Throws std::runtime_error with the learner's message if a propose or update fails.
std::vector<double> run_arm_learning(learner::Learner& learner, const sim::CircleTracking& task,
                                     const Eigen::MatrixXd& features, rt::Rng& rng, int iterations);

}  // namespace lsps::apps::experiments
