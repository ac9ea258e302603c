/* Tests of hal/canopen/co_master_seq.c: boot, SDO set-up, the DS402 enable and shutdown sequences, heartbeats. */
#define _POSIX_C_SOURCE 200809L
#include <string.h>

#include "co_master_fixture.h"

/* The controlwords drive j received, repeats folded. */
static void expect_cws(int j, const uint16_t *want, int n)
{
    assert_int_equal(g_x.ncw[j], n);
    for (int k = 0; k < n; k++) assert_int_equal(g_x.cw[j][k], want[k]);
}

static const uint16_t k_enable_seq[3] = { 0x0006, 0x0007, 0x000F }; /* shutdown, switch on, enable operation */

//---------------------------------------------------------------- tests: boot

static void test_boot_four_drives(void **state)
{
    (void)state;
    boot4();
    const uint32_t rated_mnm[4] = { 1300, 1100, 900, 1500 };
    for (int i = 0; i < 4; i++) {
        const lindy_co_node_t *nd = lindy_co_master_node(&g_x.m, i);
        assert_non_null(nd);
        assert_int_equal(nd->rated_mnm, rated_mnm[i]);
        assert_int_equal(nd->rated_mnm, g_x.d[i].od_6076_rated_torque_mnm);
        assert_int_equal(nd->tpdo2_every, 4);
        assert_int_equal(nd->rpdo_timer_set, 1);
        assert_int_equal(g_x.d[i].od_1400_event_timer_ms, 20);
        assert_int_equal(g_x.d[i].od_1017_heartbeat_ms, 100);
        assert_int_equal(g_x.d[i].od_6060_mode, 10);
        assert_int_equal(g_x.d[i].nmt, LINDY_CO_NMT_OPERATIONAL);
        assert_int_equal(g_x.d[i].state, LINDY_CO_402_OPERATION_ENABLED);
        expect_cws(i, k_enable_seq, 3); /* the DS402 enable sequence, nothing else */
        assert_int_equal(nd->fault_resets, 0);
        assert_int_equal(nd->faults, 0);
    }
    assert_true(lindy_co_master_all_enabled(&g_x.m));
    assert_int_equal(events_total(&g_x.m), 0);
    assert_int_equal(g_x.m.stat.rx_malformed, 0);
    /* SYNCs from NMT start on: three DS402 steps, the fourth reports operation enabled */
    assert_int_equal(g_x.m.stat.syncs, 4);
    for (int k = 0; k < 20; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_RUN);
    assert_int_equal(events_total(&g_x.m), 0);
    for (int i = 0; i < 4; i++) assert_int_equal(g_x.m.node[i].tpdo1_stale_count + g_x.m.node[i].tpdo2_stale_count, 0);
}

/* A warm-up of 300 SYNCs (0.6 s, longer than the 500 ms step timeout): every drive is held
 * ready to switch on, power stage off, then enabled by the usual sequence without a timeout. */
static void test_enable_hold_warms_up_powered_off(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    o.enable_hold_syncs = 300;
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_ENABLE, 50);
    const uint32_t syncs0 = g_x.m.stat.syncs;
    for (int k = 0; k < 300; k++) {
        cycle(&g_x, NULL);
        for (int i = 0; i < 4; i++) assert_true(g_x.d[i].state != LINDY_CO_402_OPERATION_ENABLED && g_x.d[i].state != LINDY_CO_402_SWITCHED_ON);
    }
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_ENABLE);
    assert_true(g_x.m.stat.syncs - syncs0 >= 300);
    for (int i = 0; i < 4; i++) assert_int_equal(g_x.d[i].state, LINDY_CO_402_READY_TO_SWITCH_ON);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 20);
    for (int i = 0; i < 4; i++) {
        expect_cws(i, k_enable_seq, 3);
        assert_int_equal(g_x.d[i].state, LINDY_CO_402_OPERATION_ENABLED);
    }
    assert_int_equal(events_total(&g_x.m), 0);
    o.enable_hold_syncs = -1;
    const char *what = NULL;
    assert_int_not_equal(lindy_co_master_opts_check(&o, &what), 0);
}

