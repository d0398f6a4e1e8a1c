// Allocation probe: counts heap allocations made by threads that armed it. Linked (as a static
// library) into test programs and the lsps command to PROVE that the RT thread does not allocate.
// It is instrumentation beside rt/, never called per tick except arm/disarm/count (plain TLS reads).
#pragma once

#include <cstdint>

namespace lsps::alloc_probe {

// Start / stop counting allocations of the calling thread.
void arm_this_thread() noexcept;
void disarm_this_thread() noexcept;
// Allocations the calling thread made while armed, since it last armed.
std::uint64_t this_thread_count() noexcept;
// Allocations made by any thread while it was armed, since program start.
std::uint64_t total_armed_count() noexcept;
// True when the hook is installed in this build (it always is once the library is linked).
bool installed() noexcept;

}  // namespace lsps::alloc_probe
