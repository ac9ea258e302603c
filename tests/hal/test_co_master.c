/* Tests of the CiA 402 master (hal/canopen/co_master) against emulated
 * drives (sim/drive/drive402) in this process, frames passed by hand and a
 * fake clock, plus hand-scripted nodes for the SDO failure paths.
 *
 * One fixture cycle at T (period 2 ms), the order of the firmware loop:
 *   cycle_begin(T); frames to the drives at T+10, drives run, their frames
 *   to the master at T+60; cycle_end(T+500); set-points; cycle_send(T+600);
 *   frames to the drives, drives run; process(T+800); frames again.
 * Every master call runs inside LINDY_ASSERT_NO_ALLOC. The actuators are
 * the quattro's (gear 20, 2^20 counts per motor turn) with a different
 * rated torque per drive, so a value read from the wrong node shows.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "canopen/co_402.h"
#include "canopen/co_defs.h"
#include "canopen/co_master.h"
#include "drive/drive402.h"
#include "robot/robot_params.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define PERIOD_US 2000
#define NMAX 8
#define T0_US 1000000
#define TWO_PI 6.283185307179586
#define CW_LOG 32

static const double k_rated_nm[NMAX] = { 1.3, 1.1, 0.9, 1.5, 1.2, 1.0, 0.8, 1.4 };

typedef struct {
    lindy_co_master_t m;
    lindy_drive402_t d[NMAX];
    lindy_actuator_params_t act[NMAX];
    int ndrv;                       /* drives present: node ids 1..ndrv */
    int64_t now;                    /* start of the current cycle */
    double q[NMAX], qd[NMAX];
    int drop_tpdo1[NMAX];           /* TPDO1s of drive i still to drop */
    int drop_tpdo2[NMAX];           /* drop every TPDO2 of drive i */
    int mute[NMAX];                 /* drop every frame of drive i */
    int deaf_rpdo[NMAX];            /* drive i gets no RPDO1 */
    int hold_tpdo2[NMAX];           /* deliver drive i's TPDO2 after cycle_end (late) */
    lindy_co_frame_t held;
    int nheld;
    int64_t last_hb_us[NMAX];       /* last heartbeat of drive i the master got */
    uint16_t cw[NMAX][CW_LOG];      /* controlwords drive i received, repeats folded */
    int ncw[NMAX];
    lindy_co_frame_t last_tx;       /* last frame the master sent */
    int tx_count;
} fix_t;

static fix_t g_x;
static const lindy_drive402_cfg_t *g_drive_cfg; /* NULL: the drives' defaults */

//---------------------------------------------------------------- fixture

static void log_cw(fix_t *x, int j, const lindy_co_frame_t *f)
{
    uint16_t cw = (uint16_t)(f->data[0] | (f->data[1] << 8));
    if (x->ncw[j] > 0 && x->cw[j][x->ncw[j] - 1] == cw) return;
    if (x->ncw[j] < CW_LOG) x->cw[j][x->ncw[j]++] = cw;
}

static void to_drives(fix_t *x, int64_t t)
{
    for (int k = 0; k < 4 * LINDY_CO_MASTER_TXQ; k++) {
        lindy_co_frame_t f;
        int r = 0;
        LINDY_ASSERT_NO_ALLOC(r = lindy_co_master_tx_pop(&x->m, &f));
        if (r != 1) return;
        x->last_tx = f;
        x->tx_count++;
        for (int j = 0; j < x->ndrv; j++) {
            int rpdo = f.cob_id == LINDY_CO_COB_RPDO1 + j + 1;
            if (rpdo && x->deaf_rpdo[j]) continue;
            if (rpdo) log_cw(x, j, &f);
            lindy_drive402_rx(&x->d[j], &f, t);
        }
    }
    fail_msg("transmit queue never ran dry");
}

