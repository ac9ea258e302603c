/* Tests of the connection between the CiA 402 master (hal/canopen/co_master*.c) and the emulated
 * drives (sim/drive/drive402*.c), wired in memory by co_master_fixture.h: the master's heartbeat
 * and the drives' consumer of it, the abort connection option the master writes and what it
 * makes of a drive that leaves operational, and a master started again (a crashed controller's
 * successor) bringing back drives left in Fault, enabled, or pre-operational with another
 * consumer entry. */
#define _POSIX_C_SOURCE 200809L
#include <string.h>

#include "co_master_fixture.h"

#define HB_ENTRY LINDY_CO_HB_CONSUMER_ENTRY(LINDY_CO_MASTER_ID_DEFAULT, 150)

/* The drives run on their own from t for dt_us, 1 ms a step, hearing nothing and heard by no one:
 * the master is gone. Returns, per drive, the time it faulted (-1 never). */
static void master_gone(int64_t dt_us, int64_t fault_at[NMAX])
{
    for (int j = 0; j < g_x.ndrv; j++) {
        g_x.mute[j] = 1;
        fault_at[j] = -1;
    }
    const int64_t t0 = g_x.now;
    for (int64_t t = t0; t <= t0 + dt_us; t += 1000) {
        drives_run(&g_x, t);
        for (int j = 0; j < g_x.ndrv; j++)
            if (fault_at[j] < 0 && g_x.d[j].od_603F_error_code != 0) fault_at[j] = t;
    }
    g_x.now = t0 + dt_us + LINDY_PERIOD_US;
    for (int j = 0; j < g_x.ndrv; j++) g_x.mute[j] = 0;
}

/* Cycles until one has carried the master's heartbeat. */
static void cycle_until_heartbeat(void)
{
    for (int k = 0; k < 60; k++) {
        const int n = g_x.master_hbs;
        cycle(&g_x, NULL);
        if (g_x.master_hbs > n) return;
    }
    fail_msg("no heartbeat in 60 cycles");
}

/* A fresh master (a new process: nothing of the old one kept), started now. */
static void fresh_master(const lindy_co_master_opts_t *o)
{
    memset(&g_x.m, 0, sizeof g_x.m);
    memset(g_x.ncw, 0, sizeof g_x.ncw);
    assert_int_equal(lindy_co_master_init(&g_x.m, o), 0);
    assert_int_equal(lindy_co_master_start(&g_x.m, g_x.now), 0);
}

static void expect_running(int resets_each)
{
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_OPERATIONAL);
        assert_int_equal(g_x.d[j].state, LINDY_CO_402_OPERATION_ENABLED);
        assert_int_equal(g_x.d[j].od_1016_hb_consumer, HB_ENTRY);
        assert_int_equal(g_x.d[j].od_6007_abort_option, LINDY_CO_ABORT_OPT_FAULT);
        assert_int_equal(g_x.d[j].od_603F_error_code, 0);
        assert_int_equal(g_x.m.node[j].fault_resets, resets_each);
    }
    assert_int_equal(events_total(&g_x.m), 0);
}

//---------------------------------------------------------------- heartbeat

/* The first heartbeat right after NMT start, then every 100 ms, each the last frame of its cycle;
 * the drives watch it from the first one and stay quiet. */
