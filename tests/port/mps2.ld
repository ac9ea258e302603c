/* One layout for the MPS2 boards used here (AN500 Cortex-M7, AN386 Cortex-M4):
 * code and constants in SSRAM1 at 0x0 (the flash of a real part), data, bss
 * and the stack in SSRAM2/3 at 0x20000000. Separate .text, .rodata, .data
 * and .bss output sections keep the footprint report per kind. */
ENTRY(Reset_Handler)

__stack_size = DEFINED(__stack_size) ? __stack_size : 0x4000;

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
        KEEP(*(.init)) KEEP(*(.fini))
    } > FLASH
    .rodata : ALIGN(8) {
        *(.rodata .rodata.*)
        . = ALIGN(4);
        __init_array_start = .; KEEP(*(.init_array*)) __init_array_end = .;
    } > FLASH
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH
    __data_load = LOADADDR(.data);
    .data : ALIGN(8) {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(8);
        __data_end = .;
    } > RAM AT > FLASH
    .bss (NOLOAD) : ALIGN(8) {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        __bss_end = .;
        end = .;
    } > RAM
    .stack (NOLOAD) : ALIGN(8) {
        __stack_floor = .;
        . = . + __stack_size;
        __stack_top = .;
    } > RAM
    /DISCARD/ : { *(.ARM.attributes.discard) }
}
