// The executor's per-joint pass against a plain reference written with std::isfinite, std::max
// and std::min, bit for bit (commands and the three counts), for the inline baseline build and, where
// lsps::rt built it and the CPU runs it, the AVX2 build: random joints counts (1–32, every
// remainder of the vector loops), increment and absolute mode, non-finite actions, clamps on both
// sides, joints without a rate limit (+inf).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "lsps/rt/joint_pass.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::rt {
namespace {

struct Case {
  int joints = 0;
  double increment = 0.0;
  std::vector<double> action, max_step, pos_min, pos_max, meas, last;
};

struct Out {
  std::vector<double> last, cmd, meas;
  std::uint32_t packed = 0;
};

Case random_case(Rng& rng, int joints) {
  Case c;
  c.joints = joints;
  c.increment = rng.uniform01() < 0.5 ? 1.0 : 0.0;
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = 0; j < joints; ++j) {
    const double u = rng.uniform01();
    double a = (rng.uniform01() - 0.5) * 0.4;
    if (u < 0.08) a = std::nan("");
    else if (u < 0.12) a = inf;
    else if (u < 0.16) a = -inf;
    c.action.push_back(a);
    c.max_step.push_back(rng.uniform01() < 0.2 ? inf : 0.01 + 0.1 * rng.uniform01());
    c.pos_min.push_back(-0.5 - rng.uniform01());
    c.pos_max.push_back(0.5 + rng.uniform01());
    c.meas.push_back(rng.uniform01() - 0.5);
    c.last.push_back(1.6 * (rng.uniform01() - 0.5));
  }
  return c;
}

Out reference(const Case& c) {
  Out o;
  std::uint32_t nonfinite = 0, rate = 0, position = 0;
  for (int j = 0; j < c.joints; ++j) {
    const double previous = c.last[j];
    double target = c.increment * previous + c.action[j];
    if (!std::isfinite(target)) {
      target = previous;
      ++nonfinite;
    }
    const double rate_limited = std::min(std::max(target, previous - c.max_step[j]), previous + c.max_step[j]);
    if (rate_limited != target) ++rate;
    const double limited = std::min(std::max(rate_limited, c.pos_min[j]), c.pos_max[j]);
    if (limited != rate_limited) ++position;
    o.last.push_back(limited);
    o.cmd.push_back(limited);
    o.meas.push_back(c.meas[j]);
  }
  o.packed = nonfinite | rate << 8 | position << 16;
  return o;
}

template <class Pass>
Out run(const Case& c, Pass pass) {
  Out o;
  o.last = c.last;
  o.cmd.assign(c.joints, -7.0);
  o.meas.assign(c.joints, -7.0);
  std::vector<double> flags(c.joints);
  JointPassArgs<double> io;
  io.action = c.action.data();
  io.max_step = c.max_step.data();
  io.pos_min = c.pos_min.data();
  io.pos_max = c.pos_max.data();
  io.meas = c.meas.data();
  io.last = o.last.data();
  io.cmd_row = o.cmd.data();
  io.meas_row = o.meas.data();
  io.flags = flags.data();
  io.joints = c.joints;
  io.increment = c.increment;
  o.packed = pass(io);
  return o;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_matches_reference(const char* which, std::uint32_t (*pass)(const JointPassArgs<double>&) noexcept) {
  Rng rng(41);
  int clamped = 0, nonfinite = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Case c = random_case(rng, 1 + trial % 32);
    const Out want = reference(c), got = run(c, pass);
    ASSERT_EQ(got.packed, want.packed) << which << ", trial " << trial;
    ASSERT_TRUE(same_bits(got.last, want.last)) << which << ", trial " << trial;
    ASSERT_TRUE(same_bits(got.cmd, want.cmd)) << which << ", trial " << trial;
    ASSERT_TRUE(same_bits(got.meas, want.meas)) << which << ", trial " << trial;
    clamped += ((want.packed >> 8) & 0xff) + ((want.packed >> 16) & 0xff);
    nonfinite += want.packed & 0xff;
  }
  // The cases exercise what they are meant to (a test of clamps that never clamp proves nothing).
  EXPECT_GT(clamped, 1000);
  EXPECT_GT(nonfinite, 1000);
}

std::uint32_t baseline(const JointPassArgs<double>& io) noexcept { return joint_pass<double>(io); }

TEST(JointPass, BaselineMatchesThePlainReferenceBitForBit) { expect_matches_reference("baseline", &baseline); }

TEST(JointPass, TheFastestPassThisCpuRunsMatchesThePlainReferenceBitForBit) {
  const JointPassFn fast = best_joint_pass();
#if defined(LSPS_RT_AVX2_JOINT_PASS)
  RecordProperty("avx2_pass", fast != nullptr ? "built, run" : "built, the CPU lacks AVX2: baseline");
  if (fast == nullptr) std::printf("joint pass: this CPU has no AVX2; the baseline pass is the one used\n");
  else expect_matches_reference("avx2", fast);
  EXPECT_EQ(fast != nullptr, cpu_has_avx2());
#else
  RecordProperty("avx2_pass", "not built (cross or non-x86-64 build): baseline");
  EXPECT_EQ(fast, nullptr);
#endif
}

}  // namespace
}  // namespace lsps::rt
