#include "ground_contact.hpp"

#include <cmath>

namespace lsps::sim::detail {

using SimTK::Vec3;

GroundContactForce::GroundContactForce(const SimTK::SimbodyMatterSubsystem& matter,
                                       ContactParams params)
    : matter_(matter), params_(params) {}

void GroundContactForce::add_sphere(const ContactSphere& sphere) {
  spheres_.push_back(sphere);
  anchors_.emplace_back();
  paths_.emplace_back();
}

void GroundContactForce::set_path(std::size_t sphere, int free_u0,
                                  SimTK::MobilizedBodyIndex free_body,
                                  std::vector<PinOnPath> pins) {
  paths_[sphere] = Path{free_u0, free_body, std::move(pins)};
}

namespace {

// The body poses one call reads, each looked up in the State once. A Simbody query
// (getMobilizedBody, getBodyTransform, ...) costs about 0.1 µs here (Debian's Simbody keeps its
// asserts, so every query does a dynamic_cast); a touching sole sphere needs about a dozen of
// them, and eight spheres touch when the robot stands. The transforms are Simbody's own cached
// values, so what is computed from them is bit for bit what the direct queries gave.
class BodyPoses {
 public:
  BodyPoses(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state)
      : matter_(matter), state_(state) {}
  const SimTK::Transform& operator()(SimTK::MobilizedBodyIndex b) {
    const int i = static_cast<int>(b);
    if (i >= kMaxBodies) return matter_.getMobilizedBody(b).getBodyTransform(state_);
    if (pose_[i] == nullptr) pose_[i] = &matter_.getMobilizedBody(b).getBodyTransform(state_);
    return *pose_[i];
  }
  // The velocity of a station of body b, in ground (what findStationVelocityInGround computes).
  Vec3 station_velocity(SimTK::MobilizedBodyIndex b, const Vec3& station_in_body) {
    const int i = static_cast<int>(b);
    if (i >= kMaxBodies) return matter_.getMobilizedBody(b).findStationVelocityInGround(state_, station_in_body);
    if (velocity_[i] == nullptr) velocity_[i] = &matter_.getMobilizedBody(b).getBodyVelocity(state_);
    const SimTK::SpatialVec& V_GB = *velocity_[i];
    return V_GB[1] + V_GB[0] % ((*this)(b).R() * station_in_body);
  }

 private:
  static constexpr int kMaxBodies = 64;
  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::State& state_;
  const SimTK::Transform* pose_[kMaxBodies] = {};
  const SimTK::SpatialVec* velocity_[kMaxBodies] = {};
};

}  // namespace

void GroundContactForce::add_implicit_terms(const SimTK::State& state, ImplicitMatrix& D,
                                            ImplicitMatrix& K) const {
  constexpr int kMaxPath = 16;
  BodyPoses pose(matter_, state);
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const ContactSphere& s = spheres_[i];
    const SimTK::Transform& X_GB = pose(s.body);
    const Vec3 center = X_GB * s.center_in_body;
    const double depth_m = s.radius_m - center[2];
    if (depth_m <= 0.0) continue;
    const Path& path = paths_[i];
    if (path.free_u0 < 0) continue;
    const Vec3 p = center - Vec3(0.0, 0.0, s.radius_m);  // bottom point, in ground

    // Velocity Jacobian columns of p: ω_k × (p − o) for each rotational mobility, e_k for the
    // torso's translation.
    int index[kMaxPath];
    Vec3 column[kMaxPath];
    int m = 0;
    const Vec3 torso_origin = pose(path.free_body).p();
    for (int k = 0; k < 3; ++k) {
      Vec3 e(0.0);
      e[k] = 1.0;
      index[m] = path.free_u0 + k;
      column[m++] = e % (p - torso_origin);
    }
    for (int k = 0; k < 3; ++k) {
      Vec3 e(0.0);
      e[k] = 1.0;
      index[m] = path.free_u0 + 3 + k;
      column[m++] = e;
    }
    for (const PinOnPath& pin : path.pins) {
      if (m >= kMaxPath) break;
      const SimTK::Transform& X_GP = pose(pin.body);
      const Vec3 axis = X_GP.R() * pin.axis_in_body;
      index[m] = pin.u;
      column[m++] = axis % (p - X_GP.p());
    }

    const double k_hertz = (4.0 / 3.0) * params_.plane_modulus_Pa * std::sqrt(s.radius_m);
    const double sqrt_d = std::sqrt(depth_m);
    const double k_n = 1.5 * k_hertz * sqrt_d;
    const double c_n = 1.5 * params_.dissipation_s_per_m * k_hertz * depth_m * sqrt_d;
    double k_t = 0.0, c_t = 0.0;
    {
      // Tangential terms only while the bristle sticks (a sliding force is capped: no stiffness).
      const Vec3 station = s.center_in_body + (~X_GB.R()) * Vec3(0.0, 0.0, -s.radius_m);
      const Vec3 v = pose.station_velocity(s.body, station);
      const Anchor& a = anchors_[i];
      double fx = -params_.tangential_damping_N_s_per_m * v[0];
      double fy = -params_.tangential_damping_N_s_per_m * v[1];
      if (a.valid) {
        fx -= params_.tangential_stiffness_N_per_m * (p[0] - a.x);
        fy -= params_.tangential_stiffness_N_per_m * (p[1] - a.y);
      }
      const double damping = std::max(0.0, 1.0 + 1.5 * params_.dissipation_s_per_m * (-v[2]));
      const double fn = k_hertz * depth_m * sqrt_d * damping;
      if (std::sqrt(fx * fx + fy * fy) <= params_.friction_coefficient * fn) {
        k_t = a.valid ? params_.tangential_stiffness_N_per_m : 0.0;
        c_t = params_.tangential_damping_N_s_per_m;
      }
    }
    // J^T diag(k_t, k_t, k_n) J and the same with the dampers: symmetric, so each pair once (the
    // (c, r) entry is the same product, bit for bit).
    for (int r = 0; r < m; ++r) {
      for (int c = r; c < m; ++c) {
        const double zz = column[r][2] * column[c][2];
        const double tt = column[r][0] * column[c][0] + column[r][1] * column[c][1];
        const double k = k_n * zz + k_t * tt;
        const double d = c_n * zz + c_t * tt;
        K(index[r], index[c]) += k;
        D(index[r], index[c]) += d;
        if (c != r) {
          K(index[c], index[r]) += k;
          D(index[c], index[r]) += d;
        }
      }
    }
  }
}