static void test_master_heartbeat(void **state)
{
    (void)state;
    boot4();
    assert_true(g_x.master_hbs >= 1);
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].od_1016_hb_consumer, 0x007F0096);
        assert_int_equal(g_x.d[j].od_6007_abort_option, 1);
        assert_true(g_x.d[j].hbc_armed);
        assert_int_equal(g_x.m.node[j].hb_consumer_set, 1);
        assert_int_equal(g_x.m.node[j].abort_set, 1);
    }
    for (int k = 0; k < 1000; k++) cycle(&g_x, NULL);
    assert_true(g_x.master_hbs > 20);
    /* the first follows NMT start wherever in the cycle it came; from then on one each 100 ms */
    for (int k = 2; k < 20; k++) assert_int_equal(g_x.master_hb_us[k] - g_x.master_hb_us[k - 1], 100000);
    assert_int_equal(g_x.m.stat.heartbeats_sent, (uint32_t)g_x.master_hbs);
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].stat.hb_timeouts, 0);
        assert_true(g_x.d[j].stat.hb_consumed > 20);
    }
    /* the cycle that carries one: SYNC first, RPDOs, the heartbeat last */
    while (g_x.m.hb_next_us > g_x.now) cycle(&g_x, NULL);
    const int64_t t = g_x.now;
    assert_int_equal(lindy_co_master_cycle_begin(&g_x.m, t), 1);
    xfer(&g_x, t + 10);
    assert_int_equal(lindy_co_master_cycle_end(&g_x.m, t + 500), 0);
    assert_int_equal(lindy_co_master_cycle_send(&g_x.m, t + 600), 4);
    lindy_co_frame_t f[6];
    for (int i = 0; i < 5; i++) assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f[i]), 1);
    assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f[5]), 0);
    for (int i = 0; i < 4; i++) assert_int_equal(f[i].cob_id, 0x201 + i);
    assert_int_equal(f[4].cob_id, 0x77F);
    assert_int_equal(f[4].data[0], LINDY_CO_NMT_OPERATIONAL);
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 4; j++) lindy_drive402_rx(&g_x.d[j], &f[i], t + 600);
    drives_run(&g_x, t + 600);
    /* stopped: the heartbeat goes on from process(), nothing else */
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, t + 700, LINDY_CO_SHUTDOWN_NMT_STOP), 0);
    g_x.now += LINDY_PERIOD_US;
    const int hbs = g_x.master_hbs, frames = g_x.tx_count;
    for (int k = 0; k < 250; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.tx_count, frames + 1); /* the NMT stop */
    assert_true(g_x.master_hbs - hbs >= 4);
    for (int j = 0; j < 4; j++) assert_int_equal(g_x.d[j].stat.hb_timeouts, 0);
}

/* Without the RPDO event timer a silent master leaves a drive nothing but the heartbeat: the
 * drives stop 150 ms after the last one (to the next 1 ms step), with EMCY 0x8130. With
 * lindy-ctl's 8 ms timer the timer is first: 9 ms after the last SYNC (the timer plus half a
 * SYNC interval, drive402.h), 0x8250, and the watch fires later into a drive in Fault. */
static void test_drives_stop_without_the_master(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    o.rpdo_timeout_ms = 0;
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    cycle_until_heartbeat();
    const int64_t last_hb = g_x.master_hb_us[g_x.master_hbs - 1];
    int64_t fault_at[NMAX];
    master_gone(300000, fault_at);
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].state, LINDY_CO_402_FAULT);
        assert_int_equal(g_x.d[j].od_603F_error_code, LINDY_CO_EMCY_HEARTBEAT);
        assert_true(fault_at[j] > last_hb + 150000);
        assert_true(fault_at[j] <= last_hb + 151000);
        assert_int_equal(g_x.d[j].stat.hb_timeouts, 1);
        assert_int_equal(g_x.d[j].stat.rpdo_timeouts, 0);
    }
    opts_for(&o, 4);
    o.rpdo_timeout_ms = 8;
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    cycle_until_heartbeat();
    const int64_t last_sync = g_x.now - LINDY_PERIOD_US + 10; /* when the fixture's drives got it */
    master_gone(300000, fault_at);
    for (int j = 0; j < 4; j++) {
        assert_true(fault_at[j] > last_sync + 9000);
        assert_true(fault_at[j] <= last_sync + 10000);
        assert_int_equal(g_x.d[j].od_603F_error_code, LINDY_CO_EMCY_RPDO_TIMEOUT);
        assert_int_equal(g_x.d[j].stat.hb_timeouts, 1); /* the watch fired too, into a drive in Fault */
    }
}

//---------------------------------------------------------------- abort connection

/* Another device stops node 3 (the master does not see that frame): its heartbeat says stopped,
 * the master raises nmt_left and takes its state from the 0x6007 it wrote. */
