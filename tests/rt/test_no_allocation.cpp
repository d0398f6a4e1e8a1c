// Proof of the RT rule "no heap allocation": the RT thread arms the allocation probe, then runs the
// executor in the periodic loop (virtual clock) for >= 10,000 ticks spanning >= 20 episodes, while a
// learner thread samples EpisodeParams and drains RolloutRecords. The probe must count zero. The
// control test injects one allocation into the tick and the probe must see it — so the zero above
// is a measurement, not an accident of the hook.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>

#include "lsps/alloc_probe.hpp"
#include "lsps/rt/rt.hpp"

namespace rt = lsps::rt;
using Cap = rt::DefaultCapacity;
using Exec = rt::Executor<Cap>;
using JV = Cap::JointVector;

namespace {

struct CircleReward {
  bool inject_allocation = false;
  double step_reward(int t, const JV& q_cmd, const JV&) noexcept {
    if (inject_allocation && t == 3) {
      auto* volatile p = new int(t);  // the injected fault
      delete p;
    }
    return std::exp(-q_cmd.squaredNorm() * 1e-3);
  }
  double terminal_reward(const JV& q) noexcept { return q.sum(); }
};

struct RunResult {
  std::uint64_t allocations = 0;
  std::uint64_t ticks = 0;
  std::uint64_t episodes = 0;
  std::uint64_t rollouts_received = 0;
};

RunResult run_rt_and_learner(bool inject) {
  constexpr int kJoints = 25, kFeatures = 19, kLatent = 5, kSteps = 50;
  auto model = std::make_unique<rt::ExecutorModel<Cap>>();
  rt::FeatureSettings fs;
  fs.features = kFeatures;
  fs.steps = kSteps;
  EXPECT_EQ(model->init({kJoints, kFeatures, kLatent}, fs, 0.01), rt::Status::kOk);
  model->action_mode = rt::ActionMode::kIncrement;
  model->reset_mode = rt::ResetMode::kRampToStart;
  model->velocity_max_rad_s.setConstant(2.0);
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  auto exec = std::make_unique<Exec>();
  EXPECT_EQ(exec->init(*model, *params, *rollouts, JV::Zero(kJoints)), rt::Status::kOk);

  auto policy = std::make_unique<rt::PolicyParams<Cap>>();
  policy->resize({kJoints, kFeatures, kLatent});
  policy->variance.setConstant(1e-4);
  policy->projection.setConstant(0.01);

  // The loop runs until both floors are reached: at least kMinTicks ticks and kMinEpisodes whole
  // episodes. How many ticks that takes depends on how fast the learner thread refills the params
  // channel (slow under TSan on a loaded machine; the executor holds meanwhile), so the tick count
  // is bounded by kMaxTicks rather than fixed.
  constexpr std::uint64_t kMinTicks = 12'000, kMinEpisodes = 25, kMaxTicks = 20'000'000;
  std::atomic<bool> rt_done{false};
  RunResult result;
  std::thread learner([&] {
    rt::Rng rng(11);
    auto ep = std::make_unique<rt::EpisodeParams<Cap>>();
    std::uint64_t next_id = 0;
    while (!rt_done.load(std::memory_order_acquire)) {
      if (params->size_approx() < 4) {
        rt::sample_episode(*policy, rng, next_id++, *ep);
        ep->plan_actions(model->features);
        params->try_push(*ep);
      }
      while (rt::RolloutRecord<Cap>* r = rollouts->try_peek()) {
        if (r->completed) ++result.rollouts_received;
        rollouts->release();
      }
      std::this_thread::yield();
    }
    // The last rollouts may arrive after the RT thread stopped.
    while (rt::RolloutRecord<Cap>* r = rollouts->try_peek()) {
      if (r->completed) ++result.rollouts_received;
      rollouts->release();
    }
  });
  std::thread rt_thread([&] {
    rt::VirtualClock clock;
    rt::PeriodicLoop<rt::VirtualClock> loop(clock, 10'000'000);
    CircleReward reward;
    reward.inject_allocation = inject;
    JV q_meas = JV::Zero(kJoints), q_cmd = JV::Zero(kJoints);
    rt::Rng rt_rng(5);
    auto rt_sample = std::make_unique<rt::EpisodeParams<Cap>>();
    lsps::alloc_probe::arm_this_thread();
    loop.run([&](const rt::TickInfo& info) noexcept {
      exec->tick(q_meas, true, reward, q_cmd);
      q_meas = q_cmd;
      // Sampling is allocation-free too (it may run on the RT side in an embedding).
      if (info.index % 1000 == 0) rt::sample_episode(*policy, rt_rng, 0, *rt_sample);
      if (exec->phase() == rt::Phase::kHolding) std::this_thread::yield();  // let the learner run
      return info.index + 1 < kMinTicks || exec->counters().episodes_completed < kMinEpisodes;
    }, kMaxTicks);
    lsps::alloc_probe::disarm_this_thread();
    result.allocations = lsps::alloc_probe::this_thread_count();
    result.ticks = exec->counters().ticks;
    result.episodes = exec->counters().episodes_completed;
    rt_done.store(true, std::memory_order_release);
  });
  rt_thread.join();
  learner.join();
  return result;
}

}  // namespace

TEST(NoAllocation, RtThreadAllocatesNothingOverTenThousandTicksAndTwentyEpisodes) {
  ASSERT_TRUE(lsps::alloc_probe::installed());
  const RunResult r = run_rt_and_learner(false);
  EXPECT_GE(r.ticks, 10'000u);
  EXPECT_GE(r.episodes, 20u);
  EXPECT_GE(r.rollouts_received, 20u);
  EXPECT_EQ(r.allocations, 0u);
}

TEST(NoAllocation, TheProbeCatchesAnAllocationInjectedIntoTheTick) {
  const RunResult r = run_rt_and_learner(true);
  EXPECT_GE(r.episodes, 20u);
  // One injected allocation per episode: the probe must see every one of them.
  EXPECT_GE(r.allocations, r.episodes);
}
