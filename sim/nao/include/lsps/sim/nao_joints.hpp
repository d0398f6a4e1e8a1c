// The 25 NAO H25 degrees of freedom as the plant exposes them on the joint bus, in NAOqi's body
// order (RHipYawPitch is not a bus joint: it is the coupled mimic of LHipYawPitch, one motor).
// LHand / RHand are bus joints too (the paper's "25 joint angles"); their opening is a kinematic,
// massless first-order follower of the command, because the hand mass is locked into the wrist.
#pragma once

#include <array>

namespace lsps::sim {

inline constexpr int kNaoJoints = 25;

enum NaoJoint : int {
  kHeadYaw = 0,
  kHeadPitch,
  kLShoulderPitch,
  kLShoulderRoll,
  kLElbowYaw,
  kLElbowRoll,
  kLWristYaw,
  kLHand,
  kLHipYawPitch,
  kLHipRoll,
  kLHipPitch,
  kLKneePitch,
  kLAnklePitch,
  kLAnkleRoll,
  kRHipRoll,
  kRHipPitch,
  kRKneePitch,
  kRAnklePitch,
  kRAnkleRoll,
  kRShoulderPitch,
  kRShoulderRoll,
  kRElbowYaw,
  kRElbowRoll,
  kRWristYaw,
  kRHand,
};

inline constexpr std::array<const char*, kNaoJoints> kNaoJointNames = {
    "HeadYaw",        "HeadPitch",     "LShoulderPitch", "LShoulderRoll", "LElbowYaw",
    "LElbowRoll",     "LWristYaw",     "LHand",          "LHipYawPitch",  "LHipRoll",
    "LHipPitch",      "LKneePitch",    "LAnklePitch",    "LAnkleRoll",    "RHipRoll",
    "RHipPitch",      "RKneePitch",    "RAnklePitch",    "RAnkleRoll",    "RShoulderPitch",
    "RShoulderRoll",  "RElbowYaw",     "RElbowRoll",     "RWristYaw",     "RHand"};

inline constexpr bool is_hand(int joint) noexcept { return joint == kLHand || joint == kRHand; }

// StandInit (SoftBank qibullet robot_posture.py, geometry.md §4), bus order, rad (hands: opening).
inline constexpr std::array<double, kNaoJoints> kStandInit = {
    0.0,  0.0,                                   // head
    1.40, 0.30,  -1.39, -1.01, 0.0, 0.25,        // left arm
    0.0,                                         // HipYawPitch (both sides)
    0.0,  -0.45, 0.70,  -0.35, 0.0,              // left leg
    0.0,  -0.45, 0.70,  -0.35, 0.0,              // right leg
    1.40, -0.30, 1.39,  1.01,  0.0, 0.25};       // right arm

// The lateral sway, a direction in joint space (bus order, unnormalised): both hip rolls −1, both
// ankle rolls +1. It is the parallelogram roll of geometry.md §4: to first order the pelvis moves
// sideways, toward the left foot, while both soles stay flat and where they are, so it is a motion
// the double-support chain allows (nao_model_test checks it against the forward kinematics). A
// prior synergy for policy.initial_synergy = "lateral-sway": the one-leg stand has to find this
// shift of the weight before the right foot can lift, and eq. 25 does not see it until then.
inline constexpr std::array<double, kNaoJoints> kLateralSway = [] {
  std::array<double, kNaoJoints> d{};
  d[kLHipRoll] = -1.0;
  d[kRHipRoll] = -1.0;
  d[kLAnkleRoll] = 1.0;
  d[kRAnkleRoll] = 1.0;
  return d;
}();

}  // namespace lsps::sim
