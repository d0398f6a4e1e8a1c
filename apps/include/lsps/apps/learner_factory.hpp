// Builds the learner a run's settings ask for (learner/ owns every algorithm; this only maps the
// settings onto its options).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "lsps/apps/settings.hpp"
#include "lsps/learner/em_steps.hpp"
#include "lsps/learner/learner.hpp"
#include "lsps/learner/task_shape.hpp"

namespace lsps::apps {



// `start`: continue from this policy (lsps update) instead of the settings' initial policy.
// Throws SettingsError / std::invalid_argument with a message.
std::unique_ptr<learner::Learner> make_learner(const Settings& s, const learner::TaskShape& shape,
                                               const learner::LatentPolicy* start = nullptr);

// True for the EM learners whose whole state is a policy file (offline update works for them).
bool is_reward_weighted(const std::string& algorithm);

}  // namespace lsps::apps
