/* CAN driver wrapper: spec parsing, argument and frame checks, counters, and
 * the cansend/candump text notation. Backends sit behind lindy_can_ops_t. */
#define _GNU_SOURCE
#include "can.h"

#include <errno.h>
#include <net/if.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#ifndef AF_CAN
#define AF_CAN 29
#endif
#define LINDY_CAN_RAW_PROTO 1 /* CAN_RAW; linux/can.h stays in the SocketCAN backend */

struct lindy_can {
    const lindy_can_ops_t *ops;
    struct lindy_can_port *port;
    lindy_can_stats_t stats;
    char name[LINDY_CAN_NAME_MAX];
    char ifname[LINDY_CAN_NAME_MAX];
};

static const lindy_can_ops_t *const backends[] = {&lindy_can_socketcan_ops, &lindy_can_loopback_ops};

static void msg(char *buf, size_t size, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void msg(char *buf, size_t size, const char *fmt, ...)
{
    if (buf == NULL || size == 0) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, size, fmt, ap);
    va_end(ap);
}

const char *lindy_can_strerror(int code)
{
    switch (code) {
    case LINDY_CAN_OK: return "ok";
    case LINDY_CAN_EARG: return "invalid argument";
    case LINDY_CAN_ENOSYS: return "operation not supported by this transport";
    case LINDY_CAN_EAGAIN: return "would block";
    case LINDY_CAN_ENOBUFS: return "no kernel buffer space";
    case LINDY_CAN_ESPEC: return "bad bus spec";
    case LINDY_CAN_ENOCAN: return "kernel has no CAN support";
    case LINDY_CAN_ENODEV: return "no such CAN interface";
    case LINDY_CAN_EIO: return "I/O error";
    case LINDY_CAN_EFRAME: return "invalid CAN frame";
    case LINDY_CAN_ENOMEM: return "out of memory";
    case LINDY_CAN_EPARSE: return "bad frame notation";
    case LINDY_CAN_ESPACE: return "buffer too small";
    default: return "unknown error";
    }
}

//---------------------------------------------------------------- open / auto

/* AF_CAN usable and vcan0 present: both must hold for auto to pick SocketCAN. */
static int auto_probe(char *why, size_t whysz)
{
    int s = socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, LINDY_CAN_RAW_PROTO);
    if (s < 0) {
        msg(why, whysz, "kernel has no CAN support (socket(AF_CAN): %s)", strerror(errno));
        return 0;
    }
    close(s);
    if (if_nametoindex("vcan0") == 0) {
        msg(why, whysz, "no vcan0 interface");
        return 0;
    }
    msg(why, whysz, "AF_CAN works and vcan0 exists");
    return 1;
}

static const lindy_can_ops_t *find_backend(const char *spec, const char **arg)
{
    for (size_t i = 0; i < sizeof backends / sizeof backends[0]; i++) {
        size_t n = strlen(backends[i]->prefix);
        if (strncmp(spec, backends[i]->prefix, n) != 0) continue;
        if (spec[n] == '\0') {
            *arg = spec + n;
            return backends[i];
        }
        if (spec[n] == ':') {
            *arg = spec + n + 1;
            return backends[i];
        }
    }
    return NULL;
}

int lindy_can_open(lindy_can_t **out, const char *spec, char *info, size_t infosz)
{
    if (out == NULL || spec == NULL) {
        msg(info, infosz, "lindy_can_open: NULL argument");
        return LINDY_CAN_EARG;
    }
    *out = NULL;
    char why[160] = "";
    int is_auto = strcmp(spec, "auto") == 0;
    if (is_auto) spec = auto_probe(why, sizeof why) ? "socketcan:vcan0" : "loopback";

    const char *arg = NULL;
    const lindy_can_ops_t *ops = find_backend(spec, &arg);
    if (ops == NULL) {
        msg(info, infosz, "unknown CAN bus '%s' (expected socketcan:IF, loopback[:GROUP:PORT] or auto)", spec);
        return LINDY_CAN_ESPEC;
    }
    if (arg[0] == '\0' && arg > spec && arg[-1] == ':') {
        msg(info, infosz, "'%s': nothing after ':' (socketcan:IF, loopback:GROUP:PORT)", spec);
        return LINDY_CAN_ESPEC;
    }
    if (ops->open == NULL) {
        msg(info, infosz, "%s: transport cannot be opened", ops->prefix);
        return LINDY_CAN_ENOSYS;
    }
    lindy_can_t *bus = calloc(1, sizeof *bus);
    if (bus == NULL) {
        msg(info, infosz, "%s: out of memory", spec);
        return LINDY_CAN_ENOMEM;
    }
    bus->ops = ops;
    char err[256] = "";
    int rc = ops->open(&bus->port, arg, &bus->stats, bus->name, bus->ifname, err, sizeof err);
    if (rc != 0) {
        if (is_auto)
            msg(info, infosz, "auto: %s (%s)", err, why);
        else
            msg(info, infosz, "%s", err);
        free(bus);
        return rc;
    }
    bus->name[LINDY_CAN_NAME_MAX - 1] = '\0';
    bus->ifname[LINDY_CAN_NAME_MAX - 1] = '\0';
    if (is_auto)
        msg(info, infosz, "auto: %s (%s)", bus->name, why);
    else
        msg(info, infosz, "%s", bus->name);
    *out = bus;
    return 0;
}

