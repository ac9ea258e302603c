/* Tests of the emulated CiA 402 drive (sim/drive/drive402), the expedited
 * SDO helpers (hal/canopen/co_sdo), the bus timing model
 * (sim/drive/bus_timing) and the shipped EDS file.
 *
 * A small test master plays the controller: it sends NMT, SYNC, RPDO1 and
 * SDO frames in the order the firmware does (SYNC first, then the RPDOs of
 * the cycle) and reads what the drive transmits. The actuator is the
 * quattro's: gear 20, rated 1.3 Nm, peak 3.9 Nm, 2^20 counts per motor turn.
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

#include "canopen/co_defs.h"
#include "canopen/co_sdo.h"
#include "drive/bus_timing.h"
#include "drive/drive402.h"
#include "robot/robot_params.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define PERIOD_US 2000
#define RPDO_DELAY_US 100 /* master's RPDOs follow its SYNC on the bus */
#define NODE 2
#define TWO_PI 6.283185307179586

//---------------------------------------------------------------- test master

typedef struct {
    lindy_drive402_t d;
    int64_t now_us;
    lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
    int nout;
    int64_t last_sync_us;
    double q, qd;
} master_t;

static master_t g_m;

static const lindy_actuator_params_t *act(void) { return &lindy_params_quattro.leg[0].act; }

static void run(void)
{
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(
        lindy_drive402_process(&g_m.d, g_m.now_us, g_m.q, g_m.qd, g_m.out, LINDY_DRIVE402_MAX_TX, &g_m.nout), 0));
}

static void send(const lindy_co_frame_t *f) { lindy_drive402_rx(&g_m.d, f, g_m.now_us); }

static const lindy_co_frame_t *find(uint16_t cob_id)
{
    for (int i = 0; i < g_m.nout; i++)
        if (g_m.out[i].cob_id == cob_id) return &g_m.out[i];
    return NULL;
}

static void nmt(uint8_t cmd, uint8_t node)
{
    lindy_co_frame_t f = { LINDY_CO_COB_NMT, 2, { cmd, node } };
    send(&f);
    run();
}

static void sync_only(void)
{
    lindy_co_frame_t f = { LINDY_CO_COB_SYNC, 0, { 0 } };
    g_m.last_sync_us = g_m.now_us;
    send(&f);
    run();
}

static void rpdo(uint16_t cw, int16_t torque_pm)
{
    lindy_co_frame_t f = { (uint16_t)(LINDY_CO_COB_RPDO1 + NODE), 4,
                           { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)(uint16_t)torque_pm,
                             (uint8_t)((uint16_t)torque_pm >> 8) } };
    send(&f);
}

/* One controller cycle: advance to the next SYNC, send it, let the drive
 * answer (g_m.out keeps that answer), then send this cycle's RPDO. */
static void cycle(uint16_t cw, int16_t torque_pm)
{
    g_m.now_us += PERIOD_US - RPDO_DELAY_US;
    sync_only();
    g_m.now_us += RPDO_DELAY_US;
    rpdo(cw, torque_pm);
}

/* The statusword the drive reported in its TPDO1 of the last SYNC. */
static uint16_t tpdo1_sw(void)
{
    const lindy_co_frame_t *f = find(LINDY_CO_COB_TPDO1 + NODE);
    assert_non_null(f);
    return (uint16_t)(f->data[0] | (f->data[1] << 8));
}

static int32_t tpdo1_pos(void)
{
    const lindy_co_frame_t *f = find(LINDY_CO_COB_TPDO1 + NODE);
    assert_non_null(f);
    return (int32_t)((uint32_t)f->data[2] | ((uint32_t)f->data[3] << 8) | ((uint32_t)f->data[4] << 16) |
                     ((uint32_t)f->data[5] << 24));
}

/* Sends an SDO request and returns the response's kind. */
static lindy_co_sdo_kind_t sdo_xfer(const lindy_co_frame_t *req, lindy_co_sdo_msg_t *resp)
{
    send(req);
    run();
    const lindy_co_frame_t *f = find(LINDY_CO_COB_SDO_TX + NODE);
    if (!f) return LINDY_CO_SDO_INVALID;
    return lindy_co_sdo_parse_response(f, NODE, resp);
}

/* Reads an object; returns 0 or the abort code. */
static uint32_t sdo_read(uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size)
{
    lindy_co_frame_t req;
    lindy_co_sdo_msg_t r;
    assert_int_equal(lindy_co_sdo_upload_req(&req, NODE, index, sub), 0);
    lindy_co_sdo_kind_t k = sdo_xfer(&req, &r);
    if (k == LINDY_CO_SDO_ABORT) return r.abort_code;
    assert_int_equal(k, LINDY_CO_SDO_UPLOAD);
    assert_int_equal(r.index, index);
    assert_int_equal(r.sub, sub);
    if (value) *value = r.value;
    if (size) *size = r.size;
    return 0;
}

static uint32_t sdo_read_v(uint16_t index, uint8_t sub)
{
    uint32_t v = 0;
    assert_int_equal(sdo_read(index, sub, &v, NULL), 0);
    return v;
}

static uint32_t sdo_write(uint16_t index, uint8_t sub, uint32_t value, uint8_t size)
{
    lindy_co_frame_t req;
    lindy_co_sdo_msg_t r;
    assert_int_equal(lindy_co_sdo_download_req(&req, NODE, index, sub, value, size), 0);
    lindy_co_sdo_kind_t k = sdo_xfer(&req, &r);
    if (k == LINDY_CO_SDO_ABORT) return r.abort_code;
    assert_int_equal(k, LINDY_CO_SDO_DOWNLOAD);
    return 0;
}

static void master_setup(const lindy_drive402_cfg_t *cfg)
{
    memset(&g_m, 0, sizeof g_m);
    g_m.now_us = 1000000;
    assert_int_equal(lindy_drive402_init(&g_m.d, NODE, act(), cfg), 0);
}

/* Boot, NMT start, and (with enable) shutdown -> switch on -> enable operation. */
static void master_start(const lindy_drive402_cfg_t *cfg, int enable)
{
    master_setup(cfg);
    run();
    assert_non_null(find(LINDY_CO_COB_HEARTBEAT + NODE));
    nmt(LINDY_CO_NMT_CMD_START, NODE);
    if (!enable) return;
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_SWITCH_ON, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
}

static int sw_is(uint16_t sw, uint16_t mask, uint16_t value) { return (sw & mask) == value; }

static double rated_nm(void) { return act()->rated_torque_nm; }
static double gear(void) { return act()->gear_ratio; }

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

//---------------------------------------------------------------- DS402 transitions

