/* CiA 402 master: options, frames out, cycle data, set-points and events
 * (co_master.h). The receive path lives in co_master_rx.c, the sequencing in
 * co_master_seq.c. */
#include "canopen/co_master.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "canopen/co_master_seq.h"

#define AGE_MAX 1000000 /* cycles; keeps the TPDO2 age counter far from overflow */

//---------------------------------- small helpers ------------------------------

int lindy_co_master_cyclic(const lindy_co_master_t *m)
{
    return m->phase == LINDY_CO_PHASE_ENABLE || m->phase == LINDY_CO_PHASE_RUN || m->phase == LINDY_CO_PHASE_SHUTDOWN;
}

static int cyclic(const lindy_co_master_t *m) { return lindy_co_master_cyclic(m); }

/* Every call that takes a time refuses one earlier than the last: the
 * timeouts are differences, and a clock going back would stretch them. */
int lindy_co_master_take_time(lindy_co_master_t *m, int64_t now_us)
{
    if (now_us < m->now_us) {
        m->stat.time_errors++;
        return LINDY_CO_MASTER_ERR_TIME;
    }
    m->now_us = now_us;
    return 0;
}

static int take_time(lindy_co_master_t *m, int64_t now_us) { return lindy_co_master_take_time(m, now_us); }

//---------------------------------- options ------------------------------------

void lindy_co_master_opts_default(lindy_co_master_opts_t *o)
{
    if (!o) return;
    memset(o, 0, sizeof *o);
    o->n_nodes = 4;
    for (int i = 0; i < LINDY_CO_MASTER_MAX_NODES; i++) {
        o->node[i].id = (uint8_t)(i + 1);
        o->node[i].gear_ratio = 1.0;
        o->node[i].counts_per_rev = 0.0;
    }
    o->heartbeat_ms = 100;
    o->hb_timeout_factor = 1.5;
    o->master_id = LINDY_CO_MASTER_ID_DEFAULT;
    /* the drives' own period and the factor this master allows them (heartbeat_ms,
     * hb_timeout_factor), the other way round: one heartbeat late by half a period is ridden
     * through. A backstop, not the fast path: in operational the RPDO event timer
     * (rpdo_timeout_ms) stops a drive whose master went silent long before. */
    o->master_hb_ms = 100;
    o->hb_consumer_ms = 150;
    o->abort_option = LINDY_CO_ABORT_OPT_FAULT;
    o->rpdo_timeout_ms = 20;
    o->sdo_timeout_us = 200000;
    o->boot_timeout_us = 5000000;
    o->reset_resend_us = 500000;
    o->enable_timeout_us = 500000;
    o->quick_stop_hold_us = 50000;
    o->stale_limit = 3;
    o->rpdo_repeat = 1;
    o->rpdo_miss_limit = 3;
    o->max_speed_rps = 200.0; /* 12000 rpm: beyond any servo motor of this size */
}

static int bad(const char **what, const char *name)
{
    if (what) *what = name;
    return LINDY_CO_MASTER_ERR_OPTS;
}

#define TIME_MAX_US 3600000000LL /* an hour: longer than any sane CANopen timeout */

static int time_ok(int64_t t, int64_t lo) { return t >= lo && t <= TIME_MAX_US; }

static int nodes_check(const lindy_co_master_opts_t *o, const char **what)
{
    if (o->n_nodes < 1 || o->n_nodes > LINDY_CO_MASTER_MAX_NODES) return bad(what, "n_nodes");
    for (int i = 0; i < o->n_nodes; i++) {
        const lindy_co_node_opts_t *n = &o->node[i];
        if (n->id < LINDY_CO_NODE_ID_MIN || n->id > LINDY_CO_NODE_ID_MAX) return bad(what, "node.id");
        for (int j = 0; j < i; j++)
            if (o->node[j].id == n->id) return bad(what, "node.id (duplicate)");
        if (!isfinite(n->gear_ratio) || !(n->gear_ratio > 0)) return bad(what, "node.gear_ratio");
        if (!isfinite(n->counts_per_rev) || n->counts_per_rev < 0) return bad(what, "node.counts_per_rev");
        if (n->id == o->master_id) return bad(what, "master_id (a drive's)");
    }
    return 0;
}

