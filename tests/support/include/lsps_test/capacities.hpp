// Capacities used by the tests: small ones keep records cheap to copy.
#pragma once
#include "lsps/rt/capacity.hpp"

namespace lsps_test {
using SmallCap = lsps::rt::Capacity<double, 8, 8, 4, 64, 8, 4>;
}  // namespace lsps_test