static void nmt_stop_node3(int16_t option, lindy_co_402_state_t want, int deduced)
{
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    o.abort_option = option;
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    const double tau[4] = { 1.0, 1.0, -1.0, 0.5 };
    for (int k = 0; k < 5; k++) cycle(&g_x, tau);
    const lindy_co_frame_t stop = { LINDY_CO_COB_NMT, 2, { LINDY_CO_NMT_CMD_STOP, 3 } };
    const int64_t t = g_x.now - 1000; /* between two cycles, after the master's last call */
    assert_int_equal(lindy_drive402_rx(&g_x.d[2], &stop, t), 1);
    drives_run(&g_x, t);
    const lindy_co_node_t *nd = &g_x.m.node[2];
    assert_int_equal(nd->nmt_state, LINDY_CO_NMT_STOPPED);
    assert_true(nd->faults & (1u << LINDY_CO_FAULT_NMT_LEFT));
    assert_int_equal(nd->state, want);
    assert_int_equal(nd->state_by_abort, deduced);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_NMT_LEFT);
    assert_int_equal(ev.node_id, 3);
    assert_int_equal(ev.code, LINDY_CO_NMT_STOPPED);
    assert_int_equal(events_total(&g_x.m), 1);
    for (int j = 0; j < 4; j++)
        if (j != 2) assert_int_equal(g_x.m.node[j].faults, 0);
    cycle(&g_x, tau); /* stale now, state kept */
    assert_int_equal(nd->state, want);
}

static void test_nmt_left_by_option(void **state)
{
    (void)state;
    nmt_stop_node3(LINDY_CO_ABORT_OPT_FAULT, LINDY_CO_402_FAULT, 1);
    assert_int_equal(g_x.d[2].od_603F_error_code, LINDY_CO_EMCY_COMM);
    nmt_stop_node3(LINDY_CO_ABORT_OPT_DISABLE_VOLTAGE, LINDY_CO_402_SWITCH_ON_DISABLED, 1);
    assert_int_equal(g_x.d[2].state, LINDY_CO_402_SWITCH_ON_DISABLED);
    nmt_stop_node3(LINDY_CO_ABORT_OPT_QUICK_STOP, LINDY_CO_402_OPERATION_ENABLED, 0); /* the ramp's end unknown */
    nmt_stop_node3(LINDY_CO_ABORT_OPT_NONE, LINDY_CO_402_OPERATION_ENABLED, 0);
    assert_int_equal(g_x.d[2].state, LINDY_CO_402_OPERATION_ENABLED); /* and so it is */
}

/* A heartbeat of a node not yet heard operational is one sent before NMT start; a heartbeat with
 * the master's own id is another device the drives would take for the master. */
static void test_nmt_watch_and_foreign_heartbeat(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    setup(4, &o);
    for (int k = 0; k < 50 && !g_x.m.node[0].configured; k++) cycle(&g_x, NULL);
    g_x.mute[0] = 1; /* drive 1's operational heartbeat after NMT start does not reach the master */
    run_until(&g_x, LINDY_CO_PHASE_ENABLE, 50);
    assert_int_equal(g_x.m.node[0].op_seen, 0);
    const lindy_co_frame_t preop = { 0x701, 1, { LINDY_CO_NMT_PRE_OPERATIONAL } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &preop, g_x.now), 1);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_NMT_LEFT], 0);
    g_x.mute[0] = 0;
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    lindy_co_event_t ev;
    while (lindy_co_master_event_pop(&g_x.m, &ev)) assert_int_equal(ev.kind, LINDY_CO_FAULT_STALE_TPDO);
    lindy_co_master_clear_faults(&g_x.m);
    const lindy_co_frame_t twin = { 0x77F, 1, { LINDY_CO_NMT_OPERATIONAL } };
    const uint32_t foreign0 = g_x.m.stat.rx_bad[LINDY_CO_REJ_FOREIGN];
    assert_int_equal(lindy_co_master_rx(&g_x.m, &twin, g_x.now), 0);
    assert_int_equal(g_x.m.stat.rx_bad[LINDY_CO_REJ_FOREIGN], foreign0 + 1);
    for (int j = 0; j < 4; j++) {
        ev = pop_one();
        assert_int_equal(ev.kind, LINDY_CO_FAULT_FOREIGN_FRAME);
        assert_int_equal(ev.code, 0x77F);
        assert_int_equal(ev.node_id, j + 1);
    }
}