/* The master's heartbeat and what the drives make of its loss. */
static int heartbeat_check(const lindy_co_master_opts_t *o, const char **what)
{
    if (o->master_id < LINDY_CO_NODE_ID_MIN || o->master_id > LINDY_CO_NODE_ID_MAX) return bad(what, "master_id");
    /* CiA 301: a consumer time shorter than the producer's period times out between two heartbeats */
    if (o->hb_consumer_ms > 0 && o->master_hb_ms > 0 && o->hb_consumer_ms <= o->master_hb_ms)
        return bad(what, "hb_consumer_ms");
    if (o->abort_option < LINDY_CO_ABORT_OPT_NONE || o->abort_option > LINDY_CO_ABORT_OPT_QUICK_STOP)
        return bad(what, "abort_option");
    return 0;
}

int lindy_co_master_opts_check(const lindy_co_master_opts_t *o, const char **what)
{
    if (what) *what = NULL;
    if (!o) return bad(what, "opts");
    int rc = nodes_check(o, what);
    if (!rc) rc = heartbeat_check(o, what);
    if (rc) return rc;
    if (!isfinite(o->hb_timeout_factor) || (o->hb_timeout_factor != 0 && o->hb_timeout_factor < 1.0) ||
        o->hb_timeout_factor > 100.0)
        return bad(what, "hb_timeout_factor");
    if (!time_ok(o->sdo_timeout_us, 1)) return bad(what, "sdo_timeout_us");
    if (!time_ok(o->boot_timeout_us, 1)) return bad(what, "boot_timeout_us");
    if (!time_ok(o->reset_resend_us, 1)) return bad(what, "reset_resend_us");
    if (!time_ok(o->enable_timeout_us, 1)) return bad(what, "enable_timeout_us");
    if (o->enable_hold_syncs < 0 || o->enable_hold_syncs > 100000) return bad(what, "enable_hold_syncs");
    if (!time_ok(o->quick_stop_hold_us, 0)) return bad(what, "quick_stop_hold_us");
    if (o->stale_limit < 1 || o->stale_limit > 1000) return bad(what, "stale_limit");
    if (o->rpdo_repeat != 0 && o->rpdo_repeat != 1) return bad(what, "rpdo_repeat");
    if (o->rpdo_miss_limit < 0 || o->rpdo_miss_limit > 1000) return bad(what, "rpdo_miss_limit");
    if (!isfinite(o->max_speed_rps) || o->max_speed_rps < 0) return bad(what, "max_speed_rps");
    return 0;
}

//---------------------------------- init and start -----------------------------

static void node_reset(lindy_co_node_t *nd, const lindy_co_node_opts_t *no)
{
    memset(nd, 0, sizeof *nd);
    nd->id = no->id;
    nd->gear_ratio = no->gear_ratio;
    nd->counts_per_rev = no->counts_per_rev;
    nd->state = LINDY_CO_402_NOT_READY;
    nd->step_state = LINDY_CO_402_NOT_READY;
    nd->qs_since_us = -1;
}

int lindy_co_master_init(lindy_co_master_t *m, const lindy_co_master_opts_t *o)
{
    if (!m || !o) return LINDY_CO_MASTER_ERR_ARG;
    int rc = lindy_co_master_opts_check(o, NULL);
    if (rc) return rc;
    memset(m, 0, sizeof *m);
    m->opts = *o;
    m->n = o->n_nodes;
    for (int i = 0; i < m->n; i++) node_reset(&m->node[i], &o->node[i]);
    m->phase = LINDY_CO_PHASE_IDLE;
    m->now_us = INT64_MIN;
    return 0;
}

int lindy_co_master_start(lindy_co_master_t *m, int64_t now_us)
{
    if (!m) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    uint32_t overflow = m->stat.tx_overflow;
    for (int i = 0; i < m->n; i++) {
        lindy_co_node_t keep = m->node[i];
        node_reset(&m->node[i], &m->opts.node[i]);
        m->node[i].emcy = keep.emcy; /* history, not state: kept like the events */
        m->node[i].emcy_count = keep.emcy_count;
    }
    m->boot_failed = 0;
    m->cycle_open = 0;
    m->nmt_started = 0;
    m->rpdo_due = 0;
    m->shutdown_mode = LINDY_CO_SHUTDOWN_DISABLE;
    m->hb_producing = 0; /* from NMT start on, see co_master.h */
    m->tx_head = m->tx_n = 0; /* frames of an earlier run are moot */
    m->boot_start_us = now_us;
    m->phase = LINDY_CO_PHASE_RESET;
    lindy_co_master_seq_start(m);
    return m->stat.tx_overflow != overflow ? LINDY_CO_MASTER_ERR_FULL : 0;
}