/* A master that restarts while its drives are enabled: the NMT reset makes
 * every enabled drive fault (abort connection, 0x8100), drive 2 is already
 * in fault (RPDO timeout); the new boot resets all four. The EMCYs of the
 * reset come before NMT start: recorded, no fault (what the boot clears). */
static void test_boot_resets_faulted_drives(void **state)
{
    (void)state;
    boot4();
    g_x.deaf_rpdo[1] = 1; /* RPDO timeout by the 20 ms event timer the master wrote, EMCY 0x8250, fault */
    for (int k = 0; k < 14; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.d[1].state, LINDY_CO_402_FAULT);
    assert_int_equal(g_x.m.node[1].emcy.code, 0x8250);
    g_x.deaf_rpdo[1] = 0;
    memset(g_x.ncw, 0, sizeof g_x.ncw);
    lindy_co_event_t ev;
    while (lindy_co_master_event_pop(&g_x.m, &ev)) {
    }
    assert_int_equal(lindy_co_master_start(&g_x.m, g_x.now), 0);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    for (int j = 0; j < 4; j++) {
        const lindy_co_node_t *nd = &g_x.m.node[j];
        assert_int_equal(nd->fault_resets, 1);
        const uint16_t want[4] = { 0x0080, 0x0006, 0x0007, 0x000F }; /* fault reset first */
        expect_cws(j, want, 4);
        assert_int_equal(g_x.d[j].state, LINDY_CO_402_OPERATION_ENABLED);
        assert_int_equal(nd->emcy_count, 2); /* the fault, then the error reset of the fault reset */
        assert_int_equal(nd->emcy.code, 0x0000);
    }
    /* drive 2's EMCY of the first run was its event; the reset's three are recorded only */
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_EMCY], 1);
    assert_int_equal(g_x.m.stat.emcy_before_start, 3);
    assert_int_equal(lindy_co_master_event_pop(&g_x.m, &ev), 0);
}

static void test_boot_timeout_missing_node(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    o.boot_timeout_us = 100000;
    o.reset_resend_us = 30000;
    setup(3, &o); /* node 4 absent */
    run_until(&g_x, LINDY_CO_PHASE_FAILED, 100);
    assert_int_equal(events_total(&g_x.m), 1);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_BOOT_TIMEOUT);
    assert_int_equal(ev.node_id, 4);
    assert_int_equal(ev.node, 3);
    assert_true(ev.t_us >= T0_US + 100000 && ev.t_us <= T0_US + 100000 + LINDY_PERIOD_US);
    assert_int_equal(g_x.m.stat.resets_sent, 3); /* 0, 30, 60 ms: a later one would leave < 30 ms to answer */
    assert_true(lindy_co_master_shutdown_done(&g_x.m));
    for (int i = 0; i < 3; i++) assert_int_equal(g_x.m.node[i].faults, 0);
    assert_int_equal(g_x.m.node[3].faults, 1u << LINDY_CO_FAULT_BOOT_TIMEOUT);
    assert_int_equal(g_x.m.stat.syncs, 0);
}

static void test_enable_timeout_names_node_and_step(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    o.enable_timeout_us = 20000;
    setup(4, &o);
    g_x.deaf_rpdo[2] = 1; /* drive 3 never sees a controlword */
    run_until(&g_x, LINDY_CO_PHASE_FAILED, 100);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_ENABLE_TIMEOUT], 1);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_ENABLE_TIMEOUT);
    assert_int_equal(ev.node_id, 3);
    assert_int_equal(ev.step, LINDY_CO_STEP_SHUTDOWN);
    assert_string_equal(lindy_co_step_name((lindy_co_step_t)ev.step), "shutdown");
    assert_int_equal(ev.code & 0x4F, 0x40); /* its statusword: switch on disabled */
    /* the others had been enabled: disabled again, then NMT stop for all */
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_STOPPED);
        assert_true(g_x.d[j].state == LINDY_CO_402_READY_TO_SWITCH_ON ||
                    g_x.d[j].state == LINDY_CO_402_SWITCH_ON_DISABLED);
    }
    assert_int_equal(g_x.d[0].state, LINDY_CO_402_READY_TO_SWITCH_ON);
}

//---------------------------------------------------------------- tests: heartbeat