static int dropped(fix_t *x, int j, const lindy_co_frame_t *f)
{
    if (x->mute[j]) return 1;
    if (f->cob_id == LINDY_CO_COB_TPDO1 + j + 1 && x->drop_tpdo1[j] > 0) {
        x->drop_tpdo1[j]--;
        return 1;
    }
    int tpdo2 = f->cob_id == LINDY_CO_COB_TPDO2 + j + 1;
    if (tpdo2 && x->hold_tpdo2[j]) {
        x->held = *f;
        x->nheld = 1;
        return 1;
    }
    return tpdo2 && x->drop_tpdo2[j];
}

static void drives_run(fix_t *x, int64_t t)
{
    for (int j = 0; j < x->ndrv; j++) {
        lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
        int n = 0;
        assert_int_equal(lindy_drive402_process(&x->d[j], t, x->q[j], x->qd[j], out, LINDY_DRIVE402_MAX_TX, &n), 0);
        for (int k = 0; k < n; k++) {
            if (dropped(x, j, &out[k])) continue;
            if (out[k].cob_id == LINDY_CO_COB_HEARTBEAT + j + 1) x->last_hb_us[j] = t + 50;
            LINDY_ASSERT_NO_ALLOC(lindy_co_master_rx(&x->m, &out[k], t + 50));
        }
    }
}

static void xfer(fix_t *x, int64_t t)
{
    to_drives(x, t);
    drives_run(x, t);
}

/* One cycle; tau (may be NULL) are the joint torques set after cycle_end. */
static void cycle(fix_t *x, const double *tau)
{
    int64_t t = x->now;
    int rc = 0;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_co_master_cycle_begin(&x->m, t));
    assert_true(rc >= 0);
    xfer(x, t + 10);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_co_master_cycle_end(&x->m, t + 500));
    assert_int_equal(rc, 0);
    for (int i = 0; tau && i < x->m.n; i++) LINDY_ASSERT_NO_ALLOC(lindy_co_master_set_torque(&x->m, i, tau[i]));
    LINDY_ASSERT_NO_ALLOC(rc = lindy_co_master_cycle_send(&x->m, t + 600));
    assert_true(rc >= 0);
    xfer(x, t + 600);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_co_master_process(&x->m, t + 800));
    assert_int_equal(rc, 0);
    xfer(x, t + 800);
    if (x->nheld) LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&x->m, &x->held, t + 900), 1));
    x->nheld = 0;
    x->now += PERIOD_US;
}

static void opts_for(lindy_co_master_opts_t *o, int n)
{
    lindy_co_master_opts_default(o);
    o->n_nodes = n;
    for (int i = 0; i < n; i++) {
        o->node[i].gear_ratio = lindy_params_quattro.leg[0].act.gear_ratio;
        o->node[i].counts_per_rev = lindy_params_quattro.leg[0].act.encoder_counts;
    }
}

/* ndrv drives on the bus, a master for nmaster nodes (ids 1..nmaster). */
static void setup(int ndrv, const lindy_co_master_opts_t *o)
{
    memset(&g_x, 0, sizeof g_x);
    g_x.ndrv = ndrv;
    g_x.now = T0_US;
    for (int j = 0; j < ndrv; j++) {
        g_x.act[j] = lindy_params_quattro.leg[0].act;
        g_x.act[j].rated_torque_nm = k_rated_nm[j];
        g_x.act[j].peak_torque_nm = 3.0 * k_rated_nm[j];
        assert_int_equal(lindy_drive402_init(&g_x.d[j], (uint8_t)(j + 1), &g_x.act[j], g_drive_cfg), 0);
    }
    assert_int_equal(lindy_co_master_init(&g_x.m, o), 0);
    assert_int_equal(lindy_co_master_start(&g_x.m, g_x.now), 0);
}

