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

}  // namespace lsps::sim
