/* The fixture of the CiA 402 master tests (test_co_master.c, test_co_master_seq.c): the master
 * (hal/canopen/co_master) against emulated drives (sim/drive/drive402) in this process, frames
 * passed by hand and a fake clock.
 *
 * One fixture cycle at T (period 2 ms), the order of the firmware loop:
 *   cycle_begin(T); frames to the drives at T+10, drives run, their frames
 *   to the master at T+60; cycle_end(T+500); set-points; cycle_send(T+600);
 *   frames to the drives, drives run; process(T+800); frames again.
 * Every master call runs inside LINDY_ASSERT_NO_ALLOC. The actuators are
 * the quattro's (gear 20, 2^20 counts per motor turn) with a different
 * rated torque per drive, so a value read from the wrong node shows.
 */
#ifndef LINDY_TEST_CO_MASTER_FIXTURE_H
#define LINDY_TEST_CO_MASTER_FIXTURE_H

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
    int drop_rpdo[NMAX];            /* RPDO1 frames to drive i still to drop, copies counted */
    int rpdo_frames[NMAX];          /* RPDO1 frames the master sent drive i */
    int hold_tpdo2[NMAX];           /* deliver drive i's TPDO2 after cycle_end (late) */
    lindy_co_frame_t held;
    int nheld;
    int64_t last_hb_us[NMAX];       /* last heartbeat of drive i the master got */
    uint16_t cw[NMAX][CW_LOG];      /* controlwords drive i received, repeats folded */
    int ncw[NMAX];
    lindy_co_frame_t last_tx;       /* last frame the master sent, its heartbeats aside */
    lindy_co_frame_t last_nmt;      /* last NMT command the master sent */
    int tx_count;                   /* frames the master sent, its heartbeats aside */
    int master_hbs;                 /* the master's heartbeats */
    int64_t master_hb_us[64];       /* when the first 64 went to the drives */
} fix_t;

static fix_t g_x;
static const lindy_drive402_cfg_t *g_drive_cfg; /* NULL: the drives' defaults */

//---------------------------------------------------------------- fixture

static inline void log_cw(fix_t *x, int j, const lindy_co_frame_t *f)
{
    uint16_t cw = (uint16_t)(f->data[0] | (f->data[1] << 8));
    if (x->ncw[j] > 0 && x->cw[j][x->ncw[j] - 1] == cw) return;
    if (x->ncw[j] < CW_LOG) x->cw[j][x->ncw[j]++] = cw;
}

static inline void to_drives(fix_t *x, int64_t t)
{
    for (int k = 0; k < 4 * LINDY_CO_MASTER_TXQ; k++) {
        lindy_co_frame_t f;
        int r = 0;
        LINDY_ASSERT_NO_ALLOC(r = lindy_co_master_tx_pop(&x->m, &f));
        if (r != 1) return;
        if (f.cob_id == LINDY_CO_COB_HEARTBEAT + x->m.opts.master_id) {
            if (x->master_hbs < 64) x->master_hb_us[x->master_hbs] = t;
            x->master_hbs++;
        } else {
            x->last_tx = f;
            x->tx_count++;
        }
        if (f.cob_id == LINDY_CO_COB_NMT) x->last_nmt = f;
        for (int j = 0; j < x->ndrv; j++) {
            int rpdo = f.cob_id == LINDY_CO_COB_RPDO1 + j + 1;
            x->rpdo_frames[j] += rpdo;
            if (rpdo && x->deaf_rpdo[j]) continue;
            if (rpdo && x->drop_rpdo[j] > 0) {
                x->drop_rpdo[j]--;
                continue;
            }
            if (rpdo) log_cw(x, j, &f);
            lindy_drive402_rx(&x->d[j], &f, t);
        }
    }
    fail_msg("transmit queue never ran dry");
}

static inline int dropped(fix_t *x, int j, const lindy_co_frame_t *f)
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

static inline void drives_run(fix_t *x, int64_t t)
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

static inline void xfer(fix_t *x, int64_t t)
{
    to_drives(x, t);
    drives_run(x, t);
}

/* One cycle; tau (may be NULL) are the joint torques set after cycle_end. */
static inline void cycle(fix_t *x, const double *tau)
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
    x->now += LINDY_PERIOD_US;
}

static inline void opts_for(lindy_co_master_opts_t *o, int n)
{
    lindy_co_master_opts_default(o);
    o->n_nodes = n;
    for (int i = 0; i < n; i++) {
        o->node[i].gear_ratio = lindy_params_quattro.leg[0].act.gear_ratio;
        o->node[i].counts_per_rev = lindy_params_quattro.leg[0].act.encoder_counts;
    }
}

/* ndrv drives on the bus, a master for nmaster nodes (ids 1..nmaster). */
static inline void setup(int ndrv, const lindy_co_master_opts_t *o)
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
static inline int run_until(fix_t *x, lindy_co_phase_t phase, int max_cycles)
{
    for (int k = 0; k < max_cycles; k++) {
        if (x->m.phase == phase) return k;
        cycle(x, NULL);
    }
    fail_msg("phase %s not reached in %d cycles (at %s)", lindy_co_phase_name(phase), max_cycles,
             lindy_co_phase_name(x->m.phase));
    return -1;
}

static inline void boot4(void)
{
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
}

static inline int events_total(const lindy_co_master_t *m)
{
    int n = 0;
    for (int k = 0; k < LINDY_CO_FAULT_KINDS; k++) n += (int)m->event_count[k];
    return n;
}

static inline lindy_co_event_t pop_one(void)
{
    lindy_co_event_t ev;
    memset(&ev, 0xFF, sizeof ev);
    assert_int_equal(lindy_co_master_event_pop(&g_x.m, &ev), 1);
    return ev;
}

#endif
