// SocketCanBus against the drive emulator over socketpair(AF_UNIX, SOCK_SEQPACKET): closed-loop
// tracking, stale -> fault, malformed traffic counted and ignored, multi-interface mapping,
// transport closure, non-finite commands, late replies, draining, specials.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <cmath>

#include "pair_bench.hpp"

using namespace lsps_hal_test;

namespace {
void inject(can::SeqpacketFrameSocket& s, std::uint32_t id, std::uint8_t len, std::uint8_t fill = 0) {
  can::Frame f = can::make_frame(id, len);
  for (int i = 0; i < 8; ++i) f.data[i] = fill;
  ASSERT_EQ(s.send(f), can::IoResult::kOk);
}
}  // namespace

TEST(SocketpairBus, ClosedLoopTracksTargetAndReportsThePlantWithinQuantisation) {
  PairBenchOptions o;
  o.joints = 25;
  PairBench b(o);
  b.set_all(0.5, 20.0, 0.5);
  for (int k = 0; k < 400; ++k) ASSERT_EQ(b.cycle(), BusStatus::kOk) << "cycle " << k;
  const double q_step = can::mit::quantisation_bound(-12.5, 12.5, 16);
  for (int j = 0; j < o.joints; ++j) {
    EXPECT_EQ(b.state.status[j], JointStatus::kOk);
    // The reply is the plant's state one step ago quantised; the plant itself is checked against
    // the closed form in test_damped_inertia_plant.cpp.
    EXPECT_NEAR(b.state.position_rad[j], b.plant->position_rad(j), q_step + 1e-12);
    EXPECT_NEAR(b.state.position_rad[j], 0.5, 2e-3) << "after 0.4 s of a well-damped servo";
  }
  const auto& c = b.bus.counters();
  EXPECT_EQ(c.frames_sent, 400U * 25);
  EXPECT_EQ(c.replies, 400U * 25);
  EXPECT_EQ(c.stale_joint_cycles, 0U);
  EXPECT_EQ(c.malformed(), 0U);
  EXPECT_EQ(b.emulator.counters().plant_steps, 400U);
  EXPECT_EQ(b.emulator.counters().early_cycles, 0U);
}

