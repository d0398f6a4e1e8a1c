// Compliant ground contact for the NAO (internal; includes Simbody, compile with -UNDEBUG).
//
// Why a custom force instead of Simbody's ContactTrackerSubsystem + CompliantContactSubsystem:
// the plant has a fixed set of sphere-vs-plane contacts (sole corners plus a few "fall" spheres),
// so no broad-phase tracking is needed, and the Stribeck friction of CompliantContactSubsystem is
// a viscous law below its transition velocity (creep under load, and a stiff damper that forces
// small steps). Here the normal force is the same Hertz/Hunt–Crossley law as Simbody's
// (F = k·d^1.5·(1 + 1.5·c·ḋ), k = 4/3·E·√r), and friction is an elasto-plastic "bristle": a
// tangential spring to an anchor on the ground, capped by the Coulomb cone, the anchor sliding
// when the cap is reached. That sticks without creep and is stable with a fixed 1 ms step.
#pragma once

#include <Simbody.h>

#include "servo_force.hpp"  // ImplicitMatrix

#include <vector>

namespace lsps::sim::detail {

struct ContactParams {
  double plane_modulus_Pa = 5.0e6;     // effective Hertz modulus E* (Simbody: E=1e7 on both sides)
  double dissipation_s_per_m = 2.0;    // Hunt–Crossley c
  double friction_coefficient = 0.9;   // Coulomb μ (carpet-like; not a sourced value)
  double tangential_stiffness_N_per_m = 2.0e4;  // bristle spring per contact point
  double tangential_damping_N_s_per_m = 30.0;   // bristle damper per contact point
};

enum class ContactGroup : int { kLeftSole = 0, kRightSole = 1, kBody = 2 };

struct ContactSphere {
  SimTK::MobilizedBodyIndex body;
  SimTK::Vec3 center_in_body;
  double radius_m = 0.01;
  ContactGroup group = ContactGroup::kBody;
};

// Per-point result, for sensors.
struct ContactPointForce {
  SimTK::Vec3 force_in_ground{0.0};
  SimTK::Vec3 point_in_ground{0.0};
  SimTK::Vec3 lever_in_ground{0.0};  // from the body's origin to the point of application (touching only)
  bool touching = false;
};

class GroundContactForce : public SimTK::Force::Custom::Implementation {
 public:
  GroundContactForce(const SimTK::SimbodyMatterSubsystem& matter, ContactParams params);

  void add_sphere(const ContactSphere& sphere);

  // The chain of mobilities that moves a sphere's body: the torso's free joint (6 u's from
  // free_u0: ω then v, both in ground) and the pins between torso and body (u index and the pin
  // axis in the pin's child body). Needed for the implicit contact terms.
  struct PinOnPath {
    int u = -1;
    SimTK::MobilizedBodyIndex body;
    SimTK::Vec3 axis_in_body;
  };
  void set_path(std::size_t sphere, int free_u0, SimTK::MobilizedBodyIndex free_body,
                std::vector<PinOnPath> pins);
  // Adds J^T·k·J and J^T·c·J of every touching sphere (normal Hertz stiffness and Hunt–Crossley
  // damping; tangential bristle spring and damper while sticking), J the sphere bottom's velocity
  // Jacobian. With these the stepper is linearly implicit in the contact too.
  void add_implicit_terms(const SimTK::State& state, ImplicitMatrix& D, ImplicitMatrix& K) const;
  const std::vector<ContactSphere>& spheres() const { return spheres_; }

  // Forces for the current state and anchors (Velocity stage needed).
  void evaluate(const SimTK::State& state, std::vector<ContactPointForce>& out) const;

  // Called once after every integration step: slides anchors that left the friction cone and
  // forgets anchors of points that lost contact.
  void update_anchors(const SimTK::State& state);
  void clear_anchors();

  struct Anchor {
    bool valid = false;
    double x = 0.0, y = 0.0;
  };
  const std::vector<Anchor>& anchors() const { return anchors_; }
  void set_anchors(const std::vector<Anchor>& a) { anchors_ = a; }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  ContactParams params_;
  std::vector<ContactSphere> spheres_;
  std::vector<Anchor> anchors_;
  struct Path {
    int free_u0 = -1;
    SimTK::MobilizedBodyIndex free_body;
    std::vector<PinOnPath> pins;
  };
  std::vector<Path> paths_;
};

}  // namespace lsps::sim::detail
