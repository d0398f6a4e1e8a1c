// sim::OneLegStand: the paper's stand-on-one-leg task (section V-B, eq. 25) on the Simbody NAO.
//
//   R = exp(α·h + β·rf − γ·lf − λ_MAX),  λ_MAX = α·h_max + β·rf_max  (so R ≤ 1)
//
// h: head height (HeadPitch axis) at the episode's end, clipped to [0, h_max];
// rf, lf: right / left sole clearance at the end (mean of the four sole-corner heights, each clipped
// at 0), rf clipped to [0, rf_max]. Values and their reasons: sim/README.md.
//
// Actions (the paper's choice): the change of the 25 joint targets per 10 ms step,
// q_t = q_{t−1} + Θ·φ_t, from StandInit, rate-limited to the joint speed limits and clamped to the
// joint limits: rt::Executor in ActionMode::kIncrement (set_one_leg_stand_actions). Every episode
// of Θ — the training run's, the offline runner's, the filmstrip's, the benchmarks' — is that
// executor's, ticked by hal::ControlStep with sim::OneLegStandTask: one episode step.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "lsps/rt/capacity.hpp"
#include "lsps/rt/executor_model.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/rt/rollout_record.hpp"
#include "lsps/sim/nao_constants.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {

struct OneLegStandReward {
  double alpha_per_m = 30.0;  // head height weight
  double beta_per_m = 50.0;   // right-foot clearance weight
  double gamma_per_m = 50.0;  // left-foot clearance penalty
  double head_max_m = 0.46;   // head height with straight legs (zero pose, 459.5 mm)
  double right_foot_max_m = 0.08;
  // rf = (1 − share)·(mean of the four corners) + share·(lowest corner), each clipped at 0, then
  // clipped to right_foot_max_m. 0 (the default): the mean alone, which rises as soon as the heel
  // lifts (a graded signal from StandInit) but also pays for a tilted sole whose low corner stays
  // down — with the clip on the mean, learning stops at a strongly tilted sole. A share > 0 keeps
  // the graded start and makes the lowest corner, what a one-leg stand needs, pay too.
  double right_foot_lowest_share = 0.0;
  // A steeper head term below head_low_m (0, the default: none): each metre of head below it costs
  // alpha_low_per_m more, on top of α. R stays ≤ 1 (λ_MAX unchanged). Why: a crouch that lifts the
  // foot higher pays under one slope (1 cm of head costs α·0.01, 1.2 cm of lift buys as much at
  // α = 60, β = 50), and raising α everywhere slows the lift; with head_low_m at the task's success
  // bar (0.95 of the standing head) the head may move freely above it and a crouch below it does
  // not pay.
  double head_low_m = 0.0;
  double alpha_low_per_m = 0.0;
  // A term w·(s_L − 1) in the exponent, s_L = the left sole's share of both soles' normal force
  // (the NAO's FSRs; 0 when neither sole touches), 0 (the default): none. Why: eq. 25 is flat while
  // the right foot is down — moving the weight over the left foot, which a one-leg stand has to do
  // first, changes no height — and this term sees that shift. It is 0 wherever the right sole
  // carries nothing, so every one-leg stand scores as under eq. 25, and R stays <= 1.
  double load_share_weight = 0.0;

  double lambda_max() const { return alpha_per_m * head_max_m + beta_per_m * right_foot_max_m; }
  // The right-foot height the reward uses (before the clip to right_foot_max_m).
  double right_foot_m(const NaoSensors& s) const noexcept;
  // s_L of the load term: left / (left + right) sole force, clipped to [0, 1]; 0 if the sum is not
  // positive (both feet off the floor). Non-finite forces give NaN.
  static double left_load_share(const NaoSensors& s) noexcept;
  // Non-finite inputs give NaN (the caller counts and rejects the episode).
  double operator()(double head_m, double right_foot_m, double left_foot_m) const noexcept;
  double operator()(const NaoSensors& s) const noexcept;
};

// Sole clearance used by the reward: mean of the foot's four corner heights, each clipped at 0.
double right_foot_clearance_m(const NaoSensors& s) noexcept;
double left_foot_clearance_m(const NaoSensors& s) noexcept;

struct OneLegStandSettings {
  int steps = 200;     // T: 2 s at 100 Hz
  int features = 10;   // P time-dependent normalised Gaussians over the episode
  double feature_width = 0.0;  // their width in phase units; <= 0: the centre spacing (rt::FeatureSettings)
  int hold_steps = 0;  // ticks holding the last command after the actions, before the reward (rt::ExecutorModel)
  double hold_mean_share = 0.0;  // κ: the reward's share that is R's mean over the hold (sim::OneLegStandTask)
  OneLegStandReward reward;
  double fallen_head_fraction = 0.5;  // "fallen": head below this fraction of StandInit height
};

