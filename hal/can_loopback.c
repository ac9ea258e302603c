/* Loopback backend: a CAN bus over UDP multicast on the loopback interface,
 * for kernels without CAN (CONFIG_CAN unset).
 *
 * Every node opens its own UDP socket bound to GROUP:PORT (default
 * 239.255.76.69:7670) with SO_REUSEADDR/SO_REUSEPORT, joins the group on lo
 * and sends with IP_MULTICAST_IF = lo, ttl 0 and IP_MULTICAST_LOOP on. The
 * kernel then hands every datagram to every socket in the group, processes
 * and threads alike, in the order it was sent, and nothing leaves the host.
 * Sending on lo needs no multicast route and no MULTICAST flag on lo.
 *
 * Datagram layout, 28 bytes, one CAN frame each:
 *
 *   offset size  field
 *        0    3  magic "LCF" (0x4C 0x43 0x46)
 *        3    1  version, 1
 *        4    8  sender id, random per open
 *       12    4  can_id, u32 little-endian, bit 31 EFF, bit 30 RTR, bit 29 ERR
 *       16    1  dlc, 0..8
 *       17    3  reserved: 0 on send, ignored on receive
 *       20    8  data: bytes past dlc 0 on send, ignored on receive
 *
 * IP_MULTICAST_LOOP also returns a node's own datagrams; the sender id lets
 * the node drop them (rx_own), so the bus behaves like CAN with
 * CAN_RAW_RECV_OWN_MSGS off. Anything that is not a valid datagram (size,
 * magic, version, dlc, id range) is dropped and counted (rx_malformed).
 *
 * Receive buffer: a 28-byte datagram costs about 830 bytes of socket buffer
 * (skb overhead), so the 212992-byte Linux default holds 256 frames;
 * open asks for LINDY_CAN_RCVBUF_BYTES (SO_RCVBUFFORCE, then SO_RCVBUF capped
 * by net.core.rmem_max) and reports the grant in rcvbuf_bytes. Drops on a
 * full queue come back through SO_RXQ_OVFL as on SocketCAN.
 */
#define _GNU_SOURCE
#include "can.h"

#include <arpa/inet.h>
#include <errno.h>
#include <net/if.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

#define LB_MAGIC0 0x4C
#define LB_MAGIC1 0x43
#define LB_MAGIC2 0x46
#define LB_VERSION 1
#define LB_OFF_SENDER 4
#define LB_OFF_ID 12
#define LB_OFF_DLC 16
#define LB_OFF_DATA 20

struct lindy_can_port {
    int fd;
    struct sockaddr_in group;
    uint8_t sender[8];
    lindy_can_stats_t *st;
};

static int lb_parse_arg(const char *arg, struct in_addr *group, unsigned *port, char *err, size_t errsz)
{
    const char *gs = LINDY_CAN_LOOPBACK_GROUP;
    char gbuf[INET_ADDRSTRLEN];
    *port = LINDY_CAN_LOOPBACK_PORT;
    if (arg[0] != '\0') {
        const char *colon = strrchr(arg, ':');
        size_t glen = colon != NULL ? (size_t)(colon - arg) : 0;
        if (colon == NULL || glen == 0 || glen >= sizeof gbuf) {
            snprintf(err, errsz, "loopback:%s: expected loopback:GROUP:PORT (loopback:%s:%d)", arg,
                     LINDY_CAN_LOOPBACK_GROUP, LINDY_CAN_LOOPBACK_PORT);
            return LINDY_CAN_ESPEC;
        }
        memcpy(gbuf, arg, glen);
        gbuf[glen] = '\0';
        gs = gbuf;
        char *end = NULL;
        errno = 0;
        unsigned long p = strtoul(colon + 1, &end, 10);
        if (colon[1] == '\0' || *end != '\0' || errno != 0 || p == 0 || p > 65535) {
            snprintf(err, errsz, "loopback:%s: port must be 1..65535", arg);
            return LINDY_CAN_ESPEC;
        }
        *port = (unsigned)p;
    }
    if (inet_pton(AF_INET, gs, group) != 1 || !IN_MULTICAST(ntohl(group->s_addr))) {
        snprintf(err, errsz, "loopback: '%s' is not an IPv4 multicast group (224.0.0.0/4)", gs);
        return LINDY_CAN_ESPEC;
    }
    return 0;
}