static void test_enable_sequence(void **state)
{
    (void)state;
    master_start(NULL, 0);
    cycle(0, 0);
    uint16_t sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_SWITCH_ON_DISABLED));
    assert_true(sw & LINDY_CO_SW_REMOTE);

    /* shutdown (2): the RPDO sent after SYNC k acts at SYNC k + 1 */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_SWITCH_ON_DISABLED));
    cycle(LINDY_CO_CW_CMD_SWITCH_ON, 0);
    sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_READY_TO_SWITCH_ON));
    assert_true(sw & LINDY_CO_SW_VOLTAGE_ENABLED);
    /* switch on (3) */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_SWITCHED_ON));
    /* enable operation (4) */
    cycle(LINDY_CO_CW_CMD_DISABLE_OPERATION, 0);
    sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_OPERATION_ENABLED));
    assert_true(sw & LINDY_CO_SW_CST_FOLLOWING);
    /* disable operation (5) */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_SWITCHED_ON));
    /* 4 again, then shutdown from operation enabled (8) */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    /* switch on + enable operation from ready to switch on (3 + 4) */
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    /* disable voltage from operation enabled (9) */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* 2, 3, then disable voltage from switched on (10) */
    cycle(LINDY_CO_CW_CMD_SWITCH_ON, 0);
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCHED_ON);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* quick stop command from ready to switch on (7) */
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* enable operation is not accepted from switch on disabled */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* a controlword by SDO acts at once */
    assert_int_equal(sdo_write(LINDY_CO_OD_6040_CONTROLWORD, 0, LINDY_CO_CW_CMD_SHUTDOWN, 2), 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    assert_true(sw_is((uint16_t)sdo_read_v(LINDY_CO_OD_6041_STATUSWORD, 0), LINDY_CO_SW_STATE_MASK_LONG,
                      LINDY_CO_SW_STATE_READY_TO_SWITCH_ON));
}

static void test_torque_lag_limit_scaling(void **state)
{
    (void)state;
    master_start(NULL, 1);
    const double tau_us = 200.0;
    double t500 = 0.5 * rated_nm() * gear(); /* 500 per mille, joint side */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    /* one SYNC of transport delay: nothing until the next SYNC */
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us + 1000)) < 1e-12);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    int64_t ts = g_m.last_sync_us;
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts)) < 1e-12);
    double at_tau = lindy_drive402_torque_nm(&g_m.d, ts + (int64_t)tau_us);
    assert_true(fabs(at_tau - t500 * (1.0 - exp(-1.0))) < 1e-9);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 1900) - t500 * (1.0 - exp(-9.5))) < 1e-9);
    /* processed late, after both the SYNC and the RPDO that followed it: the
     * RPDO still belongs to the next SYNC */
    g_m.now_us += PERIOD_US - RPDO_DELAY_US;
    lindy_co_frame_t sy = { LINDY_CO_COB_SYNC, 0, { 0 } };
    send(&sy);
    ts = g_m.now_us;
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    run();
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 1900) - t500) < 1e-3);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1900)) < 1e-3);
    /* TPDO2 torque actual, in per mille */
    for (int i = 0; i < 4; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_false(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    assert_int_equal((int16_t)sdo_read_v(LINDY_CO_OD_6077_TORQUE_ACTUAL, 0), 500);
    /* negative */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -250);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -250);
    ts = g_m.last_sync_us;
    double a = exp(-100.0 / tau_us);
    double want = -0.25 * rated_nm() * gear() + (t500 + 0.25 * rated_nm() * gear()) * a;
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 100) - want) < 1e-6);

    /* the limit: peak torque 3000 per mille */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 5000);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 5000);
    assert_true(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    double peak = act()->peak_torque_nm * gear();
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1999) - peak) < 1e-3 * peak);
    /* 0x6072 max torque */
    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 1000, 2), 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -1500);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -1500);
    for (int i = 0; i < 3; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -1500);
    assert_true(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) + rated_nm() * gear()) < 1e-9);
    /* a larger 0x6072 does not lift the peak torque */
    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 10000, 2), 0);
    for (int i = 0; i < 5; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 6000);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) - peak) < 1e-9);
    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 3000, 2), 0);
    /* 0x6076 sets the scale of the per mille */
    assert_int_equal(sdo_write(LINDY_CO_OD_6076_RATED_TORQUE, 0, 2600, 4), 0);
    for (int i = 0; i < 5; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) - 1.3 * gear()) < 1e-9);
    assert_int_equal((int16_t)sdo_read_v(LINDY_CO_OD_6077_TORQUE_ACTUAL, 0), 500);
    assert_int_equal(sdo_write(LINDY_CO_OD_6076_RATED_TORQUE, 0, 1300, 4), 0);

    /* mode 0: operation enabled without a mode gives no torque */
    assert_int_equal(sdo_write(LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, 0, 1), 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);
    assert_false(tpdo1_sw() & LINDY_CO_SW_CST_FOLLOWING);
    assert_int_equal(sdo_write(LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, LINDY_CO_MODE_CST, 1), 0);

    /* disable operation: torque off at once */
    for (int i = 0; i < 3; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) > 0.9 * t500);
    cycle(LINDY_CO_CW_CMD_DISABLE_OPERATION, 500);
    cycle(LINDY_CO_CW_CMD_DISABLE_OPERATION, 500);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCHED_ON);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us)) < 1e-12);
}

static void test_no_lag_config(void **state)
{
    (void)state;
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    cfg.torque_tau_s = 0.0;
    master_start(&cfg, 1);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 1000);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 1000);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1) - rated_nm() * gear()) < 1e-12);
}

static void hold_torque(int16_t pm)
{
    for (int i = 0; i < 6; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, pm);
}

static void test_quick_stop(void **state)
{
    (void)state;
    master_start(NULL, 1);
    hold_torque(1000);
    double before = lindy_drive402_torque_nm(&g_m.d, g_m.now_us);
    assert_true(fabs(before - rated_nm() * gear()) < 1e-6);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    g_m.now_us += PERIOD_US - RPDO_DELAY_US;
    sync_only(); /* quick stop (11) takes effect here */
    int64_t ts = g_m.last_sync_us;
    uint16_t sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_QUICK_STOP_ACTIVE));
    assert_false(sw & LINDY_CO_SW_QUICK_STOP);
    /* the torque is continuous and decays to zero */
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts) - before) < 1e-6);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 200) - before * exp(-1.0)) < 1e-6);
    /* option 2: then switch on disabled (12), torque 0 */
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    run();
    for (int i = 0; i < 3; i++) cycle(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);

    /* option 6: stay in quick stop active, enable operation returns (16) */
    assert_int_equal(sdo_write(LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, LINDY_CO_QS_OPT_RAMP_STAY, 2), 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    hold_torque(800);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    for (int i = 0; i < 5; i++) cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-3 * rated_nm() * gear());
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 800);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 800);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    /* disable voltage from quick stop active (12) */
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);

    /* option 0: disable at once */
    assert_int_equal(sdo_write(LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, LINDY_CO_QS_OPT_DISABLE, 2), 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    hold_torque(800);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    g_m.now_us += PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);
    /* unsupported option codes are refused */
    assert_int_equal(sdo_write(LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, 3, 2), LINDY_CO_SDO_ABORT_VALUE_RANGE);
}

static const lindy_co_frame_t *expect_emcy(uint16_t code, uint8_t err_reg)
{
    const lindy_co_frame_t *e = find(LINDY_CO_COB_EMCY + NODE);
    assert_non_null(e);
    assert_int_equal(e->dlc, 8);
    assert_int_equal(e->data[0] | (e->data[1] << 8), code);
    assert_int_equal(e->data[2], err_reg);
    return e;
}

