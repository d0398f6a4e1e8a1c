// The firmware's workload, shared word for word by the Cortex-M7 image and the host reference
// (host/fw_check.cpp), so both run the same seed and parameters: a PePPcEr policy for D = 25 joints,
// P = 19 features, N = 5 latent dimensions; rt::sample_episode draws each episode's Θ on the chip;
// rt::Executor runs it tick by tick against an in-memory joint bus; the rollouts come back through
// rt::SpscQueue and go to a Sink (the semihosting reporter on the chip, a recorder on the host).
// Header-only rt/ parts only: rt/src/realtime.cpp (POSIX threads, mlockall) is not needed.
#pragma once

#include <cmath>
#include <cstdint>

#include "lsps/rt/executor.hpp"
#include "lsps/rt/sampling.hpp"

#ifndef LSPS_FW_STEPS
#define LSPS_FW_STEPS 4
#endif

namespace lsps::fw {

inline constexpr int kJoints = 25;    // D (the NAO H25's joints)
inline constexpr int kFeatures = 19;  // P
inline constexpr int kLatent = 5;     // N
// T, the steps of one episode, and the only capacity free to trade against RAM: every step costs
// (3 D + 1 + P) scalars (planned actions, commands, measurements, reward; feature row).
inline constexpr int kSteps = LSPS_FW_STEPS;
inline constexpr int kEpisodes = 3;
inline constexpr std::uint64_t kSeed = 0x15b5'2025'0007ULL;
inline constexpr double kPeriod_s = 0.01;
// Episode 1 meets a bus fault (joints not ok) at this step, for this many ticks: the abort path runs too.
inline constexpr int kFaultEpisode = 1;
inline constexpr int kFaultStep = 3;
inline constexpr int kFaultTicks = 2;
// Bound on the ticks of one episode (steps + the ramp back + the fault); more means a stuck executor.
inline constexpr int kMaxTicksPerEpisode = 400;

// One parameter slot and one rollout slot: the chip draws an episode only after the previous one was
// read back, so deeper channels would only hold copies of Θ (see toolchain/README.md).
template <class Scalar>
using FirmwareCapacity = rt::Capacity<Scalar, kJoints, kFeatures, kLatent, kSteps, 1, 1>;

// The joint bus of the example: D drives behind a memory interface instead of CAN. Each drive
// follows its command as a first-order lag (the measurement moves half-way to the command per tick);
// read() reports the joints not ok while a fault is injected.
template <class Cap>
class MemoryJointBus {
 public:
  using Scalar = typename Cap::Scalar;
  using JointVector = typename Cap::JointVector;

  void reset(const JointVector& q0_rad) noexcept { q_meas_rad_ = q0_rad; }
  void inject_fault(int ticks) noexcept { fault_ticks_left_ = ticks; }
  // Returns false when the joints are not ok this tick (stale measurements).
  bool read(JointVector& q_meas_rad) noexcept {
    q_meas_rad = q_meas_rad_;
    if (fault_ticks_left_ > 0) {
      --fault_ticks_left_;
      return false;
    }
    return true;
  }
  void write(const JointVector& q_cmd_rad) noexcept {
    q_meas_rad_ += Scalar(0.5) * (q_cmd_rad - q_meas_rad_);
  }

 private:
  JointVector q_meas_rad_;
  int fault_ticks_left_ = 0;
};

// Reward: minus the squared distance of the measured posture to a goal posture (ten times at the end).
template <class Cap>
struct ReachPostureTask {
  using Scalar = typename Cap::Scalar;
  using JointVector = typename Cap::JointVector;
  JointVector goal_rad;
  Scalar step_reward(int, const JointVector&, const JointVector& q_meas_rad) noexcept {
    return -(q_meas_rad - goal_rad).squaredNorm();
  }
  Scalar terminal_reward(const JointVector& q_meas_rad) noexcept {
    return Scalar(-10) * (q_meas_rad - goal_rad).squaredNorm();
  }
};

// The learner's side of the example: the policy (M, W, σ²) and the sampler's random stream. On a
// robot this lives on the robot computer and Θ arrives over a link; the firmware keeps it in a RAM
// region of its own so that the executor's budget is measured (and linker-checked) without it.
template <class Cap>
struct LearnerSide {
  rt::PolicyParams<Cap> policy;
  rt::Rng rng{kSeed};
};

// The executor's side: everything the real-time loop needs on the chip.
template <class Cap>
struct Scenario {
  using Scalar = typename Cap::Scalar;
  using Exec = rt::Executor<Cap>;

