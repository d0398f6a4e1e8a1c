#include "lsps/hal/can/mit_protocol.hpp"

#include <cmath>

namespace lsps::hal::can::mit {

bool Ranges::valid() const noexcept {
  const double pairs[5][2] = {{position_min_rad, position_max_rad},
                              {velocity_min_rad_s, velocity_max_rad_s},
                              {kp_min_Nm_per_rad, kp_max_Nm_per_rad},
                              {kd_min_Nm_s_per_rad, kd_max_Nm_s_per_rad},
                              {torque_min_Nm, torque_max_Nm}};
  for (const auto& p : pairs)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !(p[0] < p[1])) return false;
  return true;
}

namespace {
constexpr std::uint32_t max_code(int bits) noexcept { return (std::uint32_t{1} << bits) - 1U; }
}  // namespace

std::uint32_t quantise(double x, double lo, double hi, int bits) noexcept {
  if (!std::isfinite(x)) return 0;
  if (x <= lo) return 0;
  if (x >= hi) return max_code(bits);
  const double scaled = (x - lo) / (hi - lo) * static_cast<double>(max_code(bits));
  const auto code = static_cast<std::uint32_t>(std::lround(scaled));
  return code > max_code(bits) ? max_code(bits) : code;
}

double dequantise(std::uint32_t code, double lo, double hi, int bits) noexcept {
  const std::uint32_t top = max_code(bits);
  if (code >= top) return hi;  // exact top end (and codes beyond the field width saturate)
  return lo + static_cast<double>(code) * (hi - lo) / static_cast<double>(top);
}

double quantisation_bound(double lo, double hi, int bits) noexcept {
  return 0.5 * (hi - lo) / static_cast<double>(max_code(bits));
}

bool pack_command(const CommandCodes& c, std::uint8_t d[8]) noexcept {
  const std::uint32_t p = c.position & 0xFFFFU, v = c.velocity & 0xFFFU, kp = c.kp & 0xFFFU,
                      kd = c.kd & 0xFFFU;
  std::uint32_t t = c.torque & 0xFFFU;
  bool adjusted = false;
  if (p == 0xFFFFU && v == 0xFFFU && kp == 0xFFFU && kd == 0xFFFU && t >= 0xFFCU && t <= 0xFFEU) {
    t = 0xFFBU;
    adjusted = true;
  }
  d[0] = static_cast<std::uint8_t>(p >> 8);
  d[1] = static_cast<std::uint8_t>(p & 0xFFU);
  d[2] = static_cast<std::uint8_t>(v >> 4);
  d[3] = static_cast<std::uint8_t>(((v & 0xFU) << 4) | (kp >> 8));
  d[4] = static_cast<std::uint8_t>(kp & 0xFFU);
  d[5] = static_cast<std::uint8_t>(kd >> 4);
  d[6] = static_cast<std::uint8_t>(((kd & 0xFU) << 4) | (t >> 8));
  d[7] = static_cast<std::uint8_t>(t & 0xFFU);
  return adjusted;
}

CommandCodes unpack_command(const std::uint8_t d[8]) noexcept {
  CommandCodes c;
  c.position = (std::uint32_t{d[0]} << 8) | d[1];
  c.velocity = (std::uint32_t{d[2]} << 4) | (std::uint32_t{d[3]} >> 4);
  c.kp = ((std::uint32_t{d[3]} & 0xFU) << 8) | d[4];
  c.kd = (std::uint32_t{d[5]} << 4) | (std::uint32_t{d[6]} >> 4);
  c.torque = ((std::uint32_t{d[6]} & 0xFU) << 8) | d[7];
  return c;
}

void pack_reply(const ReplyCodes& c, std::uint8_t d[6]) noexcept {
  const std::uint32_t p = c.position & 0xFFFFU, v = c.velocity & 0xFFFU, t = c.torque & 0xFFFU;
  d[0] = c.node_id;
  d[1] = static_cast<std::uint8_t>(p >> 8);
  d[2] = static_cast<std::uint8_t>(p & 0xFFU);
  d[3] = static_cast<std::uint8_t>(v >> 4);
  d[4] = static_cast<std::uint8_t>(((v & 0xFU) << 4) | (t >> 8));
  d[5] = static_cast<std::uint8_t>(t & 0xFFU);
}

ReplyCodes unpack_reply(const std::uint8_t d[6]) noexcept {
  ReplyCodes c;
  c.node_id = d[0];
  c.position = (std::uint32_t{d[1]} << 8) | d[2];
  c.velocity = (std::uint32_t{d[3]} << 4) | (std::uint32_t{d[4]} >> 4);
  c.torque = ((std::uint32_t{d[4]} & 0xFU) << 8) | d[5];
  return c;
}

void pack_special(Special s, std::uint8_t d[8]) noexcept {
  for (int i = 0; i < 7; ++i) d[i] = 0xFF;
  switch (s) {
    case Special::kEnable: d[7] = 0xFC; break;
    case Special::kDisable: d[7] = 0xFD; break;
    case Special::kSetZero: d[7] = 0xFE; break;
    case Special::kNone: d[7] = 0xFB; break;  // not a special frame (documented, unused)
  }
}

Special special_of(const Frame& f) noexcept {
  if (f.len != kCommandLength) return Special::kNone;
  for (int i = 0; i < 7; ++i)
    if (f.data[i] != 0xFF) return Special::kNone;
  switch (f.data[7]) {
    case 0xFC: return Special::kEnable;
    case 0xFD: return Special::kDisable;
    case 0xFE: return Special::kSetZero;
    default: return Special::kNone;
  }
}

}  // namespace lsps::hal::can::mit
