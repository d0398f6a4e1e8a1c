// The RT loop of a run under the fault policy (options.hpp, FaultPolicy), internal to lsps::run:
// runs the RT thread (rt_thread.hpp) and, when the drives stay faulted for reenable_after_s, takes
// the bus back on this (non-RT) thread, re-activates the drives and starts the RT thread again, or
// gives up with the reason. Shared by run::train (beside its learner thread) and run::RolloutWorker
// (beside a transport), so that both treat a fault the same way.
#pragma once

#include <atomic>
#include <string>

#include "lsps/hal/control_step.hpp"
#include "lsps/run/options.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::run {

// Blocks until `stop` (at an episode boundary) or `abort`. Returns "" or, when the drives stayed
// faulted beyond the policy, the reason (and sets `abort`). `report` sums every RT loop started.
std::string supervise_rt_loop(const RunOptions& options, hal::JointBus& bus, hal::ControlStep& step,
                              const std::atomic<bool>& stop, std::atomic<bool>& abort, RtReport& report);

}  // namespace lsps::run
