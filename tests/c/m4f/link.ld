/* QEMU mps2-an386: code, data and heap in SSRAM1 (4 MB at 0, RAM on this board, so the
   loaded .data needs no copy), stack at the top of the first MB of SSRAM2. */
MEMORY
{
  SSRAM1 (rwx) : ORIGIN = 0x00000000, LENGTH = 4M
  SSRAM2 (rw)  : ORIGIN = 0x20000000, LENGTH = 1M
}
ENTRY(reset_handler)
__stack_top = ORIGIN(SSRAM2) + LENGTH(SSRAM2);
__stack = __stack_top;
SECTIONS
{
  .text : {
    KEEP(*(.isr_vector))
    *(.text*)
    KEEP(*(.init)) KEEP(*(.fini))
    *(.rodata*)
    . = ALIGN(4);
    __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
    __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
    __fini_array_start = .; KEEP(*(.fini_array)) __fini_array_end = .;
  } > SSRAM1
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > SSRAM1
  .data : { . = ALIGN(8); *(.data*) . = ALIGN(8); } > SSRAM1
  .bss (NOLOAD) : { . = ALIGN(8); __bss_start__ = .; __bss_start = .; *(.bss*) *(COMMON) . = ALIGN(8); __bss_end__ = .; _bss_end__ = .; } > SSRAM1
  . = ALIGN(8);
  end = .; _end = .; __end__ = .;
  __heap_limit = ORIGIN(SSRAM1) + LENGTH(SSRAM1);
}
