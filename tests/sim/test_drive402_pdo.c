/* Tests of the emulated drive's process data (sim/drive/drive402_pdo.c): the
 * RPDO timeout by missed SYNCs and by the event timer on the SYNC grid with
 * the fault, fault reaction and fault reset it leads to (and the loss of
 * connection when the master leaves operational), repeated and conflicting
 * RPDOs and the frames refused by reason, the PDO frames against their
 * mapping objects, and TPDO2 on every 4th SYNC with the node's phase. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "canopen/co_defs.h"
#include "drive/drive402.h"
#include "drive402_test_util.h"

//---------------------------------------------------------------- RPDO timeout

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
    g_m.now_us += LINDY_PERIOD_US;
    sync_only(); /* the last RPDO is applied here */
    assert_false(tpdo1_sw() & LINDY_CO_SW_WARNING);
    g_m.now_us += LINDY_PERIOD_US;
    sync_only();
    assert_true(tpdo1_sw() & LINDY_CO_SW_WARNING);
    assert_null(find(LINDY_CO_COB_EMCY + NODE));
    g_m.now_us += LINDY_PERIOD_US;
    sync_only();
    assert_null(find(LINDY_CO_COB_EMCY + NODE));
    g_m.now_us += LINDY_PERIOD_US;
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
        g_m.now_us += LINDY_PERIOD_US;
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
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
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

/* A SYNC at t (then the drive runs), and an RPDO1 at t. */
static void sync_at(int64_t t)
{
    g_m.now_us = t;
    sync_only();
}

static void rpdo_at(int64_t t, int16_t pm)
{
    g_m.now_us = t;
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, pm);
    run();
}

static int timed_out(void) { return g_m.d.stat.rpdo_timeouts > 0; }

/* The event timer as the firmware sets it (8 ms at 2 ms SYNCs), judged on the
 * SYNC grid: three lost RPDOs in a row ride through whatever the arrival
 * times within their periods, the fourth missed SYNC faults, and a silent
 * bus faults half an interval after the timer. */
static void test_rpdo_event_timer_on_the_sync_grid(void **state)
{
    (void)state;
    for (int lost = 3; lost <= 4; lost++) {
        master_start(NULL, 1);
        assert_int_equal(sdo_write(LINDY_CO_OD_1400_RPDO1_COMM, LINDY_CO_PDO_COMM_SUB_EVENT_TIMER, 8, 2), 0);
        hold_torque(500);
        int64_t t = g_m.last_sync_us + LINDY_PERIOD_US;
        /* the last RPDO before the loss comes early in its period, the SYNC that applies it late */
        rpdo_at(t - LINDY_PERIOD_US + 50, 500);
        sync_at(t + 300);
        for (int k = 1; k <= lost; k++) { /* RPDOs lost; the SYNCs keep coming, early */
            sync_at(t + k * LINDY_PERIOD_US);
            assert_true(tpdo1_sw() & LINDY_CO_SW_WARNING);
            if (k < 4) assert_false(timed_out());
        }
        if (lost == 3) {
            /* the next RPDO comes as late as it can, the SYNC after it late again: no fault */
            rpdo_at(t + 4 * LINDY_PERIOD_US - 20, 400);
            assert_false(timed_out());
            sync_at(t + 4 * LINDY_PERIOD_US + 300);
            assert_false(timed_out());
            assert_false(tpdo1_sw() & LINDY_CO_SW_WARNING);
            assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
            assert_int_equal(g_m.d.od_6071_target_torque, 400);
            assert_null(find(LINDY_CO_COB_EMCY + NODE));
        } else {
            /* the fourth SYNC without a set-point: the drive would hold it 10 ms */
            assert_true(timed_out());
            expect_emcy(LINDY_CO_EMCY_RPDO_TIMEOUT, LINDY_CO_ERR_REG_GENERIC | LINDY_CO_ERR_REG_COMM);
            assert_int_equal(g_m.d.state, LINDY_CO_402_FAULT_REACTION_ACTIVE);
        }
    }
    /* with the timer set, the drive's own count of 3 missed SYNCs is not used */
    master_start(NULL, 1);
    assert_int_equal(sdo_write(LINDY_CO_OD_1400_RPDO1_COMM, LINDY_CO_PDO_COMM_SUB_EVENT_TIMER, 20, 2), 0);
    hold_torque(500);
    for (int k = 0; k < 8; k++) {
        g_m.now_us += LINDY_PERIOD_US;
        sync_only();
    }
    assert_false(timed_out());
    assert_int_equal(g_m.d.rpdo_missed, 7); /* the first SYNC applied the last RPDO */

    /* a silent bus: no SYNC, no RPDO; the last SYNC applied the set-point */
    master_start(NULL, 1);
    assert_int_equal(sdo_write(LINDY_CO_OD_1400_RPDO1_COMM, LINDY_CO_PDO_COMM_SUB_EVENT_TIMER, 8, 2), 0);
    hold_torque(500);
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    const int64_t latched = g_m.last_sync_us;
    g_m.now_us = latched + 8999; /* 8 ms + half the 2 ms interval */
    run();
    assert_false(timed_out());
    g_m.now_us = latched + 9001;
    run();
    assert_true(timed_out());
    assert_int_equal(g_m.d.od_603F_error_code, LINDY_CO_EMCY_RPDO_TIMEOUT);
}

