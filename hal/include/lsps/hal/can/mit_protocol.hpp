// The MIT-mode (mini-cheetah style) drive protocol at the byte level: quantisation of SI values into
// unsigned fields scaled over per-joint [min, max] ranges, and the packing of those fields into the
// 8-byte command frame, the 6-byte reply frame and the special frames. The exact layout is in
// hal/README.md ("MIT-mode protocol"). Pure functions: no state, no allocation; used by the
// controller-side codec (MitCodec) and by the drive emulator alike.
#pragma once

#include <cstdint>

#include "lsps/hal/can/frame.hpp"

namespace lsps::hal::can::mit {

inline constexpr int kPositionBits = 16;
inline constexpr int kVelocityBits = 12;
inline constexpr int kGainBits = 12;
inline constexpr int kTorqueBits = 12;
inline constexpr std::uint8_t kCommandLength = 8;
inline constexpr std::uint8_t kReplyLength = 6;

// Per-joint value ranges the fields are scaled over (the mini-cheetah drive's defaults).
struct Ranges {
  double position_min_rad = -12.5, position_max_rad = 12.5;
  double velocity_min_rad_s = -65.0, velocity_max_rad_s = 65.0;
  double kp_min_Nm_per_rad = 0.0, kp_max_Nm_per_rad = 500.0;
  double kd_min_Nm_s_per_rad = 0.0, kd_max_Nm_s_per_rad = 5.0;
  double torque_min_Nm = -18.0, torque_max_Nm = 18.0;
  // Every range finite with min < max.
  bool valid() const noexcept;
};

// x clamped to [lo, hi] and rounded to the nearest of the 2^bits evenly spaced codes
// (code 0 = lo, code 2^bits-1 = hi). Non-finite x gives code 0 (callers reject it before).
std::uint32_t quantise(double x, double lo, double hi, int bits) noexcept;
// The value of a code: lo + code (hi - lo) / (2^bits - 1). Exact at both ends.
double dequantise(std::uint32_t code, double lo, double hi, int bits) noexcept;
// Largest |dequantise(quantise(x)) - clamp(x)|: half a code step.
double quantisation_bound(double lo, double hi, int bits) noexcept;

struct CommandCodes {
  std::uint32_t position = 0, velocity = 0, kp = 0, kd = 0, torque = 0;
};
struct ReplyCodes {
  std::uint8_t node_id = 0;
  std::uint32_t position = 0, velocity = 0, torque = 0;
};

enum class Special : std::uint8_t { kNone = 0, kEnable, kDisable, kSetZero };

// Packs the five codes into data[0..7] (big-endian bit fields, README layout). If the result would
// read as a special frame (FF FF FF FF FF FF FF FC..FE), the torque code is lowered to 0xFFB so a
// command can never be mistaken for enable / disable / set-zero; returns true when it did so.
bool pack_command(const CommandCodes& codes, std::uint8_t data[8]) noexcept;
CommandCodes unpack_command(const std::uint8_t data[8]) noexcept;
void pack_reply(const ReplyCodes& codes, std::uint8_t data[6]) noexcept;
ReplyCodes unpack_reply(const std::uint8_t data[6]) noexcept;

// FF FF FF FF FF FF FF {FC enable, FD disable, FE set zero}.
void pack_special(Special s, std::uint8_t data[8]) noexcept;
// Which special frame an 8-byte payload is (kNone for ordinary commands or other lengths).
Special special_of(const Frame& f) noexcept;

}  // namespace lsps::hal::can::mit