/* Distinct per open even inside one process, so nodes sharing a process see
 * each other's frames. */
static void lb_sender_id(uint8_t id[8])
{
    static unsigned counter;
    if (getrandom(id, 8, GRND_NONBLOCK) == 8) return;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    uint64_t v = ((uint64_t)getpid() << 40) ^ ((uint64_t)ts.tv_nsec << 8) ^ (uint64_t)ts.tv_sec ^ ++counter;
    memcpy(id, &v, 8);
}

static int lb_fail(int fd, int code, char *err, size_t errsz, const char *what, int e)
{
    if (fd >= 0) close(fd);
    snprintf(err, errsz, "loopback: %s: %s", what, strerror(e));
    return code;
}

static int lb_open(struct lindy_can_port **out, const char *arg, lindy_can_stats_t *st, char *name, char *ifname,
                   char *err, size_t errsz)
{
    struct in_addr group;
    unsigned port;
    int rc = lb_parse_arg(arg, &group, &port, err, errsz);
    if (rc != 0) return rc;

    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, IPPROTO_UDP);
    if (fd < 0) return lb_fail(-1, LINDY_CAN_EIO, err, errsz, "socket(AF_INET, SOCK_DGRAM)", errno);
    int on = 1, ttl = 0;
    unsigned char loop = 1;
    if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) < 0)
        return lb_fail(fd, LINDY_CAN_EIO, err, errsz, "SO_REUSEADDR", errno);
    /* REUSEADDR alone lets nodes share the port; REUSEPORT also admits nodes
     * whose socket set only that one. */
    (void)setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &on, sizeof on);

    struct sockaddr_in ga;
    memset(&ga, 0, sizeof ga);
    ga.sin_family = AF_INET;
    ga.sin_addr = group;
    ga.sin_port = htons((uint16_t)port);
    /* Bound to the group, not INADDR_ANY: unicast traffic to the port stays out. */
    if (bind(fd, (struct sockaddr *)&ga, sizeof ga) < 0) return lb_fail(fd, LINDY_CAN_EIO, err, errsz, "bind", errno);

    /* A down lo (fresh network namespace) accepts the join but drops every
     * send; refuse here rather than fail on the first frame. */
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "lo");
    if (ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 && !(ifr.ifr_flags & IFF_UP)) {
        close(fd);
        snprintf(err, errsz, "loopback: interface lo is down (ip link set lo up)");
        return LINDY_CAN_ENODEV;
    }

    struct ip_mreqn mr;
    memset(&mr, 0, sizeof mr);
    mr.imr_multiaddr = group;
    mr.imr_address.s_addr = htonl(INADDR_LOOPBACK);
    mr.imr_ifindex = (int)if_nametoindex("lo");
    if (setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof mr) < 0)
        return lb_fail(fd, LINDY_CAN_EIO, err, errsz, "IP_ADD_MEMBERSHIP on lo", errno);
    if (setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &mr, sizeof mr) < 0)
        return lb_fail(fd, LINDY_CAN_EIO, err, errsz, "IP_MULTICAST_IF lo", errno);
    if (setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) < 0)
        return lb_fail(fd, LINDY_CAN_EIO, err, errsz, "IP_MULTICAST_TTL", errno);
    if (setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) < 0)
        return lb_fail(fd, LINDY_CAN_EIO, err, errsz, "IP_MULTICAST_LOOP", errno);
    (void)setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
    (void)setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);
    int rcvbuf = LINDY_CAN_RCVBUF_BYTES;
    if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) < 0)
        (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    socklen_t len = sizeof rcvbuf;
    if (getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, &len) == 0) st->rcvbuf_bytes = (uint64_t)rcvbuf;

    struct lindy_can_port *p = calloc(1, sizeof *p);
    if (p == NULL) return lb_fail(fd, LINDY_CAN_ENOMEM, err, errsz, "open", ENOMEM);
    p->fd = fd;
    p->group = ga;
    p->st = st;
    lb_sender_id(p->sender);
    char gs[INET_ADDRSTRLEN];
    inet_ntop(AF_INET, &group, gs, sizeof gs);
    snprintf(name, LINDY_CAN_NAME_MAX, "loopback:%s:%u", gs, port);
    snprintf(ifname, LINDY_CAN_NAME_MAX, "loopback");
    *out = p;
    return 0;
}

