/* Tests of hal/lcm_link: the wire types and the link over liblcm 1.3.1.
 *
 * Round trips fill every field with random bit patterns (NaN payloads
 * included) so that "survives" means bit-exact. Network cases run over the
 * default loopback udpm URL in this one process, on channels prefixed with
 * the pid so that parallel runs on the same multicast group do not mix.
 * Every wait is bounded; a host without a multicast route fails with a
 * message saying so instead of hanging.
 *
 * The allocation check uses a private udpm port: liblcm caches a handler
 * list the first time it sees a channel name, including names published by
 * other processes on the group, and a test run next to others would count
 * those one-time allocations.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../../hal/lcm_link.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define WAIT_MS 2000     /* longest wait for messages that were published locally */
#define ALLOC_WARMUP 200 /* round trips before counting: first-message caches, socket buffers */
#define ALLOC_MEASURED 500

static char g_prefix[32];

static void channel(char *out, size_t n, const char *name) { snprintf(out, n, "%s%s", g_prefix, name); }

//---------------------------------------------------------------- message fillers

static void fill_bits(void *p, size_t n, test_rng_t *r)
{
    uint8_t *b = p;
    for (size_t i = 0; i < n; i++) b[i] = (uint8_t)test_rng_u64(r);
}

static void fill_gt(lindy_ground_truth_t *m, test_rng_t *r)
{
    memset(m, 0, sizeof *m);
    fill_bits(&m->timestamp_us, sizeof m->timestamp_us, r);
    fill_bits(&m->seq, sizeof m->seq, r);
    fill_bits(&m->n_legs, sizeof m->n_legs, r);
    fill_bits(m->pose, sizeof m->pose, r);
    fill_bits(m->pose_vel, sizeof m->pose_vel, r);
    fill_bits(m->pose_acc, sizeof m->pose_acc, r);
    fill_bits(m->q, sizeof m->q, r);
    fill_bits(m->qd, sizeof m->qd, r);
    fill_bits(m->x_p, sizeof m->x_p, r);
    fill_bits(m->x_a, sizeof m->x_a, r);
    fill_bits(m->x_e, sizeof m->x_e, r);
    fill_bits(m->tau_applied, sizeof m->tau_applied, r);
    fill_bits(&m->loop_violation_m, sizeof m->loop_violation_m, r);
    fill_bits(&m->rejected_inputs, sizeof m->rejected_inputs, r);
    fill_bits(&m->bus_load, sizeof m->bus_load, r);
}

static void fill_tick(lindy_sim_tick_t *m, test_rng_t *r)
{
    memset(m, 0, sizeof *m);
    fill_bits(&m->timestamp_us, sizeof m->timestamp_us, r);
    fill_bits(&m->seq, sizeof m->seq, r);
    fill_bits(&m->period_us, sizeof m->period_us, r);
}

static void fill_ack(lindy_sim_ack_t *m, test_rng_t *r)
{
    memset(m, 0, sizeof *m);
    fill_bits(&m->timestamp_us, sizeof m->timestamp_us, r);
    fill_bits(&m->seq, sizeof m->seq, r);
    fill_bits(m->tau_cmd, sizeof m->tau_cmd, r);
    fill_bits(&m->tau_valid, sizeof m->tau_valid, r);
}

//---------------------------------------------------------------- link helpers

static int64_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/** Handles messages until *counter reaches want or budget_ms pass; 1 when reached. */
static int pump_until(lindy_lcm_link_t *l, const uint64_t *counter, uint64_t want, int budget_ms)
{
    int64_t end = now_ms() + budget_ms;
    while (*counter < want) {
        if (now_ms() > end) return 0;
        int n = lindy_lcm_handle(l, 10);
        if (n < 0) fail_msg("lindy_lcm_handle: %s", lindy_lcm_strerror(n));
    }
    return 1;
}

/** Handles until total messages (good or bad) were dispatched; 1 when reached. */
static int pump_count(lindy_lcm_link_t *l, int want, int budget_ms)
{
    int64_t end = now_ms() + budget_ms;
    int got = 0;
    while (got < want && now_ms() <= end) {
        int n = lindy_lcm_handle(l, 10);
        if (n < 0) fail_msg("lindy_lcm_handle: %s", lindy_lcm_strerror(n));
        got += n;
    }
    return got >= want;
}

static void open_or_fail(lindy_lcm_link_t *l, const char *url)
{
    char err[256];
    int rc = lindy_lcm_open(l, url, err, sizeof err);
    if (rc != LINDY_LCM_OK) fail_msg("cannot open LCM (%s): %s", lindy_lcm_strerror(rc), err);
}

