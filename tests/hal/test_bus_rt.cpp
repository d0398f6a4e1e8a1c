// RT properties of SocketCanBus: no heap allocation in write()/read() (proved with the allocation
// probe from rt/), EAGAIN on send counted and retried within the cycle while the drives run on
// their own thread, and the executor's safe posture within 2 cycles of the drives going silent.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "lsps/alloc_probe.hpp"
#include "lsps/hal/can/candump_log.hpp"
#include "lsps/rt/executor.hpp"
#include "pair_bench.hpp"

using namespace lsps_hal_test;

TEST(BusRt, WriteAndReadDoNotAllocate) {
  ASSERT_TRUE(lsps::alloc_probe::installed());
  PairBenchOptions o;
  o.joints = 25;
  o.interfaces = 2;
  o.stale_cycles_to_fault = 2;
  o.accept_all_ids = true;
  PairBench b(o);
  lsps::hal::can::CandumpLog log;  // the tap path too (queue push only; the writer is not running)
  b.bus.set_tap(&log);
  b.set_all(0.4, 20.0, 0.5);
  std::uint64_t allocations = 0;
  auto armed = [&](auto&& f) {
    lsps::alloc_probe::arm_this_thread();
    f();
    lsps::alloc_probe::disarm_this_thread();
    allocations += lsps::alloc_probe::this_thread_count();
  };
  for (int k = 0; k < 200; ++k) {
    const bool silent = (k % 50) >= 45;  // stale and fault paths too
    armed([&] { b.bus.write(b.cmd); });
    if (k % 20 == 0) {  // malformed and error frames
      can::Frame f = can::make_frame(0x000, 8);
      b.drive[0].send(f);
      f = can::make_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, 8);
      f.data[1] = CAN_ERR_CRTL_TX_WARNING;
      b.drive[1].send(f);
      f = can::make_frame(0x321, 2);
      b.drive[1].send(f);
    }
    if (!silent) b.emulator.service(lsps::hal::monotonic_ns());
    armed([&] { b.bus.read(b.state, lsps::hal::monotonic_ns() + (silent ? 100'000 : 2'000'000)); });
    if (k % 50 == 49) armed([&] { b.bus.clear_faults(); });
  }
  armed([&] { b.bus.send_special(can::SpecialCommand::kEnable); });
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(b.bus.counters().faults_raised, 0U) << "the fault path ran";
  EXPECT_GT(b.bus.counters().wrong_length, 0U);
  EXPECT_GT(b.bus.health(1).errors.error_warning, 0U);
  EXPECT_GT(b.bus.counters().unknown_id, 0U);
}

TEST(BusRt, SendBufferFullIsCountedAndRetriedWithinTheCycle) {
  PairBenchOptions o;
  o.joints = 25;
  o.sndbuf_bytes = 1;  // the kernel's minimum: a few datagrams, then EAGAIN
  PairBench b(o);
  std::atomic<bool> stop{false};
  std::thread drives([&] { b.emulator.run(stop); });
  b.set_all(0.1, 10.0, 0.3);
  int ok = 0;
  for (int k = 0; k < 50; ++k) {
    b.bus.write(b.cmd);
    if (b.bus.read(b.state, lsps::hal::monotonic_ns() + 200'000'000) == BusStatus::kOk) ++ok;
  }
  stop = true;
  drives.join();
  const auto& c = b.bus.counters();
  std::printf("would_block=%llu retries=%llu dropped=%llu polls=%llu\n",
              (unsigned long long)c.send_would_block, (unsigned long long)c.send_retries,
              (unsigned long long)c.send_dropped, (unsigned long long)c.polls);
  EXPECT_GT(c.send_would_block, 0U) << "the tiny send buffer must have filled";
  EXPECT_GT(c.send_retries, 0U);
  EXPECT_EQ(c.send_dropped, 0U) << "every frame left within its cycle";
  EXPECT_EQ(c.frames_sent, 50U * 25);
  EXPECT_EQ(ok, 50);
}

namespace {
using Cap = lsps::rt::Capacity<double, 32, 4, 1, 64, 4, 4>;
using Exec = lsps::rt::Executor<Cap>;
}  // namespace

TEST(BusRt, ExecutorHoldsTheSafePostureWithinTwoCyclesOfSilentDrives) {
  PairBenchOptions o;
  o.joints = 6;
  o.stale_cycles_to_fault = 2;
  PairBench b(o);
  lsps::rt::ExecutorModel<Cap> model;
  lsps::rt::FeatureSettings fs;
  fs.features = 4;
  fs.steps = 64;
  ASSERT_EQ(model.init({o.joints, 4, 1}, fs, 0.001), lsps::rt::Status::kOk);
  model.reset_mode = lsps::rt::ResetMode::kHoldLast;
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  auto exec = std::make_unique<Exec>();
  Cap::JointVector q_meas, q_cmd;
  q_meas.setZero(o.joints);
  q_cmd.setZero(o.joints);
  ASSERT_EQ(exec->init(model, *params, *rollouts, q_meas), lsps::rt::Status::kOk);
  lsps::rt::EpisodeParams<Cap>* ep = params->try_claim();
  ASSERT_NE(ep, nullptr);
  ep->resize(model.size);
  ep->episode_id = 1;
  ep->theta.setConstant(0.3);
  ASSERT_EQ(ep->plan_actions(model.features), lsps::rt::Status::kOk);
  params->publish();
  lsps::rt::NoReward<Cap> reward;
  b.set_all(0.0, 20.0, 0.5);
  // The executor starts by returning to the start posture, then begins the queued episode.
  for (int k = 0; k < 3 && exec->phase() != lsps::rt::Phase::kRunning; ++k) {
    ASSERT_EQ(b.cycle(), BusStatus::kOk);
    for (int j = 0; j < o.joints; ++j) q_meas(j) = b.state.position_rad[j];
    exec->tick(q_meas, !b.state.any_fault(), reward, q_cmd);
  }
  ASSERT_EQ(exec->phase(), lsps::rt::Phase::kRunning);
  int tick_of_fault = -1;
  const int stop_at = 20;
  for (int k = 0; k < 30 && tick_of_fault < 0; ++k) {
    const bool drives_answer = k < stop_at;  // the drives stop at cycle 20
    b.bus.write(b.cmd);
    if (drives_answer) b.emulator.service(lsps::hal::monotonic_ns());
    b.bus.read(b.state, lsps::hal::monotonic_ns() + (drives_answer ? 2'000'000 : 200'000));
    for (int j = 0; j < o.joints; ++j) q_meas(j) = b.state.position_rad[j];
    const lsps::rt::TickStatus ts = exec->tick(q_meas, !b.state.any_fault(), reward, q_cmd);
    if (k < stop_at) {
      ASSERT_EQ(ts, lsps::rt::TickStatus::kRunning) << "cycle " << k;
    } else if (ts == lsps::rt::TickStatus::kFault) {
      tick_of_fault = k;
    }
    for (int j = 0; j < o.joints; ++j) b.cmd.joint[j].position_rad = q_cmd(j);
  }
  ASSERT_GE(tick_of_fault, stop_at);
  EXPECT_LE(tick_of_fault - stop_at + 1, 2) << "safe posture within 2 cycles of the first silent one";
  EXPECT_EQ(exec->phase(), lsps::rt::Phase::kFault);
  EXPECT_EQ(exec->counters().episodes_aborted, 1U);
}