//---------------------------------- transmit queue and events ------------------

int lindy_co_master_push(lindy_co_master_t *m, const lindy_co_frame_t *f)
{
    if (m->tx_n >= LINDY_CO_MASTER_TXQ) {
        m->stat.tx_overflow++;
        return LINDY_CO_MASTER_ERR_FULL;
    }
    m->txq[(m->tx_head + m->tx_n) % LINDY_CO_MASTER_TXQ] = *f;
    m->tx_n++;
    m->stat.tx_frames++;
    return 0;
}

int lindy_co_master_push_nmt(lindy_co_master_t *m, uint8_t cmd)
{
    lindy_co_frame_t f = { .cob_id = LINDY_CO_COB_NMT, .dlc = 2, .data = { cmd, 0 } };
    return lindy_co_master_push(m, &f);
}

/* The master's heartbeat: operational, since it runs only once the master has started its
 * network. One per call at most, the next a period later (or a period from now when late). */
static void heartbeat_send(lindy_co_master_t *m)
{
    lindy_co_frame_t f = { .cob_id = (uint16_t)(LINDY_CO_COB_HEARTBEAT + m->opts.master_id), .dlc = 1,
                           .data = { LINDY_CO_NMT_OPERATIONAL } };
    const int64_t period = (int64_t)m->opts.master_hb_ms * 1000;
    m->hb_next_us += period;
    if (m->hb_next_us <= m->now_us) m->hb_next_us = m->now_us + period;
    if (lindy_co_master_push(m, &f) == 0) m->stat.heartbeats_sent++;
}

void lindy_co_master_heartbeat_start(lindy_co_master_t *m)
{
    if (m->opts.master_hb_ms == 0) return;
    m->hb_producing = 1;
    m->hb_next_us = m->now_us;
    heartbeat_send(m);
}

void lindy_co_master_heartbeat_due(lindy_co_master_t *m)
{
    if (m->hb_producing && m->now_us >= m->hb_next_us) heartbeat_send(m);
}

int lindy_co_master_tx_pop(lindy_co_master_t *m, lindy_co_frame_t *f)
{
    if (!m || !f) return LINDY_CO_MASTER_ERR_ARG;
    if (m->tx_n == 0) return 0;
    *f = m->txq[m->tx_head];
    m->tx_head = (m->tx_head + 1) % LINDY_CO_MASTER_TXQ;
    m->tx_n--;
    return 1;
}

static int runtime_kind(lindy_co_fault_kind_t k)
{
    return k == LINDY_CO_FAULT_STALE_TPDO || k == LINDY_CO_FAULT_HEARTBEAT_LOST || k == LINDY_CO_FAULT_EMCY ||
           k == LINDY_CO_FAULT_DRIVE_FAULT || k == LINDY_CO_FAULT_SHUTDOWN_TIMEOUT ||
           k == LINDY_CO_FAULT_RPDO_LOST || k == LINDY_CO_FAULT_FOREIGN_FRAME || k == LINDY_CO_FAULT_NMT_LEFT;
}

void lindy_co_master_raise(lindy_co_master_t *m, int i, lindy_co_fault_kind_t kind, uint32_t code, uint16_t od_index,
                           uint8_t od_sub, lindy_co_step_t step)
{
    if (i < 0 || i >= m->n || (int)kind < 0 || (int)kind >= LINDY_CO_FAULT_KINDS) return;
    lindy_co_node_t *nd = &m->node[i];
    uint32_t bit = 1u << kind;
    if (runtime_kind(kind) && (nd->faults & bit)) return;
    nd->faults |= bit;
    lindy_co_event_t ev = { .kind = kind, .node = (uint8_t)i, .node_id = nd->id, .od_sub = od_sub,
                            .step = (uint8_t)step, .od_index = od_index, .code = code, .t_us = m->now_us };
    if (m->ev_n == LINDY_CO_MASTER_EVENTS) {
        m->ev_head = (m->ev_head + 1) % LINDY_CO_MASTER_EVENTS;
        m->ev_n--;
        m->stat.events_overwritten++;
    }
    m->ev[(m->ev_head + m->ev_n) % LINDY_CO_MASTER_EVENTS] = ev;
    m->ev_n++;
    m->last_event = ev;
    m->event_count[kind]++;
    m->stat.events++;
}

