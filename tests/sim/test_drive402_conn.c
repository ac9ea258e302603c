/* Tests of the emulated drive's connection to its master
 * (sim/drive/drive402_conn.c): the abort connection option code 0x6007 and
 * the heartbeat consumer 0x1016 by SDO, the consumer's timeout (at the
 * right time, not before, not before the first heartbeat), its EMCY 0x8130,
 * and what each 0x6007 value does on each of the three connection events:
 * NMT operational left, heartbeat timeout, RPDO timeout. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "canopen/co_defs.h"
#include "drive/drive402.h"
#include "drive402_test_util.h"

#define MASTER_ID 127
#define CONSUMER_MS 25

static const uint8_t k_comm_err = LINDY_CO_ERR_REG_GENERIC | LINDY_CO_ERR_REG_COMM;

static const lindy_co_frame_t *emcy(void) { return find(LINDY_CO_COB_EMCY + NODE); }

static void expect_emcy(uint16_t code, uint8_t err_reg)
{
    const lindy_co_frame_t *e = emcy();
    assert_non_null(e);
    assert_int_equal(e->dlc, 8);
    assert_int_equal(e->data[0] | (e->data[1] << 8), code);
    assert_int_equal(e->data[2], err_reg);
}

/* The master's heartbeat (state operational unless told), taken at now. */
static void heartbeat(uint8_t state)
{
    lindy_co_frame_t f = { (uint16_t)(LINDY_CO_COB_HEARTBEAT + MASTER_ID), 1, { state } };
    send(&f);
    run();
}

static void consume_master(void)
{
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 1, LINDY_CO_HB_CONSUMER_ENTRY(MASTER_ID, CONSUMER_MS), 4),
                     0);
}

static void set_abort_option(int16_t o)
{
    assert_int_equal(sdo_write(LINDY_CO_OD_6007_ABORT_CONNECTION, 0, (uint16_t)o, 2), 0);
}

static double torque_now(void) { return lindy_drive402_torque_nm(&g_m.d, g_m.now_us); }

/* Runs the drive without SYNCs for dt_us, in 1 ms steps. */
static void idle(int64_t dt_us)
{
    for (int64_t t = 0; t < dt_us; t += 1000) {
        g_m.now_us += 1000;
        run();
    }
}

//---------------------------------------------------------------- objects