void lindy_can_close(lindy_can_t *bus)
{
    if (bus == NULL) return;
    if (bus->ops->close != NULL) bus->ops->close(bus->port);
    free(bus);
}

//---------------------------------------------------------------- cyclic path

int lindy_can_frame_check(const lindy_can_frame_t *f)
{
    if (f == NULL) return LINDY_CAN_EARG;
    if (f->dlc > LINDY_CAN_MAX_DLC) return LINDY_CAN_EFRAME;
    uint32_t id = f->id;
    /* Error frames carry only class bits; EFF and RTR make no sense on them. */
    uint32_t allowed = LINDY_CAN_RTR_FLAG | LINDY_CAN_SFF_MASK;
    if (id & LINDY_CAN_ERR_FLAG)
        allowed = LINDY_CAN_ERR_FLAG | LINDY_CAN_ERR_MASK;
    else if (id & LINDY_CAN_EFF_FLAG)
        allowed = LINDY_CAN_EFF_FLAG | LINDY_CAN_RTR_FLAG | LINDY_CAN_EFF_MASK;
    return (id & ~allowed) ? LINDY_CAN_EFRAME : 0;
}

int lindy_can_send(lindy_can_t *bus, const lindy_can_frame_t *f)
{
    if (bus == NULL || f == NULL) return LINDY_CAN_EARG;
    int rc = lindy_can_frame_check(f);
    if (rc != 0) return rc;
    if (bus->ops->send == NULL) return LINDY_CAN_ENOSYS;
    rc = bus->ops->send(bus->port, f);
    switch (rc) {
    case 0: bus->stats.tx++; break;
    case LINDY_CAN_EAGAIN: bus->stats.tx_full++; break;
    case LINDY_CAN_ENOBUFS: bus->stats.tx_nobufs++; break;
    default: bus->stats.tx_errors++; break;
    }
    return rc;
}

int lindy_can_recv(lindy_can_t *bus, lindy_can_frame_t *f)
{
    if (bus == NULL || f == NULL) return LINDY_CAN_EARG;
    if (bus->ops->recv == NULL) return LINDY_CAN_ENOSYS;
    int rc = bus->ops->recv(bus->port, f);
    if (rc == 0) {
        bus->stats.rx++;
        if (f->id & LINDY_CAN_ERR_FLAG) bus->stats.rx_err_frames++;
    } else if (rc != LINDY_CAN_EAGAIN) {
        bus->stats.rx_errors++;
    }
    return rc;
}

int lindy_can_fd(const lindy_can_t *bus)
{
    if (bus == NULL) return LINDY_CAN_EARG;
    if (bus->ops->fd == NULL) return LINDY_CAN_ENOSYS;
    return bus->ops->fd(bus->port);
}

int lindy_can_stats(const lindy_can_t *bus, lindy_can_stats_t *st)
{
    if (bus == NULL || st == NULL) return LINDY_CAN_EARG;
    *st = bus->stats;
    return 0;
}

const char *lindy_can_name(const lindy_can_t *bus) { return bus != NULL ? bus->name : ""; }
const char *lindy_can_ifname(const lindy_can_t *bus) { return bus != NULL ? bus->ifname : ""; }

int64_t lindy_can_rx_time_us(int64_t tv_sec, int64_t tv_usec)
{
    struct timespec mono, real;
    clock_gettime(CLOCK_MONOTONIC, &mono);
    int64_t now_mono = (int64_t)mono.tv_sec * 1000000 + mono.tv_nsec / 1000;
    if (tv_sec == 0 && tv_usec == 0) return now_mono;
    /* The kernel stamps with CLOCK_REALTIME; the frame's age carries over to
     * the monotonic clock, and a wall-clock step cannot put it in the future. */
    clock_gettime(CLOCK_REALTIME, &real);
    int64_t age = ((int64_t)real.tv_sec * 1000000 + real.tv_nsec / 1000) - (tv_sec * 1000000 + tv_usec);
    if (age < 0) age = 0;
    return now_mono - age;
}

