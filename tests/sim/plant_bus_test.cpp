// sim::PlantBus: the hal::JointBus over lock-free mailboxes to a plant thread.
#include <gtest/gtest.h>

#include <cmath>

#include "lsps/rt/clock.hpp"
#include "lsps/sim/plant_bus.hpp"

namespace lsps::sim {
namespace {

PlantBusConfig lockstep() {
  PlantBusConfig c;
  c.plant.settle_s = 0.2;
  return c;
}

hal::JointCommand hold(const NaoPlant& reference) { return reference.hold_command(kStandInit); }

// A read deadline 1 s of wall time from now (the lockstep wait is bounded by the read's deadline).
std::int64_t soon() { return rt::SteadyClock::now_ns() + 1'000'000'000; }

TEST(PlantBus, LockstepStepsExactlyOncePerCommand) {
  PlantBus bus(lockstep());
  NaoPlant reference(lockstep().plant);  // the same plant, stepped directly on this thread
  EXPECT_EQ(bus.joints(), kNaoJoints);
  hal::JointState state;
  ASSERT_EQ(bus.read(state, soon()), hal::BusStatus::kOk);  // StandInit before any command
  EXPECT_NEAR(state.position_rad[kLKneePitch], reference.sensors().q_rad[kLKneePitch], 1e-12);
  hal::JointCommand cmd = hold(reference);
  cmd.joint[kHeadYaw].position_rad = 0.2;
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(bus.write(cmd), hal::BusStatus::kOk);
    ASSERT_EQ(bus.read(state, soon()), hal::BusStatus::kOk) << "step " << k;
    reference.step(cmd);
  }
  EXPECT_EQ(bus.plant_steps(), 50u);
  EXPECT_EQ(state.stamp_ns, 50 * 10'000'000);
  // Bit-identical to stepping the plant directly: the bus adds nothing to the physics.
  for (int j = 0; j < kNaoJoints; ++j) EXPECT_EQ(state.position_rad[j], reference.sensors().q_rad[j]);
  NaoSensors task;
  ASSERT_TRUE(bus.read_task_sensors(task));
  EXPECT_EQ(task.head_height_m, reference.sensors().head_height_m);
}

TEST(PlantBus, ReadWithoutACommandAnswersTheLatestStateAtOnce) {
  // The JointBus contract: no write since the last read -> the latest state, without waiting.
  PlantBus bus(lockstep());
  NaoPlant reference(lockstep().plant);
  hal::JointState first, again;
  ASSERT_EQ(bus.read(first, soon()), hal::BusStatus::kOk);
  const std::int64_t before = rt::SteadyClock::now_ns();
  ASSERT_EQ(bus.read(again, before + 1'000'000'000), hal::BusStatus::kOk);
  EXPECT_LT(rt::SteadyClock::now_ns() - before, 500'000'000) << "it waited for a reply nobody asked for";
  EXPECT_EQ(again.position_rad[kLKneePitch], first.position_rad[kLKneePitch]);
  // After a write the read is that command's reply: one plant step.
  ASSERT_EQ(bus.write(hold(reference)), hal::BusStatus::kOk);
  ASSERT_EQ(bus.read(again, soon()), hal::BusStatus::kOk);
  EXPECT_EQ(bus.plant_steps(), 1u);
  EXPECT_EQ(bus.timeouts(), 0u);
}

TEST(PlantBus, AReplyNotInByTheDeadlineIsATimeoutWithStaleJoints) {
  PlantBus bus(lockstep());
  NaoPlant reference(lockstep().plant);
  hal::JointState state;
  ASSERT_EQ(bus.read(state, soon()), hal::BusStatus::kOk);
  ASSERT_EQ(bus.write(hold(reference)), hal::BusStatus::kOk);
  // A deadline already past: the plant cannot have answered yet within it (a Simbody step takes
  // far longer than the read's first look at the mailbox), so the read must not wait.
  const hal::BusStatus st = bus.read(state, rt::SteadyClock::now_ns() - 1);
  if (st == hal::BusStatus::kTimeout) {
    EXPECT_EQ(state.status[0], hal::JointStatus::kStale);
    EXPECT_EQ(bus.timeouts(), 1u);
  } else {
    EXPECT_EQ(st, hal::BusStatus::kOk);  // the step was faster than the first look: still a reply
  }
}

TEST(PlantBus, ConstantsComeFromThePlantItBuilt) {
  PlantBus bus(lockstep());
  NaoPlant reference(lockstep().plant);
  EXPECT_EQ(bus.constants().lower_rad, reference.lower_limits_rad());
  EXPECT_EQ(bus.constants().upper_rad, reference.upper_limits_rad());
  EXPECT_EQ(bus.constants().gains.kp_Nm_per_rad, reference.config().gains.kp_Nm_per_rad);
  EXPECT_NEAR(bus.constants().standinit_head_m, reference.sensors().head_height_m, 1e-12);
  EXPECT_NEAR(bus.sensors().head_height_m, reference.sensors().head_height_m, 1e-12);
}

TEST(PlantBus, ResetRequestReturnsToStandInit) {
  PlantBus bus(lockstep());
  hal::JointState state;
  bus.read(state, soon());
  const double knee0 = state.position_rad[kLKneePitch];
  NaoPlant reference(lockstep().plant);
  hal::JointCommand limp = reference.limp_command();
  for (int k = 0; k < 40; ++k) {
    bus.write(limp);
    bus.read(state, soon());
  }
  EXPECT_GT(std::abs(state.position_rad[kLKneePitch] - knee0), 0.05);  // it sagged
  bus.request_reset();
  const hal::JointCommand h = hold(reference);
  bus.write(h);
  ASSERT_EQ(bus.read(state, soon()), hal::BusStatus::kOk);
  EXPECT_NEAR(state.position_rad[kLKneePitch], knee0, 0.01);
}

TEST(PlantBus, PacedModeRunsInRealTime) {
  PlantBusConfig c = lockstep();
  c.mode = PlantBusMode::kPaced;
  // The plant thread starts pacing inside the constructor: the "never ahead" bound is measured from
  // before it; the "keeps up" bound over a window after the (slow, under ASan) set-up.
  const std::int64_t start = rt::SteadyClock::now_ns();
  PlantBus bus(c);
  NaoPlant reference(c.plant);
  bus.write(hold(reference));
  hal::JointState state;
  int fresh = 0;
  const std::int64_t window_start = rt::SteadyClock::now_ns();
  const std::uint64_t steps_at_window_start = bus.plant_steps();
  while (rt::SteadyClock::now_ns() - window_start < 300'000'000)
    if (bus.read(state, rt::SteadyClock::now_ns() + 50'000'000) == hal::BusStatus::kOk) ++fresh;
  const std::int64_t end = rt::SteadyClock::now_ns();
  const std::uint64_t steps = bus.plant_steps();
  bus.stop();
  const std::int64_t periods_since_start = (end - start) / 10'000'000;
  const std::int64_t periods_in_window = (end - window_start) / 10'000'000;
  // Absolute 10 ms deadlines: the plant never runs ahead of the wall clock (one step per elapsed
  // period, plus the first step it takes at once) and keeps up with at least half the periods.
  EXPECT_LE(steps, static_cast<std::uint64_t>(periods_since_start + 1));
  EXPECT_GE(steps - steps_at_window_start, static_cast<std::uint64_t>(periods_in_window / 2));
  EXPECT_GE(fresh, 15);
  EXPECT_EQ(bus.write(hold(reference)), hal::BusStatus::kClosed);
}

TEST(PlantBus, ConstructionFailureIsRethrown) {
  PlantBusConfig c = lockstep();
  c.plant.data_dir = "/nonexistent";
  EXPECT_THROW(PlantBus bus(c), std::runtime_error);
}

}  // namespace
}  // namespace lsps::sim
