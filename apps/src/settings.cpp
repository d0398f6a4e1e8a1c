#include "lsps/apps/settings.hpp"

#include "lsps/apps/learner_factory.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <variant>

namespace lsps::apps {
namespace {

using FieldPtr = std::variant<std::string*, int*, std::int64_t*, double*, bool*>;

struct Field {
  std::string section;
  std::string key;
  FieldPtr ptr;
  std::string doc;
  std::string full() const { return section + "." + key; }
};

std::vector<Field> fields(Settings& s) {
  return {
      {"run", "task", &s.run.task, "arm-ik | nao-stand"},
      {"run", "algorithm", &s.run.algorithm,
       "peppcer | peppcer-diag | power | power-adaptive (Kober & Peters: a variance per parameter) | "
       "power-adaptive-joint (a variance per joint) | cmaes"},
      {"run", "backend", &s.run.backend, "sim | can"},
      {"run", "iterations", &s.run.iterations, "policy updates"},
      {"run", "rollouts_per_iteration", &s.run.rollouts_per_iteration, "H (CMA-ES: lambda)"},
      {"run", "seed", &s.run.seed, "random seed (sampling, W initialisation)"},
      {"run", "output", &s.run.output, "run folder"},
      {"run", "evaluate", &s.run.evaluate, "noise-free mean episode after every update"},
      {"run", "sample_after_evaluation", &s.run.sample_after_evaluation,
       "a round's samples wait for its evaluation: with the guard, a rejected policy's round samples around the best evaluated policy (needs run.evaluate)"},
      {"policy", "latent", &s.policy.latent, "latent dimensions N"},
      {"policy", "features", &s.policy.features, "features P"},
      {"policy", "feature_width", &s.policy.feature_width, "Gaussian width in phase units (<= 0: spacing)"},
      {"policy", "initial_variance", &s.policy.initial_variance, "initial exploration variance"},
      {"policy", "w_scale", &s.policy.w_scale, "std of the random initial W"},
      {"policy", "initial_synergy", &s.policy.initial_synergy,
       "none | lateral-sway (nao-stand): W's first column at start"},
      {"policy", "synergy_scale", &s.policy.synergy_scale, "the norm of that column"},
      {"learner", "weighting", &s.learner.weighting, "reward-to-go | return"},
      {"learner", "transform", &s.learner.transform, "none | shift-min | exp | rank"},
      {"learner", "beta", &s.learner.beta, "exp transform temperature"},
      {"learner", "rank_mu", &s.learner.rank_mu, "rank transform: rollouts with a weight (0 = half of those used)"},
      {"learner", "importance_best_k", &s.learner.importance_best_k, "best k rollouts reused (0 = off)"},
      {"learner", "variance_floor", &s.learner.variance_floor, "lower bound of every variance"},
      {"learner", "variance_ceiling", &s.learner.variance_ceiling, "upper bound of every variance"},
      {"learner", "em_iterations", &s.learner.em_iterations, "inner EM sweeps per update (PePPcEr)"},
      {"learner", "residual_mean", &s.learner.residual_mean, "new (= updated) | old (= sampling): mean of the W/variance residuals (M after eq. 19, or the sampling M)"},
      {"learner", "guard_fraction", &s.learner.guard_fraction, "back to the best evaluated policy when an evaluation returns < this x the best (0 = off)"},
      {"learner", "guard_prefers_success", &s.learner.guard_prefers_success, "guard: an evaluation the task's success metric calls a success outranks every other (a failure after a success is rejected)"},
      {"learner", "fall_metric", &s.learner.fall_metric, "a task metric that marks a fall when below fall_below (\"\" = none; e.g. nao-stand's head_fraction), for guard_prefers_standing and elitist_prefers_standing"},
      {"learner", "fall_below", &s.learner.fall_below, "the bar of fall_metric under which an episode is a fall"},
      {"learner", "guard_prefers_standing", &s.learner.guard_prefers_standing, "guard: an evaluation that did not fall (fall_metric) outranks every one that did (a fall after a stand is rejected)"},
      {"learner", "elitist_mean", &s.learner.elitist_mean, "the mean is the best rollout's theta seen so far (W and variances from the EM; deterministic plants)"},
      {"learner", "elitist_min_return", &s.learner.elitist_min_return, "elitist mean: only once the best rollout returns at least this (-inf: from the first update)"},
      {"learner", "elitist_prefers_success", &s.learner.elitist_prefers_success, "elitist mean: a rollout the task's success metric calls a success outranks every other, and is the mean whatever its return"},
      {"learner", "elitist_prefers_standing", &s.learner.elitist_prefers_standing, "elitist mean: a rollout that did not fall (fall_metric) outranks every one that did, and a fall is never the mean"},
      {"learner", "elite_from_evaluations", &s.learner.elite_from_evaluations, "elitist mean preferring success: an evaluation of the mean policy the task calls a success is an elite candidate like a rollout"},
      {"learner", "elite_variance_floor", &s.learner.elite_variance_floor,
       "elitist mean in force: the variance floor once the mean is the (successful) elite (0 = variance_floor)"},
      {"learner", "elite_miss_shrink", &s.learner.elite_miss_shrink, "elitist mean in force: a batch with no rollout within guard_fraction of the elite's return keeps the previous exploration x this (1 = off)"},
      {"learner", "elite_hit_share", &s.learner.elite_hit_share,
       "elitist mean in force, with elite_miss_shrink: a batch with fewer than max(1, share x N) rollouts within guard_fraction of the elite's return is a miss (0 = one is enough)"},
      {"learner", "mirrored_sampling", &s.learner.mirrored_sampling, "antithetic sampling: every second rollout of a policy is the mirror M - (W Z^T + E) of the one before"},
      {"learner", "exploration_rate", &s.learner.exploration_rate, "learning rate of each joint's exploration variance, in (0, 1]: v = v_old^(1-rate) v_EM^rate (1 = the paper's EM)"},
      {"learner", "mean_ridge", &s.learner.mean_ridge, "eq. 19 ridge / (tr/P) (0 = only if ill-conditioned)"},
      {"learner", "ard", &s.learner.ard, "PePPcEr: ARD prior prunes latent directions (start at policy.latent = n_max)"},
      {"learner", "ard_prune", &s.learner.ard_prune, "ARD: prune when alpha_k * mean variance exceeds this"},
      {"learner", "ard_data_scale", &s.learner.ard_data_scale, "ARD: batch read as this x N samples (< 1: stronger prior)"},
      {"learner", "cmaes_sigma0", &s.learner.cmaes_sigma0, "CMA-ES initial step size"},
      {"learner", "cmaes_separable", &s.learner.cmaes_separable, "separable (diagonal) CMA-ES"},
      {"learner", "cmaes_decomposition_gap", &s.learner.cmaes_decomposition_gap, "CMA-ES: redo the eigendecomposition after this x lambda/((c1+cmu)N) evaluations (0.1 pycma, 0.5 purecma.py, 0 every generation)"},
      {"rt", "control_rate_hz", &s.rt.control_rate_hz, "control rate"},
      {"rt", "clock", &s.rt.clock, "virtual | steady"},
      {"rt", "fifo_priority", &s.rt.fifo_priority, "SCHED_FIFO priority (steady clock; 0 = off)"},
      {"rt", "cpu", &s.rt.cpu, "CPU of the RT thread (-1 = any)"},
      {"rt", "lock_memory", &s.rt.lock_memory, "mlockall (steady clock)"},
      {"rt", "bus_timeout_s", &s.rt.bus_timeout_s, "silent-bus check and lockstep read deadline"},
      {"rt", "read_budget_fraction", &s.rt.read_budget_fraction, "steady clock: read deadline / period"},
      {"rt", "worker_silence_s", &s.rt.worker_silence_s, "mpirun: a worker rank silent this long is given up on"},
      {"arm", "joints", &s.arm.joints, "links of the planar arm"},
      {"arm", "steps", &s.arm.steps, "steps T of an episode"},
      {"nao", "episode_s", &s.nao.episode_s, "episode length"},
      {"nao", "hold_s", &s.nao.hold_s, "after the episode's actions, hold the last command this long before the reward is taken"},
      {"nao", "hold_mean_share", &s.nao.hold_mean_share,
       "share of the reward that is eq. 25's mean over the hold, in [0, 1] (0: eq. 25 at the hold's end alone)"},
      {"nao", "alpha", &s.nao.alpha, "reward weight of the head height (<= 0: task default)"},
      {"nao", "beta", &s.nao.beta, "reward weight of the right foot height (<= 0: task default)"},
      {"nao", "right_foot_max_m", &s.nao.right_foot_max_m, "reward clip of the right-foot clearance (<= 0: task default)"},
      {"nao", "head_max_m", &s.nao.head_max_m, "reward clip of the head height (<= 0: task default, straight legs)"},
      {"nao", "head_low_m", &s.nao.head_low_m, "below this head height the reward's head term is steeper (<= 0: none)"},
      {"nao", "alpha_low", &s.nao.alpha_low, "reward weight per metre of head below head_low_m, on top of alpha (>= 0)"},
      {"nao", "right_foot_lowest_share", &s.nao.right_foot_lowest_share,
       "share of the lowest right-sole corner in the reward's rf, in [0, 1] (0: the mean of the four corners)"},
      {"nao", "gamma", &s.nao.gamma, "reward weight of the left foot height (<= 0: task default)"},
      {"nao", "load_share_weight", &s.nao.load_share_weight,
       "reward term w (s_L - 1), s_L the left sole's share of both soles' force, w >= 0 (0: none)"},
      {"nao", "filmstrip", &s.nao.filmstrip, "PNG filmstrip of the final mean policy (\"\" = none)"},
      {"nao", "filmstrip_mode", &s.nao.filmstrip_mode, "headless | visualizer"},
      {"can", "interface", &s.can.interface, "SocketCAN interface"},
      {"can", "first_node_id", &s.can.first_node_id, "CAN node id of joint 0"},
      {"can", "kp", &s.can.kp, "MIT kp sent with every command [N m/rad]"},
      {"can", "kd", &s.can.kd, "MIT kd sent with every command [N m s/rad]"},
      {"can", "velocity_max_rad_s", &s.can.velocity_max_rad_s, "executor rate limit on CAN"},
  };
}

Field* find_field(std::vector<Field>& fs, const std::string& full) {
  for (auto& f : fs)
    if (f.full() == full) return &f;
  return nullptr;
}

std::string where(const std::string& origin, const toml::source_region& src) {
  if (src.begin.line == 0) return origin;
  return origin + ":" + std::to_string(src.begin.line);
}

void set_from_node(Field& f, const toml::node& node, const std::string& at) {
  auto type_error = [&](const char* expected) {
    throw SettingsError(at + ": setting " + f.full() + " must be " + expected);
  };
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, std::string>) {
          if (!node.is_string()) type_error("a string");
          *p = node.value<std::string>().value();
        } else if constexpr (std::is_same_v<T, bool>) {
          if (!node.is_boolean()) type_error("true or false");
          *p = node.value<bool>().value();
        } else if constexpr (std::is_same_v<T, double>) {
          if (!node.is_number()) type_error("a number");
          *p = node.value<double>().value();
        } else {
          if (!node.is_integer()) type_error("an integer");
          const std::int64_t v = node.value<std::int64_t>().value();
          if constexpr (std::is_same_v<T, int>) {
            if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
              type_error("an integer in the int range");
            *p = static_cast<int>(v);
          } else {
            *p = v;
          }
        }
      },
      f.ptr);
}

