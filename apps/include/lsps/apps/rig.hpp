// The composition of rigs from the command's settings: which task (sim/) on which backend (a
// simulated plant of sim/, or SocketCAN of hal/). Each rig is a run::Rig — the same thing a user's
// own robot and task are — so `lsps train` is run::train on one of these.
#pragma once

#include <functional>
#include <memory>

#include "lsps/apps/settings.hpp"
#include "lsps/learner/task_shape.hpp"
#include "lsps/run/rig.hpp"

namespace lsps::apps {

using run::Rig;
using RigFactory = std::function<Rig(const Settings&)>;

// The rig the settings name (task × backend). Throws SettingsError when the combination is not
// available in this build, std::runtime_error when the backend cannot start.
Rig make_rig(const Settings& s);

// The learner's view of the task the settings name (sizes, features, initial mean), without
// starting any backend: the rigs build theirs with it, and `lsps update` needs nothing more.
learner::TaskShape task_shape(const Settings& s);
// The executor's model for the settings (sizes, features, period); the rigs set the action mode,
// limits and the start posture.
std::unique_ptr<run::ExecutorModel> base_executor_model(const Settings& s);
int task_joints(const Settings& s);
int task_steps(const Settings& s);
// nao.hold_s in control periods (rt::ExecutorModel::hold_steps), converted as task_steps converts nao.episode_s.
int hold_steps(const Settings& s);
int policy_latent(const Settings& s);  // N for PePPcEr, 0 for the others
// policy.initial_synergy as directions (joints × k; 0 columns for "none"), for
// learner::with_initial_synergies.
Eigen::MatrixXd initial_synergies(const Settings& s);

Rig make_arm_rig(const Settings& s);      // arm-ik on sim (kinematic arm) or can
Rig make_nao_sim_rig(const Settings& s);  // nao-stand on the Simbody plant (sim::PlantBus)
Rig make_nao_can_rig(const Settings& s);  // nao-stand over SocketCAN (lsps-drive-emu --plant nao)

}  // namespace lsps::apps