int lindy_co_master_event_pop(lindy_co_master_t *m, lindy_co_event_t *ev)
{
    if (!m || !ev || m->ev_n == 0) return 0;
    *ev = m->ev[m->ev_head];
    m->ev_head = (m->ev_head + 1) % LINDY_CO_MASTER_EVENTS;
    m->ev_n--;
    return 1;
}

void lindy_co_master_clear_faults(lindy_co_master_t *m)
{
    if (!m) return;
    for (int i = 0; i < m->n; i++) m->node[i].faults = 0;
}

//---------------------------------- cycle --------------------------------------

/* The drive's own word on the RPDO of the SYNC just answered (its
 * statusword's warning bit): see "Lost RPDOs". */
static void account_rpdo(lindy_co_master_t *m, int i)
{
    lindy_co_node_t *nd = &m->node[i];
    if (!(nd->statusword & LINDY_CO_SW_WARNING)) {
        nd->rpdo_missed = 0;
        return;
    }
    nd->rpdo_miss_count++;
    if (nd->rpdo_missed < AGE_MAX) nd->rpdo_missed++;
    if (m->opts.rpdo_miss_limit > 0 && nd->rpdo_missed >= m->opts.rpdo_miss_limit)
        lindy_co_master_raise(m, i, LINDY_CO_FAULT_RPDO_LOST, (uint32_t)nd->rpdo_missed, 0, 0, LINDY_CO_STEP_NONE);
}

static void account_tpdo1(lindy_co_master_t *m, int i)
{
    lindy_co_node_t *nd = &m->node[i];
    nd->tpdo1_fresh = nd->tpdo1_rx;
    nd->tpdo1_stale = !nd->tpdo1_rx;
    if (nd->tpdo1_rx) {
        nd->tpdo1_missed = 0;
        account_rpdo(m, i);
        return;
    }
    nd->tpdo1_stale_count++;
    if (nd->tpdo1_missed < AGE_MAX) nd->tpdo1_missed++;
    if (nd->tpdo1_missed >= m->opts.stale_limit)
        lindy_co_master_raise(m, i, LINDY_CO_FAULT_STALE_TPDO, 1, 0, 0, LINDY_CO_STEP_NONE);
}

static void account_tpdo2(lindy_co_master_t *m, int i)
{
    lindy_co_node_t *nd = &m->node[i];
    nd->tpdo2_fresh = nd->tpdo2_rx;
    if (nd->tpdo2_rx || nd->tpdo2_every == 0) {
        nd->tpdo2_stale = 0;
        if (nd->tpdo2_rx) nd->tpdo2_age = 0;
        return;
    }
    if (nd->tpdo2_age < AGE_MAX) nd->tpdo2_age++;
    int every = nd->tpdo2_every;
    nd->tpdo2_stale = nd->tpdo2_age >= every;
    if (nd->tpdo2_age % every == 0) nd->tpdo2_stale_count++; /* one more due frame missed */
    if (nd->tpdo2_age >= every * m->opts.stale_limit)
        lindy_co_master_raise(m, i, LINDY_CO_FAULT_STALE_TPDO, 2, 0, 0, LINDY_CO_STEP_NONE);
}

static void cycle_close(lindy_co_master_t *m)
{
    m->cycle_open = 0;
    for (int i = 0; i < m->n; i++) {
        account_tpdo1(m, i);
        account_tpdo2(m, i);
    }
    m->stat.cycles++;
    lindy_co_master_seq_cycle(m);
}

int lindy_co_master_process(lindy_co_master_t *m, int64_t now_us)
{
    if (!m) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    uint32_t overflow = m->stat.tx_overflow;
    lindy_co_master_seq_process(m);
    return m->stat.tx_overflow != overflow ? LINDY_CO_MASTER_ERR_FULL : 0;
}

