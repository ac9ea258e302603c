/* Target services of the port images: semihosting output and exit, stack
 * painting and the instruction-count window markers. */
#ifndef LINDY_PORT_TARGET_H
#define LINDY_PORT_TARGET_H

#include <stdint.h>

void port_puts(const char *s);
void port_put_hex(uint32_t v, int digits);
void port_put_int(long v);
/** v in scientific notation with 3 decimals (reports only, not exact). */
void port_put_sci(double v);
__attribute__((noreturn)) void port_exit(int code);

/** Paints the free stack below the caller's frame with a pattern. */
void port_stack_paint(void);
/** Bytes between the top of the stack and the deepest overwritten word. */
uint32_t port_stack_used(void);
/** Current stack pointer. */
uint32_t port_sp(void);

/** Instruction-count window: the TCG plugin counts from the first to the second. */
void port_icount_start(void);
void port_icount_stop(void);

#endif
