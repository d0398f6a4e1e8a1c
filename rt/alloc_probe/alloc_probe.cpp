// Allocation probe (see alloc_probe.hpp). Two mechanisms, chosen at compile time:
//  - under ASan/TSan the sanitizer owns malloc, so we register its malloc hook
//    (__sanitizer_install_malloc_and_free_hooks), which sees every allocation of the process;
//  - otherwise this static library interposes malloc/calloc/realloc/aligned allocation and forwards
//    to glibc's __libc_* entry points. operator new in libstdc++ calls malloc, so it is counted too.
// The counters are initial-exec TLS (no allocation on first access) and one relaxed atomic.
#include "lsps/alloc_probe.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>

namespace lsps::alloc_probe {
namespace {

__attribute__((tls_model("initial-exec"))) thread_local bool t_armed = false;
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_count = 0;
std::atomic<std::uint64_t> g_total{0};

inline void note_allocation() noexcept {
  if (t_armed) {
    ++t_count;
    g_total.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace

void arm_this_thread() noexcept {
  t_count = 0;
  t_armed = true;
}
void disarm_this_thread() noexcept { t_armed = false; }
std::uint64_t this_thread_count() noexcept { return t_count; }
std::uint64_t total_armed_count() noexcept { return g_total.load(std::memory_order_relaxed); }

}  // namespace lsps::alloc_probe

// Everything below is the counting hook itself: it runs inside malloc, on whichever thread
// allocates, never as part of the tick. It is here to catch allocations on the RT path, not to make
// any; only test programs and the lsps command link this library (rt's core never does).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
// Declared here: GCC ships the sanitizer runtimes but not their interface headers.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) { lsps::alloc_probe::note_allocation(); }
void on_free(const volatile void*) {}
// Registered before main() runs.
const int g_hook_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace

bool lsps::alloc_probe::installed() noexcept { return g_hook_installed != 0; }

#else

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  lsps::alloc_probe::note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  lsps::alloc_probe::note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  lsps::alloc_probe::note_allocation();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  lsps::alloc_probe::note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  lsps::alloc_probe::note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  lsps::alloc_probe::note_allocation();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}  // extern "C"

bool lsps::alloc_probe::installed() noexcept { return true; }

#endif
