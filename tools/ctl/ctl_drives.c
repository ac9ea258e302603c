/* The controller's drives; see ctl_drives.h. */
#define _GNU_SOURCE
#include "ctl_drives.h"

#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static double mono_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

void lindy_ctl_drives_master_opts(const lindy_robot_params_t *p, lindy_co_master_opts_t *o)
{
    lindy_co_master_opts_default(o);
    o->n_nodes = p->nleg;
    for (int i = 0; i < p->nleg; i++) {
        o->node[i].id = (uint8_t)(i + 1);
        o->node[i].gear_ratio = p->leg[i].act.gear_ratio;
        o->node[i].counts_per_rev = p->leg[i].act.encoder_counts;
    }
    o->rpdo_timeout_ms = LINDY_CTL_RPDO_TIMEOUT_MS;
    o->stale_limit = LINDY_CTL_STALE_LIMIT;
    o->enable_hold_syncs = LINDY_CTL_WARMUP_SYNCS;
}

int lindy_ctl_drives_open(lindy_ctl_drives_t *d, const char *bus, const lindy_robot_params_t *p, char *err,
                          size_t errsz)
{
    memset(d, 0, sizeof *d);
    if (lindy_can_open(&d->can, bus, d->info, sizeof d->info) != 0) {
        snprintf(err, errsz, "CAN bus '%s': %s", bus, d->info);
        return -1;
    }
    lindy_co_master_opts_t o;
    lindy_ctl_drives_master_opts(p, &o);
    const char *what = NULL;
    if (lindy_co_master_opts_check(&o, &what) != 0 || lindy_co_master_init(&d->m, &o) != 0) {
        snprintf(err, errsz, "CiA 402 master options: %s", what ? what : "rejected");
        lindy_can_close(d->can);
        d->can = NULL;
        return -1;
    }
    return 0;
}

int lindy_ctl_drives_flush(lindy_ctl_drives_t *d)
{
    int n = 0;
    lindy_co_frame_t f;
    while (lindy_co_master_tx_pop(&d->m, &f) == 1) {
        lindy_can_frame_t c;
        memset(&c, 0, sizeof c);
        c.id = f.cob_id;
        c.dlc = f.dlc;
        memcpy(c.data, f.data, sizeof c.data);
        if (lindy_can_send(d->can, &c) == 0) n++;
        else d->tx_failed++;
    }
    return n;
}

int lindy_ctl_drives_receive(lindy_ctl_drives_t *d, int64_t now_us, unsigned what, double timeout_ms)
{
    const double end = mono_ms() + timeout_ms;
    for (;;) {
        lindy_can_frame_t c;
        int rc;
        while ((rc = lindy_can_recv(d->can, &c)) == 0) {
            if (c.id & ~0x7FFu) { /* extended, RTR and error frames are not CANopen's: counted, not used */
                lindy_co_master_rx_refused(&d->m, LINDY_CO_REJ_FRAME);
                continue;
            }
            lindy_co_frame_t f;
            f.cob_id = (uint16_t)c.id;
            f.dlc = c.dlc;
            memcpy(f.data, c.data, sizeof f.data);
            lindy_co_master_rx(&d->m, &f, now_us);
        }
        if (rc != LINDY_CAN_EAGAIN) d->rx_failed++;
        if (what && lindy_co_master_rx_complete(&d->m, what)) return 1;
        const double left = end - mono_ms();
        if (left <= 0) return 0;
        struct pollfd pfd = { .fd = lindy_can_fd(d->can), .events = POLLIN };
        const struct timespec ts = { (time_t)(left / 1e3), (long)(fmod(left, 1e3) * 1e6) };
        ppoll(&pfd, 1, &ts, NULL);
    }
}

void lindy_ctl_drives_close(lindy_ctl_drives_t *d)
{
    lindy_can_close(d->can);
    d->can = NULL;
}
