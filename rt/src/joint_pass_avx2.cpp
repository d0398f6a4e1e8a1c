// The executor's per-joint pass built for AVX2 (this file alone is compiled with -mavx2, without
// -mfma: see joint_pass.hpp). Called only after cpu_has_avx2() said yes; that question is asked in
// a file built for the baseline ISA (cpu_features.cpp), since any function here may use AVX.
#include "lsps/rt/joint_pass.hpp"

namespace lsps::rt {
namespace {
struct Avx2Isa {};  // a distinct instantiation, never merged with the baseline one
}  // namespace

std::uint32_t joint_pass_avx2(const JointPassArgs<double>& io) noexcept { return joint_pass<double, Avx2Isa>(io); }

}  // namespace lsps::rt
