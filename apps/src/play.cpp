#include "lsps/apps/commands.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/run/error.hpp"

namespace lsps::apps {

PlayReport play(const PlayOptions& o) {
  Settings s = o.settings;
  try {
    validate(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  }
  if (o.episodes < 1) throw CommandError(kExitUsage, "--episodes must be >= 1");
  learner::store::PolicyFile pf;
  try {
    pf = learner::store::read_policy_file(o.policy);
    learner::store::check_policy_fits(pf, o.policy.string(), s.run.task, task_joints(s), s.policy.features);
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, e.what());
  }
  Rig rig;
  try {
    rig = o.rig_factory ? o.rig_factory(s) : make_rig(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  } catch (const std::exception& e) {
    throw CommandError(kExitBackend, std::string("cannot start the ") + s.run.backend + " backend: " + e.what());
  }
  PlayReport rep;
  try {
    rep = run::play(rig, pf.policy.mean, pf.version, o.episodes, loop_options(s), o.timeout_s_per_episode);
  } catch (const run::RunError& e) {
    throw CommandError(exit_code_of(e), e.what());
  }
  if (!o.filmstrip.empty()) {
    if (!rig.filmstrip)
      throw CommandError(kExitUsage, "task " + s.run.task + " on backend " + s.run.backend + " has no filmstrip renderer");
    try {
      rig.filmstrip(pf.policy.mean, o.filmstrip);
    } catch (const std::exception& e) {
      throw CommandError(kExitRun, std::string("filmstrip: ") + e.what());
    }
  }
  return rep;
}

}  // namespace lsps::apps
