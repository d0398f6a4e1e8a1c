// The append-only rollout log (rollouts.lsrl in a run folder); the format is in learner/store/README.md.
//   file   = header(16 bytes: "LSPSRLOG", u32 format version, u32 0) record*
//   record = u32 magic 0x31435252 ("RRC1"), u32 payload length L, payload[L], u32 CRC-32(payload)
// Records are appended and flushed to the kernel one by one (a kill -9 loses at most the episode in
// flight) and fdatasync'ed once per iteration. A reader takes every intact record and stops at the
// first torn or damaged one, reporting how many bytes it dropped; a resume truncates them.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "lsps/learner/logged_episode.hpp"

namespace lsps::learner::store {

inline constexpr std::uint32_t kRolloutLogVersion = 1;

std::string encode_episode(const LoggedEpisode& e);  // the payload
LoggedEpisode decode_episode(const std::string& payload);  // throws std::runtime_error

struct RolloutLogScan {
  std::vector<LoggedEpisode> episodes;
  std::uint64_t valid_bytes = 0;    // header + intact records
  std::uint64_t dropped_bytes = 0;  // torn / damaged tail
  std::string tail_problem;         // empty when the file ends cleanly
};

// Throws std::runtime_error if the file is missing or not a rollout log.
RolloutLogScan scan_rollout_log(const std::filesystem::path& path);

class RolloutLogWriter {
 public:
  // A new log (the file must not exist).
  static RolloutLogWriter create(const std::filesystem::path& path);
  // Continue a log after its intact records: truncates the file to `valid_bytes` first.
  static RolloutLogWriter append_after(const std::filesystem::path& path, std::uint64_t valid_bytes);

  RolloutLogWriter(RolloutLogWriter&& other) noexcept;
  RolloutLogWriter& operator=(RolloutLogWriter&& other) noexcept;
  RolloutLogWriter(const RolloutLogWriter&) = delete;
  RolloutLogWriter& operator=(const RolloutLogWriter&) = delete;
  ~RolloutLogWriter();

  // Appends one record and hands it to the kernel (fflush). Throws on an I/O error.
  void append(const LoggedEpisode& e);
  // fdatasync: the records survive a power loss too (called once per iteration).
  void sync();
  std::uint64_t records_written() const { return records_; }

 private:
  RolloutLogWriter(std::FILE* f, std::filesystem::path path) : file_(f), path_(std::move(path)) {}
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
  std::uint64_t records_ = 0;
};

}  // namespace lsps::learner::store
