#include "lsps/sim/planar_arm.hpp"

#include <cmath>
#include <stdexcept>

namespace lsps::sim {

PlanarArm::PlanarArm(int joints) : joints_(joints), link_length_m_(joints > 0 ? 1.0 / joints : 0.0) {
  if (joints < 1) throw std::invalid_argument("PlanarArm: need at least one joint");
}

Eigen::Vector2d PlanarArm::end_effector_m(const Eigen::Ref<const Eigen::VectorXd>& q_rad) const {
  double angle = 0.0, x = 0.0, y = 0.0;
  for (Eigen::Index j = 0; j < q_rad.size() && j < joints_; ++j) {
    angle += q_rad(j);
    x += link_length_m_ * std::cos(angle);
    y += link_length_m_ * std::sin(angle);
  }
  return {x, y};
}

}  // namespace lsps::sim