int lindy_co_master_cycle_begin(lindy_co_master_t *m, int64_t now_us)
{
    if (!m) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    uint32_t overflow = m->stat.tx_overflow;
    if (m->cycle_open) cycle_close(m); /* the caller skipped cycle_end: close it now rather than merge two */
    lindy_co_master_seq_process(m);
    int synced = 0;
    if (cyclic(m)) {
        lindy_co_frame_t f = { .cob_id = LINDY_CO_COB_SYNC, .dlc = 0 };
        if (m->rpdo_due) m->stat.rpdo_unsent++; /* the drives keep the set-point of the SYNC before */
        if (lindy_co_master_push(m, &f) == 0) {
            for (int i = 0; i < m->n; i++) m->node[i].tpdo1_rx = m->node[i].tpdo2_rx = 0;
            m->cycle_open = 1;
            m->rpdo_due = 1;
            m->stat.syncs++;
            synced = 1;
        }
    }
    if (m->stat.tx_overflow != overflow) return LINDY_CO_MASTER_ERR_FULL;
    return synced;
}

int lindy_co_master_rx_complete(const lindy_co_master_t *m, unsigned what)
{
    if (!m || !m->cycle_open) return 0;
    for (int i = 0; i < m->n; i++) {
        const lindy_co_node_t *nd = &m->node[i];
        if ((what & LINDY_CO_RX_TPDO1) && !nd->tpdo1_rx) return 0;
        int due = nd->tpdo2_every > 0 && nd->tpdo2_seen && nd->tpdo2_age + 1 >= nd->tpdo2_every;
        if ((what & LINDY_CO_RX_TPDO2) && due && !nd->tpdo2_rx) return 0;
    }
    return 1;
}

int lindy_co_master_cycle_end(lindy_co_master_t *m, int64_t now_us)
{
    if (!m) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    uint32_t overflow = m->stat.tx_overflow;
    if (m->cycle_open) cycle_close(m);
    lindy_co_master_seq_process(m);
    return m->stat.tx_overflow != overflow ? LINDY_CO_MASTER_ERR_FULL : 0;
}

int lindy_co_master_set_torque(lindy_co_master_t *m, int i, double tau_joint_nm)
{
    if (!m || i < 0 || i >= m->n) return LINDY_CO_MASTER_ERR_ARG;
    lindy_co_node_t *nd = &m->node[i];
    if (!isfinite(tau_joint_nm)) {
        nd->target_pm = 0;
        return LINDY_CO_MASTER_ERR_ARG;
    }
    if (nd->rated_mnm == 0) return LINDY_CO_MASTER_ERR_STATE;
    double pm = round(1000.0 * tau_joint_nm / nd->gear_ratio / (1e-3 * (double)nd->rated_mnm));
    int clamped = pm > 32767.0 || pm < -32768.0;
    nd->target_pm = (int16_t)(pm > 32767.0 ? 32767.0 : (pm < -32768.0 ? -32768.0 : pm));
    if (clamped) nd->clamped++;
    return clamped ? LINDY_CO_MASTER_CLAMPED : LINDY_CO_MASTER_OK;
}

/* The set-point rides with enable operation only (see the header). */
static int16_t rpdo_torque(const lindy_co_master_t *m, const lindy_co_node_t *nd)
{
    int enabling = m->phase == LINDY_CO_PHASE_ENABLE || m->phase == LINDY_CO_PHASE_RUN;
    int enable_cmd = (nd->controlword & LINDY_CO_CW_CMD_ENABLE_OPERATION_MASK) == LINDY_CO_CW_CMD_ENABLE_OPERATION;
    return enabling && enable_cmd ? nd->target_pm : 0;
}

/* Whether the drive may not have the last set-point: its TPDO1 of this
 * cycle said so (warning bit) or did not come. Only once it has answered at
 * all, so that the first cycles after NMT start send no copies. */
static int rpdo_unconfirmed(const lindy_co_master_t *m, const lindy_co_node_t *nd)
{
    if (!m->opts.rpdo_repeat || !nd->tpdo1_seen) return 0;
    return nd->tpdo1_stale || (nd->statusword & LINDY_CO_SW_WARNING) != 0;
}