void apply_table(Settings& s, const toml::table& root, const std::string& origin) {
  auto fs = fields(s);
  for (const auto& [section_key, section_node] : root) {
    const std::string section(section_key.str());
    const toml::table* table = section_node.as_table();
    if (table == nullptr)
      throw SettingsError(where(origin, section_node.source()) + ": '" + section +
                          "' must be a [section] (settings are section.key)");
    for (const auto& [key, node] : *table) {
      const std::string full = section + "." + std::string(key.str());
      Field* f = find_field(fs, full);
      if (f == nullptr)
        throw SettingsError(where(origin, node.source()) + ": unknown setting " + full +
                            " (lsps settings lists them)");
      set_from_node(*f, node, where(origin, node.source()));
    }
  }
}

template <class... Choices>
void require_choice(const std::string& key, const std::string& value, Choices... choices) {
  const std::set<std::string> allowed{choices...};
  if (allowed.count(value) == 0) {
    std::string list;
    for (const auto& c : allowed) list += (list.empty() ? "" : ", ") + c;
    throw SettingsError("setting " + key + " = \"" + value + "\" is not one of: " + list);
  }
}

void require(bool condition, const std::string& message) {
  if (!condition) throw SettingsError(message);
}

}  // namespace

Settings parse_settings(const std::string& toml_text, const std::string& origin, Settings base) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": broken TOML: " << e.description();
    throw SettingsError(msg.str());
  }
  apply_table(base, root, origin);
  return base;
}

