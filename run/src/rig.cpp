#include "lsps/run/rig.hpp"

#include <stdexcept>

#include "lsps/learner/rt_bridge.hpp"

namespace lsps::run {

Rig::~Rig() {
  // The task and the bus may refer to the objects in keepalive: destroy them first.
  task.reset();
  bus.reset();
  keepalive.reset();
}

std::unique_ptr<ExecutorModel> make_executor_model(int joints, int features, int latent, int steps,
                                                   double feature_width, double period_s) {
  auto model = std::make_unique<ExecutorModel>();
  rt::FeatureSettings fs;
  fs.features = features;
  fs.steps = steps;
  fs.width = feature_width;
  const rt::Status st = model->init({joints, features, latent}, fs, period_s);
  if (!rt::ok(st))
    throw std::invalid_argument(std::string("the executor cannot take these sizes (") + rt::to_string(st) +
                                "; at most " + std::to_string(Cap::kMaxJoints) + " joints, " +
                                std::to_string(Cap::kMaxFeatures) + " features, " + std::to_string(Cap::kMaxLatent) +
                                " latent, " + std::to_string(Cap::kMaxSteps) + " steps)");
  return model;
}

learner::TaskShape task_shape_of(const ExecutorModel& model, const std::string& task_name) {
  learner::TaskShape shape;
  shape.task = task_name;
  shape.joints = model.size.joints;
  shape.features = model.size.features;
  shape.steps = model.features.steps();
  shape.features_pt = learner::feature_matrix(model.features);
  shape.initial_mean = Eigen::MatrixXd::Zero(shape.joints, shape.features);
  return shape;
}

void validate_rig(const Rig& rig) {
  if (!rig.model) throw std::invalid_argument("the rig has no executor model");
  if (!rig.task) throw std::invalid_argument("the rig has no task");
  if (const rt::Status st = rig.model->validate(); !rt::ok(st))
    throw std::invalid_argument(std::string("the executor model is invalid: ") + rt::to_string(st));
  const int d = rig.model->size.joints;
  if (rig.bus && rig.bus->joints() != d)
    throw std::invalid_argument("the bus serves " + std::to_string(rig.bus->joints()) + " joints, the task " +
                                std::to_string(d));
  if (rig.shape.joints != d || rig.shape.features != rig.model->size.features ||
      rig.shape.steps != rig.model->features.steps())
    throw std::invalid_argument("the task shape does not match the executor model (joints, features, steps)");
  if (rig.shape.initial_mean.rows() != d || rig.shape.initial_mean.cols() != rig.shape.features)
    throw std::invalid_argument("the initial mean must be joints x features");
  if (static_cast<int>(rig.metric_names.size()) > hal::kMaxMetrics)
    throw std::invalid_argument("at most " + std::to_string(hal::kMaxMetrics) + " task metrics");
}

}  // namespace lsps::run