TEST(SocketpairBus, SilentDrivesGoStaleThenFaultAndTheFaultIsLatched) {
  PairBenchOptions o;
  o.joints = 3;
  o.stale_cycles_to_fault = 2;
  PairBench b(o);
  b.set_all(0.1, 10.0, 0.2);
  for (int k = 0; k < 5; ++k) ASSERT_EQ(b.cycle(), BusStatus::kOk);
  const double q_before = b.state.position_rad[0];
  const std::int64_t t0 = lsps::hal::monotonic_ns();
  EXPECT_EQ(b.cycle(false, 300'000), BusStatus::kTimeout);
  EXPECT_GE(lsps::hal::monotonic_ns() - t0, 300'000) << "read waited for the deadline";
  for (int j = 0; j < 3; ++j) EXPECT_EQ(b.state.status[j], JointStatus::kStale);
  EXPECT_EQ(b.state.position_rad[0], q_before) << "stale joints keep their last good values";
  EXPECT_EQ(b.cycle(false, 300'000), BusStatus::kTimeout);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(b.state.status[j], JointStatus::kFault);
  EXPECT_TRUE(b.state.any_fault());
  EXPECT_EQ(b.bus.counters().faults_raised, 3U);
  // The drives answer again: still faulted until cleared. The emulator answers the two unanswered
  // commands as they close cycles; drain them first.
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.cycle(), BusStatus::kPartial);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(b.state.status[j], JointStatus::kFault);
  b.bus.clear_faults();
  EXPECT_EQ(b.cycle(), BusStatus::kOk);
  EXPECT_TRUE(b.state.all_ok());
}

TEST(SocketpairBus, OneMissingDriveIsPartialAndOnlyThatJointFaults) {
  PairBenchOptions o;
  o.joints = 4;
  o.emulated_drives = 3;  // joint 3 has no drive
  o.stale_cycles_to_fault = 3;
  PairBench b(o);
  b.set_all(0.0, 5.0, 0.1);
  // Lockstep with a missing drive: the emulator closes a cycle when a drive gets its second
  // command, so from cycle 2 on the three live joints answer one cycle late: use the read budget.
  for (int k = 0; k < 6; ++k) {
    b.bus.write(b.cmd);
    b.emulator.service(lsps::hal::monotonic_ns());
    b.bus.read(b.state, lsps::hal::monotonic_ns() + 200'000);
  }
  EXPECT_EQ(b.state.status[3], JointStatus::kFault);
  EXPECT_EQ(b.bus.counters().faults_raised, 1U);
}

TEST(SocketpairBus, MalformedFramesAreCountedAndIgnored) {
  PairBenchOptions o;
  o.joints = 2;
  o.accept_all_ids = true;  // count unknown ids instead of letting the filter drop them
  PairBench b(o);
  b.set_all(0.2, 10.0, 0.3);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(b.cycle(), BusStatus::kOk);
  const JointState before = b.state;
  // Injected from the drive side (as cansend on the wire would), between write and read.
  b.bus.write(b.cmd);
  inject(b.drive[0], 0x000, 8, 0x01);              // reply id, DLC 8 (wrong)
  inject(b.drive[0], 0x000, 3, 0x02);              // reply id, DLC 3 (wrong)
  inject(b.drive[0], 0x000, 6, 0x09);              // drive id 9: not mapped
  inject(b.drive[0], 0x123, 6, 0x01);              // unknown CAN id
  inject(b.drive[0], 0x000 | CAN_RTR_FLAG, 0);     // remote frame on the reply id
  inject(b.drive[0], 0x000 | CAN_EFF_FLAG, 6, 1);  // 29-bit id 0
  ASSERT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 200'000), BusStatus::kTimeout)
      << "none of them is a reply";
  for (int j = 0; j < 2; ++j) EXPECT_EQ(b.state.position_rad[j], before.position_rad[j]);
  const auto& c = b.bus.counters();
  EXPECT_EQ(c.wrong_length, 2U);
  EXPECT_EQ(c.unknown_drive, 1U);
  EXPECT_EQ(c.unknown_id, 1U);
  EXPECT_EQ(c.remote_frames, 1U);
  EXPECT_EQ(c.extended_frames, 1U);
  EXPECT_EQ(c.malformed(), 6U);
  // The drives answer late (service now): the values arrive, nothing else is disturbed.
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.cycle(), BusStatus::kOk);
}

TEST(SocketpairBus, KernelStyleFilterDropsUnknownIdsBeforeTheBusSeesThem) {
  PairBenchOptions o;
  o.joints = 2;
  PairBench b(o);  // default: filter on the reply ids
  b.set_all(0.0, 1.0, 0.1);
  b.bus.write(b.cmd);
  inject(b.drive[0], 0x123, 6, 0x01);
  inject(b.drive[0], 0x7FF, 8, 0x01);
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 1'000'000), BusStatus::kOk);
  EXPECT_EQ(b.bus.counters().unknown_id, 0U);
  EXPECT_EQ(b.bus.counters().frames_received, 2U) << "only the two replies passed the filter";
}

TEST(SocketpairBus, ErrorFramesAreDecodedIntoCountersAndControllerState) {
  PairBenchOptions o;
  o.joints = 1;
  PairBench b(o);
  b.set_all(0.0, 1.0, 0.1);
  ASSERT_EQ(b.cycle(), BusStatus::kOk);
  b.bus.write(b.cmd);
  inject(b.drive[0], CAN_ERR_FLAG | CAN_ERR_CRTL, 8, 0);  // data[1] = 0 below
  {
    can::Frame f = can::make_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, 8);
    f.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
    ASSERT_EQ(b.drive[0].send(f), can::IoResult::kOk);
    f = can::make_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8);
    ASSERT_EQ(b.drive[0].send(f), can::IoResult::kOk);
    f = can::make_frame(CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_ACK, 8);
    ASSERT_EQ(b.drive[0].send(f), can::IoResult::kOk);
  }
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 1'000'000), BusStatus::kOk);
  const can::InterfaceHealth& h = b.bus.health(0);
  EXPECT_EQ(h.errors.error_frames, 4U);
  EXPECT_EQ(h.errors.controller, 2U);
  EXPECT_EQ(h.errors.error_passive, 1U);
  EXPECT_EQ(h.errors.bus_off, 1U);
  EXPECT_EQ(h.errors.protocol, 1U);
  EXPECT_EQ(h.errors.no_ack, 1U);
  EXPECT_EQ(h.state, can::ControllerState::kBusOff);
  EXPECT_EQ(b.bus.counters().malformed(), 0U) << "error frames are not malformed replies";
}

