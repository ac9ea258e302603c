/* The CANopen fixture of the harnesses (fuzz_bus.h). */
#include "fuzz_bus.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "canopen/co_defs.h"
#include "ctl/ctl_drives.h"
#include "lindy_types.h"
#include "robot/robot_params.h"

#define T0_US 1000000

static void die(const char *what, const fz_bus_t *b)
{
    fprintf(stderr, "fuzz_bus: %s (phase %s)\n", what, lindy_co_phase_name(b->m.phase));
    abort();
}

/* co_master.h: "The set-point travels only with the enable operation command: 0 in every other
 * controlword", so no fuzzed frame may make the master send torque while a drive switches. */
static void check_rpdo(const fz_bus_t *b, const lindy_co_frame_t *f)
{
    if (f->cob_id <= LINDY_CO_COB_RPDO1 || f->cob_id > LINDY_CO_COB_RPDO1 + FZ_NDRV || f->dlc < 4) return;
    const uint16_t cw = (uint16_t)(f->data[0] | f->data[1] << 8);
    const int16_t tq = (int16_t)(f->data[2] | f->data[3] << 8);
    const int enable_op = (cw & LINDY_CO_CW_CMD_ENABLE_OPERATION_MASK) == LINDY_CO_CW_CMD_ENABLE_OPERATION;
    if (!enable_op && tq != 0) die("RPDO1 carries a torque without the enable operation command", b);
}

void fz_bus_to_drives(fz_bus_t *b, int64_t t)
{
    lindy_co_frame_t f;
    for (int k = 0; k < 4 * LINDY_CO_MASTER_TXQ && lindy_co_master_tx_pop(&b->m, &f) == 1; k++) {
        check_rpdo(b, &f);
        for (int j = 0; j < FZ_NDRV; j++)
            if (!(b->deaf >> j & 1u)) (void)lindy_drive402_rx(&b->d[j], &f, t);
    }
}

void fz_bus_drives_run(fz_bus_t *b, int64_t t)
{
    for (int j = 0; j < FZ_NDRV; j++) {
        lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
        int n = 0;
        if (lindy_drive402_process(&b->d[j], t, b->q[j], 0.0, out, LINDY_DRIVE402_MAX_TX, &n) != 0) continue;
        for (int k = 0; k < n; k++)
            if (!(b->mute >> j & 1u)) (void)lindy_co_master_rx(&b->m, &out[k], t + 50);
    }
}

static void xfer(fz_bus_t *b, int64_t t)
{
    fz_bus_to_drives(b, t);
    fz_bus_drives_run(b, t);
}

void fz_bus_cycle(fz_bus_t *b, const double *tau)
{
    const int64_t t = b->now;
    (void)lindy_co_master_cycle_begin(&b->m, t);
    xfer(b, t + 10);
    (void)lindy_co_master_cycle_end(&b->m, t + 500);
    for (int i = 0; tau != NULL && i < b->m.n; i++) (void)lindy_co_master_set_torque(&b->m, i, tau[i]);
    (void)lindy_co_master_cycle_send(&b->m, t + 600);
    xfer(b, t + 600);
    (void)lindy_co_master_process(&b->m, t + 800);
    xfer(b, t + 800);
    b->now += LINDY_PERIOD_US;
}

static void bus_init(fz_bus_t *b)
{
    const lindy_robot_params_t *p = &lindy_params_quattro;
    memset(b, 0, sizeof *b);
    b->now = T0_US;
    lindy_drive402_cfg_t dc;
    lindy_drive402_cfg_default(&dc);
    for (int j = 0; j < FZ_NDRV; j++)
        if (lindy_drive402_init(&b->d[j], (uint8_t)(j + 1), &p->leg[j].act, &dc) != 0) die("drive init", b);
    lindy_co_master_opts_t o;
    lindy_ctl_drives_master_opts(p, &o); /* lindy-ctl's own (FZ_NDRV is the Quattro's nleg) */
    if (o.n_nodes != FZ_NDRV) die("master options", b);
    if (lindy_co_master_init(&b->m, &o) != 0) die("master init", b);
}

static void until(fz_bus_t *b, lindy_co_phase_t ph, int max_cycles, const double *tau)
{
    for (int k = 0; k < max_cycles && b->m.phase != ph; k++) fz_bus_cycle(b, tau);
    if (b->m.phase != ph) die(lindy_co_phase_name(ph), b);
}

void fz_bus_snapshots(fz_bus_t snap[FZ_SNAP_COUNT])
{
    static const double tau[FZ_NDRV] = { 0.5, -0.5, 1.0, -1.0 };
    fz_bus_t b;
    bus_init(&b);
    snap[FZ_SNAP_IDLE] = b;
    if (lindy_co_master_start(&b.m, b.now) != 0) die("start", &b);
    snap[FZ_SNAP_RESET] = b;
    until(&b, LINDY_CO_PHASE_CONFIG, 50, NULL);
    snap[FZ_SNAP_CONFIG] = b;
    fz_bus_t f = b;
    until(&b, LINDY_CO_PHASE_ENABLE, 200, NULL);
    snap[FZ_SNAP_ENABLE] = b;
    until(&b, LINDY_CO_PHASE_RUN, 500, NULL);
    for (int k = 0; k < 10; k++) fz_bus_cycle(&b, tau);
    snap[FZ_SNAP_RUN] = b;
    if (lindy_co_master_shutdown(&b.m, b.now, LINDY_CO_SHUTDOWN_QUICK_STOP) != 0) die("shutdown", &b);
    fz_bus_cycle(&b, NULL);
    snap[FZ_SNAP_SHUTDOWN] = b;
    until(&b, LINDY_CO_PHASE_STOPPED, 500, NULL);
    snap[FZ_SNAP_STOPPED] = b;
    f.mute = (1u << FZ_NDRV) - 1u;
    until(&f, LINDY_CO_PHASE_FAILED, 500, NULL);
    f.mute = 0;
    snap[FZ_SNAP_FAILED] = f;
}
