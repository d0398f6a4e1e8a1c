// run::train: a Run with lsps's own two threads — the RT thread of rt_thread.cpp and a learner
// thread that calls Run::learner_poll until the schedule is done — and the fault policy
// (options.hpp, FaultPolicy): a lasting fault hands the bus back to this (non-RT) thread, which
// re-activates the drives and restarts the RT loop, or stops the run with a clear error.
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "lsps/hal/clock.hpp"
#include "lsps/run/run.hpp"
#include "rt_supervisor.hpp"
#include "rt_thread.hpp"

namespace lsps::run {

RunSummary train(Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options) {
  if (!rig.bus) throw RunError(ErrorKind::kSettings, "run::train needs a rig with a bus (run::Run drives a host's own I/O)");
  Run run(rig, std::move(learner), options);

  // Drives on just before the RT thread starts (a drive-side command watchdog then sees commands
  // within one period); the silent-bus check is the first read, and its answer the first state.
  if (const hal::BusStatus st = rig.bus->activate(); st != hal::BusStatus::kOk)
    throw RunError(ErrorKind::kBackend, std::string("cannot activate the ") + options.backend_name +
                                            " bus (" + hal::to_string(st) + ")");
  DeactivateOnExit deactivate(*rig.bus);  // the drives go off however the run ends, once
  const std::string hint = options.bus_hint.empty() ? "on the " + options.backend_name + " bus" : options.bus_hint;
  auto first_state = std::make_unique<hal::JointState>();
  require_live_bus(*rig.bus, options.loop.bus_timeout_s, hint, *first_state);
  run.start(*first_state);

  std::atomic<bool> stop{false}, abort{false};
  std::string learner_error;
  bool stopped_by_request = false;
  RtReport rt_report;
  std::thread learner_thread([&] {
    try {
      while (!abort.load() && !run.done()) {
        if (options.stop_request != nullptr && options.stop_request->load()) {
          stopped_by_request = true;
          break;
        }
        if (!run.learner_poll()) std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    } catch (const std::exception& e) {
      learner_error = e.what();
      abort.store(true);
    }
    stop.store(true, std::memory_order_release);
  });

  // The RT loop, restarted after each re-activation of faulted drives (this thread is not RT).
  const std::string fault_error = supervise_rt_loop(options, *rig.bus, run.control_step(), stop, abort, rt_report);
  learner_thread.join();
  // The RT side gave up on faulted drives: episodes that completed before are still in the channel;
  // they are logged (nothing that ran is lost), then the run stops.
  if (!fault_error.empty() && learner_error.empty()) {
    try {
      while (run.learner_poll()) {
      }
    } catch (const std::exception& e) {
      learner_error = e.what();
    }
  }

  if (!fault_error.empty()) run.note("run stopped: " + fault_error);
  if (!learner_error.empty()) run.note("run stopped: " + learner_error);
  if (stopped_by_request) {
    run.note("run stopped on request (signal)");
    run.skip_plot();
  }
  deactivate.now();  // before the summary, so that the bus counters include the deactivation
  // The cause of a stop comes first in the error; a failure to write the results is added to it.
  RunSummary sum;
  std::string results_error;
  try {
    sum = run.finish(&rt_report);
  } catch (const RunError& e) {
    results_error = e.what();
  }
  const std::string also = results_error.empty() ? "" : "; also: " + results_error;
  if (!fault_error.empty())
    throw RunError(ErrorKind::kRun, "the run stopped: " + fault_error + "; resume it with --resume" + also);
  if (!learner_error.empty())
    throw RunError(ErrorKind::kRun, "the run stopped: " + learner_error + "; resume it with --resume" + also);
  if (stopped_by_request)
    throw RunError(ErrorKind::kRun, "the run was stopped (signal); resume it with --resume" + also);
  if (!results_error.empty()) throw RunError(ErrorKind::kRun, results_error);
  return sum;
}

}  // namespace lsps::run
