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

TEST(PlantBus, LockstepStepsExactlyOncePerCommand) {
  PlantBus bus(lockstep());
  NaoPlant reference(lockstep().plant);  // the same plant, stepped directly on this thread
  EXPECT_EQ(bus.joints(), kNaoJoints);
  hal::JointState state;
  ASSERT_EQ(bus.read(state, 0), hal::BusStatus::kOk);  // StandInit before any command
  EXPECT_NEAR(state.position_rad[kLKneePitch], reference.sensors().q_rad[kLKneePitch], 1e-12);
  hal::JointCommand cmd = hold(reference);
  cmd.position_rad[kHeadYaw] = 0.2;
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(bus.write(cmd), hal::BusStatus::kOk);
    ASSERT_EQ(bus.read(state, 0), hal::BusStatus::kOk) << "step " << k;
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

TEST(PlantBus, ReadWithoutACommandTimesOutStale) {
  PlantBusConfig c = lockstep();
  c.lockstep_timeout_ns = 20'000'000;
  PlantBus bus(c);
  hal::JointState state;
  ASSERT_EQ(bus.read(state, 0), hal::BusStatus::kOk);
  EXPECT_EQ(bus.read(state, 0), hal::BusStatus::kTimeout);
  EXPECT_EQ(state.status[0], hal::JointStatus::kStale);
  EXPECT_EQ(bus.timeouts(), 1u);
}

TEST(PlantBus, ResetRequestReturnsToStandInit) {
  PlantBus bus(lockstep());
  hal::JointState state;
  bus.read(state, 0);
  const double knee0 = state.position_rad[kLKneePitch];
  NaoPlant reference(lockstep().plant);
  hal::JointCommand limp = reference.limp_command();
  for (int k = 0; k < 40; ++k) {
    bus.write(limp);
    bus.read(state, 0);
  }
  EXPECT_GT(std::abs(state.position_rad[kLKneePitch] - knee0), 0.05);  // it sagged
  bus.request_reset();
  const hal::JointCommand h = hold(reference);
  bus.write(h);
  ASSERT_EQ(bus.read(state, 0), hal::BusStatus::kOk);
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