//---------------------------------------------------------------- a master started again

/* The controller crashed in RUN; the plant ran on: the drives' RPDO timer faulted them. A new
 * master's boot clears the Faults and enables them; its EMCYs were those of the old run. */
static void test_restart_drives_in_fault(void **state)
{
    (void)state;
    boot4();
    for (int k = 0; k < 20; k++) cycle(&g_x, NULL);
    int64_t fault_at[NMAX];
    master_gone(500000, fault_at);
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.d[j].state, LINDY_CO_402_FAULT);
        assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_OPERATIONAL);
    }
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    fresh_master(&o);
    const int cycles = run_until(&g_x, LINDY_CO_PHASE_RUN, 100);
    assert_true(cycles <= 40);
    expect_running(1);
    assert_int_equal(g_x.m.stat.emcy_before_start, 0); /* a drive in Fault has nothing new to report */
    for (int k = 0; k < 100; k++) cycle(&g_x, NULL);
    assert_int_equal(events_total(&g_x.m), 0);
}

/* A lockstep plant stands still while no SYNC comes: the drives are still enabled, operational,
 * watching the old master's heartbeat, when the new one starts. Its NMT reset makes each take
 * its abort connection reaction (Fault, EMCY 0x8100 before NMT start: recorded, no fault). */
static void test_restart_drives_enabled(void **state)
{
    (void)state;
    boot4();
    const double tau[4] = { 1.0, -1.0, 0.5, 0.0 };
    for (int k = 0; k < 20; k++) cycle(&g_x, tau);
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    fresh_master(&o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 100);
    expect_running(1);
    assert_int_equal(g_x.m.stat.emcy_before_start, 4);
    for (int j = 0; j < 4; j++) assert_int_equal(g_x.m.node[j].emcy.code, 0x0000); /* the fault reset's */
}

/* Drives left pre-operational (an old master's NMT, 0x6007 = 0 so they stayed enabled) with a
 * consumer entry of another producer and 0x6007 changed: the reset and the set-up restore both. */
static void test_restart_drives_preop_other_consumer(void **state)
{
    (void)state;
    boot4();
    for (int j = 0; j < 4; j++) {
        g_x.d[j].od_6007_abort_option = LINDY_CO_ABORT_OPT_NONE;
        g_x.d[j].od_1016_hb_consumer = LINDY_CO_HB_CONSUMER_ENTRY(100, 50);
        const lindy_co_frame_t preop = { LINDY_CO_COB_NMT, 2, { LINDY_CO_NMT_CMD_PREOP, 0 } };
        assert_int_equal(lindy_drive402_rx(&g_x.d[j], &preop, g_x.now), 1);
    }
    g_x.mute[0] = g_x.mute[1] = g_x.mute[2] = g_x.mute[3] = 1;
    drives_run(&g_x, g_x.now);
    for (int j = 0; j < 4; j++) {
        g_x.mute[j] = 0;
        assert_int_equal(g_x.d[j].nmt, LINDY_CO_NMT_PRE_OPERATIONAL);
        assert_int_equal(g_x.d[j].state, LINDY_CO_402_OPERATION_ENABLED);
    }
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    fresh_master(&o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 100);
    /* reset communication in pre-operational is no operational left: no fault to reset */
    expect_running(0);
    for (int j = 0; j < 4; j++) assert_int_equal(g_x.d[j].stat.hb_timeouts, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_master_heartbeat),
        cmocka_unit_test(test_drives_stop_without_the_master),
        cmocka_unit_test(test_nmt_left_by_option),
        cmocka_unit_test(test_nmt_watch_and_foreign_heartbeat),
        cmocka_unit_test(test_restart_drives_in_fault),
        cmocka_unit_test(test_restart_drives_enabled),
        cmocka_unit_test(test_restart_drives_preop_other_consumer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