Settings load_settings_file(const std::filesystem::path& path, Settings base) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SettingsError(path.string() + ": is a directory, not a settings file");
  if (!std::filesystem::is_regular_file(path, ec)) throw SettingsError(path.string() + ": no such settings file");
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << path.string() << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": broken TOML: " << e.description();
    throw SettingsError(msg.str());
  }
  apply_table(base, root, path.string());
  return base;
}

void apply_override(Settings& s, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SettingsError("override '" + assignment + "' must look like section.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  auto fs = fields(s);
  Field* f = find_field(fs, key);
  if (f == nullptr) throw SettingsError("unknown setting " + key + " (lsps settings lists them)");
  auto bad = [&](const char* expected) {
    throw SettingsError("override " + key + "=" + value + ": the value must be " + expected);
  };
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, std::string>) {
          *p = value;
        } else if constexpr (std::is_same_v<T, bool>) {
          if (value == "true") *p = true;
          else if (value == "false") *p = false;
          else bad("true or false");
        } else if constexpr (std::is_same_v<T, double>) {
          std::size_t used = 0;
          double v = 0.0;
          try {
            v = std::stod(value, &used);
          } catch (...) {
            bad("a number");
          }
          if (used != value.size()) bad("a number");
          *p = v;
        } else {
          std::size_t used = 0;
          long long v = 0;
          try {
            v = std::stoll(value, &used);
          } catch (...) {
            bad("an integer");
          }
          if (used != value.size()) bad("an integer");
          if constexpr (std::is_same_v<T, int>) {
            if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
              bad("an integer in the int range");
            *p = static_cast<int>(v);
          } else {
            *p = static_cast<std::int64_t>(v);
          }
        }
      },
      f->ptr);
}