static void test_objects_by_sdo(void **state)
{
    (void)state;
    master_start(NULL, 0);
    uint32_t v = 0;
    uint8_t size = 0;
    assert_int_equal(sdo_read(LINDY_CO_OD_6007_ABORT_CONNECTION, 0, &v, &size), 0);
    assert_int_equal(v, LINDY_CO_ABORT_OPT_FAULT);
    assert_int_equal(size, 2);
    for (int16_t o = 0; o <= 3; o++) {
        set_abort_option(o);
        assert_int_equal(sdo_read_v(LINDY_CO_OD_6007_ABORT_CONNECTION, 0), (uint32_t)o);
    }
    assert_int_equal(sdo_write(LINDY_CO_OD_6007_ABORT_CONNECTION, 0, 4, 2), LINDY_CO_SDO_ABORT_VALUE_HIGH);
    assert_int_equal(sdo_write(LINDY_CO_OD_6007_ABORT_CONNECTION, 0, 0x7FFF, 2), LINDY_CO_SDO_ABORT_VALUE_HIGH);
    assert_int_equal(sdo_write(LINDY_CO_OD_6007_ABORT_CONNECTION, 0, (uint16_t)-1, 2), LINDY_CO_SDO_ABORT_VALUE_RANGE);
    assert_int_equal(sdo_write(LINDY_CO_OD_6007_ABORT_CONNECTION, 0, 1, 1), LINDY_CO_SDO_ABORT_TYPE_LEN);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_6007_ABORT_CONNECTION, 0), 3); /* refused writes change nothing */

    assert_int_equal(sdo_read(LINDY_CO_OD_1016_CONSUMER_HB, 0, &v, &size), 0);
    assert_int_equal(v, 1);
    assert_int_equal(size, 1);
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 0, 1, 1), LINDY_CO_SDO_ABORT_READ_ONLY);
    assert_int_equal(sdo_read(LINDY_CO_OD_1016_CONSUMER_HB, 1, &v, &size), 0);
    assert_int_equal(v, 0);
    assert_int_equal(size, 4);
    assert_int_equal(sdo_read(LINDY_CO_OD_1016_CONSUMER_HB, 2, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    consume_master();
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1016_CONSUMER_HB, 1), 0x007F0019);
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 1, 0x017F0019, 4), LINDY_CO_SDO_ABORT_VALUE_RANGE);
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 1, LINDY_CO_HB_CONSUMER_ENTRY(NODE, 25), 4),
                     LINDY_CO_SDO_ABORT_PARAM_INCOMP);
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 1, LINDY_CO_HB_CONSUMER_ENTRY(NODE, 0), 4), 0);
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 1, 0x12345, 2), LINDY_CO_SDO_ABORT_TYPE_LEN);

    /* reset communication: 0x1016 back to its default; 0x6007 is the application's and stays */
    consume_master();
    nmt(LINDY_CO_NMT_CMD_RESET_COMM, NODE);
    run();
    assert_int_equal(sdo_read_v(LINDY_CO_OD_1016_CONSUMER_HB, 1), 0);
    assert_int_equal(sdo_read_v(LINDY_CO_OD_6007_ABORT_CONNECTION, 0), 3);
    nmt(LINDY_CO_NMT_CMD_RESET_NODE, NODE);
    run();
    assert_int_equal(sdo_read_v(LINDY_CO_OD_6007_ABORT_CONNECTION, 0), 1);

    /* configuration defaults */
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    assert_int_equal(cfg.abort_option, LINDY_CO_ABORT_OPT_FAULT);
    assert_int_equal(cfg.hb_consumer, 0);
    lindy_drive402_t d;
    cfg.abort_option = 4;
    assert_int_equal(lindy_drive402_init(&d, NODE, act(), &cfg), -2);
    cfg.abort_option = 2;
    cfg.hb_consumer = LINDY_CO_HB_CONSUMER_ENTRY(NODE, 10);
    assert_int_equal(lindy_drive402_init(&d, NODE, act(), &cfg), -2);
    cfg.hb_consumer = 0x80000000u | LINDY_CO_HB_CONSUMER_ENTRY(MASTER_ID, 10);
    assert_int_equal(lindy_drive402_init(&d, NODE, act(), &cfg), -2);
    cfg.hb_consumer = LINDY_CO_HB_CONSUMER_ENTRY(MASTER_ID, 10);
    assert_int_equal(lindy_drive402_init(&d, NODE, act(), &cfg), 0);
    assert_int_equal(d.od_1016_hb_consumer, 0x007F000A);
    assert_int_equal(d.od_6007_abort_option, 2);
}

//---------------------------------------------------------------- heartbeat consumer

