// What the CPU can run, asked at set-up (Executor::init), never per tick. Built for the baseline
// ISA: the question must be answerable on a CPU that lacks what it asks about.
#include "lsps/rt/joint_pass.hpp"

namespace lsps::rt {

bool cpu_has_avx2() noexcept {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}

}  // namespace lsps::rt
