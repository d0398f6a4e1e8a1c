// The firmware's text report, one line per record, the same on the chip and on the host:
//   a <e> <t> <25 values>     planned raw actions a_t = Θ φ_t of step t (as the episode is drawn)
//   rollout <e> <episode_id> <completed> <aborted> <steps>
//   q <e> <t> <25 values>     commanded positions after the executor's limits, rad
//   r <e> <return> <terminal reward>
//   counters <ticks> <started> <completed> <aborted> <learner late> <back-pressure> <rejected>
//            <position clamps> <velocity clamps> <non-finite actions> <fault ticks>
// A Writer has begin(tag), value(scalar), integer(long) and end(); the chip's writers send the text
// over semihosting (writer_semihost.cpp: float bits in hex, no printf; writer_printf.cpp: printf).
#pragma once

#include "lsps/rt/executor.hpp"

namespace lsps::fw {

template <class Cap, class Writer>
struct RolloutPrinter {
  Writer& out;

  // The learner's side planned the episode's actions (the record does not repeat them).
  void plan(int episode, const rt::EpisodeParams<Cap>& p) noexcept {
    rows("a", episode, p.actions, static_cast<int>(p.actions.rows()), p.size.joints);
  }

  void rollout(int episode, const rt::RolloutRecord<Cap>& r) noexcept {
    out.begin("rollout");
    out.integer(episode);
    out.integer(static_cast<long>(r.episode_id));
    out.integer(r.completed ? 1 : 0);
    out.integer(r.aborted ? 1 : 0);
    out.integer(r.steps);
    out.end();
    rows("q", episode, r.q_cmd_rad, r.steps, r.size.joints);
    out.begin("r");
    out.integer(episode);
    out.value(r.total_return());
    out.value(r.terminal_reward);
    out.end();
  }

  void counters(const rt::ExecutorCounters& c) noexcept {
    out.begin("counters");
    for (const std::uint64_t n : {c.ticks, c.episodes_started, c.episodes_completed, c.episodes_aborted,
                                  c.learner_late_ticks, c.rollout_backpressure_ticks, c.params_rejected,
                                  c.position_clamps, c.velocity_clamps, c.nonfinite_actions, c.fault_ticks})
      out.integer(static_cast<long>(n));
    out.end();
  }

 private:
  template <class Table>
  void rows(const char* tag, int episode, const Table& table, int steps, int joints) noexcept {
    for (int t = 0; t < steps; ++t) {
      out.begin(tag);
      out.integer(episode);
      out.integer(t);
      for (int j = 0; j < joints; ++j) out.value(table(t, j));
      out.end();
    }
  }
};

}  // namespace lsps::fw
