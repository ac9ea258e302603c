/* Tests of hal/can_socketcan.c: AF_CAN/CAN_RAW on a vcan, and the backend's failure without CAN.
 *
 * The SocketCAN tests (test_sc_*) need a kernel with CAN and a vcan
 * interface: they run on vcan0 when the host has it, and in the SocketCAN VM
 * (tests/vm/), which sets
 *   LINDY_TEST_SOCKETCAN=IF     the interface; the tests then fail, not skip,
 *                               when it cannot be opened;
 *   LINDY_TEST_VCAN_SLOW=IF     a vcan behind a slow tbf qdisc with a long
 *                               queue: a small socket send buffer fills (EAGAIN);
 *   LINDY_TEST_VCAN_QFULL=IF    a vcan behind a slow tbf qdisc with a short
 *                               queue: the qdisc drops (ENOBUFS).
 * Without CAN only the socketcan backend's failure is checked.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "can_test_util.h"
#include "../harness/alloc_count.h"

//---------------------------------------------------------------- no CAN

static void test_socketcan_unavailable(void **state)
{
    (void)state;
    if (host_has_vcan0()) skip(); /* a real vcan0: the microVM test covers this path */
    char info[256] = "";
    lindy_can_t *bus = NULL;
    int rc = lindy_can_open(&bus, "socketcan:vcan0", info, sizeof info);
    print_message("socketcan:vcan0 -> %d: %s\n", rc, info);
    assert_null(bus);
    if (rc == LINDY_CAN_ENOCAN) {
        assert_non_null(strstr(info, "no CAN support"));
        assert_non_null(strstr(info, "loopback"));
    } else if (rc == LINDY_CAN_ENODEV) {
        assert_non_null(strstr(info, "no such interface"));
    } else {
        fail_msg("socketcan:vcan0 = %d (%s), want LINDY_CAN_ENOCAN or LINDY_CAN_ENODEV", rc, info);
    }
}

//---------------------------------------------------------------- SocketCAN (vcan)

/* The interface under test, or NULL (the test then skips): LINDY_TEST_SOCKETCAN,
 * else vcan0 when the host has it. */
static const char *sc_if(void)
{
    const char *e = getenv("LINDY_TEST_SOCKETCAN");
    if (e != NULL && e[0] != '\0') return e;
    return host_has_vcan0() ? "vcan0" : NULL;
}

/* A required interface that is missing fails rather than skips. */
static const char *sc_env_if(const char *var)
{
    const char *e = getenv(var);
    if (e != NULL && e[0] != '\0') return e;
    if (getenv("LINDY_TEST_SOCKETCAN") != NULL) fail_msg("%s is not set: the VM script must create that interface", var);
    return NULL;
}

static lindy_can_t *sc_open_if(const char *ifn)
{
    char spec[64], info[256];
    snprintf(spec, sizeof spec, "socketcan:%s", ifn);
    lindy_can_t *bus = NULL;
    int rc = lindy_can_open(&bus, spec, info, sizeof info);
    if (rc != 0) fail_msg("lindy_can_open(%s) = %d: %s", spec, rc, info);
    assert_string_equal(lindy_can_name(bus), spec);
    assert_string_equal(lindy_can_ifname(bus), ifn);
    return bus;
}

/* A plain CAN_RAW socket on ifn, as another node (candump) has it. */
static int raw_open(const char *ifn)
{
    int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
    if (s < 0) fail_msg("socket(AF_CAN): %s", strerror(errno));
    struct sockaddr_can a;
    memset(&a, 0, sizeof a);
    a.can_family = AF_CAN;
    a.can_ifindex = (int)if_nametoindex(ifn);
    if (a.can_ifindex == 0 || bind(s, (struct sockaddr *)&a, sizeof a) < 0)
        fail_msg("bind(%s): %s", ifn, strerror(errno));
    return s;
}

