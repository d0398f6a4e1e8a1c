// Real-time factor of the NAO plant (simulated s per CPU s of one thread) at 100 Hz control with
// policy-like targets, and one-leg-stand rollouts per minute on one and on two cores.
// Figures are reported, never asserted.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>

#include "lsps/rt/rng.hpp"
#include "lsps/sim/one_leg_stand.hpp"

namespace {

using namespace lsps::sim;

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

NaoTheta random_theta(lsps::rt::Rng& rng, int features, double sigma) {
  NaoTheta t(kNaoJoints, features);
  for (int j = 0; j < kNaoJoints; ++j)
    for (int k = 0; k < features; ++k) t(j, k) = sigma * rng.normal();
  return t;
}

// One 2 s episode of policy-like targets (random increments, σ = 0.001 rad per step: the robot
// stays up) per iteration. Counter "rtf_cpu": simulated seconds per CPU second of this thread.
void BM_NaoEpisodeRealTimeFactor(benchmark::State& state) {
  NaoPlantConfig plant;
  plant.step_s = 1e-3 * static_cast<double>(state.range(0)) / 10.0;
  OneLegStandRunner runner(OneLegStandSettings{}, plant);
  lsps::rt::Rng rng(1);
  double simulated = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const NaoTheta theta = random_theta(rng, runner.settings().features, 0.001);
    const double c0 = thread_cpu_s();
    benchmark::DoNotOptimize(runner.run(theta));
    cpu += thread_cpu_s() - c0;
    simulated += runner.settings().steps * plant.control_period_s;
  }
  state.counters["rtf_cpu"] = simulated / cpu;
  state.counters["step_ms"] = plant.step_s * 1e3;
}
BENCHMARK(BM_NaoEpisodeRealTimeFactor)->Arg(20)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(10);

// Standing still (the cheapest case: few contact changes).
void BM_NaoHoldRealTimeFactor(benchmark::State& state) {
  NaoPlant plant;
  const lsps::hal::JointCommand hold = plant.hold_command(kStandInit);
  double cpu = 0.0;
  std::int64_t periods = 0;
  for (auto _ : state) {
    const double c0 = thread_cpu_s();
    plant.step(hold);
    cpu += thread_cpu_s() - c0;
    ++periods;
  }
  state.counters["rtf_cpu"] = static_cast<double>(periods) * plant.config().control_period_s / cpu;
}
BENCHMARK(BM_NaoHoldRealTimeFactor)->Unit(benchmark::kMicrosecond)->Iterations(1000);

// The accuracy the speed is bought with, for a step of control period / arg: the physics validation
// tests' figures (tests/sim/nao_physics_test.cpp) — drift_um, slip_um: StandInit held 10 s (torso
// height, sole position); lift_mm: the reference one-leg motion's lowest right-sole corner; head_m:
// its lowest head height — and 12 episodes of random Θ (σ 0.004 and 0.0015 rad per step, some
// marginal): falls, and return_sum of those that stand.
void BM_NaoValidationFigures(benchmark::State& state) {
  NaoPlantConfig config;
  config.step_s = config.control_period_s / static_cast<double>(state.range(0));
  for (auto _ : state) {
    NaoPlant plant(config);
    const NaoSensors& s = plant.sensors();
    const double z0 = s.torso_position_m[2];
    const auto left0 = s.left_sole_m, right0 = s.right_sole_m;
    const lsps::hal::JointCommand hold = plant.hold_command(kStandInit);
    double drift = 0.0, slip = 0.0;
    for (int k = 0; k < 1000; ++k) {
      plant.step(hold);
      drift = std::max(drift, std::abs(s.torso_position_m[2] - z0));
      slip = std::max({slip, std::hypot(s.left_sole_m[0] - left0[0], s.left_sole_m[1] - left0[1]),
                       std::hypot(s.right_sole_m[0] - right0[0], s.right_sole_m[1] - right0[1])});
    }
    OneLegStandRunner runner(OneLegStandSettings{}, config);
    const int steps = runner.settings().steps;
    const OneLegStandResult r =
        runner.run_targets(steps, [&](int t) { return reference_one_leg_targets(t, steps); });
    lsps::rt::Rng rng(7);
    int falls = 0;
    double return_sum = 0.0;
    for (int e = 0; e < 12; ++e) {
      const OneLegStandResult episode = runner.run(random_theta(rng, runner.settings().features, e % 3 == 0 ? 0.004 : 0.0015));
      falls += episode.fallen ? 1 : 0;
      if (!episode.fallen) return_sum += episode.reward;
    }
    state.counters["falls"] = falls;
    state.counters["return_sum"] = return_sum;
    state.counters["drift_um"] = drift * 1e6;
    state.counters["slip_um"] = slip * 1e6;
    state.counters["lift_mm"] = r.right_foot_min_m * 1e3;
    state.counters["head_m"] = r.min_head_height_m;
  }
}
BENCHMARK(BM_NaoValidationFigures)->Arg(3)->Arg(4)->Arg(5)->Arg(10)->Unit(benchmark::kSecond)->Iterations(1);

void BM_NaoReset(benchmark::State& state) {
  NaoPlant plant;
  for (auto _ : state) plant.reset();
}
BENCHMARK(BM_NaoReset)->Unit(benchmark::kMicrosecond);

// Rollouts per minute with the worker pool (one System per worker thread), batches of 20.
void BM_OneLegStandRolloutsPerMinute(benchmark::State& state) {
  OneLegStandPool pool(static_cast<int>(state.range(0)));
  lsps::rt::Rng rng(2);
  std::int64_t rollouts = 0;
  for (auto _ : state) {
    std::vector<NaoTheta> batch;
    for (int e = 0; e < 20; ++e) batch.push_back(random_theta(rng, 10, 0.001));
    benchmark::DoNotOptimize(pool.evaluate(batch));
    rollouts += 20;
  }
  state.counters["rollouts_per_min"] =
      benchmark::Counter(static_cast<double>(rollouts) * 60.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OneLegStandRolloutsPerMinute)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
