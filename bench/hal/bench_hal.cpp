// hal figures: codec encode/decode cost and one full 25-joint bus cycle (write, drives answer,
// read) over the socketpair double. Reported, never asserted.
#include <benchmark/benchmark.h>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"
#include "lsps/sim/drive_emulator/drive_emulator.hpp"

namespace can = lsps::hal::can;

namespace {
can::MitCodec make_codec(int joints) {
  can::MitCodecConfig cc;
  cc.joints = joints;
  for (int j = 0; j < joints; ++j) cc.joint[j].address = {0, static_cast<std::uint8_t>(j + 1), 0};
  can::MitCodec codec;
  codec.configure(cc);
  return codec;
}
}  // namespace

static void BM_MitEncodeCommand(benchmark::State& state) {
  const can::MitCodec codec = make_codec(1);
  lsps::hal::MitCommand cmd{0.3, -1.0, 20.0, 0.5, 0.1};
  can::Frame f;
  for (auto _ : state) {
    codec.encode_command(0, cmd, f);
    benchmark::DoNotOptimize(f);
    cmd.position_rad += 1e-6;
  }
}
BENCHMARK(BM_MitEncodeCommand);

static void BM_MitDecodeReply(benchmark::State& state) {
  const can::MitCodec codec = make_codec(25);
  can::Frame f = can::make_frame(0, 6);
  can::mit::pack_reply({13, 0x8123, 0x456, 0x789}, f.data);
  int joint;
  can::DriveReply r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(codec.decode_reply(0, f, joint, r));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_MitDecodeReply);

static void BM_BusCycle25JointsSocketpair(benchmark::State& state) {
  can::SeqpacketFrameSocket host, drive;
  can::SeqpacketFrameSocket::make_pair(host, "h", drive, "d");
  const can::MitCodec codec = make_codec(25);
  can::SocketCanBus bus;
  can::FrameTransport* t[1] = {&host};
  bus.init(can::SocketCanBusConfig{}, codec, t);
  lsps::sim::DampedInertiaPlant plant(25, lsps::sim::DampedInertiaJoint{});
  lsps::sim::DriveEmulatorConfig ec;
  ec.drives = 25;
  for (int d = 0; d < 25; ++d) ec.drive[d].address = {0, static_cast<std::uint8_t>(d + 1), 0};
  ec.start_enabled = true;
  ec.command_timeout_ns = 0;
  lsps::sim::DriveEmulator emu;
  can::FrameTransport* e[1] = {&drive};
  emu.init(ec, plant, e);
  lsps::hal::JointCommand cmd;
  cmd.joints = 25;
  lsps::hal::JointState js;
  for (auto _ : state) {
    bus.write(cmd);
    emu.service(lsps::hal::monotonic_ns());
    benchmark::DoNotOptimize(bus.read(js, lsps::hal::monotonic_ns() + 10'000'000));
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 50, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BusCycle25JointsSocketpair);
