// Compiled with -mavx (sim/arm/CMakeLists.txt); sincos_many calls it only when the CPU has AVX.
// Sleef_sincosd4_u10 is SLEEF's dispatcher among its AVX, FMA4 and AVX2 builds.
#include <immintrin.h>
#include <sleef.h>

#include "sincos_many.hpp"

namespace lsps::sim::detail {

std::size_t sincos_many_avx(const double* a, double* s, double* c, std::size_t n) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const Sleef___m256d_2 r = Sleef_sincosd4_u10(_mm256_loadu_pd(a + i));
    _mm256_storeu_pd(s + i, r.x);
    _mm256_storeu_pd(c + i, r.y);
  }
  return i;
}

}  // namespace lsps::sim::detail