static void test_rpdo_timeout_fault_and_reset(void **state)
{
    (void)state;
    master_start(NULL, 1);
    hold_torque(1000);
    double before = lindy_drive402_torque_nm(&g_m.d, g_m.now_us);
    /* the master goes silent: SYNCs only */
    g_m.now_us += PERIOD_US;
    sync_only(); /* the last RPDO is applied here */
    assert_false(tpdo1_sw() & LINDY_CO_SW_WARNING);
    g_m.now_us += PERIOD_US;
    sync_only();
    assert_true(tpdo1_sw() & LINDY_CO_SW_WARNING);
    assert_null(find(LINDY_CO_COB_EMCY + NODE));
    g_m.now_us += PERIOD_US;
    sync_only();
    assert_null(find(LINDY_CO_COB_EMCY + NODE));
    g_m.now_us += PERIOD_US;
    sync_only(); /* third SYNC without RPDO */
    int64_t ts = g_m.last_sync_us;
    expect_emcy(LINDY_CO_EMCY_RPDO_TIMEOUT, LINDY_CO_ERR_REG_GENERIC | LINDY_CO_ERR_REG_COMM);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_FAULT_REACTION));
    assert_int_equal(g_m.d.stat.rpdo_timeouts, 1);
    /* fault reaction: torque decays, then fault with the power off */
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts) - before) < 1e-6);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 400) - before * exp(-2.0)) < 1e-6);
    for (int i = 0; i < 3; i++) {
        g_m.now_us += PERIOD_US;
        sync_only();
    }
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_FAULT));
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);
    assert_null(find(LINDY_CO_COB_EMCY + NODE)); /* one EMCY per fault */
    assert_int_equal(sdo_read_v(LINDY_CO_OD_603F_ERROR_CODE, 0), LINDY_CO_EMCY_RPDO_TIMEOUT);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1001_ERROR_REGISTER, 0), 0x11);

    /* the master returns: enable does nothing in fault */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
    /* fault reset on the rising edge of bit 7 (15) */
    cycle(LINDY_CO_CW_CMD_FAULT_RESET, 0);
    g_m.now_us += PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    expect_emcy(LINDY_CO_EMCY_NO_ERROR, 0);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1001_ERROR_REGISTER, 0), 0);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_603F_ERROR_CODE, 0), 0);
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_FAULT_RESET, 0);
    run();
    /* holding bit 7 blocks the other commands; clearing it re-enables */
    cycle(LINDY_CO_CW_CMD_FAULT_RESET | LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    assert_true(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) > 0);
}

static void test_rpdo_event_timer_and_nmt_loss(void **state)
{
    (void)state;
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    cfg.rpdo_timeout_syncs = 0; /* only the event timer */
    master_start(&cfg, 1);
    assert_int_equal(sdo_write(LINDY_CO_OD_1400_RPDO1_COMM, LINDY_CO_PDO_COMM_SUB_EVENT_TIMER, 5, 2), 0);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1400_RPDO1_COMM, 5), 5);
    hold_torque(500);
    int64_t last_rpdo = g_m.now_us;
    for (int i = 0; i < 5; i++) { /* SYNCs keep coming, RPDOs do not */
        g_m.now_us += 1000;
        sync_only();
        if (g_m.now_us - last_rpdo <= 5000) assert_null(find(LINDY_CO_COB_EMCY + NODE));
    }
    g_m.now_us += 1000;
    run();
    assert_true(g_m.d.state == LINDY_CO_402_FAULT_REACTION_ACTIVE || g_m.d.state == LINDY_CO_402_FAULT);
    assert_int_equal(g_m.d.od_603F_error_code, LINDY_CO_EMCY_RPDO_TIMEOUT);

    /* leaving operational while enabled is a loss of connection */
    master_start(NULL, 1);
    hold_torque(500);
    nmt(LINDY_CO_NMT_CMD_PREOP, NODE);
    expect_emcy(LINDY_CO_EMCY_COMM, LINDY_CO_ERR_REG_GENERIC | LINDY_CO_ERR_REG_COMM);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE);
    g_m.now_us += 5000;
    run();
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
}

//---------------------------------------------------------------- SDO

typedef struct {
    uint16_t index;
    uint8_t sub, size;
    uint32_t value; /* default */
    int rw;
} obj_t;

static void test_sdo_read_every_object(void **state)
{
    (void)state;
    master_start(NULL, 0);
    const obj_t objs[] = {
        { 0x1000, 0, 4, 0x00020192, 0 }, { 0x1001, 0, 1, 0, 0 },       { 0x1017, 0, 2, 100, 1 },
        { 0x1018, 0, 1, 4, 0 },          { 0x1018, 4, 4, NODE, 0 },    { 0x1400, 1, 4, 0x200 + NODE, 0 },
        { 0x1400, 2, 1, 1, 0 },          { 0x1400, 5, 2, 0, 1 },       { 0x1800, 1, 4, 0x40000180 + NODE, 0 },
        { 0x1800, 2, 1, 1, 0 },          { 0x1801, 1, 4, 0x40000280 + NODE, 0 }, { 0x1801, 2, 1, 4, 0 },
        { 0x1801, 6, 1, NODE, 0 },       { 0x603F, 0, 2, 0, 0 },       { 0x6040, 0, 2, 0, 1 },
        { 0x6041, 0, 2, 0x0240, 0 },     { 0x605A, 0, 2, 2, 1 },       { 0x6060, 0, 1, 10, 1 },
        { 0x6061, 0, 1, 10, 0 },         { 0x6064, 0, 4, 0, 0 },       { 0x606C, 0, 4, 0, 0 },
        { 0x6071, 0, 2, 0, 1 },          { 0x6072, 0, 2, 3000, 1 },    { 0x6076, 0, 4, 1300, 1 },
        { 0x6077, 0, 2, 0, 0 },          { 0x6502, 0, 4, 0x200, 0 },
    };
    for (size_t i = 0; i < sizeof objs / sizeof objs[0]; i++) {
        uint32_t v = 0xDEADBEEF;
        uint8_t size = 0;
        assert_int_equal(sdo_read(objs[i].index, objs[i].sub, &v, &size), 0);
        if (v != objs[i].value || size != objs[i].size)
            fail_msg("0x%04X:%u reads %u bytes 0x%X, expected %u bytes 0x%X", objs[i].index, objs[i].sub, size, v,
                     objs[i].size, objs[i].value);
        /* read-only objects refuse writes, with the right size or not */
        uint32_t code = sdo_write(objs[i].index, objs[i].sub, objs[i].value, objs[i].size);
        assert_int_equal(code, objs[i].rw ? 0 : LINDY_CO_SDO_ABORT_READ_ONLY);
        if (objs[i].rw) {
            uint8_t wrong = objs[i].size == 4 ? 2 : 4;
            assert_int_equal(sdo_write(objs[i].index, objs[i].sub, objs[i].value, wrong), LINDY_CO_SDO_ABORT_TYPE_LEN);
        }
    }
}

