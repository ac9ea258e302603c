/* Tests of the emulated CiA 402 drive as a CANopen node (sim/drive/drive402.c):
 * the boot-up message, the NMT commands and the heartbeat, the validation of
 * every received frame, and the argument checks of init and process. The
 * drive's other concerns have their own test files, mirroring the sources
 * (test_drive402_state.c, test_drive402_pdo.c, test_drive402_sdo.c); all of
 * them drive it through the test master of drive402_test_util.h. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "canopen/co_defs.h"
#include "canopen/co_sdo.h"
#include "drive/drive402.h"
#include "../harness/test_util.h"
#include "drive402_test_util.h"

//---------------------------------------------------------------- NMT and heartbeat

static void test_boot_and_nmt(void **state)
{
    (void)state;
    master_setup(NULL);
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_INITIALISING);
    run();
    const lindy_co_frame_t *b = find(LINDY_CO_COB_HEARTBEAT + NODE);
    assert_non_null(b);
    assert_int_equal(b->dlc, 1);
    assert_int_equal(b->data[0], 0x00);
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_PRE_OPERATIONAL);
    run();
    assert_int_equal(g_m.nout, 0); /* boot-up only once */

    sync_only(); /* no PDOs in pre-operational */
    assert_null(find(LINDY_CO_COB_TPDO1 + NODE));
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1000_DEVICE_TYPE, 0), LINDY_CO_DEVICE_TYPE_402_SERVO);

    nmt(LINDY_CO_NMT_CMD_START, NODE + 1); /* another node */
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_PRE_OPERATIONAL);
    nmt(LINDY_CO_NMT_CMD_START, 0); /* all nodes */
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_OPERATIONAL);
    sync_only();
    assert_non_null(find(LINDY_CO_COB_TPDO1 + NODE));

    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_STOPPED);
    lindy_co_frame_t req;
    lindy_co_sdo_upload_req(&req, NODE, LINDY_CO_OD_1000_DEVICE_TYPE, 0);
    send(&req);
    run();
    assert_null(find(LINDY_CO_COB_SDO_TX + NODE)); /* no SDO when stopped */
    sync_only();
    assert_null(find(LINDY_CO_COB_TPDO1 + NODE));

    nmt(LINDY_CO_NMT_CMD_PREOP, NODE);
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_PRE_OPERATIONAL);
    assert_int_equal(sdo_write(LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 7, 2), 0);

    nmt(LINDY_CO_NMT_CMD_RESET_COMM, NODE);
    b = find(LINDY_CO_COB_HEARTBEAT + NODE);
    assert_non_null(b);
    assert_int_equal(b->data[0], 0x00);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1017_HEARTBEAT_MS, 0), 100);

    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 1234, 2), 0);
    nmt(LINDY_CO_NMT_CMD_RESET_NODE, NODE);
    assert_non_null(find(LINDY_CO_COB_HEARTBEAT + NODE));
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_PRE_OPERATIONAL);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_6072_MAX_TORQUE, 0), 3000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
}

static int count_heartbeats(int64_t until_us, int64_t step_us, int64_t *first_us, uint8_t *state)
{
    int n = 0;
    *first_us = -1;
    while (g_m.now_us < until_us) {
        g_m.now_us += step_us;
        run();
        const lindy_co_frame_t *h = find(LINDY_CO_COB_HEARTBEAT + NODE);
        if (!h) continue;
        if (*first_us < 0) *first_us = g_m.now_us;
        *state = h->data[0];
        n++;
    }
    return n;
}