static int lb_send(struct lindy_can_port *p, const lindy_can_frame_t *f)
{
    uint8_t d[LINDY_CAN_LOOPBACK_DGRAM];
    memset(d, 0, sizeof d);
    d[0] = LB_MAGIC0;
    d[1] = LB_MAGIC1;
    d[2] = LB_MAGIC2;
    d[3] = LB_VERSION;
    memcpy(d + LB_OFF_SENDER, p->sender, 8);
    for (int i = 0; i < 4; i++) d[LB_OFF_ID + i] = (uint8_t)(f->id >> (8 * i));
    d[LB_OFF_DLC] = f->dlc;
    if (!(f->id & LINDY_CAN_RTR_FLAG)) memcpy(d + LB_OFF_DATA, f->data, f->dlc);
    ssize_t n = sendto(p->fd, d, sizeof d, MSG_DONTWAIT, (const struct sockaddr *)&p->group, sizeof p->group);
    if (n == (ssize_t)sizeof d) return 0;
    p->st->last_errno = n < 0 ? errno : EMSGSIZE;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return LINDY_CAN_EAGAIN;
    if (n < 0 && errno == ENOBUFS) return LINDY_CAN_ENOBUFS;
    return LINDY_CAN_EIO;
}

int lindy_can_loopback_decode(const uint8_t own_sender[8], const uint8_t *d, size_t n, int truncated,
                              lindy_can_frame_t *f)
{
    if (n != LINDY_CAN_LOOPBACK_DGRAM || truncated) return LINDY_CAN_LB_BAD_SIZE;
    if (d[0] != LB_MAGIC0 || d[1] != LB_MAGIC1 || d[2] != LB_MAGIC2 || d[3] != LB_VERSION) return LINDY_CAN_LB_BAD_HEADER;
    if (memcmp(d + LB_OFF_SENDER, own_sender, 8) == 0) return 1;
    lindy_can_frame_t g;
    memset(&g, 0, sizeof g);
    g.id = (uint32_t)d[LB_OFF_ID] | (uint32_t)d[LB_OFF_ID + 1] << 8 | (uint32_t)d[LB_OFF_ID + 2] << 16 |
           (uint32_t)d[LB_OFF_ID + 3] << 24;
    g.dlc = d[LB_OFF_DLC];
    if (lindy_can_frame_check(&g) != 0) return LINDY_CAN_LB_BAD_FRAME;
    if (!(g.id & LINDY_CAN_RTR_FLAG)) memcpy(g.data, d + LB_OFF_DATA, g.dlc);
    *f = g;
    return 0;
}

static int lb_recv(struct lindy_can_port *p, lindy_can_frame_t *f)
{
    for (int skipped = 0; skipped < LINDY_CAN_RECV_SKIP_MAX; skipped++) {
        /* one byte more than a datagram, so oversize ones show as such */
        uint8_t d[LINDY_CAN_LOOPBACK_DGRAM + 1];
        size_t n;
        int trunc;
        int64_t t_us;
        const int rr = lindy_can_recv_dgram(p->fd, d, sizeof d, p->st, &n, &trunc, &t_us);
        if (rr == 1) continue;
        if (rr < 0) return rr;
        int r = lindy_can_loopback_decode(p->sender, d, n, trunc, f);
        if (r == 1) {
            p->st->rx_own++;
            continue;
        }
        if (r < 0) {
            /* counted by its reason; rx_malformed is their sum */
            if (r == LINDY_CAN_LB_BAD_SIZE) p->st->rx_bad_size++;
            else if (r == LINDY_CAN_LB_BAD_HEADER) p->st->rx_bad_header++;
            else p->st->rx_bad_frame++;
            p->st->rx_malformed++;
            continue;
        }
        f->t_us = t_us;
        return 0;
    }
    return LINDY_CAN_EAGAIN;
}

static int lb_fd(const struct lindy_can_port *p) { return p->fd; }

static void lb_close(struct lindy_can_port *p)
{
    if (p == NULL) return;
    close(p->fd);
    free(p);
}

const lindy_can_ops_t lindy_can_loopback_ops = {
    .prefix = "loopback",
    .open = lb_open,
    .send = lb_send,
    .recv = lb_recv,
    .fd = lb_fd,
    .close = lb_close,
};