static void test_sdo_writes_and_aborts(void **state)
{
    (void)state;
    master_start(NULL, 0);
    /* writes read back */
    assert_int_equal(sdo_write(0x6071, 0, (uint16_t)-1234, 2), 0);
    assert_int_equal((int16_t)sdo_read_v(0x6071, 0), -1234);
    assert_int_equal(sdo_write(0x6072, 0, 2000, 2), 0);
    assert_int_equal(sdo_read_v(0x6072, 0), 2000);
    assert_int_equal(sdo_write(0x6076, 0, 1500, 4), 0);
    assert_int_equal(sdo_read_v(0x6076, 0), 1500);
    assert_int_equal(sdo_write(0x6076, 0, 0, 4), LINDY_CO_SDO_ABORT_VALUE_LOW);
    assert_int_equal(sdo_write(0x1017, 0, 250, 2), 0);
    assert_int_equal(sdo_read_v(0x1017, 0), 250);
    assert_int_equal(sdo_write(0x6060, 0, 0, 1), 0);
    assert_int_equal(sdo_read_v(0x6061, 0), 0);
    assert_int_equal(sdo_write(0x6060, 0, LINDY_CO_MODE_CSP, 1), LINDY_CO_SDO_ABORT_VALUE_RANGE);
    assert_int_equal(sdo_write(0x6060, 0, LINDY_CO_MODE_CST, 1), 0);
    assert_int_equal((int8_t)sdo_read_v(0x6061, 0), LINDY_CO_MODE_CST);
    assert_int_equal(sdo_write(0x6040, 0, LINDY_CO_CW_CMD_SHUTDOWN, 2), 0);
    assert_int_equal(sdo_read_v(0x6040, 0), LINDY_CO_CW_CMD_SHUTDOWN);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);

    /* aborts */
    assert_int_equal(sdo_read(0x2000, 0, NULL, NULL), LINDY_CO_SDO_ABORT_NO_OBJECT);
    assert_int_equal(sdo_write(0x2000, 0, 1, 1), LINDY_CO_SDO_ABORT_NO_OBJECT);
    assert_int_equal(sdo_read(0x6040, 1, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    assert_int_equal(sdo_read(0x1A00, 3, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    assert_int_equal(sdo_read(0x1800, 4, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    assert_int_equal(sdo_write(0x1A00, 1, 0x60410010, 4), LINDY_CO_SDO_ABORT_READ_ONLY);
    assert_int_equal(sdo_write(0x6064, 0, 5, 4), LINDY_CO_SDO_ABORT_READ_ONLY);
    assert_int_equal(sdo_write(0x6040, 0, 6, 1), LINDY_CO_SDO_ABORT_TYPE_LEN);
    assert_int_equal(g_m.d.stat.sdo_aborts, 10);

    lindy_co_frame_t req;
    lindy_co_sdo_msg_t r;
    /* expedited download without the size: the object's size is taken */
    lindy_co_sdo_download_req(&req, NODE, 0x6071, 0, 77, 2);
    req.data[0] = LINDY_CO_SDO_CCS_DOWNLOAD_INIT | LINDY_CO_SDO_BIT_EXPEDITED;
    req.data[6] = 0xAA; /* unspecified bytes beyond the object are ignored */
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_DOWNLOAD);
    assert_int_equal(sdo_read_v(0x6071, 0), 77);
    /* a segment without a transfer, and an undefined specifier */
    req.data[0] = LINDY_CO_SDO_CCS_UPLOAD_SEG;
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_ABORT);
    assert_int_equal(r.abort_code, LINDY_CO_SDO_ABORT_CMD);
    req.data[0] = 0xE0;
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_ABORT);
    assert_int_equal(r.abort_code, LINDY_CO_SDO_ABORT_CMD);
    /* a client abort gets no answer */
    lindy_co_sdo_abort(&req, LINDY_CO_COB_SDO_RX, NODE, 0x6071, 0, LINDY_CO_SDO_ABORT_TIMEOUT);
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_INVALID);
    /* wrong dlc and other nodes: ignored */
    uint32_t bad = g_m.d.stat.rx_malformed;
    lindy_co_sdo_upload_req(&req, NODE, 0x6041, 0);
    req.dlc = 7;
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_INVALID);
    assert_int_equal(g_m.d.stat.rx_malformed, bad + 1);
    lindy_co_sdo_upload_req(&req, NODE + 1, 0x6041, 0);
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_INVALID);
}

static void test_sdo_codec(void **state)
{
    (void)state;
    lindy_co_frame_t f;
    lindy_co_sdo_msg_t m;
    assert_int_equal(lindy_co_sdo_download_req(&f, 5, 0x6071, 0, 0xFFFFFC18u, 2), 0);
    assert_int_equal(f.cob_id, 0x605);
    assert_int_equal(f.dlc, 8);
    assert_int_equal(f.data[0], 0x2B); /* ccs 1, n 2, e, s */
    assert_int_equal(f.data[1], 0x71);
    assert_int_equal(f.data[2], 0x60);
    assert_int_equal(f.data[4], 0x18);
    assert_int_equal(f.data[5], 0xFC);
    assert_int_equal(f.data[6], 0);
    assert_int_equal(lindy_co_sdo_parse_request(&f, 5, &m), LINDY_CO_SDO_DOWNLOAD);
    assert_int_equal(m.size, 2);
    assert_int_equal(m.value, 0xFC18);
    assert_int_equal(lindy_co_sdo_parse_request(&f, 6, &m), LINDY_CO_SDO_INVALID);
    assert_int_equal(lindy_co_sdo_upload_resp(&f, 5, 0x6064, 0, 0x12345678, 4), 0);
    assert_int_equal(f.cob_id, 0x585);
    assert_int_equal(f.data[0], 0x43);
    assert_int_equal(lindy_co_sdo_parse_response(&f, 5, &m), LINDY_CO_SDO_UPLOAD);
    assert_int_equal(m.value, 0x12345678);
    assert_int_equal(lindy_co_sdo_upload_resp(&f, 5, 0x6061, 0, 0x0A, 1), 0);
    assert_int_equal(f.data[0], 0x4F);
    assert_int_equal(lindy_co_sdo_download_resp(&f, 5, 0x6040, 0), 0);
    assert_int_equal(f.data[0], 0x60);
    assert_int_equal(lindy_co_sdo_parse_response(&f, 5, &m), LINDY_CO_SDO_DOWNLOAD);
    assert_int_equal(lindy_co_sdo_abort(&f, LINDY_CO_COB_SDO_TX, 5, 0x6040, 0, 0x06020000), 0);
    assert_int_equal(f.data[0], 0x80);
    assert_int_equal(f.data[7], 0x06);
    assert_int_equal(lindy_co_sdo_parse_response(&f, 5, &m), LINDY_CO_SDO_ABORT);
    assert_int_equal(m.abort_code, 0x06020000);
    /* argument checks */
    assert_int_equal(lindy_co_sdo_download_req(&f, 0, 0x6040, 0, 0, 2), -1);
    assert_int_equal(lindy_co_sdo_download_req(&f, 5, 0x6040, 0, 0, 5), -1);
    assert_int_equal(lindy_co_sdo_upload_req(NULL, 5, 0x6040, 0), -1);
    assert_int_equal(lindy_co_sdo_abort(&f, 0x700, 5, 0, 0, 0), -1);
    assert_int_equal(lindy_co_sdo_parse_response(NULL, 5, &m), LINDY_CO_SDO_INVALID);
}

//---------------------------------------------------------------- segmented SDO download

/* One raw SDO request frame to the drive; returns the response frame (or a
 * zeroed frame with dlc 0 when the drive sent none). */