/* Cycles until the master reaches phase (bounded); returns the cycles run. */
static int run_until(fix_t *x, lindy_co_phase_t phase, int max_cycles)
{
    for (int k = 0; k < max_cycles; k++) {
        if (x->m.phase == phase) return k;
        cycle(x, NULL);
    }
    fail_msg("phase %s not reached in %d cycles (at %s)", lindy_co_phase_name(phase), max_cycles,
             lindy_co_phase_name(x->m.phase));
    return -1;
}

static void boot4(void)
{
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
}

static int events_total(const lindy_co_master_t *m)
{
    int n = 0;
    for (int k = 0; k < LINDY_CO_FAULT_KINDS; k++) n += (int)m->event_count[k];
    return n;
}

/* The controlwords drive j received, repeats folded. */
static void expect_cws(int j, const uint16_t *want, int n)
{
    assert_int_equal(g_x.ncw[j], n);
    for (int k = 0; k < n; k++) assert_int_equal(g_x.cw[j][k], want[k]);
}

static const uint16_t k_enable_seq[3] = { 0x0006, 0x0007, 0x000F }; /* shutdown, switch on, enable operation */

static lindy_co_event_t pop_one(void)
{
    lindy_co_event_t ev;
    memset(&ev, 0xFF, sizeof ev);
    assert_int_equal(lindy_co_master_event_pop(&g_x.m, &ev), 1);
    return ev;
}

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

/* A master that restarts while its drives are enabled: the NMT reset makes
 * every enabled drive fault (abort connection, 0x8100), drive 2 is already
 * in fault (RPDO timeout); the new boot resets all four. */
static void test_boot_resets_faulted_drives(void **state)
{
    (void)state;
    boot4();
    g_x.deaf_rpdo[1] = 1; /* RPDO timeout after 3 SYNCs, EMCY 0x8250, fault */
    for (int k = 0; k < 6; k++) cycle(&g_x, NULL);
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
    /* the new boot reports the three faults the reset caused, not drive 2's older one */
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_EMCY], 1 + 3);
    for (int j = 0; j < 3; j++) {
        ev = pop_one();
        assert_int_equal(ev.kind, LINDY_CO_FAULT_EMCY);
        assert_int_equal(ev.code, 0x8100);
        assert_int_equal(ev.node_id, j == 0 ? 1 : j + 2);
    }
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
    assert_true(ev.t_us >= T0_US + 100000 && ev.t_us <= T0_US + 100000 + PERIOD_US);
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

//---------------------------------------------------------------- tests: cycle data

static void test_torque_setpoints_both_ways(void **state)
{
    (void)state;
    boot4();
    const double tau[4] = { 2.0, -1.5, 0.7, 3.3 };
    for (int k = 0; k < 8; k++) cycle(&g_x, tau); /* two TPDO2 periods */
    for (int i = 0; i < 4; i++) {
        double g = g_x.act[i].gear_ratio, rated = k_rated_nm[i];
        long pm = lround(1000.0 * tau[i] / (g * rated));
        assert_int_equal(g_x.d[i].od_6071_target_torque, pm);
        assert_int_equal(g_x.m.node[i].target_pm, pm);
        double applied = lindy_drive402_torque_nm(&g_x.d[i], g_x.now);
        assert_true(fabs(applied - tau[i]) <= 0.5e-3 * rated * g + 1e-9);
        /* back through TPDO2: torque actual in per mille, to joint Nm */
        assert_int_equal(g_x.m.node[i].torque_pm, pm);
        assert_true(fabs(g_x.m.node[i].tau_nm - (double)pm * 1e-3 * rated * g) < 1e-9);
    }
    /* 2.0 Nm at gear 20 on 1.3 Nm rated: 76.9 per mille, by hand */
    assert_int_equal(g_x.d[0].od_6071_target_torque, 77);

    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 0, 1e4), LINDY_CO_MASTER_CLAMPED);
    assert_int_equal(g_x.m.node[0].target_pm, 32767);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 1, -1e4), LINDY_CO_MASTER_CLAMPED);
    assert_int_equal(g_x.m.node[1].target_pm, -32768);
    assert_int_equal(g_x.m.node[0].clamped, 1);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 4, 1.0), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, -1, 1.0), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 2, NAN), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(g_x.m.node[2].target_pm, 0);
    cycle(&g_x, NULL);
    cycle(&g_x, NULL);
    assert_int_equal(g_x.d[0].od_6071_target_torque, 32767);
    assert_true(lindy_drive402_statusword(&g_x.d[0]) & LINDY_CO_SW_INTERNAL_LIMIT); /* the drive clips at 0x6072 */
    assert_int_equal(g_x.d[2].od_6071_target_torque, 0);
}

