// The executor's per-joint pass of a running tick, on its own so that it can be built twice: for
// the baseline ISA (inline here, every build) and, in x86-64 host builds of lsps::rt, for AVX2
// (rt/src/joint_pass_avx2.cpp, chosen at Executor::init when the CPU has AVX2: 4 doubles per
// instruction instead of SSE2's 2; the pass is most of a tick). The two give bit-identical results:
// the pass is element-wise adds, compares and selects, and the AVX2 build has no FMA to contract
// `increment * previous + action` differently (tests/rt/test_joint_pass.cpp compares them).
//
// Per joint j: target = a_j or q_{t−1,j} + a_j; a non-finite target holds the joint; the rate limit
// around the previous command, then the position limits, each counted; writes the command (into
// `last` and the record's row) and the measurement's record row. Returns the three counts packed:
// non-finite targets (bits 0–7), rate clamps (8–15), position clamps (16–23).
#pragma once

#include <cstdint>

namespace lsps::rt {

template <class Scalar>
struct JointPassArgs {
  const Scalar* action;    // the plan's row t
  const Scalar* max_step;  // per-tick rate limit (+inf: none)
  const Scalar* pos_min;
  const Scalar* pos_max;
  const Scalar* meas;      // q_meas this tick
  Scalar* last;            // the previous command in, this command out
  Scalar* cmd_row;         // the record's command row
  Scalar* meas_row;        // the record's measurement row
  Scalar* flags;           // scratch, one per joint
  int joints;
  Scalar increment;        // 1: increment mode, 0: absolute
};

// `Isa` only makes instantiations distinct: a file built for another instruction set instantiates
// the pass with a tag of its own (in an anonymous namespace), so the linker can never merge its
// code with the baseline one (one definition rule).
struct BaselineIsa {};

template <class Scalar, class Isa = BaselineIsa>
inline std::uint32_t joint_pass(const JointPassArgs<Scalar>& io) noexcept {
  const Scalar increment = io.increment;
  const Scalar* const action = io.action;
  const Scalar* const max_step = io.max_step;
  const Scalar* const pos_min = io.pos_min;
  const Scalar* const pos_max = io.pos_max;
  const Scalar* const meas = io.meas;
  Scalar* const last = io.last;
  Scalar* const cmd_row = io.cmd_row;
  Scalar* const meas_row = io.meas_row;
  Scalar* const flags = io.flags;
  const int joints = io.joints;
  // The joints are independent and the arrays do not overlap: vectorise (-fopenmp-simd, which
  // lsps::rt carries in its usage requirements; the pass is correct without it, only slower).
  // Selects instead of branches, and interventions into a per-joint flag word summed after the
  // loop, written so that GCC vectorises it for baseline SSE2 too: rt/README.md, "Why the per-joint
  // pass is spelled out".
#if defined(_OPENMP) || defined(LSPS_RT_OPENMP_SIMD)
#pragma omp simd
#endif
  for (int j = 0; j < joints; ++j) {
    const Scalar previous = last[j];
    Scalar target = increment * previous + action[j];
    // x − x is 0 exactly when x is finite (this code is never built with -ffast-math).
    const bool finite = (target - target) == Scalar(0);
    target = finite ? target : previous;
    const Scalar lower = previous - max_step[j];
    const Scalar upper = previous + max_step[j];
    Scalar rate_limited = target < lower ? lower : target;       // std::max(target, lower)
    rate_limited = upper < rate_limited ? upper : rate_limited;  // std::min(·, upper)
    Scalar limited = rate_limited < pos_min[j] ? pos_min[j] : rate_limited;
    limited = pos_max[j] < limited ? pos_max[j] : limited;
    flags[j] = (finite ? Scalar(0) : Scalar(1)) + (rate_limited != target ? Scalar(256) : Scalar(0)) +
               (limited != rate_limited ? Scalar(65536) : Scalar(0));
    last[j] = limited;
    cmd_row[j] = limited;
    meas_row[j] = meas[j];
  }
  // Four partial sums: one running sum is a chain of D dependent adds (D × the add's latency, a
  // third of the pass at D = 25); the order does not matter because every partial sum is an
  // integer below 2²⁴, exact in a float too.
  Scalar partial[4] = {Scalar(0), Scalar(0), Scalar(0), Scalar(0)};
  int j4 = 0;
  for (; j4 + 4 <= joints; j4 += 4) {
    partial[0] += flags[j4];
    partial[1] += flags[j4 + 1];
    partial[2] += flags[j4 + 2];
    partial[3] += flags[j4 + 3];
  }
  for (; j4 < joints; ++j4) partial[0] += flags[j4];
  return static_cast<std::uint32_t>((partial[0] + partial[1]) + (partial[2] + partial[3]));
}

using JointPassFn = std::uint32_t (*)(const JointPassArgs<double>&) noexcept;

#if defined(LSPS_RT_AVX2_JOINT_PASS)
// Built with -mavx2 (no FMA), in x86-64 host builds of lsps::rt only; call it only when
// cpu_has_avx2(). Both are set-up-time questions: Executor::init asks once.
std::uint32_t joint_pass_avx2(const JointPassArgs<double>& io) noexcept;
bool cpu_has_avx2() noexcept;
#endif

// The fastest pass for doubles this build and CPU have (nullptr: the inline baseline one).
inline JointPassFn best_joint_pass() noexcept {
#if defined(LSPS_RT_AVX2_JOINT_PASS)
  if (cpu_has_avx2()) return &joint_pass_avx2;
#endif
  return nullptr;
}

}  // namespace lsps::rt