static lindy_co_frame_t sdo_raw(uint8_t cmd, const uint8_t b[7])
{
    lindy_co_frame_t req = { (uint16_t)(LINDY_CO_COB_SDO_RX + NODE), 8, { cmd } };
    memcpy(&req.data[1], b, 7);
    send(&req);
    run();
    const lindy_co_frame_t *f = find(LINDY_CO_COB_SDO_TX + NODE);
    lindy_co_frame_t none = { 0, 0, { 0 } };
    return f ? *f : none;
}

static uint32_t abort_code_of(const lindy_co_frame_t *f)
{
    assert_int_equal(f->data[0], LINDY_CO_SDO_CS_ABORT);
    return (uint32_t)f->data[4] | (uint32_t)f->data[5] << 8 | (uint32_t)f->data[6] << 16 | (uint32_t)f->data[7] << 24;
}

/* Initiate (not expedited) for index:sub, size given when size > 0. */
static lindy_co_frame_t seg_init(uint16_t index, uint8_t sub, uint32_t size)
{
    const uint8_t b[7] = { (uint8_t)index, (uint8_t)(index >> 8), sub, (uint8_t)size, (uint8_t)(size >> 8), 0, 0 };
    return sdo_raw((uint8_t)(LINDY_CO_SDO_CCS_DOWNLOAD_INIT | (size ? LINDY_CO_SDO_BIT_SIZE : 0)), b);
}

/* A download segment with n data bytes, toggle t, last or not. */
static lindy_co_frame_t seg_data(const uint8_t *data, unsigned n, int t, int last)
{
    uint8_t b[7] = { 0 };
    memcpy(b, data, n);
    return sdo_raw((uint8_t)((t ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0)), b);
}

/* The transfer python-canopen makes with force_segment (and other masters
 * may choose for any object): initiate with the size, then segments. */
static void test_sdo_segmented_download(void **state)
{
    (void)state;
    master_start(NULL, 0);
    lindy_co_frame_t f = seg_init(0x6071, 0, 2);
    assert_int_equal(f.data[0], LINDY_CO_SDO_SCS_DOWNLOAD_INIT);
    assert_int_equal(f.data[1] | f.data[2] << 8, 0x6071);
    assert_int_equal(f.data[3], 0);
    const uint8_t v[2] = { 0x2E, 0xFB }; /* -1234 */
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(f.data[0], 0x20); /* download segment response, toggle 0 */
    assert_int_equal((int16_t)sdo_read_v(0x6071, 0), -1234);

    /* two segments, toggles 0 and 1, size not given: 0x6076 (4 bytes) */
    f = seg_init(0x6076, 0, 0);
    assert_int_equal(f.data[0], LINDY_CO_SDO_SCS_DOWNLOAD_INIT);
    const uint8_t r1[3] = { 0xDC, 0x05, 0x00 }, r2[1] = { 0x00 }; /* 1500 */
    f = seg_data(r1, 3, 0, 0);
    assert_int_equal(f.data[0], 0x20);
    f = seg_data(r2, 1, 1, 1);
    assert_int_equal(f.data[0], 0x30);
    assert_int_equal(sdo_read_v(0x6076, 0), 1500);

    /* a controlword by segmented download acts at once, as by expedited */
    f = seg_init(0x6040, 0, 2);
    const uint8_t cw[2] = { LINDY_CO_CW_CMD_SHUTDOWN, 0 };
    f = seg_data(cw, 2, 0, 1);
    assert_int_equal(f.data[0], 0x20);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);

    /* refused at the initiate: missing, read-only, wrong size */
    f = seg_init(0x2000, 0, 2);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_NO_OBJECT);
    f = seg_init(0x6041, 0, 2);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_READ_ONLY);
    f = seg_init(0x6071, 0, 8);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH);
    f = seg_init(0x6076, 0, 2);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_LOW);

    /* toggle error, too many bytes, fewer bytes than announced */
    seg_init(0x6071, 0, 2);
    f = seg_data(v, 2, 1, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TOGGLE);
    seg_init(0x6071, 0, 0);
    const uint8_t many[7] = { 1, 2, 3, 4, 5, 6, 7 };
    f = seg_data(many, 7, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH);
    seg_init(0x6076, 0, 4);
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_LOW);
    assert_int_equal(sdo_read_v(0x6076, 0), 1500); /* nothing written by a failed transfer */

    /* a client abort ends the transfer without an answer; a segment after it
     * is a command error; so is a segment after an expedited request */
    seg_init(0x6071, 0, 2);
    const uint8_t ab[7] = { 0x71, 0x60, 0, 0, 0, 0x04, 0x05 };
    f = sdo_raw(LINDY_CO_SDO_CS_ABORT, ab);
    assert_int_equal(f.dlc, 0);
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_CMD);
    seg_init(0x6071, 0, 2);
    assert_int_equal(sdo_read_v(0x6071, 0), (uint16_t)-1234);
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_CMD);

    /* NMT reset communication drops a transfer in progress */
    seg_init(0x6071, 0, 2);
    nmt(LINDY_CO_NMT_CMD_RESET_COMM, NODE);
    run();
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_CMD);
}

//---------------------------------------------------------------- PDOs

/* Reads a mapping object and checks the PDO frame's bytes against SDO reads
 * of the mapped objects. */
static void check_tpdo_against_mapping(uint16_t comm, uint16_t map, const lindy_co_frame_t *pdo)
{
    uint32_t cob = sdo_read_v(comm, 1);
    assert_int_equal(cob & 0x7FF, pdo->cob_id);
    assert_int_equal(cob & 0xC0000000u, 0x40000000u); /* valid, no RTR allowed */
    uint32_t n = sdo_read_v(map, 0);
    assert_true(n >= 1 && n <= 8);
    int off = 0;
    for (uint8_t s = 1; s <= n; s++) {
        uint32_t e = sdo_read_v(map, s);
        uint16_t index = (uint16_t)(e >> 16);
        uint8_t sub = (uint8_t)(e >> 8), bits = (uint8_t)e;
        assert_int_equal(bits % 8, 0);
        uint32_t v = 0;
        uint8_t size = 0;
        assert_int_equal(sdo_read(index, sub, &v, &size), 0);
        assert_int_equal(size * 8, bits);
        uint32_t in_pdo = 0;
        for (int i = 0; i < size; i++) in_pdo |= (uint32_t)pdo->data[off + i] << (8 * i);
        if (in_pdo != v) fail_msg("0x%04X in the PDO: 0x%X, by SDO: 0x%X", index, in_pdo, v);
        off += size;
    }
    assert_int_equal(off, pdo->dlc);
}

