// lsps.Learner and what it exchanges: the learner a run's settings name (apps::make_learner, the
// one the lsps command builds), its proposals (Θ, Z, E) and the rollouts it learns from, as NumPy
// arrays; lsps.Rng, the sampling stream (the same numbers on every target).
#include <cmath>
#include <map>
#include <memory>

#include "bindings.hpp"
#include "lsps/apps/learner_factory.hpp"
#include "lsps/apps/rig.hpp"
#include "lsps/learner/learner.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/rt/features.hpp"

namespace lsps::python {
namespace {

using learner::Rollout;

// One proposal, copied out of the fixed-capacity handoff type into dynamic arrays.
struct Proposal {
  Eigen::MatrixXd theta, latent_z, noise_e;
  std::uint64_t episode_id = 0, policy_version = 0;
  bool evaluation = false;
};

// The learner with what it was built from, so that setting its policy can rebuild it.
class PyLearner {
 public:
  PyLearner(apps::Settings settings, std::optional<learner::TaskShape> shape)
      : settings_(std::move(settings)) {
    apps::validate(settings_);
    shape_ = shape ? std::move(*shape) : apps::task_shape(settings_);
    build(nullptr);
  }

  Proposal propose(rt::Rng& rng) {
    auto params = std::make_unique<learner::EpisodeParams>();
    const learner::Result r = learner_->propose(rng, *params);
    if (!r) raise(errors().learner_error, "propose: " + r.error);
    Proposal p;
    p.theta = params->theta;
    p.latent_z = params->latent_z;
    p.noise_e = params->noise_e;
    p.episode_id = params->episode_id;
    p.policy_version = params->policy_version;
    p.evaluation = params->evaluation;
    return p;
  }

  int update(const std::vector<Rollout>& batch) {
    check_batch(batch);
    learner::Result r;
    {
      py::gil_scoped_release release;
      r = learner_->update(batch);
    }
    if (!r) raise(errors().learner_error, "update: " + r.error);
    return r.rejected_rollouts;
  }

  learner::LatentPolicy policy() const {
    return learner::store::policy_snapshot(*learner_, settings_.run.task, settings_.run.algorithm).policy;
  }
  void set_policy(const learner::LatentPolicy& p) {
    const learner::Result v = learner::validate(p);
    if (!v) raise(errors().learner_error, "policy: " + v.error);
    if (p.joints() != shape_.joints || p.features() != shape_.features)
      raise(errors().learner_error, "policy: M is " + std::to_string(p.joints()) + " x " +
                                        std::to_string(p.features()) + ", the task needs " +
                                        std::to_string(shape_.joints) + " x " + std::to_string(shape_.features));
    build(&p);
  }

  learner::Learner& get() { return *learner_; }
  const learner::TaskShape& shape() const { return shape_; }
  const apps::Settings& settings() const { return settings_; }

 private:
  void build(const learner::LatentPolicy* start) {
    try {
      learner_ = apps::make_learner(settings_, shape_, start);
    } catch (const std::invalid_argument& e) {
      raise(errors().learner_error, e.what());
    }
  }

  // The learner checks what it uses; this names the rollout and the array for a Python caller.
  void check_batch(const std::vector<Rollout>& batch) const {
    const Eigen::Index d = shape_.joints, p = shape_.features, t = shape_.steps;
    for (std::size_t k = 0; k < batch.size(); ++k) {
      const Rollout& r = batch[k];
      const std::string at = "update: rollouts[" + std::to_string(k) + "].";
      if (r.theta.rows() != d || r.theta.cols() != p)
        throw py::value_error(at + "theta is " + std::to_string(r.theta.rows()) + " x " + std::to_string(r.theta.cols()) +
                  ", the task's D x P is " + std::to_string(d) + " x " + std::to_string(p));
      if (r.rewards.size() != t)
        throw py::value_error(at + "rewards has " + std::to_string(r.rewards.size()) + " steps, the task has T = " + std::to_string(t));
      if (r.actions.size() != 0 && (r.actions.rows() != d || r.actions.cols() != t))
        throw py::value_error(at + "actions must be D x T or empty");
      if (r.aborted) continue;  // dropped and counted by the learner
      if (!r.theta.allFinite()) throw py::value_error(at + "theta is not finite");
      if (!r.rewards.allFinite() || !std::isfinite(r.terminal_reward))
        throw py::value_error(at + "a reward is not finite (NaN or inf): mark the rollout aborted=True to have it dropped and counted");
    }
  }