static void fail_no_multicast(const lindy_lcm_link_t *l)
{
    fail_msg("no message came back over %s within %d ms: multicast loopback does not work on this host "
             "(try: ip route add 224.0.0.0/4 dev lo)",
             l->url, WAIT_MS);
}

//---------------------------------------------------------------- encode / decode

static void test_roundtrip_ground_truth(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 1);
    uint8_t buf[LINDY_LCM_SIZE_GROUND_TRUTH];
    for (int k = 0; k < 100; k++) {
        lindy_ground_truth_t a, b;
        fill_gt(&a, &r);
        memset(&b, 0, sizeof b);
        assert_int_equal(lindy_ground_truth_t_encode(buf, 0, sizeof buf, &a), LINDY_LCM_SIZE_GROUND_TRUTH);
        assert_int_equal(lindy_ground_truth_t_decode(buf, 0, sizeof buf, &b), LINDY_LCM_SIZE_GROUND_TRUTH);
        assert_memory_equal(&a, &b, sizeof a);
    }
}

static void test_roundtrip_sim_tick(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 2);
    uint8_t buf[LINDY_LCM_SIZE_SIM_TICK];
    for (int k = 0; k < 100; k++) {
        lindy_sim_tick_t a, b;
        fill_tick(&a, &r);
        memset(&b, 0, sizeof b);
        assert_int_equal(lindy_sim_tick_t_encode(buf, 0, sizeof buf, &a), LINDY_LCM_SIZE_SIM_TICK);
        assert_int_equal(lindy_sim_tick_t_decode(buf, 0, sizeof buf, &b), LINDY_LCM_SIZE_SIM_TICK);
        assert_memory_equal(&a, &b, sizeof a);
    }
}

static void test_roundtrip_sim_ack(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 3);
    uint8_t buf[LINDY_LCM_SIZE_SIM_ACK];
    for (int k = 0; k < 100; k++) {
        lindy_sim_ack_t a, b;
        fill_ack(&a, &r);
        memset(&b, 0, sizeof b);
        assert_int_equal(lindy_sim_ack_t_encode(buf, 0, sizeof buf, &a), LINDY_LCM_SIZE_SIM_ACK);
        assert_int_equal(lindy_sim_ack_t_decode(buf, 0, sizeof buf, &b), LINDY_LCM_SIZE_SIM_ACK);
        assert_memory_equal(&a, &b, sizeof a);
    }
}

/* The fixed layout is what lets the link size its buffer at compile time. */
static void fill_req(lindy_roi_request_t *m, test_rng_t *r)
{
    memset(m, 0, sizeof *m);
    fill_bits(&m->timestamp_us, sizeof m->timestamp_us, r);
    fill_bits(&m->seq, sizeof m->seq, r);
    fill_bits(&m->start_us, sizeof m->start_us, r);
    fill_bits(&m->x, sizeof m->x, r);
    fill_bits(&m->y, sizeof m->y, r);
    fill_bits(&m->w, sizeof m->w, r);
    fill_bits(&m->h, sizeof m->h, r);
    fill_bits(&m->exposure_us, sizeof m->exposure_us, r);
}

static void fill_frame(lindy_roi_frame_t *m, test_rng_t *r)
{
    memset(m, 0, sizeof *m);
    fill_bits(&m->timestamp_us, sizeof m->timestamp_us, r);
    fill_bits(&m->seq, sizeof m->seq, r);
    fill_bits(&m->exposure_start_us, sizeof m->exposure_start_us, r);
    fill_bits(&m->exposure_end_us, sizeof m->exposure_end_us, r);
    fill_bits(&m->x, sizeof m->x, r);
    fill_bits(&m->y, sizeof m->y, r);
    fill_bits(&m->w, sizeof m->w, r);
    fill_bits(&m->h, sizeof m->h, r);
    fill_bits(&m->status, sizeof m->status, r);
    fill_bits(&m->error_count, sizeof m->error_count, r);
    fill_bits(m->pixels, sizeof m->pixels, r);
}

static lindy_roi_frame_t g_frame_a, g_frame_b, g_frame_rx;
static uint8_t g_frame_buf[LINDY_LCM_SIZE_ROI_FRAME];

