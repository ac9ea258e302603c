/* Helpers the tests of hal/can*.c share: a loopback bus of this run's own, bounded waits, frames.
 *
 * Every run uses its own port (20000 + pid % 30000) so parallel runs do not
 * hear each other. Every wait is bounded: a host whose loopback multicast does
 * not deliver fails with a message saying so instead of hanging. Include it
 * after #define _GNU_SOURCE.
 */
#ifndef LINDY_TEST_CAN_UTIL_H
#define LINDY_TEST_CAN_UTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "../../hal/can.h"

#define WAIT_MS 1000   /* longest wait for a frame that was sent locally */
#define CAN_AF 29      /* AF_CAN, without pulling in linux/can.h */

static unsigned g_port;
static char g_spec[64];

/* The loopback spec on this run's own port. */
static inline void can_spec_init(void)
{
    g_port = 20000 + (unsigned)getpid() % 30000;
    snprintf(g_spec, sizeof g_spec, "loopback:%s:%u", LINDY_CAN_LOOPBACK_GROUP, g_port);
}

static inline int64_t now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static inline lindy_can_t *open_node(void)
{
    char info[256];
    lindy_can_t *bus = NULL;
    int rc = lindy_can_open(&bus, g_spec, info, sizeof info);
    if (rc != 0) fail_msg("lindy_can_open(%s) = %d: %s", g_spec, rc, info);
    return bus;
}

static inline void send_ok(lindy_can_t *bus, const lindy_can_frame_t *f, int rc, const char *what)
{
    if (rc == 0) return;
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    fail_msg("%s: lindy_can_send(id 0x%x) = %d (%s, errno %d: %s) on %s", what, f->id, rc, lindy_can_strerror(rc),
             st.last_errno, strerror(st.last_errno), g_spec);
}

/* Next frame within WAIT_MS, or a failure; hint (may be "") follows the bus's name in it. */
static inline void recv_wait_hint(lindy_can_t *bus, lindy_can_frame_t *f, const char *what, const char *hint)
{
    int64_t deadline = now_us() + WAIT_MS * 1000;
    for (;;) {
        int rc = lindy_can_recv(bus, f);
        if (rc == 0) return;
        if (rc != LINDY_CAN_EAGAIN) fail_msg("%s: lindy_can_recv = %d (%s)", what, rc, lindy_can_strerror(rc));
        int64_t left = deadline - now_us();
        if (left <= 0) fail_msg("%s: no frame within %d ms on %s%s", what, WAIT_MS, lindy_can_name(bus), hint);
        struct pollfd pfd = {.fd = lindy_can_fd(bus), .events = POLLIN};
        poll(&pfd, 1, (int)(left / 1000) + 1);
    }
}

/* After every expected frame: nothing else pending, checked after a short
 * settle so that late duplicates would show. */
static inline void expect_empty(lindy_can_t *bus, const char *what)
{
    struct pollfd pfd = {.fd = lindy_can_fd(bus), .events = POLLIN};
    poll(&pfd, 1, 20);
    lindy_can_frame_t f;
    int rc = lindy_can_recv(bus, &f);
    if (rc != LINDY_CAN_EAGAIN) fail_msg("%s: unexpected frame or error (rc %d, id 0x%x)", what, rc, f.id);
}

static inline lindy_can_frame_t mk(uint32_t id, uint8_t dlc, uint32_t payload)
{
    lindy_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    for (int i = 0; i < 8; i++) f.data[i] = (uint8_t)(payload >> (8 * (i % 4)));
    return f;
}

static inline int host_has_vcan0(void)
{
    int s = socket(CAN_AF, SOCK_RAW, 1);
    if (s < 0) return 0;
    close(s);
    return if_nametoindex("vcan0") != 0;
}

#endif
