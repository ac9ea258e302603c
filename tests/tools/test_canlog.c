/* tools/run/run_canlog.h, lindy-run's CAN tap: the sender of a frame by its COB-ID; the check
 * lindy-replay's reader applies to a recorded frame; the tap on a private loopback bus hearing
 * every frame another node sends, each on the cycle of the SYNC before it (in lockstep exactly,
 * in real time within the period), counted by sender; the bound; the candump -L file; and the
 * loss reckoned against the plant's own counts. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "../../tools/run/run_canlog.h"
#include "lindy_types.h"

static void test_origin(void **state)
{
    (void)state;
    static const struct { uint32_t id; int origin; } k[] = {
        { 0x000, LINDY_RUN_CAN_ORIGIN_MASTER }, { 0x080, LINDY_RUN_CAN_ORIGIN_MASTER },
        { 0x081, LINDY_RUN_CAN_ORIGIN_DRIVE },  { 0x0FF, LINDY_RUN_CAN_ORIGIN_DRIVE },
        { 0x181, LINDY_RUN_CAN_ORIGIN_DRIVE },  { 0x284, LINDY_RUN_CAN_ORIGIN_DRIVE },
        { 0x201, LINDY_RUN_CAN_ORIGIN_MASTER }, { 0x57F, LINDY_RUN_CAN_ORIGIN_MASTER },
        { 0x581, LINDY_RUN_CAN_ORIGIN_DRIVE },  { 0x601, LINDY_RUN_CAN_ORIGIN_MASTER },
        { 0x701, LINDY_RUN_CAN_ORIGIN_DRIVE },  { 0x77F, LINDY_RUN_CAN_ORIGIN_MASTER },
        { 0x100, LINDY_RUN_CAN_ORIGIN_UNKNOWN }, { 0x180, LINDY_RUN_CAN_ORIGIN_UNKNOWN },
        { 0x201 | LINDY_CAN_RTR_FLAG, LINDY_RUN_CAN_ORIGIN_UNKNOWN },
        { 0x181 | LINDY_CAN_EFF_FLAG, LINDY_RUN_CAN_ORIGIN_UNKNOWN },
        { LINDY_CAN_ERR_FLAG | 4, LINDY_RUN_CAN_ORIGIN_UNKNOWN },
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) assert_int_equal(lindy_run_can_origin(k[i].id), k[i].origin);
}

static lindy_canbus_frame_t good(void)
{
    lindy_canbus_frame_t m;
    memset(&m, 0, sizeof m);
    m.timestamp_us = 4000;
    m.seq = 7;
    m.id = 0x181;
    m.dlc = 6;
    m.data[0] = 0x31;
    m.data[5] = 0x1A;
    m.origin = LINDY_RUN_CAN_ORIGIN_DRIVE;
    return m;
}

static void test_check(void **state)
{
    (void)state;
    lindy_canbus_frame_t m = good();
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_NONE);
    assert_int_equal(lindy_run_check_can_frame(&m, 8, 10000), LINDY_LCM_REJ_SEQ);
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 3999), LINDY_LCM_REJ_TIMESTAMP);
    m.timestamp_us = -1;
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_TIMESTAMP);
    m = good(); m.dlc = 9;
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_RANGE);
    m = good(); m.flags = 8;
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_RANGE);
    m = good(); m.id = 0x800; /* beyond 11 bits without the extended flag */
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_RANGE);
    m = good(); m.data[6] = 1; /* past dlc */
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_RANGE);
    m = good(); m.origin = LINDY_RUN_CAN_ORIGIN_MASTER; /* a TPDO is a drive's */
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_RANGE);
    m = good(); m.flags = 1; m.id = 0x12345; m.origin = 0; /* extended: 29 bits, no CANopen sender */
    assert_int_equal(lindy_run_check_can_frame(&m, 7, 10000), LINDY_LCM_REJ_NONE);
}

static void send(lindy_can_t *tx, uint32_t id, int dlc, uint8_t b0)
{
    lindy_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = (uint8_t)dlc;
    f.data[0] = b0;
    assert_int_equal(lindy_can_send(tx, &f), 0);
}

static void nap_ms(int ms)
{
    const struct timespec ts = { 0, (long)ms * 1000000L };
    nanosleep(&ts, NULL);
}

/* A private loopback group and port for this process. */
static void bus_spec(char *spec, size_t n)
{
    const unsigned u = (unsigned)getpid();
    snprintf(spec, n, "loopback:239.254.%u.%u:%u", 200 + u % 50, u % 250 + 1, 21000 + u % 5000);
}

/* K cycles of SYNC, TPDO1 of node 1 and RPDO1 of node 1 after a boot of NMT and one SDO pair. */
#define K 300
static void run_tap(lindy_run_canlog_t *c, int realtime, long max_frames)
{
    char spec[64], err[256];
    bus_spec(spec, sizeof spec);
    assert_int_equal(lindy_run_canlog_open(c, spec, max_frames, realtime, err, sizeof err), 0);
    assert_int_equal(lindy_run_canlog_start(c), 0);
    lindy_can_t *tx = NULL;
    assert_int_equal(lindy_can_open(&tx, spec, NULL, 0), 0);
    send(tx, 0x000, 2, 0x82);
    send(tx, 0x601, 8, 0x40);
    send(tx, 0x581, 8, 0x43);
    for (int k = 0; k < K; k++) {
        send(tx, 0x080, 0, 0);
        send(tx, 0x181, 6, (uint8_t)k);
        send(tx, 0x201, 4, (uint8_t)k);
        if (k % 50 == 49) nap_ms(2); /* let the tap's thread run: the test is not a flood */
    }
    nap_ms(20);
    lindy_can_close(tx);
    lindy_run_canlog_stop(c);
}