  rt::ExecutorModel<Cap> model;
  typename Exec::ParamsChannel params;
  typename Exec::RolloutChannel rollouts;
  Exec executor;
  MemoryJointBus<Cap> bus;
  ReachPostureTask<Cap> task;
  typename Cap::JointVector q_meas_rad;
  typename Cap::JointVector q_cmd_rad;

  // Deterministic parameters from closed formulas (computed in double, then rounded to Scalar).
  rt::Status setup(LearnerSide<Cap>& learner) noexcept {
    const rt::PolicySize size{kJoints, kFeatures, kLatent};
    rt::PolicyParams<Cap>& policy = learner.policy;
    rt::Status st = policy.resize(size);
    if (!rt::ok(st)) return st;
    for (int j = 0; j < kJoints; ++j) {
      for (int k = 0; k < kFeatures; ++k)
        policy.mean(j, k) = static_cast<Scalar>(0.4 * std::sin(0.7 * j + 0.3 * k));
      for (int n = 0; n < kLatent; ++n)
        policy.projection(j, n) = static_cast<Scalar>(0.05 * std::cos(1.3 * j - 0.9 * n));
      policy.variance(j) = static_cast<Scalar>(0.002 * (1 + j % 4));
    }
    rt::FeatureSettings features;
    features.features = kFeatures;
    features.steps = kSteps;
    st = model.init(size, features, kPeriod_s);
    if (!rt::ok(st)) return st;
    model.action_mode = rt::ActionMode::kAbsolute;
    model.reset_mode = rt::ResetMode::kRampToStart;
    task.goal_rad.resize(kJoints);
    for (int j = 0; j < kJoints; ++j) {
      model.position_min_rad(j) = static_cast<Scalar>(-0.35);
      model.position_max_rad(j) = static_cast<Scalar>(0.35);
      model.velocity_max_rad_s(j) = static_cast<Scalar>(8.0 + j % 5);  // 0.08..0.12 rad per tick
      model.start_posture_rad(j) = static_cast<Scalar>(0.01 * (j - 12));
      task.goal_rad(j) = static_cast<Scalar>(0.2 * std::cos(0.5 * j));
    }
    q_meas_rad = model.start_posture_rad;
    q_cmd_rad = model.start_posture_rad;
    bus.reset(q_meas_rad);
    return executor.init(model, params, rollouts, q_cmd_rad);
  }

  // Runs kEpisodes episodes; each plan goes to sink.plan(episode, params) before it is queued, each
  // rollout to sink.rollout(episode, record) before its slot is freed.
  template <class Sink>
  rt::Status run(LearnerSide<Cap>& learner, Sink& sink) noexcept {
    for (int e = 0; e < kEpisodes; ++e) {
      rt::EpisodeParams<Cap>* slot = params.try_claim();
      if (slot == nullptr) return rt::Status::kChannelFull;
      rt::Status st = rt::sample_episode(learner.policy, learner.rng, static_cast<std::uint64_t>(e), *slot);
      if (!rt::ok(st)) return st;
      st = slot->plan_actions(model.features);  // the learner's side plans a_t = Θ φ_t
      if (!rt::ok(st)) return st;
      sink.plan(e, *slot);
      params.publish();
      bool fault_armed = e == kFaultEpisode;
      rt::RolloutRecord<Cap>* record = nullptr;
      for (int tick = 0; record == nullptr; ++tick) {
        if (tick == kMaxTicksPerEpisode) return rt::Status::kChannelEmpty;
        if (fault_armed && executor.phase() == rt::Phase::kRunning && executor.step() == kFaultStep) {
          bus.inject_fault(kFaultTicks);
          fault_armed = false;
        }
        const bool joints_ok = bus.read(q_meas_rad);
        executor.tick(q_meas_rad, joints_ok, task, q_cmd_rad);
        bus.write(q_cmd_rad);
        record = rollouts.try_peek();
      }
      sink.rollout(e, *record);
      rollouts.release();
    }
    // Bring the robot back to the start posture before reporting the executor's counters.
    for (int tick = 0; executor.phase() != rt::Phase::kHolding; ++tick) {
      if (tick == kMaxTicksPerEpisode) return rt::Status::kInvalidSetting;
      const bool joints_ok = bus.read(q_meas_rad);
      executor.tick(q_meas_rad, joints_ok, task, q_cmd_rad);
      bus.write(q_cmd_rad);
    }
    return rt::Status::kOk;
  }
};

}  // namespace lsps::fw
