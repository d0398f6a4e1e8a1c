// What a task tells the learner: its sizes, the features Φ (P × T) and the initial mean M (D × P).
// Built by whoever composes a run (our rigs, or a user's own robot and task) from the executor's
// model, so the learner and the RT side agree on Φ by construction.
#pragma once

#include <Eigen/Core>
#include <string>

namespace lsps::learner {

struct TaskShape {
  std::string task;  // its name, written into policy files (a policy of another task is refused)
  int joints = 0;
  int features = 0;
  int steps = 0;
  Eigen::MatrixXd features_pt;   // P × T
  Eigen::MatrixXd initial_mean;  // D × P
};

}  // namespace lsps::learner
