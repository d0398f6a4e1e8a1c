/* 64-bit atomic load and store for a single-core Cortex-M7. ARMv7-M has no 64-bit exclusive
   access (no LDREXD/STREXD), so GCC lowers rt::SpscQueue's std::atomic<std::uint64_t> indices to
   calls into libatomic, which arm-none-eabi does not ship. On one core with no other bus master
   touching these words, masking interrupts around the two 32-bit accesses makes them indivisible;
   the dmb on each side gives the acquire/release ordering the queue relies on. Bounded: a few
   cycles with interrupts masked. */
#include <stdint.h>

static inline uint32_t mask_interrupts(void) {
  uint32_t primask;
  __asm__ volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}

static inline void restore_interrupts(uint32_t primask) {
  __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
}

uint64_t __atomic_load_8(const volatile void* ptr, int memorder) {
  (void)memorder;
  const uint32_t primask = mask_interrupts();
  const uint64_t value = *(const volatile uint64_t*)ptr;
  __asm__ volatile("dmb" ::: "memory");
  restore_interrupts(primask);
  return value;
}

void __atomic_store_8(volatile void* ptr, uint64_t value, int memorder) {
  (void)memorder;
  const uint32_t primask = mask_interrupts();
  __asm__ volatile("dmb" ::: "memory");
  *(volatile uint64_t*)ptr = value;
  __asm__ volatile("dmb" ::: "memory");
  restore_interrupts(primask);
}
