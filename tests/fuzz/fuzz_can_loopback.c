/* libFuzzer harness: the CAN loopback datagram decoder
 * (lindy_can_loopback_decode, hal/can.h: the receive path of
 * hal/can_loopback.c), and the cansend-notation reader that the CAN tools
 * take frames in (lindy_can_frame_parse).
 *
 * Byte 0 picks the reader and the MSG_TRUNC flag. A decoded frame must pass
 * lindy_can_frame_check() and survive format -> parse unchanged, the way
 * lindy-candump prints what it receives and a log is read back; a parsed
 * text frame must do the same.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "can.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The receiving node's sender id; a datagram carrying it is the node's own. */
static const uint8_t k_self[8] = { 0x10, 0x32, 0x54, 0x76, 0x98, 0xBA, 0xDC, 0xFE };

static void roundtrip(const lindy_can_frame_t *f)
{
    if (lindy_can_frame_check(f) != 0) abort();
    char s[LINDY_CAN_FRAME_STR_MAX];
    if (lindy_can_frame_format(s, sizeof s, f) < 0) abort();
    lindy_can_frame_t g;
    if (lindy_can_frame_parse(&g, s) != 0) abort();
    if (g.id != f->id || g.dlc != f->dlc) abort();
    if (!(f->id & LINDY_CAN_RTR_FLAG) && memcmp(g.data, f->data, f->dlc) != 0) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1) return 0;
    const uint8_t mode = data[0];
    data++;
    size--;
    lindy_can_frame_t f;
    memset(&f, 0, sizeof f);
    if ((mode & 3u) != 3u) {
        /* the datagram as recvmsg leaves it: its own heap block, so that a read past n shows */
        uint8_t *d = malloc(size ? size : 1);
        if (d == NULL) abort();
        memcpy(d, data, size);
        if (lindy_can_loopback_decode(k_self, d, size, (mode & 3u) == 2u, &f) == 0) roundtrip(&f);
        free(d);
        return 0;
    }
    if (size > 256) return 0;
    char s[257];
    memcpy(s, data, size);
    s[size] = '\0';
    if (lindy_can_frame_parse(&f, s) == 0) roundtrip(&f);
    return 0;
}
