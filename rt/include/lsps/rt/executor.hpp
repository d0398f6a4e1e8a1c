// The policy executor: one call of tick() per control period. Allocation-free, lock-free and
// exception-free; every size is bounded by the Capacity. Usable from our PeriodicLoop or from a
// control stack's own real-time callback (libfranka-style control callback, ros2_control update()).
//
// Episode cycle (never blocks):
//   holding   — command the hold posture; as soon as the learner has queued EpisodeParams and the
//               rollout channel has a free slot, start the episode (in the same tick). Otherwise
//               count "learner late" (or "rollout back-pressure") and keep holding.
//   running   — step t < T: a_t is row t of the episode's planned actions (Θ φ_t, computed on the
//               learner's side: EpisodeParams::plan_actions), target = a_t or q_{t-1} + a_t, non-finite targets rejected
//               (hold that joint), rate-limited by the velocity limit, clamped to position limits;
//               the reward of step t-1 is taken from this tick's measurement. At t = T (after
//               ExecutorModel::hold_steps more ticks holding the last command, if any): the terminal
//               reward, publish the rollout, go to returning. The episode's parameter slot is
//               held (not copied) while it runs and released when its rollout is published.
//   returning — back to the start posture per ResetMode, then holding.
//   fault     — a bus fault (joints not ok): the in-flight rollout is published marked aborted, the
//               last commanded posture is held; when the joints are ok again, returning.
//
// The task supplies the reward through a fixed-size functor with
//   Scalar step_reward(int t, const JointVector& q_cmd_rad, const JointVector& q_meas_rad) noexcept;
//   Scalar terminal_reward(const JointVector& q_meas_rad) noexcept;
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/executor_model.hpp"
#include "lsps/rt/joint_pass.hpp"
#include "lsps/rt/rollout_record.hpp"
#include "lsps/rt/spsc_queue.hpp"

// The tick's non-finite checks (x − x == 0) are what keeps a NaN or an overflow from reaching a
// drive; -ffast-math lets the compiler assume them away.
#if defined(__FAST_MATH__)
#error "lsps/rt/executor.hpp must not be compiled with -ffast-math (it removes the non-finite checks)"
#endif

namespace lsps::rt {

enum class Phase : std::uint8_t { kHolding, kRunning, kReturning, kFault };

enum class TickStatus : std::uint8_t {
  kEpisodeStarted, // this tick began an episode: its command is the episode's first action
  kRunning,        // an action of the current episode was commanded
  kEpisodeDone,    // this tick closed an episode and published its rollout
  kHolding,        // holding, nothing to run yet (learner late or back-pressure counted)
  kReturning,      // moving back to the start posture
  kFault,          // bus fault: holding the last commanded posture
  kNotInitialised, // init() was not called or failed
};

struct ExecutorCounters {
  std::uint64_t ticks = 0;
  std::uint64_t episodes_started = 0;
  std::uint64_t episodes_completed = 0;
  std::uint64_t episodes_aborted = 0;
  std::uint64_t learner_late_ticks = 0;         // holding because no EpisodeParams was queued
  std::uint64_t rollout_backpressure_ticks = 0; // holding because the rollout channel was full
  std::uint64_t params_rejected = 0;            // EpisodeParams of the wrong size or non-finite
  std::uint64_t position_clamps = 0;
  std::uint64_t velocity_clamps = 0;
  std::uint64_t nonfinite_actions = 0;
  std::uint64_t nonfinite_rewards = 0;
  std::uint64_t fault_ticks = 0;
};

// Reward functor for tasks that score episodes elsewhere (all rewards zero).
template <class Cap>
struct NoReward {
  using Scalar = typename Cap::Scalar;
  using JointVector = typename Cap::JointVector;
  Scalar step_reward(int, const JointVector&, const JointVector&) noexcept { return Scalar(0); }
  Scalar terminal_reward(const JointVector&) noexcept { return Scalar(0); }
};

template <class Cap>
class Executor {
 public:
  using Scalar = typename Cap::Scalar;
  using JointVector = typename Cap::JointVector;
  using ParamsChannel = SpscQueue<EpisodeParams<Cap>, Cap::kParamSlots>;
  using RolloutChannel = SpscQueue<RolloutRecord<Cap>, Cap::kRolloutSlots>;

