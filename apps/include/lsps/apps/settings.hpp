// Every setting of a run, with its default. Settings come from a TOML file (sections = the structs
// below) with command-line overrides ("--set section.key=value" or the named shortcuts); every
// setting in force is written into the run folder as settings.toml, which `--resume` reads back.
// Unknown keys, wrong types and out-of-range values are errors with the file, line and key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace lsps::apps {

struct RunSettings {
  std::string task = "arm-ik";        // arm-ik | nao-stand
  std::string algorithm = "peppcer";  // peppcer | peppcer-diag | power | power-adaptive | power-adaptive-joint | cmaes
  std::string backend = "sim";        // sim (in-process plant) | can (SocketCAN, drive emulator or drives)
  int iterations = 100;               // policy updates
  int rollouts_per_iteration = 30;    // H (CMA-ES: lambda)
  std::int64_t seed = 1;
  std::string output = "runs/lsps";   // run folder (created; must not hold another run)
  bool evaluate = true;               // run the noise-free mean policy after every update (the curve)
  // A round's samples wait for its evaluation (learner::SampleOrder::kAfterEvaluation): with the
  // guard, a round whose policy is rejected samples around the best evaluated policy, not around
  // the rejected one. Needs evaluate.
  bool sample_after_evaluation = false;
};

struct PolicySettings {
  int latent = 5;                  // N (PePPcEr); PoWER / CMA-ES ignore it
  int features = 19;               // P normalised Gaussians over the episode
  double feature_width = 0.0;      // in phase units; <= 0: the centre spacing
  double initial_variance = 0.01;  // σ² of E (rad² per unit feature weight)
  double w_scale = 0.1;            // W_ij ~ N(0, w_scale²) at start (W = 0 is an EM fixed point)
  // A prior synergy as W's first column at start (PePPcEr; learner::with_initial_synergies):
  // "none", or "lateral-sway" (nao-stand: sim::kLateralSway, the weight shifted over the left foot
  // with both soles flat), its norm synergy_scale. The other columns stay random (w_scale).
  std::string initial_synergy = "none";
  double synergy_scale = 0.004;
};

struct LearnerSettings {
  std::string weighting = "reward-to-go";  // reward-to-go (the paper) | return
  std::string transform = "none";          // none | shift-min | exp | rank
  double beta = 10.0;                      // exp transform only
  int rank_mu = 0;                         // rank transform only: weighted rollouts (0 = half)
  int importance_best_k = 0;               // reuse the best k rollouts seen so far (0 = off)
  double variance_floor = 1e-8;
  double variance_ceiling = 1.0;
  int em_iterations = 1;
  // The mean the W/σ² steps take residuals about: "new" or "updated" (M after eq. 19, the ECM
  // order) or "old" or "sampling" (the M the rollouts were sampled around: Algorithm 1's θ_old,
  // PoWER's ε = Θ − M_old). Both spellings of each value mean the same learner option.
  std::string residual_mean = "new";
  // Guard (0 = off): an evaluation below guard_fraction × the best evaluated return so far sends the
  // learner back to that best policy (counted, logged in events.log); peppcer, peppcer-diag, power and
  // power-adaptive-joint only (validate() refuses it for the others, which have no guard).
  double guard_fraction = 0.0;
  // RewardWeightedOptions::guard_prefers_success: the guard ranks an evaluation the task called a
  // success above every one it did not (needs guard_fraction > 0).
  bool guard_prefers_success = false;
  // RewardWeightedOptions::fall_metric / fall_below: an episode whose task metric of that name is
  // below the bar is a fall ("" = none; a metric the task reports, e.g. nao-stand's head_fraction),
  // for guard_prefers_standing (the guard ranks an evaluation that stood above one that fell) and
  // elitist_prefers_standing (the elite: a fall is never the mean).
  std::string fall_metric;
  double fall_below = 0.0;
  bool guard_prefers_standing = false;
  // Learning rate of the exploration's size (1 = the paper's EM; learner/README.md): the same
  // learners as the guard.
  double exploration_rate = 1.0;
  bool elitist_mean = false;  // RewardWeightedOptions::elitist_mean: the mean is the best rollout's Θ so far
  // RewardWeightedOptions::elitist_min_return: with elitist_mean, the best rollout is the mean only
  // once its return is at least this (-inf: from the first update).
  double elitist_min_return = -std::numeric_limits<double>::infinity();
  // RewardWeightedOptions::elitist_prefers_success: with elitist_mean, a rollout the task called a
  // success (its "success" metric) outranks every other and is the mean whatever its return.
  bool elitist_prefers_success = false;
  bool elitist_prefers_standing = false;  // RewardWeightedOptions::elitist_prefers_standing (fall_metric above)
  // RewardWeightedOptions::elite_from_evaluations: with elitist_prefers_success, an evaluation the
  // task called a success is an elite candidate like a rollout.
  bool elite_from_evaluations = false;
  // RewardWeightedOptions::elite_miss_shrink (1 = off): with elitist_mean, an update whose batch has
  // no rollout within guard_fraction of the elite's return keeps the previous exploration × this.
  double elite_miss_shrink = 1.0;
  // RewardWeightedOptions::elite_hit_share (0 = one rollout near the elite is enough): with
  // elite_miss_shrink, a batch with fewer than max(1, ⌈share × N⌉) rollouts near the elite is a miss.
  double elite_hit_share = 0.0;
  // RewardWeightedOptions::elite_variance_floor (0 = off: variance_floor throughout): with
  // elitist_mean, the variance floor once the mean is the (successful) elite.
  double elite_variance_floor = 0.0;
  bool mirrored_sampling = false;  // RewardWeightedOptions::mirrored_sampling: proposals in pairs M ± noise
  // Conventions that change results (learner/README.md). residual_mean: the mean the W/σ² steps'
  // residuals a − Mφ use — "updated" (M_new of eq. 19: the ECM order, monotone) or "sampling"
  // (M_old, the mean the batch was drawn around: Algorithm 1 as printed, PoWER's ε).
  // Eq. 19 ridge toward the old M, relative to tr(Σqφφᵀ/φᵀφ)/P. 0: no ridge unless the system is
  // ill-conditioned (condition number > 1e10), i.e. eq. 19 exactly on well-posed data.
  double mean_ridge = 1e-9;
  bool ard = false;           // PePPcEr: ARD prior on W's columns, prunes latent directions (ard.hpp)
  double ard_prune = 1e4;     // prune a direction when α_k · mean(σ²) exceeds this
  double ard_data_scale = 1.0;  // ARD: the batch read as this × N samples (< 1: stronger prior; 1 = derived)
  double cmaes_sigma0 = 0.1;
  bool cmaes_separable = false;
  double cmaes_decomposition_gap = 0.1;  // κ of learner/cmaes.hpp's lazy rule (pycma's, its default)
};

