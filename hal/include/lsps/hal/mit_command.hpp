// The one MIT-style (impedance) command of one joint, and the one law a drive applies to it.
// Every command in lsps is built from this type: the bus's hal::JointCommand (one per joint), the
// CAN codec's input (hal::can::JointCodec), the drive emulator's servo target (sim::ServoTarget)
// and the Simbody NAO's servo (sim/nao). A simulated drive and the simulated NAO evaluate the
// same mit_torque_Nm(), so a command means the same torque on every backend.
//
// RT-safe: plain data and noexcept free functions.
#pragma once

#include <cmath>

namespace lsps::hal {

// tau = kp (q* - q) + kd (v* - v) + tau_ff, in SI units (before any drive's own torque clamp).
struct MitCommand {
  double position_rad = 0.0;     // q*
  double velocity_rad_s = 0.0;   // v*
  double kp_Nm_per_rad = 0.0;
  double kd_Nm_s_per_rad = 0.0;
  double torque_ff_Nm = 0.0;
};

// The impedance law, unclamped. One expression in one order: every user gets the same bits.
inline double mit_torque_Nm(const MitCommand& c, double q_rad, double v_rad_s) noexcept {
  return c.kp_Nm_per_rad * (c.position_rad - q_rad) + c.kd_Nm_s_per_rad * (c.velocity_rad_s - v_rad_s) +
         c.torque_ff_Nm;
}

// Every field finite (a codec does not encode, a plant does not apply, a command that is not).
inline bool all_finite(const MitCommand& c) noexcept {
  return std::isfinite(c.position_rad) && std::isfinite(c.velocity_rad_s) && std::isfinite(c.kp_Nm_per_rad) &&
         std::isfinite(c.kd_Nm_s_per_rad) && std::isfinite(c.torque_ff_Nm);
}

}  // namespace lsps::hal