TEST(SocketpairBus, TwoInterfacesWithTheSameNodeIdsMapByInterface) {
  PairBenchOptions o;
  o.joints = 25;
  o.interfaces = 2;
  PairBench b(o);
  for (int j = 0; j < o.joints; ++j) {
    b.cmd.joint[j].position_rad = 0.02 * j - 0.2;  // a different target per joint
    b.cmd.joint[j].kp_Nm_per_rad = 20.0;
    b.cmd.joint[j].kd_Nm_s_per_rad = 0.5;
  }
  for (int k = 0; k < 400; ++k) ASSERT_EQ(b.cycle(), BusStatus::kOk);
  for (int j = 0; j < o.joints; ++j) EXPECT_NEAR(b.state.position_rad[j], 0.02 * j - 0.2, 2e-3) << j;
}

TEST(SocketpairBus, NonFiniteCommandsAreRejectedAndNotSent) {
  PairBenchOptions o;
  o.joints = 3;
  PairBench b(o);
  b.set_all(0.0, 1.0, 0.1);
  b.cmd.joint[1].kp_Nm_per_rad = std::nan("");
  EXPECT_EQ(b.bus.write(b.cmd), BusStatus::kError);
  EXPECT_EQ(b.bus.counters().rejected_commands, 1U);
  EXPECT_EQ(b.bus.counters().frames_sent, 2U);
  b.cmd.joints = 2;
  EXPECT_EQ(b.bus.write(b.cmd), BusStatus::kError) << "wrong joint count";
}

TEST(SocketpairBus, ClosedPeerIsReported) {
  PairBenchOptions o;
  o.joints = 1;
  PairBench b(o);
  b.drive[0].close();
  b.set_all(0.0, 1.0, 0.1);
  b.bus.write(b.cmd);
  EXPECT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 1'000'000), BusStatus::kClosed);
}