static void test_positions_in_radians(void **state)
{
    (void)state;
    boot4();
    const double q[4] = { 0.3, -0.2, 1.1, -2.5 }, qd[4] = { 1.0, -0.5, 0.0, 2.0 };
    memcpy(g_x.q, q, sizeof q);
    memcpy(g_x.qd, qd, sizeof qd);
    for (int k = 0; k < 5; k++) cycle(&g_x, NULL);
    double inc_per_rad = g_x.act[0].gear_ratio * g_x.act[0].encoder_counts / TWO_PI;
    for (int i = 0; i < 4; i++) {
        const lindy_co_node_t *nd = &g_x.m.node[i];
        assert_int_equal(nd->pos_inc, (int64_t)floor(q[i] * inc_per_rad));
        assert_true(fabs(nd->q_rad - q[i]) <= 1.0 / inc_per_rad);
        assert_true(fabs(nd->qd_radps - qd[i]) <= 1.0 / inc_per_rad);
    }
}

static void test_lost_tpdos_stale_then_fault(void **state)
{
    (void)state;
    boot4();
    test_rng_t rng;
    test_rng_seed(&rng, 7);
    int run[4] = { 0 }, drops[4] = { 0 }, total = 0;
    double prev_q[4];
    for (int k = 0; k < 300; k++) {
        for (int j = 0; j < 4; j++) {
            g_x.q[j] = 0.2 * sin(0.03 * k + j);
            prev_q[j] = g_x.m.node[j].q_rad;
            int drop = run[j] < 2 && test_rng_uniform(&rng, 0, 1) < 0.15; /* never 3 in a row */
            g_x.drop_tpdo1[j] = drop;
            run[j] = drop ? run[j] + 1 : 0;
            drops[j] += drop;
        }
        cycle(&g_x, NULL);
        for (int j = 0; j < 4; j++) {
            const lindy_co_node_t *nd = &g_x.m.node[j];
            assert_int_equal(nd->tpdo1_stale, run[j] > 0);
            assert_int_equal(nd->tpdo1_fresh, run[j] == 0);
            if (run[j] > 0) assert_true(nd->q_rad == prev_q[j]); /* last value kept */
            else assert_true(fabs(nd->q_rad - g_x.q[j]) < 1e-5);
        }
    }
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.m.node[j].tpdo1_stale_count, drops[j]);
        total += drops[j];
    }
    assert_true(total > 100);
    assert_int_equal(events_total(&g_x.m), 0);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_RUN);

    /* three in a row for node 2 only */
    g_x.drop_tpdo1[1] = 3;
    cycle(&g_x, NULL);
    cycle(&g_x, NULL);
    assert_int_equal(events_total(&g_x.m), 0);
    cycle(&g_x, NULL);
    assert_int_equal(events_total(&g_x.m), 1);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_STALE_TPDO);
    assert_int_equal(ev.node_id, 2);
    assert_int_equal(ev.code, 1);
    assert_int_equal(ev.t_us, g_x.now - PERIOD_US + 500);
    for (int k = 0; k < 5; k++) cycle(&g_x, NULL); /* latched: raised once */
    assert_int_equal(events_total(&g_x.m), 1);
    assert_int_equal(g_x.m.node[1].faults, 1u << LINDY_CO_FAULT_STALE_TPDO);
    assert_int_equal(g_x.m.node[0].faults | g_x.m.node[2].faults | g_x.m.node[3].faults, 0);

    /* TPDO2 (every 4th SYNC) of node 4: 3 missed periods = 12 cycles */
    g_x.drop_tpdo2[3] = 1;
    for (int k = 0; k < 8; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_STALE_TPDO], 1);
    assert_true(g_x.m.node[3].tpdo2_stale);
    for (int k = 0; k < 4; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_STALE_TPDO], 2);
    ev = pop_one();
    assert_int_equal(ev.node_id, 4);
    assert_int_equal(ev.code, 2);
    assert_int_equal(g_x.m.node[3].tpdo2_stale_count, 3);
}