  // `model` and the channels must outlive the executor. Starts in `returning` towards the start
  // posture from `initial_q_cmd_rad` (the robot's posture now).
  Status init(const ExecutorModel<Cap>& model, ParamsChannel& params_in,
              RolloutChannel& rollouts_out, const JointVector& initial_q_cmd_rad) noexcept {
    const Status st = model.validate();
    if (!ok(st)) return st;
    if (initial_q_cmd_rad.size() != model.size.joints) return Status::kInvalidSize;
    if (!all_finite(initial_q_cmd_rad)) return Status::kNonFinite;
    model_ = &model;
    params_in_ = &params_in;
    rollouts_out_ = &rollouts_out;
    last_cmd_ = initial_q_cmd_rad;
    // Largest change of the command per tick (+inf where there is no rate limit).
    max_step_ = model.velocity_max_rad_s * model.period_s;
#if defined(LSPS_RT_AVX2_JOINT_PASS)
    if constexpr (std::is_same_v<Scalar, double>) fast_pass_ = best_joint_pass();
#endif
    phase_ = Phase::kReturning;
    record_ = nullptr;
    params_ = nullptr;
    step_ = 0;
    counters_ = ExecutorCounters{};
    return Status::kOk;
  }

  // One control period. `q_meas_rad`: the joints' measured positions this tick; `joints_ok`: false
  // when the bus reports a stale-beyond-limit or faulted joint. Writes the command to `q_cmd_rad`.
  template <class Task>
  TickStatus tick(const JointVector& q_meas_rad, bool joints_ok, Task& task,
                  JointVector& q_cmd_rad) noexcept {
    if (model_ == nullptr) return TickStatus::kNotInitialised;
    ++counters_.ticks;
    TickStatus result = TickStatus::kHolding;
    if (!joints_ok) {
      ++counters_.fault_ticks;
      if (phase_ == Phase::kRunning) abort_episode();
      phase_ = Phase::kFault;
    }
    switch (phase_) {
      case Phase::kFault:
        if (joints_ok) {
          phase_ = Phase::kReturning;
          result = return_to_start();
        } else {
          result = TickStatus::kFault;
        }
        break;
      case Phase::kReturning: result = return_to_start(); break;
      case Phase::kHolding:
        if (try_begin_episode()) {
          result = run_step(q_meas_rad, task);
          if (result == TickStatus::kRunning) result = TickStatus::kEpisodeStarted;
        }
        break;
      case Phase::kRunning: result = run_step(q_meas_rad, task); break;
    }
    q_cmd_rad = last_cmd_;
    return result;
  }

  Phase phase() const noexcept { return phase_; }
  int step() const noexcept { return step_; }
  // The id of the running episode (or of the last one), for plants that reset per episode.
  std::uint64_t episode_id() const noexcept { return episode_id_; }
  const ExecutorCounters& counters() const noexcept { return counters_; }
  const ExecutorModel<Cap>* model() const noexcept { return model_; }

 private:
  // Starting an episode costs what any tick costs: no copy of Θ, Z or E (they stay with the learner)
  // and no pass over the plan (its sizes are checked; plan_actions checked its values).
  bool try_begin_episode() noexcept {
    for (;;) {
      EpisodeParams<Cap>* params = params_in_->try_peek();
      if (params == nullptr) {
        ++counters_.learner_late_ticks;
        warm_next_episode(nullptr);  // the queue was just looked at: only the rollout slot to warm
        return false;
      }
      if (!params->planned_for(model_->size.joints, model_->size.features, model_->features.steps())) {
        ++counters_.params_rejected;
        params_in_->release();
        continue;
      }
      record_ = rollouts_out_->try_claim();
      if (record_ == nullptr) {
        ++counters_.rollout_backpressure_ticks;
        return false;
      }
      RolloutRecord<Cap>& r = *record_;
      r.size = params->size;
      r.episode_id = params->episode_id;
      r.policy_version = params->policy_version;
      r.evaluation = params->evaluation;
      r.completed = false;
      r.aborted = false;
      r.reward_nonfinite = false;
      r.steps = 0;
      r.start_q_cmd_rad = last_cmd_;
      const int steps = model_->features.steps();
      const int joints = model_->size.joints;
      r.q_cmd_rad.resize(steps, joints);
      r.q_meas_rad.resize(steps, joints);
      r.rewards.resize(steps);  // each step zeroes its own slot (an aborted record ends zeroed)
      r.terminal_reward = Scalar(0);
      r.position_clamps = r.velocity_clamps = r.nonfinite_actions = 0;
      episode_id_ = params->episode_id;
      params_ = params;  // held until the rollout is published
      ++counters_.episodes_started;
      step_ = 0;
      phase_ = Phase::kRunning;
      return true;
    }
  }

