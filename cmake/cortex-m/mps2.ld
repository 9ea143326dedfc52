/* Memory map of Arm's MPS2 boards as QEMU models them (mps2-an386: Cortex-M4F; mps2-an500: Cortex-M7):
 * 4 MiB of SSRAM at 0 for code and constants, 4 MiB of SSRAM at 0x20000000: 3 MiB for data, bss and the
 * newlib heap, the top 1 MiB for the stack. QEMU's -kernel loads every segment at its address, so .data
 * needs no copy. */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  DATA (rw)  : ORIGIN = 0x20000000, LENGTH = 3M
  STACK (rw) : ORIGIN = 0x20300000, LENGTH = 1M
}
ENTRY(ltc_reset_handler)
SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > CODE
  .text : {
    *(.text*)
    KEEP(*(.init)) KEEP(*(.fini))
    *(.rodata*)
    . = ALIGN(8);
  } > CODE
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx*) __exidx_end = .; } > CODE
  .preinit_array : { PROVIDE_HIDDEN(__preinit_array_start = .); KEEP(*(.preinit_array*)) PROVIDE_HIDDEN(__preinit_array_end = .); } > CODE
  .init_array : { PROVIDE_HIDDEN(__init_array_start = .); KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array*)) PROVIDE_HIDDEN(__init_array_end = .); } > CODE
  .fini_array : { PROVIDE_HIDDEN(__fini_array_start = .); KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array*)) PROVIDE_HIDDEN(__fini_array_end = .); } > CODE
  .data : { . = ALIGN(8); *(.data*) . = ALIGN(8); } > DATA
  .bss (NOLOAD) : { . = ALIGN(8); __bss_start__ = .; *(.bss*) *(COMMON) . = ALIGN(8); __bss_end__ = .; } > DATA
  . = ALIGN(8);
  end = .;
  __end__ = .;
  __heap_limit = ORIGIN(DATA) + LENGTH(DATA);
  __stack = ORIGIN(STACK) + LENGTH(STACK);
  __StackTop = __stack;
}
