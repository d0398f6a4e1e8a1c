/* Start-up code of the Cortex-M7 images (no OS, no newlib crt0): the vector table, then
   Reset_Handler: enable the FPU (before any floating-point instruction: the C code after it may use
   the FPU registers), copy .data from flash, zero .bss, paint the stack reserve (to measure the
   high-water mark), run the C++ constructors, main(), and end the run with main's return value as
   the semihosting exit code (qemu's exit code). A fault ends the run with code 127. */
#include <stdint.h>

#include "semihost.h"

#ifdef LSPS_FW_RDIMON
#include <stdlib.h>
extern void initialise_monitor_handles(void);
#endif

extern uint32_t __data_start[], __data_end[], __data_load[], __bss_start[], __bss_end[];
extern uint32_t __stack_top[], __stack_limit[], __learner_start[], __learner_end[];
extern void (*__preinit_array_start[])(void), (*__preinit_array_end[])(void);
extern void (*__init_array_start[])(void), (*__init_array_end[])(void);
extern int main(void);

#define LSPS_FW_STACK_PAINT 0x5ac0ffeeu

void Reset_Handler(void) __attribute__((naked, noreturn));
void lsps_fw_reset_continue(void) __attribute__((noreturn, used));
void lsps_fw_fault_handler(void) __attribute__((noreturn));

void lsps_fw_fault_handler(void) { lsps_fw_semihost_exit(127); }

typedef void (*vector_t)(void);
__attribute__((section(".vectors"), used)) const vector_t lsps_fw_vectors[16] = {
    (vector_t)__stack_top,  /* initial main stack pointer */
    Reset_Handler,
    lsps_fw_fault_handler,  /* NMI */
    lsps_fw_fault_handler,  /* HardFault */
    lsps_fw_fault_handler,  /* MemManage */
    lsps_fw_fault_handler,  /* BusFault */
    lsps_fw_fault_handler,  /* UsageFault */
    0, 0, 0, 0,
    lsps_fw_fault_handler,  /* SVCall */
    lsps_fw_fault_handler,  /* DebugMonitor */
    0,
    lsps_fw_fault_handler,  /* PendSV */
    lsps_fw_fault_handler,  /* SysTick */
};

/* CPACR (0xE000ED88): full access to CP10 and CP11, the FPU. Written in assembly so that no
   compiler-generated code can touch a floating-point register first. */
void Reset_Handler(void) {
  __asm__ volatile(
      "movw r0, #0xED88\n"
      "movt r0, #0xE000\n"
      "ldr  r1, [r0]\n"
      "orr  r1, r1, #(0xF << 20)\n"
      "str  r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b    lsps_fw_reset_continue\n");
}

void lsps_fw_reset_continue(void) {
  volatile uint32_t* dst = __data_start;
  const volatile uint32_t* src = __data_load;
  while (dst < __data_end) *dst++ = *src++;
  for (dst = __bss_start; dst < __bss_end; ++dst) *dst = 0;
  for (dst = __learner_start; dst < __learner_end; ++dst) *dst = 0;

  /* Paint the stack reserve below this function's frame (64 bytes of headroom). */
  uintptr_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (dst = __stack_limit; (uintptr_t)dst < sp - 64; ++dst) *dst = LSPS_FW_STACK_PAINT;

#ifdef LSPS_FW_RDIMON
  initialise_monitor_handles();
#endif
  for (void (**f)(void) = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();

  const int code = main();
#ifdef LSPS_FW_RDIMON
  exit(code); /* flushes stdio, then librdimon's _exit: SYS_EXIT_EXTENDED */
#else
  lsps_fw_semihost_exit(code);
#endif
}

#ifdef LSPS_FW_RDIMON
/* newlib's exit() runs __libc_fini_array, which calls _fini (crti.o's, left out by -nostartfiles). */
void _init(void) {}
void _fini(void) {}
#endif

/* Deepest stack use so far: from the top down to the lowest word that is no longer paint. */
uint32_t lsps_fw_stack_used_bytes(void) {
  const uint32_t* p = __stack_limit;
  while (p < __stack_top && *p == LSPS_FW_STACK_PAINT) ++p;
  return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)p);
}

uint32_t lsps_fw_stack_reserve_bytes(void) {
  return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)__stack_limit);
}
