/* Semihosting (BKPT 0xAB), the stack probe and the icount markers. */
#include "port_target.h"

extern uint32_t __stack_floor, __stack_top;

#define PAINT 0xC5AC5AC5u
#define SYS_WRITE0 0x04
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026

static int semihost(int op, const void *arg)
{
    register int r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void port_puts(const char *s) { semihost(SYS_WRITE0, s); }

void port_put_hex(uint32_t v, int digits)
{
    char b[9];
    for (int i = 0; i < digits && i < 8; i++) b[i] = "0123456789abcdef"[(v >> (4 * (digits - 1 - i))) & 0xF];
    b[digits < 8 ? digits : 8] = 0;
    port_puts(b);
}

void port_put_int(long v)
{
    char b[24];
    int i = 23;
    b[i] = 0;
    const int neg = v < 0;
    unsigned long u = neg ? 0ul - (unsigned long)v : (unsigned long)v;
    do {
        b[--i] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    if (neg) b[--i] = '-';
    port_puts(&b[i]);
}

void port_put_sci(double v)
{
    if (v != v) {
        port_puts("nan");
        return;
    }
    if (v < 0) {
        port_puts("-");
        v = -v;
    }
    if (v == 0) {
        port_puts("0");
        return;
    }
    if (v > 1e300) {
        port_puts("inf");
        return;
    }
    int e = 0;
    while (v >= 10) { v /= 10; e++; }
    while (v < 1) { v *= 10; e--; }
    long m = (long)(v * 1000 + 0.5);
    if (m >= 10000) { m /= 10; e++; }
    char b[8] = { (char)('0' + m / 1000), '.', (char)('0' + m / 100 % 10), (char)('0' + m / 10 % 10),
                  (char)('0' + m % 10), 'e', 0, 0 };
    port_puts(b);
    port_put_int(e);
}

void port_exit(int code)
{
    const uint32_t blk[2] = { ADP_STOPPED_APPLICATION_EXIT, (uint32_t)code };
    for (;;) semihost(SYS_EXIT_EXTENDED, blk);
}

__attribute__((naked)) uint32_t port_sp(void)
{
    __asm volatile("mov r0, sp\n\tbx lr");
}

/* An asm loop, so that painting does not itself write to the painted area. */
__attribute__((noinline)) void port_stack_paint(void)
{
    uint32_t *lo = &__stack_floor;
    __asm volatile("mov r2, sp\n\tsub r2, r2, #16\n"
                   "1:\n\tcmp %0, r2\n\tbhs 2f\n\tstr %1, [%0], #4\n\tb 1b\n2:\n"
                   : "+r"(lo)
                   : "r"(PAINT)
                   : "r2", "cc", "memory");
}

uint32_t port_stack_used(void)
{
    const uint32_t *p = &__stack_floor;
    while (p < &__stack_top && *p == PAINT) p++;
    return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)p);
}

__attribute__((noipa)) void port_icount_start(void) { __asm volatile("nop" ::: "memory"); }
__attribute__((noipa)) void port_icount_stop(void) { __asm volatile("nop\n\tnop" ::: "memory"); }