static void test_consumer_timeout_at_the_right_time(void **state)
{
    (void)state;
    master_start(NULL, 1);
    consume_master();
    /* no heartbeat yet: the consumer waits, however long */
    for (int k = 0; k < 100; k++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
    assert_int_equal(g_m.d.stat.hb_timeouts, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    /* heartbeats every 10 ms keep it quiet */
    for (int k = 0; k < 50; k++) {
        if (k % 5 == 0) heartbeat(LINDY_CO_NMT_OPERATIONAL);
        cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
    }
    assert_int_equal(g_m.d.stat.hb_timeouts, 0);
    assert_true(g_m.d.stat.hb_consumed >= 10);
    /* the last one at t0: a gap of exactly 25 ms is within the time, one microsecond more is not */
    g_m.now_us += 100;
    heartbeat(LINDY_CO_NMT_OPERATIONAL);
    const int64_t t0 = g_m.now_us;
    g_m.now_us = t0 + CONSUMER_MS * 1000;
    run();
    assert_int_equal(g_m.d.stat.hb_timeouts, 0);
    assert_null(emcy());
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    g_m.now_us += 1;
    run();
    assert_int_equal(g_m.d.stat.hb_timeouts, 1);
    expect_emcy(LINDY_CO_EMCY_HEARTBEAT, k_comm_err);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE); /* 0x6007 = 1, the default */
    assert_int_equal(g_m.d.od_603F_error_code, LINDY_CO_EMCY_HEARTBEAT);
    idle(3000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
    assert_true(fabs(torque_now()) < 1e-12);
    idle(100000); /* reported once */
    assert_int_equal(g_m.d.stat.hb_timeouts, 1);
    /* the heartbeat back re-arms the watch; the Fault stays until the fault reset */
    heartbeat(LINDY_CO_NMT_OPERATIONAL);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
    idle(CONSUMER_MS * 1000 + 1000);
    assert_int_equal(g_m.d.stat.hb_timeouts, 2);
    assert_null(emcy()); /* a drive in Fault reports nothing new */
}

/* A boot-up of the producer re-arms the watch: no timeout until its next heartbeat. Frames
 * on the consumed COB-ID are checked; other nodes' heartbeats are not the producer's. */
static void test_consumer_bootup_and_frames(void **state)
{
    (void)state;
    master_start(NULL, 0);
    consume_master();
    heartbeat(LINDY_CO_NMT_PRE_OPERATIONAL);
    heartbeat(LINDY_CO_NMT_INITIALISING);
    idle(200000);
    assert_int_equal(g_m.d.stat.hb_timeouts, 0);
    heartbeat(LINDY_CO_NMT_STOPPED);
    const uint32_t bad0 = g_m.d.stat.rx_malformed;
    lindy_co_frame_t wrong_dlc = { (uint16_t)(LINDY_CO_COB_HEARTBEAT + MASTER_ID), 2, { 5, 0 } };
    lindy_co_frame_t wrong_state = { (uint16_t)(LINDY_CO_COB_HEARTBEAT + MASTER_ID), 1, { 3 } };
    lindy_co_frame_t other = { (uint16_t)(LINDY_CO_COB_HEARTBEAT + 9), 1, { 5 } };
    for (int k = 0; k < 30; k++) {
        g_m.now_us += 1000;
        assert_int_equal(lindy_drive402_rx(&g_m.d, &wrong_dlc, g_m.now_us), -1);
        assert_int_equal(lindy_drive402_rx(&g_m.d, &wrong_state, g_m.now_us), -1);
        assert_int_equal(lindy_drive402_rx(&g_m.d, &other, g_m.now_us), 0);
        run();
    }
    assert_int_equal(g_m.d.stat.rx_bad[LINDY_DRIVE402_RX_DLC], 30);
    assert_int_equal(g_m.d.stat.rx_bad[LINDY_DRIVE402_RX_HEARTBEAT], 30);
    assert_int_equal(g_m.d.stat.rx_malformed - bad0, 60);
    assert_string_equal(lindy_drive402_rx_reason_name(LINDY_DRIVE402_RX_HEARTBEAT), "heartbeat");
    /* none of them was a heartbeat: 30 ms since the last real one */
    assert_int_equal(g_m.d.stat.hb_timeouts, 1);
    assert_int_equal(g_m.d.od_603F_error_code, LINDY_CO_EMCY_HEARTBEAT);
    /* an unused entry consumes nothing: the producer's COB-ID is then any other node's */
    assert_int_equal(sdo_write(LINDY_CO_OD_1016_CONSUMER_HB, 1, LINDY_CO_HB_CONSUMER_ENTRY(MASTER_ID, 0), 4), 0);
    lindy_co_frame_t hb = { (uint16_t)(LINDY_CO_COB_HEARTBEAT + MASTER_ID), 1, { 5 } };
    assert_int_equal(lindy_drive402_rx(&g_m.d, &hb, g_m.now_us), 0);
}

//---------------------------------------------------------------- 0x6007 per event

/* The drive enabled at 500 per mille, 0x6007 = o, the consumer armed. */
static void enabled_with(int16_t o)
{
    master_start(NULL, 1);
    set_abort_option(o);
    consume_master();
    heartbeat(LINDY_CO_NMT_OPERATIONAL);
    hold_torque(500);
    assert_true(torque_now() > 0.4 * 1.3 * 20);
}

static void expect_quick_stop_then_disabled(void)
{
    assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    const double t0 = torque_now();
    assert_true(t0 > 0);
    idle(1000);
    assert_true(torque_now() < t0); /* the 0x6087 ramp: 500 per mille in 0.25 ms at the default slope */
    idle(2000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED); /* 0x605A = 2 */
    assert_true(fabs(torque_now()) < 1e-12);
}

static void test_abort_option_on_nmt_left(void **state)
{
    (void)state;
    /* 0: no action, the torque stays; no EMCY, since an NMT command is no error */
    enabled_with(LINDY_CO_ABORT_OPT_NONE);
    const double held = torque_now();
    nmt(LINDY_CO_NMT_CMD_PREOP, NODE);
    assert_null(emcy());
    idle(20000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    assert_true(fabs(torque_now() - held) < 1e-6);
    /* 1: fault reaction with 0x8100, then Fault */
    enabled_with(LINDY_CO_ABORT_OPT_FAULT);
    nmt(LINDY_CO_NMT_CMD_PREOP, NODE);
    expect_emcy(LINDY_CO_EMCY_COMM, k_comm_err);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE);
    idle(2000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
    assert_int_equal(g_m.d.od_603F_error_code, LINDY_CO_EMCY_COMM);
    /* 1 by NMT stop: the same, its EMCY dropped in stopped (CiA 301) */
    enabled_with(LINDY_CO_ABORT_OPT_FAULT);
    const uint32_t dropped = g_m.d.stat.tx_dropped;
    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    assert_null(emcy());
    assert_int_equal(g_m.d.stat.tx_dropped, dropped + 1);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE);
    idle(2000); /* the torque decays through the 0.2 ms lag below 1 per mille of rated: Fault */
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
    assert_true(fabs(torque_now()) < 1e-12);
    /* 2: disable voltage, the power off at once */
    enabled_with(LINDY_CO_ABORT_OPT_DISABLE_VOLTAGE);
    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_true(fabs(torque_now()) < 1e-12);
    assert_int_equal(g_m.d.od_1001_error_register, 0);
    /* 3: quick stop, the ramp, then switch on disabled */
    enabled_with(LINDY_CO_ABORT_OPT_QUICK_STOP);
    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    assert_null(emcy());
    expect_quick_stop_then_disabled();
    /* power stage off (ready to switch on): leaving operational changes nothing */
    master_start(NULL, 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    nmt(LINDY_CO_NMT_CMD_STOP, NODE);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
}

/* The heartbeat event is a CiA 301 error whatever 0x6007 says: EMCY 0x8130 and 0x1001, cleared
 * (EMCY 0x0000) by the next heartbeat when no Fault holds it. */
static void test_abort_option_on_heartbeat_timeout(void **state)
{
    (void)state;
    static const int16_t opts[4] = { 0, 1, 2, 3 };
    for (int k = 0; k < 4; k++) {
        enabled_with(opts[k]);
        const double held = torque_now();
        g_m.now_us += CONSUMER_MS * 1000 + 1; /* no SYNC meanwhile: the RPDO timer is not the cause */
        run();
        expect_emcy(LINDY_CO_EMCY_HEARTBEAT, k_comm_err);
        assert_int_equal(g_m.d.od_1001_error_register, k_comm_err);
        switch (opts[k]) {
        case 0:
            assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
            assert_true(fabs(torque_now() - held) < 1e-6);
            assert_int_equal(g_m.d.od_603F_error_code, 0);
            break;
        case 1:
            assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE);
            assert_int_equal(g_m.d.od_603F_error_code, LINDY_CO_EMCY_HEARTBEAT);
            break;
        case 2:
            assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
            assert_true(fabs(torque_now()) < 1e-12);
            break;
        default: expect_quick_stop_then_disabled(); break;
        }
        idle(3000);
        heartbeat(LINDY_CO_NMT_OPERATIONAL);
        if (opts[k] == 1) {
            assert_null(emcy());
            assert_int_equal(g_m.d.od_1001_error_register, k_comm_err);
            assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
        } else {
            expect_emcy(LINDY_CO_EMCY_NO_ERROR, 0);
            assert_int_equal(g_m.d.od_1001_error_register, 0);
        }
    }
}

/* The RPDO timeout (0x1400:05 = 8 ms) through the same option; with 0 the drive goes on with
 * its last set-point, and the next RPDO clears the error. */
static void test_abort_option_on_rpdo_timeout(void **state)
{
    (void)state;
    static const int16_t opts[4] = { 0, 1, 2, 3 };
    for (int k = 0; k < 4; k++) {
        master_start(NULL, 1);
        set_abort_option(opts[k]);
        assert_int_equal(sdo_write(LINDY_CO_OD_1400_RPDO1_COMM, LINDY_CO_PDO_COMM_SUB_EVENT_TIMER, 8, 2), 0);
        hold_torque(500);
        const double held = torque_now();
        /* the first SYNC applies the last RPDO; the fourth without one is 8 ms after it */
        for (int s = 0; s < 5; s++) {
            g_m.now_us += LINDY_PERIOD_US;
            sync_only();
        }
        assert_int_equal(g_m.d.stat.rpdo_timeouts, 1);
        expect_emcy(LINDY_CO_EMCY_RPDO_TIMEOUT, k_comm_err);
        switch (opts[k]) {
        case 0:
            assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
            assert_true(fabs(torque_now() - held) < 1e-6);
            cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 200);
            g_m.now_us += LINDY_PERIOD_US;
            sync_only();
            expect_emcy(LINDY_CO_EMCY_NO_ERROR, 0);
            assert_int_equal(g_m.d.od_1001_error_register, 0);
            break;
        case 1: assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE); break;
        case 2: assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED); break;
        default: assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE); break;
        }
    }
}

