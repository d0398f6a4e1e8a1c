// Wake-up latency of rt::PeriodicLoop at 1 kHz (SteadyClock, SCHED_FIFO and mlockall when
// permitted) running the executor tick, then cyclictest (rt-tests) with the same period, priority
// and CPU on the same machine, one after the other. Prints min / mean / p99 / p99.9 / max of both
// and the p99 ratio. Usage: lsps_bench_latency [seconds=60] [cpu=1] [priority=80]
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "lsps/rt/rt.hpp"

namespace rt = lsps::rt;
using Cap = rt::DefaultCapacity;
using Exec = rt::Executor<Cap>;
using JV = Cap::JointVector;

namespace {

struct Summary {
  double min_us = 0, mean_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
  unsigned long long samples = 0;
};

Summary summarise(const rt::LatencyStats& s) {
  Summary out;
  out.samples = s.count();
  out.min_us = static_cast<double>(s.min_ns()) / 1000.0;
  out.mean_us = s.mean_ns() / 1000.0;
  out.p99_us = s.percentile_us(0.99);
  out.p999_us = s.percentile_us(0.999);
  out.max_us = static_cast<double>(s.max_ns()) / 1000.0;
  return out;
}

Summary run_our_loop(int seconds, int cpu, int priority, std::string& rt_report) {
  auto model = std::make_unique<rt::ExecutorModel<Cap>>();
  rt::FeatureSettings fs;
  fs.features = 19;
  fs.steps = 100;
  model->init({25, 19, 5}, fs, 0.001);
  model->action_mode = rt::ActionMode::kIncrement;
  model->reset_mode = rt::ResetMode::kJumpToStart;
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  auto exec = std::make_unique<Exec>();
  exec->init(*model, *params, *rollouts, JV::Zero(25));
  auto episode = std::make_unique<rt::EpisodeParams<Cap>>();
  episode->resize({25, 19, 5});
  std::atomic<bool> stop{false};
  // A learner stand-in: keeps episodes queued and drains rollouts, off the RT thread.
  std::thread feeder([&] {
    while (!stop.load()) {
      while (rollouts->try_peek() != nullptr) rollouts->release();
      while (params->size_approx() < 4) params->try_push(*episode);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  Summary result;
  std::thread rt_thread([&] {
    rt::RealtimeRequest req;
    req.cpu = cpu;
    req.fifo_priority = priority;
    const rt::RealtimeReport report = rt::make_current_thread_realtime(req);
    char text[512];
    report.describe(text, sizeof(text));
    rt_report = text;
    rt::SteadyClock clock;
    rt::PeriodicLoop<rt::SteadyClock> loop(clock, 1'000'000);
    rt::NoReward<Cap> reward;
    JV q_meas = JV::Zero(25), q_cmd = JV::Zero(25);
    loop.run([&](const rt::TickInfo&) noexcept {
      exec->tick(q_meas, true, reward, q_cmd);
      return true;
    }, static_cast<std::uint64_t>(seconds) * 1000);
    result = summarise(loop.stats().wake_latency);
    std::printf("lsps loop: %llu ticks, %llu overruns, %llu missed periods\n",
                static_cast<unsigned long long>(loop.stats().ticks),
                static_cast<unsigned long long>(loop.stats().overruns),
                static_cast<unsigned long long>(loop.stats().missed_periods));
  });
  rt_thread.join();
  stop = true;
  feeder.join();
  return result;
}

// Runs cyclictest and reads its histogram (-h, 1 µs bins) into the same statistics.
bool run_cyclictest(int seconds, int cpu, int priority, Summary& out) {
  char cmd[256];
  std::snprintf(cmd, sizeof(cmd),
                "cyclictest -q -m -t1 -p%d -a%d -i1000 -l%d -h10000 2>&1", priority, cpu,
                seconds * 1000);
  FILE* pipe = popen(cmd, "r");
  if (pipe == nullptr) return false;
  auto stats = std::make_unique<rt::LatencyStats>();
  char line[512];
  double max_us = -1;
  unsigned long long overflows = 0;
  // Histogram rows come before "# Total:"; after it cyclictest lists overflow cycle numbers, whose
  // wrapped lines look like rows and must not be read as bins.
  bool in_histogram = true;
  while (std::fgets(line, sizeof(line), pipe) != nullptr) {
    unsigned bin = 0;
    unsigned long long count = 0;
    if (std::strncmp(line, "# Total:", 8) == 0) in_histogram = false;
    if (in_histogram && line[0] != '#' && std::sscanf(line, "%u %llu", &bin, &count) == 2) {
      // cyclictest bin b holds latencies in [b, b+1) µs; feed the bin's midpoint.
      for (unsigned long long i = 0; i < count; ++i) stats->add(static_cast<std::int64_t>(bin) * 1000 + 500);
    } else if (std::sscanf(line, "# Max Latencies: %lf", &max_us) == 1) {
    } else if (std::sscanf(line, "# Histogram Overflows: %llu", &overflows) == 1) {
    }
  }
  // Samples beyond the histogram (>= 10 ms) count too, at cyclictest's reported maximum.
  for (unsigned long long i = 0; i < overflows; ++i)
    stats->add(static_cast<std::int64_t>((max_us >= 0 ? max_us : 10000.0) * 1000.0));
  const int rc = pclose(pipe);
  if (rc != 0 || stats->count() == 0) return false;
  out = summarise(*stats);
  if (max_us >= 0) out.max_us = max_us;
  return true;
}

void print(const char* name, const Summary& s) {
  std::printf("%-11s samples %8llu  min %7.1f  mean %7.1f  p99 %7.1f  p99.9 %7.1f  max %8.1f  (us)\n",
              name, s.samples, s.min_us, s.mean_us, s.p99_us, s.p999_us, s.max_us);
}

}  // namespace

int main(int argc, char** argv) {
  const int seconds = argc > 1 ? std::atoi(argv[1]) : 60;
  const int cpu = argc > 2 ? std::atoi(argv[2]) : 1;
  const int priority = argc > 3 ? std::atoi(argv[3]) : 80;
  std::string report;
  std::printf("1 kHz for %d s on CPU %d, SCHED_FIFO priority %d\n", seconds, cpu, priority);
  const Summary ours = run_our_loop(seconds, cpu, priority, report);
  std::printf("%s\n", report.c_str());
  Summary cyclic;
  const bool have_cyclictest = run_cyclictest(seconds, cpu, priority, cyclic);
  print("lsps loop", ours);
  if (!have_cyclictest) {
    std::printf("cyclictest: could not run (is rt-tests installed?)\n");
    return 1;
  }
  print("cyclictest", cyclic);
  std::printf("ratio lsps/cyclictest: p99 %.2f  p99.9 %.2f  max %.2f\n", ours.p99_us / cyclic.p99_us,
              ours.p999_us / cyclic.p999_us, ours.max_us / cyclic.max_us);
  return 0;
}
