/* The budget image: exactly the goal's 32 KiB of flash and 16 KiB of RAM, so the link itself fails
   if code + constants exceed 32 KiB or data + bss + the stack reserve exceed 16 KiB. The mps2-an500
   board has more (4 MiB each); the image uses only the front of each. The learner's side of the
   example (policy M, W, σ² and the sampler: on a robot, the robot computer's) has its own region. */
MEMORY
{
  FLASH       (rx)  : ORIGIN = 0x00000000, LENGTH = 32K
  RAM         (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
  LEARNER_RAM (rwx) : ORIGIN = 0x20004000, LENGTH = 16K
}
INCLUDE sections.ld
