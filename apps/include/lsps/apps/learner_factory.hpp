// Builds the learner a run's settings ask for (learner/ owns every algorithm; this only maps the
// settings onto its options) and takes policy snapshots for the policy files.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "lsps/apps/policy_file.hpp"
#include "lsps/apps/settings.hpp"
#include "lsps/learner/learner.hpp"

namespace lsps::apps {

// What a task tells the learner: sizes, the features Φ (P × T) and the initial mean M (D × P).
struct TaskShape {
  std::string task;
  int joints = 0;
  int features = 0;
  int steps = 0;
  Eigen::MatrixXd features_pt;
  Eigen::MatrixXd initial_mean;
};

// `start`: continue from this policy (lsps update) instead of the settings' initial policy.
// Throws SettingsError / std::invalid_argument with a message.
std::unique_ptr<learner::Learner> make_learner(const Settings& s, const TaskShape& shape,
                                               const learner::LatentPolicy* start = nullptr);

// The learner's current policy as a policy file (CMA-ES: Θ's mean as M, no W, σ² = 0).
PolicyFile policy_snapshot(const learner::Learner& l, const Settings& s);

// True for the EM learners whose whole state is a policy file (offline update works for them).
bool is_reward_weighted(const std::string& algorithm);

}  // namespace lsps::apps
