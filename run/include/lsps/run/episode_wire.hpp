// An episode as bytes, for a rollout worker in another process or on another host (lsps::run::mpi;
// any transport a lab has): what goes out is what was asked (ids, Θ, Z, E — the worker plans the
// actions against its own copy of the features), what comes back is what happened (the rollout
// record's used part and the task's metrics). Only the used sizes travel, never the capacity.
//
// The format is for peers running the same lsps build (a homogeneous job): native byte order and
// doubles, behind a magic, a version and the scalar size, which decode() checks. Decoding checks
// every size against the capacity and the byte count, so a short or foreign message is an error with
// a reason, never an out-of-bounds read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lsps/hal/control_task.hpp"
#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/rollout_record.hpp"

namespace lsps::run {

using WireCap = hal::RunCapacity;
using Bytes = std::vector<unsigned char>;

// EpisodeParams → bytes (the plan is not sent: the receiver calls plan_actions).
void encode_episode(const rt::EpisodeParams<WireCap>& p, Bytes& out);
// Bytes → EpisodeParams (its plan emptied). Returns false with `why` on a malformed message.
bool decode_episode(const unsigned char* data, std::size_t size, rt::EpisodeParams<WireCap>& out, std::string& why);

// What happened: the record and the task's metrics of the episode (metrics == nullptr: none).
void encode_result(const rt::RolloutRecord<WireCap>& record, const hal::EpisodeMetrics* metrics, Bytes& out);
bool decode_result(const unsigned char* data, std::size_t size, rt::RolloutRecord<WireCap>& record,
                   hal::EpisodeMetrics& metrics, bool& has_metrics, std::string& why);

}  // namespace lsps::run