TEST(SocketpairBus, ReplyAfterTheDeadlineIsLateNotFresh) {
  PairBenchOptions o;
  o.joints = 2;
  PairBench b(o);
  b.set_all(0.3, 10.0, 0.3);
  ASSERT_EQ(b.cycle(), BusStatus::kOk);
  EXPECT_EQ(b.cycle(false, 100'000), BusStatus::kTimeout);
  b.emulator.service(lsps::hal::monotonic_ns());  // the replies arrive after the deadline
  b.bus.write(b.cmd);  // takes them as late; this cycle's replies are still owed
  EXPECT_EQ(b.bus.counters().late_replies, 2U);
  EXPECT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 100'000), BusStatus::kTimeout);
}

TEST(SocketpairBus, DrainsAFloodInOneRead) {
  PairBenchOptions o;
  o.joints = 2;
  PairBench b(o);
  b.set_all(0.0, 1.0, 0.1);
  b.bus.write(b.cmd);
  for (int k = 0; k < 150; ++k) inject(b.drive[0], 0x000, 6, 0x33);  // unknown drive 0x33
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.bus.read(b.state, lsps::hal::monotonic_ns() + 1'000'000), BusStatus::kOk);
  EXPECT_EQ(b.bus.counters().unknown_drive, 150U);
}

TEST(SocketpairBus, SpecialFramesEnableZeroAndDisableTheDrives) {
  PairBenchOptions o;
  o.joints = 2;
  o.start_enabled = false;
  PairBench b(o);
  b.set_all(1.0, 20.0, 0.5);
  for (int k = 0; k < 50; ++k) b.cycle();
  EXPECT_EQ(b.emulator.counters().commands_while_disabled, 100U);
  EXPECT_NEAR(b.state.position_rad[0], 0.0, 1e-3) << "disabled drives do not move";
  ASSERT_EQ(b.bus.send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_TRUE(b.emulator.enabled(0) && b.emulator.enabled(1));
  for (int k = 0; k < 400; ++k) b.cycle();
  EXPECT_NEAR(b.state.position_rad[0], 1.0, 2e-3);
  ASSERT_EQ(b.bus.send_special(can::SpecialCommand::kSetZero, 0), BusStatus::kOk);
  b.emulator.service(lsps::hal::monotonic_ns());
  b.set_all(0.0, 20.0, 0.5);  // 0 is now where joint 0 stands
  b.cycle();
  EXPECT_NEAR(b.state.position_rad[0], 0.0, 2e-3);
  EXPECT_NEAR(b.state.position_rad[1], 1.0, 2e-3);
  ASSERT_EQ(b.bus.send_special(can::SpecialCommand::kDisable), BusStatus::kOk);
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_FALSE(b.emulator.enabled(0) || b.emulator.enabled(1));
  EXPECT_EQ(b.emulator.counters().zeroes, 1U);
}

TEST(SocketpairBus, DriveWatchdogDisablesADriveWithoutCommands) {
  can::SeqpacketFrameSocket host, drive;
  ASSERT_TRUE(can::SeqpacketFrameSocket::make_pair(host, "h", drive, "d"));
  sim::DampedInertiaPlant plant(1, sim::DampedInertiaJoint{});
  sim::DriveEmulatorConfig ec;
  ec.drives = 1;
  ec.drive[0].address = {0, 1, 0};
  ec.start_enabled = true;
  ec.command_timeout_ns = 5'000'000;
  sim::DriveEmulator emu;
  can::FrameTransport* t[1] = {&drive};
  ASSERT_EQ(emu.init(ec, plant, t), nullptr);
  emu.service(lsps::hal::monotonic_ns() + 1'000'000);
  EXPECT_TRUE(emu.enabled(0));
  emu.service(lsps::hal::monotonic_ns() + 10'000'000);
  EXPECT_FALSE(emu.enabled(0));
  EXPECT_EQ(emu.counters().timeouts, 1U);
}

namespace {
// A transport in front of a socketpair end that behaves like a CAN interface with a TX queue of
// `queue_len` frames draining one frame per `drain_every` send attempts: ENOBUFS when it is full.
class QueueLimitedTransport final : public can::FrameTransport {
 public:
  QueueLimitedTransport(can::FrameTransport& inner, int queue_len) : inner_(inner), free_(queue_len) {}
  bool is_open() const noexcept override { return inner_.is_open(); }
  int fd() const noexcept override { return inner_.fd(); }
  can::IoResult send(const can::Frame& f) noexcept override {
    if (free_ == 0) {
      ++refusals_;
      if (refusals_ % 3 == 0) ++free_;  // the wire took a frame meanwhile
      return can::IoResult::kNoBuffer;
    }
    --free_;
    return inner_.send(f);
  }
  can::IoResult receive(can::Frame& f, std::int64_t& stamp) noexcept override { return inner_.receive(f, stamp); }
  bool set_filter(const can::ReceiveFilter& filter) noexcept override { return inner_.set_filter(filter); }
  int last_errno() const noexcept override { return inner_.last_errno(); }
  std::uint32_t kernel_drops() const noexcept override { return inner_.kernel_drops(); }
  const char* name() const noexcept override { return "limited"; }

 private:
  can::FrameTransport& inner_;
  int free_;
  int refusals_ = 0;
};
}  // namespace

TEST(SocketpairBus, NoBufferSendsAreRetriedWithinTheCycleInOrder) {
  can::SeqpacketFrameSocket host, drive;
  ASSERT_TRUE(can::SeqpacketFrameSocket::make_pair(host, "h", drive, "d"));
  QueueLimitedTransport limited(host, 10);  // the kernel's default txqueuelen for CAN devices
  can::MitCodecConfig cc;
  cc.joints = 25;
  for (int j = 0; j < 25; ++j) cc.joint[j].address = {0, static_cast<std::uint8_t>(j + 1), 0};
  can::MitCodec codec;
  ASSERT_EQ(codec.configure(cc), nullptr);
  can::SocketCanBus bus;
  can::FrameTransport* t[1] = {&limited};
  ASSERT_EQ(bus.init(can::SocketCanBusConfig{}, codec, t), nullptr);
  JointCommand cmd;
  cmd.joints = 25;
  JointState state;
  EXPECT_EQ(bus.write(cmd), BusStatus::kOk);
  EXPECT_EQ(bus.counters().frames_sent, 10U) << "the queue took 10 of the 25-frame burst";
  EXPECT_EQ(bus.pending_frames(), 15);
  // No drives answer, so the read waits out its deadline, retrying the sends every 50 us. The 15
  // frames need 45 attempts (~2 ms when idle); the 200 ms cycle leaves room for a loaded CI machine
  // under ASan, where each ppoll wake-up can take a millisecond or more.
  bus.read(state, lsps::hal::monotonic_ns() + 200'000'000);
  EXPECT_EQ(bus.counters().frames_sent, 25U);
  EXPECT_EQ(bus.counters().send_dropped, 0U);
  EXPECT_GT(bus.counters().send_no_buffer, 0U);
  EXPECT_GT(bus.counters().send_retries, 0U);
  // The frames left in joint order (node ids 1..25).
  can::Frame f;
  std::int64_t stamp;
  for (std::uint32_t node = 1; node <= 25; ++node) {
    ASSERT_EQ(drive.receive(f, stamp), can::IoResult::kOk);
    EXPECT_EQ(f.can_id, node);
  }
}

TEST(SocketpairBus, EmulatorResetsThePlantWhenEveryDriveIsDisabled) {
  PairBenchOptions o;
  o.joints = 2;
  PairBench b(o);
  sim::DriveEmulatorConfig ec;  // re-init with the reset convention on
  ec.drives = 2;
  ec.drive[0].address = address_of(0, 1);
  ec.drive[1].address = address_of(1, 1);
  ec.start_enabled = true;
  ec.command_timeout_ns = 0;
  ec.reset_plant_when_all_disabled = true;
  can::FrameTransport* t[1] = {&b.drive[0]};
  ASSERT_EQ(b.emulator.init(ec, *b.plant, t), nullptr);
  b.set_all(0.8, 20.0, 0.5);
  for (int k = 0; k < 300; ++k) b.cycle();
  EXPECT_NEAR(b.plant->position_rad(0), 0.8, 2e-3);
  b.bus.send_special(can::SpecialCommand::kDisable, 0);
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.emulator.counters().plant_resets, 0U) << "one drive still enabled";
  b.bus.send_special(can::SpecialCommand::kDisable, 1);
  b.emulator.service(lsps::hal::monotonic_ns());
  EXPECT_EQ(b.emulator.counters().plant_resets, 1U);
  EXPECT_EQ(b.plant->position_rad(0), 0.0);
  EXPECT_EQ(b.plant->velocity_rad_s(1), 0.0);
}
