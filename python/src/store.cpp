// The run folder's files from Python: the rollout log (every intact record, the damaged stretches
// reported) and the policy files (read and written with their checksums).
//
// Who owns what: read_rollout_log decodes the log once into C++ records held by the RolloutLog
// object; an episode's arrays (log[i].theta, ...) are read-only NumPy views into those records,
// with no copy, and keep the RolloutLog alive. stack() and column() build new NumPy arrays (one
// copy, owned by NumPy) with an episode axis first, for vectorised analysis.
#include <memory>

#include "bindings.hpp"
#include "lsps/learner/logged_episode.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"
#include "lsps/learner/store/run_folder.hpp"

namespace lsps::python {
namespace {

using learner::EpisodeKind;
using learner::LoggedEpisode;
using learner::store::RolloutLogScan;

struct RolloutLog {
  std::string path;
  RolloutLogScan scan;
};

// kind filter: "" (every record), "sample" or "evaluation".
bool wanted(const LoggedEpisode& e, const std::string& kind) {
  if (kind.empty()) return true;
  if (kind == "sample") return e.kind == EpisodeKind::kSample;
  if (kind == "evaluation") return e.kind == EpisodeKind::kEvaluation;
  throw py::value_error("kind must be None, 'sample' or 'evaluation', not '" + kind + "'");
}

const Eigen::MatrixXd* matrix_field(const LoggedEpisode& e, const std::string& f) {
  if (f == "theta") return &e.theta;
  if (f == "latent_z") return &e.latent_z;
  if (f == "noise_e") return &e.noise_e;
  if (f == "actions") return &e.actions;
  if (f == "q_cmd_rad") return &e.q_cmd_rad;
  if (f == "q_meas_rad") return &e.q_meas_rad;
  return nullptr;
}
const Eigen::VectorXd* vector_field(const LoggedEpisode& e, const std::string& f) {
  if (f == "rewards") return &e.rewards;
  if (f == "start_q_cmd_rad") return &e.start_q_cmd_rad;
  return nullptr;
}

// The field of every wanted episode, stacked along a first axis (C order: [e, i, j] = field(i, j)).
py::array_t<double> stack(const RolloutLog& log, const std::string& field, const std::string& kind) {
  std::vector<const LoggedEpisode*> eps;
  for (const LoggedEpisode& e : log.scan.episodes)
    if (wanted(e, kind)) eps.push_back(&e);
  const bool is_vector = vector_field(LoggedEpisode{}, field) != nullptr;
  if (!is_vector && !matrix_field(LoggedEpisode{}, field))
    throw py::value_error("stack: unknown field '" + field +
                          "' (theta, latent_z, noise_e, actions, q_cmd_rad, q_meas_rad, rewards, start_q_cmd_rad)");
  Eigen::Index rows = 0, cols = 1;
  if (!eps.empty()) {
    if (is_vector) rows = vector_field(*eps[0], field)->size();
    else {
      rows = matrix_field(*eps[0], field)->rows();
      cols = matrix_field(*eps[0], field)->cols();
    }
  }
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(eps.size()), static_cast<py::ssize_t>(rows)};
  if (!is_vector) shape.push_back(static_cast<py::ssize_t>(cols));
  py::array_t<double> out(shape);
  double* dst = out.mutable_data();
  for (std::size_t k = 0; k < eps.size(); ++k) {
    const LoggedEpisode& e = *eps[k];
    if (is_vector) {
      const Eigen::VectorXd& v = *vector_field(e, field);
      if (v.size() != rows)
        throw py::value_error("stack: " + field + " of episode " + std::to_string(e.episode_id) + " has another size");
      for (Eigen::Index i = 0; i < rows; ++i) *dst++ = v[i];
    } else {
      const Eigen::MatrixXd& a = *matrix_field(e, field);
      if (a.rows() != rows || a.cols() != cols)
        throw py::value_error("stack: " + field + " of episode " + std::to_string(e.episode_id) +
                              " has another shape (evaluations have no latent_z: use kind='sample')");
      for (Eigen::Index i = 0; i < rows; ++i)
        for (Eigen::Index j = 0; j < cols; ++j) *dst++ = a(i, j);
    }
  }
  return out;
}

py::array column(const RolloutLog& log, const std::string& name, const std::string& kind) {
  std::vector<const LoggedEpisode*> eps;
  for (const LoggedEpisode& e : log.scan.episodes)
    if (wanted(e, kind)) eps.push_back(&e);
  const auto n = static_cast<py::ssize_t>(eps.size());
  auto fill_u64 = [&](auto get) {
    py::array_t<std::uint64_t> a(n);
    for (py::ssize_t k = 0; k < n; ++k) a.mutable_at(k) = get(*eps[static_cast<std::size_t>(k)]);
    return py::array(a);
  };
  auto fill_f64 = [&](auto get) {
    py::array_t<double> a(n);
    for (py::ssize_t k = 0; k < n; ++k) a.mutable_at(k) = get(*eps[static_cast<std::size_t>(k)]);
    return py::array(a);
  };
  auto fill_bool = [&](auto get) {
    py::array_t<bool> a(n);
    for (py::ssize_t k = 0; k < n; ++k) a.mutable_at(k) = get(*eps[static_cast<std::size_t>(k)]);
    return py::array(a);
  };
  using E = const LoggedEpisode&;
  if (name == "episode_id") return fill_u64([](E e) { return e.episode_id; });
  if (name == "policy_version") return fill_u64([](E e) { return e.policy_version; });
  if (name == "iteration") return fill_u64([](E e) { return e.iteration; });
  if (name == "kind") return fill_u64([](E e) { return static_cast<std::uint64_t>(e.kind); });
  if (name == "position_clamps") return fill_u64([](E e) { return std::uint64_t{e.position_clamps}; });
  if (name == "velocity_clamps") return fill_u64([](E e) { return std::uint64_t{e.velocity_clamps}; });
  if (name == "nonfinite_actions") return fill_u64([](E e) { return std::uint64_t{e.nonfinite_actions}; });
  if (name == "wall_s") return fill_f64([](E e) { return e.wall_s; });
  if (name == "terminal_reward") return fill_f64([](E e) { return e.terminal_reward; });
  if (name == "return") return fill_f64([](E e) { return e.total_return(); });
  if (name == "completed") return fill_bool([](E e) { return e.completed; });
  if (name == "aborted") return fill_bool([](E e) { return e.aborted; });
  if (name == "rejected") return fill_bool([](E e) { return e.rejected; });
  if (name == "reward_nonfinite") return fill_bool([](E e) { return e.reward_nonfinite; });
  if (name == "usable") return fill_bool([](E e) { return e.usable(); });
  if (name.rfind("metric:", 0) == 0) {
    const std::string metric = name.substr(7);
    return fill_f64([&metric](E e) { return e.metric(metric, std::numeric_limits<double>::quiet_NaN()); });
  }
  throw py::value_error("column: unknown column '" + name +
                        "' (episode_id, policy_version, iteration, kind, position_clamps, velocity_clamps, "
                        "nonfinite_actions, wall_s, terminal_reward, return, completed, aborted, rejected, "
                        "reward_nonfinite, usable, metric:<name>)");
}

template <class F>
auto as_format_error(const std::string& what, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const learner::store::PolicyFileError&) {
    throw;
  } catch (const std::exception& e) {
    raise(errors().format_error, what + ": " + e.what());
  }
}

}  // namespace

