// sin and cos of many angles at once: the planar arm's kinematics spend most of their time here
// (Fig. 3 evaluates ~10⁹ link angles). With SLEEF (Debian's libsleef-dev) on x86-64 the angles go
// through its vectorised sincos, accurate to 1 ULP (its "u10" functions): 4 at a time with AVX,
// chosen when the CPU has it, else 2 at a time with SSE2 (SLEEF picks among its SSE2/SSE4.1/AVX2
// builds at run time). Elsewhere, or without SLEEF, std::sin and std::cos. Internal to sim/arm.
#pragma once

#include <cstddef>

namespace lsps::sim::detail {

// sin_out[i] = sin(angle_rad[i]), cos_out[i] = cos(angle_rad[i]) for i < n. No allocation.
void sincos_many(const double* angle_rad, double* sin_out, double* cos_out, std::size_t n);

// Which implementation sincos_many uses in this build on this CPU: "sleef-avx", "sleef-sse2" or
// "libm" (for benchmarks and docs).
const char* sincos_many_implementation();

#if LSPS_HAVE_SLEEF
// The AVX part (SLEEF is used on x86-64 only, where this file is always built with it), in its own file compiled with -mavx (called only when the CPU has AVX). Handles
// n rounded down to a multiple of 4; returns how many it did.
std::size_t sincos_many_avx(const double* angle_rad, double* sin_out, double* cos_out, std::size_t n);
#endif

}  // namespace lsps::sim::detail