static int raw_recv_wait(int s, struct can_frame *cf, int wait_ms)
{
    struct pollfd pfd = {.fd = s, .events = POLLIN};
    if (poll(&pfd, 1, wait_ms) <= 0) return 0;
    return read(s, cf, sizeof *cf) == (ssize_t)sizeof *cf;
}

static void raw_send(int s, canid_t id, uint8_t dlc, uint32_t payload)
{
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = id;
    cf.can_dlc = dlc;
    for (int i = 0; i < dlc; i++) cf.data[i] = (uint8_t)(payload >> (8 * (i % 4)));
    if (write(s, &cf, sizeof cf) != (ssize_t)sizeof cf) fail_msg("raw write id 0x%x: %s", id, strerror(errno));
}

static void sc_recv_wait(lindy_can_t *bus, lindy_can_frame_t *f, const char *what)
{
    recv_wait_hint(bus, f, what, "");
}

/* Standard, extended and RTR frames of every length reach the other node in
 * order, byte for byte; the sender never sees its own; a plain raw socket
 * (another program on the host) sees them too. */
static void test_sc_send_recv(void **state)
{
    (void)state;
    const char *ifn = sc_if();
    if (ifn == NULL) skip();
    lindy_can_t *a = sc_open_if(ifn);
    lindy_can_t *b = sc_open_if(ifn);
    int spy = raw_open(ifn);
    enum { N = 3 * 9 };
    lindy_can_frame_t sent[N];
    int n = 0;
    int64_t t0 = now_us();
    for (uint8_t dlc = 0; dlc <= 8; dlc++) {
        sent[n++] = mk(0x100 + dlc, dlc, 0x11223344u * (dlc + 1));
        sent[n++] = mk((0x1ABCDE00u + dlc) | LINDY_CAN_EFF_FLAG, dlc, 0xA5A50000u + dlc);
        sent[n++] = mk((0x300 + dlc) | LINDY_CAN_RTR_FLAG, dlc, 0);
    }
    for (int i = 0; i < N; i++) {
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_can_send(a, &sent[i]));
        send_ok(a, &sent[i], rc, "socketcan send");
    }
    for (int i = 0; i < N; i++) {
        lindy_can_frame_t f;
        char what[48];
        snprintf(what, sizeof what, "frame %d", i);
        sc_recv_wait(b, &f, what);
        if (f.id != sent[i].id || f.dlc != sent[i].dlc)
            fail_msg("%s: got id 0x%x dlc %u, want id 0x%x dlc %u", what, f.id, f.dlc, sent[i].id, sent[i].dlc);
        if (!(f.id & LINDY_CAN_RTR_FLAG)) assert_memory_equal(f.data, sent[i].data, f.dlc);
        if (f.t_us < t0 - 1000 || f.t_us > now_us() + 1000)
            fail_msg("%s: receive time %lld us outside [%lld, now]", what, (long long)f.t_us, (long long)t0);
        struct can_frame cf;
        if (!raw_recv_wait(spy, &cf, WAIT_MS)) fail_msg("%s: the raw socket did not see it", what);
        assert_int_equal(cf.can_id, sent[i].id);
    }
    expect_empty(b, "socketcan receiver after all frames");
    expect_empty(a, "socketcan sender (own frames must not come back)");
    lindy_can_stats_t st;
    lindy_can_stats(a, &st);
    assert_int_equal(st.tx, N);
    assert_int_equal(st.rx, 0);
    lindy_can_stats(b, &st);
    assert_int_equal(st.rx, N);
    assert_int_equal(st.rx_overflow, 0);
    assert_int_equal(st.rx_malformed, 0);
    assert_true(st.rcvbuf_bytes > 0);
    /* frames from the raw node reach the backend as well */
    raw_send(spy, 0x7FF, 8, 0xCAFEBABEu);
    lindy_can_frame_t f;
    sc_recv_wait(a, &f, "frame from the raw socket");
    assert_int_equal(f.id, 0x7FF);
    assert_int_equal(f.data[0], 0xBE);
    close(spy);
    lindy_can_close(a);
    lindy_can_close(b);
}