static void test_roundtrip_roi(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 4);
    uint8_t buf[LINDY_LCM_SIZE_ROI_REQUEST];
    for (int k = 0; k < 20; k++) {
        lindy_roi_request_t a, b;
        fill_req(&a, &r);
        memset(&b, 0, sizeof b);
        assert_int_equal(lindy_roi_request_t_encoded_size(&a), LINDY_LCM_SIZE_ROI_REQUEST);
        assert_int_equal(lindy_roi_request_t_encode(buf, 0, sizeof buf, &a), LINDY_LCM_SIZE_ROI_REQUEST);
        assert_int_equal(lindy_roi_request_t_decode(buf, 0, sizeof buf, &b), LINDY_LCM_SIZE_ROI_REQUEST);
        assert_memory_equal(&a, &b, sizeof a);
        fill_frame(&g_frame_a, &r);
        memset(&g_frame_b, 0, sizeof g_frame_b);
        assert_int_equal(lindy_roi_frame_t_encoded_size(&g_frame_a), LINDY_LCM_SIZE_ROI_FRAME);
        assert_int_equal(lindy_roi_frame_t_encode(g_frame_buf, 0, sizeof g_frame_buf, &g_frame_a),
                         LINDY_LCM_SIZE_ROI_FRAME);
        assert_int_equal(lindy_roi_frame_t_decode(g_frame_buf, 0, sizeof g_frame_buf, &g_frame_b),
                         LINDY_LCM_SIZE_ROI_FRAME);
        assert_memory_equal(&g_frame_a, &g_frame_b, sizeof g_frame_a);
    }
    assert_true(LINDY_LCM_TX_MAX >= LINDY_LCM_SIZE_ROI_FRAME && LINDY_LCM_TX_MAX >= LINDY_LCM_SIZE_GROUND_TRUTH);
}

/* Request and frame through the link helpers on udpm: a 16 KB frame is one
 * datagram and arrives whole. */
static void test_roi_over_link(void **state)
{
    (void)state;
    lindy_lcm_link_t l;
    open_or_fail(&l, NULL);
    char ch_req[64], ch_frame[64];
    channel(ch_req, sizeof ch_req, "ROI_REQUEST");
    channel(ch_frame, sizeof ch_frame, "ROI_FRAME");
    lindy_lcm_sub_t sreq, sframe;
    lindy_roi_request_t rx_req;
    assert_int_equal(lindy_lcm_subscribe_roi_request(&l, &sreq, ch_req, &rx_req, NULL, NULL), 0);
    assert_int_equal(lindy_lcm_subscribe_roi_frame(&l, &sframe, ch_frame, &g_frame_rx, NULL, NULL), 0);
    test_rng_t r;
    test_rng_seed(&r, 5);
    for (int k = 0; k < 5; k++) {
        lindy_roi_request_t q;
        fill_req(&q, &r);
        q.seq = k;
        fill_frame(&g_frame_a, &r);
        g_frame_a.seq = k;
        assert_int_equal(lindy_lcm_publish_roi_request(&l, ch_req, &q), 0);
        assert_int_equal(lindy_lcm_publish_roi_frame(&l, ch_frame, &g_frame_a), 0);
        assert_true(pump_until(&l, &sreq.stats.received, (uint64_t)k + 1, WAIT_MS));
        assert_true(pump_until(&l, &sframe.stats.received, (uint64_t)k + 1, WAIT_MS));
        assert_memory_equal(&q, &rx_req, sizeof q);
        assert_memory_equal(&g_frame_a, &g_frame_rx, sizeof g_frame_a);
    }
    assert_int_equal(sframe.stats.decode_errors + sframe.stats.gaps, 0);
    lindy_lcm_close(&l);
}