/* A TPDO2 after cycle_end answered the SYNC just closed: its cycle stays
 * stale, its values are taken, and the next period counts from it. */
static void test_late_tpdo2(void **state)
{
    (void)state;
    boot4();
    for (int k = 0; k < 8; k++) cycle(&g_x, NULL);
    g_x.hold_tpdo2[0] = 1;
    int k = 0;
    while (g_x.m.node[0].rx_late == 0 && k++ < 8) {
        g_x.qd[0] = 0.1 * k; /* every TPDO2 carries another velocity */
        cycle(&g_x, NULL);
    }
    g_x.hold_tpdo2[0] = 0;
    const lindy_co_node_t *nd = &g_x.m.node[0];
    assert_int_equal(nd->rx_late, 1);
    assert_int_equal(g_x.m.stat.rx_late, 1);
    assert_int_equal(nd->tpdo2_stale_count, 1);
    assert_true(nd->tpdo2_stale); /* the verdict of the closed cycle stands */
    const uint8_t *b = g_x.held.data; /* its values are taken all the same */
    assert_int_equal(nd->vel_inc_s, (int32_t)((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
                                              (uint32_t)b[3] << 24));
    assert_true(nd->vel_inc_s > 0);
    for (k = 0; k < 6; k++) {
        cycle(&g_x, NULL);
        assert_false(nd->tpdo2_stale);
    }
    assert_int_equal(nd->tpdo2_stale_count, 1);
    assert_int_equal(events_total(&g_x.m), 0);
}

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
            assert_true(ev.t_us <= last + 150000 + PERIOD_US);
        } else {
            assert_int_equal(ev.kind, LINDY_CO_FAULT_STALE_TPDO); /* the muted node's PDOs, too */
            assert_int_equal(ev.node_id, 3);
        }
    assert_true(found);
    assert_int_equal(g_x.m.node[0].faults | g_x.m.node[1].faults | g_x.m.node[3].faults, 0);
}

