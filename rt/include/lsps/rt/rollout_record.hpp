// One finished (or aborted) episode, as the RT thread publishes it to the learner: the noise it was
// drawn with (Z, E) and Θ, the raw actions a_t = Θ φ_t, the commanded and measured joint positions,
// and the rewards. Written in place in an SpscQueue slot by the executor; fixed capacity.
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

  typename Cap::JointByFeature theta;
  typename Cap::FeatureByLatent latent_z;
  typename Cap::JointByFeature noise_e;
  typename Cap::JointVector start_q_cmd_rad;  // the posture the episode started from
  typename Cap::StepByJoint actions;          // a_t = Θ φ_t before mode and limits, T × D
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
