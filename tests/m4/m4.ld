/* Bare-metal image of the firmware and tests/m4/m4_harness.c for the emulated
 * Cortex-M4F (tools/m4-estimate). Code and constants in flash, data, bss and the
 * stack in RAM, at the addresses of an STM32F4 (168 MHz, 1 MiB flash, 128 KiB RAM).
 * There is no startup code: the emulator loads .data at its RAM address itself, zeroes
 * .bss, writes the inputs into the harness_* buffers and calls one harness_* function.
 * .data has its flash copy (AT> FLASH) so the image size is what a controller ships. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
}

/* No reset vector: the entries are what the emulator calls. */
ENTRY(harness_fk)

SECTIONS
{
    .text :
    {
        KEEP(*(.text.harness_*))
        *(.text .text.*)
        KEEP(*(.rodata.harness_*))
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    /* Exception-unwinding tables newlib's objects may carry; never used here. */
    .ARM.exidx : { *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*) } > FLASH

    .data :
    {
        . = ALIGN(4);
        *(.data .data.*)
        . = ALIGN(4);
    } > RAM AT> FLASH

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        __bss_start = .;
        KEEP(*(.bss.harness_*))
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    /* The emulator paints this region to measure the deepest stack use. */
    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        __stack_bottom = .;
        . += 16K;
        __stack_top = .;
    } > RAM
}
