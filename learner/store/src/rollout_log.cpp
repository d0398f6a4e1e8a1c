#include "lsps/learner/store/rollout_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/byte_codec.hpp"
#include "lsps/learner/store/crc32.hpp"

namespace lsps::learner::store {
namespace {

constexpr char kFileMagic[8] = {'L', 'S', 'P', 'S', 'R', 'L', 'O', 'G'};
constexpr std::uint32_t kRecordMagic = 0x31435252u;  // "RRC1" little-endian
constexpr std::size_t kHeaderBytes = 16;
constexpr std::uint32_t kMaxPayload = 256u << 20;

enum Flags : std::uint32_t {
  kCompleted = 1u << 0,
  kAborted = 1u << 1,
  kRewardNonfinite = 1u << 2,
  kRejected = 1u << 3,
};

std::string file_header() {
  ByteWriter w;
  for (char c : kFileMagic) w.put(c);
  w.put(kRolloutLogVersion);
  w.put(std::uint32_t{0});
  return w.bytes();
}

[[noreturn]] void io_fail(const std::string& what, const std::filesystem::path& p) {
  throw std::runtime_error(what + " " + p.string() + ": " + std::strerror(errno));
}

}  // namespace

std::string encode_episode(const LoggedEpisode& e) {
  ByteWriter w;
  w.put(static_cast<std::uint32_t>(e.kind));
  std::uint32_t flags = 0;
  if (e.completed) flags |= kCompleted;
  if (e.aborted) flags |= kAborted;
  if (e.reward_nonfinite) flags |= kRewardNonfinite;
  if (e.rejected) flags |= kRejected;
  w.put(flags);
  w.put(e.episode_id);
  w.put(e.policy_version);
  w.put(e.iteration);
  w.put(e.wall_s);
  w.put_matrix(e.theta);
  w.put_matrix(e.latent_z);
  w.put_matrix(e.noise_e);
  w.put_matrix(e.rewards);
  w.put(e.terminal_reward);
  w.put_matrix(e.actions.transpose());  // T × D in the file (the Rollout holds D × T)
  w.put_matrix(e.q_cmd_rad);
  w.put_matrix(e.q_meas_rad);
  w.put_matrix(e.start_q_cmd_rad);
  w.put(e.position_clamps);
  w.put(e.velocity_clamps);
  w.put(e.nonfinite_actions);
  w.put(static_cast<std::uint32_t>(e.metrics.size()));
  for (const auto& [name, value] : e.metrics) {
    w.put_string(name);
    w.put(value);
  }
  return w.bytes();
}

LoggedEpisode decode_episode(const std::string& payload) {
  ByteReader r(payload.data(), payload.size());
  LoggedEpisode e;
  const auto kind = r.get<std::uint32_t>();
  if (kind > 1) throw std::runtime_error("unknown episode kind " + std::to_string(kind));
  e.kind = static_cast<EpisodeKind>(kind);
  const auto flags = r.get<std::uint32_t>();
  e.completed = flags & kCompleted;
  e.aborted = flags & kAborted;
  e.reward_nonfinite = flags & kRewardNonfinite;
  e.rejected = flags & kRejected;
  e.episode_id = r.get<std::uint64_t>();
  e.policy_version = r.get<std::uint64_t>();
  e.iteration = r.get<std::uint64_t>();
  e.wall_s = r.get<double>();
  e.theta = r.get_matrix();
  e.latent_z = r.get_matrix();
  e.noise_e = r.get_matrix();
  e.rewards = r.get_matrix();
  e.terminal_reward = r.get<double>();
  e.actions = r.get_matrix().transpose();
  e.q_cmd_rad = r.get_matrix();
  e.q_meas_rad = r.get_matrix();
  e.start_q_cmd_rad = r.get_matrix();
  e.position_clamps = r.get<std::uint32_t>();
  e.velocity_clamps = r.get<std::uint32_t>();
  e.nonfinite_actions = r.get<std::uint32_t>();
  const auto n_metrics = r.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < n_metrics; ++i) {
    std::string name = r.get_string();
    const double v = r.get<double>();
    e.metrics.emplace_back(std::move(name), v);
  }
  e.derive_task_success();
  if (!r.at_end()) throw std::runtime_error("record longer than its contents");
  return e;
}

namespace {

// The record at `pos`, if it is intact: its payload length; -1 otherwise (and why in `why`).
long long intact_record_at(const std::string& bytes, std::size_t pos, LoggedEpisode* out, std::string& why) {
  const std::size_t left = bytes.size() - pos;
  if (left < 12) {
    why = "torn record header";
    return -1;
  }
  std::uint32_t magic = 0, length = 0;
  std::memcpy(&magic, bytes.data() + pos, 4);
  std::memcpy(&length, bytes.data() + pos + 4, 4);
  if (magic != kRecordMagic || length > kMaxPayload) {
    why = "damaged record header";
    return -1;
  }
  if (left < 12 + static_cast<std::size_t>(length)) {
    why = "torn record (" + std::to_string(left) + " of " + std::to_string(12 + length) + " bytes)";
    return -1;
  }
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, bytes.data() + pos + 8 + length, 4);
  const std::string payload = bytes.substr(pos + 8, length);
  if (crc32(payload) != stored_crc) {
    why = "checksum mismatch";
    return -1;
  }
  try {
    LoggedEpisode e = decode_episode(payload);
    if (out != nullptr) *out = std::move(e);
  } catch (const std::exception& ex) {
    why = std::string("undecodable record (") + ex.what() + ")";
    return -1;
  }
  return static_cast<long long>(length);
}

}  // namespace