static void test_heartbeat_timing(void **state)
{
    (void)state;
    master_setup(NULL);
    run(); /* boot-up at t0 */
    int64_t t0 = g_m.now_us, first;
    uint8_t s = 0xFF;
    int n = count_heartbeats(t0 + 1000000, 1000, &first, &s);
    assert_int_equal(n, 10); /* 100 ms for 1 s */
    assert_int_equal(first - t0, 100000);
    assert_int_equal(s, LINDY_CO_NMT_PRE_OPERATIONAL);

    nmt(LINDY_CO_NMT_CMD_START, NODE);
    assert_int_equal(sdo_write(LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 20, 2), 0);
    t0 = g_m.now_us;
    n = count_heartbeats(t0 + 200000, 500, &first, &s);
    assert_int_equal(n, 10);
    assert_int_equal(first - t0, 20000);
    assert_int_equal(s, LINDY_CO_NMT_OPERATIONAL);

    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    t0 = g_m.now_us;
    n = count_heartbeats(t0 + 100000, 1000, &first, &s);
    assert_int_equal(n, 5);
    assert_int_equal(s, LINDY_CO_NMT_STOPPED);

    nmt(LINDY_CO_NMT_CMD_PREOP, NODE);
    assert_int_equal(sdo_write(LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 0, 2), 0);
    n = count_heartbeats(g_m.now_us + 500000, 1000, &first, &s);
    assert_int_equal(n, 0);

    /* a late caller gets one heartbeat, not a burst */
    assert_int_equal(sdo_write(LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 10, 2), 0);
    g_m.now_us += 95000;
    run();
    int hb = 0;
    for (int i = 0; i < g_m.nout; i++) hb += g_m.out[i].cob_id == LINDY_CO_COB_HEARTBEAT + NODE;
    assert_int_equal(hb, 1);
}

/* An NMT state change is announced at once and restarts the period. */
static void test_heartbeat_on_nmt_change(void **state)
{
    (void)state;
    master_setup(NULL);
    run(); /* boot-up at t0 */
    g_m.now_us += 30000;
    run();
    assert_null(find(LINDY_CO_COB_HEARTBEAT + NODE));
    nmt(LINDY_CO_NMT_CMD_START, NODE);
    const lindy_co_frame_t *h = find(LINDY_CO_COB_HEARTBEAT + NODE);
    assert_non_null(h);
    assert_int_equal(h->data[0], LINDY_CO_NMT_OPERATIONAL);
    int64_t t0 = g_m.now_us, first;
    uint8_t s = 0xFF;
    int n = count_heartbeats(t0 + 300000, 1000, &first, &s);
    assert_int_equal(first - t0, 100000); /* from the change, not from the boot-up 30 ms before it */
    assert_int_equal(n, 3);
    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    h = find(LINDY_CO_COB_HEARTBEAT + NODE);
    assert_non_null(h);
    assert_int_equal(h->data[0], LINDY_CO_NMT_STOPPED);
    nmt(LINDY_CO_NMT_CMD_STOP, NODE); /* no change, nothing to announce */
    assert_null(find(LINDY_CO_COB_HEARTBEAT + NODE));
    nmt(LINDY_CO_NMT_CMD_RESET_COMM, NODE); /* the boot-up message alone says it */
    int hb = 0;
    for (int i = 0; i < g_m.nout; i++) hb += g_m.out[i].cob_id == LINDY_CO_COB_HEARTBEAT + NODE;
    assert_int_equal(hb, 1);
    assert_int_equal(find(LINDY_CO_COB_HEARTBEAT + NODE)->data[0], LINDY_CO_NMT_INITIALISING);
}

//---------------------------------------------------------------- robustness