int lindy_can_recv_dgram(int fd, void *buf, size_t len, lindy_can_stats_t *st, size_t *n, int *truncated,
                         int64_t *t_us)
{
    struct iovec iov = {.iov_base = buf, .iov_len = len};
    /* room for SO_TIMESTAMP and SO_RXQ_OVFL; aligned for cmsghdr */
    union {
        char buf[CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t))];
        struct cmsghdr align;
    } ctl;
    struct msghdr mh;
    memset(&mh, 0, sizeof mh);
    mh.msg_iov = &iov;
    mh.msg_iovlen = 1;
    mh.msg_control = ctl.buf;
    mh.msg_controllen = sizeof ctl.buf;
    ssize_t got = recvmsg(fd, &mh, MSG_DONTWAIT);
    if (got < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK) return LINDY_CAN_EAGAIN;
        if (errno == EINTR) return 1;
        st->last_errno = errno;
        return LINDY_CAN_EIO;
    }
    struct timeval tv = {0, 0};
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&mh); c != NULL; c = CMSG_NXTHDR(&mh, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SO_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof tv)) {
            memcpy(&tv, CMSG_DATA(c), sizeof tv);
        } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t drops;
            memcpy(&drops, CMSG_DATA(c), sizeof drops);
            st->rx_overflow = drops;
        }
    }
    *n = (size_t)got;
    *truncated = (mh.msg_flags & MSG_TRUNC) != 0;
    *t_us = lindy_can_rx_time_us(tv.tv_sec, tv.tv_usec);
    return 0;
}

//---------------------------------------------------------------- text notation

static const char hexdig[] = "0123456789ABCDEF";

int lindy_can_frame_format(char *buf, size_t size, const lindy_can_frame_t *f)
{
    if (buf == NULL || size == 0 || f == NULL) return LINDY_CAN_EARG;
    buf[0] = '\0';
    int rc = lindy_can_frame_check(f);
    if (rc != 0) return rc;
    char t[LINDY_CAN_FRAME_STR_MAX];
    size_t n = 0;
    uint32_t id = f->id;
    if (id & (LINDY_CAN_ERR_FLAG | LINDY_CAN_EFF_FLAG)) {
        /* can-utils prints error frames with the ERR bit, extended ids without EFF */
        uint32_t v = (id & LINDY_CAN_ERR_FLAG) ? id : (id & LINDY_CAN_EFF_MASK);
        for (int s = 28; s >= 0; s -= 4) t[n++] = hexdig[(v >> s) & 0xF];
    } else {
        for (int s = 8; s >= 0; s -= 4) t[n++] = hexdig[(id >> s) & 0xF];
    }
    t[n++] = '#';
    if ((id & LINDY_CAN_RTR_FLAG) && !(id & LINDY_CAN_ERR_FLAG)) {
        t[n++] = 'R';
        if (f->dlc > 0) t[n++] = hexdig[f->dlc];
    } else {
        for (unsigned i = 0; i < f->dlc; i++) {
            t[n++] = hexdig[f->data[i] >> 4];
            t[n++] = hexdig[f->data[i] & 0xF];
        }
    }
    if (n + 1 > size) return LINDY_CAN_ESPACE;
    memcpy(buf, t, n);
    buf[n] = '\0';
    return (int)n;
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int lindy_can_frame_parse(lindy_can_frame_t *f, const char *s)
{
    if (f == NULL || s == NULL) return LINDY_CAN_EARG;
    lindy_can_frame_t r;
    memset(&r, 0, sizeof r);
    /* can-utils accepts exactly 3 (standard) or 8 (extended) id digits. */
    size_t nid = 0;
    while (s[nid] != '\0' && s[nid] != '#') {
        if (hexval(s[nid]) < 0) return LINDY_CAN_EPARSE;
        nid++;
    }
    if (s[nid] != '#' || (nid != 3 && nid != 8)) return LINDY_CAN_EPARSE;
    uint32_t id = 0;
    for (size_t i = 0; i < nid; i++) id = (id << 4) | (uint32_t)hexval(s[i]);
    if (nid == 8 && !(id & LINDY_CAN_ERR_FLAG)) id |= LINDY_CAN_EFF_FLAG;
    const char *p = s + nid + 1;
    if (*p == '#') return LINDY_CAN_EPARSE; /* CAN FD */
    if (*p == 'R' || *p == 'r') {
        id |= LINDY_CAN_RTR_FLAG;
        p++;
        if (*p != '\0') {
            int d = hexval(*p);
            if (d < 0 || d > LINDY_CAN_MAX_DLC || p[1] != '\0') return LINDY_CAN_EPARSE;
            r.dlc = (uint8_t)d;
        }
    } else {
        while (*p != '\0') {
            if (*p == '.') { /* optional byte separator, as in cansend */
                p++;
                continue;
            }
            int hi = hexval(p[0]);
            int lo = hi < 0 ? -1 : hexval(p[1]);
            if (hi < 0 || lo < 0 || r.dlc >= LINDY_CAN_MAX_DLC) return LINDY_CAN_EPARSE;
            r.data[r.dlc++] = (uint8_t)(hi << 4 | lo);
            p += 2;
        }
    }
    r.id = id;
    int rc = lindy_can_frame_check(&r);
    if (rc != 0) return rc;
    *f = r;
    return 0;
}