void validate(const Settings& s) {
  require_choice("run.task", s.run.task, "arm-ik", "nao-stand");
  require_choice("run.algorithm", s.run.algorithm, "peppcer", "peppcer-diag", "power",
                 "power-adaptive", "power-adaptive-joint", "cmaes");
  require_choice("run.backend", s.run.backend, "sim", "can");
  require(s.run.iterations >= 1, "setting run.iterations must be >= 1");
  require(s.run.rollouts_per_iteration >= 2, "setting run.rollouts_per_iteration must be >= 2");
  require(!s.run.output.empty(), "setting run.output must name a folder");
  require(s.run.evaluate || !s.run.sample_after_evaluation,
          "setting run.sample_after_evaluation needs run.evaluate = true (the samples wait for an evaluation)");
  require(s.policy.latent >= 1 && s.policy.latent <= 12, "setting policy.latent must be in 1..12");
  require(s.policy.features >= 2 && s.policy.features <= 32, "setting policy.features must be in 2..32");
  require(std::isfinite(s.policy.feature_width), "setting policy.feature_width must be finite");
  require(s.policy.initial_variance > 0.0 && std::isfinite(s.policy.initial_variance),
          "setting policy.initial_variance must be > 0");
  require(s.policy.w_scale > 0.0 && std::isfinite(s.policy.w_scale), "setting policy.w_scale must be > 0");
  require_choice("policy.initial_synergy", s.policy.initial_synergy, "none", "lateral-sway");
  require(s.policy.synergy_scale > 0.0 && std::isfinite(s.policy.synergy_scale),
          "setting policy.synergy_scale must be > 0");
  require(s.policy.initial_synergy == "none" || (s.run.task == "nao-stand" && s.run.algorithm.rfind("peppcer", 0) == 0),
          "setting policy.initial_synergy = " + s.policy.initial_synergy +
              " needs run.task = nao-stand and a peppcer algorithm");
  require_choice("learner.weighting", s.learner.weighting, "reward-to-go", "return");
  require_choice("learner.transform", s.learner.transform, "none", "shift-min", "exp", "rank");
  require(s.learner.rank_mu >= 0, "setting learner.rank_mu must be >= 0");
  require(s.learner.beta > 0.0, "setting learner.beta must be > 0");
  require(s.learner.importance_best_k >= 0, "setting learner.importance_best_k must be >= 0");
  require(s.learner.variance_floor > 0.0 && s.learner.variance_ceiling >= s.learner.variance_floor,
          "settings learner.variance_floor/_ceiling need 0 < floor <= ceiling");
  require(s.learner.em_iterations >= 1 && s.learner.em_iterations <= 1000, "setting learner.em_iterations must be in 1..1000");
  require_choice("learner.residual_mean", s.learner.residual_mean, "new", "old", "updated", "sampling");
  require(s.learner.guard_fraction >= 0.0 && s.learner.guard_fraction <= 1.0,
          "setting learner.guard_fraction must be in [0, 1]");
  // Only the reward-weighted learners (PePPcEr, PoWER with per-joint variances) have a guard, an
  // elitist mean, mirrored sampling and a damped exploration step; the others would ignore them
  // silently.
  auto require_reward_weighted = [&](bool setting_in_use, const std::string& setting) {
    require(!setting_in_use || is_reward_weighted(s.run.algorithm),
            "setting " + setting + " needs run.algorithm peppcer, peppcer-diag, power or "
            "power-adaptive-joint (" + s.run.algorithm + " does not use it)");
  };
  require_reward_weighted(s.learner.guard_fraction != 0.0, "learner.guard_fraction > 0");
  require_reward_weighted(s.learner.elitist_mean, "learner.elitist_mean");
  require(!std::isnan(s.learner.elitist_min_return) && s.learner.elitist_min_return != std::numeric_limits<double>::infinity(),
          "setting learner.elitist_min_return must be a number below inf (-inf: from the first update)");
  require(s.learner.elitist_mean || s.learner.elitist_min_return == -std::numeric_limits<double>::infinity(),
          "setting learner.elitist_min_return needs learner.elitist_mean = true");
  require(s.learner.guard_fraction > 0.0 || !s.learner.guard_prefers_success,
          "setting learner.guard_prefers_success needs learner.guard_fraction > 0");
  require(std::isfinite(s.learner.fall_below), "setting learner.fall_below must be a finite number");
  require(!s.learner.fall_metric.empty() || s.learner.fall_below == 0.0, "setting learner.fall_below needs learner.fall_metric");
  require(s.learner.fall_metric.empty() || s.learner.guard_prefers_standing || s.learner.elitist_prefers_standing,
          "setting learner.fall_metric is read only by learner.guard_prefers_standing or learner.elitist_prefers_standing");
  require(!s.learner.guard_prefers_standing || (s.learner.guard_fraction > 0.0 && !s.learner.fall_metric.empty()),
          "setting learner.guard_prefers_standing needs learner.guard_fraction > 0 and learner.fall_metric");
  require(!s.learner.elitist_prefers_standing || (s.learner.elitist_mean && !s.learner.fall_metric.empty()),
          "setting learner.elitist_prefers_standing needs learner.elitist_mean = true and learner.fall_metric");
  require(s.learner.elitist_mean || !s.learner.elitist_prefers_success,
          "setting learner.elitist_prefers_success needs learner.elitist_mean = true");
  require(!s.learner.elite_from_evaluations || s.learner.elitist_prefers_success,
          "setting learner.elite_from_evaluations needs learner.elitist_prefers_success = true");
  require(s.learner.elite_miss_shrink > 0.0 && s.learner.elite_miss_shrink <= 1.0,
          "setting learner.elite_miss_shrink must be in (0, 1]");
  require(s.learner.elite_miss_shrink == 1.0 || (s.learner.elitist_mean && s.learner.guard_fraction > 0.0),
          "setting learner.elite_miss_shrink < 1 needs learner.elitist_mean = true and learner.guard_fraction > 0");
  require(s.learner.elite_hit_share >= 0.0 && s.learner.elite_hit_share <= 1.0,
          "setting learner.elite_hit_share must be in [0, 1]");
  require(s.learner.elite_hit_share == 0.0 || s.learner.elite_miss_shrink < 1.0,
          "setting learner.elite_hit_share > 0 needs learner.elite_miss_shrink < 1");
  require(s.learner.elite_variance_floor == 0.0 ||
              (s.learner.elite_variance_floor > 0.0 && std::isfinite(s.learner.elite_variance_floor) &&
               s.learner.elite_variance_floor <= s.learner.variance_ceiling),
          "setting learner.elite_variance_floor must be 0 or in (0, learner.variance_ceiling]");
  require(s.learner.elite_variance_floor == 0.0 || s.learner.elitist_mean,
          "setting learner.elite_variance_floor > 0 needs learner.elitist_mean = true");
  require_reward_weighted(s.learner.mirrored_sampling, "learner.mirrored_sampling");
  require(s.learner.exploration_rate > 0.0 && s.learner.exploration_rate <= 1.0,
          "setting learner.exploration_rate must be in (0, 1]");
  require_reward_weighted(s.learner.exploration_rate != 1.0, "learner.exploration_rate < 1");
  require(s.learner.mean_ridge >= 0.0 && std::isfinite(s.learner.mean_ridge),
          "setting learner.mean_ridge must be >= 0");
  require(s.learner.ard_prune > 1.0 && std::isfinite(s.learner.ard_prune), "setting learner.ard_prune must be > 1");
  require(s.learner.ard_data_scale > 0.0 && std::isfinite(s.learner.ard_data_scale),
          "setting learner.ard_data_scale must be > 0");
  require(s.learner.cmaes_sigma0 > 0.0 && std::isfinite(s.learner.cmaes_sigma0), "setting learner.cmaes_sigma0 must be > 0");
  require(s.learner.cmaes_decomposition_gap >= 0.0 && std::isfinite(s.learner.cmaes_decomposition_gap),
          "setting learner.cmaes_decomposition_gap must be >= 0");
  require(std::isfinite(s.learner.beta) && std::isfinite(s.learner.variance_floor) &&
              !std::isnan(s.learner.variance_ceiling),
          "settings learner.beta and learner.variance_floor must be finite, learner.variance_ceiling not NaN");
  {
    const int joints = s.run.task == "arm-ik" ? s.arm.joints : 25;
    require(s.run.algorithm.rfind("peppcer", 0) != 0 || s.policy.latent <= joints,
            "setting policy.latent must be at most the task's joints (" + std::to_string(joints) + ")");
  }
  // From 1 Hz (a deadline of one period must fit int64 ns, the histograms need whole µs) to 10 kHz.
  require(s.rt.control_rate_hz >= 1.0 && s.rt.control_rate_hz <= 10000.0,
          "setting rt.control_rate_hz must be in [1, 10000]");
  require_choice("rt.clock", s.rt.clock, "virtual", "steady");
  require(s.rt.fifo_priority >= 0 && s.rt.fifo_priority <= 99, "setting rt.fifo_priority must be in 0..99");
  require(s.rt.bus_timeout_s > 0.0 && s.rt.bus_timeout_s <= 60.0, "setting rt.bus_timeout_s must be in (0, 60]");
  require(s.rt.worker_silence_s > 0.0 && s.rt.worker_silence_s <= 86400.0,
          "setting rt.worker_silence_s must be in (0, 86400]");
  require(s.rt.read_budget_fraction > 0.0 && s.rt.read_budget_fraction < 1.0,
          "setting rt.read_budget_fraction must be in (0, 1)");
  require(s.arm.joints >= 2 && s.arm.joints <= 32, "setting arm.joints must be in 2..32");
  require(s.arm.steps >= 2 && s.arm.steps <= 512, "setting arm.steps must be in 2..512");
  require(s.nao.episode_s > 0.0 && std::isfinite(s.nao.episode_s), "setting nao.episode_s must be > 0");
  require(s.nao.hold_s >= 0.0 && s.nao.hold_s <= 3600.0, "setting nao.hold_s must be in [0, 3600] s");
  require(s.nao.hold_mean_share >= 0.0 && s.nao.hold_mean_share <= 1.0, "setting nao.hold_mean_share must be in [0, 1]");
  require(s.nao.hold_mean_share == 0.0 || s.nao.hold_s > 0.0, "setting nao.hold_mean_share > 0 needs nao.hold_s > 0");
  require(s.run.task != "nao-stand" || s.nao.episode_s * s.rt.control_rate_hz <= 512.0 + 1e-9,
          "settings nao.episode_s x rt.control_rate_hz must be at most 512 steps (the executor's capacity)");
  require(std::isfinite(s.nao.alpha) && std::isfinite(s.nao.beta) && std::isfinite(s.nao.gamma) &&
              std::isfinite(s.nao.right_foot_max_m) && std::isfinite(s.nao.head_max_m),
          "settings nao.alpha, nao.beta, nao.gamma, nao.right_foot_max_m and nao.head_max_m must be finite (<= 0: the task's default)");
  require(std::isfinite(s.nao.head_low_m) && std::isfinite(s.nao.alpha_low) && s.nao.alpha_low >= 0.0,
          "settings nao.head_low_m and nao.alpha_low must be finite, nao.alpha_low >= 0");
  require(s.nao.head_low_m > 0.0 || s.nao.alpha_low == 0.0, "setting nao.alpha_low needs nao.head_low_m > 0");
  require(s.nao.right_foot_lowest_share >= 0.0 && s.nao.right_foot_lowest_share <= 1.0,
          "setting nao.right_foot_lowest_share must be in [0, 1]");
  require(s.nao.load_share_weight >= 0.0 && s.nao.load_share_weight <= 1000.0,
          "setting nao.load_share_weight must be in [0, 1000]");
  require_choice("nao.filmstrip_mode", s.nao.filmstrip_mode, "headless", "visualizer");
  require(s.can.first_node_id >= 1 && s.can.first_node_id <= 255, "setting can.first_node_id must be in 1..255");
  require(s.can.kp >= 0.0 && s.can.kd >= 0.0, "settings can.kp and can.kd must be >= 0");
  require(s.can.velocity_max_rad_s > 0.0, "setting can.velocity_max_rad_s must be > 0");
}

std::string to_toml(const Settings& s_in) {
  Settings s = s_in;
  auto fs = fields(s);
  std::ostringstream out;
  out << "# Every setting in force for this run (lsps writes this; `lsps train --resume` reads it).\n";
  std::string section;
  for (const Field& f : fs) {
    if (f.section != section) {
      section = f.section;
      out << "\n[" << section << "]\n";
    }
    out << f.key << " = ";
    std::visit(
        [&](auto* p) {
          using T = std::remove_pointer_t<decltype(p)>;
          if constexpr (std::is_same_v<T, std::string>) {
            out << toml::value<std::string>(*p);
          } else if constexpr (std::is_same_v<T, bool>) {
            out << (*p ? "true" : "false");
          } else if constexpr (std::is_same_v<T, double>) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.17g", *p);
            std::string text(buf);
            if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // stays a float
            out << text;
          } else {
            out << *p;
          }
        },
        f.ptr);
    out << "  # " << f.doc << "\n";
  }
  return out.str();
}

std::vector<std::pair<std::string, std::string>> setting_keys() {
  Settings s;
  std::vector<std::pair<std::string, std::string>> out;
  for (const Field& f : fields(s)) out.emplace_back(f.full(), f.doc);
  return out;
}

}  // namespace lsps::apps