  template <class Task>
  TickStatus run_step(const JointVector& q_meas_rad, Task& task) noexcept {
    RolloutRecord<Cap>& r = *record_;
    const int steps = model_->features.steps();
    if (step_ > 0 && step_ <= steps) store_reward(r.rewards(step_ - 1), task.step_reward(step_ - 1, last_cmd_, q_meas_rad));
    if (step_ >= steps) {
      // The hold after the actions (ExecutorModel::hold_steps): the last command stays, and the
      // terminal reward comes from the measurement at its end.
      if (step_ < steps + model_->hold_steps) {
        ++step_;
        return TickStatus::kRunning;
      }
      store_reward(r.terminal_reward, task.terminal_reward(q_meas_rad));
      r.steps = steps;
      r.completed = true;
      rollouts_out_->publish();
      release_params();
      record_ = nullptr;
      ++counters_.episodes_completed;
      phase_ = Phase::kReturning;
      return TickStatus::kEpisodeDone;
    }
    // One fused, branch-free pass over the joints (a tick touches each joint's data once;
    // joint_pass.hpp): the command and the record's two rows (the raw action is the plan's, which
    // the learner kept), and the interventions counted. The AVX2 build of the pass when init found
    // it (doubles on x86-64), else the inline baseline one.
    JointPassArgs<Scalar> io;
    io.action = params_->actions.row(step_).data();
    io.max_step = max_step_.data();
    io.pos_min = model_->position_min_rad.data();
    io.pos_max = model_->position_max_rad.data();
    io.meas = q_meas_rad.data();
    io.last = last_cmd_.data();
    io.cmd_row = r.q_cmd_rad.row(step_).data();
    io.meas_row = r.q_meas_rad.row(step_).data();
    io.flags = flags_;
    io.joints = model_->size.joints;
    io.increment = model_->action_mode == ActionMode::kIncrement ? Scalar(1) : Scalar(0);
    const std::uint32_t packed = run_joint_pass(io);
    const std::uint32_t nonfinite = packed & 0xffu, rate_clamped = (packed >> 8) & 0xffu,
                        position_clamped = (packed >> 16) & 0xffu;
    r.velocity_clamps += rate_clamped;
    counters_.velocity_clamps += rate_clamped;
    r.position_clamps += position_clamped;
    counters_.position_clamps += position_clamped;
    r.nonfinite_actions += nonfinite;
    counters_.nonfinite_actions += nonfinite;
    r.rewards(step_) = Scalar(0);  // observed at the next tick (or never, if the episode aborts)
    r.steps = ++step_;
    return TickStatus::kRunning;
  }

  std::uint32_t run_joint_pass(const JointPassArgs<Scalar>& io) const noexcept {
#if defined(LSPS_RT_AVX2_JOINT_PASS)
    if constexpr (std::is_same_v<Scalar, double>)
      if (fast_pass_ != nullptr) return fast_pass_(io);
#endif
    return joint_pass<Scalar>(io);
  }

  void store_reward(Scalar& slot, Scalar value) noexcept {
    if (!std::isfinite(static_cast<double>(value))) {
      record_->reward_nonfinite = true;
      ++counters_.nonfinite_rewards;
    }
    slot = value;
  }

  void abort_episode() noexcept {
    record_->aborted = true;
    rollouts_out_->publish();
    release_params();
    record_ = nullptr;
    ++counters_.episodes_aborted;
  }

  void release_params() noexcept {
    params_in_->release();
    params_ = nullptr;
  }