/* The backend's kernel filters as documented in can_socketcan.c, and kernel
 * CAN_RAW_FILTERs put on its descriptor are honoured by lindy_can_recv. */
static void test_sc_filters(void **state)
{
    (void)state;
    const char *ifn = sc_if();
    if (ifn == NULL) skip();
    lindy_can_t *tx = sc_open_if(ifn);
    lindy_can_t *rx = sc_open_if(ifn);
    int fd = lindy_can_fd(rx);
    can_err_mask_t em = 0;
    int own = -1, loop = -1;
    socklen_t len = sizeof em;
    assert_int_equal(getsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, &len), 0);
    assert_int_equal(em, CAN_ERR_MASK);
    len = sizeof own;
    assert_int_equal(getsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, &len), 0);
    assert_int_equal(own, 0);
    len = sizeof loop;
    assert_int_equal(getsockopt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loop, &len), 0);
    assert_int_equal(loop, 1);
    /* default filter: everything */
    struct can_filter flt[2];
    len = sizeof flt;
    assert_int_equal(getsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, &len), 0);
    assert_int_equal(len, sizeof flt[0]);
    assert_int_equal(flt[0].can_mask, 0);

    /* only the TPDO1 range 0x181..0x1FF, plus the inverse of "SYNC": */
    flt[0].can_id = 0x180;
    flt[0].can_mask = 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG;
    assert_int_equal(setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, sizeof flt[0]), 0);
    static const uint32_t ids[] = {0x080, 0x181, 0x201, 0x1FF, 0x181 | LINDY_CAN_RTR_FLAG,
                                   0x181 | LINDY_CAN_EFF_FLAG, 0x700};
    for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
        lindy_can_frame_t f = mk(ids[i], 2, (uint32_t)i);
        send_ok(tx, &f, lindy_can_send(tx, &f), "filter send");
    }
    lindy_can_frame_t f;
    sc_recv_wait(rx, &f, "filtered 0x181");
    assert_int_equal(f.id, 0x181);
    sc_recv_wait(rx, &f, "filtered 0x1FF");
    assert_int_equal(f.id, 0x1FF);
    expect_empty(rx, "the filter lets only 0x180..0x1FF standard data frames through");

    /* inverted: everything but 0x080 */
    flt[0].can_id = 0x080 | CAN_INV_FILTER;
    flt[0].can_mask = CAN_SFF_MASK;
    assert_int_equal(setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, sizeof flt[0]), 0);
    lindy_can_frame_t g = mk(0x080, 0, 0);
    send_ok(tx, &g, lindy_can_send(tx, &g), "inverse filter send");
    g = mk(0x081, 1, 7);
    send_ok(tx, &g, lindy_can_send(tx, &g), "inverse filter send");
    sc_recv_wait(rx, &f, "inverse filter");
    assert_int_equal(f.id, 0x081);
    expect_empty(rx, "the inverse filter drops 0x080");

    /* no filter at all: nothing but error frames */
    assert_int_equal(setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, NULL, 0), 0);
    send_ok(tx, &g, lindy_can_send(tx, &g), "no filter send");
    expect_empty(rx, "an empty filter list receives no data frames");
    lindy_can_close(tx);
    lindy_can_close(rx);
}

/* Error frames (as a controller reports error passive / bus off) arrive with
 * the ERR flag and are counted; a socket without an error mask misses them. */