void bind_store(py::module_& m) {
  using learner::Rollout;
  // The run folder's file names (learner/store/README.md).
  m.attr("SETTINGS_FILE") = learner::store::kSettingsFile;
  m.attr("ROLLOUT_LOG") = learner::store::kRolloutLogFile;
  m.attr("POLICY_LATEST") = learner::store::kLatestPolicyFile;
  m.attr("CURVE_CSV") = learner::store::kCurveCsvFile;
  m.attr("SUMMARY_JSON") = "summary.json";
  m.def(
      "policy_path",
      [](const std::string& dir, std::uint64_t version) { return learner::store::policy_path(dir, version).string(); },
      py::arg("run_folder"), py::arg("version"), "The file of policy `version` in a run folder (policies/...).");
  py::class_<learner::store::DamagedRegion>(m, "DamagedRegion",
                                            "A stretch of a rollout log the reader skipped (a damaged record up "
                                            "to the next intact one, or a torn tail).")
      .def_readonly("offset", &learner::store::DamagedRegion::offset, "Byte offset in the file.")
      .def_readonly("bytes", &learner::store::DamagedRegion::bytes, "Length of the skipped stretch.")
      .def_readonly("problem", &learner::store::DamagedRegion::problem, "What was wrong (magic, length, checksum, payload, torn tail).")
      .def("__repr__", [](const learner::store::DamagedRegion& d) {
        return "<lsps.DamagedRegion at byte " + std::to_string(d.offset) + ", " + std::to_string(d.bytes) +
               " bytes: " + d.problem + ">";
      });

  py::class_<LoggedEpisode, Rollout>(m, "LoggedEpisode",
                                     "One record of a rollout log: a Rollout (theta D x P, latent_z P x N, "
                                     "noise_e D x P, actions D x T, rewards T) plus the run folder's fields "
                                     "(q_cmd_rad, q_meas_rad: T x D; start_q_cmd_rad: D; metrics). Arrays are "
                                     "read-only views into the RolloutLog that holds the record.")
      .def_property_readonly("kind", [](const LoggedEpisode& e) {
        return e.kind == EpisodeKind::kEvaluation ? "evaluation" : "sample";
      }, "'sample' (exploration) or 'evaluation' (the noise-free mean policy)")
      .def_readonly("rejected", &LoggedEpisode::rejected, "Not given to the learner (aborted or non-finite).")
      .def_readonly("iteration", &LoggedEpisode::iteration, "The update this episode belongs to (0-based).")
      .def_readonly("wall_s", &LoggedEpisode::wall_s, "Run time when it was logged.")
      .def_readonly("q_cmd_rad", &LoggedEpisode::q_cmd_rad, "Commanded joints, T x D.")
      .def_readonly("q_meas_rad", &LoggedEpisode::q_meas_rad, "Measured joints, T x D.")
      .def_readonly("start_q_cmd_rad", &LoggedEpisode::start_q_cmd_rad, "The posture it started from, D.")
      .def_readonly("position_clamps", &LoggedEpisode::position_clamps, "Ticks the executor clamped a joint to its limits.")
      .def_readonly("velocity_clamps", &LoggedEpisode::velocity_clamps, "Ticks the executor limited a joint speed.")
      .def_readonly("nonfinite_actions", &LoggedEpisode::nonfinite_actions, "Non-finite actions the executor refused.")
      .def_property_readonly("metrics", [](const LoggedEpisode& e) {
        py::dict d;
        for (const auto& [name, value] : e.metrics) d[py::str(name)] = value;
        return d;
      }, "The task's episode metrics, {name: value}.")
      // A property like kind and iteration: as a method, `if e.usable:` was always true.
      .def_property_readonly("usable", &LoggedEpisode::usable, "Completed, not aborted, with a finite return.");

  py::class_<RolloutLog>(m, "RolloutLog",
                         "The intact records of a rollout log (rollouts.lsrl), in file order; damaged stretches "
                         "are skipped and listed in .damaged, each costing its own record only.")
      .def_readonly("path", &RolloutLog::path, "The file read.")
      .def("__len__", [](const RolloutLog& l) { return l.scan.episodes.size(); })
      .def(
          "__getitem__",
          [](const RolloutLog& l, py::ssize_t i) -> const LoggedEpisode& {
            const auto n = static_cast<py::ssize_t>(l.scan.episodes.size());
            if (i < 0) i += n;
            if (i < 0 || i >= n) throw py::index_error("rollout log index out of range");
            return l.scan.episodes[static_cast<std::size_t>(i)];
          },
          py::return_value_policy::reference_internal, "The i-th intact record (a view; no copy).")
      .def_property_readonly("damaged", [](const RolloutLog& l) { return l.scan.damaged; },
                             "The skipped stretches (DamagedRegion: offset, bytes, problem).")
      .def_property_readonly("offsets", [](const RolloutLog& l) { return l.scan.offsets; },
                             "The file offset of each intact record.")
      .def_property_readonly("tail_problem", [](const RolloutLog& l) { return l.scan.tail_problem; },
                             "The first problem found ('' when the file is intact).")
      .def_property_readonly("valid_bytes", [](const RolloutLog& l) { return l.scan.valid_bytes; },
                             "Header + the intact prefix (where a resumed run continues).")
      .def_property_readonly("metric_names", [](const RolloutLog& l) {
        std::vector<std::string> names;
        for (const LoggedEpisode& e : l.scan.episodes)
          for (const auto& kv : e.metrics)
            if (std::find(names.begin(), names.end(), kv.first) == names.end()) names.push_back(kv.first);
        return names;
      }, "The metric names the records carry, in order of first appearance.")
      .def("stack", &stack, py::arg("field"), py::arg("kind") = "",
           "One array field of every record (kind: None/'' for all, 'sample' or 'evaluation'), stacked: "
           "shape (E, rows, cols) or (E, n) for rewards / start_q_cmd_rad; a new array (one copy).")
      .def("column", &column, py::arg("name"), py::arg("kind") = "",
           "One scalar per record as a 1-D array: episode_id, policy_version, iteration, kind (0 sample, 1 "
           "evaluation), position_clamps, velocity_clamps, nonfinite_actions, wall_s, terminal_reward, return, "
           "completed, aborted, rejected, reward_nonfinite, usable, or 'metric:<name>' (NaN where absent).");

  m.def(
      "read_rollout_log",
      [](const std::string& path) {
        auto log = std::make_unique<RolloutLog>();
        log->path = path;
        std::string failure;
        {
          // No Python call while the GIL is released: the error is raised after.
          py::gil_scoped_release release;
          try {
            log->scan = learner::store::scan_rollout_log(path);
          } catch (const std::exception& e) {
            failure = e.what();
          }
        }
        if (!failure.empty()) raise(errors().format_error, path + ": " + failure);
        return log;
      },
      py::arg("path"),
      "Reads every intact record of a rollout log (releases the GIL). A damaged record costs that record "
      "only: see .damaged. Raises lsps.FormatError when the file is missing or not a rollout log.");

  using learner::store::PolicyFile;
  py::class_<PolicyFile>(m, "PolicyFile",
                         "A policy file (policy.lsps, policies/policy-NNNNNN.lsps): task, algorithm, version and the "
                         "Policy; checksummed, exact (%.17g) text.")
      .def(py::init([](std::string task, std::string algorithm, std::uint64_t version, learner::LatentPolicy policy) {
             PolicyFile p;
             p.task = std::move(task);
             p.algorithm = std::move(algorithm);
             p.version = version;
             p.policy = std::move(policy);
             return p;
           }),
           py::arg("task"), py::arg("algorithm"), py::arg("version"), py::arg("policy"))
      .def_readwrite("task", &PolicyFile::task, "The task it is for (arm-ik, nao-stand, ...).")
      .def_readwrite("algorithm", &PolicyFile::algorithm, "The learner that wrote it.")
      .def_readwrite("version", &PolicyFile::version, "The policy version (updates so far).")
      .def_readwrite("policy", &PolicyFile::policy, "M, W, sigma^2 (a Policy).")
      .def("encode", &learner::store::encode_policy, "The file's text (with its CRC-32).")
      .def_static("decode", &learner::store::decode_policy, py::arg("text"), py::arg("origin") = "<string>",
                  "Parses a policy file's text; raises lsps.FormatError (format, checksum, sizes, values).")
      .def(
          "check_fits",
          [](const PolicyFile& p, const std::string& task, int joints, int features) {
            learner::store::check_policy_fits(p, "policy", task, joints, features);
          },
          py::arg("task"), py::arg("joints"), py::arg("features"),
          "Raises lsps.FormatError when the policy is for another task or robot size.");
  m.def(
      "read_policy",
      [](const std::string& path) {
        return as_format_error(path, [&] { return learner::store::read_policy_file(path); });
      },
      py::arg("path"), "Reads a policy file, checking its checksum. Raises lsps.FormatError.");
  m.def(
      "write_policy",
      [](const std::string& path, const PolicyFile& p) {
        const learner::Result v = learner::validate(p.policy);
        if (!v) raise(errors().format_error, "write_policy: " + v.error);
        as_format_error(path, [&] {
          learner::store::write_policy_file(path, p);
          return 0;
        });
      },
      py::arg("path"), py::arg("policy_file"), "Writes a policy file atomically (temporary file + rename).");
}

}  // namespace lsps::python