static void test_heartbeat_loss(void **state)
{
    (void)state;
    boot4();
    for (int k = 0; k < 60; k++) cycle(&g_x, NULL); /* past the first heartbeats */
    assert_true(g_x.m.node[2].heartbeats >= 1);
    g_x.mute[2] = 1;
    int64_t last = g_x.last_hb_us[2];
    for (int k = 0; k < 120; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_HEARTBEAT_LOST], 1);
    lindy_co_event_t ev;
    int found = 0;
    while (lindy_co_master_event_pop(&g_x.m, &ev))
        if (ev.kind == LINDY_CO_FAULT_HEARTBEAT_LOST) {
            found = 1;
            assert_int_equal(ev.node_id, 3);
            assert_true(ev.t_us > last + 150000);
            assert_true(ev.t_us <= last + 150000 + LINDY_PERIOD_US);
        } else {
            assert_int_equal(ev.kind, LINDY_CO_FAULT_STALE_TPDO); /* the muted node's PDOs, too */
            assert_int_equal(ev.node_id, 3);
        }
    assert_true(found);
    assert_int_equal(g_x.m.node[0].faults | g_x.m.node[1].faults | g_x.m.node[3].faults, 0);
}

//---------------------------------------------------------------- tests: shutdown

static void shutdown_case(lindy_co_shutdown_t mode, lindy_co_402_state_t want, uint16_t want_cw)
{
    boot4();
    const double tau[4] = { 1.0, 1.0, -1.0, 0.5 };
    for (int k = 0; k < 5; k++) cycle(&g_x, tau);
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, g_x.now - LINDY_PERIOD_US + 900, mode), 0);
    assert_int_equal(lindy_co_master_shutdown_done(&g_x.m), 0);
    int k = 0;
    while (!lindy_co_master_shutdown_done(&g_x.m) && k++ < 20) cycle(&g_x, tau);
    assert_true(k <= 4);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_STOPPED);
    const lindy_co_frame_t stop = { 0x000, 2, { 0x02, 0x00 } };
    assert_int_equal(g_x.last_tx.cob_id, stop.cob_id);
    assert_int_equal(g_x.last_tx.dlc, 2);
    assert_memory_equal(g_x.last_tx.data, stop.data, 2);
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_STOPPED);
        assert_int_equal(g_x.d[j].state, want);
        assert_int_equal(g_x.d[j].od_603F_error_code, 0);
        assert_int_equal(g_x.cw[j][g_x.ncw[j] - 1], want_cw);
        assert_true(lindy_drive402_torque_nm(&g_x.d[j], g_x.now) == 0.0);
    }
    assert_int_equal(events_total(&g_x.m), 0);
    int before = g_x.tx_count;
    cycle(&g_x, tau); /* stopped: no SYNC, no RPDO */
    assert_int_equal(g_x.tx_count, before);
}

static void test_shutdown_disable(void **state)
{
    (void)state;
    shutdown_case(LINDY_CO_SHUTDOWN_DISABLE, LINDY_CO_402_READY_TO_SWITCH_ON, 0x0006);
}

static void test_shutdown_quick_stop(void **state)
{
    (void)state;
    shutdown_case(LINDY_CO_SHUTDOWN_QUICK_STOP, LINDY_CO_402_SWITCH_ON_DISABLED, 0x0002);
}

/* The master's quick stop runs on the drives' ramp (0x6087): every drive
 * reports quick stop active to the master, its torque falls linearly from
 * where it was, and the power is off within two cycles of the command. */
