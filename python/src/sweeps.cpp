// Sweeps and reports from Python: a manifest's runs (lsps::run::Sweep, the same expansion as
// `lsps sweep`), each run's settings (as `lsps sweep --index` trains it), and the merge of run
// folders (lsps::run::merge_runs, as `lsps report`) as NumPy arrays per group.
#include "bindings.hpp"
#include "lsps/apps/sweep_commands.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/run/report.hpp"
#include "lsps/run/sweep.hpp"

namespace lsps::python {
namespace {

run::Sweep load_sweep(const std::string& path) {
  try {
    return run::load_sweep(path);
  } catch (const run::SweepError& e) {
    raise(errors().settings_error, e.what());
  }
}

py::dict report_dict(const run::Report& rep) {
  py::dict groups;
  for (const run::ReportGroup& g : rep.groups) {
    const auto n = static_cast<py::ssize_t>(g.checkpoints.size());
    py::array_t<double> rollouts(n);
    py::array_t<int> runs(n);
    py::dict mean, stddev;
    for (py::ssize_t k = 0; k < n; ++k) {
      rollouts.mutable_at(k) = g.checkpoints[static_cast<std::size_t>(k)].rollouts;
      runs.mutable_at(k) = g.checkpoints[static_cast<std::size_t>(k)].runs;
    }
    for (std::size_t c = 0; c < rep.value_columns.size(); ++c) {
      py::array_t<double> m(n), s(n);
      for (py::ssize_t k = 0; k < n; ++k) {
        m.mutable_at(k) = g.checkpoints[static_cast<std::size_t>(k)].mean[c];
        s.mutable_at(k) = g.checkpoints[static_cast<std::size_t>(k)].stddev[c];
      }
      mean[py::str(rep.value_columns[c])] = m;
      stddev[py::str(rep.value_columns[c])] = s;
    }
    py::dict d;
    d["run_ids"] = g.run_ids;
    d["rollouts"] = rollouts;
    d["runs"] = runs;
    d["mean"] = mean;
    d["std"] = stddev;
    d["first_success_rollouts"] = g.first_success_rollouts;
    d["runs_without_success"] = g.runs_without_success;
    groups[py::str(g.name)] = d;
  }
  py::list not_merged;
  for (const run::RunOutcome& r : rep.not_merged) {
    py::dict d;
    d["id"] = r.id;
    d["folder"] = r.folder.string();
    d["state"] = run::to_string(r.state);
    d["problem"] = r.problem;
    not_merged.append(d);
  }
  py::dict out;
  out["value_columns"] = rep.value_columns;
  out["groups"] = groups;
  out["not_merged"] = not_merged;
  out["runs_total"] = rep.runs_total;
  return out;
}

}  // namespace

void bind_sweeps(py::module_& m) {
  py::class_<run::SweepRun>(m, "SweepRun", "One run of a sweep: index, id (its folder's name), seed, the overrides it "
                                           "gets, its folder and its group (the axis values without the seed).")
      .def_readonly("index", &run::SweepRun::index, "0..N-1, as SLURM_ARRAY_TASK_ID or `lsps sweep --index` address it.")
      .def_readonly("id", &run::SweepRun::id, "The folder name, e.g. 'latent-5_algorithm-power_seed-3'.")
      .def_readonly("seed", &run::SweepRun::seed, "run.seed of the run.")
      .def_readonly("assignment", &run::SweepRun::assignment, "[(axis key, value)] of this run.")
      .def_readonly("overrides", &run::SweepRun::overrides, "The 'key=value' overrides: the manifest's set, then the assignment.")
      .def_property_readonly("folder", [](const run::SweepRun& r) { return r.folder.string(); }, "out/id")
      .def_property_readonly("group", &run::SweepRun::group, "The axis values without the seed, e.g. 'latent=5 algorithm=power'.");

  py::class_<run::Sweep>(m, "Sweep",
                         "A sweep manifest (TOML: out, config, seeds, set, [axes]) expanded into its runs, "
                         "exactly as `lsps sweep` expands it (run/README.md).")
      .def_static("load", &load_sweep, py::arg("path"), "Reads and expands a manifest. Raises lsps.SettingsError.")
      .def_property_readonly("runs", [](const run::Sweep& s) { return s.runs; }, "The runs, in index order.")
      .def_property_readonly("out", [](const run::Sweep& s) { return s.out.string(); }, "The sweep's folder.")
      .def_property_readonly("seeds", [](const run::Sweep& s) { return s.seeds; }, "The seeds.")
      .def_property_readonly("axes", [](const run::Sweep& s) { return s.axes; }, "[(key, [values])], in key order.")
      .def(
          "settings",
          [](const run::Sweep& s, std::size_t index) {
            if (index >= s.runs.size()) throw py::index_error("sweep run index out of range");
            try {
              return apps::sweep_run_settings(s, s.runs[index]);
            } catch (const apps::CommandError& e) {  // a setting of this run is bad
              raise(errors().settings_error, e.what());
            }
          },
          py::arg("index"), "The settings run `index` trains with (validated), for lsps.train or a Learner.")
      .def(
          "command",
          [](const run::Sweep& s, std::size_t index, const std::string& lsps) {
            if (index >= s.runs.size()) throw py::index_error("sweep run index out of range");
            return run::train_command(s, s.runs[index], lsps);
          },
          py::arg("index"), py::arg("lsps") = "lsps", "The run's `lsps train ...` command line (shell-quoted).")
      .def("slurm_script", [](const run::Sweep& s, const std::string& lsps) { return run::slurm_script(s, lsps); },
           py::arg("lsps") = "lsps", "A Slurm batch script running the sweep as a job array.")
      .def("__len__", [](const run::Sweep& s) { return s.runs.size(); });

  m.def(
      "report",
      [](const std::string& manifest, const std::vector<std::string>& folders, const std::string& out) {
        if (manifest.empty() == folders.empty()) throw py::value_error("report: give manifest= or folders=, not both");
        std::vector<run::RunOutcome> runs;
        if (!manifest.empty()) {
          runs = run::read_sweep_outcomes(load_sweep(manifest));
        } else {
          for (const std::string& f : folders) runs.push_back(run::read_run_outcome(f, std::filesystem::path(f).filename().string()));
          run::group_by_settings(runs);
        }
        const run::Report rep = run::merge_runs(runs);
        if (!out.empty()) {
          std::string plot_error;
          run::write_report(out, rep, manifest.empty() ? std::to_string(runs.size()) + " runs" : "sweep " + manifest, plot_error);
        }
        return report_dict(rep);
      },
      py::arg("manifest") = "", py::arg("folders") = std::vector<std::string>{}, py::arg("out") = "",
      "Merges run folders as `lsps report` does: {'value_columns', 'groups': {name: {'rollouts', 'runs', 'mean': "
      "{column: array}, 'std': {column: array}, 'run_ids', 'first_success_rollouts', 'runs_without_success'}}, "
      "'not_merged': [{'id', 'folder', 'state', 'problem'}], 'runs_total'}. With out=, also writes report.csv / .md / .png.");
}

}  // namespace lsps::python
