/* The SYNC-driven process data of the emulated drive: the RPDO1 latch a SYNC
 * takes (and the repeats and conflicts before it), the RPDO timeout
 * monitoring on the SYNC grid, and the TPDO1 and staggered TPDO2 a
 * SYNC sends. Apart from the state machine because this is the transport
 * timing (which RPDO a SYNC applies, one SYNC of delay, which SYNC carries
 * which TPDO2), on which the bus layout of bus_timing.h and the master's
 * cycle depend, whereas the state machine only sees a controlword and a
 * set-point arrive. */
#include "drive/drive402.h"

#include <string.h>

#include "drive/drive402_internal.h"

//---------------------------------- receive ------------------------------------

#define SYNC_COUNTER_MAX 240 /* CiA 301 synchronous counter overflow value, 2..240 */

/* SYNC latches the RPDO received before it [301 synchronous RPDO]. */
int lindy_d402_rx_sync(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (f->dlc > 1) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_DLC);
    /* the counter runs 1..overflow value: 0 or more than 240 is no SYNC counter */
    if (f->dlc == 1 && (f->data[0] == 0 || f->data[0] > SYNC_COUNTER_MAX))
        return lindy_d402_refuse(d, LINDY_DRIVE402_RX_SYNC_COUNTER);
    if (d->rx.sync_ready) d->stat.sync_overrun++;
    d->rx.sync_has_counter = f->dlc == 1;
    d->rx.sync_counter = f->dlc == 1 ? f->data[0] : 0;
    d->rx.sync_us = now_us;
    d->rx.sync_has_rpdo = d->rx.rpdo_ready && !d->rx.rpdo_conflict;
    memcpy(d->rx.sync_rpdo, d->rx.rpdo, sizeof d->rx.sync_rpdo);
    d->rx.rpdo_ready = 0;
    d->rx.rpdo_conflict = 0;
    d->rx.sync_ready = 1;
    return 1;
}

int lindy_d402_rx_rpdo(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (f->dlc != 4) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_DLC);
    d->rx.rpdo_count++;
    d->rx.rpdo_last_us = now_us;
    if (d->rx.rpdo_ready) {
        if (memcmp(d->rx.rpdo, f->data, 4) == 0) {
            d->stat.rx_repeated++;
            return 1;
        }
        /* two sources: whichever came last, the drive cannot know it is the master's */
        if (!d->rx.rpdo_conflict) d->stat.rx_bad[LINDY_DRIVE402_RX_CONFLICT]++;
        d->rx.rpdo_conflict = 1;
        return -1;
    }
    memcpy(d->rx.rpdo, f->data, 4);
    d->rx.rpdo_ready = 1;
    return 1;
}

//---------------------------------- SYNC: RPDO monitoring, TPDOs ---------------

uint8_t lindy_d402_tpdo2_sync_start(const lindy_drive402_t *d) { return d->cfg.tpdo2_stagger ? d->node_id : 0; }

void lindy_d402_rpdo_timeout(lindy_drive402_t *d, int64_t t_us)
{
    if (d->rpdo_timeout_latched) return;
    d->rpdo_timeout_latched = 1;
    d->stat.rpdo_timeouts++;
    lindy_d402_conn_comm_error(d, LINDY_CO_EMCY_RPDO_TIMEOUT, t_us);
}

/* Monitoring starts with the first RPDO in operational, counted from its
 * arrival until a SYNC applies it; a new RPDO re-arms it. */
void lindy_d402_rpdo_watch(lindy_drive402_t *d)
{
    if (d->rx.rpdo_count == d->rpdo_seen_count) return;
    d->rpdo_seen_count = d->rx.rpdo_count;
    if (d->nmt != LINDY_CO_NMT_OPERATIONAL) return;
    if (!d->rpdo_monitoring) d->latch_us = d->rx.rpdo_last_us;
    d->rpdo_monitoring = 1;
    if (d->state != LINDY_CO_402_FAULT && d->state != LINDY_CO_402_FAULT_REACTION_ACTIVE) {
        d->rpdo_timeout_latched = 0;
        lindy_d402_conn_comm_ok(d, LINDY_CO_EMCY_RPDO_TIMEOUT); /* the set-points are back */
    }
}

