/* Linker script for QEMU mps2-an386 (Cortex-M4F). The code SSRAM's last MB is left to the
   blob and replay input that the host loads with -device loader (board.hpp). No heap: there is
   no heap region and no _sbrk, so anything needing malloc fails to link. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH  (rx)  : ORIGIN = 0x00000000, LENGTH = 3M
  BLOB   (r)   : ORIGIN = 0x00300000, LENGTH = 512K
  REPLAY (r)   : ORIGIN = 0x00380000, LENGTH = 512K
  RAM    (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 64K;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .init_array : {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data : {
    . = ALIGN(4);
    __data_start = .;
    *(.data*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load_start = LOADADDR(.data);

  .bss (NOLOAD) : {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  ASSERT(__bss_end + STACK_SIZE <= __stack_top, "RAM overflow: .data + .bss + stack exceed 4 MB")

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
