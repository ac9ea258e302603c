/* Tests of hal/can_loopback.c: the loopback bus with several nodes in this one process, malformed datagrams. */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>

#include "can_test_util.h"
#include "../harness/alloc_count.h"

#define NODES 5
#define ROUNDS 40      /* frames each node sends in the ordering test */
#define BURST 500      /* frames sent back to back without reading */

/* Next frame within WAIT_MS, or a failure that names the likely cause (the bus's name is g_spec). */
static void recv_wait(lindy_can_t *bus, lindy_can_frame_t *f, const char *what)
{
    recv_wait_hint(bus, f, what, ": UDP multicast on lo does not deliver here");
}

//---------------------------------------------------------------- loopback bus

static void test_empty_bus_does_not_block(void **state)
{
    (void)state;
    lindy_can_t *bus = open_node();
    assert_string_equal(lindy_can_name(bus), g_spec);
    assert_string_equal(lindy_can_ifname(bus), "loopback");
    assert_true(lindy_can_fd(bus) >= 0);
    lindy_can_frame_t f;
    int64_t t0 = now_us();
    for (int i = 0; i < 100; i++) assert_int_equal(lindy_can_recv(bus, &f), LINDY_CAN_EAGAIN);
    int64_t dt = now_us() - t0;
    if (dt > 50000) fail_msg("100 empty receives took %lld us: recv blocks", (long long)dt);
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    assert_int_equal(st.rx, 0);
    assert_int_equal(st.rx_errors, 0);
    lindy_can_close(bus);
}

/* Round-robin sends from NODES nodes: each node must see exactly the others'
 * frames, in the global send order, and none of its own. */
static void test_many_nodes_order_no_self(void **state)
{
    (void)state;
    lindy_can_t *node[NODES];
    for (int i = 0; i < NODES; i++) node[i] = open_node();
    for (int r = 0; r < ROUNDS; r++)
        for (int i = 0; i < NODES; i++) {
            lindy_can_frame_t f = mk(0x180 + (uint32_t)i, (uint8_t)(r % 9), (uint32_t)r);
            send_ok(node[i], &f, lindy_can_send(node[i], &f), "round-robin");
        }
    for (int me = 0; me < NODES; me++) {
        for (int r = 0; r < ROUNDS; r++)
            for (int i = 0; i < NODES; i++) {
                if (i == me) continue;
                lindy_can_frame_t f;
                char what[64];
                snprintf(what, sizeof what, "node %d, round %d, from node %d", me, r, i);
                recv_wait(node[me], &f, what);
                lindy_can_frame_t want = mk(0x180 + (uint32_t)i, (uint8_t)(r % 9), (uint32_t)r);
                if (f.id != want.id || f.dlc != want.dlc || memcmp(f.data, want.data, f.dlc) != 0)
                    fail_msg("%s: got id 0x%x dlc %u, want id 0x%x dlc %u (order broken or own frame)", what, f.id,
                             f.dlc, want.id, want.dlc);
                assert_true(f.t_us > 0 && f.t_us <= now_us());
            }
        expect_empty(node[me], "after all frames");
        lindy_can_stats_t st;
        lindy_can_stats(node[me], &st);
        assert_int_equal(st.tx, ROUNDS);
        assert_int_equal(st.rx, ROUNDS * (NODES - 1));
        assert_int_equal(st.rx_own, ROUNDS);
        assert_int_equal(st.rx_malformed, 0);
        assert_int_equal(st.rx_overflow, 0);
    }
    for (int i = 0; i < NODES; i++) lindy_can_close(node[i]);
}

/* BURST frames sent back to back, read only afterwards: all arrive, in order.
 * The plain build also proves that send and receive do not allocate. */
static void test_burst_in_order(void **state)
{
    (void)state;
    lindy_can_t *tx = open_node();
    lindy_can_t *rx = open_node();
    lindy_can_stats_t st;
    lindy_can_stats(rx, &st);
    /* about 830 bytes of socket buffer per queued datagram */
    if (st.rcvbuf_bytes < (uint64_t)BURST * 832)
        print_message("note: receive buffer %llu bytes may be too small for %d queued frames\n",
                      (unsigned long long)st.rcvbuf_bytes, BURST);
    int64_t t0 = now_us();
    for (uint32_t k = 0; k < BURST; k++) {
        lindy_can_frame_t f = mk((k & 1) ? (k | LINDY_CAN_EFF_FLAG) : (k & 0x7FF), 8, k);
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_can_send(tx, &f));
        send_ok(tx, &f, rc, "burst");
    }
    int64_t t1 = now_us();
    for (uint32_t k = 0; k < BURST; k++) {
        lindy_can_frame_t f;
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_can_recv(rx, &f));
        if (rc == LINDY_CAN_EAGAIN) recv_wait(rx, &f, "burst");
        else assert_int_equal(rc, 0);
        uint32_t want = (k & 1) ? (k | LINDY_CAN_EFF_FLAG) : (k & 0x7FF);
        if (f.id != want) fail_msg("burst frame %u: got id 0x%x, want 0x%x (lost or reordered)", k, f.id, want);
        lindy_can_frame_t w = mk(want, 8, k);
        assert_memory_equal(f.data, w.data, 8);
    }
    int64_t t2 = now_us();
    expect_empty(rx, "after burst");
    lindy_can_stats(rx, &st);
    assert_int_equal(st.rx, BURST);
    assert_int_equal(st.rx_overflow, 0);
    print_message("burst: %d frames, send %.1f us/frame, receive %.1f us/frame, rcvbuf %llu bytes, 0 lost\n", BURST,
                  (double)(t1 - t0) / BURST, (double)(t2 - t1) / BURST, (unsigned long long)st.rcvbuf_bytes);
    lindy_can_stats(tx, &st);
    assert_int_equal(st.tx, BURST);
    assert_int_equal(st.tx_full + st.tx_nobufs + st.tx_errors, 0);
    lindy_can_close(tx);
    lindy_can_close(rx);
}

