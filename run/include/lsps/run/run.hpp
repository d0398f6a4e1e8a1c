// One learning run over any hal::JointBus + hal::ControlTask + learner::Learner: the RT side (the
// executor and the per-tick glue), the learner side (the episode schedule, the rollout log, the
// policy files, the curve) and the run folder.
//
// Two ways to drive it:
//  * run::train(rig, learner, options): lsps runs both threads — the RT thread (rt::PeriodicLoop on
//    the steady or the virtual clock; bus.read → task → executor.tick → bus.write, no allocation)
//    and the learner thread — and returns the summary the lsps command prints.
//  * run::Run, step-wise, inside a host's own threads: its real-time callback (a ros2_control
//    update(), a libfranka control callback) calls rt_step() once per period with the state it
//    read and sends the command rt_step() wrote; its own non-RT thread calls learner_poll() until
//    done(), then finish(). train() is exactly this with our two threads.
//
//   host RT callback ── rt_step(state) ─► hal::ControlStep ─► rt::Executor ─► command
//                                                   │ rollouts, metrics (SPSC)  ▲ EpisodeParams (SPSC)
//   host thread ─────── learner_poll() ─► learner::LearningSession ─► store (log, policies, curve)
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "lsps/hal/control_step.hpp"
#include "lsps/learner/learner.hpp"
#include "lsps/run/error.hpp"
#include "lsps/run/options.hpp"
#include "lsps/run/rig.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::run {

class Run {
 public:
  // Opens the run folder (a new one, or options.resume: replays its rollout log through a fresh
  // schedule, which rebuilds the learner, its random stream and the curve bit-exactly), locks it,
  // and preallocates the executor and the channels. The rig must outlive the Run. `learner` must be
  // built from the same settings as the run's (on resume: as when it started). Throws RunError.
  Run(Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options);
  ~Run();
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  // Starts the executor from the robot's posture now (the state a first bus read returned).
  // Throws RunError (kBackend) when the posture is outside the joint limits or not finite.
  void start(const hal::JointState& now);

  // For a host that runs the episodes elsewhere (lsps::run::mpi's rank 0, whose rollout workers
  // are other processes): no local executor starts. The host takes each planned episode from
  // remote().params in the order published (the order of the episode ids), has it run, and hands
  // back each episode's metrics, then its record, in that same order, through remote().metrics and
  // remote().rollouts. learner_poll() then goes on exactly as with a local executor, so the run
  // (schedule, log, policies) is the same run whoever ran its episodes.
  struct RemoteEpisodes {
    hal::RunExecutor::ParamsChannel& params;
    hal::RunExecutor::RolloutChannel& rollouts;
    hal::MetricsChannel& metrics;
  };
  void start_remote();
  RemoteEpisodes remote();

  // RT side, once per period (noexcept, allocation-free): the state read this period and how the
  // read went; the command to send is written to `command`.
  rt::TickStatus rt_step(const hal::JointState& measured, hal::BusStatus read_status,
                         hal::JointCommand& command) noexcept {
    return control_step_->step(measured, read_status, command);
  }
  // The same with the bus I/O (what our RT thread calls).
  hal::ControlStep& control_step() noexcept { return *control_step_; }

  // Learner side (the host's non-RT thread): takes finished episodes, logs them, updates the
  // policy, publishes the next episodes. Returns true when it did something. Throws RunError on an
  // I/O failure (the run cannot go on; what was logged stays).
  bool learner_poll();
  // Every round of the schedule is done (and the last rollout logged).
  bool done() const;

  // Writes the curve (CSV, PNG), the filmstrip, the events and the summary. `rt` is what the RT
  // side measured (our RT thread's report; a host passes what it has, or nothing).
  RunSummary finish(const RtReport* rt = nullptr);

  // A line in the run's events.log (UTC-stamped).
  void note(const std::string& text);
  // finish() leaves curve.png out (a run stopped by Ctrl-C / SIGTERM ends at once; gnuplot can take
  // seconds on a slow machine; the resumed run draws the whole curve at its end).
  void skip_plot();

  const learner::LearningSession& session() const;
  const RunOptions& options() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
  std::unique_ptr<hal::ControlStep> control_step_;
};

// The whole run with lsps's two threads. The bus is activated (drives enabled) first and
// deactivated at the end; a bus silent at start is a RunError (kBackend).
RunSummary train(Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options);

// One read of the bus with `timeout_s`: throws RunError (kBackend) naming `backend_hint` when no
// joint answered, or when the bus reports another joint count.
void require_live_bus(hal::JointBus& bus, double timeout_s, const std::string& backend_hint,
                      hal::JointState& state);

}  // namespace lsps::run