struct RtSettings {
  double control_rate_hz = 100.0;
  std::string clock = "virtual";     // virtual (lockstep with a simulated plant) | steady (CLOCK_MONOTONIC)
  int fifo_priority = 80;            // SCHED_FIFO priority of the RT thread (steady clock only; 0 = off)
  int cpu = -1;                      // pin the RT thread (-1: no affinity)
  bool lock_memory = false;          // mlockall (steady clock only)
  double bus_timeout_s = 0.5;        // silent-bus check at start, and the lockstep read deadline
  double read_budget_fraction = 0.5; // steady clock: a read's deadline is this fraction of the period
  // Under mpirun: a worker rank with episodes that sends nothing this long is given up on (its
  // episodes go to the other workers).
  double worker_silence_s = 60.0;
};

struct ArmSettings {
  int joints = 20;  // d links of length 1/d
  int steps = 50;   // T (one revolution of the target)
};

struct NaoSettings {
  double episode_s = 2.0;  // T = episode_s · control rate
  // After the T actions, the last command is held this long before the reward is taken
  // (rt::ExecutorModel::hold_steps; 0: at once): a stand that only passes through the posture
  // at the episode's end, falling, scores as fallen.
  double hold_s = 0.0;
  // The share κ of the reward that is eq. 25's mean over the hold (from the last action's tick to
  // the hold's end); the rest is eq. 25 at the hold's end (sim::OneLegStandTask). 0: the end alone.
  double hold_mean_share = 0.0;
  double alpha = 0.0;      // reward weights (<= 0: the task's documented default)
  double beta = 0.0;
  double gamma = 0.0;
  double right_foot_max_m = 0.0;  // clip of the right-foot clearance in the reward (<= 0: task default)
  double head_max_m = 0.0;  // clip of the head height in the reward (<= 0: task default, straight legs)
  double head_low_m = 0.0;  // below this head height the reward's head term is steeper (<= 0: none)
  double alpha_low = 0.0;   // the extra weight per metre below head_low_m (>= 0)
  double right_foot_lowest_share = 0.0;  // share of the lowest sole corner in the reward's rf (0: mean of corners)
  double load_share_weight = 0.0;  // w of the reward's term w (s_L - 1), s_L the left sole's load share (0: none)
  std::string filmstrip = "";  // "": none; else a PNG written after training (mean policy)
  std::string filmstrip_mode = "headless";  // headless (gnuplot stick figures) | visualizer (Simbody, Xvfb)
};

struct CanSettings {
  std::string interface = "vcan0";
  int first_node_id = 1;
  double kp = 20.0;                   // MIT-mode gains sent with every command (arm-ik over CAN)
  double kd = 0.5;
  double velocity_max_rad_s = 10.0;   // executor rate limit (also the return to the start posture)
};

struct Settings {
  RunSettings run;
  PolicySettings policy;
  LearnerSettings learner;
  RtSettings rt;
  ArmSettings arm;
  NaoSettings nao;
  CanSettings can;
};

// Reads a TOML file over the defaults. Throws SettingsError.
Settings load_settings_file(const std::filesystem::path& path, Settings base = Settings{});
// Parses TOML text (for tests and for settings.toml of a run). `origin` names it in messages.
Settings parse_settings(const std::string& toml_text, const std::string& origin, Settings base = Settings{});
// Applies "section.key=value". Throws SettingsError on an unknown key or a malformed value.
void apply_override(Settings& s, const std::string& assignment);
// Range and choice checks across all settings. Throws SettingsError.
void validate(const Settings& s);
// Every setting, as TOML (round-trips through parse_settings exactly).
std::string to_toml(const Settings& s);
// The keys, in order, with their documentation (for `lsps settings`).
std::vector<std::pair<std::string, std::string>> setting_keys();

struct SettingsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace lsps::apps
