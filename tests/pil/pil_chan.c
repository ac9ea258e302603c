/* Semihosting (BKPT 0xAB, ARM's "Semihosting for AArch32 and AArch64") calls
 * of the PIL channel; see pil_chan.h. QEMU answers each one with one host
 * read(2) or write(2) on the file, so a read returns what the pipe holds and
 * is repeated until the message is complete. */
#include "pil_chan.h"

#include <string.h>

#include "pil_wire.h"

#define SYS_OPEN 0x01
#define SYS_WRITE 0x05
#define SYS_READ 0x06
#define SYS_GET_CMDLINE 0x15
#define MODE_RB 1 /* fopen "rb" */
#define MODE_WB 5 /* fopen "wb" */

static int g_in = -1, g_out = -1;

static int semihost(int op, void *arg)
{
    register int r0 __asm("r0") = op;
    register void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static int sh_open(const char *path, int mode)
{
    uint32_t a[3] = { (uint32_t)(uintptr_t)path, (uint32_t)mode, (uint32_t)strlen(path) };
    return semihost(SYS_OPEN, a);
}

int pil_chan_open(void)
{
    g_in = sh_open(PIL_WIRE_PATH_IN, MODE_RB);
    g_out = sh_open(PIL_WIRE_PATH_OUT, MODE_WB);
    return g_in < 0 || g_out < 0 ? -1 : 0;
}

int pil_chan_read(uint8_t *buf, size_t n)
{
    if (g_in < 0) return -1;
    while (n > 0) {
        uint32_t a[3] = { (uint32_t)g_in, (uint32_t)(uintptr_t)buf, (uint32_t)n };
        /* SYS_READ returns the bytes not read: n at end of file, -1 on an error */
        const int left = semihost(SYS_READ, a);
        if (left < 0 || (size_t)left >= n) return -1;
        buf += n - (size_t)left;
        n = (size_t)left;
    }
    return 0;
}

int pil_chan_write(const uint8_t *buf, size_t n)
{
    if (g_out < 0) return -1;
    while (n > 0) {
        uint32_t a[3] = { (uint32_t)g_out, (uint32_t)(uintptr_t)buf, (uint32_t)n };
        const int left = semihost(SYS_WRITE, a);
        if (left < 0 || (size_t)left >= n) return -1;
        buf += n - (size_t)left;
        n = (size_t)left;
    }
    return 0;
}

int pil_chan_cmdline(char *buf, size_t size)
{
    if (size < 2) return -1;
    uint32_t a[2] = { (uint32_t)(uintptr_t)buf, (uint32_t)(size - 1) };
    buf[0] = 0;
    if (semihost(SYS_GET_CMDLINE, a) != 0) return -1;
    buf[size - 1] = 0;
    return 0;
}
