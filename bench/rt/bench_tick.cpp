// Tick cost of the executor for D = 25, P = 19, N = 5 (the NAO with 5 latent dimensions), against a
// straightforward dynamic-size Eigen implementation of the same tick measured in the same run.
// One iteration = one tick of a running episode (episodes recycle when they end).
// BM_TickProfile times every tick of many episodes one by one (TSC), so that the first tick of an
// episode, and any step position, can be compared with the median; BM_PlanActions is what the
// learner's side pays per episode for the plan the tick reads (Θ φ_t for every t).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>
#if defined(__x86_64__)
#include <x86intrin.h>
#endif

#include "lsps/rt/rt.hpp"

namespace rt = lsps::rt;
using Cap = rt::DefaultCapacity;
using Exec = rt::Executor<Cap>;
using JV = Cap::JointVector;

namespace {
constexpr int kJoints = 25, kFeatures = 19, kLatent = 5, kSteps = 100;

struct Rig {
  std::unique_ptr<rt::ExecutorModel<Cap>> model = std::make_unique<rt::ExecutorModel<Cap>>();
  std::unique_ptr<Exec::ParamsChannel> params = std::make_unique<Exec::ParamsChannel>();
  std::unique_ptr<Exec::RolloutChannel> rollouts = std::make_unique<Exec::RolloutChannel>();
  std::unique_ptr<Exec> exec = std::make_unique<Exec>();
  std::unique_ptr<rt::EpisodeParams<Cap>> episode = std::make_unique<rt::EpisodeParams<Cap>>();
  Rig() {
    rt::FeatureSettings fs;
    fs.features = kFeatures;
    fs.steps = kSteps;
    model->init({kJoints, kFeatures, kLatent}, fs, 0.01);
    model->action_mode = rt::ActionMode::kIncrement;
    model->reset_mode = rt::ResetMode::kJumpToStart;
    model->position_min_rad.setConstant(-2.0);
    model->position_max_rad.setConstant(2.0);
    model->velocity_max_rad_s.setConstant(5.0);
    exec->init(*model, *params, *rollouts, JV::Zero(kJoints));
    rt::PolicyParams<Cap> policy;
    policy.resize({kJoints, kFeatures, kLatent});
    policy.variance.setConstant(1e-4);
    policy.projection.setConstant(0.01);
    rt::Rng rng(1);
    rt::sample_episode(policy, rng, 0, *episode);
    episode->plan_actions(model->features);
  }
  // Keeps the executor fed (as the learner would) outside the timed region.
  void refill() {
    while (rollouts->try_peek() != nullptr) rollouts->release();
    while (params->size_approx() < 2) params->try_push(*episode);
  }
};

struct ZeroReward {
  double step_reward(int, const JV&, const JV&) noexcept { return 0.0; }
  double terminal_reward(const JV&) noexcept { return 0.0; }
};

// One benchmark iteration = the T = 100 running ticks of one episode, timed as one block (manual
// time); the tick that closes it, the return to the start posture and the learner's refill run
// outside the block. ns_per_tick is the figure (the benchmark's own pause/resume, about 1 µs, would
// be most of a tick if it ran per tick).
void BM_ExecutorTick(benchmark::State& state) {
  Rig rig;
  ZeroReward reward;
  JV q_meas = JV::Zero(kJoints), q_cmd = JV::Zero(kJoints);
  for (auto _ : state) {
    rig.refill();
    while (rig.exec->phase() != rt::Phase::kHolding) rig.exec->tick(q_meas, true, reward, q_cmd);
    const auto t0 = std::chrono::steady_clock::now();
    int running = 0;
    for (int t = 0; t < kSteps; ++t) {
      const rt::TickStatus s = rig.exec->tick(q_meas, true, reward, q_cmd);
      benchmark::DoNotOptimize(q_cmd.data());
      running += s == rt::TickStatus::kRunning || s == rt::TickStatus::kEpisodeStarted;
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (running != kSteps) {
      state.SkipWithError("the executor did not run the whole episode");
      return;
    }
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    rig.exec->tick(q_meas, true, reward, q_cmd);  // closes the episode
  }
  state.counters["ns_per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSteps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ExecutorTick)->UseManualTime()->Unit(benchmark::kMicrosecond);

// The same tick written the obvious way with heap-allocated dynamic Eigen types: a = Θ φ_t into a
// fresh VectorXd, increments, rate and position clamps, and the record rows as std::vector pushes.
// Timed the same way: one iteration = the T ticks of one episode.
void BM_DynamicEigenTick(benchmark::State& state) {
  Rig rig;
  const Eigen::MatrixXd theta = rig.episode->theta;
  const Eigen::MatrixXd features = rig.model->features.table();
  Eigen::VectorXd last = Eigen::VectorXd::Zero(kJoints);
  std::vector<Eigen::VectorXd> actions, commands, measured;
  const Eigen::VectorXd q_meas = Eigen::VectorXd::Zero(kJoints);
  for (auto _ : state) {
    actions.clear();
    commands.clear();
    measured.clear();
    last.setZero();
    const auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < kSteps; ++t) {
      Eigen::VectorXd phi = features.row(t).transpose();
      Eigen::VectorXd a = theta * phi;
      Eigen::VectorXd target = last + a;
      for (int j = 0; j < kJoints; ++j) {
        if (!std::isfinite(target(j))) target(j) = last(j);
        target(j) = std::clamp(target(j), last(j) - 0.05, last(j) + 0.05);
        target(j) = std::clamp(target(j), -2.0, 2.0);
      }
      last = target;
      actions.push_back(a);
      commands.push_back(target);
      measured.push_back(q_meas);
      benchmark::DoNotOptimize(last.data());
    }
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
  state.counters["ns_per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kSteps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DynamicEigenTick)->UseManualTime()->Unit(benchmark::kMicrosecond);

// A cycle counter with its cost: rdtsc fenced on x86-64 (steady_clock elsewhere).
std::uint64_t now_ticks() {
#if defined(__x86_64__)
  _mm_lfence();
  const std::uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
#else
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

double ns_per_counter_tick() {
#if defined(__x86_64__)
  const auto c0 = std::chrono::steady_clock::now();
  const std::uint64_t t0 = now_ticks();
  while (std::chrono::steady_clock::now() - c0 < std::chrono::milliseconds(50)) {
  }
  const std::uint64_t t1 = now_ticks();
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - c0).count();
  return ns / static_cast<double>(t1 - t0);
#else
  return 1e9 * std::chrono::steady_clock::period::num / std::chrono::steady_clock::period::den;
#endif
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Every tick of 400 episodes timed alone, the timer's own cost (an empty pair) subtracted.
// Counters: median tick, the first tick's median, the slowest step position's median (each position
// over the episodes), p99 of all ticks, and the slowest position's median over the overall median.
void BM_TickProfile(benchmark::State& state) {
  constexpr int kEpisodes = 400;
  const double ns_per = ns_per_counter_tick();
  std::vector<double> overhead;
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t a = now_ticks();
    const std::uint64_t b = now_ticks();
    overhead.push_back(static_cast<double>(b - a));
  }
  const double overhead_ticks = percentile(overhead, 0.5);
  std::vector<double> all, first, slowest_position;
  for (auto _ : state) {
    Rig rig;
    ZeroReward reward;
    JV q_meas = JV::Zero(kJoints), q_cmd = JV::Zero(kJoints);
    std::vector<std::vector<double>> by_step(kSteps, std::vector<double>());
    for (auto& v : by_step) v.reserve(kEpisodes);
    all.clear();
    all.reserve(static_cast<std::size_t>(kEpisodes) * kSteps);
    for (int e = 0; e < kEpisodes; ++e) {
      rig.refill();
      // Return to start (one tick, kJumpToStart), untimed.
      while (rig.exec->phase() != rt::Phase::kHolding) rig.exec->tick(q_meas, true, reward, q_cmd);
      for (int t = 0; t < kSteps; ++t) {
        const std::uint64_t a = now_ticks();
        const rt::TickStatus s = rig.exec->tick(q_meas, true, reward, q_cmd);
        const std::uint64_t b = now_ticks();
        benchmark::DoNotOptimize(q_cmd.data());
        if (s != (t == 0 ? rt::TickStatus::kEpisodeStarted : rt::TickStatus::kRunning)) {
          state.SkipWithError("the executor did not run the episode");
          return;
        }
        const double ns = std::max(0.0, static_cast<double>(b - a) - overhead_ticks) * ns_per;
        by_step[static_cast<std::size_t>(t)].push_back(ns);
        all.push_back(ns);
      }
      rig.exec->tick(q_meas, true, reward, q_cmd);  // closes the episode (publishes the rollout)
    }
    first = by_step[0];
    slowest_position.clear();
    for (const auto& v : by_step) slowest_position.push_back(percentile(v, 0.5));
  }
  const double median = percentile(all, 0.5);
  const double worst_position = *std::max_element(slowest_position.begin(), slowest_position.end());
  state.counters["median_ns"] = median;
  state.counters["first_tick_median_ns"] = percentile(first, 0.5);
  state.counters["slowest_step_median_ns"] = worst_position;
  state.counters["p99_ns"] = percentile(all, 0.99);
  state.counters["slowest_step_over_median"] = worst_position / median;
}
BENCHMARK(BM_TickProfile)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_PlanActions(benchmark::State& state) {
  Rig rig;
  for (auto _ : state) {
    rig.episode->plan_actions(rig.model->features);
    benchmark::DoNotOptimize(rig.episode->actions.data());
  }
}
BENCHMARK(BM_PlanActions)->Unit(benchmark::kMicrosecond);

void BM_SampleEpisode(benchmark::State& state) {
  rt::PolicyParams<Cap> policy;
  policy.resize({kJoints, kFeatures, kLatent});
  policy.variance.setConstant(1e-4);
  rt::Rng rng(2);
  auto ep = std::make_unique<rt::EpisodeParams<Cap>>();
  for (auto _ : state) {
    rt::sample_episode(policy, rng, 0, *ep);
    benchmark::DoNotOptimize(ep->theta.data());
  }
}
BENCHMARK(BM_SampleEpisode);

}  // namespace

BENCHMARK_MAIN();
