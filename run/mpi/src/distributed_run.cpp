#include "lsps/run/mpi/distributed_run.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <list>
#include <map>
#include <optional>
#include <thread>
#include <vector>

#include "lsps/run/episode_wire.hpp"
#include "lsps/run/error.hpp"
#include "lsps/run/rollout_worker.hpp"
#include "lsps/run/run.hpp"
#include "mailboxes.hpp"

namespace lsps::run::mpi {
namespace {

enum Tag : int {
  kEpisode = 1,  // rank 0 → worker: one encoded episode
  kStop = 2,     // rank 0 → worker: no more episodes; stop and report
  kResult = 3,   // worker → rank 0: one encoded result
  kFailed = 4,   // worker → rank 0: its RT side cannot go on (text)
  kReport = 5,   // worker → rank 0: its RtReport, at the end
};

using detail::idle;
using detail::Inbox;
using detail::Outbox;
using detail::steady_s;

constexpr double kWaitForever = std::numeric_limits<double>::infinity();

// The counters of a worker's RT side, summed on rank 0 (the strings are rank 0's own).
constexpr int kReportFields = 24;
Bytes encode_report(const RtReport& r) {
  const std::uint64_t u[] = {r.ticks, r.deadline_misses, r.missed_periods, r.learner_late_ticks,
                             r.rollout_backpressure_ticks, r.params_rejected, r.episodes_started,
                             r.episodes_completed, r.episodes_aborted, r.fault_ticks, r.position_clamps,
                             r.velocity_clamps, r.nonfinite_actions, r.nonfinite_rewards, r.bus_timeouts,
                             r.bus_errors, r.bus_partial, r.rt_heap_allocations, r.loop_runs, r.reactivations,
                             r.reactivation_failures, static_cast<std::uint64_t>(r.latency_max_ns),
                             static_cast<std::uint64_t>(r.latency_min_ns), 0};
  static_assert(sizeof u / sizeof u[0] == kReportFields, "one field per counter");
  Bytes b(sizeof u + 2 * sizeof(double));
  std::memcpy(b.data(), u, sizeof u);
  const double d[] = {r.latency_p99_us, r.latency_p999_us};
  std::memcpy(b.data() + sizeof u, d, sizeof d);
  return b;
}

bool add_report(const Bytes& b, RtReport& sum, bool first) {
  std::uint64_t u[kReportFields];
  double d[2];
  if (b.size() != sizeof u + sizeof d) return false;
  std::memcpy(u, b.data(), sizeof u);
  std::memcpy(d, b.data() + sizeof u, sizeof d);
  std::uint64_t* fields[] = {&sum.ticks, &sum.deadline_misses, &sum.missed_periods, &sum.learner_late_ticks,
                             &sum.rollout_backpressure_ticks, &sum.params_rejected, &sum.episodes_started,
                             &sum.episodes_completed, &sum.episodes_aborted, &sum.fault_ticks, &sum.position_clamps,
                             &sum.velocity_clamps, &sum.nonfinite_actions, &sum.nonfinite_rewards, &sum.bus_timeouts,
                             &sum.bus_errors, &sum.bus_partial, &sum.rt_heap_allocations, &sum.loop_runs,
                             &sum.reactivations, &sum.reactivation_failures};
  for (std::size_t k = 0; k < sizeof fields / sizeof fields[0]; ++k) *fields[k] += u[k];
  const auto max_ns = static_cast<std::int64_t>(u[21]), min_ns = static_cast<std::int64_t>(u[22]);
  sum.latency_max_ns = std::max(sum.latency_max_ns, max_ns);
  sum.latency_min_ns = first ? min_ns : std::min(sum.latency_min_ns, min_ns);
  sum.latency_p99_us = std::max(sum.latency_p99_us, d[0]);
  sum.latency_p999_us = std::max(sum.latency_p999_us, d[1]);
  return true;
}

Bytes text_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }
std::string bytes_text(const Bytes& b) { return std::string(b.begin(), b.end()); }

// Rank 0's view of one worker.
struct WorkerSlot {
  int rank = 0;
  std::deque<std::uint64_t> in_flight;  // episode ids sent, in the order sent (= the order it runs them)
  double last_heard_s = 0.0;
  bool stopped = false;  // it reported a failure, or went silent: it gets nothing more
};

// One episode from the moment rank 0 took it from the learner until it goes back in id order.
struct Pending {
  std::uint64_t id = 0;
  bool dropped = false;  // the worker's executor refused it (counted there, as in one process)
  bool arrived = false;
  int from = 0;
  Bytes episode;  // kept until its result arrives: a silent worker's episodes go to another
  Bytes result;
};

}  // namespace

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

