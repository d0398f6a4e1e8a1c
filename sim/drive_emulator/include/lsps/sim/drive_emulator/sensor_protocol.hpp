// Task-sensor frames on CAN: what a legged robot's IMU / foot-sensor boards would broadcast after
// every control period, so a balance task's reward (head height, sole heights, sole forces) reaches
// the controller on the same bus as the joint replies. lsps-drive-emu sends them after each
// lockstep step's replies (plants that have these sensors, e.g. the Simbody NAO); the nao-stand
// CAN rig receives them. The drive emulator's protocol, not a hal one: hal/ stays generic. Layout (also in sim/drive_emulator/README.md, "Sensor frames"):
//
//   id base + k, k = 0..3, 11-bit, DLC 7:  [seq][a23..16][a15..8][a7..0][b23..16][b15..8][b7..0]
//   seq: the plant step count modulo 256, the same in all four frames of one step;
//   a, b: two's-complement 24-bit big-endian integers:
//     k = 0: head height (HeadPitch axis above the floor), CoM height   µm
//     k = 1: right sole mean corner height (each corner clipped at 0), right sole lowest corner  µm
//     k = 2: left  sole mean corner height, left sole lowest corner                              µm
//     k = 3: right sole normal force, left sole normal force                                     mN
//   Values beyond ±(2^23 − 1) units saturate (±8.39 m, ±8.39 kN); non-finite values are sent as
//   the code −2^23 (0x800000), which decodes to NaN.
//
//   Plant reset (emulator-only convention, like --reset-on-disable): id base + 0x0F, DLC 8, the
//   ASCII bytes "LSPSRSET". The plant returns to its initial state before the next command is
//   applied; nothing is sent back.
//
// Header-only, allocation-free, noexcept (RT path on the controller side).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "lsps/hal/can/frame.hpp"

namespace lsps::sim::sensor {

using hal::can::Frame;
using hal::can::is_error_frame;
using hal::can::is_extended_frame;
using hal::can::is_remote_frame;
using hal::can::make_frame;
using hal::can::standard_id;

inline constexpr std::uint32_t kDefaultBaseId = 0x100;
inline constexpr int kFrames = 4;
inline constexpr std::uint8_t kLength = 7;
inline constexpr std::uint32_t kResetOffset = 0x0F;
inline constexpr std::uint8_t kResetLength = 8;
inline constexpr std::array<std::uint8_t, 8> kResetBytes = {'L', 'S', 'P', 'S', 'R', 'S', 'E', 'T'};
inline constexpr std::int32_t kMaxCode = (1 << 23) - 1;
inline constexpr std::int32_t kNanCode = -(1 << 23);
inline constexpr double kLengthUnit_m = 1e-6;
inline constexpr double kForceUnit_N = 1e-3;

// What the four frames carry, SI units.
struct Readings {
  double head_height_m = 0.0;
  double com_height_m = 0.0;
  double right_sole_mean_m = 0.0;
  double right_sole_min_m = 0.0;
  double left_sole_mean_m = 0.0;
  double left_sole_min_m = 0.0;
  double right_sole_force_N = 0.0;
  double left_sole_force_N = 0.0;
};

inline std::int32_t encode_value(double x, double unit) noexcept {
  if (!std::isfinite(x)) return kNanCode;
  const double c = std::round(x / unit);
  if (c >= kMaxCode) return kMaxCode;
  if (c <= -kMaxCode) return -kMaxCode;
  return static_cast<std::int32_t>(c);
}

inline double decode_value(std::int32_t code, double unit) noexcept {
  if (code == kNanCode) return std::nan("");
  return static_cast<double>(code) * unit;
}

inline void put24(std::uint8_t* p, std::int32_t v) noexcept {
  const auto u = static_cast<std::uint32_t>(v) & 0xFFFFFFu;
  p[0] = static_cast<std::uint8_t>(u >> 16);
  p[1] = static_cast<std::uint8_t>(u >> 8);
  p[2] = static_cast<std::uint8_t>(u);
}

inline std::int32_t get24(const std::uint8_t* p) noexcept {
  const std::uint32_t u = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | std::uint32_t{p[2]};
  return (u & 0x800000u) ? static_cast<std::int32_t>(u) - (1 << 24) : static_cast<std::int32_t>(u);
}

// The four frames of one step.
inline void pack(const Readings& r, std::uint8_t seq, std::uint32_t base_id, Frame (&out)[kFrames]) noexcept {
  const double a[kFrames] = {r.head_height_m, r.right_sole_mean_m, r.left_sole_mean_m, r.right_sole_force_N};
  const double b[kFrames] = {r.com_height_m, r.right_sole_min_m, r.left_sole_min_m, r.left_sole_force_N};
  for (int k = 0; k < kFrames; ++k) {
    const double unit = k == 3 ? kForceUnit_N : kLengthUnit_m;
    out[k] = make_frame(base_id + static_cast<std::uint32_t>(k), kLength);
    out[k].data[0] = seq;
    put24(&out[k].data[1], encode_value(a[k], unit));
    put24(&out[k].data[4], encode_value(b[k], unit));
  }
}

// Index k of a sensor frame (0..3), or −1 if `f` is not one (other id, wrong DLC, RTR, 29-bit).
inline int frame_index(const Frame& f, std::uint32_t base_id) noexcept {
  if (is_error_frame(f) || is_remote_frame(f) || is_extended_frame(f)) return -1;
  const std::uint32_t id = standard_id(f);
  if (id < base_id || id >= base_id + kFrames || f.len != kLength) return -1;
  return static_cast<int>(id - base_id);
}

// Stores frame k's two values into `r`.
inline void unpack(const Frame& f, int k, Readings& r) noexcept {
  const double unit = k == 3 ? kForceUnit_N : kLengthUnit_m;
  const double a = decode_value(get24(&f.data[1]), unit), b = decode_value(get24(&f.data[4]), unit);
  switch (k) {
    case 0: r.head_height_m = a; r.com_height_m = b; break;
    case 1: r.right_sole_mean_m = a; r.right_sole_min_m = b; break;
    case 2: r.left_sole_mean_m = a; r.left_sole_min_m = b; break;
    case 3: r.right_sole_force_N = a; r.left_sole_force_N = b; break;
    default: break;
  }
}

inline Frame make_reset_frame(std::uint32_t base_id) noexcept {
  Frame f = make_frame(base_id + kResetOffset, kResetLength);
  for (int i = 0; i < kResetLength; ++i) f.data[i] = kResetBytes[static_cast<std::size_t>(i)];
  return f;
}

inline bool is_reset_frame(const Frame& f, std::uint32_t base_id) noexcept {
  if (is_error_frame(f) || is_remote_frame(f) || is_extended_frame(f)) return false;
  if (standard_id(f) != base_id + kResetOffset || f.len != kResetLength) return false;
  for (int i = 0; i < kResetLength; ++i)
    if (f.data[i] != kResetBytes[static_cast<std::size_t>(i)]) return false;
  return true;
}

}  // namespace lsps::sim::sensor
