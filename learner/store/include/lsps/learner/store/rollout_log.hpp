// The append-only rollout log (rollouts.lsrl in a run folder); the format is in learner/store/README.md.
//   file   = header(16 bytes: "LSPSRLOG", u32 format version, u32 0) record*
//   record = u32 magic 0x31435252 ("RRC1"), u32 payload length L, payload[L], u32 CRC-32(payload)
// Records are appended and flushed to the kernel one by one (a kill -9 loses at most the episode in
// flight) and fdatasync'ed once per iteration. A reader takes every intact record: at a damaged
// one it searches forward for the next record whose magic, length and checksum hold, so one bad
// record costs that record only; each skipped stretch is reported with its offset.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lsps/learner/logged_episode.hpp"

namespace lsps::learner::store {

inline constexpr std::uint32_t kRolloutLogVersion = 1;

std::string encode_episode(const LoggedEpisode& e);  // the payload
LoggedEpisode decode_episode(const std::string& payload);  // throws std::runtime_error

// A stretch of the file the reader could not use: a damaged record (bad magic, length, checksum or
// payload) up to the next intact record, or a torn tail.
struct DamagedRegion {
  std::uint64_t offset = 0;  // byte offset in the file
  std::uint64_t bytes = 0;
  std::string problem;
};

struct RolloutLogScan {
  std::vector<LoggedEpisode> episodes;      // every intact record, in file order
  std::vector<std::uint64_t> offsets;       // the file offset of each one's record
  std::vector<DamagedRegion> damaged;       // what was skipped (one damaged record costs that record only)
  std::size_t prefix_records = 0;           // episodes[0, prefix) precede the first damage
  std::uint64_t valid_bytes = 0;            // header + the intact prefix: where a resume continues
  std::uint64_t dropped_bytes = 0;          // bytes after valid_bytes (damage, later records, torn tail)
  std::string tail_problem;                 // the first problem, empty when the file is intact
};

// Throws std::runtime_error if the file is missing or not a rollout log.
RolloutLogScan scan_rollout_log(const std::filesystem::path& path);

// Writes the records of `path` from `from_offset` on that are intact (per `scan`) into a new log
// `out` (header + those records, byte for byte). Returns how many it wrote. Throws on I/O errors.
std::size_t copy_intact_records(const std::filesystem::path& path, const RolloutLogScan& scan,
                                std::uint64_t from_offset, const std::filesystem::path& out);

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

  // Appends one record and hands it to the kernel (one write(2) loop). Throws on an I/O error;
  // a record that did not fit (disk full, file size limit) is cut off again, so the log stays a
  // sequence of whole records and the error says how many.
  void append(const LoggedEpisode& e);
  // fdatasync: the records survive a power loss too (called once per iteration).
  void sync();
  std::uint64_t records_written() const { return records_; }

 private:
  RolloutLogWriter(int fd, std::filesystem::path path, std::uint64_t bytes)
      : fd_(fd), path_(std::move(path)), bytes_(bytes) {}
  int fd_ = -1;
  std::filesystem::path path_;
  std::uint64_t bytes_ = 0;  // file size after the last whole record
  std::uint64_t records_ = 0;
};

}  // namespace lsps::learner::store