static void test_sc_error_frames(void **state)
{
    (void)state;
    const char *ifn = sc_if();
    if (ifn == NULL) skip();
    lindy_can_t *bus = sc_open_if(ifn);
    int src = raw_open(ifn);
    int plain = raw_open(ifn);
    can_err_mask_t none = 0, all = CAN_ERR_MASK;
    assert_int_equal(setsockopt(plain, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &none, sizeof none), 0);
    assert_int_equal(setsockopt(src, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all, sizeof all), 0);
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
    cf.can_dlc = CAN_ERR_DLC;
    cf.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
    if (write(src, &cf, sizeof cf) != (ssize_t)sizeof cf) fail_msg("writing an error frame: %s", strerror(errno));
    cf.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
    cf.data[1] = 0;
    if (write(src, &cf, sizeof cf) != (ssize_t)sizeof cf) fail_msg("writing an error frame: %s", strerror(errno));
    lindy_can_frame_t f;
    sc_recv_wait(bus, &f, "error-passive frame");
    assert_int_equal(f.id, LINDY_CAN_ERR_FLAG | CAN_ERR_CRTL);
    assert_int_equal(f.dlc, CAN_ERR_DLC);
    assert_int_equal(f.data[1], CAN_ERR_CRTL_RX_PASSIVE);
    char txt[LINDY_CAN_FRAME_STR_MAX];
    assert_true(lindy_can_frame_format(txt, sizeof txt, &f) > 0);
    assert_string_equal(txt, "20000004#0010000000000000");
    sc_recv_wait(bus, &f, "bus-off frame");
    assert_int_equal(f.id, LINDY_CAN_ERR_FLAG | CAN_ERR_BUSOFF);
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    assert_int_equal(st.rx_err_frames, 2);
    assert_int_equal(st.rx, 2);
    assert_int_equal(raw_recv_wait(plain, &cf, 50), 0);
    /* our own error frames go out too (the wrapper lets ERR ids through) */
    lindy_can_frame_t e = mk(LINDY_CAN_ERR_FLAG | CAN_ERR_PROT, 8, 0);
    send_ok(bus, &e, lindy_can_send(bus, &e), "error frame send");
    if (!raw_recv_wait(src, &cf, WAIT_MS)) fail_msg("the error frame sent through the backend did not arrive");
    assert_int_equal(cf.can_id, CAN_ERR_FLAG | CAN_ERR_PROT);
    close(src);
    close(plain);
    lindy_can_close(bus);
}

/* Nothing pending: receive returns EAGAIN at once, the fd is not readable;
 * with one frame pending it is, and the next receive is EAGAIN again. */
static void test_sc_nonblocking(void **state)
{
    (void)state;
    const char *ifn = sc_if();
    if (ifn == NULL) skip();
    lindy_can_t *bus = sc_open_if(ifn);
    int fd = lindy_can_fd(bus);
    assert_true(fd >= 0);
    assert_true(fcntl(fd, F_GETFL) & O_NONBLOCK);
    lindy_can_frame_t f;
    int64_t t0 = now_us();
    for (int i = 0; i < 200; i++) {
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_can_recv(bus, &f));
        assert_int_equal(rc, LINDY_CAN_EAGAIN);
    }
    int64_t dt = now_us() - t0;
    if (dt > 200000) fail_msg("200 empty receives took %lld us: recv blocks", (long long)dt);
    struct pollfd pfd = {.fd = fd, .events = POLLIN};
    assert_int_equal(poll(&pfd, 1, 30), 0);
    int src = raw_open(ifn);
    raw_send(src, 0x123, 1, 0x42);
    assert_int_equal(poll(&pfd, 1, WAIT_MS), 1);
    assert_true(pfd.revents & POLLIN);
    assert_int_equal(lindy_can_recv(bus, &f), 0);
    assert_int_equal(f.id, 0x123);
    assert_int_equal(lindy_can_recv(bus, &f), LINDY_CAN_EAGAIN);
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    assert_int_equal(st.rx_errors, 0);
    close(src);
    lindy_can_close(bus);
}

/* Sends until the backend refuses, without ever blocking; returns how many
 * were accepted and the refusal code. */
static int sc_send_until_refused(lindy_can_t *bus, int max, int *refusal)
{
    *refusal = 0;
    for (int i = 0; i < max; i++) {
        lindy_can_frame_t f = mk(0x100 + (uint32_t)(i & 0xFF), 8, (uint32_t)i);
        int64_t t0 = now_us();
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_can_send(bus, &f));
        if (now_us() - t0 > 100000) fail_msg("send %d blocked for %lld us", i, (long long)(now_us() - t0));
        if (rc != 0) {
            *refusal = rc;
            return i;
        }
    }
    return max;
}

