/* Section layout of the firmware images (the MEMORY regions come from memory_*.ld).
   FLASH: vector table, code, constants, C++ init arrays, the initial values of .data.
   LEARNER_RAM: the learner's side of the example (see scenario.hpp), kept out of RAM's budget.
   RAM:   .data, .bss, then (free / newlib heap), and the stack at the very top, growing down.
   __stack_reserve is what the image promises to fit its deepest call chain into; startup.c paints
   it and main() reports the high-water mark, failing the run if it is ever exceeded. */
ENTRY(Reset_Handler)

__stack_reserve = DEFINED(__stack_reserve) ? __stack_reserve : 2K;

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
    __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
    __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
    __fini_array_start = .; KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) __fini_array_end = .;
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: none are needed with -fno-exceptions, but libgcc may still emit index entries. */
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  /* The learner's side of the example (policy, sampler state), outside the executor's RAM. */
  .learner (NOLOAD) : ALIGN(8)
  {
    __learner_start = .;
    *(.bss.lsps_learner)
    . = ALIGN(8);
    __learner_end = .;
  } > LEARNER_RAM

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.*) *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM
  end = .;      /* newlib's sbrk starts the heap here */
  __end__ = .;

  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = __stack_top - __stack_reserve;
  ASSERT(__bss_end <= __stack_limit, "data + bss + the stack reserve do not fit the RAM region")
  ASSERT(__stack_top % 8 == 0, "the stack must be 8-byte aligned (AAPCS)")
}