static void test_emcy_from_drive_and_by_hand(void **state)
{
    (void)state;
    boot4();
    g_x.deaf_rpdo[1] = 1; /* RPDO timeout in drive 2 */
    for (int k = 0; k < 6; k++) cycle(&g_x, NULL);
    const lindy_co_node_t *nd = &g_x.m.node[1];
    assert_int_equal(nd->emcy.code, 0x8250);
    assert_int_equal(nd->emcy.error_register, 0x11); /* generic | communication */
    assert_int_equal(nd->emcy_count, 1);
    assert_true(nd->faults & (1u << LINDY_CO_FAULT_EMCY));
    assert_true(nd->faults & (1u << LINDY_CO_FAULT_DRIVE_FAULT));
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_EMCY);
    assert_int_equal(ev.node_id, 2);
    assert_int_equal(ev.code, 0x8250);
    ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_DRIVE_FAULT);
    assert_int_equal(ev.node_id, 2);
    assert_true(ev.code & LINDY_CO_SW_FAULT);

    const lindy_co_frame_t e = { 0x083, 8, { 0x10, 0x23, 0x05, 0xA1, 0xB2, 0xC3, 0xD4, 0xE5 } };
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &e, g_x.now), 1));
    nd = &g_x.m.node[2];
    assert_int_equal(nd->emcy.code, 0x2310);
    assert_int_equal(nd->emcy.error_register, 0x05);
    const uint8_t mfr[5] = { 0xA1, 0xB2, 0xC3, 0xD4, 0xE5 };
    assert_memory_equal(nd->emcy.mfr, mfr, 5);
    assert_int_equal(nd->emcy.t_us, g_x.now);
    ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_EMCY);
    assert_int_equal(ev.node_id, 3);
    assert_int_equal(ev.code, 0x2310);
    const lindy_co_frame_t reset = { 0x083, 8, { 0 } }; /* error reset: recorded, no fault */
    lindy_co_master_clear_faults(&g_x.m);
    assert_int_equal(lindy_co_master_rx(&g_x.m, &reset, g_x.now), 1);
    assert_int_equal(nd->emcy_count, 2);
    assert_int_equal(nd->emcy.code, 0);
    assert_int_equal(nd->faults, 0);
    assert_int_equal(lindy_co_master_event_pop(&g_x.m, &ev), 0);
}

//---------------------------------------------------------------- tests: shutdown

static void shutdown_case(lindy_co_shutdown_t mode, lindy_co_402_state_t want, uint16_t want_cw)
{
    boot4();
    const double tau[4] = { 1.0, 1.0, -1.0, 0.5 };
    for (int k = 0; k < 5; k++) cycle(&g_x, tau);
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, g_x.now - PERIOD_US + 900, mode), 0);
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
    int64_t t = g_x.now - PERIOD_US + 900;
    assert_int_equal(lindy_co_master_shutdown(&g_x.m, t, LINDY_CO_SHUTDOWN_QUICK_STOP), 0);
    for (int k = 0; k < 10; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.d[0].state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    int k = 0;
    while (!lindy_co_master_shutdown_done(&g_x.m) && k++ < 60) cycle(&g_x, NULL);
    assert_true(lindy_co_master_shutdown_done(&g_x.m));
    /* quick stop active seen one cycle after the command, held 50 ms = 25 cycles */
    assert_true(g_x.now - t >= 50000 && g_x.now - t <= 50000 + 4 * PERIOD_US);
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

//---------------------------------------------------------------- tests: frames

static void test_malformed_and_rejected_frames(void **state)
{
    (void)state;
    boot4();
    lindy_co_node_t before = g_x.m.node[0];
    lindy_co_master_stats_t st0 = g_x.m.stat;
    const lindy_co_frame_t bad[] = {
        { 0x181, 5, { 0x37, 0x02, 1, 2, 3 } },  /* TPDO1 too short */
        { 0x181, 8, { 0 } },                    /* TPDO1 too long */
        { 0x281, 4, { 0 } },                    /* TPDO2 too short */
        { 0x701, 2, { 0x05, 0 } },              /* heartbeat dlc 2 */
        { 0x701, 1, { 0x33 } },                 /* no NMT state */
        { 0x081, 4, { 0x10, 0x23, 0 } },        /* EMCY short */
        { 0x800, 0, { 0 } },                    /* COB-ID beyond 11 bits */
        { 0x181, 9, { 0 } },                    /* dlc > 8 */
    };
    const lindy_co_frame_t rej[] = {
        { 0x185, 6, { 0x37, 0x02, 0, 0, 0, 0 } }, /* node 5 not configured */
        { 0x080, 0, { 0 } },                      /* a SYNC from someone else */
        { 0x000, 2, { 0x01, 0 } },                /* NMT from a second master */
        { 0x201, 4, { 0x0F, 0, 0, 0 } },          /* RPDO from a second master */
        { 0x601, 8, { 0x40, 0x41, 0x60, 0 } },    /* SDO request to node 1 */
        { 0x581, 8, { 0x43, 0x76, 0x60, 0 } },    /* SDO response, none pending */
        { 0x381, 6, { 0 } },                      /* TPDO3: not used */
        { 0x7E5, 8, { 0 } },                      /* LSS */
    };
    int nb = (int)(sizeof bad / sizeof bad[0]), nr = (int)(sizeof rej / sizeof rej[0]);
    for (int k = 0; k < nb; k++)
        LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &bad[k], g_x.now), LINDY_CO_MASTER_ERR_FRAME));
    for (int k = 0; k < nr; k++) LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &rej[k], g_x.now), 0));
    assert_int_equal(g_x.m.stat.rx_malformed - st0.rx_malformed, nb);
    assert_int_equal(g_x.m.stat.rx_rejected - st0.rx_rejected, nr);
    const lindy_co_node_t *nd = &g_x.m.node[0];
    assert_int_equal(nd->statusword, before.statusword);
    assert_int_equal(nd->pos_inc, before.pos_inc);
    assert_int_equal(nd->emcy_count, before.emcy_count);
    assert_int_equal(nd->heartbeats, before.heartbeats);
    assert_int_equal(events_total(&g_x.m), 0);
    assert_int_equal(lindy_co_master_rx(&g_x.m, NULL, g_x.now), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_rx(&g_x.m, &rej[0], g_x.now - 1), LINDY_CO_MASTER_ERR_TIME);
    assert_int_equal(g_x.m.stat.time_errors, 1);
    cycle(&g_x, NULL);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_RUN);
    assert_int_equal(events_total(&g_x.m), 0);
}

