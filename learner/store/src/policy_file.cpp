#include "lsps/learner/store/policy_file.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/crc32.hpp"
#include "lsps/learner/power.hpp"
#include "lsps/learner/reward_weighted.hpp"

namespace lsps::learner::store {
namespace {

void put_row(std::ostringstream& out, const char* label, const Eigen::MatrixXd& m, Eigen::Index r) {
  out << label;
  char buf[40];
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    std::snprintf(buf, sizeof buf, " %.17g", m(r, c));
    out << buf;
  }
  out << '\n';
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

class LineParser {
 public:
  LineParser(std::vector<std::string> lines, std::string origin)
      : lines_(std::move(lines)), origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw PolicyFileError(origin_ + ":" + std::to_string(index_ + 1) + ": " + what);
  }
  // The words of the next line, which must start with `label`.
  std::vector<std::string> line(const std::string& label) {
    if (index_ >= lines_.size()) fail("file ends before '" + label + "'");
    std::istringstream in(lines_[index_]);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (words.empty() || words[0] != label) fail("expected '" + label + "'");
    ++index_;
    return words;
  }
  std::string word(const std::string& label) {
    auto w = line(label);
    if (w.size() != 2) fail("'" + label + "' needs one value");
    return w[1];
  }
  long long integer(const std::string& label, long long lo, long long hi) {
    const std::string w = word(label);
    char* end = nullptr;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (*end != '\0' || v < lo || v > hi)
      fail("'" + label + "' must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    return v;
  }
  void numbers(const std::string& label, Eigen::Index count, double* out) {
    auto w = line(label);
    if (static_cast<Eigen::Index>(w.size()) - 1 != count)
      { --index_; fail("'" + label + "' needs " + std::to_string(count) + " numbers, has " + std::to_string(w.size() - 1)); }
    for (Eigen::Index i = 0; i < count; ++i) {
      char* end = nullptr;
      const double v = std::strtod(w[static_cast<std::size_t>(i) + 1].c_str(), &end);
      if (*end != '\0') { --index_; fail("'" + label + "': malformed number '" + w[static_cast<std::size_t>(i) + 1] + "'"); }
      if (!std::isfinite(v)) { --index_; fail("'" + label + "': non-finite value"); }
      out[i] = v;
    }
  }

 private:
  std::vector<std::string> lines_;
  std::string origin_;
  std::size_t index_ = 0;
};

}  // namespace

std::string encode_policy(const PolicyFile& p) {
  const auto& pol = p.policy;
  std::ostringstream out;
  out << "lsps-policy " << kPolicyFormatVersion << '\n';
  out << "task " << p.task << '\n';
  out << "algorithm " << p.algorithm << '\n';
  out << "version " << p.version << '\n';
  out << "joints " << pol.mean.rows() << '\n';
  out << "features " << pol.mean.cols() << '\n';
  out << "latent " << pol.projection.cols() << '\n';
  for (Eigen::Index r = 0; r < pol.mean.rows(); ++r) put_row(out, "mean", pol.mean, r);
  for (Eigen::Index r = 0; r < pol.projection.rows(); ++r) put_row(out, "projection", pol.projection, r);
  put_row(out, "variance", Eigen::MatrixXd(pol.variance.transpose()), 0);
  std::string body = out.str();
  char crc[32];
  std::snprintf(crc, sizeof crc, "crc32 %08" PRIx32 "\n", crc32(body));
  return body + crc;
}

PolicyFile decode_policy(const std::string& text, const std::string& origin) {
  const std::size_t crc_at = text.rfind("crc32 ");
  if (text.rfind("lsps-policy ", 0) != 0)
    throw PolicyFileError(origin + ": not an lsps policy file (no 'lsps-policy' header)");
  if (crc_at == std::string::npos || (crc_at > 0 && text[crc_at - 1] != '\n'))
    throw PolicyFileError(origin + ": no checksum line: the file is truncated or not a policy file");
  const std::string body = text.substr(0, crc_at);
  const std::string crc_text = text.substr(crc_at + 6);
  char* end = nullptr;
  const unsigned long stored = std::strtoul(crc_text.c_str(), &end, 16);
  if (end == crc_text.c_str() || (*end != '\n' && *end != '\0'))
    throw PolicyFileError(origin + ": malformed checksum line");
  // The checksum line is the last line: anything after it is not covered by the checksum.
  if (!(*end == '\0' || (*end == '\n' && end[1] == '\0')))
    throw PolicyFileError(origin + ": text after the checksum line (the file is damaged or was appended to)");
  const std::uint32_t actual = crc32(body);
  if (stored != actual) {
    char msg[128];
    std::snprintf(msg, sizeof msg, ": checksum mismatch (stored %08lx, content %08" PRIx32 "): the file is damaged",
                  stored, actual);
    throw PolicyFileError(origin + msg);
  }
  LineParser in(split_lines(body), origin);
  const long long format = in.integer("lsps-policy", 0, 1'000'000);
  if (format != kPolicyFormatVersion)
    throw PolicyFileError(origin + ": policy format version " + std::to_string(format) +
                          ", this lsps reads version " + std::to_string(kPolicyFormatVersion));
  PolicyFile p;
  p.task = in.word("task");
  p.algorithm = in.word("algorithm");
  p.version = static_cast<std::uint64_t>(in.integer("version", 0, 1'000'000'000'000LL));
  const auto d = static_cast<Eigen::Index>(in.integer("joints", 1, 32));
  const auto pf = static_cast<Eigen::Index>(in.integer("features", 1, 32));
  const auto n = static_cast<Eigen::Index>(in.integer("latent", 0, 12));
  p.policy.mean.resize(d, pf);
  p.policy.projection.resize(d, n);
  p.policy.variance.resize(d);
  Eigen::VectorXd row(std::max<Eigen::Index>(pf, n));
  for (Eigen::Index r = 0; r < d; ++r) {
    in.numbers("mean", pf, row.data());
    p.policy.mean.row(r) = row.head(pf).transpose();
  }
  for (Eigen::Index r = 0; r < d; ++r) {
    in.numbers("projection", n, row.data());
    p.policy.projection.row(r) = row.head(n).transpose();
  }
  in.numbers("variance", d, p.policy.variance.data());
  if ((p.policy.variance.array() < 0.0).any()) throw PolicyFileError(origin + ": negative variance");
  return p;
}

void write_policy_file(const std::filesystem::path& path, const PolicyFile& p) {
  write_file_atomically(path, encode_policy(p));
}

PolicyFile read_policy_file(const std::filesystem::path& path) {
  std::string text;
  try {
    text = read_whole_file(path);
  } catch (const std::exception& e) {
    throw PolicyFileError(e.what());
  }
  return decode_policy(text, path.string());
}

void check_policy_fits(const PolicyFile& p, const std::string& origin, const std::string& task,
                       int joints, int features) {
  if (p.policy.mean.rows() != joints || p.policy.mean.cols() != features)
    throw PolicyFileError(origin + ": the policy is for another robot size: it has " +
                          std::to_string(p.policy.mean.rows()) + " joints x " +
                          std::to_string(p.policy.mean.cols()) + " features, the task " + task +
                          " has " + std::to_string(joints) + " joints x " + std::to_string(features) +
                          " features");
  if (p.task != task)
    throw PolicyFileError(origin + ": the policy was learned for task " + p.task + ", not " + task);
}

PolicyFile policy_snapshot(const Learner& l, const std::string& task, const std::string& algorithm) {
  PolicyFile p;
  p.task = task;
  p.algorithm = algorithm;
  p.version = l.version();
  if (const auto* rw = dynamic_cast<const RewardWeightedLearner*>(&l)) {
    p.policy = rw->policy();
    if (algorithm.rfind("power", 0) == 0) p.policy.projection.resize(p.policy.mean.rows(), 0);
  } else if (const auto* pp = dynamic_cast<const PowerParameterVariance*>(&l)) {
    // A summary: the policy file holds one variance per joint, the mean over that joint's parameters.
    p.policy.mean = pp->mean_theta();
    p.policy.projection.resize(p.policy.mean.rows(), 0);
    p.policy.variance = pp->parameter_variance().rowwise().mean();
  } else {
    p.policy.mean = l.mean_theta();
    p.policy.projection.resize(p.policy.mean.rows(), 0);
    p.policy.variance = Eigen::VectorXd::Zero(p.policy.mean.rows());
  }
  return p;
}

}  // namespace lsps::learner::store