static void test_pdo_mapping(void **state)
{
    (void)state;
    master_start(NULL, 1);
    g_m.q = 0.3;
    g_m.qd = -1.5;
    lindy_co_frame_t tpdo1 = { 0 }, tpdo2 = { 0 };
    for (int i = 0; i < 8; i++) {
        cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 700);
        g_m.now_us += PERIOD_US - RPDO_DELAY_US;
        sync_only();
        const lindy_co_frame_t *f1 = find(LINDY_CO_COB_TPDO1 + NODE), *f2 = find(LINDY_CO_COB_TPDO2 + NODE);
        assert_non_null(f1);
        tpdo1 = *f1;
        if (f2) tpdo2 = *f2;
        g_m.now_us += RPDO_DELAY_US;
        rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 700);
        run();
    }
    assert_int_equal(tpdo2.dlc, 6);
    /* the state is steady (torque settled to 700 per mille), so SDO reads now
     * must give what the PDOs carried */
    check_tpdo_against_mapping(LINDY_CO_OD_1800_TPDO1_COMM, LINDY_CO_OD_1A00_TPDO1_MAP, &tpdo1);
    check_tpdo_against_mapping(LINDY_CO_OD_1801_TPDO2_COMM, LINDY_CO_OD_1A01_TPDO2_MAP, &tpdo2);
    /* RPDO1: the mapped objects hold what the master sent */
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1400_RPDO1_COMM, 1), LINDY_CO_COB_RPDO1 + NODE);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1600_RPDO1_MAP, 0), 2);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1600_RPDO1_MAP, 1), LINDY_CO_PDO_MAP_ENTRY(0x6040, 0, 16));
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1600_RPDO1_MAP, 2), LINDY_CO_PDO_MAP_ENTRY(0x6071, 0, 16));
    assert_int_equal(sdo_read_v(0x6040, 0), LINDY_CO_CW_CMD_ENABLE_OPERATION);
    assert_int_equal(sdo_read_v(0x6071, 0), 700);
    assert_int_equal((int16_t)sdo_read_v(0x6077, 0), 700);
}

static void test_tpdo2_every_4th_sync(void **state)
{
    (void)state;
    for (int use_counter = 0; use_counter <= 1; use_counter++) {
        master_start(NULL, 0);
        int n1 = 0, n2 = 0;
        for (int k = 1; k <= 16; k++) {
            g_m.now_us += PERIOD_US;
            lindy_co_frame_t s = { LINDY_CO_COB_SYNC, 0, { 0 } };
            if (use_counter) {
                s.dlc = 1;
                s.data[0] = (uint8_t)(k + 10); /* the counter, not the drive's count, sets the phase */
            }
            send(&s);
            run();
            rpdo(0, 0);
            n1 += find(LINDY_CO_COB_TPDO1 + NODE) != NULL;
            int has2 = find(LINDY_CO_COB_TPDO2 + NODE) != NULL;
            n2 += has2;
            int c = use_counter ? k + 10 : k;
            assert_int_equal(has2, (c - NODE) % 4 == 0);
        }
        assert_int_equal(n1, 16);
        assert_int_equal(n2, 4);
    }
}

//---------------------------------------------------------------- encoder

static void test_encoder_quantization(void **state)
{
    (void)state;
    master_start(NULL, 0);
    const double cpr = act()->encoder_counts, inc = TWO_PI / (gear() * cpr); /* joint rad per increment */
    const struct { double q; int32_t counts; } cases[] = {
        { 0.0, 0 },       { 0.5 * inc, 0 },     { 0.999 * inc, 0 }, { 1000.5 * inc, 1000 },
        { -0.5 * inc, -1 }, { -1.0001 * inc, -2 }, { (cpr + 0.5) * inc, (int32_t)cpr },
        { 1.0, (int32_t)floor(gear() * cpr / TWO_PI) },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        g_m.q = cases[i].q;
        cycle(0, 0);
        assert_int_equal(tpdo1_pos(), cases[i].counts);
        assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_6064_POSITION_ACTUAL, 0), cases[i].counts);
    }
    /* 2^32 increments later the counter has wrapped to the same value */
    g_m.q = 1000.5 * inc + 4294967296.0 * inc;
    cycle(0, 0);
    assert_int_equal(tpdo1_pos(), 1000);
    g_m.q = (-3.0e9 + 0.5) * inc; /* -3e9 increments: below INT32_MIN */
    cycle(0, 0);
    assert_int_equal(tpdo1_pos(), (int32_t)(4294967296.0 - 3.0e9));
    /* velocity in increments per second, rounded */
    g_m.qd = 1.0;
    cycle(0, 0);
    assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0), (int32_t)lround(gear() * cpr / TWO_PI));
    g_m.qd = -2.4 * inc;
    cycle(0, 0);
    assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0), -2);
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
    g_m.now_us += PERIOD_US;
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

//---------------------------------------------------------------- bus timing

/* x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1 divides SOF..data
 * followed by 15 zero bits; the remainder is the CRC. */
static uint16_t crc15_long_division(const lindy_co_frame_t *f)
{
    uint8_t b[19 + 64 + 15];
    int n = 0;
    b[n++] = 0;
    for (int i = 10; i >= 0; i--) b[n++] = (f->cob_id >> i) & 1;
    b[n++] = 0;
    b[n++] = 0;
    b[n++] = 0;
    for (int i = 3; i >= 0; i--) b[n++] = (f->dlc >> i) & 1;
    for (int k = 0; k < f->dlc; k++)
        for (int i = 7; i >= 0; i--) b[n++] = (f->data[k] >> i) & 1;
    for (int i = 0; i < 15; i++) b[n++] = 0;
    static const uint8_t poly[16] = { 1, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1 };
    for (int i = 0; i + 15 < n; i++)
        if (b[i])
            for (int k = 0; k < 16; k++) b[i + k] ^= poly[k];
    uint16_t crc = 0;
    for (int i = n - 15; i < n; i++) crc = (uint16_t)((crc << 1) | b[i]);
    return crc;
}

/* Stuffs the frame's SOF..CRC explicitly, checks the result has no run of
 * six equal bits, and returns the length from SOF to the end of EOF. */
static int stuffed_bits_ref(const lindy_co_frame_t *f)
{
    uint8_t raw[19 + 64 + 15], out[2 * (19 + 64 + 15)];
    int n = 0, m = 0;
    raw[n++] = 0;
    for (int i = 10; i >= 0; i--) raw[n++] = (f->cob_id >> i) & 1;
    raw[n++] = 0;
    raw[n++] = 0;
    raw[n++] = 0;
    for (int i = 3; i >= 0; i--) raw[n++] = (f->dlc >> i) & 1;
    for (int k = 0; k < f->dlc; k++)
        for (int i = 7; i >= 0; i--) raw[n++] = (f->data[k] >> i) & 1;
    uint16_t crc = crc15_long_division(f);
    for (int i = 14; i >= 0; i--) raw[n++] = (crc >> i) & 1;
    int run = 0;
    uint8_t last = 2;
    for (int i = 0; i < n; i++) {
        out[m++] = raw[i];
        if (raw[i] == last) run++;
        else {
            last = raw[i];
            run = 1;
        }
        if (run == 5) { /* the stuff bit, which starts the next run */
            last = (uint8_t)!last;
            out[m++] = last;
            run = 1;
        }
    }
    for (int i = 5; i < m; i++)
        if (out[i] == out[i - 1] && out[i] == out[i - 2] && out[i] == out[i - 3] && out[i] == out[i - 4] &&
            out[i] == out[i - 5])
            fail_msg("six equal bits after stuffing at %d", i);
    return m + 10;
}

