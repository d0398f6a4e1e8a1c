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

// Runs the learner for `iterations` iterations of `rollouts_per_iteration` episodes each (0: the
// learner's own batch size). Returns the metric of the noise-free mean policy before the first
// update and after each iteration (iterations + 1 values). A learner whose batch differs from the
// iteration's budget (CMA-ES with Hansen's default λ) is compared at equal rollouts: value i is
// its mean policy after the last update completed within i · rollouts_per_iteration rollouts.
// Throws std::runtime_error with the learner's message if a propose or update fails.
std::vector<double> run_arm_learning(learner::Learner& learner, const sim::CircleTracking& task,
                                     const Eigen::MatrixXd& features, rt::Rng& rng, int iterations,
                                     int rollouts_per_iteration = 0);

}  // namespace lsps::apps::experiments