  apps::Settings settings_;
  learner::TaskShape shape_;
  std::unique_ptr<learner::Learner> learner_;
};

Rollout make_rollout(Eigen::MatrixXd theta, Eigen::VectorXd rewards, std::optional<Eigen::MatrixXd> latent_z,
                     std::optional<Eigen::MatrixXd> noise_e, std::optional<Eigen::MatrixXd> actions,
                     double terminal_reward, std::uint64_t episode_id, std::uint64_t policy_version,
                     bool completed, bool aborted) {
  Rollout r;
  r.theta = std::move(theta);
  r.rewards = std::move(rewards);
  if (latent_z) r.latent_z = std::move(*latent_z);
  if (noise_e) r.noise_e = std::move(*noise_e);
  if (actions) r.actions = std::move(*actions);
  r.terminal_reward = terminal_reward;
  r.episode_id = episode_id;
  r.policy_version = policy_version;
  r.completed = completed;
  r.aborted = aborted;
  r.reward_nonfinite = !r.rewards.allFinite() || !std::isfinite(terminal_reward);
  return r;
}

}  // namespace

void bind_learners(py::module_& m) {
  py::class_<rt::Rng>(m, "Rng",
                      "The sampling stream (xoshiro256**, normals by Box-Muller): the same seed gives the "
                      "same numbers as the lsps command's learner thread and every target.")
      .def(py::init<std::uint64_t>(), py::arg("seed"))
      .def("reseed", &rt::Rng::reseed, "Restart the stream from a seed.", py::arg("seed"))
      .def("normal", &rt::Rng::normal, "One standard normal draw.")
      .def("uniform01", &rt::Rng::uniform01, "One uniform draw in (0, 1).");

  py::class_<learner::TaskShape>(m, "TaskShape",
                                 "What a task tells the learner: sizes, the features Phi (P x T) and the "
                                 "initial mean M (D x P).")
      .def(py::init<>())
      .def_readwrite("task", &learner::TaskShape::task, "Its name (written into policy files).")
      .def_readwrite("joints", &learner::TaskShape::joints, "D")
      .def_readwrite("features", &learner::TaskShape::features, "P")
      .def_readwrite("steps", &learner::TaskShape::steps, "T")
      .def_readwrite("features_pt", &learner::TaskShape::features_pt, "Phi, P x T (column t is phi_t)")
      .def_readwrite("initial_mean", &learner::TaskShape::initial_mean, "M at the start, D x P");
  m.def("task_shape", &apps::task_shape, py::arg("settings"),
        "The learner's view of the task the settings name (sizes, Phi, initial M), without starting "
        "any backend.");
  m.def(
      "features",
      [](int steps, int features, double width) {
        rt::FeatureTable<rt::DefaultCapacity> table;
        rt::FeatureSettings fs;
        fs.steps = steps;
        fs.features = features;
        fs.width = width;
        const rt::Status st = table.init(fs);
        if (!rt::ok(st)) throw py::value_error(                 std::string("features: ") + rt::to_string(st) + " (steps >= 2, 1 <= features <= " +
                                   std::to_string(rt::DefaultCapacity::kMaxFeatures) + ", steps <= " +
                                   std::to_string(rt::DefaultCapacity::kMaxSteps) + ", width finite)");
        return Eigen::MatrixXd(table.table());
      },
      py::arg("steps"), py::arg("features"), py::arg("width") = 0.0,
      "The feature table the executor uses: T x P normalised Gaussians (row t is phi_t; rows sum to 1); "
      "width in phase units, <= 0 for the centre spacing.");

  py::class_<learner::LatentPolicy>(m, "Policy",
                                    "The action distribution a = M phi + W z phi + E phi: mean M (D x P), "
                                    "latent projection W (D x N; N = 0 without latent exploration), "
                                    "variance sigma^2 (D).")
      .def(py::init([](Eigen::MatrixXd mean, std::optional<Eigen::MatrixXd> projection,
                       std::optional<Eigen::VectorXd> variance) {
             learner::LatentPolicy p;
             p.mean = std::move(mean);
             p.projection = projection ? std::move(*projection) : Eigen::MatrixXd(p.mean.rows(), 0);
             p.variance = variance ? std::move(*variance) : Eigen::VectorXd::Zero(p.mean.rows());
             return p;
           }),
           py::arg("mean"), py::arg("projection") = py::none(), py::arg("variance") = py::none())
      .def_readwrite("mean", &learner::LatentPolicy::mean, "M, D x P")
      .def_readwrite("projection", &learner::LatentPolicy::projection, "W, D x N")
      .def_readwrite("variance", &learner::LatentPolicy::variance, "sigma_j^2, D")
      .def("__repr__", [](const learner::LatentPolicy& p) {
        return "<lsps.Policy D=" + std::to_string(p.joints()) + " P=" + std::to_string(p.features()) +
               " N=" + std::to_string(p.latent()) + ">";
      });

  py::class_<Proposal>(m, "Proposal",
                       "The next episode a learner proposes: Theta = M + W Z^T + E (D x P), with the noise it "
                       "was drawn with (Z, P x N; E, D x P), which the rollout must carry back.")
      .def_readonly("theta", &Proposal::theta, "Theta, D x P: run a_t = Theta phi_t.")
      .def_readonly("latent_z", &Proposal::latent_z, "Z, P x N (zero for an evaluation; empty for PoWER / CMA-ES).")
      .def_readonly("noise_e", &Proposal::noise_e, "E, D x P.")
      .def_readonly("episode_id", &Proposal::episode_id, "Unique per learner.")
      .def_readonly("policy_version", &Proposal::policy_version, "The policy version it was drawn from.")
      .def_readonly("evaluation", &Proposal::evaluation, "True for the noise-free mean policy.")
      .def(
          "rollout",
          [](const Proposal& p, Eigen::VectorXd rewards, double terminal_reward, std::optional<Eigen::MatrixXd> actions) {
            return make_rollout(p.theta, std::move(rewards), p.latent_z, p.noise_e, std::move(actions),
                                terminal_reward, p.episode_id, p.policy_version, true, false);
          },
          py::arg("rewards"), py::arg("terminal_reward") = 0.0, py::arg("actions") = py::none(),
          "The finished episode of this proposal as a Rollout (Theta, Z, E and ids carried over).");

  py::class_<Rollout>(m, "Rollout",
                      "One finished episode as a learner takes it. theta (D x P) is what ran, a_t = Theta phi_t; "
                      "latent_z (P x N) and noise_e (D x P) what it was drawn with (empty for PoWER / CMA-ES); "
                      "actions (D x T, optional: empty means Theta phi_t); rewards r_1..r_T; terminal_reward "
                      "r_{T+1}. Arrays are copied in; reading one gives a view into this object.")
      .def(py::init(&make_rollout), py::arg("theta"), py::arg("rewards"), py::arg("latent_z") = py::none(),
           py::arg("noise_e") = py::none(), py::arg("actions") = py::none(), py::arg("terminal_reward") = 0.0,
           py::arg("episode_id") = 0, py::arg("policy_version") = 0, py::arg("completed") = true,
           py::arg("aborted") = false)
      .def_readwrite("theta", &Rollout::theta, "Theta (D x P) the episode executed.")
      .def_readwrite("latent_z", &Rollout::latent_z, "Z (P x N) it was drawn with; may be empty.")
      .def_readwrite("noise_e", &Rollout::noise_e, "E (D x P) it was drawn with; may be empty.")
      .def_readwrite("actions", &Rollout::actions, "Actions as executed, D x T (empty: Theta phi_t).")
      .def_readwrite("rewards", &Rollout::rewards, "r_t, t = 1..T.")
      .def_readwrite("terminal_reward", &Rollout::terminal_reward, "r_{T+1}.")
      .def_readwrite("episode_id", &Rollout::episode_id, "The proposal's episode id.")
      .def_readwrite("policy_version", &Rollout::policy_version, "The policy version it was drawn from.")
      .def_readwrite("completed", &Rollout::completed, "All T steps ran.")
      .def_readwrite("aborted", &Rollout::aborted, "Cut short by a fault: dropped (and counted) by update().")
      .def_readwrite("reward_nonfinite", &Rollout::reward_nonfinite, "A reward was NaN or inf.")
      .def_readwrite("task_success", &Rollout::task_success,
                     "The task called it a success (its 'success' metric); read by learner.elitist_prefers_success.")
      .def("total_return", &Rollout::total_return, "R = sum_t r_t + r_{T+1} (paper eq. 2).");

  py::class_<PyLearner>(m, "Learner",
                        "The learner the settings name (run.algorithm: peppcer, peppcer-diag, power, "
                        "power-adaptive, power-adaptive-joint, cmaes), built exactly as `lsps train` builds "
                        "it; the task's shape from task_shape(settings) unless given.")
      .def(py::init<apps::Settings, std::optional<learner::TaskShape>>(), py::arg("settings"),
           py::arg("shape") = py::none())
      .def(
          "propose",
          [](PyLearner& l, py::object rng) {
            if (py::isinstance<py::int_>(rng)) {
              rt::Rng own(rng.cast<std::uint64_t>());
              return l.propose(own);
            }
            return l.propose(rng.cast<rt::Rng&>());
          },
          py::arg("rng"),
          "The next episode to run, drawn from rng (an lsps.Rng, which advances; or an int seed for a fresh "
          "stream).")
      .def("update", &PyLearner::update, py::arg("rollouts"),
           "One policy update from a list of Rollouts (releases the GIL). Returns how many aborted rollouts "
           "were dropped. Raises ValueError on wrong shapes or non-finite values and lsps.LearnerError when "
           "the learner refuses the batch; the policy is then unchanged.")
      .def("mean_theta", [](PyLearner& l) { return l.get().mean_theta(); },
           "Theta of the noise-free policy (D x P): what an evaluation runs.")
      .def_property("policy", &PyLearner::policy, &PyLearner::set_policy,
                    "The policy (M, W, sigma^2; CMA-ES: its mean as M, no W, sigma^2 = 0), a copy. Setting "
                    "it starts the learner afresh from that policy (the memory of earlier rollouts, the "
                    "guard's record and the version are reset).")
      .def(
          "observe_evaluation",
          [](PyLearner& l, double eval_return, bool now, bool task_success,
             const std::map<std::string, double>& metrics) {
            learner::EvaluationOutcome e{eval_return, task_success, {metrics.begin(), metrics.end()}};
            return l.get().observe_evaluation(e, now);
          },
          py::arg("eval_return"), py::arg("now") = false, py::arg("task_success") = false,
          py::arg("metrics") = std::map<std::string, double>{},
          "Report a noise-free evaluation's return (and whether the task called it a success, read by "
          "learner.guard_prefers_success, and the task's metrics by name, read by learner.fall_metric); "
          "True when the guard rejects the policy (the next update starts from the best one seen; now=True "
          "goes back at once).")
      .def("restore_now", [](PyLearner& l) { return l.get().restore_now(); },
           "Carry out a restore the guard has pending (observe_evaluation(now=False) answered True) at once, "
           "as now=True would have: the version advances. False when none is pending.")
      .def_property_readonly("name", [](PyLearner& l) { return l.get().name(); }, "The algorithm, e.g. 'PePPcEr (isotropic)'.")
      .def_property_readonly("version", [](PyLearner& l) { return l.get().version(); },
                             "Policy changes so far (updates and guard restores).")
      .def_property_readonly("rollouts_per_update", [](PyLearner& l) { return l.get().rollouts_per_update(); },
                             "Rollouts it expects per update (H; CMA-ES: lambda).")
      .def_property_readonly("shape", &PyLearner::shape, "The task's shape it was built for (TaskShape).")
      .def_property_readonly("settings", &PyLearner::settings, "The settings it was built from.");
}

}  // namespace lsps::python
