// The RT side of a run without its learner: a rig's bus and task, an executor, the per-tick glue
// and the RT loop under the fault policy — the same pieces, and the same code, as run::train's RT
// side. Episodes come in from somewhere else (another process: lsps::run::mpi's worker ranks; any
// transport a lab has), finished episodes go back out. Nothing here logs or learns: the process
// that owns the run folder does (run::Run).
//
//   transport ─► claim() / submit() ─SPSC─► executor (RT thread) ─SPSC─► peek_finished() ─► transport
//
// Each episode's result depends only on its parameters when the plant starts every episode from the
// same state (ResetMode::kJumpToStart with a plant that resets in ControlTask::episode_started,
// as sim/'s do), so any worker may run any episode and a run spread over many workers is the run
// of one process.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "lsps/hal/control_step.hpp"
#include "lsps/run/options.hpp"
#include "lsps/run/rig.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::run {

class RolloutWorker {
 public:
  using EpisodeParams = rt::EpisodeParams<Cap>;
  using RolloutRecord = rt::RolloutRecord<Cap>;

  // The rig (with a bus) must outlive the worker. Uses options.loop, .faults, .backend_name and
  // .bus_hint. Throws RunError (kSettings) for a rig without a bus or that does not validate.
  RolloutWorker(Rig& rig, const RunOptions& options);
  ~RolloutWorker();  // stop()s
  RolloutWorker(const RolloutWorker&) = delete;
  RolloutWorker& operator=(const RolloutWorker&) = delete;

  // Activates the bus, checks that it answers (RunError kBackend names the backend), starts the
  // executor from the posture read and the RT loop (its own thread, under the fault policy).
  void start();

  // A free slot for the next episode, or nullptr while the executor's queue is full. Fill it
  // (decode_episode), then submit().
  EpisodeParams* claim();
  // Plans the claimed episode's actions against the rig's features and hands it to the RT side.
  // A plan that fails (non-finite Θ, other sizes) is not submitted: the status says why.
  rt::Status submit();

  // The oldest finished episode (in the order they ran) and its task metrics (nullptr for an
  // episode that did not complete), or nullptr when none is waiting. Call release_finished() after.
  const RolloutRecord* peek_finished(const hal::EpisodeMetrics*& metrics);
  void release_finished();

  // The RT side stopped on its own: the drives stayed faulted beyond the fault policy. Returns the
  // reason ("" while it runs).
  std::string failure() const;

  // Ends the RT loop at the next episode boundary (at once while faulted), deactivates the bus and
  // returns what the RT side measured (loop statistics, executor and bus counters, RT allocations).
  RtReport stop();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace lsps::run