// What one episode gives.
struct OneLegStandResult {
  double reward = 0.0;
  double head_height_m = 0.0;
  double right_foot_m = 0.0;      // mean of the sole corners (the reward's rf when right_foot_lowest_share = 0)
  double left_foot_m = 0.0;
  double right_foot_min_m = 0.0;  // lowest right sole corner (the "foot above the ground")
  double min_head_height_m = 0.0;  // lowest head height during the episode
  bool fallen = false;
  std::int64_t position_clamps = 0;
  std::int64_t velocity_clamps = 0;
};

using NaoCap = rt::DefaultCapacity;  // = hal::RunCapacity: the executor the robot runs
using NaoTheta = NaoCap::JointByFeature;  // D × P
using NaoExecutorModel = rt::ExecutorModel<NaoCap>;

// The executor's side of the one-leg stand, shared by the training rig (apps/src/nao_rig.cpp) and
// OneLegStandRunner so that both execute the same episode of Θ: increments as actions (the paper),
// kJumpToStart (the plant resets itself at each episode start), the NAO's joint and speed limits,
// StandInit as the start posture. `model` must be initialised (25 joints, the features, the
// period); returns model.validate().
rt::Status set_one_leg_stand_actions(NaoExecutorModel& model, const NaoPlantConstants& k) noexcept;

// Runs episodes offline on its own NaoPlant: one runner per thread. No RT loop, and no bus: the
// executor (hal::RunExecutor, ticked by hal::ControlStep with sim::OneLegStandTask, as on the RT
// thread) and the plant take turns, one plant period between two ticks.
class OneLegStandRunner {
 public:
  explicit OneLegStandRunner(const OneLegStandSettings& settings = OneLegStandSettings{},
                             const NaoPlantConfig& plant = NaoPlantConfig{});
  ~OneLegStandRunner();
  OneLegStandRunner(const OneLegStandRunner&) = delete;
  OneLegStandRunner& operator=(const OneLegStandRunner&) = delete;

  // One episode of Θ (25 × P, finite: the executor runs no other): the executor begins it, the
  // plant resets to StandInit, T ticks of increments each followed by one plant period, the
  // task's reward at the end (OneLegStandResult::reward is the executor's terminal reward).
  OneLegStandResult run(const NaoTheta& theta);
  // The executor's record of the last run() (Θ, a_t, commanded and measured joints, rewards,
  // clamp counts): what the RT thread would have handed the learner. Row 0 of q_meas_rad is the
  // measurement of the tick that began the episode, before the plant's reset (as on the RT loop).
  const rt::RolloutRecord<NaoCap>& last_record() const;
  // A scripted motion, not an episode of Θ: explicit absolute targets (target(t) for
  // t = 0..steps−1) sent to the plant as they are, with the plant's hold gains (the hand-written
  // reference motion proves the task feasible this way); scored like run().
  OneLegStandResult run_targets(int steps,
                                const std::function<std::array<double, kNaoJoints>(int)>& target);
  // Optional per-step observer (e.g. the filmstrip, or a test logging the trajectory).
  void set_observer(std::function<void(int step, const NaoPlant&)> observer) {
    observer_ = std::move(observer);
  }

  const rt::FeatureTable<NaoCap>& features() const;
  const NaoExecutorModel& executor_model() const;
  const OneLegStandSettings& settings() const { return settings_; }
  NaoPlant& plant() { return plant_; }
  double standinit_head_height_m() const { return standinit_head_m_; }

 private:
  struct Episode;  // the executor, its model and channels, the task (the channels are ~15 MB: heap)

  OneLegStandResult score(double min_head_m) const;

  OneLegStandSettings settings_;
  NaoPlant plant_;
  double standinit_head_m_ = 0.0;
  std::unique_ptr<Episode> episode_;
  std::function<void(int, const NaoPlant&)> observer_;
};

// Evaluates batches of Θ on `workers` threads, each with its own runner (one System per thread).
class OneLegStandPool {
 public:
  OneLegStandPool(int workers, const OneLegStandSettings& settings = OneLegStandSettings{},
                  const NaoPlantConfig& plant = NaoPlantConfig{});
  ~OneLegStandPool();
  OneLegStandPool(const OneLegStandPool&) = delete;
  OneLegStandPool& operator=(const OneLegStandPool&) = delete;

  // Blocks until every episode has run; results in input order. Deterministic: each episode's
  // result does not depend on which worker ran it (every episode starts from the same State).
  std::vector<OneLegStandResult> evaluate(const std::vector<NaoTheta>& thetas);
  int workers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The hand-written reference motion (weight shift to the left foot, then lift the right foot),
// as absolute targets per 10 ms step over `steps` steps: proof that the task is feasible.
// Timeline: 0–0.8 s shift (hip/ankle rolls to ∓/±roll_rad), 0.8–1.6 s lift (right hip, knee, ankle
// pitch), then hold.
std::array<double, kNaoJoints> reference_one_leg_targets(int step, int steps = 200);

}  // namespace lsps::sim
