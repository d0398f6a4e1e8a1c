#include <cmath>
#include <stdexcept>

#include "lsps/apps/rig.hpp"

#ifdef LSPS_APPS_HAVE_NAO
#include "lsps/sim/nao_joints.hpp"
#endif

namespace lsps::apps {

int task_joints(const Settings& s) { return s.run.task == "arm-ik" ? s.arm.joints : 25; }

int task_steps(const Settings& s) {
  if (s.run.task == "arm-ik") return s.arm.steps;
  return static_cast<int>(std::lround(s.nao.episode_s * s.rt.control_rate_hz));
}

int hold_steps(const Settings& s) { return static_cast<int>(std::lround(s.nao.hold_s * s.rt.control_rate_hz)); }

int policy_latent(const Settings& s) { return s.run.algorithm.rfind("peppcer", 0) == 0 ? s.policy.latent : 0; }

Eigen::MatrixXd initial_synergies(const Settings& s) {
  if (s.policy.initial_synergy == "none") return Eigen::MatrixXd(task_joints(s), 0);
#ifdef LSPS_APPS_HAVE_NAO
  if (s.policy.initial_synergy == "lateral-sway" && s.run.task == "nao-stand")
    return Eigen::Map<const Eigen::VectorXd>(sim::kLateralSway.data(), sim::kNaoJoints);
#endif
  throw SettingsError("setting policy.initial_synergy = " + s.policy.initial_synergy +
                      " is not available for task " + s.run.task + " in this build");
}

std::unique_ptr<run::ExecutorModel> base_executor_model(const Settings& s) {
  try {
    return run::make_executor_model(task_joints(s), s.policy.features, policy_latent(s), task_steps(s),
                                    s.policy.feature_width, 1.0 / s.rt.control_rate_hz);
  } catch (const std::invalid_argument& e) {
    throw SettingsError("task " + s.run.task + ": " + e.what());
  }
}

learner::TaskShape task_shape(const Settings& s) {
  // arm-ik: the stretched-out arm (angles 0); nao-stand: increments 0 = hold StandInit.
  return run::task_shape_of(*base_executor_model(s), s.run.task);
}

Rig make_rig(const Settings& s) {
  if (s.run.task == "arm-ik") return make_arm_rig(s);
#ifdef LSPS_APPS_HAVE_NAO
  if (s.run.task == "nao-stand" && s.run.backend == "sim") return make_nao_sim_rig(s);
  if (s.run.task == "nao-stand" && s.run.backend == "can") return make_nao_can_rig(s);
#endif
  throw SettingsError("task " + s.run.task + " with backend " + s.run.backend + " is not available in this build");
}

}  // namespace lsps::apps
