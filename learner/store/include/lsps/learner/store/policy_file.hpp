// The policy after an update as a file: versioned, checksummed, written atomically. A text format
// (readable, diffable; %.17g round-trips every double exactly), described in learner/store/README.md:
//   lsps-policy 1 / task / algorithm / version / joints D / features P / latent N /
//   mean (D rows of P) / projection (D rows of N) / variance (D) / crc32 <hex of everything above>
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "lsps/learner/em_steps.hpp"
#include "lsps/learner/learner.hpp"

namespace lsps::learner::store {

inline constexpr int kPolicyFormatVersion = 1;

struct PolicyFile {
  std::string task;       // e.g. arm-ik, nao-stand
  std::string algorithm;  // the learner that wrote it
  std::uint64_t version = 0;
  LatentPolicy policy;  // M (D × P), W (D × N), σ² (D)
};

struct PolicyFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string encode_policy(const PolicyFile& p);
// Throws PolicyFileError (what names `origin` and the problem: format, checksum, sizes, values).
PolicyFile decode_policy(const std::string& text, const std::string& origin);

void write_policy_file(const std::filesystem::path& path, const PolicyFile& p);  // atomic
PolicyFile read_policy_file(const std::filesystem::path& path);

// The learner's current policy as a policy file (CMA-ES and other non-EM learners: Θ's mean as M,
// no W, σ² = 0; PoWER: no W).
PolicyFile policy_snapshot(const Learner& l, const std::string& task, const std::string& algorithm);

// Throws PolicyFileError when the file is for another task or robot size.
void check_policy_fits(const PolicyFile& p, const std::string& origin, const std::string& task,
                       int joints, int features);

}  // namespace lsps::learner::store