static void test_frame_bits(void **state)
{
    (void)state;
    /* worst case: 8 n + 44 + floor((33 + 8 n) / 4), without the intermission */
    assert_int_equal(lindy_bus_frame_bits_worst(0), 52);
    assert_int_equal(lindy_bus_frame_bits_worst(4), 92);
    assert_int_equal(lindy_bus_frame_bits_worst(6), 112);
    assert_int_equal(lindy_bus_frame_bits_worst(8), 132);
    assert_int_equal(lindy_bus_frame_bits_worst(9), 0);
    /* the CRC divides the message: appending it leaves remainder 0 */
    test_rng_t r;
    test_rng_seed(&r, 7);
    for (int t = 0; t < 200; t++) {
        lindy_co_frame_t f = { (uint16_t)(test_rng_u64(&r) & 0x7FF), (uint8_t)(test_rng_u64(&r) % 9), { 0 } };
        for (int k = 0; k < 8; k++) f.data[k] = (uint8_t)test_rng_u64(&r);
        int bits = lindy_bus_frame_bits(&f);
        assert_true(bits >= 44 + 8 * f.dlc);
        assert_true(bits <= lindy_bus_frame_bits_worst(f.dlc));
    }
    /* SYNC 0x080, dlc 0: 0 00010000000 000 0000 then CRC; the runs of zeros
     * need stuff bits, an alternating payload needs fewer than zeros */
    lindy_co_frame_t z = { 0x000, 8, { 0 } }, alt = { 0x555, 8, { 0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55 } };
    assert_true(lindy_bus_frame_bits(&z) > lindy_bus_frame_bits(&alt));
    assert_true(lindy_bus_frame_bits(&z) >= 44 + 64 + 64 / 5);
    assert_int_equal(lindy_bus_bits_ns(135, 1000000), 135000);
    assert_int_equal(lindy_bus_bits_ns(135, 800000), 168750);
    /* stuffing against an explicit stuffer */
    for (int t = 0; t < 300; t++) {
        lindy_co_frame_t f = { (uint16_t)(test_rng_u64(&r) & 0x7FF), (uint8_t)(test_rng_u64(&r) % 9), { 0 } };
        int zeros = t % 3 == 0; /* long runs need the most stuff bits */
        for (int k = 0; k < 8; k++) f.data[k] = zeros ? 0 : (uint8_t)test_rng_u64(&r);
        assert_int_equal(lindy_bus_frame_bits(&f), stuffed_bits_ref(&f));
    }
    /* CRC-15 against a plain polynomial long division of the bit string */
    for (int t = 0; t < 100; t++) {
        lindy_co_frame_t f = { (uint16_t)(test_rng_u64(&r) & 0x7FF), (uint8_t)(test_rng_u64(&r) % 9), { 0 } };
        for (int k = 0; k < 8; k++) f.data[k] = (uint8_t)test_rng_u64(&r);
        assert_int_equal(lindy_bus_crc15(&f), crc15_long_division(&f));
    }
}

static void test_bus_model(void **state)
{
    (void)state;
    lindy_bus_t bus;
    assert_int_equal(lindy_bus_init(&bus, 1000000, 1), 0);
    lindy_co_frame_t a = { 0x202, 4, { 0 } }, b = { 0x080, 0, { 0 } }, c = { 0x181, 6, { 0 } };
    lindy_bus_submit(&bus, &a, 1, 100);
    lindy_bus_submit(&bus, &b, 0, 100);
    lindy_bus_submit(&bus, &c, 2, 100);
    lindy_bus_slot_t out[8];
    int n = 0;
    assert_int_equal(lindy_bus_poll(&bus, 100, out, 8, &n), 0);
    assert_int_equal(n, 0);
    assert_int_equal(lindy_bus_next_event_us(&bus), 100 + 52);
    assert_int_equal(lindy_bus_poll(&bus, 10000, out, 8, &n), 0);
    assert_int_equal(n, 3);
    /* arbitration order and back-to-back timing with the 3-bit intermission */
    assert_int_equal(out[0].f.cob_id, 0x080);
    assert_int_equal(out[0].arrive_ns, (100 + 52) * 1000);
    assert_int_equal(out[1].f.cob_id, 0x181);
    assert_int_equal(out[1].arrive_ns, (100 + 55 + 112) * 1000);
    assert_int_equal(out[2].f.cob_id, 0x202);
    assert_int_equal(out[2].arrive_ns, (100 + 55 + 115 + 92) * 1000);
    /* a frame queued while the bus is busy waits; a lower id queued later
     * still wins the next arbitration */
    lindy_bus_submit(&bus, &a, 1, 20000);
    assert_int_equal(lindy_bus_poll(&bus, 20010, out, 8, &n), 0);
    lindy_bus_submit(&bus, &c, 2, 20010);
    lindy_bus_submit(&bus, &b, 0, 20050);
    assert_int_equal(lindy_bus_poll(&bus, 30000, out, 8, &n), 0);
    assert_int_equal(n, 3);
    assert_int_equal(out[0].f.cob_id, 0x202);
    assert_int_equal(out[1].f.cob_id, 0x080);
    assert_int_equal(out[1].start_ns, (20000 + 95) * 1000);
    assert_int_equal(out[2].f.cob_id, 0x181);
    /* a frame that becomes ready during another's transmission cannot
     * pre-empt it, whatever its identifier */
    lindy_co_frame_t low = { 0x700, 1, { 0 } };
    lindy_bus_submit(&bus, &low, 3, 25000);
    lindy_bus_submit(&bus, &b, 0, 25020);
    lindy_bus_slot_t two[2];
    assert_int_equal(lindy_bus_poll(&bus, 26000, two, 2, &n), 0);
    assert_int_equal(n, 2);
    assert_int_equal(two[0].f.cob_id, 0x700);
    assert_int_equal(two[0].start_ns, 25000 * 1000);
    assert_int_equal(two[1].start_ns, two[0].arrive_ns + 3000);
    double load = lindy_bus_load_take(&bus, 30000);
    assert_true(load > 0 && load < 0.1);
    /* bad input */
    lindy_co_frame_t badf = { 0x900, 0, { 0 } };
    assert_int_equal(lindy_bus_submit(&bus, &badf, 0, 30000), -1);
    assert_int_equal(lindy_bus_init(&bus, 5000000, 0), -1);
}

