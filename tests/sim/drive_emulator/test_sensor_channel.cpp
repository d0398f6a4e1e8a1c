// DriveEmulator's sensor channel over a socketpair (no kernel CAN): after each lockstep step's joint
// replies come exactly 4 sensor frames with the plant's readings and seq = step count mod 256;
// specials step nothing and send none; the reset frame resets the plant and is not answered; a
// plant without sensors is refused at init.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_protocol.hpp"
#include "lsps/sim/drive_emulator/sensor_protocol.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/drive_emulator/drive_emulator.hpp"
#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"

namespace can = lsps::hal::can;
namespace sensor = lsps::sim::sensor;
namespace mit = lsps::hal::can::mit;
namespace sim = lsps::sim;

namespace {

// A plant whose sensors are a known function of its step count.
class CountingPlant final : public sim::Plant {
 public:
  int joints() const noexcept override { return 2; }
  void step(const sim::ServoTarget*, double) override { ++steps; }
  double position_rad(int) const noexcept override { return 0.0; }
  double velocity_rad_s(int) const noexcept override { return 0.0; }
  double effort_Nm(int) const noexcept override { return 0.0; }
  bool reset() override {
    steps = 0;
    ++resets;
    return true;
  }
  bool sensor_readings(sensor::Readings& r) const override {
    r = sensor::Readings{};
    r.head_height_m = 0.4 + 0.001 * steps;
    r.left_sole_force_N = 25.0 - 0.5 * steps;
    return true;
  }
  int steps = 0, resets = 0;
};

struct Rig {
  can::SeqpacketFrameSocket host, drive;
  CountingPlant plant;
  sim::DriveEmulator emu;
  sim::DriveEmulatorConfig config;
  Rig() {
    EXPECT_TRUE(can::SeqpacketFrameSocket::make_pair(host, "h", drive, "d"));
    can::ReceiveFilter all;
    all.accept_all_ids = true;
    EXPECT_TRUE(host.set_filter(all));
    config.drives = 2;
    config.drive[0].address = {0, 1, 0};
    config.drive[1].address = {0, 2, 0};
    config.start_enabled = true;
    config.command_timeout_ns = 0;
    config.sensor_frames = true;
  }
  const char* init() {
    can::FrameTransport* t[1] = {&drive};
    return emu.init(config, plant, t);
  }
  void send_command(int node) {
    can::Frame f = can::make_frame(static_cast<std::uint32_t>(node), mit::kCommandLength);
    mit::pack_command(mit::CommandCodes{0x8000, 0x800, 0, 0, 0x800}, f.data);
    ASSERT_EQ(host.send(f), can::IoResult::kOk);
  }
  std::vector<can::Frame> received() {
    emu.service(lsps::hal::monotonic_ns());
    std::vector<can::Frame> out;
    can::Frame f;
    std::int64_t stamp = 0;
    while (host.receive(f, stamp) == can::IoResult::kOk) out.push_back(f);
    return out;
  }
};

}  // namespace

TEST(SensorChannel, FourFramesAfterEachStepsReplies) {
  Rig r;
  ASSERT_EQ(r.init(), nullptr);
  for (int step = 1; step <= 3; ++step) {
    r.send_command(1);
    r.send_command(2);
    const std::vector<can::Frame> got = r.received();
    ASSERT_EQ(got.size(), 6U) << "step " << step;
    EXPECT_EQ(got[0].can_id, 0U);  // the two joint replies first
    EXPECT_EQ(got[1].can_id, 0U);
    sensor::Readings back;
    for (int k = 0; k < sensor::kFrames; ++k) {
      const can::Frame& f = got[static_cast<std::size_t>(2 + k)];
      ASSERT_EQ(sensor::frame_index(f, sensor::kDefaultBaseId), k);
      EXPECT_EQ(f.data[0], step);  // seq = plant steps
      sensor::unpack(f, k, back);
    }
    EXPECT_NEAR(back.head_height_m, 0.4 + 0.001 * step, 1e-9);
    EXPECT_NEAR(back.left_sole_force_N, 25.0 - 0.5 * step, 1e-9);
  }
  EXPECT_EQ(r.emu.counters().sensor_frames_sent, 12U);
  EXPECT_EQ(r.emu.counters().plant_steps, 3U);
}

TEST(SensorChannel, SpecialsStepNothingAndSendNoSensors) {
  Rig r;
  r.config.start_enabled = false;
  ASSERT_EQ(r.init(), nullptr);
  can::Frame f = can::make_frame(1, mit::kCommandLength);
  mit::pack_special(mit::Special::kEnable, f.data);
  ASSERT_EQ(r.host.send(f), can::IoResult::kOk);
  const std::vector<can::Frame> got = r.received();
  ASSERT_EQ(got.size(), 1U);  // the drive's reply only
  EXPECT_EQ(got[0].can_id, 0U);
  EXPECT_EQ(r.emu.counters().sensor_frames_sent, 0U);
}

TEST(SensorChannel, ResetFrameResetsThePlantAndIsNotAnswered) {
  Rig r;
  ASSERT_EQ(r.init(), nullptr);
  r.send_command(1);
  r.send_command(2);
  ASSERT_EQ(r.received().size(), 6U);
  ASSERT_EQ(r.plant.steps, 1);
  ASSERT_EQ(r.host.send(sensor::make_reset_frame(sensor::kDefaultBaseId)), can::IoResult::kOk);
  EXPECT_TRUE(r.received().empty());
  EXPECT_EQ(r.plant.resets, 1);
  EXPECT_EQ(r.plant.steps, 0);
  EXPECT_EQ(r.emu.counters().reset_frames, 1U);
  EXPECT_EQ(r.emu.counters().plant_resets, 1U);
  EXPECT_EQ(r.emu.counters().foreign_frames, 0U);
  // A damaged reset frame is foreign, not a reset.
  can::Frame bad = sensor::make_reset_frame(sensor::kDefaultBaseId);
  bad.data[0] = 'X';
  ASSERT_EQ(r.host.send(bad), can::IoResult::kOk);
  EXPECT_TRUE(r.received().empty());
  EXPECT_EQ(r.plant.resets, 1);
  EXPECT_EQ(r.emu.counters().foreign_frames, 1U);
}

TEST(SensorChannel, OffByDefaultAndRefusedForAPlantWithoutSensors) {
  Rig r;
  r.config.sensor_frames = false;
  ASSERT_EQ(r.init(), nullptr);
  r.send_command(1);
  r.send_command(2);
  EXPECT_EQ(r.received().size(), 2U);
  ASSERT_EQ(r.host.send(sensor::make_reset_frame(sensor::kDefaultBaseId)), can::IoResult::kOk);
  EXPECT_TRUE(r.received().empty());
  EXPECT_EQ(r.plant.resets, 0);  // without the channel the reset frame is just a foreign id

  can::SeqpacketFrameSocket host, drive;
  ASSERT_TRUE(can::SeqpacketFrameSocket::make_pair(host, "h", drive, "d"));
  sim::DampedInertiaPlant plain(2, sim::DampedInertiaJoint{});
  sim::DriveEmulator emu;
  sim::DriveEmulatorConfig c = r.config;
  c.sensor_frames = true;
  can::FrameTransport* t[1] = {&drive};
  EXPECT_NE(emu.init(c, plain, t), nullptr);
}
