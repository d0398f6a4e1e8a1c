#include "sincos_many.hpp"

#include <cmath>

#if LSPS_HAVE_SLEEF
#include <emmintrin.h>
#include <sleef.h>
#endif

namespace lsps::sim::detail {
namespace {

#if LSPS_HAVE_SLEEF
// Asked once: the CPU does not change under a running process.
const bool kCpuHasAvx = __builtin_cpu_supports("avx");
#endif

void sincos_libm(const double* a, double* s, double* c, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    s[i] = std::sin(a[i]);
    c[i] = std::cos(a[i]);
  }
}

}  // namespace

void sincos_many(const double* a, double* s, double* c, std::size_t n) {
  std::size_t done = 0;
#if LSPS_HAVE_SLEEF
  if (kCpuHasAvx) done = sincos_many_avx(a, s, c, n);
  for (; done + 2 <= n; done += 2) {
    const Sleef___m128d_2 r = Sleef_sincosd2_u10(_mm_loadu_pd(a + done));
    _mm_storeu_pd(s + done, r.x);
    _mm_storeu_pd(c + done, r.y);
  }
  if (done < n) {  // the odd one out, through the same function (a second lane of 0)
    const Sleef___m128d_2 r = Sleef_sincosd2_u10(_mm_set_pd(0.0, a[done]));
    s[done] = _mm_cvtsd_f64(r.x);
    c[done] = _mm_cvtsd_f64(r.y);
    ++done;
  }
#endif
  sincos_libm(a + done, s + done, c + done, n - done);
}

const char* sincos_many_implementation() {
#if LSPS_HAVE_SLEEF
  return kCpuHasAvx ? "sleef-avx" : "sleef-sse2";
#else
  return "libm";
#endif
}

}  // namespace lsps::sim::detail