static void test_tap_lockstep(void **state)
{
    (void)state;
    static lindy_run_canlog_t c;
    run_tap(&c, 0, 100000);
    assert_int_equal(c.n, 3 + 3 * K);
    assert_int_equal(c.syncs, K);
    assert_int_equal(c.from_master, 2 + 2 * K);
    assert_int_equal(c.from_drives, 1 + K);
    assert_int_equal(c.st.rx_overflow, 0);
    for (int i = 0; i < 3; i++) assert_int_equal(c.f[i].t_us, 0);
    for (int k = 0; k < K; k++)
        for (int j = 0; j < 3; j++) {
            const lindy_run_can_rec_t *r = &c.f[3 + 3 * k + j];
            assert_int_equal(r->t_us, (int64_t)k * LINDY_PERIOD_US);
            if (j) assert_int_equal(r->data[0], (uint8_t)k);
        }
    /* each frame as the LCM message passes the reader's check */
    for (long i = 0; i < c.n; i++) {
        lindy_canbus_frame_t m;
        lindy_run_canlog_msg(&c, i, &m);
        assert_int_equal(lindy_run_check_can_frame(&m, i, (int64_t)K * LINDY_PERIOD_US), LINDY_LCM_REJ_NONE);
        assert_true(m.recv_utime > 1000000000LL * 1000000LL); /* after 2001 on the wall clock */
    }
    /* the candump -L file */
    char path[] = "/tmp/lindy-test-canlog.XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    const int64_t epoch = 1700000000LL * 1000000LL + 123456;
    assert_int_equal(lindy_run_canlog_write(&c, path, epoch), 0);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[128];
    long lines = 0;
    while (fgets(line, sizeof line, f)) {
        if (lines == 0) assert_string_equal(line, "(1700000000.123456) loopback 000#8200\n");
        if (lines == 3 + 3 * 2) assert_string_equal(line, "(1700000000.127456) loopback 080#\n");
        if (lines == 3 + 3 * 2 + 1) assert_string_equal(line, "(1700000000.127456) loopback 181#020000000000\n");
        lines++;
    }
    fclose(f);
    unlink(path);
    assert_int_equal(lines, c.n);
    lindy_run_canlog_free(&c);
}

static void test_tap_realtime(void **state)
{
    (void)state;
    static lindy_run_canlog_t c;
    run_tap(&c, 1, 100000);
    assert_int_equal(c.n, 3 + 3 * K);
    for (int k = 0; k < K; k++)
        for (int j = 0; j < 3; j++) {
            const int64_t t = c.f[3 + 3 * k + j].t_us, t0 = (int64_t)k * LINDY_PERIOD_US;
            assert_true(t >= t0 && t < t0 + LINDY_PERIOD_US);
            if (j == 0) assert_int_equal(t, t0);
        }
    for (long i = 1; i < c.n; i++) assert_true(c.f[i].t_us >= c.f[i - 1].t_us);
    lindy_run_canlog_free(&c);
}

/* Beyond the bound frames are counted, not kept, and they are lost. */
static void test_bound(void **state)
{
    (void)state;
    static lindy_run_canlog_t c;
    run_tap(&c, 0, 100);
    assert_int_equal(c.n, 100);
    assert_int_equal(c.beyond, 3 + 3 * K - 100);
    lindy_run_canlog_compare(&c, "/nonexistent/plant.log");
    assert_int_equal(c.lost, 3 + 3 * K - 100);
    assert_int_equal(c.plant_tx, -1);
    lindy_run_canlog_free(&c);
}

/* The plant's summary line: what it counted and the tap did not hear is lost. */
static void test_compare(void **state)
{
    (void)state;
    static lindy_run_canlog_t c;
    run_tap(&c, 0, 100000);
    char path[] = "/tmp/lindy-test-plantlog.XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    /* the drives sent 2 more than the tap heard; the plant heard as many as the tap of the master */
    fprintf(f, "lindy-plant summary (completed)\n  CAN loopback:239.254.1.2:3: rx %d, tx %d (failed 0), dropped 0, rx errors 0, "
               "SYNCs %d, fault-dropped rx 0, tx 0\n", 2 + 2 * K, 1 + K + 2, K);
    fclose(f);
    lindy_run_canlog_compare(&c, path);
    assert_int_equal(c.plant_tx, 1 + K + 2);
    assert_int_equal(c.plant_rx, 2 + 2 * K);
    assert_int_equal(c.lost, 2);
    char json[1024];
    lindy_run_canlog_json(&c, json, sizeof json);
    assert_non_null(strstr(json, "\"lost\": 2}"));
    unlink(path);
    lindy_run_canlog_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_origin),       cmocka_unit_test(test_check),   cmocka_unit_test(test_tap_lockstep),
        cmocka_unit_test(test_tap_realtime), cmocka_unit_test(test_bound),   cmocka_unit_test(test_compare),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
