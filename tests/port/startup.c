/* Reset and fault handling for the MPS2 test and footprint images: enables
 * the FPU, copies .data, clears .bss, paints the stack so that its
 * high-water mark can be read back, runs main and hands its return value to
 * the host as QEMU's exit status (semihosting). */
#include <stdint.h>

#include "port_target.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_floor, __stack_top;
int main(void);
void Reset_Handler(void);
void Fault_Handler(void);

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define SCB_CFSR (*(volatile uint32_t *)0xE000ED28u)
#define SCB_HFSR (*(volatile uint32_t *)0xE000ED2Cu)
#define SCB_BFAR (*(volatile uint32_t *)0xE000ED38u)

__attribute__((section(".vectors"), used)) static void (*const g_vectors[16])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top, Reset_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler,
    Fault_Handler,
};

/* Runs before any VFP instruction or stack-painted word exists, so it keeps to
 * integer code and paints with an asm loop below its own frame. */
__attribute__((noreturn, used)) void Reset_Handler(void)
{
    SCB_CPACR |= 0xFu << 20; /* CP10, CP11 full access: QEMU resets CPACR to 0 */
    __asm volatile("dsb\n\tisb" ::: "memory");
    uint32_t *src = &__data_load, *dst = &__data_start;
    while (dst < &__data_end) *dst++ = *src++;
    for (dst = &__bss_start; dst < &__bss_end; dst++) *dst = 0;
    port_stack_paint();
    port_exit(main());
}

/* Reports the fault status, the bus-fault address and the faulting PC (from
 * the exception frame on the main stack, above this handler's two pushed words), then exits 127. */
__attribute__((noreturn)) void Fault_Handler(void)
{
    const uint32_t *frame = (const uint32_t *)port_sp();
    port_puts("port: fault, CFSR 0x");
    port_put_hex(SCB_CFSR, 8);
    port_puts(" HFSR 0x");
    port_put_hex(SCB_HFSR, 8);
    port_puts(" BFAR 0x");
    port_put_hex(SCB_BFAR, 8);
    port_puts(" PC near 0x");
    port_put_hex(frame[2 + 6], 8);
    port_puts(" LR 0x");
    port_put_hex(frame[2 + 5], 8);
    port_puts("\n");
    port_exit(127);
}

/* newlib's libm reports domain errors through errno, and its own __errno
 * reaches errno through the 1 KB reentrancy structure of stdio. The core
 * reads no errno, so one word of storage is all the target needs. */
int *__errno(void);
int *__errno(void)
{
    static int e;
    return &e;
}
