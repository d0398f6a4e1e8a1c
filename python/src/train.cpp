// lsps.train: one training run on a simulated backend (or any backend the settings name), through
// the same call as `lsps train` (apps::train → run::train: the RT thread, the learner thread, the
// run folder), so the same settings and seed give the same run folder. The GIL is released for
// the whole run; a progress callback is called with the GIL after every evaluated policy, and an
// exception it raises (or Ctrl-C) stops the run at the next episode boundary.
#include <atomic>
#include <chrono>
#include <future>
#include <optional>

#include "bindings.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::python {
namespace {

py::dict iteration_dict(const learner::IterationPoint& p) {
  py::dict d;
  d["iteration"] = p.iteration;
  d["policy_version"] = p.policy_version;
  d["rollouts"] = p.rollouts;
  d["eval_return"] = p.eval_return;
  py::dict metrics;
  for (const auto& [name, value] : p.eval_metrics) metrics[py::str(name)] = value;
  d["eval_metrics"] = metrics;
  d["batch_mean_return"] = p.batch_mean_return;
  d["batch_max_return"] = p.batch_max_return;
  d["best_return"] = p.best_return;
  d["wall_s"] = p.wall_s;
  d["update_ok"] = p.update_ok;
  d["update_error"] = p.update_error;
  return d;
}

std::string train(apps::Settings settings, const std::string& out, const std::string& resume,
                  int extend_iterations, const py::object& progress, bool quiet) {
  apps::TrainOptions o;
  if (!out.empty()) settings.run.output = out;
  // A bad setting is a SettingsError here, as from Settings.validate(), before any backend starts.
  if (resume.empty()) apps::validate(settings);
  o.settings = std::move(settings);
  o.resume_dir = resume;
  o.extend_iterations = extend_iterations;
  o.quiet = quiet;
  std::atomic<bool> stop{false};
  o.stop_request = &stop;
  // The Python error that stopped the run (raised by the callback, or KeyboardInterrupt).
  std::optional<py::error_already_set> stopped_by;
  o.on_iteration = [&](const learner::IterationPoint& p) {
    if (stop.load()) return;
    if (progress.is_none()) return;
    py::gil_scoped_acquire gil;
    try {
      progress(iteration_dict(p));
    } catch (py::error_already_set& e) {
      if (!stopped_by) stopped_by.emplace(std::move(e));
      stop.store(true);
    }
  };
  run::RunSummary summary;
  try {
    // The run on a thread of its own, so that this (Python's main) thread can look for Ctrl-C:
    // Python runs its signal handlers only on the main thread.
    std::future<run::RunSummary> done = std::async(std::launch::async, [&o] { return apps::train(o); });
    {
      py::gil_scoped_release release;
      while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
          py::error_already_set e;
          if (!stopped_by) stopped_by.emplace(std::move(e));
          stop.store(true);
        }
      }
    }
    summary = done.get();
  } catch (const apps::CommandError&) {
    if (stopped_by) {
      stopped_by->restore();
      throw py::error_already_set();
    }
    throw;
  }
  return run::summary_json(summary);
}

}  // namespace

void bind_train(py::module_& m) {
  m.def("_train", &train, py::arg("settings"), py::arg("out") = "", py::arg("resume") = "",
        py::arg("extend_iterations") = 0, py::arg("progress") = py::none(), py::arg("quiet") = true,
        "The native training call (lsps.train wraps it): returns summary.json's text.");
}

}  // namespace lsps::python