/* A full socket send buffer (the frames wait in a slow qdisc and keep their
 * memory charged to the socket) is LINDY_CAN_EAGAIN, counted, not fatal. */
static void test_sc_eagain(void **state)
{
    (void)state;
    const char *ifn = sc_env_if("LINDY_TEST_VCAN_SLOW");
    if (ifn == NULL) skip();
    lindy_can_t *bus = sc_open_if(ifn);
    int small = 1; /* the kernel rounds up to its minimum, a few frames */
    assert_int_equal(setsockopt(lindy_can_fd(bus), SOL_SOCKET, SO_SNDBUF, &small, sizeof small), 0);
    int refusal;
    int ok = sc_send_until_refused(bus, 1000, &refusal);
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    print_message("%s: %d frames accepted, then %d (%s), errno %d\n", ifn, ok, refusal, lindy_can_strerror(refusal),
                  st.last_errno);
    if (refusal != LINDY_CAN_EAGAIN)
        fail_msg("%s: want LINDY_CAN_EAGAIN from a full send buffer, got %d after %d frames", ifn, refusal, ok);
    assert_true(ok >= 1);
    assert_int_equal(st.last_errno, EAGAIN);
    assert_int_equal(st.tx, (uint64_t)ok);
    assert_int_equal(st.tx_full, 1);
    assert_int_equal(st.tx_errors, 0);
    /* still refused, still counted, and the handle stays usable */
    lindy_can_frame_t f = mk(0x555, 1, 1);
    assert_int_equal(lindy_can_send(bus, &f), LINDY_CAN_EAGAIN);
    lindy_can_stats(bus, &st);
    assert_int_equal(st.tx_full, 2);
    assert_int_equal(lindy_can_recv(bus, &f), LINDY_CAN_EAGAIN);
    lindy_can_close(bus);
}

/* A full transmit queue (the qdisc drops, as a controller's queue does)
 * is LINDY_CAN_ENOBUFS, counted, not fatal. */
static void test_sc_enobufs(void **state)
{
    (void)state;
    const char *ifn = sc_env_if("LINDY_TEST_VCAN_QFULL");
    if (ifn == NULL) skip();
    lindy_can_t *bus = sc_open_if(ifn);
    int refusal;
    int ok = sc_send_until_refused(bus, 1000, &refusal);
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    print_message("%s: %d frames accepted, then %d (%s), errno %d\n", ifn, ok, refusal, lindy_can_strerror(refusal),
                  st.last_errno);
    if (refusal != LINDY_CAN_ENOBUFS)
        fail_msg("%s: want LINDY_CAN_ENOBUFS from a full queue, got %d after %d frames", ifn, refusal, ok);
    assert_true(ok >= 1);
    assert_int_equal(st.last_errno, ENOBUFS);
    assert_int_equal(st.tx, (uint64_t)ok);
    assert_int_equal(st.tx_nobufs, 1);
    assert_int_equal(st.tx_errors, 0);
    lindy_can_frame_t f = mk(0x555, 1, 1);
    assert_int_equal(lindy_can_send(bus, &f), LINDY_CAN_ENOBUFS);
    lindy_can_stats(bus, &st);
    assert_int_equal(st.tx_nobufs, 2);
    lindy_can_close(bus);
}

int main(void)
{
    can_spec_init();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_socketcan_unavailable),
        cmocka_unit_test(test_sc_send_recv),
        cmocka_unit_test(test_sc_filters),
        cmocka_unit_test(test_sc_error_frames),
        cmocka_unit_test(test_sc_nonblocking),
        cmocka_unit_test(test_sc_eagain),
        cmocka_unit_test(test_sc_enobufs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
