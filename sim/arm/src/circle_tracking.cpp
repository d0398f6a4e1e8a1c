#include "lsps/sim/circle_tracking.hpp"

#include <cmath>
#include <stdexcept>

namespace lsps::sim {

CircleTracking::CircleTracking(PlanarArm arm, CircleSettings settings)
    : arm_(arm), settings_(settings), targets_m_(2, settings.steps) {
  if (settings.steps < 1) throw std::invalid_argument("CircleTracking: need at least one step");
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  for (int t = 0; t < settings.steps; ++t) {
    const double phase = kTwoPi * t / settings.steps;
    targets_m_(0, t) = settings.centre_x_m + settings.radius_m * std::cos(phase);
    targets_m_(1, t) = settings.centre_y_m + settings.radius_m * std::sin(phase);
  }
}

Eigen::Vector2d CircleTracking::target_m(int t) const { return targets_m_.col(t); }

void CircleTracking::distances(const Eigen::Ref<const Eigen::MatrixXd>& angles_rad,
                               Eigen::Ref<Eigen::VectorXd> distances_m) const {
  if (angles_rad.rows() != arm_.joints() || angles_rad.cols() != settings_.steps ||
      distances_m.size() != settings_.steps)
    throw std::invalid_argument("CircleTracking: angles must be joints x steps");
  Eigen::MatrixXd tips_m(2, settings_.steps);
  arm_.end_effectors_m(angles_rad, tips_m);
  for (int t = 0; t < settings_.steps; ++t) distances_m(t) = (tips_m.col(t) - targets_m_.col(t)).norm();
}

double CircleTracking::reward(double distance_m) { return std::exp(-distance_m); }

}  // namespace lsps::sim