/* A single scripted node 5: the master's SDO requests answered by hand. */
static void script_boot(lindy_co_master_opts_t *o)
{
    lindy_co_master_opts_default(o);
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
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_ENABLE);
    lindy_co_frame_t f;
    assert_int_equal(lindy_co_master_tx_pop(&g_x.m, &f), 1);
    assert_int_equal(f.cob_id, 0);
    assert_int_equal(f.data[0], 0x01); /* NMT start */
    assert_int_equal(events_total(&g_x.m), 0);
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

//---------------------------------------------------------------- tests: small parts

/* Default options with field k broken; want[k] names it. */
static void opts_broken(lindy_co_master_opts_t *o, int k)
{
    lindy_co_master_opts_default(o);
    switch (k) {
    case 0: o->n_nodes = 0; break;
    case 1: o->n_nodes = 9; break;
    case 2: o->node[2].id = 1; break;
    case 3: o->node[0].id = 128; break;
    case 4: o->node[1].gear_ratio = 0; break;
    case 5: o->node[3].counts_per_rev = -1; break;
    case 6: o->hb_timeout_factor = 0.5; break;
    case 7: o->sdo_timeout_us = 0; break;
    case 8: o->enable_timeout_us = -5; break;
    default: o->stale_limit = 0; break;
    }
}