static void test_nmt_loss(void **state)
{
    (void)state;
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

//---------------------------------------------------------------- frames from elsewhere

/* Several RPDO1s before one SYNC: a repeat is one RPDO, different bytes
 * (a second source) apply none; frames on the drive's own COB-IDs and bad
 * SYNC counters are refused and counted by reason. */
static void test_repeats_conflicts_and_refusals(void **state)
{
    (void)state;
    master_start(NULL, 1);
    hold_torque(300);
    /* the master's repeat: same bytes, taken once */
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 600);
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 600);
    assert_int_equal(g_m.d.stat.rx_repeated, 1);
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_int_equal(g_m.d.od_6071_target_torque, 600);
    assert_false(tpdo1_sw() & LINDY_CO_SW_WARNING);
    /* a foreign full-torque RPDO after the master's: neither applies */
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 700);
    lindy_co_frame_t foreign = { (uint16_t)(LINDY_CO_COB_RPDO1 + NODE), 4, { 0x0F, 0x00, 0xFF, 0x7F } };
    assert_int_equal(lindy_drive402_rx(&g_m.d, &foreign, g_m.now_us), -1);
    assert_int_equal(lindy_drive402_rx(&g_m.d, &foreign, g_m.now_us), -1); /* one window, counted once */
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_int_equal(g_m.d.stat.rx_bad[LINDY_DRIVE402_RX_CONFLICT], 1);
    assert_int_equal(g_m.d.od_6071_target_torque, 600); /* the previous set-point stays */
    assert_true(tpdo1_sw() & LINDY_CO_SW_WARNING);      /* reported as a missing RPDO */
    assert_int_equal(g_m.d.rpdo_missed, 1);
    /* and before the master's: the same */
    g_m.now_us += RPDO_DELAY_US;
    assert_int_equal(lindy_drive402_rx(&g_m.d, &foreign, g_m.now_us), 1);
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 700);
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_int_equal(g_m.d.stat.rx_bad[LINDY_DRIVE402_RX_CONFLICT], 2);
    assert_int_equal(g_m.d.od_6071_target_torque, 600);
    /* the next clean window applies again */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 700);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 700);
    assert_int_equal(g_m.d.od_6071_target_torque, 700);
    assert_false(tpdo1_sw() & LINDY_CO_SW_WARNING);

    /* another node with this id: its TPDO1, EMCY, heartbeat reach nothing */
    const lindy_drive402_stat_t s0 = g_m.d.stat;
    const uint16_t own[] = { 0x080 + NODE, 0x180 + NODE, 0x280 + NODE, 0x580 + NODE, 0x700 + NODE };
    for (size_t i = 0; i < sizeof own / sizeof own[0]; i++) {
        lindy_co_frame_t f = { own[i], 1, { 0x05 } };
        assert_int_equal(lindy_drive402_rx(&g_m.d, &f, g_m.now_us), -1);
    }
    assert_int_equal(g_m.d.stat.rx_bad[LINDY_DRIVE402_RX_OWN_COB_ID] - s0.rx_bad[LINDY_DRIVE402_RX_OWN_COB_ID], 5);
    lindy_co_frame_t other = { 0x180 + NODE + 1, 6, { 0 } };
    assert_int_equal(lindy_drive402_rx(&g_m.d, &other, g_m.now_us), 0); /* another node's: ignored */
    /* SYNC counters outside 1..240 are not SYNCs: no TPDO answers them */
    const uint8_t bad_counter[] = { 0, 241, 255 };
    for (int i = 0; i < 3; i++) {
        lindy_co_frame_t f = { LINDY_CO_COB_SYNC, 1, { bad_counter[i] } };
        g_m.now_us += LINDY_PERIOD_US;
        assert_int_equal(lindy_drive402_rx(&g_m.d, &f, g_m.now_us), -1);
        run();
        assert_null(find(LINDY_CO_COB_TPDO1 + NODE));
    }
    lindy_co_frame_t ok = { LINDY_CO_COB_SYNC, 1, { 240 } };
    assert_int_equal(lindy_drive402_rx(&g_m.d, &ok, g_m.now_us), 1);
    assert_int_equal(g_m.d.stat.rx_bad[LINDY_DRIVE402_RX_SYNC_COUNTER] - s0.rx_bad[LINDY_DRIVE402_RX_SYNC_COUNTER], 3);
    assert_int_equal(g_m.d.stat.rx_malformed - s0.rx_malformed, 3);
    for (int r = 0; r < LINDY_DRIVE402_RX_REASONS; r++)
        assert_string_not_equal(lindy_drive402_rx_reason_name((lindy_drive402_rx_reason_t)r), "?");
    assert_string_equal(lindy_drive402_rx_reason_name(LINDY_DRIVE402_RX_REASONS), "?");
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
        g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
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
            g_m.now_us += LINDY_PERIOD_US;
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rpdo_timeout_fault_and_reset),
        cmocka_unit_test(test_rpdo_event_timer_on_the_sync_grid),
        cmocka_unit_test(test_nmt_loss),
        cmocka_unit_test(test_repeats_conflicts_and_refusals),
        cmocka_unit_test(test_pdo_mapping),
        cmocka_unit_test(test_tpdo2_every_4th_sync),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
