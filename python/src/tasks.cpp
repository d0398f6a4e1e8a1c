// The planar arm of the paper's Fig. 3 / Fig. 4 (sim/arm): forward kinematics and the
// circle-tracking rewards, for driving the task from a script with NumPy.
#include <cmath>

#include "bindings.hpp"
#include "lsps/sim/circle_tracking.hpp"
#include "lsps/sim/planar_arm.hpp"

namespace lsps::python {
namespace {

// D_t of a trajectory, after checking it is D x T (the message names the Python method).
Eigen::VectorXd checked_distances(const sim::CircleTracking& c, const Eigen::Ref<const Eigen::MatrixXd>& angles_rad,
                                  const char* method) {
  if (angles_rad.rows() != c.arm().joints() || angles_rad.cols() != c.steps())
    throw py::value_error(std::string(method) + ": angles must be D x T = " + std::to_string(c.arm().joints()) + " x " +
                          std::to_string(c.steps()) + " (column t = a_t), got " + std::to_string(angles_rad.rows()) +
                          " x " + std::to_string(angles_rad.cols()));
  Eigen::VectorXd d(c.steps());
  c.distances(angles_rad, d);
  return d;
}

}  // namespace

void bind_tasks(py::module_& m) {
  py::class_<sim::PlanarArm>(m, "PlanarArm",
                             "A planar arm of d revolute joints with links of length 1/d, base at the origin; "
                             "each angle is relative to the previous link (paper Sec. V-A).")
      .def(py::init<int>(), py::arg("joints"))
      .def_property_readonly("joints", &sim::PlanarArm::joints, "d, the number of joints")
      .def_property_readonly("link_length_m", &sim::PlanarArm::link_length_m, "1/d [m]")
      .def(
          "end_effector_m",
          [](const sim::PlanarArm& a, const Eigen::Ref<const Eigen::VectorXd>& q_rad) {
            if (q_rad.size() != a.joints())
              throw py::value_error("end_effector_m: q has " + std::to_string(q_rad.size()) + " angles, the arm has " +
                                    std::to_string(a.joints()) + " joints");
            return Eigen::Vector2d(a.end_effector_m(q_rad));
          },
          py::arg("q_rad"), "The end effector's (x, y) in metres for joint angles q (rad).");

  py::class_<sim::CircleTracking>(m, "CircleTracking",
                                  "The circle-tracking task of Fig. 3 / 4: the target goes once around the circle "
                                  "(centre (0.4, 0.3), radius 0.2) over T steps; r_t = exp(-D_t), D_t the "
                                  "end-effector-to-target distance (eq. 24); a policy's metric is sum_t D_t.")
      .def(py::init([](int joints, int steps, double centre_x_m, double centre_y_m, double radius_m) {
             sim::CircleSettings s;
             s.steps = steps;
             s.centre_x_m = centre_x_m;
             s.centre_y_m = centre_y_m;
             s.radius_m = radius_m;
             return sim::CircleTracking(sim::PlanarArm(joints), s);
           }),
           py::arg("joints") = 20, py::arg("steps") = 50, py::arg("centre_x_m") = 0.4, py::arg("centre_y_m") = 0.3,
           py::arg("radius_m") = 0.2)
      .def_property_readonly("steps", &sim::CircleTracking::steps, "T, the steps of one revolution")
      .def_property_readonly("arm", &sim::CircleTracking::arm, "The arm (PlanarArm)")
      .def("target_m", [](const sim::CircleTracking& c, int t) { return Eigen::Vector2d(c.target_m(t)); },
           py::arg("t"), "The target at step t = 0..T-1.")
      .def(
          "distances_m",
          [](const sim::CircleTracking& c, const Eigen::Ref<const Eigen::MatrixXd>& angles_rad) {
            return checked_distances(c, angles_rad, "distances_m");
          },
          py::arg("angles_rad"), "D_t for a joint-angle trajectory (D x T, column t = a_t).")
      .def(
          "rewards",
          [](const sim::CircleTracking& c, const Eigen::Ref<const Eigen::MatrixXd>& angles_rad) {
            Eigen::VectorXd d = checked_distances(c, angles_rad, "rewards");
            for (Eigen::Index t = 0; t < d.size(); ++t) d[t] = sim::CircleTracking::reward(d[t]);
            return d;
          },
          py::arg("angles_rad"), "r_t = exp(-D_t) for a joint-angle trajectory (D x T).")
      .def_static("reward", &sim::CircleTracking::reward, py::arg("distance_m"), "r = exp(-D).");
}

}  // namespace lsps::python
