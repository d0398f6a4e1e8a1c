// One learning run spread over the ranks of an MPI job (`mpirun -n K lsps train …`): rank 0 runs
// the learner and owns the run folder (run::Run, exactly as in one process); every other rank is a
// rollout worker (run::RolloutWorker: its own rig — plant or robot — executor and RT loop) that
// runs the episodes rank 0 sends and returns what happened.
//
//   rank 0: run::Run::learner_poll ─► EpisodeParams ─encode─► MPI ─► rank w: RolloutWorker (RT loop)
//           ◄─ in episode-id order ◄─ reorder ◄─ decode ◄── MPI ◄─ record + metrics ◄─┘
//
// Determinism: results are handed to the learner in the order of their episode ids, never in the
// order they arrive, and an episode's result depends only on its parameters (the plant starts every
// episode from the same state), so the final policy and the rollout log (every field but the
// wall-clock time of each record) are those of the single-process run, for any K.
//
// Faults: a worker whose drives stay faulted beyond the fault policy reports it and the run stops
// (RunError, resumable folder). A worker that sends nothing for `worker_silence_s` while it has
// episodes (hung, its host frozen or cut off) is given up on: its episodes go to the other workers
// and the run goes on (it stops when none is left), so a hung rank is never a hung run; rank 0 then
// leaves without MPI_Finalize, and mpirun reports the job's end as abnormal. A rank that dies is
// mpirun's to handle: by default it ends the whole job (SIGTERM, then SIGKILL a second later); the
// rollout log and the policy files are written record by record and atomically, so the folder
// resumes (`mpirun -n K lsps train --resume DIR`) to the run it would have been.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lsps/learner/learner.hpp"
#include "lsps/run/options.hpp"
#include "lsps/run/rig.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::run::mpi {

// This process was started by mpirun (OpenMPI's or a PMI launcher's environment is set).
bool launched_by_mpirun();

// MPI for the life of the object (MPI_Init_thread: only the thread that built it calls MPI).
class Job {
 public:
  Job(int* argc, char*** argv);
  ~Job();  // MPI_Finalize, unless leave_without_finalize()
  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // The job is ending abnormally (a signal from mpirun, a silent rank): MPI_Finalize would wait for
  // ranks that will never come.
  void leave_without_finalize() { finalize_ = false; }

 private:
  int rank_ = 0, size_ = 1;
  bool finalize_ = true;
};

// Rank 0 sends `text` to every rank (the settings of the run: worker ranks build their rig from
// them, so a worker host needs no config file). `ok` false on rank 0: there is no run (it failed
// before it began); every rank returns false.
bool share_text(const Job& job, std::string& text, bool ok = true);

struct DistributedOptions {
  int episodes_per_worker = 2;      // in flight per worker: one running, one queued (never learner-late)
  double worker_silence_s = 60.0;   // a worker with episodes that sends nothing this long is given up on
};

// What crossed the wire (also in summary.json's "workers" section).
using TransferCounters = TransferReport;

// Rank 0 (job.size() >= 2): the whole run with the job's other ranks as rollout workers. The rig
// gives the model, the shape and the metric names; its bus is never activated here. Throws
// RunError as run::train does (the folder stays resumable); `transfer` (optional) receives the
// counters.
RunSummary train_rank0(Job& job, Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options,
                       const DistributedOptions& distributed = {}, TransferCounters* transfer = nullptr);

// A worker rank: runs the episodes rank 0 sends on the rig's bus until rank 0 says stop (or
// options.stop_request is set), then returns what its RT side measured. Throws RunError when its
// bus cannot start (rank 0 is told why first).
RtReport serve_episodes(Job& job, Rig& rig, const RunOptions& options);

}  // namespace lsps::run::mpi
