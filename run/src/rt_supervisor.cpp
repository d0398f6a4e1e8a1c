#include "rt_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "lsps/hal/clock.hpp"
#include "rt_thread.hpp"

namespace lsps::run {

std::string supervise_rt_loop(const RunOptions& options, hal::JointBus& bus, hal::ControlStep& step,
                              const std::atomic<bool>& stop, std::atomic<bool>& abort, RtReport& report) {
  const FaultPolicy& fp = options.faults;
  const auto fault_ticks_limit =
      static_cast<std::int64_t>(std::ceil(std::max(0.0, fp.reenable_after_s) * options.loop.control_rate_hz));
  int reenables_in_a_row = 0;
  double fault_s = 0.0;
  std::uint64_t completed_at_fault = 0;
  for (;;) {
    RtExit exit = RtExit::kStopped;
    std::thread rt_thread([&] { exit = run_rt_thread(options.loop, bus, step, stop, abort, report, fault_ticks_limit); });
    rt_thread.join();
    if (exit != RtExit::kFaultedTooLong) return "";
    // The drives have been faulted for reenable_after_s: an episode completed since the last
    // re-activation means they had come back, so this is a new fault.
    const std::uint64_t completed = step.executor().counters().episodes_completed;
    if (completed != completed_at_fault) {
      reenables_in_a_row = 0;
      fault_s = 0.0;
      completed_at_fault = completed;
    }
    fault_s += std::max(0.0, fp.reenable_after_s);
    if (reenables_in_a_row >= fp.max_reenables_in_a_row || fault_s >= fp.max_fault_s) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "the drives stayed faulted: %d re-activations in a row without a completed episode, %.1f s of "
                    "faults (limits: %d, %.1f s)",
                    reenables_in_a_row, fault_s, fp.max_reenables_in_a_row, fp.max_fault_s);
      abort.store(true);
      return text;
    }
    ++reenables_in_a_row;
    ++report.reactivations;
    bus.activate();
    auto state = std::make_unique<hal::JointState>();
    const hal::BusStatus st =
        bus.read(*state, hal::monotonic_ns() + static_cast<std::int64_t>(options.loop.bus_timeout_s * 1e9));
    if (st != hal::BusStatus::kOk) ++report.reactivation_failures;
    if (abort.load() || stop.load()) return "";
  }
}

}  // namespace lsps::run