static void test_encoded_sizes_constant(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 4);
    lindy_ground_truth_t gt;
    lindy_sim_tick_t tick;
    lindy_sim_ack_t ack;
    memset(&gt, 0, sizeof gt);
    memset(&tick, 0, sizeof tick);
    memset(&ack, 0, sizeof ack);
    for (int k = 0; k < 20; k++) {
        assert_int_equal(lindy_ground_truth_t_encoded_size(&gt), LINDY_LCM_SIZE_GROUND_TRUTH);
        assert_int_equal(lindy_sim_tick_t_encoded_size(&tick), LINDY_LCM_SIZE_SIM_TICK);
        assert_int_equal(lindy_sim_ack_t_encoded_size(&ack), LINDY_LCM_SIZE_SIM_ACK);
        fill_gt(&gt, &r);
        fill_tick(&tick, &r);
        fill_ack(&ack, &r);
    }
    assert_true(LINDY_LCM_TX_MAX >= LINDY_LCM_SIZE_SIM_TICK && LINDY_LCM_TX_MAX >= LINDY_LCM_SIZE_SIM_ACK);
    assert_int_equal(LINDY_GROUND_TRUTH_T_NUM_MOTORS, LINDY_WIRE_NUM_MOTORS);
    assert_int_equal(LINDY_GROUND_TRUTH_T_POSE_DIM, LINDY_WIRE_POSE_DIM);
    assert_int_equal(sizeof gt.q / sizeof gt.q[0], LINDY_GROUND_TRUTH_T_NUM_MOTORS);
    assert_int_equal(sizeof gt.tau_applied / sizeof gt.tau_applied[0], LINDY_GROUND_TRUTH_T_NUM_MOTORS);
    assert_int_equal(sizeof gt.pose / sizeof gt.pose[0], LINDY_GROUND_TRUTH_T_POSE_DIM);
    assert_int_equal(sizeof gt.pose_acc / sizeof gt.pose_acc[0], LINDY_GROUND_TRUTH_T_POSE_DIM);
    assert_int_equal(sizeof gt.x_p / sizeof gt.x_p[0], LINDY_GROUND_TRUTH_T_DIR_LEN);
    assert_int_equal(sizeof gt.x_a / sizeof gt.x_a[0], 3 * LINDY_GROUND_TRUTH_T_NUM_MOTORS);
    assert_int_equal(sizeof ack.tau_cmd / sizeof ack.tau_cmd[0], LINDY_SIM_ACK_T_NUM_MOTORS);
    lindy_ctl_telemetry_t tel;
    lindy_rig_io_t rig;
    assert_int_equal(LINDY_CTL_TELEMETRY_T_NUM_MOTORS, LINDY_WIRE_NUM_MOTORS);
    assert_int_equal(LINDY_CTL_TELEMETRY_T_POSE_DIM, LINDY_WIRE_POSE_DIM);
    assert_int_equal(sizeof tel.tau_cmd / sizeof tel.tau_cmd[0], LINDY_WIRE_NUM_MOTORS);
    assert_int_equal(sizeof tel.pose_est / sizeof tel.pose_est[0], LINDY_WIRE_POSE_DIM);
    assert_int_equal(sizeof tel.pose_acc / sizeof tel.pose_acc[0], LINDY_WIRE_POSE_DIM);
    assert_int_equal(sizeof rig.ee_pose / sizeof rig.ee_pose[0], LINDY_WIRE_POSE_DIM);
    /* the masks hold a bit per motor */
    assert_true((1 << LINDY_WIRE_NUM_MOTORS) - 1 <= INT8_MAX);
}

/* X4 to the wire and back: theta_z at index 5, r_x = r_y = 0 exactly, the way back the identity
 * for every X4 (a copy, no wrap of theta into [-pi, pi]); a pose with r_x or r_y not 0 refused
 * and the output left as it was. */
static void test_wire_pose(void **state)
{
    (void)state;
    const double x[4] = { 0.1, -0.2, -0.85, 7.5 };
    double w[LINDY_WIRE_POSE_DIM], back[4] = { 0 };
    lindy_wire_from_x4(x, w);
    assert_true(w[0] == 0.1 && w[1] == -0.2 && w[2] == -0.85 && w[3] == 0 && w[4] == 0 && w[5] == 7.5);
    assert_int_equal(lindy_wire_to_x4(w, back), 0);
    assert_memory_equal(back, x, sizeof x);
    const double keep[4] = { 9, 9, 9, 9 };
    for (int j = 3; j <= 4; j++) {
        double bad[LINDY_WIRE_POSE_DIM], out[4] = { 9, 9, 9, 9 };
        memcpy(bad, w, sizeof bad);
        bad[j] = 1e-300;
        assert_int_equal(lindy_wire_to_x4(bad, out), -1);
        assert_memory_equal(out, keep, sizeof keep);
        bad[j] = NAN;
        assert_int_equal(lindy_wire_to_x4(bad, out), -1);
    }
    /* a free rotation's r is log R: pi long at most, along any axis */
    double r[LINDY_WIRE_POSE_DIM] = { 0.1, 0.2, 0.5, 0, 0, 0 };
    const double pi = 3.14159265358979323846;
    r[3] = pi * 0.6, r[4] = -pi * 0.8;
    assert_int_equal(lindy_wire_rot_ok(r), 1);
    r[4] = -pi * 0.81;
    assert_int_equal(lindy_wire_rot_ok(r), 0);
    r[4] = NAN;
    assert_int_equal(lindy_wire_rot_ok(r), 0);
}

//---------------------------------------------------------------- URL and errors