static void test_opts_and_names(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    const char *what = NULL;
    lindy_co_master_opts_default(&o);
    assert_int_equal(lindy_co_master_opts_check(&o, &what), 0);
    assert_null(what);
    const char *want[] = { "n_nodes", "n_nodes", "node.id (duplicate)", "node.id", "node.gear_ratio",
                           "node.counts_per_rev", "hb_timeout_factor", "sdo_timeout_us", "enable_timeout_us",
                           "stale_limit" };
    for (int k = 0; k < (int)(sizeof want / sizeof want[0]); k++) {
        opts_broken(&o, k);
        assert_int_equal(lindy_co_master_opts_check(&o, &what), LINDY_CO_MASTER_ERR_OPTS);
        assert_string_equal(what, want[k]);
    }
    lindy_co_master_t m;
    assert_int_equal(lindy_co_master_init(&m, &o), LINDY_CO_MASTER_ERR_OPTS);
    assert_int_equal(lindy_co_master_init(NULL, &o), LINDY_CO_MASTER_ERR_ARG);
    lindy_co_master_opts_default(&o);
    assert_int_equal(lindy_co_master_init(&m, &o), 0);
    assert_int_equal(lindy_co_master_set_torque(&m, 0, 1.0), LINDY_CO_MASTER_ERR_STATE); /* no rated torque yet */
    assert_int_equal(lindy_co_master_cycle_begin(&m, 0), 0);                              /* idle: no SYNC */

    const char *names[] = { "stale_tpdo", "heartbeat_lost", "emcy", "drive_fault", "boot_timeout",
                            "sdo_abort", "sdo_timeout", "enable_timeout", "shutdown_timeout" };
    for (int k = 0; k < LINDY_CO_FAULT_KINDS; k++) assert_string_equal(lindy_co_fault_name((lindy_co_fault_kind_t)k), names[k]);
    assert_string_equal(lindy_co_fault_name(LINDY_CO_FAULT_KINDS), "?");
    assert_string_equal(lindy_co_phase_name(LINDY_CO_PHASE_RUN), "run");

    /* statusword decoding, patterns from the CiA 402 state coding table */
    const struct { uint16_t sw; lindy_co_402_state_t s; } sw[] = {
        { 0x0000, LINDY_CO_402_NOT_READY },          { 0x0250, LINDY_CO_402_SWITCH_ON_DISABLED },
        { 0x0231, LINDY_CO_402_READY_TO_SWITCH_ON }, { 0x0233, LINDY_CO_402_SWITCHED_ON },
        { 0x1237, LINDY_CO_402_OPERATION_ENABLED },  { 0x0217, LINDY_CO_402_QUICK_STOP_ACTIVE },
        { 0x021F, LINDY_CO_402_FAULT_REACTION_ACTIVE }, { 0x0208, LINDY_CO_402_FAULT },
    };
    for (int k = 0; k < (int)(sizeof sw / sizeof sw[0]); k++) assert_int_equal(lindy_co_402_state(sw[k].sw), sw[k].s);
    uint16_t cw = 0;
    assert_int_equal(lindy_co_402_enable_cw(LINDY_CO_402_FAULT, 0x0000, &cw), LINDY_CO_STEP_FAULT_RESET);
    assert_int_equal(cw, 0x0080);
    assert_int_equal(lindy_co_402_enable_cw(LINDY_CO_402_FAULT, 0x0080, &cw), LINDY_CO_STEP_FAULT_RESET);
    assert_int_equal(cw, 0x0000);
    assert_int_equal(lindy_co_402_disable_cw(LINDY_CO_402_QUICK_STOP_ACTIVE, 1, 0, &cw), LINDY_CO_STEP_QUICK_STOP);
    assert_int_equal(cw, 0x0000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_four_drives),
        cmocka_unit_test(test_boot_resets_faulted_drives),
        cmocka_unit_test(test_boot_timeout_missing_node),
        cmocka_unit_test(test_enable_timeout_names_node_and_step),
        cmocka_unit_test(test_torque_setpoints_both_ways),
        cmocka_unit_test(test_positions_in_radians),
        cmocka_unit_test(test_lost_tpdos_stale_then_fault),
        cmocka_unit_test(test_late_tpdo2),
        cmocka_unit_test(test_heartbeat_loss),
        cmocka_unit_test(test_emcy_from_drive_and_by_hand),
        cmocka_unit_test(test_shutdown_disable),
        cmocka_unit_test(test_shutdown_quick_stop),
        cmocka_unit_test(test_shutdown_quick_stop_held),
        cmocka_unit_test(test_shutdown_nmt_stop_at_once),
        cmocka_unit_test(test_malformed_and_rejected_frames),
        cmocka_unit_test(test_sdo_setup_scripted),
        cmocka_unit_test(test_sdo_abort_and_timeout),
        cmocka_unit_test(test_opts_and_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
