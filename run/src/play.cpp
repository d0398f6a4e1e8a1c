#include "lsps/run/play.hpp"

#include <atomic>
#include <chrono>
#include <thread>

#include "lsps/hal/control_step.hpp"
#include "lsps/run/error.hpp"
#include "lsps/run/run.hpp"
#include "rt_thread.hpp"

namespace lsps::run {

PlayReport play(Rig& rig, const Eigen::MatrixXd& theta, std::uint64_t policy_version, int episodes,
                const LoopOptions& loop, double timeout_s_per_episode) {
  try {
    validate_rig(rig);
  } catch (const std::exception& e) {
    throw RunError(ErrorKind::kSettings, e.what());
  }
  if (!rig.bus) throw RunError(ErrorKind::kSettings, "run::play needs a rig with a bus");
  if (episodes < 1) throw RunError(ErrorKind::kSettings, "--episodes must be >= 1");
  if (theta.rows() != rig.model->size.joints || theta.cols() != rig.model->size.features)
    throw RunError(ErrorKind::kSettings, "the policy's Θ is " + std::to_string(theta.rows()) + " x " +
                                             std::to_string(theta.cols()) + ", the task needs " +
                                             std::to_string(rig.model->size.joints) + " x " +
                                             std::to_string(rig.model->size.features));
  if (rig.bus->activate() != hal::BusStatus::kOk) throw RunError(ErrorKind::kBackend, "cannot activate the bus");
  DeactivateOnExit deactivate_at_exit(*rig.bus);
  auto state = std::make_unique<hal::JointState>();
  require_live_bus(*rig.bus, loop.bus_timeout_s, "", *state);

  auto params = std::make_unique<hal::RunExecutor::ParamsChannel>();
  auto rollouts = std::make_unique<hal::RunExecutor::RolloutChannel>();
  auto metrics = std::make_unique<hal::MetricsChannel>();
  auto exec = std::make_unique<hal::RunExecutor>();
  const int d = rig.bus->joints();
  hal::JointVector q0(d);
  for (int j = 0; j < d; ++j) q0(j) = state->position_rad[static_cast<std::size_t>(j)];
  if (const rt::Status st = exec->init(*rig.model, *params, *rollouts, q0); !rt::ok(st))
    throw RunError(ErrorKind::kBackend, std::string("cannot start the executor: ") + rt::to_string(st));
  hal::ControlStep step(*rig.task, *exec, *metrics);
  auto ep = std::make_unique<rt::EpisodeParams<Cap>>();
  ep->resize({static_cast<int>(theta.rows()), static_cast<int>(theta.cols()), 0});
  ep->theta = theta;
  ep->evaluation = true;
  ep->policy_version = policy_version;
  if (const rt::Status st = ep->plan_actions(rig.model->features); !rt::ok(st))
    throw RunError(ErrorKind::kSettings, std::string("the policy's actions cannot be planned: ") + rt::to_string(st));

  std::atomic<bool> stop{false}, abort{false};
  PlayReport rep;
  std::thread rt_thread([&] { run_rt_thread(loop, *rig.bus, step, stop, abort, rep.rt); });
  int queued = 0, received = 0;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_per_episode);
  bool timed_out = false;
  while (received < episodes) {
    if (queued < episodes && queued - received < 1) {  // one at a time: an aborted one is run again
      ep->episode_id = static_cast<std::uint64_t>(queued + 1);
      if (params->try_push(*ep)) ++queued;
    }
    if (rt::RolloutRecord<Cap>* r = rollouts->try_peek()) {
      const bool completed = r->completed && !r->aborted;
      if (completed) rep.returns.push_back(r->total_return());
      rollouts->release();
      if (completed) {
        ++received;
      } else {
        ++rep.episodes_aborted;
        --queued;  // the same episode again
      }
      deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_per_episode);
    } else if (std::chrono::steady_clock::now() > deadline) {
      timed_out = true;
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }
  stop.store(true);
  if (timed_out) abort.store(true);
  rt_thread.join();
  while (hal::EpisodeMetrics* m = metrics->try_peek()) {
    rep.metrics.clear();
    for (int k = 0; k < m->count && k < static_cast<int>(rig.metric_names.size()); ++k)
      rep.metrics.emplace_back(rig.metric_names[static_cast<std::size_t>(k)], m->values[k]);
    metrics->release();
  }
  if (timed_out)
    throw RunError(ErrorKind::kRun, "play stopped: no episode finished within " +
                                        std::to_string(static_cast<int>(timeout_s_per_episode)) + " s (" +
                                        std::to_string(received) + " of " + std::to_string(episodes) + " done, " +
                                        std::to_string(rep.episodes_aborted) + " aborted; the bus: " +
                                        std::to_string(rep.rt.fault_ticks) + " fault ticks)");
  return rep;
}

}  // namespace lsps::run
