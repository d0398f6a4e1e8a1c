// The MIT-mode byte layout and quantisation, checked against hand-packed bytes and closed-form
// bounds (not against the code's own earlier output).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lsps/hal/can/mit_protocol.hpp"

namespace mit = lsps::hal::can::mit;

TEST(MitProtocol, CommandLayoutMatchesHandPackedBytes) {
  // p=0x1234 v=0xABC kp=0x567 kd=0x89A t=0xBCD, packed by hand from the README table:
  // [p15..8][p7..0][v11..4][v3..0|kp11..8][kp7..0][kd11..4][kd3..0|t11..8][t7..0]
  const std::uint8_t expected[8] = {0x12, 0x34, 0xAB, 0xC5, 0x67, 0x89, 0xAB, 0xCD};
  std::uint8_t d[8];
  EXPECT_FALSE(mit::pack_command({0x1234, 0xABC, 0x567, 0x89A, 0xBCD}, d));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(d[i], expected[i]) << "byte " << i;
  const mit::CommandCodes c = mit::unpack_command(expected);
  EXPECT_EQ(c.position, 0x1234U);
  EXPECT_EQ(c.velocity, 0xABCU);
  EXPECT_EQ(c.kp, 0x567U);
  EXPECT_EQ(c.kd, 0x89AU);
  EXPECT_EQ(c.torque, 0xBCDU);
}

TEST(MitProtocol, ReplyLayoutMatchesHandPackedBytes) {
  // [id][p15..8][p7..0][v11..4][v3..0|t11..8][t7..0]
  const std::uint8_t expected[6] = {0x07, 0xBE, 0xEF, 0x12, 0x34, 0x56};
  std::uint8_t d[6];
  mit::pack_reply({7, 0xBEEF, 0x123, 0x456}, d);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(d[i], expected[i]) << "byte " << i;
  const mit::ReplyCodes r = mit::unpack_reply(expected);
  EXPECT_EQ(r.node_id, 7);
  EXPECT_EQ(r.position, 0xBEEFU);
  EXPECT_EQ(r.velocity, 0x123U);
  EXPECT_EQ(r.torque, 0x456U);
}

TEST(MitProtocol, EveryCodeRoundTripsExactly) {
  for (int bits : {12, 16}) {
    const std::uint32_t top = (1U << bits) - 1;
    for (std::uint32_t code = 0; code <= top; ++code) {
      const double x = mit::dequantise(code, -12.5, 12.5, bits);
      ASSERT_EQ(mit::quantise(x, -12.5, 12.5, bits), code) << bits << " bits, code " << code;
    }
  }
}

TEST(MitProtocol, QuantisationErrorIsAtMostHalfAStep) {
  std::mt19937_64 rng(42);
  struct Case { double lo, hi; int bits; };
  for (const Case& c : {Case{-12.5, 12.5, 16}, Case{-65, 65, 12}, Case{0, 500, 12}, Case{0, 5, 12},
                        Case{-18, 18, 12}, Case{-0.3, 2.1, 16}}) {
    const double step = (c.hi - c.lo) / ((1 << c.bits) - 1);
    EXPECT_DOUBLE_EQ(mit::quantisation_bound(c.lo, c.hi, c.bits), step / 2);
    std::uniform_real_distribution<double> u(c.lo - 1.0, c.hi + 1.0);
    double worst = 0;
    for (int k = 0; k < 100000; ++k) {
      const double x = u(rng);
      const double clamped = std::fmin(std::fmax(x, c.lo), c.hi);
      const double err = std::fabs(mit::dequantise(mit::quantise(x, c.lo, c.hi, c.bits), c.lo, c.hi, c.bits) - clamped);
      worst = std::fmax(worst, err);
    }
    EXPECT_LE(worst, step / 2 * (1 + 1e-9)) << c.lo << ".." << c.hi;
    EXPECT_GT(worst, step / 2 * 0.99) << "100k samples should come close to the bound";
  }
}

TEST(MitProtocol, EndsAreExactAndOutOfRangeSaturates) {
  EXPECT_EQ(mit::quantise(-12.5, -12.5, 12.5, 16), 0U);
  EXPECT_EQ(mit::quantise(12.5, -12.5, 12.5, 16), 0xFFFFU);
  EXPECT_EQ(mit::quantise(-1e9, -12.5, 12.5, 16), 0U);
  EXPECT_EQ(mit::quantise(1e9, -12.5, 12.5, 16), 0xFFFFU);
  EXPECT_EQ(mit::dequantise(0, -18, 18, 12), -18.0);
  EXPECT_EQ(mit::dequantise(0xFFF, -18, 18, 12), 18.0);
  // 0 rad in ±12.5 over 16 bits: (0 + 12.5) / 25 * 65535 = 32767.5, rounded half away -> 32768.
  EXPECT_EQ(mit::quantise(0.0, -12.5, 12.5, 16), 32768U);
  EXPECT_EQ(mit::quantise(std::nan(""), -12.5, 12.5, 16), 0U);
}

TEST(MitProtocol, SpecialFrames) {
  lsps::hal::can::Frame f{};
  f.len = 8;
  mit::pack_special(mit::Special::kEnable, f.data);
  const std::uint8_t enable[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], enable[i]);
  EXPECT_EQ(mit::special_of(f), mit::Special::kEnable);
  mit::pack_special(mit::Special::kDisable, f.data);
  EXPECT_EQ(f.data[7], 0xFD);
  EXPECT_EQ(mit::special_of(f), mit::Special::kDisable);
  mit::pack_special(mit::Special::kSetZero, f.data);
  EXPECT_EQ(f.data[7], 0xFE);
  EXPECT_EQ(mit::special_of(f), mit::Special::kSetZero);
  f.len = 7;
  EXPECT_EQ(mit::special_of(f), mit::Special::kNone);
  f.len = 8;
  f.data[3] = 0xFE;
  EXPECT_EQ(mit::special_of(f), mit::Special::kNone);
}

TEST(MitProtocol, CommandNeverEncodesAsASpecialFrame) {
  for (std::uint32_t t : {0xFFCU, 0xFFDU, 0xFFEU}) {
    lsps::hal::can::Frame f{};
    f.len = 8;
    EXPECT_TRUE(mit::pack_command({0xFFFF, 0xFFF, 0xFFF, 0xFFF, t}, f.data));
    EXPECT_EQ(mit::special_of(f), mit::Special::kNone);
    EXPECT_EQ(mit::unpack_command(f.data).torque, 0xFFBU);
  }
  lsps::hal::can::Frame f{};
  f.len = 8;
  EXPECT_FALSE(mit::pack_command({0xFFFF, 0xFFF, 0xFFF, 0xFFF, 0xFFF}, f.data));  // FF..FF is no special
  EXPECT_EQ(mit::special_of(f), mit::Special::kNone);
  EXPECT_FALSE(mit::pack_command({0xFFFF, 0xFFF, 0xFFF, 0xFFE, 0xFFC}, f.data));  // kd not max
}