static void test_shutdown_quick_stop_ramp(void **state)
{
    (void)state;
    boot4();
    const double tau[4] = { 20.0, -15.0, 10.0, 25.0 }; /* joint side: 1 Nm or so at the motor */
    for (int k = 0; k < 6; k++) cycle(&g_x, tau);
    double held[4];
    for (int j = 0; j < 4; j++) held[j] = lindy_drive402_torque_nm(&g_x.d[j], g_x.now);
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, g_x.now - LINDY_PERIOD_US + 900, LINDY_CO_SHUTDOWN_QUICK_STOP), 0);
    int seen_qsa[4] = { 0 }, cycles = 0;
    while (!lindy_co_master_shutdown_done(&g_x.m) && cycles++ < 10) {
        cycle(&g_x, tau);
        for (int j = 0; j < 4; j++) seen_qsa[j] |= g_x.m.node[j].state == LINDY_CO_402_QUICK_STOP_ACTIVE;
    }
    assert_true(cycles <= 3);
    for (int j = 0; j < 4; j++) {
        const lindy_drive402_t *d = &g_x.d[j];
        assert_true(seen_qsa[j]);
        /* the ramp began at the latching SYNC from the torque held, at 0x6087 per mille of rated per s */
        const double slope_nm_s = 2000000.0 * 1e-3 * k_rated_nm[j] * g_x.act[j].gear_ratio;
        assert_true(fabs(d->qs_tau0_nm * g_x.act[j].gear_ratio - held[j]) < 1e-9);
        const double t_end_s = fabs(held[j]) / slope_nm_s;
        assert_true(t_end_s > 0 && t_end_s < 1.5e-3);
        assert_int_equal(d->state, LINDY_CO_402_SWITCH_ON_DISABLED);
    }
    assert_int_equal(events_total(&g_x.m), 0);
}

/* Drives that stay in quick stop active (0x605A = 6): held for
 * quick_stop_hold_us, then disable voltage. */
static void test_shutdown_quick_stop_held(void **state)
{
    (void)state;
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    cfg.quick_stop_option = 6;
    g_drive_cfg = &cfg;
    boot4();
    g_drive_cfg = NULL;
    int64_t t = g_x.now - LINDY_PERIOD_US + 900;
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, t, LINDY_CO_SHUTDOWN_QUICK_STOP), 0);
    for (int k = 0; k < 10; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.d[0].state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    int k = 0;
    while (!lindy_co_master_shutdown_done(&g_x.m) && k++ < 60) cycle(&g_x, NULL);
    assert_true(lindy_co_master_shutdown_done(&g_x.m));
    /* quick stop active seen one cycle after the command, held 50 ms = 25 cycles */
    assert_true(g_x.now - t >= 50000 && g_x.now - t <= 50000 + 4 * LINDY_PERIOD_US);
    for (int j = 0; j < 4; j++) {
        const uint16_t want[5] = { 0x0006, 0x0007, 0x000F, 0x0002, 0x0000 };
        expect_cws(j, want, 5);
        assert_int_equal(g_x.d[j].state, LINDY_CO_402_SWITCH_ON_DISABLED);
        assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_STOPPED);
    }
    assert_int_equal(events_total(&g_x.m), 0);
}

static void test_shutdown_nmt_stop_at_once(void **state)
{
    (void)state;
    boot4();
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, g_x.now, LINDY_CO_SHUTDOWN_NMT_STOP), 0);
    assert_true(lindy_co_master_shutdown_done(&g_x.m));
    xfer(&g_x, g_x.now + 10);
    assert_int_equal(g_x.last_tx.cob_id, 0x000);
    assert_int_equal(g_x.last_tx.data[0], 0x02);
    for (int j = 0; j < 4; j++) assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_STOPPED);
}

//---------------------------------------------------------------- tests: SDO set-up

/* A single scripted node 5: the master's SDO requests answered by hand. */
static void script_boot_with(lindy_co_master_opts_t *o)
{
    o->n_nodes = 1;
    o->node[0].id = 5;
    memset(&g_x, 0, sizeof g_x);
    assert_int_equal(lindy_co_master_init(&g_x.m, o), 0);
    assert_int_equal(lindy_co_master_start(&g_x.m, T0_US), 0);
    lindy_co_frame_t f;
    assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
    const uint8_t reset[2] = { 0x82, 0x00 };
    assert_int_equal(f.cob_id, 0);
    assert_memory_equal(f.data, reset, 2);
    const lindy_co_frame_t bootup = { 0x705, 1, { 0x00 } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &bootup, T0_US + 100), 1);
    assert_int_equal(lindy_co_master_process(&g_x.m, T0_US + 200), 0);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_CONFIG);
}

static void script_boot(lindy_co_master_opts_t *o)
{
    lindy_co_master_opts_default(o);
    script_boot_with(o);
}

static void expect_tx(const uint8_t want[8], uint16_t cob)
{
    lindy_co_frame_t f;
    assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
    assert_int_equal(f.cob_id, cob);
    assert_int_equal(f.dlc, 8);
    assert_memory_equal(f.data, want, 8);
}

