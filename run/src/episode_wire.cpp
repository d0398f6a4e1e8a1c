#include "lsps/run/episode_wire.hpp"

#include <cstring>

namespace lsps::run {
namespace {

constexpr std::uint32_t kEpisodeMagic = 0x4c455031;  // "LEP1"
constexpr std::uint32_t kResultMagic = 0x4c525331;   // "LRS1"
constexpr std::uint32_t kVersion = 1;
using Scalar = WireCap::Scalar;

struct Writer {
  Bytes& out;
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  // Row by row over the used part, whatever the storage order.
  template <class M>
  void put_matrix(const M& m) {
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) put(static_cast<Scalar>(m(r, c)));
  }
};

struct Reader {
  const unsigned char* data;
  std::size_t size;
  std::size_t at = 0;
  template <class T>
  bool get(T& v) {
    if (size - at < sizeof(T)) return false;
    std::memcpy(&v, data + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  template <class M>
  bool get_matrix(M& m) {
    if ((size - at) / sizeof(Scalar) < static_cast<std::size_t>(m.rows() * m.cols())) return false;
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) get(m(r, c));
    return true;
  }
};

void put_header(Writer& w, std::uint32_t magic) {
  w.put(magic);
  w.put(kVersion);
  w.put(static_cast<std::uint32_t>(sizeof(Scalar)));
}

bool get_header(Reader& r, std::uint32_t magic, const char* what, std::string& why) {
  std::uint32_t m = 0, v = 0, s = 0;
  if (!r.get(m) || !r.get(v) || !r.get(s)) {
    why = std::string(what) + ": shorter than its header";
    return false;
  }
  if (m != magic) {
    why = std::string(what) + ": not an lsps " + what + " message";
    return false;
  }
  if (v != kVersion || s != sizeof(Scalar)) {
    why = std::string(what) + ": format version " + std::to_string(v) + " / scalar of " + std::to_string(s) +
          " bytes (this build: " + std::to_string(kVersion) + " / " + std::to_string(sizeof(Scalar)) +
          "): the peers run different lsps builds";
    return false;
  }
  return true;
}

void put_size(Writer& w, const rt::PolicySize& s) {
  w.put(static_cast<std::int32_t>(s.joints));
  w.put(static_cast<std::int32_t>(s.features));
  w.put(static_cast<std::int32_t>(s.latent));
}

bool get_size(Reader& r, rt::PolicySize& s, const char* what, std::string& why) {
  std::int32_t d = 0, p = 0, n = 0;
  if (!r.get(d) || !r.get(p) || !r.get(n)) {
    why = std::string(what) + ": truncated sizes";
    return false;
  }
  s = rt::PolicySize{d, p, n};
  if (!rt::ok(rt::check_size<WireCap>(s))) {
    why = std::string(what) + ": sizes " + std::to_string(d) + " x " + std::to_string(p) + " x " + std::to_string(n) +
          " do not fit the capacity";
    return false;
  }
  return true;
}

}  // namespace

void encode_episode(const rt::EpisodeParams<WireCap>& p, Bytes& out) {
  out.clear();
  Writer w{out};
  put_header(w, kEpisodeMagic);
  put_size(w, p.size);
  w.put(p.episode_id);
  w.put(p.policy_version);
  w.put(static_cast<std::uint8_t>(p.evaluation));
  w.put_matrix(p.theta);
  w.put_matrix(p.latent_z);
  w.put_matrix(p.noise_e);
}

bool decode_episode(const unsigned char* data, std::size_t size, rt::EpisodeParams<WireCap>& out, std::string& why) {
  Reader r{data, size};
  if (!get_header(r, kEpisodeMagic, "episode", why)) return false;
  rt::PolicySize s{};
  if (!get_size(r, s, "episode", why)) return false;
  out.resize(s);
  std::uint8_t evaluation = 0;
  if (!r.get(out.episode_id) || !r.get(out.policy_version) || !r.get(evaluation) || !r.get_matrix(out.theta) ||
      !r.get_matrix(out.latent_z) || !r.get_matrix(out.noise_e)) {
    why = "episode: truncated (" + std::to_string(size) + " bytes)";
    return false;
  }
  out.evaluation = evaluation != 0;
  if (r.at != size) {
    why = "episode: " + std::to_string(size - r.at) + " bytes after its end";
    return false;
  }
  return true;
}

void encode_result(const rt::RolloutRecord<WireCap>& rec, const hal::EpisodeMetrics* metrics, Bytes& out) {
  out.clear();
  Writer w{out};
  put_header(w, kResultMagic);
  put_size(w, rec.size);
  w.put(rec.episode_id);
  w.put(rec.policy_version);
  const std::uint8_t flags = static_cast<std::uint8_t>((rec.evaluation ? 1 : 0) | (rec.completed ? 2 : 0) |
                                                       (rec.aborted ? 4 : 0) | (rec.reward_nonfinite ? 8 : 0));
  w.put(flags);
  w.put(static_cast<std::int32_t>(rec.steps));
  w.put(rec.position_clamps);
  w.put(rec.velocity_clamps);
  w.put(rec.nonfinite_actions);
  w.put(static_cast<Scalar>(rec.terminal_reward));
  w.put_matrix(rec.start_q_cmd_rad);
  w.put_matrix(rec.q_cmd_rad.topRows(rec.steps));
  w.put_matrix(rec.q_meas_rad.topRows(rec.steps));
  w.put_matrix(rec.rewards.head(rec.steps));
  const std::int32_t count = metrics != nullptr ? metrics->count : -1;
  w.put(count);
  for (int k = 0; k < count; ++k) w.put(metrics->values[k]);
}

bool decode_result(const unsigned char* data, std::size_t size, rt::RolloutRecord<WireCap>& rec,
                   hal::EpisodeMetrics& metrics, bool& has_metrics, std::string& why) {
  Reader r{data, size};
  if (!get_header(r, kResultMagic, "result", why)) return false;
  rt::PolicySize s{};
  if (!get_size(r, s, "result", why)) return false;
  rec.size = s;
  std::uint8_t flags = 0;
  std::int32_t steps = 0;
  Scalar terminal = 0;
  if (!r.get(rec.episode_id) || !r.get(rec.policy_version) || !r.get(flags) || !r.get(steps) ||
      !r.get(rec.position_clamps) || !r.get(rec.velocity_clamps) || !r.get(rec.nonfinite_actions) ||
      !r.get(terminal)) {
    why = "result: truncated header (" + std::to_string(size) + " bytes)";
    return false;
  }
  if (steps < 0 || steps > WireCap::kMaxSteps) {
    why = "result: " + std::to_string(steps) + " steps (capacity " + std::to_string(WireCap::kMaxSteps) + ")";
    return false;
  }
  rec.evaluation = (flags & 1) != 0;
  rec.completed = (flags & 2) != 0;
  rec.aborted = (flags & 4) != 0;
  rec.reward_nonfinite = (flags & 8) != 0;
  rec.steps = steps;
  rec.terminal_reward = terminal;
  rec.start_q_cmd_rad.resize(s.joints);
  rec.q_cmd_rad.resize(steps, s.joints);
  rec.q_meas_rad.resize(steps, s.joints);
  rec.rewards.resize(steps);
  std::int32_t count = 0;
  if (!r.get_matrix(rec.start_q_cmd_rad) || !r.get_matrix(rec.q_cmd_rad) || !r.get_matrix(rec.q_meas_rad) ||
      !r.get_matrix(rec.rewards) || !r.get(count)) {
    why = "result: truncated (" + std::to_string(size) + " bytes)";
    return false;
  }
  if (count < -1 || count > hal::kMaxMetrics) {
    why = "result: " + std::to_string(count) + " metrics (at most " + std::to_string(hal::kMaxMetrics) + ")";
    return false;
  }
  has_metrics = count >= 0;
  metrics = hal::EpisodeMetrics{};
  metrics.episode_id = rec.episode_id;
  metrics.count = has_metrics ? count : 0;
  for (int k = 0; k < count; ++k)
    if (!r.get(metrics.values[k])) {
      why = "result: truncated metrics";
      return false;
    }
  if (r.at != size) {
    why = "result: " + std::to_string(size - r.at) + " bytes after its end";
    return false;
  }
  return true;
}

}  // namespace lsps::run