Job::Job(int* argc, char*** argv) {
  // Our loops poll with MPI_Iprobe / MPI_Test and pause on their own when idle. OpenMPI's
  // yield-when-idle (which mpirun turns on for an oversubscribed host) makes every such call give
  // the core away as well; beside busy plants each call then waited for a time slice, and runs
  // stalled for tens of seconds. Off, always: there is nothing for it to add here.
  ::setenv("OMPI_MCA_mpi_yield_when_idle", "0", 1);
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Job::~Job() {
  if (finalize_) MPI_Finalize();
}

bool share_text(const Job& job, std::string& text, bool ok) {
  long long n = (job.rank() == 0 && ok) ? static_cast<long long>(text.size()) : -1;
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  if (n < 0) return false;
  text.resize(static_cast<std::size_t>(n));
  MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return true;
}

RunSummary train_rank0(Job& job, Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options,
                       const DistributedOptions& dist, TransferCounters* transfer) {
  if (job.size() < 2) throw RunError(ErrorKind::kSettings, "a distributed run needs at least one worker rank");
  if (dist.episodes_per_worker < 1) throw RunError(ErrorKind::kSettings, "episodes_per_worker must be >= 1");
  std::unique_ptr<Run> run_holder;
  try {
    run_holder = std::make_unique<Run>(rig, std::move(learner), options);
    run_holder->start_remote();
  } catch (...) {
    // No run (a folder that holds another run, a log of other settings, …): the workers are
    // waiting for episodes; they are told to stop before the error goes up.
    Outbox bye;
    for (int w = 1; w < job.size(); ++w) bye.send(Bytes{}, w, kStop);
    bye.drain(5.0);
    throw;
  }
  Run& run = *run_holder;
  Run::RemoteEpisodes remote = run.remote();
  TransferCounters tc;
  tc.workers = job.size() - 1;
  std::vector<WorkerSlot> workers(static_cast<std::size_t>(tc.workers));
  const double t_start = steady_s();
  for (int w = 0; w < tc.workers; ++w) {
    workers[static_cast<std::size_t>(w)].rank = w + 1;
    workers[static_cast<std::size_t>(w)].last_heard_s = t_start;
  }
  std::deque<Pending> order;   // every episode taken from the learner and not yet handed back, id order
  std::deque<std::uint64_t> unsent;  // ids waiting for a worker with room
  int lost_workers = 0;
  Outbox outbox;
  Inbox inbox;
  Bytes message;
  std::string failure;
  bool stopped_by_request = false;

  auto pending_of = [&](std::uint64_t id) -> Pending* {
    for (Pending& p : order)
      if (p.id == id) return &p;
    return nullptr;
  };
  // A worker given up on (silent, or stopped in the middle of a message): its episodes go to the
  // others, first in line (results are keyed by id, so the run is the same whoever runs them).
  // With none left, the run stops.
  auto give_up_on = [&](WorkerSlot& w, const char* what, double for_s) {
    char text[240];
    std::snprintf(text, sizeof text,
                  "worker rank %d sent nothing for %.0f s%s with %zu episode(s) to run: they go to the other workers",
                  w.rank, for_s, what, w.in_flight.size());
    w.stopped = true;
    ++lost_workers;
    outbox.abandon(w.rank);
    unsent.insert(unsent.begin(), w.in_flight.begin(), w.in_flight.end());
    w.in_flight.clear();
    run.note(text);
    if (!options.quiet) std::fprintf(stderr, "lsps: %s\n", text);
    if (lost_workers == tc.workers) throw RunError(ErrorKind::kRun, "every worker rank went silent");
  };

  // Back to the learner in id order (metrics first, as the RT side publishes them), as far as the
  // results have arrived. Returns true when it handed any back.
  auto deliver = [&]() -> bool {
    bool moved = false;
    while (!order.empty() && (order.front().dropped || order.front().arrived)) {
      Pending& p = order.front();
      if (p.dropped) {
        order.pop_front();
        continue;
      }
      hal::EpisodeMetrics* m = remote.metrics.try_claim();
      rt::RolloutRecord<Cap>* rec = remote.rollouts.try_claim();
      if (m == nullptr || rec == nullptr) break;  // the learner drains them first
      bool has_metrics = false;
      std::string why;
      if (!decode_result(p.result.data(), p.result.size(), *rec, *m, has_metrics, why))
        throw RunError(ErrorKind::kRun, "worker rank " + std::to_string(p.from) + " sent a malformed result: " + why);
      if (has_metrics) remote.metrics.publish();
      remote.rollouts.publish();
      order.pop_front();
      moved = true;
    }
    return moved;
  };

  try {
    while (!run.done()) {
      if (options.stop_request != nullptr && options.stop_request->load()) {
        stopped_by_request = true;
        break;
      }
      bool busy = run.learner_poll();
      // Take every episode the learner published, in order.
      while (rt::EpisodeParams<Cap>* p = remote.params.try_peek()) {
        order.emplace_back();
        order.back().id = p->episode_id;
        encode_episode(*p, order.back().episode);
        unsent.push_back(p->episode_id);
        remote.params.release();
        busy = true;
      }
      // Hand them to the workers with room, the least loaded first.
      while (!unsent.empty()) {
        WorkerSlot* best = nullptr;
        for (WorkerSlot& w : workers)
          if (!w.stopped && static_cast<int>(w.in_flight.size()) < dist.episodes_per_worker &&
              (best == nullptr || w.in_flight.size() < best->in_flight.size()))
            best = &w;
        if (best == nullptr) break;
        if (best->in_flight.empty()) best->last_heard_s = steady_s();  // its silence counts from now
        const Pending* p = pending_of(unsent.front());
        best->in_flight.push_back(unsent.front());
        tc.bytes_to_workers += p->episode.size();
        ++tc.episodes_sent;
        outbox.send(p->episode, best->rank, kEpisode);
        unsent.pop_front();
        busy = true;
      }
      outbox.reap();
      // Results, in whatever order they come.
      int from = 0, tag = 0;
      for (;;) {
        const Inbox::Got got = inbox.poll(MPI_ANY_SOURCE, dist.worker_silence_s, from, tag, message);
        if (got == Inbox::Got::kNothing) break;
        busy = true;
        if (from < 1 || from > tc.workers) continue;
        WorkerSlot& w = workers[static_cast<std::size_t>(from - 1)];
        if (w.stopped) continue;  // a worker given up on that came back: its episodes ran elsewhere
        if (got == Inbox::Got::kStalled) {
          give_up_on(w, " of a message it had begun", steady_s() - w.last_heard_s);
          continue;
        }
        w.last_heard_s = steady_s();
        if (tag == kFailed) {
          w.stopped = true;
          throw RunError(ErrorKind::kRun, "worker rank " + std::to_string(from) + ": " + bytes_text(message));
        }
        if (tag != kResult) continue;
        tc.bytes_from_workers += message.size();
        ++tc.results_received;
        std::uint64_t id = 0;
        // The id sits after the header (3 × u32) and the sizes (3 × i32).
        if (message.size() < 24 + sizeof id)
          throw RunError(ErrorKind::kRun, "worker rank " + std::to_string(from) + " sent a truncated result");
        std::memcpy(&id, message.data() + 24, sizeof id);
        // The worker runs its episodes in the order sent: ids before this one that it did not
        // return were refused by its executor.
        while (!w.in_flight.empty() && w.in_flight.front() != id) {
          if (Pending* p = pending_of(w.in_flight.front())) p->dropped = true;
          w.in_flight.pop_front();
        }
        Pending* p = w.in_flight.empty() ? nullptr : pending_of(id);
        if (p == nullptr)
          throw RunError(ErrorKind::kRun, "worker rank " + std::to_string(from) + " returned episode " +
                                              std::to_string(id) + ", which it was not sent");
        w.in_flight.pop_front();
        p->arrived = true;
        p->from = from;
        p->result.swap(message);
        p->episode = Bytes{};
      }
      if (deliver()) busy = true;
      // A worker with episodes that stays silent (hung, its host frozen or cut off) is given up on.
      const double now = steady_s();
      for (WorkerSlot& w : workers)
        if (!w.stopped && !w.in_flight.empty() && now - w.last_heard_s > dist.worker_silence_s)
          give_up_on(w, "", now - w.last_heard_s);
      if (!busy) idle();
    }
  } catch (const RunError& e) {
    failure = e.what();
    // A worker failed: what had come back before it is logged all the same (nothing that ran is
    // lost; the resume runs the rest).
    try {
      for (int rounds = 0; rounds < 1000 && (deliver() || run.learner_poll()); ++rounds) {
      }
    } catch (const std::exception&) {
    }
  }

  // The end: every worker is told to stop and sends its RT report (a failed one sent its reason
  // instead and is gone). On a signal the job is ending: no waiting for anyone.
  RtReport rt;
  rt.clock = options.loop.steady_clock ? "steady" : "virtual";
  rt.control_rate_hz = options.loop.control_rate_hz;
  rt.realtime = "on " + std::to_string(tc.workers) + " MPI worker rank(s)";
  bool reports_complete = true;
  if (!stopped_by_request) {
    for (const WorkerSlot& w : workers)
      if (!w.stopped) outbox.send(Bytes{}, w.rank, kStop);
    int waiting = 0;
    for (const WorkerSlot& w : workers) waiting += w.stopped ? 0 : 1;
    const double give_up = steady_s() + std::max(5.0, dist.worker_silence_s);
    bool first = true;
    while (waiting > 0 && steady_s() < give_up) {
      outbox.reap();
      int from = 0, tag = 0;
      const Inbox::Got got = inbox.poll(MPI_ANY_SOURCE, dist.worker_silence_s, from, tag, message);
      if (got == Inbox::Got::kNothing) {
        idle();
        continue;
      }
      if (from < 1 || from > tc.workers || workers[static_cast<std::size_t>(from - 1)].stopped) continue;
      if (got == Inbox::Got::kStalled) {  // its report will not come: waiting runs out, reports incomplete
        workers[static_cast<std::size_t>(from - 1)].stopped = true;
        continue;
      }
      if (tag == kReport) {
        add_report(message, rt, first);
        first = false;
        workers[static_cast<std::size_t>(from - 1)].stopped = true;
        --waiting;
      } else if (tag == kFailed) {
        workers[static_cast<std::size_t>(from - 1)].stopped = true;
        --waiting;
        if (failure.empty()) failure = "worker rank " + std::to_string(from) + ": " + bytes_text(message);
      }
    }
    reports_complete = waiting == 0 && outbox.drain(1.0);
    if (!reports_complete && failure.empty()) failure = "not every worker rank reported at the end";
  }
  // MPI_Finalize would wait for a rank that is gone or hung.
  if (!reports_complete || stopped_by_request || lost_workers > 0) job.leave_without_finalize();

  if (!failure.empty()) run.note("run stopped: " + failure);
  if (stopped_by_request) {
    run.note("run stopped on request (signal)");
    run.skip_plot();
  }
  if (transfer != nullptr) *transfer = tc;
  RunSummary sum;
  std::string results_error;
  try {
    sum = run.finish(&rt);
    sum.transfer = tc;
    write_summary(options.folder, sum);
  } catch (const RunError& e) {
    results_error = e.what();
  } catch (const std::exception& e) {
    results_error = e.what();
  }
  const std::string also = results_error.empty() ? "" : "; also: " + results_error;
  if (!failure.empty())
    throw RunError(ErrorKind::kRun, "the run stopped: " + failure + "; resume it with --resume" + also);
  if (stopped_by_request)
    throw RunError(ErrorKind::kRun, "the run was stopped (signal); resume it with --resume" + also);
  if (!results_error.empty()) throw RunError(ErrorKind::kRun, results_error);
  return sum;
}

RtReport serve_episodes(Job& job, Rig& rig, const RunOptions& options) {
  Outbox outbox;
  Inbox inbox;
  RolloutWorker worker(rig, options);
  try {
    worker.start();
  } catch (const std::exception& e) {
    outbox.send(text_bytes(std::string("cannot start its ") + options.backend_name + " backend: " + e.what()), 0,
                kFailed);
    outbox.drain(5.0);
    throw;
  }
  std::deque<Bytes> queued;  // episodes received while the executor's queue was full
  Bytes message, out;
  bool stopping = false;
  for (;;) {
    bool busy = false;
    int from = 0, tag = 0;
    // Rank 0 is never given up on here: a message from it may take as long as it takes, and the
    // loop goes on (its stop request, its episodes) meanwhile.
    while (!stopping && inbox.poll(0, kWaitForever, from, tag, message) == Inbox::Got::kMessage) {
      busy = true;
      if (tag == kStop) stopping = true;
      if (tag == kEpisode) queued.push_back(std::move(message));
    }
    while (!stopping && !queued.empty()) {
      RolloutWorker::EpisodeParams* slot = worker.claim();
      if (slot == nullptr) break;
      std::string why;
      if (!decode_episode(queued.front().data(), queued.front().size(), *slot, why)) {
        outbox.send(text_bytes("a malformed episode from rank 0: " + why), 0, kFailed);
        outbox.drain(5.0);
        worker.stop();
        throw RunError(ErrorKind::kRun, "a malformed episode from rank 0: " + why);
      }
      // A plan that fails is not run; rank 0 sees the id skipped, as the executor's refusal.
      worker.submit();
      queued.pop_front();
      busy = true;
    }
    const hal::EpisodeMetrics* metrics = nullptr;
    while (const RolloutWorker::RolloutRecord* rec = worker.peek_finished(metrics)) {
      encode_result(*rec, metrics, out);
      worker.release_finished();
      outbox.send(std::move(out), 0, kResult);
      out = Bytes{};
      busy = true;
    }
    outbox.reap();
    const std::string failed = worker.failure();
    if (!failed.empty()) {
      outbox.send(text_bytes(failed), 0, kFailed);
      outbox.drain(5.0);
      worker.stop();
      throw RunError(ErrorKind::kRun, failed);
    }
    if (stopping) break;
    if (options.stop_request != nullptr && options.stop_request->load()) break;
    if (!busy) idle();
  }
  const RtReport report = worker.stop();
  if (stopping) {
    outbox.send(encode_report(report), 0, kReport);
    outbox.drain(10.0);
  } else {
    job.leave_without_finalize();  // a signal: the job is ending
  }
  return report;
}

}  // namespace lsps::run::mpi
