#include <cmath>

#include "lsps/apps/rig.hpp"
#include "lsps/learner/rt_bridge.hpp"
#ifdef LSPS_APPS_HAVE_NAO
#include "lsps/apps/nao_rig.hpp"
#endif

namespace lsps::apps {

TaskRig::~TaskRig() {
  // The bus and the task may refer to the plant in keepalive: destroy them first.
  task.reset();
  bus.reset();
  keepalive.reset();
}

int task_joints(const Settings& s) { return s.run.task == "arm-ik" ? s.arm.joints : 25; }

int task_steps(const Settings& s) {
  if (s.run.task == "arm-ik") return s.arm.steps;
  return static_cast<int>(std::lround(s.nao.episode_s * s.rt.control_rate_hz));
}

int policy_latent(const Settings& s) {
  return s.run.algorithm.rfind("peppcer", 0) == 0 ? s.policy.latent : 0;
}

std::unique_ptr<rt::ExecutorModel<Cap>> base_executor_model(const Settings& s) {
  auto model = std::make_unique<rt::ExecutorModel<Cap>>();
  rt::FeatureSettings fs;
  fs.features = s.policy.features;
  fs.steps = task_steps(s);
  fs.width = s.policy.feature_width;
  const rt::Status st = model->init({task_joints(s), s.policy.features, policy_latent(s)}, fs,
                                    1.0 / s.rt.control_rate_hz);
  if (!rt::ok(st))
    throw SettingsError("task " + s.run.task + ": the executor cannot take these sizes (" + rt::to_string(st) +
                        "; at most 32 joints, 32 features, 12 latent, 512 steps)");
  return model;
}

TaskShape task_shape(const Settings& s) {
  const auto model = base_executor_model(s);
  TaskShape shape;
  shape.task = s.run.task;
  shape.joints = task_joints(s);
  shape.features = s.policy.features;
  shape.steps = task_steps(s);
  shape.features_pt = learner::feature_matrix(model->features);
  // arm-ik: the stretched-out arm (angles 0); nao-stand: increments 0 = hold StandInit.
  shape.initial_mean = Eigen::MatrixXd::Zero(shape.joints, shape.features);
  return shape;
}

TaskRig make_rig(const Settings& s) {
  if (s.run.task == "arm-ik") return make_arm_rig(s);
#ifdef LSPS_APPS_HAVE_NAO
  if (s.run.task == "nao-stand" && s.run.backend == "sim") return make_nao_sim_rig(s);
#endif
#if defined(LSPS_APPS_HAVE_NAO) && defined(LSPS_APPS_HAVE_HAL)
  if (s.run.task == "nao-stand" && s.run.backend == "can") return make_nao_can_rig(s);
#endif
  throw SettingsError("task " + s.run.task + " with backend " + s.run.backend +
                      " is not available in this build");
}

}  // namespace lsps::apps
