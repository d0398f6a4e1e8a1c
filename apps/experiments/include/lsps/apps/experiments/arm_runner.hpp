// The offline arm runner: episodes of a Learner on the circle-tracking task, sampled with the same
// rt code the robot uses (rt::sample_episode inside the EM learners, rt::FeatureTable for φ_t).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lsps/learner/learner.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/sim/circle_tracking.hpp"

namespace lsps::apps::experiments {

// Σ_t D_t of Θ on the task (the paper's metric for Fig. 3/4), Φ as P × T.
double tracking_cost(const sim::CircleTracking& task, const Eigen::MatrixXd& features, const Eigen::MatrixXd& theta);

// What a run counted besides its curve.
struct ArmRunStats {
  int update_failures = 0;    // updates the learner refused (its policy stayed as it was)
  std::string first_failure;  // the first refusal's message
};

// Runs the learner for `iterations` iterations of `rollouts_per_iteration` episodes each (0: the
// learner's own batch size). Returns the metric of the noise-free mean policy before the first
// update and after each iteration (iterations + 1 values). A learner whose batch differs from the
// iteration's budget (CMA-ES with Hansen's default λ) is compared at equal rollouts: value i is
// its mean policy after the last update completed within i · rollouts_per_iteration rollouts.
// With `stats`, a failed update (e.g. a singular E-step at a tiny variance floor) keeps the
// previous policy, as in `lsps train`: it is counted there and the run goes on with the next
// batch. Throws std::runtime_error with the learner's message if a propose fails, or (without
// `stats`) an update.
std::vector<double> run_arm_learning(learner::Learner& learner, const sim::CircleTracking& task,
                                     const Eigen::MatrixXd& features, rt::Rng& rng, int iterations,
                                     int rollouts_per_iteration = 0, ArmRunStats* stats = nullptr);

}  // namespace lsps::apps::experiments