  TickStatus return_to_start() noexcept {
    switch (model_->reset_mode) {
      case ResetMode::kHoldLast: break;
      case ResetMode::kJumpToStart: last_cmd_ = model_->start_posture_rad; break;
      case ResetMode::kRampToStart: {
        bool arrived = true;
        const Scalar dt = model_->period_s;
        for (int j = 0; j < model_->size.joints; ++j) {
          const Scalar max_step = model_->velocity_max_rad_s(j) * dt;
          const Scalar error = model_->start_posture_rad(j) - last_cmd_(j);
          if (error > max_step) {
            last_cmd_(j) += max_step;
            arrived = false;
          } else if (-error > max_step) {
            last_cmd_(j) -= max_step;
            arrived = false;
          } else {
            last_cmd_(j) = model_->start_posture_rad(j);
          }
        }
        if (!arrived) return TickStatus::kReturning;
        break;
      }
    }
    phase_ = Phase::kHolding;
    warm_next_episode(params_in_->try_peek());
    return TickStatus::kReturning;
  }

  // A tick that holds (before every episode) asks for the cache lines the next episode's first tick
  // touches: the rollout slot's header, its rows 0 and the sizes stored after each table, the
  // parameter slot's header and plan row 0. They were last written by the learner (other core) or
  // many episodes ago; without this the first tick of an episode waited for them (2.0–2.2× a
  // median tick; with it 1.2–1.3×, bench/rt BM_TickProfile). A hint only: nothing is claimed or read.
  // `params` is the parameter slot the caller peeked (nullptr: none waiting).
  void warm_next_episode(const EpisodeParams<Cap>* params) const noexcept {
    (void)params;  // without __builtin_prefetch there is nothing to warm
#if defined(__GNUC__)
    if (const RolloutRecord<Cap>* r = rollouts_out_->try_claim()) {
      const char* lines[] = {reinterpret_cast<const char*>(r),
                             reinterpret_cast<const char*>(r->start_q_cmd_rad.data()),
                             reinterpret_cast<const char*>(r->q_cmd_rad.data()),
                             reinterpret_cast<const char*>(r->q_meas_rad.data()),
                             reinterpret_cast<const char*>(&r->q_cmd_rad) + sizeof(r->q_cmd_rad) - 16,
                             reinterpret_cast<const char*>(&r->q_meas_rad) + sizeof(r->q_meas_rad) - 16,
                             reinterpret_cast<const char*>(&r->rewards) + sizeof(r->rewards) - 16,
                             reinterpret_cast<const char*>(r->rewards.data())};
      for (const char* p : lines) __builtin_prefetch(p, 1);
    }
    if (const EpisodeParams<Cap>* p = params) {
      __builtin_prefetch(p, 0);
      __builtin_prefetch(reinterpret_cast<const char*>(&p->actions) + sizeof(p->actions) - 16, 0);
      __builtin_prefetch(p->actions.data(), 0);
      __builtin_prefetch(p->actions.data() + 8, 0);
      __builtin_prefetch(p->actions.data() + 16, 0);
      __builtin_prefetch(p->actions.data() + 24, 0);
    }
#endif
  }

  const ExecutorModel<Cap>* model_ = nullptr;
  ParamsChannel* params_in_ = nullptr;
  RolloutChannel* rollouts_out_ = nullptr;
  RolloutRecord<Cap>* record_ = nullptr;  // the claimed slot of the running episode
  const EpisodeParams<Cap>* params_ = nullptr;  // the peeked slot of the running episode
  // Per joint, this tick's interventions as three 8-bit fields (non-finite, rate, position).
  static_assert(Cap::kMaxJoints < 256, "Executor: the per-tick clamp counts are packed 8-bit fields");
  Scalar flags_[Cap::kMaxJoints] = {};
#if defined(LSPS_RT_AVX2_JOINT_PASS)
  JointPassFn fast_pass_ = nullptr;  // the AVX2 pass, when the CPU has it (doubles only)
#endif
  JointVector max_step_;
  JointVector last_cmd_;
  Phase phase_ = Phase::kHolding;
  int step_ = 0;
  std::uint64_t episode_id_ = 0;
  ExecutorCounters counters_{};
};

}  // namespace lsps::rt