static void test_url_build(void **state)
{
    (void)state;
    char u[LINDY_LCM_URL_MAX];
    assert_int_equal(lindy_lcm_url_build(u, sizeof u, NULL), 0);
    assert_string_equal(u, "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
    assert_int_equal(lindy_lcm_url_build(u, sizeof u, "udpm://239.255.76.67:7700"), 0);
    assert_string_equal(u, "udpm://239.255.76.67:7700?recv_buf_size=4194304");
    assert_int_equal(lindy_lcm_url_build(u, sizeof u, "udpm://239.255.76.67:7667?recv_buf_size=1000&ttl=0"), 0);
    assert_string_equal(u, "udpm://239.255.76.67:7667?recv_buf_size=1000&ttl=0");
    assert_int_equal(lindy_lcm_url_build(u, sizeof u, "memq://"), 0);
    assert_string_equal(u, "memq://");
    char longurl[LINDY_LCM_URL_MAX + 8];
    memset(longurl, 'a', sizeof longurl - 1);
    longurl[sizeof longurl - 1] = '\0';
    assert_int_equal(lindy_lcm_url_build(u, sizeof u, longurl), LINDY_LCM_EURL);
    assert_int_equal(lindy_lcm_url_build(u, 0, NULL), LINDY_LCM_EARG);
}

static void test_invalid_url(void **state)
{
    (void)state;
    lindy_lcm_link_t l;
    char err[256];
    assert_int_equal(lindy_lcm_open(&l, "nosuchprovider://x", err, sizeof err), LINDY_LCM_ECREATE);
    assert_non_null(strstr(err, "lcm_create failed"));
    assert_non_null(strstr(err, "nosuchprovider://x"));
    assert_null(l.lcm);
    lindy_sim_tick_t tick;
    memset(&tick, 0, sizeof tick);
    assert_int_equal(lindy_lcm_publish_sim_tick(&l, NULL, &tick), LINDY_LCM_ECLOSED);
    assert_int_equal(lindy_lcm_handle(&l, 0), LINDY_LCM_ECLOSED);
    assert_int_equal(lindy_lcm_fileno(&l), LINDY_LCM_ECLOSED);
    lindy_lcm_close(&l);
    assert_int_equal(lindy_lcm_open(NULL, NULL, err, sizeof err), LINDY_LCM_EARG);
}

//---------------------------------------------------------------- publish -> receive

static int g_cb_calls;
static void count_cb(const lindy_lcm_sub_t *sub, void *user)
{
    (void)sub;
    (void)user;
    g_cb_calls++;
}

static void roundtrip_all_types(const char *url, int n)
{
    lindy_lcm_link_t l;
    open_or_fail(&l, url);
    assert_true(lindy_lcm_fileno(&l) >= 0);
    char ch_gt[64], ch_tick[64], ch_ack[64];
    channel(ch_gt, sizeof ch_gt, LINDY_LCM_CH_GROUND_TRUTH);
    channel(ch_tick, sizeof ch_tick, LINDY_LCM_CH_SIM_TICK);
    channel(ch_ack, sizeof ch_ack, LINDY_LCM_CH_SIM_ACK);
    lindy_lcm_sub_t s_gt, s_tick, s_ack;
    lindy_ground_truth_t rx_gt, tx_gt;
    lindy_sim_tick_t rx_tick, tx_tick;
    lindy_sim_ack_t rx_ack, tx_ack;
    g_cb_calls = 0;
    assert_int_equal(lindy_lcm_subscribe_ground_truth(&l, &s_gt, ch_gt, &rx_gt, count_cb, NULL), 0);
    assert_int_equal(lindy_lcm_subscribe_sim_tick(&l, &s_tick, ch_tick, &rx_tick, NULL, NULL), 0);
    assert_int_equal(lindy_lcm_subscribe_sim_ack(&l, &s_ack, ch_ack, &rx_ack, NULL, NULL), 0);
    test_rng_t r;
    test_rng_seed(&r, 5);
    for (int k = 0; k < n; k++) {
        fill_gt(&tx_gt, &r);
        fill_tick(&tx_tick, &r);
        fill_ack(&tx_ack, &r);
        tx_gt.seq = tx_tick.seq = tx_ack.seq = k;
        assert_int_equal(lindy_lcm_publish_ground_truth(&l, ch_gt, &tx_gt), 0);
        assert_int_equal(lindy_lcm_publish_sim_tick(&l, ch_tick, &tx_tick), 0);
        assert_int_equal(lindy_lcm_publish_sim_ack(&l, ch_ack, &tx_ack), 0);
    }
    if (!pump_until(&l, &s_gt.stats.received, (uint64_t)n, WAIT_MS) ||
        !pump_until(&l, &s_tick.stats.received, (uint64_t)n, WAIT_MS) ||
        !pump_until(&l, &s_ack.stats.received, (uint64_t)n, WAIT_MS)) {
        print_error("received gt %lu tick %lu ack %lu of %d\n", (unsigned long)s_gt.stats.received,
                    (unsigned long)s_tick.stats.received, (unsigned long)s_ack.stats.received, n);
        fail_no_multicast(&l);
    }
    assert_memory_equal(&rx_gt, &tx_gt, sizeof tx_gt);
    assert_memory_equal(&rx_tick, &tx_tick, sizeof tx_tick);
    assert_memory_equal(&rx_ack, &tx_ack, sizeof tx_ack);
    assert_int_equal(g_cb_calls, n);
    const lindy_lcm_rx_stats_t *all[3] = {&s_gt.stats, &s_tick.stats, &s_ack.stats};
    for (int i = 0; i < 3; i++) {
        assert_int_equal(all[i]->received, n);
        assert_int_equal(all[i]->gaps + all[i]->lost + all[i]->duplicates + all[i]->out_of_order, 0);
        assert_int_equal(all[i]->decode_errors, 0);
        assert_int_equal(all[i]->last_seq, n - 1);
    }
    lindy_lcm_close(&l);
}

static void test_udpm_roundtrip(void **state)
{
    (void)state;
    roundtrip_all_types(NULL, 100);
}

/* memq:// is the in-memory backend: the same code path without a network. */
static void test_memq_roundtrip(void **state)
{
    (void)state;
    roundtrip_all_types("memq://", 100);
}

static void publish_tick_seq(lindy_lcm_link_t *l, const char *ch, int64_t seq)
{
    lindy_sim_tick_t t;
    memset(&t, 0, sizeof t);
    t.seq = seq;
    t.timestamp_us = (int64_t)((uint64_t)seq * 2000); /* wraps for the forged 2^62 */
    t.period_us = 2000;
    assert_int_equal(lindy_lcm_publish_sim_tick(l, ch, &t), 0);
}

static void test_gap_counting(void **state)
{
    (void)state;
    lindy_lcm_link_t l;
    open_or_fail(&l, NULL);
    char ch[64];
    channel(ch, sizeof ch, "GAPS");
    lindy_lcm_sub_t s;
    lindy_sim_tick_t rx;
    assert_int_equal(lindy_lcm_subscribe_sim_tick(&l, &s, ch, &rx, NULL, NULL), 0);
    const int64_t seqs[] = {1, 2, 3, 5, 6, 6, 4};
    const int n = (int)(sizeof seqs / sizeof seqs[0]);
    for (int i = 0; i < n; i++) publish_tick_seq(&l, ch, seqs[i]);
    if (!pump_until(&l, &s.stats.received, (uint64_t)n, WAIT_MS)) fail_no_multicast(&l);
    assert_int_equal(s.stats.received, 7);
    assert_int_equal(s.stats.gaps, 1);
    assert_int_equal(s.stats.lost, 1);
    assert_int_equal(s.stats.duplicates, 1);
    assert_int_equal(s.stats.out_of_order, 1);
    assert_int_equal(s.stats.last_seq, 6);
    assert_int_equal(rx.seq, 4);
    lindy_lcm_rx_reset(&s.stats);
    assert_int_equal(s.stats.received + s.stats.gaps + (uint64_t)s.stats.have_seq, 0);
    lindy_lcm_close(&l);
}

static void test_malformed_messages(void **state)
{
    (void)state;
    lindy_lcm_link_t l;
    open_or_fail(&l, NULL);
    char ch[64];
    channel(ch, sizeof ch, "BAD");
    lindy_lcm_sub_t s;
    lindy_ground_truth_t rx;
    memset(&rx, 0, sizeof rx);
    assert_int_equal(lindy_lcm_subscribe_ground_truth(&l, &s, ch, &rx, NULL, NULL), 0);

    test_rng_t r;
    test_rng_seed(&r, 6);
    lindy_ground_truth_t good;
    fill_gt(&good, &r);
    good.seq = 42;
    uint8_t gt_bytes[LINDY_LCM_SIZE_GROUND_TRUTH + 1];
    assert_int_equal(lindy_ground_truth_t_encode(gt_bytes, 0, LINDY_LCM_SIZE_GROUND_TRUTH, &good),
                     LINDY_LCM_SIZE_GROUND_TRUTH);
    gt_bytes[LINDY_LCM_SIZE_GROUND_TRUTH] = 0x5a;
    lindy_sim_tick_t tick;
    memset(&tick, 0, sizeof tick);
    uint8_t tick_bytes[LINDY_LCM_SIZE_SIM_TICK];
    assert_int_equal(lindy_sim_tick_t_encode(tick_bytes, 0, sizeof tick_bytes, &tick), LINDY_LCM_SIZE_SIM_TICK);

    /* wrong fingerprint, truncated, trailing byte, 3 bytes, empty */
    assert_int_equal(lcm_publish(l.lcm, ch, tick_bytes, sizeof tick_bytes), 0);
    assert_int_equal(lcm_publish(l.lcm, ch, gt_bytes, LINDY_LCM_SIZE_GROUND_TRUTH - 10), 0);
    assert_int_equal(lcm_publish(l.lcm, ch, gt_bytes, LINDY_LCM_SIZE_GROUND_TRUTH + 1), 0);
    assert_int_equal(lcm_publish(l.lcm, ch, gt_bytes, 3), 0);
    assert_int_equal(lcm_publish(l.lcm, ch, gt_bytes, 0), 0);
    assert_int_equal(lindy_lcm_publish_ground_truth(&l, ch, &good), 0);
    if (!pump_count(&l, 6, WAIT_MS)) fail_no_multicast(&l);
    assert_int_equal(s.stats.decode_errors, 5);
    assert_int_equal(s.stats.rejected[LINDY_LCM_REJ_DECODE], 5);
    assert_int_equal(s.stats.received, 1);
    assert_int_equal(s.stats.last_seq, 42);
    assert_memory_equal(&rx, &good, sizeof good);
    lindy_lcm_close(&l);
}

/* A check refuses tick seqs above 100: the refused ones are counted by reason and touch
 * neither the caller's struct, nor the seq statistics, nor the callback. */
static int g_calls;
static void count_call(const lindy_lcm_sub_t *sub, void *user)
{
    (void)sub;
    (void)user;
    g_calls++;
}
static lindy_lcm_reject_t tick_window(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    assert_ptr_equal(user, &g_calls);
    const lindy_sim_tick_t *t = msg;
    if (t->seq > 100) return LINDY_LCM_REJ_SEQ;
    return t->timestamp_us == t->seq * 2000 ? LINDY_LCM_REJ_NONE : LINDY_LCM_REJ_TIMESTAMP;
}

static void test_check_refuses_before_use(void **state)
{
    (void)state;
    lindy_lcm_link_t l;
    open_or_fail(&l, NULL);
    char ch[64];
    channel(ch, sizeof ch, "CHECK");
    lindy_lcm_sub_t s;
    lindy_sim_tick_t rx;
    assert_int_equal(lindy_lcm_subscribe_sim_tick(&l, &s, ch, &rx, count_call, &g_calls), 0);
    assert_int_equal(lindy_lcm_set_check(&s, tick_window), 0);
    assert_int_equal(lindy_lcm_set_check(NULL, tick_window), LINDY_LCM_EARG);
    g_calls = 0;
    publish_tick_seq(&l, ch, 1);
    publish_tick_seq(&l, ch, (int64_t)1 << 62);
    lindy_sim_tick_t bad = { .seq = 3, .timestamp_us = 1, .period_us = 2000 };
    assert_int_equal(lindy_lcm_publish_sim_tick(&l, ch, &bad), 0);
    publish_tick_seq(&l, ch, 2);
    if (!pump_count(&l, 4, WAIT_MS)) fail_no_multicast(&l);
    assert_int_equal(s.stats.received, 2);
    assert_int_equal(g_calls, 2);
    assert_int_equal(rx.seq, 2);
    assert_int_equal(s.stats.last_seq, 2);
    assert_int_equal(s.stats.gaps, 0);
    assert_int_equal(s.stats.rejected[LINDY_LCM_REJ_SEQ], 1);
    assert_int_equal(s.stats.rejected[LINDY_LCM_REJ_TIMESTAMP], 1);
    assert_int_equal(lindy_lcm_rejected_total(&s.stats), 2);
    char js[128];
    assert_true(lindy_lcm_rejected_json(&s.stats, js, sizeof js) > 0);
    assert_string_equal(js, "{\"seq\": 1, \"timestamp\": 1}");
    assert_int_equal(lindy_lcm_rejected_json(&s.stats, js, 8), -1);
    assert_string_equal(lindy_lcm_reject_name(LINDY_LCM_REJ_DECODE), "decode");
    lindy_lcm_close(&l);
}

//---------------------------------------------------------------- allocations

typedef struct alloc_rig {
    lindy_lcm_link_t link;
    char ch_gt[64], ch_tick[64], ch_ack[64];
    lindy_lcm_sub_t s_gt, s_tick, s_ack;
    lindy_ground_truth_t gt;
    lindy_sim_tick_t tick;
    lindy_sim_ack_t ack;
} alloc_rig_t;

static alloc_rig_t g_rig; /* large for the stack, and the cycle path keeps messages in static storage too */

/** One lockstep-like exchange: tick, ack, ground truth, each received before the next. */
static int rig_exchange(alloc_rig_t *g, int64_t seq)
{
    g->tick.seq = g->ack.seq = g->gt.seq = seq;
    if (lindy_lcm_publish_sim_tick(&g->link, g->ch_tick, &g->tick) != 0) return 0;
    if (!pump_until(&g->link, &g->s_tick.stats.received, (uint64_t)seq + 1, WAIT_MS)) return 0;
    if (lindy_lcm_publish_sim_ack(&g->link, g->ch_ack, &g->ack) != 0) return 0;
    if (!pump_until(&g->link, &g->s_ack.stats.received, (uint64_t)seq + 1, WAIT_MS)) return 0;
    if (lindy_lcm_publish_ground_truth(&g->link, g->ch_gt, &g->gt) != 0) return 0;
    return pump_until(&g->link, &g->s_gt.stats.received, (uint64_t)seq + 1, WAIT_MS);
}

/** Opens g_rig on url, subscribes the three types and warms up; returns the next seq. */
static int64_t rig_open(alloc_rig_t *g, const char *url)
{
    memset(g, 0, sizeof *g);
    open_or_fail(&g->link, url);
    channel(g->ch_gt, sizeof g->ch_gt, "A_GT");
    channel(g->ch_tick, sizeof g->ch_tick, "A_TICK");
    channel(g->ch_ack, sizeof g->ch_ack, "A_ACK");
    assert_int_equal(lindy_lcm_subscribe_ground_truth(&g->link, &g->s_gt, g->ch_gt, &g->gt, NULL, NULL), 0);
    assert_int_equal(lindy_lcm_subscribe_sim_tick(&g->link, &g->s_tick, g->ch_tick, &g->tick, NULL, NULL), 0);
    assert_int_equal(lindy_lcm_subscribe_sim_ack(&g->link, &g->s_ack, g->ch_ack, &g->ack, NULL, NULL), 0);
    int64_t seq = 0;
    for (; seq < ALLOC_WARMUP; seq++)
        if (!rig_exchange(g, seq)) fail_no_multicast(&g->link);
    return seq;
}

/** Allocations counted over n exchanges (3 n messages) after the warm-up. */
static long rig_count_allocs(alloc_rig_t *g, int64_t seq, int n)
{
    long before = alloc_count_get();
    int ok = 1;
    for (int k = 0; ok && k < n; k++) ok = rig_exchange(g, seq + k);
    long allocs = alloc_count_get() - before;
    if (!ok) fail_no_multicast(&g->link);
    print_message("allocations: %ld in %d messages (%.4f per message), publish + handle over %s\n", allocs, 3 * n,
                  (double)allocs / (3.0 * n), g->link.url);
    return allocs;
}

static void test_zero_alloc_per_message(void **state)
{
    (void)state;
    if (!alloc_count_enabled()) skip(); /* the sanitizer owns malloc here; the plain build carries the check */
    alloc_rig_t *g = &g_rig;
    char url[96];
    /* below the ephemeral range (32768 and up), whose ports the kernel may hand to any socket */
    snprintf(url, sizeof url, "udpm://239.255.76.67:%d?ttl=0", 20000 + (int)(getpid() % 12000));
    int64_t seq = rig_open(g, url);
    assert_int_equal(rig_count_allocs(g, seq, ALLOC_MEASURED), 0);
    assert_int_equal(g->s_gt.stats.lost + g->s_tick.stats.lost + g->s_ack.stats.lost, 0);
    lindy_lcm_close(&g->link);

    /* Positive control: memq:// allocates inside liblcm on every message, so
     * a zero above is the path's, not a counter that sees nothing. */
    seq = rig_open(g, "memq://");
    assert_true(rig_count_allocs(g, seq, 20) >= 3 * 20);
    lindy_lcm_close(&g->link);
}

int main(void)
{
    snprintf(g_prefix, sizeof g_prefix, "LINDYTEST%d_", (int)getpid());
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_ground_truth),
        cmocka_unit_test(test_roundtrip_sim_tick),
        cmocka_unit_test(test_roundtrip_sim_ack),
        cmocka_unit_test(test_encoded_sizes_constant),
        cmocka_unit_test(test_roundtrip_roi),
        cmocka_unit_test(test_roi_over_link),
        cmocka_unit_test(test_wire_pose),
        cmocka_unit_test(test_url_build),
        cmocka_unit_test(test_invalid_url),
        cmocka_unit_test(test_udpm_roundtrip),
        cmocka_unit_test(test_memq_roundtrip),
        cmocka_unit_test(test_gap_counting),
        cmocka_unit_test(test_malformed_messages),
        cmocka_unit_test(test_check_refuses_before_use),
        cmocka_unit_test(test_zero_alloc_per_message),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