int lindy_co_master_cycle_send(lindy_co_master_t *m, int64_t now_us)
{
    if (!m) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    /* RPDOs answer a SYNC: one sent before the first SYNC after NMT start
     * would be latched by that SYNC and skip a step of the sequence */
    if (!cyclic(m) || !m->rpdo_due) return 0;
    m->rpdo_due = 0;
    int queued = 0;
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 0; i < m->n; i++) {
            lindy_co_node_t *nd = &m->node[i];
            if (pass == 1 && !rpdo_unconfirmed(m, nd)) continue;
            uint16_t cw = nd->controlword, t = (uint16_t)rpdo_torque(m, nd);
            lindy_co_frame_t f = { .cob_id = (uint16_t)(LINDY_CO_COB_RPDO1 + nd->id), .dlc = 4,
                                   .data = { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)t, (uint8_t)(t >> 8) } };
            if (lindy_co_master_push(m, &f)) return LINDY_CO_MASTER_ERR_FULL;
            if (pass == 1) {
                nd->rpdo_repeats++;
                m->stat.rpdo_repeats++;
            }
            queued++;
        }
    }
    lindy_co_master_heartbeat_due(m); /* last in the cycle: it moves no SYNC and no RPDO */
    return queued;
}

//---------------------------------- shutdown -----------------------------------

int lindy_co_master_shutdown(lindy_co_master_t *m, int64_t now_us, lindy_co_shutdown_t mode)
{
    if (!m || (int)mode < (int)LINDY_CO_SHUTDOWN_DISABLE || (int)mode > (int)LINDY_CO_SHUTDOWN_NMT_STOP) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    uint32_t overflow = m->stat.tx_overflow;
    lindy_co_master_seq_shutdown(m, mode);
    return m->stat.tx_overflow != overflow ? LINDY_CO_MASTER_ERR_FULL : 0;
}

int lindy_co_master_shutdown_done(const lindy_co_master_t *m)
{
    return m && (m->phase == LINDY_CO_PHASE_STOPPED || m->phase == LINDY_CO_PHASE_FAILED);
}

//---------------------------------- queries ------------------------------------

const lindy_co_node_t *lindy_co_master_node(const lindy_co_master_t *m, int i)
{
    return m && i >= 0 && i < m->n ? &m->node[i] : NULL;
}

int lindy_co_master_all_enabled(const lindy_co_master_t *m)
{
    if (!m) return 0;
    for (int i = 0; i < m->n; i++)
        if (!m->node[i].tpdo1_seen || m->node[i].state != LINDY_CO_402_OPERATION_ENABLED) return 0;
    return 1;
}

const char *lindy_co_fault_name(lindy_co_fault_kind_t kind)
{
    switch (kind) {
    case LINDY_CO_FAULT_STALE_TPDO: return "stale_tpdo";
    case LINDY_CO_FAULT_HEARTBEAT_LOST: return "heartbeat_lost";
    case LINDY_CO_FAULT_EMCY: return "emcy";
    case LINDY_CO_FAULT_DRIVE_FAULT: return "drive_fault";
    case LINDY_CO_FAULT_BOOT_TIMEOUT: return "boot_timeout";
    case LINDY_CO_FAULT_SDO_ABORT: return "sdo_abort";
    case LINDY_CO_FAULT_SDO_TIMEOUT: return "sdo_timeout";
    case LINDY_CO_FAULT_ENABLE_TIMEOUT: return "enable_timeout";
    case LINDY_CO_FAULT_SHUTDOWN_TIMEOUT: return "shutdown_timeout";
    case LINDY_CO_FAULT_RPDO_LOST: return "rpdo_lost";
    case LINDY_CO_FAULT_FOREIGN_FRAME: return "foreign_frame";
    case LINDY_CO_FAULT_NMT_LEFT: return "nmt_left";
    default: return "?";
    }
}

const char *lindy_co_phase_name(lindy_co_phase_t phase)
{
    switch (phase) {
    case LINDY_CO_PHASE_IDLE: return "idle";
    case LINDY_CO_PHASE_RESET: return "reset";
    case LINDY_CO_PHASE_CONFIG: return "config";
    case LINDY_CO_PHASE_ENABLE: return "enable";
    case LINDY_CO_PHASE_RUN: return "run";
    case LINDY_CO_PHASE_SHUTDOWN: return "shutdown";
    case LINDY_CO_PHASE_STOPPED: return "stopped";
    case LINDY_CO_PHASE_FAILED: return "failed";
    default: return "?";
    }
}