/* A fault reset clears a communication error that had no Fault of its own, too. */
static void test_fault_reset_clears_comm_errors(void **state)
{
    (void)state;
    enabled_with(LINDY_CO_ABORT_OPT_DISABLE_VOLTAGE);
    g_m.now_us += CONSUMER_MS * 1000 + 1;
    run();
    assert_int_equal(g_m.d.comm_errors, LINDY_DRIVE402_COMM_ERR_HEARTBEAT);
    assert_int_equal(lindy_drive402_inject_fault(&g_m.d, LINDY_DRIVE402_ERR_OVERCURRENT, g_m.now_us), 0);
    idle(2000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT);
    assert_int_equal(sdo_write(LINDY_CO_OD_6040_CONTROLWORD, 0, LINDY_CO_CW_CMD_FAULT_RESET, 2), 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_int_equal(g_m.d.comm_errors, 0);
    assert_int_equal(g_m.d.od_1001_error_register, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_objects_by_sdo),
        cmocka_unit_test(test_consumer_timeout_at_the_right_time),
        cmocka_unit_test(test_consumer_bootup_and_frames),
        cmocka_unit_test(test_abort_option_on_nmt_left),
        cmocka_unit_test(test_abort_option_on_heartbeat_timeout),
        cmocka_unit_test(test_abort_option_on_rpdo_timeout),
        cmocka_unit_test(test_fault_reset_clears_comm_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