RolloutLogScan scan_rollout_log(const std::filesystem::path& path) {
  const std::string bytes = read_whole_file(path);
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kFileMagic, 8) != 0)
    throw std::runtime_error(path.string() + " is not an lsps rollout log (bad header)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  if (version != kRolloutLogVersion)
    throw std::runtime_error(path.string() + ": rollout log format version " + std::to_string(version) +
                             ", this lsps reads version " + std::to_string(kRolloutLogVersion));
  RolloutLogScan scan;
  std::size_t pos = kHeaderBytes;
  bool in_prefix = true;
  scan.valid_bytes = pos;
  while (pos < bytes.size()) {
    LoggedEpisode e;
    std::string why;
    const long long length = intact_record_at(bytes, pos, &e, why);
    if (length >= 0) {
      scan.episodes.push_back(std::move(e));
      scan.offsets.push_back(pos);
      pos += 12 + static_cast<std::size_t>(length);
      if (in_prefix) {
        scan.prefix_records = scan.episodes.size();
        scan.valid_bytes = pos;
      }
      continue;
    }
    // Damage: the next position where an intact record starts (the magic is the sync marker; the
    // length and the checksum confirm it), or the end of the file.
    if (in_prefix) scan.tail_problem = why + " at byte " + std::to_string(pos);
    in_prefix = false;
    std::size_t next = pos + 1;
    std::string ignored;
    for (; next + 12 <= bytes.size(); ++next) {
      if (std::memcmp(bytes.data() + next, &kRecordMagic, 4) != 0) continue;
      if (intact_record_at(bytes, next, nullptr, ignored) >= 0) break;
    }
    if (next + 12 > bytes.size()) next = bytes.size();
    scan.damaged.push_back({pos, next - pos, next == bytes.size() ? why + " (to the end of the file)" : why});
    pos = next;
  }
  scan.dropped_bytes = bytes.size() - scan.valid_bytes;
  return scan;
}

std::size_t copy_intact_records(const std::filesystem::path& path, const RolloutLogScan& scan,
                                std::uint64_t from_offset, const std::filesystem::path& out) {
  const std::string bytes = read_whole_file(path);
  std::string copy = file_header();
  std::size_t n = 0;
  for (std::size_t k = 0; k < scan.offsets.size(); ++k) {
    if (scan.offsets[k] < from_offset) continue;
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + scan.offsets[k] + 4, 4);
    copy.append(bytes, scan.offsets[k], 12 + static_cast<std::size_t>(length));
    ++n;
  }
  write_file_atomically(out, copy);
  return n;
}

namespace {

// write(2) until every byte is out; false with errno set on an error.
bool write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

RolloutLogWriter RolloutLogWriter::create(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) io_fail("cannot create rollout log", path);
  RolloutLogWriter w(fd, path, 0);
  const std::string header = file_header();
  if (!write_all(fd, header)) io_fail("cannot write rollout log", path);
  w.bytes_ = header.size();
  w.sync();
  sync_directory(path.parent_path());
  return w;
}

RolloutLogWriter RolloutLogWriter::append_after(const std::filesystem::path& path, std::uint64_t valid_bytes) {
  if (::truncate(path.c_str(), static_cast<off_t>(valid_bytes)) != 0)
    io_fail("cannot truncate the torn tail of", path);
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) io_fail("cannot open rollout log", path);
  RolloutLogWriter w(fd, path, valid_bytes);
  w.sync();
  return w;
}

RolloutLogWriter::RolloutLogWriter(RolloutLogWriter&& o) noexcept
    : fd_(o.fd_), path_(std::move(o.path_)), bytes_(o.bytes_), records_(o.records_) {
  o.fd_ = -1;
}

RolloutLogWriter& RolloutLogWriter::operator=(RolloutLogWriter&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    bytes_ = o.bytes_;
    records_ = o.records_;
    o.fd_ = -1;
  }
  return *this;
}

RolloutLogWriter::~RolloutLogWriter() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

void RolloutLogWriter::append(const LoggedEpisode& e) {
  const std::string payload = encode_episode(e);
  ByteWriter head;
  head.put(kRecordMagic);
  head.put(static_cast<std::uint32_t>(payload.size()));
  const std::uint32_t crc = crc32(payload);
  // The whole record in one write loop: the kernel has it before the next episode.
  std::string record = head.bytes();
  record += payload;
  record.append(reinterpret_cast<const char*>(&crc), sizeof crc);
  if (!write_all(fd_, record)) {
    const int err = errno;
    // Cut off what part of the record got out, so that the log ends on a whole record.
    const bool cut = ::ftruncate(fd_, static_cast<off_t>(bytes_)) == 0;
    throw std::runtime_error("cannot append to rollout log " + path_.string() + ": " + std::strerror(err) +
                             (cut ? " (the log holds its " + std::to_string(records_) +
                                        " earlier records intact)"
                                  : " (the partial record stays; a resume drops it)"));
  }
  bytes_ += record.size();
  ++records_;
}

void RolloutLogWriter::sync() {
  if (::fdatasync(fd_) != 0) io_fail("cannot sync rollout log", path_);
}

}  // namespace lsps::learner::store
