// The sensor-frame codec against the layout in sim/drive_emulator/README.md, with bytes worked out
// by hand there (not produced by the codec), plus saturation, the NaN code and the reset frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "lsps/sim/drive_emulator/sensor_protocol.hpp"

namespace sensor = lsps::sim::sensor;
using lsps::hal::can::Frame;

TEST(SensorProtocol, ReadmeExampleBytes) {
  sensor::Readings r;
  r.head_height_m = 0.445416;
  r.com_height_m = 0.3;
  Frame f[sensor::kFrames];
  sensor::pack(r, 0x2A, 0x100, f);
  // README: 100#2A06CBE80493E0
  const std::uint8_t expect[7] = {0x2A, 0x06, 0xCB, 0xE8, 0x04, 0x93, 0xE0};
  EXPECT_EQ(f[0].can_id, 0x100U);
  ASSERT_EQ(f[0].len, 7);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(f[0].data[i], expect[i]) << "byte " << i;
  for (int k = 0; k < sensor::kFrames; ++k) {
    EXPECT_EQ(f[k].can_id, 0x100U + static_cast<unsigned>(k));
    EXPECT_EQ(f[k].data[0], 0x2A);
    EXPECT_EQ(sensor::frame_index(f[k], 0x100), k);
  }
}

TEST(SensorProtocol, NegativeValuesAreTwosComplement24Bit) {
  sensor::Readings r;
  r.right_sole_min_m = -0.000724;  // -724 um = 0xFFFD2C
  r.left_sole_force_N = -1.0;      // -1000 mN = 0xFFFC18
  Frame f[sensor::kFrames];
  sensor::pack(r, 0, 0x100, f);
  EXPECT_EQ(f[1].data[4], 0xFF);
  EXPECT_EQ(f[1].data[5], 0xFD);
  EXPECT_EQ(f[1].data[6], 0x2C);
  EXPECT_EQ(f[3].data[4], 0xFF);
  EXPECT_EQ(f[3].data[5], 0xFC);
  EXPECT_EQ(f[3].data[6], 0x18);
  sensor::Readings back;
  for (int k = 0; k < sensor::kFrames; ++k) sensor::unpack(f[k], k, back);
  EXPECT_DOUBLE_EQ(back.right_sole_min_m, -724e-6);
  EXPECT_DOUBLE_EQ(back.left_sole_force_N, -1.0);
}

TEST(SensorProtocol, RoundTripWithinHalfAMicrometre) {
  sensor::Readings r{0.4454350582, 0.2711, 0.0123456789, -0.0004820928897, 0.0, 0.0, 21.37, 30.6612};
  Frame f[sensor::kFrames];
  sensor::pack(r, 7, 0x180, f);
  sensor::Readings b;
  for (const Frame& x : f) {
    const int k = sensor::frame_index(x, 0x180);
    ASSERT_GE(k, 0);
    sensor::unpack(x, k, b);
  }
  EXPECT_NEAR(b.head_height_m, r.head_height_m, 0.5e-6);
  EXPECT_NEAR(b.com_height_m, r.com_height_m, 0.5e-6);
  EXPECT_NEAR(b.right_sole_mean_m, r.right_sole_mean_m, 0.5e-6);
  EXPECT_NEAR(b.right_sole_min_m, r.right_sole_min_m, 0.5e-6);
  EXPECT_NEAR(b.right_sole_force_N, r.right_sole_force_N, 0.5e-3);
  EXPECT_NEAR(b.left_sole_force_N, r.left_sole_force_N, 0.5e-3);
}

TEST(SensorProtocol, SaturatesAndCarriesNaN) {
  sensor::Readings r;
  r.head_height_m = 100.0;   // beyond +8.388607 m
  r.com_height_m = -100.0;
  r.right_sole_mean_m = std::nan("");
  r.right_sole_min_m = INFINITY;
  Frame f[sensor::kFrames];
  sensor::pack(r, 0, 0x100, f);
  sensor::Readings b;
  for (int k = 0; k < sensor::kFrames; ++k) sensor::unpack(f[k], k, b);
  EXPECT_DOUBLE_EQ(b.head_height_m, 8.388607);
  EXPECT_DOUBLE_EQ(b.com_height_m, -8.388607);
  EXPECT_TRUE(std::isnan(b.right_sole_mean_m));
  EXPECT_TRUE(std::isnan(b.right_sole_min_m));  // non-finite, not saturated: the receiver must see it
  EXPECT_EQ(f[1].data[1], 0x80);
  EXPECT_EQ(f[1].data[2], 0x00);
  EXPECT_EQ(f[1].data[3], 0x00);
}

TEST(SensorProtocol, RejectsOtherFrames) {
  Frame f = lsps::hal::can::make_frame(0x100, 6);  // wrong DLC
  EXPECT_EQ(sensor::frame_index(f, 0x100), -1);
  f = lsps::hal::can::make_frame(0x104, 7);  // past the 4 ids
  EXPECT_EQ(sensor::frame_index(f, 0x100), -1);
  f = lsps::hal::can::make_frame(0x0FF, 7);
  EXPECT_EQ(sensor::frame_index(f, 0x100), -1);
  f = lsps::hal::can::make_frame(0x101 | CAN_RTR_FLAG, 7);
  EXPECT_EQ(sensor::frame_index(f, 0x100), -1);
}

TEST(SensorProtocol, ResetFrame) {
  const Frame f = sensor::make_reset_frame(0x100);
  EXPECT_EQ(f.can_id, 0x10FU);
  ASSERT_EQ(f.len, 8);
  const char* text = "LSPSRSET";
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], static_cast<std::uint8_t>(text[i]));
  EXPECT_TRUE(sensor::is_reset_frame(f, 0x100));
  EXPECT_FALSE(sensor::is_reset_frame(f, 0x180));
  Frame g = f;
  g.data[7] = 'X';
  EXPECT_FALSE(sensor::is_reset_frame(g, 0x100));
  g = f;
  g.len = 7;
  EXPECT_FALSE(sensor::is_reset_frame(g, 0x100));
}