void GroundContactForce::clear_anchors() {
  for (auto& a : anchors_) a = Anchor{};
}

void GroundContactForce::evaluate(const SimTK::State& state,
                                  std::vector<ContactPointForce>& out) const {
  out.resize(spheres_.size());
  BodyPoses pose(matter_, state);
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const ContactSphere& s = spheres_[i];
    const SimTK::Transform& X_GB = pose(s.body);
    const Vec3 center = X_GB * s.center_in_body;
    const double depth_m = s.radius_m - center[2];
    ContactPointForce& f = out[i];
    f.point_in_ground = center - Vec3(0.0, 0.0, s.radius_m);
    if (depth_m <= 0.0) {
      f.force_in_ground = Vec3(0.0);
      f.touching = false;
      continue;
    }
    const Vec3 station = s.center_in_body + (~X_GB.R()) * Vec3(0.0, 0.0, -s.radius_m);
    const Vec3 v = pose.station_velocity(s.body, station);
    f.lever_in_ground = X_GB.R() * station;
    // Hunt–Crossley on a Hertz sphere: k = 4/3 E* sqrt(r); the damping factor is clamped at zero so
    // a fast separation never pulls the body down.
    const double k = (4.0 / 3.0) * params_.plane_modulus_Pa * std::sqrt(s.radius_m);
    const double depth_rate = -v[2];
    const double damping = std::max(0.0, 1.0 + 1.5 * params_.dissipation_s_per_m * depth_rate);
    const double fn = k * depth_m * std::sqrt(depth_m) * damping;

    double fx = -params_.tangential_damping_N_s_per_m * v[0];
    double fy = -params_.tangential_damping_N_s_per_m * v[1];
    const Anchor& a = anchors_[i];
    if (a.valid) {
      fx -= params_.tangential_stiffness_N_per_m * (f.point_in_ground[0] - a.x);
      fy -= params_.tangential_stiffness_N_per_m * (f.point_in_ground[1] - a.y);
    }
    const double ft = std::sqrt(fx * fx + fy * fy);
    const double cap = params_.friction_coefficient * fn;
    if (ft > cap && ft > 0.0) {
      fx *= cap / ft;
      fy *= cap / ft;
    }
    f.force_in_ground = Vec3(fx, fy, fn);
    f.touching = true;
  }
}

void GroundContactForce::calcForce(const SimTK::State& state,
                                   SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                                   SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const {
  // thread_local scratch: one System per thread, and calcForce is const.
  thread_local std::vector<ContactPointForce> forces;
  evaluate(state, forces);
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    if (!forces[i].touching) continue;
    // MobilizedBody::applyForceToBodyPoint at the sphere's lowest point, its lever from evaluate.
    const Vec3& f = forces[i].force_in_ground;
    body_forces[spheres_[i].body] += SimTK::SpatialVec(forces[i].lever_in_ground % f, f);
  }
}

void GroundContactForce::update_anchors(const SimTK::State& state) {
  const double k_t = params_.tangential_stiffness_N_per_m;
  BodyPoses pose(matter_, state);
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const ContactSphere& s = spheres_[i];
    const Vec3 center = pose(s.body) * s.center_in_body;
    const double depth_m = s.radius_m - center[2];
    Anchor& a = anchors_[i];
    if (depth_m <= 0.0) {
      a.valid = false;
      continue;
    }
    if (!a.valid) {
      a = Anchor{true, center[0], center[1]};
      continue;
    }
    // Elastic normal force only (the cone for sliding the anchor).
    const double k = (4.0 / 3.0) * params_.plane_modulus_Pa * std::sqrt(s.radius_m);
    const double cap = params_.friction_coefficient * k * depth_m * std::sqrt(depth_m);
    const double dx = center[0] - a.x;
    const double dy = center[1] - a.y;
    const double stretch = std::sqrt(dx * dx + dy * dy);
    if (k_t * stretch > cap && stretch > 0.0) {
      const double keep = cap / (k_t * stretch);
      a.x = center[0] - dx * keep;
      a.y = center[1] - dy * keep;
    }
  }
}

}  // namespace lsps::sim::detail
