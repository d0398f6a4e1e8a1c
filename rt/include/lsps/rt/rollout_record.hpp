// One finished (or aborted) episode, as the RT thread publishes it to the learner: what happened —
// the commanded and measured joint positions, the rewards, the flags and counts. Not what was asked
// (Θ, Z, E and the planned raw actions a_t = Θ φ_t): the learner sent those and keeps them, and
// joins them to the record by episode_id (learner/rt_bridge.hpp), so that starting an episode
// copies nothing and a tick writes two rows, not three.
// Written in place in an SpscQueue slot by the executor; fixed capacity.
#pragma once

#include <cstdint>

#include "lsps/rt/episode_params.hpp"

namespace lsps::rt {

template <class Cap>
struct RolloutRecord {
  using Scalar = typename Cap::Scalar;
  PolicySize size{};
  std::uint64_t episode_id = 0;
  std::uint64_t policy_version = 0;
  bool evaluation = false;
  bool completed = false;         // all T steps ran and the terminal reward was taken
  bool aborted = false;           // a bus fault cut it short: the learner must not use it
  bool reward_nonfinite = false;  // the task returned NaN/Inf: the learner must reject it
  int steps = 0;                  // steps recorded (T when completed)

  typename Cap::JointVector start_q_cmd_rad;  // the posture the episode started from
  typename Cap::StepByJoint q_cmd_rad;        // commanded positions after limits, T × D
  typename Cap::StepByJoint q_meas_rad;       // measured positions at the tick of step t, T × D
  typename Cap::StepVector rewards;           // r_t for the action of step t (observed at t + 1)
  Scalar terminal_reward = Scalar(0);         // r_{T+1} of the final state

  // Per-episode counts of the executor's interventions.
  std::uint32_t position_clamps = 0;
  std::uint32_t velocity_clamps = 0;
  std::uint32_t nonfinite_actions = 0;

  // Sum of all rewards (the return R of eq. 2).
  Scalar total_return() const noexcept {
    return rewards.head(steps).sum() + terminal_reward;
  }
};

}  // namespace lsps::rt
