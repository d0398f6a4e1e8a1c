#include "lsps/learner/logged_episode.hpp"

#include "lsps/learner/rt_bridge.hpp"

namespace lsps::learner {

LoggedEpisode from_record(SentEpisode sent, const rt::RolloutRecord<Cap>& rec, EpisodeKind kind) {
  LoggedEpisode e;
  static_cast<Rollout&>(e) = to_rollout(std::move(sent), rec);
  e.kind = kind;
  e.q_cmd_rad = rec.q_cmd_rad.topRows(rec.steps).cast<double>();
  e.q_meas_rad = rec.q_meas_rad.topRows(rec.steps).cast<double>();
  e.start_q_cmd_rad = rec.start_q_cmd_rad.cast<double>();
  e.position_clamps = rec.position_clamps;
  e.velocity_clamps = rec.velocity_clamps;
  e.nonfinite_actions = rec.nonfinite_actions;
  if (!std::isfinite(e.total_return())) e.reward_nonfinite = true;
  e.rejected = !e.usable();
  return e;
}

}  // namespace lsps::learner