/* The event timer on the SYNC grid (see drive402.h): at_sync, a SYNC that
 * applied no new set-point; otherwise any time between SYNCs. Half the last
 * SYNC interval either way rounds the age to whole intervals. */
void lindy_d402_rpdo_deadline(lindy_drive402_t *d, int64_t t_us, int at_sync)
{
    if (d->nmt != LINDY_CO_NMT_OPERATIONAL || !d->rpdo_monitoring || d->od_1400_event_timer_ms == 0) return;
    const int64_t timer = (int64_t)d->od_1400_event_timer_ms * 1000, half = d->sync_gap_us / 2;
    const int64_t age = t_us - d->latch_us;
    if (at_sync ? age > timer - half : age > timer + half) lindy_d402_rpdo_timeout(d, t_us);
}

/* Only an RPDO received before this SYNC counts for it: one received after
 * it belongs to the next cycle, even when both arrive before process(). */
static void sync_rpdo(lindy_drive402_t *d, int64_t t_us)
{
    if (d->rx.sync_has_rpdo) {
        d->rpdo_monitoring = 1;
        d->rpdo_missed = 0;
        d->latch_us = t_us;
        d->od_6071_target_torque = u16_to_i16(get_u16(&d->rx.sync_rpdo[2]));
        lindy_d402_controlword_apply(d, get_u16(&d->rx.sync_rpdo[0]), t_us);
        return;
    }
    if (!d->rpdo_monitoring) return;
    if (d->rpdo_missed < 255) d->rpdo_missed++;
    if (d->od_1400_event_timer_ms) lindy_d402_rpdo_deadline(d, t_us, 1);
    else if (d->cfg.rpdo_timeout_syncs && d->rpdo_missed >= d->cfg.rpdo_timeout_syncs)
        lindy_d402_rpdo_timeout(d, t_us);
}

static void tpdo_send(lindy_drive402_t *d, tx_t *tx, uint16_t base, uint32_t a, uint8_t a_bytes, uint32_t b,
                      uint8_t b_bytes)
{
    lindy_co_frame_t *f = tx_next(tx);
    if (!f) return;
    f->cob_id = (uint16_t)(base + d->node_id);
    f->dlc = (uint8_t)(a_bytes + b_bytes);
    for (int i = 0; i < a_bytes; i++) f->data[i] = (uint8_t)(a >> (8 * i));
    for (int i = 0; i < b_bytes; i++) f->data[a_bytes + i] = (uint8_t)(b >> (8 * i));
}

static int tpdo2_due(const lindy_drive402_t *d)
{
    uint32_t n = d->cfg.tpdo2_every;
    uint32_t c = d->rx.sync_has_counter ? d->rx.sync_counter : d->sync_count;
    return (c + n - lindy_d402_tpdo2_sync_start(d) % n) % n == 0;
}

void lindy_d402_stage_sync(lindy_drive402_t *d, tx_t *tx)
{
    if (!d->rx.sync_ready) return;
    d->rx.sync_ready = 0;
    if (d->nmt != LINDY_CO_NMT_OPERATIONAL) {
        if (d->rx.sync_has_rpdo) d->stat.rx_not_allowed++;
        return;
    }
    int64_t t = d->rx.sync_us;
    if (d->sync_prev_us >= 0 && t > d->sync_prev_us) d->sync_gap_us = t - d->sync_prev_us;
    d->sync_prev_us = t;
    d->sync_count++;
    d->stat.syncs++;
    sync_rpdo(d, t);
    lindy_d402_state_auto(d, t);
    lindy_d402_actuals_update(d, t); /* the sample this SYNC reports: torque before the new set-point */
    lindy_d402_seg_restart(d, t, d->state == LINDY_CO_402_OPERATION_ENABLED ? lindy_d402_target_nm(d) : 0.0);
    tpdo_send(d, tx, LINDY_CO_COB_TPDO1, lindy_drive402_statusword(d), 2, (uint32_t)d->od_6064_position, 4);
    if (tpdo2_due(d))
        tpdo_send(d, tx, LINDY_CO_COB_TPDO2, (uint32_t)d->od_606C_velocity, 4, (uint16_t)d->od_6077_torque_actual, 2);
}
