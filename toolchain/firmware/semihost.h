/* Arm semihosting calls (the debugger / qemu side does the I/O), without newlib: what the budget
   image uses instead of librdimon, so no printf, no file table and no heap come with it. */
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

/* SYS_WRITE0: writes a NUL-terminated string to the host's console. */
void lsps_fw_semihost_write0(const char* text);
/* SYS_EXIT_EXTENDED: ends the program; qemu exits with `code`. */
__attribute__((noreturn)) void lsps_fw_semihost_exit(int code);

#ifdef __cplusplus
}
#endif
