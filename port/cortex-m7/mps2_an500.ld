/* The Cortex-M7 port's memory map: QEMU 7.2's mps2-an500 (hw/arm/mps2.c, the AN385/AN386/AN500
 * layout; `info mtree` of qemu-system-arm -M mps2-an500 shows the same):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MiB      : the code region (vector table at 0, VTOR = 0)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM 2&3, 4 MiB   : RAM (.data, .bss, the stack)
 *   0x60000000 .. 0x60ffffff  PSRAM, 16 MiB          : not used
 * There is deliberately NO heap region and no _sbrk: anything that allocates cannot link
 * (and check_no_heap.py rejects the ELF). */
ENTRY(Reset_Handler)

MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The main stack, at the top of RAM; the link fails if .data + .bss leave less than this. */
__stack_size = 64K;

SECTIONS
{
  .isr_vector : ALIGN(128)
  {
    KEEP(*(.isr_vector))
  } > CODE

  .text :
  {
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
  } > CODE

  .rodata : ALIGN(8)
  {
    *(.rodata .rodata.*)
  } > CODE

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > CODE

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE

  /* Static destructors never run (main returns into a semihosting exit). */
  /DISCARD/ : { *(.fini_array*) }

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > CODE
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit = .;
    . = ORIGIN(RAM) + LENGTH(RAM);
    __stack_top = .;
  } > RAM
  ASSERT(__stack_top - __stack_limit >= __stack_size, "RAM overflow: less than __stack_size left for the stack")
}
