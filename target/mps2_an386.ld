/* Linker script of the PIL firmware on QEMU's mps2-an386 (Cortex-M4F). Code at 0x0, data at
 * 0x20000000 as on the board; the regions are sized like an STM32F407 (1 MiB flash, 128 KiB of
 * main SRAM: the 168 MHz M4F the issue budgets for), so a node that would not fit that part does
 * not link. The stack is a fixed block at the top of RAM (no heap: nothing may call malloc, see
 * target/CMakeLists.txt). */
ENTRY(emb_reset_handler)

MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
}

_stack_size = 0x4000; /* 16 KiB; the measured depth is reported by target/pil_main.cpp */

SECTIONS
{
  .text :
  {
    KEEP(*(.isr_vector))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    KEEP(*(.init))
    KEEP(*(.fini))
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  . = ALIGN(8);
  _data_load = .;
  .data : AT(_data_load)
  {
    . = ALIGN(8);
    _data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    _data_end = .;
  } > RAM

  .bss (NOLOAD) :
  {
    . = ALIGN(8);
    _bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    _bss_end = .;
  } > RAM

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    _stack_bottom = .;
    . = . + _stack_size;
    _stack_top = .;
  } > RAM

  /* newlib's nosys stubs name these; nothing here may grow a heap into them. */
  end = _bss_end;
  _end = _bss_end;
}
