// run::train: a Run with lsps's own two threads (the RT thread of rt_thread.cpp and a learner
// thread that calls Run::learner_poll until the schedule is done).
#include <atomic>
#include <chrono>
#include <thread>

#include "lsps/run/run.hpp"
#include "rt_thread.hpp"

namespace lsps::run {

RunSummary train(Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options) {
  if (!rig.bus) throw RunError(ErrorKind::kSettings, "run::train needs a rig with a bus (run::Run drives a host's own I/O)");
  Run run(rig, std::move(learner), options);

  // Drives on just before the RT thread starts (a drive-side command watchdog then sees commands
  // within one period), and the silent-bus check is the first read.
  if (const hal::BusStatus st = rig.bus->activate(); st != hal::BusStatus::kOk)
    throw RunError(ErrorKind::kBackend, std::string("cannot activate the ") + options.backend_name +
                                            " bus (" + hal::to_string(st) + ")");
  struct Deactivate {
    hal::JointBus& bus;
    ~Deactivate() { bus.deactivate(); }
  } deactivate_at_exit{*rig.bus};
  auto first_state = std::make_unique<hal::JointState>();
  require_live_bus(*rig.bus, options.loop.bus_timeout_s,
                   options.bus_hint.empty() ? "on the " + options.backend_name + " bus" : options.bus_hint, *first_state);
  run.start(*first_state);

  std::atomic<bool> stop{false}, abort{false};
  std::string learner_error;
  RtReport rt_report;
  std::thread rt_thread([&] { run_rt_thread(options.loop, *rig.bus, run.control_step(), stop, abort, rt_report); });
  std::thread learner_thread([&] {
    try {
      while (!abort.load() && !run.done())
        if (!run.learner_poll()) std::this_thread::sleep_for(std::chrono::microseconds(50));
    } catch (const std::exception& e) {
      learner_error = e.what();
      abort.store(true);
    }
    stop.store(true, std::memory_order_release);
  });
  learner_thread.join();
  rt_thread.join();

  RunSummary sum = run.finish(&rt_report);
  if (!learner_error.empty()) {
    throw RunError(ErrorKind::kRun, "the run stopped: " + learner_error);
  }
  return sum;
}

}  // namespace lsps::run
