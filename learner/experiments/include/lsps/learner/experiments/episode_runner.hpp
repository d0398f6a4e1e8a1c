// The offline episode runner of the paper's experiments: episodes of a Learner on a task that
// scores a noise-free action trajectory a_t = Θ φ_t, sampled with the same rt code the robot uses
// (rt::sample_episode inside the EM learners, rt::FeatureTable for φ_t). The task is supplied as
// functions (the wiring adapts sim's planar arm, apps/include/lsps/apps/circle_task.hpp), so this
// library stays on the learner side: rt/ and learner/ only, never sim/.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "lsps/learner/learner.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::learner::experiments {

// One offline episodic task. `actions` is D × T (column t = a_t = Θ φ_t).
struct OfflineTask {
  int steps = 0;
  // r_t for t = 0..T−1 into `rewards` (size T).
  std::function<void(const Eigen::MatrixXd& actions, Eigen::VectorXd& rewards)> rewards;
  // The figure's metric of a trajectory (the paper's Σ_t D_t on the arm; lower is better).
  std::function<double(const Eigen::MatrixXd& actions)> cost;
};

// The metric of Θ: cost(Θ Φ), Φ as P × T.
double trajectory_cost(const OfflineTask& task, const Eigen::MatrixXd& features, const Eigen::MatrixXd& theta);

// What a run counted besides its curve.
struct RunStats {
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
std::vector<double> run_learning(learner::Learner& learner, const OfflineTask& task, const Eigen::MatrixXd& features,
                                 rt::Rng& rng, int iterations, int rollouts_per_iteration = 0,
                                 RunStats* stats = nullptr);

}  // namespace lsps::learner::experiments
