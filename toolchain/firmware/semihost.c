/* Semihosting (see semihost.h). On M-profile cores the call is "bkpt 0xAB" with the operation in r0
   and the argument (or a pointer to the argument block) in r1. */
#include "semihost.h"

enum {
  kSysWrite0 = 0x04,
  kSysExitExtended = 0x20,
  kAdpStoppedApplicationExit = 0x20026,
};

static int semihost_call(int operation, const void* argument) {
  register int r0 __asm__("r0") = operation;
  register const void* r1 __asm__("r1") = argument;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void lsps_fw_semihost_write0(const char* text) { (void)semihost_call(kSysWrite0, text); }

void lsps_fw_semihost_exit(int code) {
  const int block[2] = {kAdpStoppedApplicationExit, code};
  (void)semihost_call(kSysExitExtended, block);
  for (;;) {
  }
}
