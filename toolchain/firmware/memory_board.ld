/* The demo image with newlib's printf: the whole mps2-an500 memory (ZBT SSRAM1 for code at
   0x00000000, SSRAM2/3 for data at 0x20000000, 4 MiB each); newlib's heap lies between the end of
   .bss and the stack. */
MEMORY
{
  FLASH       (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  LEARNER_RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
  RAM         (rwx) : ORIGIN = 0x20010000, LENGTH = 4M - 64K
}
INCLUDE sections.ld