static void test_malformed_frames(void **state)
{
    (void)state;
    master_start(NULL, 1);
    hold_torque(400);
    lindy_drive402_stat_t s0 = g_m.d.stat;
    const lindy_co_frame_t bad[] = {
        { (uint16_t)(LINDY_CO_COB_RPDO1 + NODE), 3, { 0x0F } },
        { (uint16_t)(LINDY_CO_COB_RPDO1 + NODE), 8, { 0 } },
        { LINDY_CO_COB_SYNC, 2, { 0 } },
        { LINDY_CO_COB_NMT, 1, { LINDY_CO_NMT_CMD_STOP } },
        { LINDY_CO_COB_NMT, 2, { 0x55, NODE } },
        { 0x800, 0, { 0 } },
        { (uint16_t)(LINDY_CO_COB_SDO_RX + NODE), 9, { 0 } },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) assert_int_equal(lindy_drive402_rx(&g_m.d, &bad[i], g_m.now_us), -1);
    assert_int_equal(lindy_drive402_rx(&g_m.d, NULL, g_m.now_us), -1);
    assert_int_equal(g_m.d.stat.rx_malformed, s0.rx_malformed + 8);
    const lindy_co_frame_t other[] = {
        { (uint16_t)(LINDY_CO_COB_RPDO1 + NODE + 1), 4, { 0 } },
        { (uint16_t)(LINDY_CO_COB_TPDO1 + 1), 6, { 0 } },
        { (uint16_t)(LINDY_CO_COB_EMCY + 3), 8, { 0 } },
        { 0x7E5, 8, { 0 } },
    };
    for (size_t i = 0; i < sizeof other / sizeof other[0]; i++)
        assert_int_equal(lindy_drive402_rx(&g_m.d, &other[i], g_m.now_us), 0);
    assert_int_equal(g_m.d.stat.rx_ignored, s0.rx_ignored + 4);
    run();
    assert_int_equal(g_m.d.nmt, LINDY_CO_NMT_OPERATIONAL);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    /* a too-small output array drops and counts, never overruns */
    g_m.now_us += LINDY_PERIOD_US;
    lindy_co_frame_t s = { LINDY_CO_COB_SYNC, 0, { 0 } };
    send(&s);
    int n = -1;
    assert_int_equal(lindy_drive402_process(&g_m.d, g_m.now_us, 0, 0, NULL, 0, &n), 0);
    assert_int_equal(n, 0);
    assert_true(g_m.d.stat.tx_dropped > s0.tx_dropped);
    assert_int_equal(lindy_drive402_process(NULL, 0, 0, 0, g_m.out, 8, &n), -1);
    /* NaN joint state keeps the last good sample */
    g_m.q = NAN;
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 400);

    /* random frames: nothing crashes, every frame is accounted for */
    test_rng_t r;
    test_rng_seed(&r, 42);
    master_start(NULL, 0);
    for (int i = 0; i < 20000; i++) {
        lindy_co_frame_t f;
        uint64_t x = test_rng_u64(&r);
        f.cob_id = (uint16_t)(x & 0x87FF);
        if ((x >> 20) % 3 == 0) f.cob_id = (uint16_t)(((x >> 24) & 1 ? LINDY_CO_COB_SDO_RX : LINDY_CO_COB_RPDO1) + NODE);
        f.dlc = (uint8_t)((x >> 32) % 10);
        for (int k = 0; k < 8; k++) f.data[k] = (uint8_t)(test_rng_u64(&r) >> 40);
        lindy_drive402_rx(&g_m.d, &f, g_m.now_us);
        g_m.now_us += (int64_t)((x >> 40) % 1500);
        run();
    }
    const lindy_drive402_stat_t *st = &g_m.d.stat;
    assert_true(st->rx_frames == 20000 + 1u);
    assert_true(st->rx_malformed > 0 && st->rx_ignored > 0);
    assert_true(g_m.d.state >= LINDY_CO_402_NOT_READY && g_m.d.state <= LINDY_CO_402_FAULT);
}

static void test_init_args(void **state)
{
    (void)state;
    lindy_drive402_t d;
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    assert_int_equal(lindy_drive402_init(NULL, 1, act(), &cfg), -1);
    assert_int_equal(lindy_drive402_init(&d, 0, act(), &cfg), -1);
    assert_int_equal(lindy_drive402_init(&d, 128, act(), &cfg), -1);
    assert_int_equal(lindy_drive402_init(&d, 1, NULL, &cfg), -1);
    lindy_actuator_params_t a = *act();
    a.peak_torque_nm = 0.5 * a.rated_torque_nm;
    assert_int_equal(lindy_drive402_init(&d, 1, &a, &cfg), -1);
    cfg.tpdo2_every = 0;
    assert_int_equal(lindy_drive402_init(&d, 1, act(), &cfg), -2);
    lindy_drive402_cfg_default(&cfg);
    cfg.torque_tau_s = NAN;
    assert_int_equal(lindy_drive402_init(&d, 1, act(), &cfg), -2);
    assert_int_equal(lindy_drive402_init(&d, 1, act(), NULL), 0);
    assert_string_equal(lindy_drive402_state_name(LINDY_CO_402_OPERATION_ENABLED), "operation enabled");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_and_nmt),
        cmocka_unit_test(test_heartbeat_timing),
        cmocka_unit_test(test_heartbeat_on_nmt_change),
        cmocka_unit_test(test_malformed_frames),
        cmocka_unit_test(test_init_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
