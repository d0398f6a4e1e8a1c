#include <cmath>

#include "lsps/apps/commands.hpp"
#include "lsps/apps/learner_factory.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"
#include "lsps/learner/store/run_folder.hpp"
#include "lsps/apps/train.hpp"

namespace lsps::apps {

using namespace learner::store;  // the run-folder files
using learner::EpisodeKind;
using learner::LoggedEpisode;
using learner::TaskShape;

UpdateReport offline_update(const UpdateOptions& o) {
  // The rollouts' run folder is locked for the update, so it can never overwrite the files of a
  // run that is still going (one writer per folder).
  std::unique_ptr<FolderLock> lock;
  const std::filesystem::path run_dir = o.rollouts.parent_path().empty() ? "." : o.rollouts.parent_path();
  if (std::filesystem::exists(run_dir / kSettingsFile)) {
    try {
      lock = std::make_unique<FolderLock>(run_dir);
    } catch (const FolderBusy& e) {
      throw CommandError(kExitRun, std::string(e.what()) + ": lsps update waits until that run has stopped");
    }
  }
  Settings s = o.settings;
  try {
    validate(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  }
  if (!is_reward_weighted(s.run.algorithm))
    throw CommandError(kExitUsage, "lsps update runs one EM update (peppcer, peppcer-diag, power, power-adaptive-joint); "
                                   "the state of " + s.run.algorithm + " is more than a policy file");
  PolicyFile pf;
  TaskShape shape;
  try {
    pf = read_policy_file(o.policy);
    shape = task_shape(s);
    check_policy_fits(pf, o.policy.string(), s.run.task, shape.joints, shape.features);
  } catch (const CommandError&) {
    throw;
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, e.what());
  }
  if (s.run.algorithm.rfind("peppcer", 0) == 0 && pf.policy.projection.cols() == 0)
    throw CommandError(kExitUsage, o.policy.string() + " has no latent projection W: it is not a PePPcEr policy");
  RolloutLogScan scan;
  try {
    scan = scan_rollout_log(o.rollouts);
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, e.what());
  }
  learner::RolloutBatch batch;
  UpdateReport rep;
  double sum = 0.0;
  for (const LoggedEpisode& e : scan.episodes) {
    const bool wanted = e.kind == EpisodeKind::kSample && e.usable() &&
                        (o.all_rollouts || e.policy_version == pf.version);
    if (!wanted) {
      ++rep.rollouts_skipped;
      continue;
    }
    if (e.theta.rows() != shape.joints || e.theta.cols() != shape.features || e.rewards.size() != shape.steps)
      throw CommandError(kExitUsage, o.rollouts.string() + ": episode " + std::to_string(e.episode_id) +
                                         " does not fit the task's sizes (other settings?)");
    batch.push_back(e.rollout());
    sum += e.total_return();
  }
  std::string damage;
  if (!scan.damaged.empty()) {
    damage = "; " + std::to_string(scan.damaged.size()) + " damaged region(s) skipped, at byte";
    for (std::size_t k = 0; k < scan.damaged.size() && k < 8; ++k) damage += " " + std::to_string(scan.damaged[k].offset);
    if (scan.damaged.size() > 8) damage += " ...";
    damage += " (" + scan.damaged.front().problem + ")";
  }
  rep.damaged_regions = static_cast<int>(scan.damaged.size());
  if (batch.empty())
    throw CommandError(kExitUsage, o.rollouts.string() + ": no usable rollout drawn from policy version " +
                                       std::to_string(pf.version) + " among " + std::to_string(scan.episodes.size()) +
                                       " intact records (use --all to learn from every rollout)" + damage);
  s.run.rollouts_per_iteration = static_cast<int>(batch.size());
  std::unique_ptr<learner::Learner> l;
  try {
    l = make_learner(s, shape, &pf.policy);
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, std::string("cannot build the learner from the policy: ") + e.what());
  }
  const learner::Result r = l->update(batch);
  if (!r) throw CommandError(kExitRun, "the update failed, nothing written: " + r.error);
  PolicyFile out = policy_snapshot(*l, s.run.task, s.run.algorithm);
  out.version = pf.version + 1;
  try {
    write_policy_file(o.out, out);
  } catch (const std::exception& e) {
    throw CommandError(kExitRun, e.what());
  }
  rep.rollouts_used = static_cast<int>(batch.size());
  rep.mean_return = sum / static_cast<double>(batch.size());
  rep.new_version = out.version;
  return rep;
}

}  // namespace lsps::apps