static void test_bus_load_default_layout(void **state)
{
    (void)state;
    const int64_t period_ns = PERIOD_US * 1000;
    /* worst-case stuffing, staggered TPDO2: the same load every cycle */
    for (int cyc = 1; cyc <= 4; cyc++) {
        int64_t t = lindy_bus_default_cycle_ns(4, cyc, 1, 1000000);
        assert_int_equal(t, 1010000);
        assert_true(t <= period_ns * 6 / 10);
    }
    /* all TPDO2s on one SYNC would exceed 60 % in that cycle */
    int64_t peak = 0, sum = 0;
    for (int cyc = 1; cyc <= 4; cyc++) {
        int64_t t = lindy_bus_default_cycle_ns(4, cyc, 0, 1000000);
        sum += t;
        if (t > peak) peak = t;
    }
    assert_int_equal(peak, 1355000);
    assert_int_equal(sum / 4, 1010000);
    /* thirteen 8-byte frames: the "about 1.7 ms" */
    int64_t thirteen = lindy_bus_bits_ns(lindy_bus_frame_bits_worst(0) + 3 + 12 * (lindy_bus_frame_bits_worst(8) + 3),
                                         1000000);
    assert_int_equal(thirteen, 1675000);

    /* the real thing: four drives and a master on the bus model, actual stuffing */
    static lindy_drive402_t drv[4];
    lindy_bus_t bus;
    assert_int_equal(lindy_bus_init(&bus, 1000000, 0), 0);
    for (int i = 0; i < 4; i++) assert_int_equal(lindy_drive402_init(&drv[i], (uint8_t)(i + 1), act(), NULL), 0);
    int64_t now = 0;
    lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
    int nout;
    for (int i = 0; i < 4; i++) lindy_drive402_process(&drv[i], now, 0, 0, out, LINDY_DRIVE402_MAX_TX, &nout);
    lindy_co_frame_t start = { LINDY_CO_COB_NMT, 2, { LINDY_CO_NMT_CMD_START, 0 } };
    for (int i = 0; i < 4; i++) lindy_drive402_rx(&drv[i], &start, now);
    double max_load = 0, max_busy_us = 0;
    int tpdo2_seen = 0;
    lindy_bus_load_take(&bus, 0);
    for (int cyc = 0; cyc < 40; cyc++) {
        int64_t t0 = (int64_t)(cyc + 1) * PERIOD_US;
        lindy_co_frame_t sync = { LINDY_CO_COB_SYNC, 0, { 0 } };
        lindy_bus_submit(&bus, &sync, -1, t0);
        int64_t t = t0, busy0 = bus.busy_ns_total;
        /* step the bus event by event through the cycle */
        for (int guard = 0; guard < 200; guard++) {
            lindy_bus_slot_t got[16];
            int n = 0;
            lindy_bus_poll(&bus, t, got, 16, &n);
            for (int k = 0; k < n; k++) {
                int64_t at = (got[k].arrive_ns + 999) / 1000;
                tpdo2_seen += (got[k].f.cob_id & 0x780) == LINDY_CO_COB_TPDO2;
                for (int i = 0; i < 4; i++) {
                    if (got[k].sender == i) continue; /* no self-receive */
                    lindy_drive402_rx(&drv[i], &got[k].f, at);
                    lindy_drive402_process(&drv[i], at, 0.1 * i, 0.5, out, LINDY_DRIVE402_MAX_TX, &nout);
                    for (int j = 0; j < nout; j++) lindy_bus_submit(&bus, &out[j], i, at);
                }
                if (got[k].f.cob_id == LINDY_CO_COB_SYNC) /* the master's RPDOs follow its SYNC */
                    for (int i = 0; i < 4; i++) {
                        lindy_co_frame_t rp = { (uint16_t)(LINDY_CO_COB_RPDO1 + i + 1), 4, { 0x06, 0, 0x10, 0 } };
                        lindy_bus_submit(&bus, &rp, -1, at);
                    }
            }
            int64_t next = lindy_bus_next_event_us(&bus);
            if (next >= t0 + PERIOD_US) break;
            t = next > t ? next : t + 1;
        }
        double busy_us = (double)(bus.busy_ns_total - busy0) * 1e-3;
        if (busy_us > max_busy_us) max_busy_us = busy_us;
        double load = lindy_bus_load_take(&bus, t0 + PERIOD_US);
        if (cyc > 2 && load > max_load) max_load = load;
    }
    print_message("bus load, 4 drives at 2 ms, 1 Mbit/s, actual stuffing: peak %.1f %% (%.0f us per cycle); "
                  "worst-case stuffing %.1f %%\n",
                  100.0 * max_load, max_busy_us, 100.0 * 1010000.0 / (double)period_ns);
    assert_true(tpdo2_seen >= 4 * 9);
    assert_true(max_load > 0.3);
    assert_true(max_load <= 0.6);
    for (int i = 0; i < 4; i++) assert_int_equal(drv[i].state, LINDY_CO_402_READY_TO_SWITCH_ON);
}

//---------------------------------------------------------------- EDS

static void test_eds_sections(void **state)
{
    (void)state;
    FILE *fp = fopen("hal/canopen/lindy_drive.eds", "r");
    if (!fp) fp = fopen("../../hal/canopen/lindy_drive.eds", "r");
    if (!fp) fail_msg("hal/canopen/lindy_drive.eds not found (run from the repository root)");
    static const char *const want[] = { "1000", "1001", "1017", "1018", "1400", "1600", "1800", "1801",
                                        "1A00", "1A01", "603F", "6040", "6041", "605A", "6060", "6061",
                                        "6064", "606C", "6071", "6072", "6076", "6077", "6502",
                                        "1A00sub1", "1A00sub2", "1A01sub1", "1A01sub2", "1600sub1", "1600sub2",
                                        "FileInfo", "DeviceInfo", "MandatoryObjects", "OptionalObjects" };
    enum { NW = sizeof want / sizeof want[0] };
    int seen[NW] = { 0 };
    uint32_t map_default[3][3] = { { 0 } }; /* 1600, 1A00, 1A01 sub 1..2 */
    char line[256], section[64] = "";
    int lines = 0;
    while (fgets(line, sizeof line, fp) && lines++ < 10000) {
        if (line[0] == '[') {
            char *end = strchr(line, ']');
            assert_non_null(end);
            *end = 0;
            snprintf(section, sizeof section, "%.63s", line + 1);
            for (int i = 0; i < NW; i++) seen[i] += strcmp(section, want[i]) == 0;
            continue;
        }
        unsigned v;
        if (sscanf(line, "DefaultValue=0x%x", &v) == 1) {
            const char *maps[3] = { "1600sub", "1A00sub", "1A01sub" };
            for (int m = 0; m < 3; m++)
                if (strncmp(section, maps[m], 7) == 0 && (section[7] == '1' || section[7] == '2'))
                    map_default[m][section[7] - '0'] = v;
        }
    }
    fclose(fp);
    for (int i = 0; i < NW; i++)
        if (seen[i] != 1) fail_msg("EDS section [%s] appears %d times", want[i], seen[i]);
    /* the EDS mapping is the drive's */
    master_start(NULL, 0);
    const uint16_t mi[3] = { 0x1600, 0x1A00, 0x1A01 };
    for (int m = 0; m < 3; m++)
        for (uint8_t s = 1; s <= 2; s++) assert_int_equal(map_default[m][s], sdo_read_v(mi[m], s));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_and_nmt),
        cmocka_unit_test(test_heartbeat_timing),
        cmocka_unit_test(test_heartbeat_on_nmt_change),
        cmocka_unit_test(test_enable_sequence),
        cmocka_unit_test(test_torque_lag_limit_scaling),
        cmocka_unit_test(test_no_lag_config),
        cmocka_unit_test(test_quick_stop),
        cmocka_unit_test(test_rpdo_timeout_fault_and_reset),
        cmocka_unit_test(test_rpdo_event_timer_and_nmt_loss),
        cmocka_unit_test(test_sdo_read_every_object),
        cmocka_unit_test(test_sdo_writes_and_aborts),
        cmocka_unit_test(test_sdo_segmented_download),
        cmocka_unit_test(test_sdo_codec),
        cmocka_unit_test(test_pdo_mapping),
        cmocka_unit_test(test_tpdo2_every_4th_sync),
        cmocka_unit_test(test_encoder_quantization),
        cmocka_unit_test(test_malformed_frames),
        cmocka_unit_test(test_init_args),
        cmocka_unit_test(test_frame_bits),
        cmocka_unit_test(test_bus_model),
        cmocka_unit_test(test_bus_load_default_layout),
        cmocka_unit_test(test_eds_sections),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