//---------------------------------------------------------------- malformed datagrams

static void put_dgram(uint8_t d[LINDY_CAN_LOOPBACK_DGRAM], uint32_t id, uint8_t dlc)
{
    memset(d, 0, LINDY_CAN_LOOPBACK_DGRAM);
    memcpy(d, "LCF\x01", 4);
    memcpy(d + 4, "injector", 8);
    for (int i = 0; i < 4; i++) d[12 + i] = (uint8_t)(id >> (8 * i));
    d[16] = dlc;
    for (int i = 0; i < 8; i++) d[20 + i] = (uint8_t)(0xA0 + i);
}

static void test_malformed_datagrams(void **state)
{
    (void)state;
    lindy_can_t *bus = open_node();
    int s = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(s >= 0);
    struct ip_mreqn mr;
    memset(&mr, 0, sizeof mr);
    mr.imr_address.s_addr = htonl(INADDR_LOOPBACK);
    mr.imr_ifindex = (int)if_nametoindex("lo");
    assert_int_equal(setsockopt(s, IPPROTO_IP, IP_MULTICAST_IF, &mr, sizeof mr), 0);
    int ttl = 0;
    assert_int_equal(setsockopt(s, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl), 0);
    struct sockaddr_in to;
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_port = htons((uint16_t)g_port);
    inet_pton(AF_INET, LINDY_CAN_LOOPBACK_GROUP, &to.sin_addr);

    uint8_t d[64];
    int bad = 0;
#define INJECT(len)                                                                                \
    if (sendto(s, d, (len), 0, (struct sockaddr *)&to, sizeof to) != (ssize_t)(len))               \
        fail_msg("injecting a %d-byte datagram: %s", (int)(len), strerror(errno))
    put_dgram(d, 0x123, 8);
    INJECT(0); bad++;                                   /* empty */
    INJECT(27); bad++;                                  /* short */
    INJECT(29); bad++;                                  /* long */
    INJECT(64); bad++;                                  /* much longer */
    d[0] = 'X'; INJECT(28); bad++;                      /* magic */
    put_dgram(d, 0x123, 8); d[3] = 2; INJECT(28); bad++; /* version */
    put_dgram(d, 0x123, 9); INJECT(28); bad++;           /* dlc > 8 */
    put_dgram(d, 0x123, 255); INJECT(28); bad++;
    put_dgram(d, 0x800, 1); INJECT(28); bad++;           /* 11-bit id out of range */
    put_dgram(d, 0xFFFFFFFF, 1); INJECT(28); bad++;      /* every flag */
    put_dgram(d, 0x181, 3); d[17] = 0x55; INJECT(28);    /* valid: reserved bytes are ignored */
    put_dgram(d, LINDY_CAN_ERR_FLAG | 0x4, 8); INJECT(28); /* valid error frame */
#undef INJECT
    close(s);

    lindy_can_frame_t f;
    recv_wait(bus, &f, "valid datagram after malformed ones");
    assert_int_equal(f.id, 0x181);
    assert_int_equal(f.dlc, 3);
    assert_int_equal(f.data[0], 0xA0);
    assert_int_equal(f.data[2], 0xA2);
    recv_wait(bus, &f, "error frame");
    assert_int_equal(f.id, LINDY_CAN_ERR_FLAG | 0x4);
    expect_empty(bus, "after injection");
    lindy_can_stats_t st;
    lindy_can_stats(bus, &st);
    assert_int_equal(st.rx_malformed, bad);
    assert_int_equal(st.rx_bad_size, 4);
    assert_int_equal(st.rx_bad_header, 2);
    assert_int_equal(st.rx_bad_frame, 4);
    assert_int_equal(st.rx, 2);
    assert_int_equal(st.rx_err_frames, 1);
    assert_int_equal(st.rx_errors, 0);
    lindy_can_close(bus);
}

int main(void)
{
    can_spec_init();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_empty_bus_does_not_block),
        cmocka_unit_test(test_many_nodes_order_no_self),
        cmocka_unit_test(test_burst_in_order),
        cmocka_unit_test(test_malformed_datagrams),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