/* The node's answer: command byte, index, sub-index, 4 data bytes (LE). */
static void answer(int64_t t, uint8_t cmd, uint16_t index, uint8_t sub, uint32_t v)
{
    lindy_co_frame_t r = { 0x585, 8, { cmd, (uint8_t)index, (uint8_t)(index >> 8), sub, (uint8_t)v, (uint8_t)(v >> 8),
                                       (uint8_t)(v >> 16), (uint8_t)(v >> 24) } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &r, t), 1);
    assert_int_equal(lindy_co_master_process(&g_x.m, t + 1), 0);
}

static void test_sdo_setup_scripted(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    script_boot(&o);
    const uint8_t w6060[8] = { 0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0 }; /* 1 byte: n = 3, e, s */
    expect_tx(w6060, 0x605);
    lindy_co_frame_t other = { 0x585, 8, { 0x60, 0x17, 0x10, 0x00 } }; /* confirms another object */
    assert_int_equal(lindy_co_master_rx(&g_x.m, &other, T0_US + 300), 0);
    answer(T0_US + 400, 0x60, 0x6060, 0x00, 0);
    const uint8_t r6076[8] = { 0x40, 0x76, 0x60, 0x00, 0, 0, 0, 0 };
    expect_tx(r6076, 0x605);
    answer(T0_US + 500, 0x43, 0x6076, 0x00, 1300); /* 4 bytes, mNm */
    assert_int_equal(g_x.m.node[0].rated_mnm, 1300);
    const uint8_t r1801[8] = { 0x40, 0x01, 0x18, 0x02, 0, 0, 0, 0 };
    expect_tx(r1801, 0x605);
    answer(T0_US + 600, 0x80, 0x1801, 0x02, 0x06020000); /* abort: object does not exist */
    const uint8_t w1017[8] = { 0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0 }; /* 2 bytes: 100 ms */
    expect_tx(w1017, 0x605);
    assert_int_equal(g_x.m.node[0].tpdo2_every, 0);
    answer(T0_US + 700, 0x60, 0x1017, 0x00, 0);
    const uint8_t w1400[8] = { 0x2B, 0x00, 0x14, 0x05, 0x14, 0x00, 0, 0 }; /* 20 ms */
    expect_tx(w1400, 0x605);
    lindy_co_frame_t nosub = { 0x585, 8, { 0x80, 0x00, 0x14, 0x05, 0x11, 0x00, 0x09, 0x06 } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &nosub, T0_US + 800), 1);
    assert_int_equal(lindy_co_master_process(&g_x.m, T0_US + 900), 0);
    assert_int_equal(g_x.m.node[0].rpdo_timer_set, 0);
    const uint8_t w6007[8] = { 0x2B, 0x07, 0x60, 0x00, 0x01, 0x00, 0, 0 }; /* abort connection: 1, fault */
    expect_tx(w6007, 0x605);
    answer(T0_US + 1000, 0x60, 0x6007, 0x00, 0);
    assert_int_equal(g_x.m.node[0].abort_set, 1);
    const uint8_t w1016[8] = { 0x23, 0x16, 0x10, 0x01, 0x96, 0x00, 0x7F, 0x00 }; /* node 127, 150 ms */
    expect_tx(w1016, 0x605);
    assert_int_equal(g_x.m.stat.heartbeats_sent, 0); /* no heartbeat before NMT start */
    answer(T0_US + 1100, 0x60, 0x1016, 0x01, 0);
    assert_int_equal(g_x.m.node[0].hb_consumer_set, 1);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_ENABLE);
    lindy_co_frame_t f;
    assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
    assert_int_equal(f.cob_id, 0);
    assert_int_equal(f.data[0], 0x01); /* NMT start */
    assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1); /* the master's first heartbeat, operational */
    assert_int_equal(f.cob_id, 0x77F);
    assert_int_equal(f.dlc, 1);
    assert_int_equal(f.data[0], 0x05);
    assert_int_equal(events_total(&g_x.m), 0);
}

/* The optional objects absent (a drive without 0x6007 or 0x1016): skipped, not written again,
 * and the boot goes on. Without hb_consumer_ms, 0x1016 is not written at all. */
