// Builds the Simbody NAO H25 from the reference tables (conventions: sim/data/nao/nao_h25_geometry.md §0).
//
// Model reduction: the Hand joints and the 2e-6 kg gripper/finger dummies are dropped (the hand mass
// lives in l_wrist / r_wrist, so the wrist bodies carry it); every other link is its own body because
// no other joint is fixed. 24 pins (23 motors; RHipYawPitch is coupled to LHipYawPitch by a
// stiff gear coupling, see below), a free-floating torso: 30 mobilities, no constraint.
#include <cmath>
#include <stdexcept>

#include "nao_system.hpp"

namespace lsps::sim::detail {

using namespace SimTK;

namespace {

Vec3 to_vec3(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }

void decorate(MobilizedBody& mb, const std::string& link) {
  const Vec3 grey(0.85, 0.85, 0.85), dark(0.25, 0.25, 0.3), orange(1.0, 0.55, 0.1);
  // Coarse shapes after Aldebaran's collision primitives (geometry.md §7).
  if (link == "torso") {
    mb.addBodyDecoration(Vec3(0.0019, 0, 0.056), DecorativeSphere(0.0642).setColor(grey));
    mb.addBodyDecoration(Vec3(-0.01, 0, 0), DecorativeSphere(0.06).setColor(grey));
    mb.addBodyDecoration(Vec3(-0.03, 0, -0.06), DecorativeSphere(0.04).setColor(dark));
  } else if (link == "Head") {
    mb.addBodyDecoration(Vec3(0, 0, 0.053), DecorativeSphere(0.06).setColor(grey));
    mb.addBodyDecoration(Vec3(0.05, 0.02, 0.06), DecorativeSphere(0.012).setColor(orange));
    mb.addBodyDecoration(Vec3(0.05, -0.02, 0.06), DecorativeSphere(0.012).setColor(orange));
  } else if (link == "LThigh" || link == "RThigh") {
    // DecorativeCylinder's axis is its y: turn it onto the link's z (the leg's length).
    mb.addBodyDecoration(Transform(Rotation(Pi / 2, XAxis), Vec3(0.002, 0, -0.05)),
                         DecorativeCylinder(0.035, 0.05).setColor(grey));
  } else if (link == "LTibia" || link == "RTibia") {
    mb.addBodyDecoration(Transform(Rotation(Pi / 2, XAxis), Vec3(-0.004, 0, -0.055)),
                         DecorativeCylinder(0.032, 0.05).setColor(grey));
  } else if (link == "l_ankle" || link == "r_ankle") {
    mb.addBodyDecoration(Vec3(0.025, link[0] == 'l' ? 0.0056 : -0.0056, -0.035),
                         DecorativeBrick(Vec3(0.075, 0.044, 0.01)).setColor(dark));
  } else if (link == "LBicep" || link == "RBicep") {
    mb.addBodyDecoration(Transform(Rotation(-Pi / 2, ZAxis), Vec3(0.05, 0, 0)),
                         DecorativeCylinder(0.025, 0.045).setColor(grey));
  } else if (link == "LForeArm" || link == "RForeArm") {
    mb.addBodyDecoration(Transform(Rotation(-Pi / 2, ZAxis), Vec3(0.03, 0, 0)),
                         DecorativeCylinder(0.022, 0.03).setColor(grey));
  } else if (link == "l_wrist" || link == "r_wrist") {
    mb.addBodyDecoration(Vec3(0.045, 0, -0.005), DecorativeSphere(0.025).setColor(dark));
  }
}

}  // namespace

NaoSystem::NaoSystem(const NaoPlantConfig& cfg, NaoReferenceData reference)
    : config(cfg), data(std::move(reference)), matter(system), forces(system),
      gravity(forces, matter, -ZAxis, 9.81) {}

void NaoSystem::build() {
  // Bodies.
  auto body_of = [&](const std::string& link) {
    const NaoLinkRow& row = data.link(link);
    const Vec3 com = to_vec3(row.com_m);
    const auto& I = row.inertia_kg_m2;
    // The table gives the inertia about the CoM; MassProperties wants it about the body origin.
    const Inertia about_com(I[0], I[1], I[2], I[3], I[4], I[5]);
    return Body::Rigid(MassProperties(row.mass_kg, com, about_com.shiftFromMassCenter(com, row.mass_kg)));
  };

  Body::Rigid torso_body = body_of("torso");
  MobilizedBody::Free torso_mb(matter.Ground(), Transform(), torso_body, Transform());
  decorate(torso_mb, "torso");
  link_body["torso"] = torso_mb;
  torso = torso_mb.getMobilizedBodyIndex();

  // Joint name -> mobilized body, in table order (parents come before children in the table).
  std::map<std::string, MobilizedBodyIndex> pin_of_joint;
  for (const NaoJointRow& j : data.joints) {
    if (j.name == "LHand" || j.name == "RHand") continue;  // dropped: hand mass is in the wrist
    const auto parent = link_body.find(j.parent_link);
    if (parent == link_body.end())
      throw std::runtime_error("NAO joint " + j.name + ": parent link " + j.parent_link +
                               " not built yet");
    // A Pin turns about its frames' common z; align z with the joint axis in both frames so that
    // the child link frame is parallel to the parent's at q = 0 (the tables' convention).
    const Rotation R_axis(UnitVec3(to_vec3(j.axis)), ZAxis);
    MobilizedBody::Pin pin(parent->second, Transform(R_axis, to_vec3(j.origin_m)),
                           body_of(j.child_link), Transform(R_axis, Vec3(0)));
    decorate(pin, j.child_link);
    link_body[j.child_link] = pin;
    pin_of_joint[j.name] = pin.getMobilizedBodyIndex();
    pin_axis[pin.getMobilizedBodyIndex()] = UnitVec3(to_vec3(j.axis)).asVec3();
  }

  head = link_body.at("Head").getMobilizedBodyIndex();
  left_foot = link_body.at("l_ankle").getMobilizedBodyIndex();
  right_foot = link_body.at("r_ankle").getMobilizedBodyIndex();
  left_wrist = link_body.at("l_wrist").getMobilizedBodyIndex();
  right_wrist = link_body.at("r_wrist").getMobilizedBodyIndex();
  right_hip_yaw_pitch = pin_of_joint.at("RHipYawPitch");

  // Servos on the 23 motors (state indices filled in below, once the state layout exists).
  servo = new ServoForce();
  for (int jb = 0; jb < kNaoJoints; ++jb) {
    const NaoJointRow& row = data.joint(kNaoJointNames[jb]);
    lower_rad[jb] = row.lower_rad;
    upper_rad[jb] = row.upper_rad;
    max_torque_Nm[jb] = row.max_torque_Nm;
    max_velocity_rad_s[jb] = row.max_velocity_rad_s;
    if (!is_hand(jb)) joint_body[jb] = pin_of_joint.at(kNaoJointNames[jb]);
  }
  Force::Custom(forces, servo);

  // Ground contact: 4 spheres per sole at the bounding-box corners pulled in by sole_inset_m, the
  // sphere bottoms on the sole plane; plus a few spheres on the body for falls (head, torso, knees,
  // hands: Aldebaran's collision primitives, geometry.md §7).
  ContactParams params;
  params.plane_modulus_Pa = config.contact.plane_modulus_Pa;
  params.dissipation_s_per_m = config.contact.dissipation_s_per_m;
  params.friction_coefficient = config.contact.friction_coefficient;
  params.tangential_stiffness_N_per_m = config.contact.tangential_stiffness_N_per_m;
  params.tangential_damping_N_s_per_m = config.contact.tangential_damping_N_s_per_m;
  contact = new GroundContactForce(matter, params);
  const double r = config.contact.sole_sphere_radius_m;
  const double inset = config.contact.sole_inset_m;
  for (char side : {'L', 'R'}) {
    const MobilizedBodyIndex foot = side == 'L' ? left_foot : right_foot;
    const ContactGroup group = side == 'L' ? ContactGroup::kLeftSole : ContactGroup::kRightSole;
    for (const char* corner : {"bbox_front_outer", "bbox_front_inner", "bbox_rear_outer",
                               "bbox_rear_inner"}) {
      const auto& p = data.foot_point(side, corner).position_m;
      const double x = p[0] - std::copysign(inset, p[0] - 0.025);
      const double y = p[1] - std::copysign(inset, p[1]);
      contact->add_sphere(ContactSphere{foot, Vec3(x, y, p[2] + r), r, group});
    }
  }
  auto body_sphere = [&](const std::string& link, Vec3 c, double radius) {
    contact->add_sphere(ContactSphere{link_body.at(link).getMobilizedBodyIndex(), c, radius,
                                      ContactGroup::kBody});
  };
  body_sphere("Head", Vec3(0, 0, 0.053), 0.06);
  body_sphere("torso", Vec3(0.0019, 0, 0.056), 0.0642);
  body_sphere("torso", Vec3(-0.03, 0, -0.06), 0.04);
  body_sphere("LTibia", Vec3(0, 0, 0), 0.045);
  body_sphere("RTibia", Vec3(0, 0, 0), 0.045);
  body_sphere("l_wrist", Vec3(0.045, 0, 0), 0.035);
  body_sphere("r_wrist", Vec3(0.045, 0, 0), 0.035);
  Force::Custom(forces, contact);

  // The filmstrip shows the link shapes above, not Simbody's sketch of frames and joint lines.
  matter.setShowDefaultGeometry(false);
  system.realizeTopology();
  state = system.getDefaultState();
  system.realizeModel(state);

  auto q_of = [&](MobilizedBodyIndex b) { return int(matter.getMobilizedBody(b).getFirstQIndex(state)); };
  auto u_of = [&](MobilizedBodyIndex b) { return int(matter.getMobilizedBody(b).getFirstUIndex(state)); };
  for (int jb = 0; jb < kNaoJoints; ++jb) {
    if (is_hand(jb)) {
      servo->set_actuated(jb, -1, -1, max_torque_Nm[jb]);
      continue;
    }
    servo->set_actuated(jb, q_of(joint_body[jb]), u_of(joint_body[jb]), max_torque_Nm[jb]);
  }
  for (const auto& [name, index] : pin_of_joint) {
    const NaoJointRow& row = data.joint(name);
    servo->add_limit(PinLimit{q_of(index), u_of(index), row.lower_rad, row.upper_rad});
  }
  // HipYawPitch: one motor, two pins. A holonomic CoordinateCoupler made every realisation of
  // accelerations about 3x dearer and needs a projection per step; the real joint is a gear train,
  // so a stiff coupling (the two angles differ by about 2 mrad under the one-leg-stance load of
  // 0.6 N·m), treated implicitly by the stepper, is both cheaper and no less physical.
  const MobilizedBodyIndex lhyp = joint_body[kLHipYawPitch];
  servo->set_coupling(q_of(lhyp), u_of(lhyp), q_of(right_hip_yaw_pitch), u_of(right_hip_yaw_pitch),
                      kHipCouplingStiffness_Nm_per_rad, kHipCouplingDamping_Nm_s_per_rad);
  torso_q0 = q_of(torso);
  mass_tree = mass_matrix_tree(matter, state);
  for (MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const MobilizedBody& mb = matter.getMobilizedBody(b);
    const MassProperties& mp = mb.getDefaultMassProperties();
    body_weights.push_back(BodyWeight{&mb, mp.getMassCenter(), mp.getMass() * gravity.getDefaultGravityVector()});
  }

  // Mobility chains of the contact spheres, for the implicit contact terms.
  for (std::size_t i = 0; i < contact->spheres().size(); ++i) {
    std::vector<GroundContactForce::PinOnPath> pins;
    for (MobilizedBodyIndex b = contact->spheres()[i].body; b != torso;
         b = matter.getMobilizedBody(b).getParentMobilizedBody().getMobilizedBodyIndex())
      pins.push_back(GroundContactForce::PinOnPath{u_of(b), b, pin_axis.at(b)});
    contact->set_path(i, u_of(torso), torso, std::move(pins));
  }
}

void NaoSystem::place_standinit(State& s) const {
  for (int jb = 0; jb < kNaoJoints; ++jb) {
    if (is_hand(jb)) continue;
    matter.getMobilizedBody(joint_body[jb]).setOneQ(s, 0, kStandInit[jb]);
  }
  matter.getMobilizedBody(right_hip_yaw_pitch).setOneQ(s, 0, kStandInit[kLHipYawPitch]);
  const MobilizedBody::Free& torso_mb = static_cast<const MobilizedBody::Free&>(matter.getMobilizedBody(torso));
  torso_mb.setQToFitTransform(s, Transform());
  system.realize(s, Stage::Position);

  // Rotate the torso so the left sole is level (StandInit is left/right symmetric, so both are),
  // then translate so the feet straddle the origin with the sole sphere bottoms 0.5 mm up.
  const Rotation R_GF = matter.getMobilizedBody(left_foot).getBodyRotation(s);
  torso_mb.setQToFitTransform(s, Transform(~R_GF, Vec3(0)));
  system.realize(s, Stage::Position);
  const Vec3 sole_offset(0, 0, -kSoleBelowAnkle_m);
  const Vec3 left = matter.getMobilizedBody(left_foot).findStationLocationInGround(s, sole_offset);
  const Vec3 right = matter.getMobilizedBody(right_foot).findStationLocationInGround(s, sole_offset);
  const Vec3 mid = 0.5 * (left + right);
  torso_mb.setQToFitTransform(s, Transform(~R_GF, Vec3(-mid[0], -mid[1], -mid[2] + 0.0005)));
  for (int i = 0; i < s.getNU(); ++i) s.updU()[i] = 0.0;
  system.realize(s, Stage::Velocity);
}

}  // namespace lsps::sim::detail
