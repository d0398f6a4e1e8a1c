// A controller bus and simulated drives connected by socketpair(AF_UNIX, SOCK_SEQPACKET) carrying
// struct can_frame datagrams: the same SocketCanBus and DriveEmulator code that runs on vcan, but
// no kernel CAN. Single-threaded use: write(), emulator.service(), read() — deterministic.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"
#include "lsps/sim/drive_emulator/drive_emulator.hpp"

namespace lsps_hal_test {

namespace can = lsps::hal::can;
namespace sim = lsps::sim;
using lsps::hal::BusStatus;
using lsps::hal::JointCommand;
using lsps::hal::JointState;
using lsps::hal::JointStatus;

struct PairBenchOptions {
  int joints = 4;
  int interfaces = 1;
  int stale_cycles_to_fault = 3;
  int sndbuf_bytes = 0;
  bool start_enabled = true;
  bool accept_all_ids = false;
  int emulated_drives = -1;  // -1: one per joint; fewer leaves the last joints silent
  sim::EmulatorMode mode = sim::EmulatorMode::kLockstep;
  double dt_s = 0.001;
};

// Joint j on interface j % interfaces, node ids 1, 2, ... per interface (the same node ids recur
// on every interface, so the mapping must go by interface).
inline can::JointAddress address_of(int j, int interfaces) {
  can::JointAddress a;
  a.interface = j % interfaces;
  a.node_id = static_cast<std::uint8_t>(1 + j / interfaces);
  a.reply_can_id = 0;
  return a;
}

struct PairBench {
  PairBenchOptions opt;
  can::SeqpacketFrameSocket host[can::kMaxInterfaces];
  can::SeqpacketFrameSocket drive[can::kMaxInterfaces];
  can::MitCodec codec;
  can::SocketCanBus bus;
  std::unique_ptr<sim::DampedInertiaPlant> plant;
  sim::DriveEmulator emulator;
  JointState state;
  JointCommand cmd;

  explicit PairBench(const PairBenchOptions& o) : opt(o) {
    can::FrameTransport* host_t[can::kMaxInterfaces] = {};
    can::FrameTransport* drive_t[can::kMaxInterfaces] = {};
    for (int i = 0; i < o.interfaces; ++i) {
      char a[16], b[16];
      std::snprintf(a, sizeof a, "pair%d", i);
      std::snprintf(b, sizeof b, "drive%d", i);
      EXPECT_TRUE(can::SeqpacketFrameSocket::make_pair(host[i], a, drive[i], b, o.sndbuf_bytes));
      host_t[i] = &host[i];
      drive_t[i] = &drive[i];
    }
    can::MitCodecConfig cc;
    cc.joints = o.joints;
    for (int j = 0; j < o.joints; ++j) cc.joint[j].address = address_of(j, o.interfaces);
    EXPECT_EQ(codec.configure(cc), nullptr);
    can::SocketCanBusConfig bc;
    bc.interfaces = o.interfaces;
    bc.stale_cycles_to_fault = o.stale_cycles_to_fault;
    bc.accept_all_ids = o.accept_all_ids;
    EXPECT_EQ(bus.init(bc, codec, host_t), nullptr);

    sim::DampedInertiaJoint pj;
    pj.inertia_kg_m2 = 0.01;
    pj.damping_Nm_s_per_rad = 0.05;
    plant = std::make_unique<sim::DampedInertiaPlant>(o.joints, pj);
    sim::DriveEmulatorConfig ec;
    ec.interfaces = o.interfaces;
    ec.drives = o.emulated_drives < 0 ? o.joints : o.emulated_drives;
    for (int d = 0; d < ec.drives; ++d) ec.drive[d].address = address_of(d, o.interfaces);
    ec.mode = o.mode;
    ec.dt_s = o.dt_s;
    ec.start_enabled = o.start_enabled;
    ec.command_timeout_ns = 0;  // unit tests step by hand; the watchdog has its own test
    EXPECT_EQ(emulator.init(ec, *plant, drive_t), nullptr);
    cmd.joints = o.joints;
  }

  void set_all(double q_rad, double kp, double kd) {
    for (int j = 0; j < opt.joints; ++j) {
      cmd.joint[j].position_rad = q_rad;
      cmd.joint[j].velocity_rad_s = 0.0;
      cmd.joint[j].kp_Nm_per_rad = kp;
      cmd.joint[j].kd_Nm_s_per_rad = kd;
      cmd.joint[j].torque_ff_Nm = 0.0;
    }
  }

  // One lockstep cycle: command, let the drives answer (unless `drives_answer` is false), collect.
  BusStatus cycle(bool drives_answer = true, std::int64_t budget_ns = 2'000'000) {
    bus.write(cmd);
    if (drives_answer) emulator.service(lsps::hal::monotonic_ns());
    return bus.read(state, lsps::hal::monotonic_ns() + budget_ns);
  }
};

}  // namespace lsps_hal_test