static void test_sdo_setup_optional_absent(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    script_boot(&o);
    lindy_co_frame_t f;
    const uint16_t idx[5] = { 0x6060, 0x6076, 0x1801, 0x1017, 0x1400 };
    const uint32_t val[5] = { 0, 1300, 4, 0, 0 };
    for (int k = 0; k < 5; k++) {
        assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
        assert_int_equal(f.data[1] | f.data[2] << 8, idx[k]);
        answer(T0_US + 300 + 100 * k, (f.data[0] & 0xE0) == 0x40 ? 0x43 : 0x60, idx[k], f.data[3], val[k]);
    }
    const uint16_t opt[2] = { 0x6007, 0x1016 };
    for (int k = 0; k < 2; k++) {
        assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
        assert_int_equal(f.data[1] | f.data[2] << 8, opt[k]);
        lindy_co_frame_t absent = { 0x585, 8, { 0x80, f.data[1], f.data[2], f.data[3], 0x00, 0x00, 0x02, 0x06 } };
        assert_int_equal(lindy_co_master_rx(&g_x.m, &absent, T0_US + 900 + 100 * k), 1);
        assert_int_equal(lindy_co_master_process(&g_x.m, T0_US + 950 + 100 * k), 0);
    }
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_ENABLE);
    assert_int_equal(g_x.m.node[0].abort_set, 0);
    assert_int_equal(g_x.m.node[0].hb_consumer_set, 0);
    assert_int_equal(events_total(&g_x.m), 0);

    lindy_co_master_opts_default(&o);
    o.hb_consumer_ms = 0;
    script_boot_with(&o);
    const uint16_t all[6] = { 0x6060, 0x6076, 0x1801, 0x1017, 0x1400, 0x6007 };
    for (int k = 0; k < 6; k++) {
        assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
        assert_int_equal(f.data[1] | f.data[2] << 8, all[k]);
        answer(T0_US + 300 + 100 * k, (f.data[0] & 0xE0) == 0x40 ? 0x43 : 0x60, all[k], f.data[3], k == 1 ? 1300 : 4);
    }
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_ENABLE);
    assert_int_equal(g_x.m.node[0].hb_consumer_set, 0);
}

static void test_sdo_abort_and_timeout(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    script_boot(&o);
    const uint8_t w6060[8] = { 0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0 };
    expect_tx(w6060, 0x605);
    lindy_co_frame_t ab = { 0x585, 8, { 0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06 } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &ab, T0_US + 300), 1);
    assert_int_equal(lindy_co_master_process(&g_x.m, T0_US + 400), 0);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_FAILED);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_SDO_ABORT);
    assert_int_equal(ev.node_id, 5);
    assert_int_equal(ev.od_index, 0x6060);
    assert_int_equal(ev.od_sub, 0);
    assert_int_equal(ev.code, 0x06090030);

    script_boot(&o);
    expect_tx(w6060, 0x605);
    assert_int_equal(lindy_co_master_process(&g_x.m, T0_US + 200 + o.sdo_timeout_us - 1), 0);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_CONFIG);
    assert_int_equal(lindy_co_master_process(&g_x.m, T0_US + 200 + o.sdo_timeout_us), 0);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_FAILED);
    const uint8_t abort_sent[8] = { 0x80, 0x60, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05 };
    expect_tx(abort_sent, 0x605);
    ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_SDO_TIMEOUT);
    assert_int_equal(ev.node_id, 5);
    assert_int_equal(ev.od_index, 0x6060);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_four_drives),
        cmocka_unit_test(test_enable_hold_warms_up_powered_off),
        cmocka_unit_test(test_boot_resets_faulted_drives),
        cmocka_unit_test(test_boot_timeout_missing_node),
        cmocka_unit_test(test_enable_timeout_names_node_and_step),
        cmocka_unit_test(test_heartbeat_loss),
        cmocka_unit_test(test_shutdown_disable),
        cmocka_unit_test(test_shutdown_quick_stop),
        cmocka_unit_test(test_shutdown_quick_stop_ramp),
        cmocka_unit_test(test_shutdown_quick_stop_held),
        cmocka_unit_test(test_shutdown_nmt_stop_at_once),
        cmocka_unit_test(test_sdo_setup_scripted),
        cmocka_unit_test(test_sdo_setup_optional_absent),
        cmocka_unit_test(test_sdo_abort_and_timeout),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
