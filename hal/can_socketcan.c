/* SocketCAN backend: AF_CAN/CAN_RAW, classic CAN 2.0 frames, opened the way
 * candump does it.
 *
 * - non-blocking socket, so the cycle never waits on the bus;
 * - CAN_RAW_ERR_FILTER = CAN_ERR_MASK: bus-off, error-passive, lost
 *   arbitration and controller overruns arrive as error frames;
 * - CAN_RAW_RECV_OWN_MSGS = 0 explicitly: other sockets on the host still see
 *   our frames (CAN_RAW_LOOPBACK stays on), we do not, as on a real bus;
 * - SO_RXQ_OVFL: the kernel's cumulative drop count rides along each frame;
 * - SO_TIMESTAMP: the kernel's receive time becomes t_us.
 *
 * A full transmit queue shows as EAGAIN (socket send buffer) or ENOBUFS
 * (driver queue, the common case on real controllers); both are counted and
 * returned, never fatal.
 */
#define _GNU_SOURCE
#include "can.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <unistd.h>

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

struct lindy_can_port {
    int fd;
    lindy_can_stats_t *st;
};

static int sc_fail(int fd, int code, char *err, size_t errsz, const char *fmt, const char *ifn, int e)
{
    if (fd >= 0) close(fd);
    snprintf(err, errsz, fmt, ifn, strerror(e));
    return code;
}

static int sc_open(struct lindy_can_port **out, const char *arg, lindy_can_stats_t *st, char *name, char *ifname,
                   char *err, size_t errsz)
{
    if (arg[0] == '\0' || strlen(arg) >= IFNAMSIZ) {
        snprintf(err, errsz, "socketcan:%s: interface name must be 1..%d characters (socketcan:vcan0)", arg,
                 IFNAMSIZ - 1);
        return LINDY_CAN_ESPEC;
    }
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        int e = errno;
        if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
            return sc_fail(-1, LINDY_CAN_ENOCAN, err, errsz,
                           "socketcan:%s: the kernel has no CAN support (socket(AF_CAN): %s); "
                           "use the 'loopback' bus instead",
                           arg, e);
        return sc_fail(-1, LINDY_CAN_EIO, err, errsz, "socketcan:%s: socket(AF_CAN): %s", arg, e);
    }
    unsigned idx = if_nametoindex(arg);
    if (idx == 0)
        return sc_fail(fd, LINDY_CAN_ENODEV, err, errsz,
                       "socketcan:%s: no such interface (%s); for a virtual bus: "
                       "ip link add dev vcan0 type vcan && ip link set up vcan0",
                       arg, errno);

    can_err_mask_t err_mask = CAN_ERR_MASK;
    int off = 0, on = 1;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
        return sc_fail(fd, LINDY_CAN_EIO, err, errsz, "socketcan:%s: CAN_RAW_ERR_FILTER: %s", arg, errno);
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof off) < 0)
        return sc_fail(fd, LINDY_CAN_EIO, err, errsz, "socketcan:%s: CAN_RAW_RECV_OWN_MSGS: %s", arg, errno);
    /* Optional: without these frames still flow, only drop counts and kernel
     * timestamps are missing (t_us then is the time of the read). */
    (void)setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
    (void)setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);
    int rcvbuf = LINDY_CAN_RCVBUF_BYTES;
    if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) < 0)
        (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    socklen_t len = sizeof rcvbuf;
    if (getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, &len) == 0) st->rcvbuf_bytes = (uint64_t)rcvbuf;

    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)idx;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        int e = errno;
        if (e == ENODEV)
            return sc_fail(fd, LINDY_CAN_ENODEV, err, errsz, "socketcan:%s: not a CAN interface (bind: %s)", arg, e);
        return sc_fail(fd, LINDY_CAN_EIO, err, errsz, "socketcan:%s: bind: %s", arg, e);
    }

    struct lindy_can_port *p = calloc(1, sizeof *p);
    if (p == NULL) return sc_fail(fd, LINDY_CAN_ENOMEM, err, errsz, "socketcan:%s: %s", arg, ENOMEM);
    p->fd = fd;
    p->st = st;
    snprintf(name, LINDY_CAN_NAME_MAX, "socketcan:%s", arg);
    snprintf(ifname, LINDY_CAN_NAME_MAX, "%s", arg);
    *out = p;
    return 0;
}

static int sc_send(struct lindy_can_port *p, const lindy_can_frame_t *f)
{
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id;
    cf.can_dlc = f->dlc;
    if (!(f->id & CAN_RTR_FLAG)) memcpy(cf.data, f->data, f->dlc);
    ssize_t n = write(p->fd, &cf, sizeof cf);
    if (n == (ssize_t)sizeof cf) return 0;
    p->st->last_errno = n < 0 ? errno : EMSGSIZE;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return LINDY_CAN_EAGAIN;
    if (n < 0 && errno == ENOBUFS) return LINDY_CAN_ENOBUFS;
    return LINDY_CAN_EIO;
}

static int sc_recv(struct lindy_can_port *p, lindy_can_frame_t *f)
{
    for (int skipped = 0; skipped < LINDY_CAN_RECV_SKIP_MAX; skipped++) {
        struct can_frame cf;
        size_t n;
        int trunc;
        int64_t t_us;
        const int r = lindy_can_recv_dgram(p->fd, &cf, sizeof cf, p->st, &n, &trunc, &t_us);
        if (r == 1) continue;
        if (r < 0) return r;
        /* CAN FD frames are not enabled on this socket; anything but a
         * classic frame is a kernel surprise, counted and skipped. */
        if (n != sizeof cf || trunc) {
            p->st->rx_malformed++;
            p->st->rx_bad_size++;
            continue;
        }
        const lindy_can_frame_t g = { .id = cf.can_id, .dlc = cf.can_dlc };
        if (cf.can_dlc > CAN_MAX_DLEN || lindy_can_frame_check(&g) != 0) {
            p->st->rx_malformed++;
            p->st->rx_bad_frame++;
            continue;
        }
        f->id = cf.can_id;
        f->dlc = cf.can_dlc;
        memcpy(f->data, cf.data, sizeof f->data);
        f->t_us = t_us;
        return 0;
    }
    return LINDY_CAN_EAGAIN;
}

static int sc_fd(const struct lindy_can_port *p) { return p->fd; }

static void sc_close(struct lindy_can_port *p)
{
    if (p == NULL) return;
    close(p->fd);
    free(p);
}

const lindy_can_ops_t lindy_can_socketcan_ops = {
    .prefix = "socketcan",
    .open = sc_open,
    .send = sc_send,
    .recv = sc_recv,
    .fd = sc_fd,
    .close = sc_close,
};
