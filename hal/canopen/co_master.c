/* CiA 402 master: options, frames in and out, cycle data, set-points and
 * events (co_master.h). The sequencing lives in co_master_seq.c. */
#include "canopen/co_master.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "canopen/co_master_seq.h"

#define TWO_PI 6.283185307179586
#define AGE_MAX 1000000 /* cycles; keeps the TPDO2 age counter far from overflow */

//---------------------------------- small helpers ------------------------------

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static int16_t u16_to_i16(uint16_t u) { return u <= 0x7FFF ? (int16_t)u : (int16_t)(-(int32_t)(0xFFFFu - u) - 1); }

static int32_t u32_to_i32(uint32_t u)
{
    return u <= 0x7FFFFFFFu ? (int32_t)u : (int32_t)(-(int64_t)(0xFFFFFFFFu - u) - 1);
}

static int cyclic(const lindy_co_master_t *m)
{
    return m->phase == LINDY_CO_PHASE_ENABLE || m->phase == LINDY_CO_PHASE_RUN || m->phase == LINDY_CO_PHASE_SHUTDOWN;
}

/* Every call that takes a time refuses one earlier than the last: the
 * timeouts are differences, and a clock going back would stretch them. */
static int take_time(lindy_co_master_t *m, int64_t now_us)
{
    if (now_us < m->now_us) {
        m->stat.time_errors++;
        return LINDY_CO_MASTER_ERR_TIME;
    }
    m->now_us = now_us;
    return 0;
}

static int node_index(const lindy_co_master_t *m, uint8_t id)
{
    for (int i = 0; i < m->n; i++)
        if (m->node[i].id == id) return i;
    return -1;
}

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
    o->rpdo_timeout_ms = 20;
    o->sdo_timeout_us = 200000;
    o->boot_timeout_us = 5000000;
    o->reset_resend_us = 500000;
    o->enable_timeout_us = 500000;
    o->quick_stop_hold_us = 50000;
    o->stale_limit = 3;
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
    }
    return 0;
}

int lindy_co_master_opts_check(const lindy_co_master_opts_t *o, const char **what)
{
    if (what) *what = NULL;
    if (!o) return bad(what, "opts");
    int rc = nodes_check(o, what);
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
           k == LINDY_CO_FAULT_DRIVE_FAULT || k == LINDY_CO_FAULT_SHUTDOWN_TIMEOUT;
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

//---------------------------------- receive ------------------------------------

static int malformed(lindy_co_master_t *m)
{
    m->stat.rx_malformed++;
    return LINDY_CO_MASTER_ERR_FRAME;
}

static int rejected(lindy_co_master_t *m)
{
    m->stat.rx_rejected++;
    return 0;
}

/* A TPDO inside the window belongs to this cycle; one after cycle_end to
 * the SYNC just closed: kept, counted late. Returns 1 when in the window. */
static int in_window(lindy_co_master_t *m, lindy_co_node_t *nd, uint8_t *rx_flag)
{
    if (!m->cycle_open) {
        nd->rx_late++;
        m->stat.rx_late++;
        return 0;
    }
    if (*rx_flag) nd->rx_duplicate++;
    *rx_flag = 1;
    return 1;
}

static double inc_to_rad(const lindy_co_node_t *nd, double inc)
{
    return nd->counts_per_rev > 0 ? inc * TWO_PI / (nd->counts_per_rev * nd->gear_ratio) : 0.0;
}

static int rx_tpdo1(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    if (f->dlc != 6) return malformed(m);
    if (!cyclic(m)) return rejected(m);
    int32_t pos = u32_to_i32(get_u32(&f->data[2]));
    /* unwrap: the int32 counter wraps, the difference of two samples does not */
    nd->pos_inc = nd->tpdo1_seen ? nd->pos_inc + u32_to_i32((uint32_t)pos - (uint32_t)nd->pos_raw) : (int64_t)pos;
    nd->pos_raw = pos;
    nd->q_rad = inc_to_rad(nd, (double)nd->pos_inc);
    nd->statusword = get_u16(&f->data[0]);
    nd->state = lindy_co_402_state(nd->statusword);
    nd->tpdo1_seen = 1;
    in_window(m, nd, &nd->tpdo1_rx);
    return 1;
}

static int rx_tpdo2(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    if (f->dlc != 6) return malformed(m);
    if (!cyclic(m)) return rejected(m);
    nd->vel_inc_s = u32_to_i32(get_u32(&f->data[0]));
    nd->torque_pm = u16_to_i16(get_u16(&f->data[4]));
    nd->qd_radps = inc_to_rad(nd, (double)nd->vel_inc_s);
    nd->tau_nm = (double)nd->torque_pm * 1e-3 * (1e-3 * (double)nd->rated_mnm) * nd->gear_ratio;
    nd->tpdo2_seen = 1;
    if (!in_window(m, nd, &nd->tpdo2_rx)) nd->tpdo2_age = 0; /* it answered the SYNC just closed */
    return 1;
}

static int rx_heartbeat(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    uint8_t s = f->data[0];
    if (f->dlc != 1 || (s != LINDY_CO_NMT_INITIALISING && s != LINDY_CO_NMT_STOPPED && s != LINDY_CO_NMT_OPERATIONAL &&
                        s != LINDY_CO_NMT_PRE_OPERATIONAL))
        return malformed(m);
    nd->nmt_state = s;
    nd->hb_last_us = m->now_us;
    if (s == LINDY_CO_NMT_INITIALISING) {
        nd->bootups++;
        nd->booted = 1;
    } else {
        nd->heartbeats++;
    }
    return 1;
}

static int rx_emcy(lindy_co_master_t *m, int i, const lindy_co_frame_t *f)
{
    lindy_co_node_t *nd = &m->node[i];
    uint8_t id = 0;
    lindy_co_emcy_t e;
    if (lindy_co_emcy_decode(f, m->now_us, &id, &e)) return malformed(m);
    nd->emcy = e;
    nd->emcy_count++;
    if (e.code != LINDY_CO_EMCY_NO_ERROR)
        lindy_co_master_raise(m, i, LINDY_CO_FAULT_EMCY, e.code, 0, 0, LINDY_CO_STEP_NONE);
    return 1;
}

static int rx_sdo(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    if (f->dlc != 8) return malformed(m);
    if (!nd->sdo_busy || nd->sdo_answered) return rejected(m);
    lindy_co_sdo_msg_t r;
    lindy_co_sdo_kind_t k = lindy_co_sdo_parse_response(f, nd->id, &r);
    if (k == LINDY_CO_SDO_INVALID || k == LINDY_CO_SDO_UNSUPPORTED) return malformed(m);
    if (r.index != nd->sdo_index || r.sub != nd->sdo_sub) return rejected(m);
    nd->sdo_resp = r;
    nd->sdo_answered = 1;
    return 1;
}

int lindy_co_master_rx(lindy_co_master_t *m, const lindy_co_frame_t *f, int64_t now_us)
{
    if (!m || !f) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    m->stat.rx_frames++;
    if (f->cob_id > LINDY_CO_COB_ID_MAX || f->dlc > 8) return malformed(m);
    uint16_t fn = f->cob_id & 0x780u; /* function code, CiA 301 pre-defined connection set */
    uint8_t id = (uint8_t)(f->cob_id & 0x7Fu);
    int i = id ? node_index(m, id) : -1;
    if (i < 0) return rejected(m); /* NMT, SYNC, another node, or any id-less COB-ID */
    lindy_co_node_t *nd = &m->node[i];
    switch (fn) {
    case LINDY_CO_COB_EMCY: return rx_emcy(m, i, f);
    case LINDY_CO_COB_TPDO1: return rx_tpdo1(m, nd, f);
    case LINDY_CO_COB_TPDO2: return rx_tpdo2(m, nd, f);
    case LINDY_CO_COB_SDO_TX: return rx_sdo(m, nd, f);
    case LINDY_CO_COB_HEARTBEAT: return rx_heartbeat(m, nd, f);
    default: return rejected(m); /* RPDOs, SDO requests (another master), unused PDOs */
    }
}

//---------------------------------- cycle --------------------------------------

static void account_tpdo1(lindy_co_master_t *m, int i)
{
    lindy_co_node_t *nd = &m->node[i];
    nd->tpdo1_fresh = nd->tpdo1_rx;
    nd->tpdo1_stale = !nd->tpdo1_rx;
    if (nd->tpdo1_rx) {
        nd->tpdo1_missed = 0;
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

int lindy_co_master_cycle_send(lindy_co_master_t *m, int64_t now_us)
{
    if (!m) return LINDY_CO_MASTER_ERR_ARG;
    if (take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    /* RPDOs answer a SYNC: one sent before the first SYNC after NMT start
     * would be latched by that SYNC and skip a step of the sequence */
    if (!cyclic(m) || !m->rpdo_due) return 0;
    m->rpdo_due = 0;
    int queued = 0;
    for (int i = 0; i < m->n; i++) {
        const lindy_co_node_t *nd = &m->node[i];
        uint16_t cw = nd->controlword, t = (uint16_t)rpdo_torque(m, nd);
        lindy_co_frame_t f = { .cob_id = (uint16_t)(LINDY_CO_COB_RPDO1 + nd->id), .dlc = 4,
                               .data = { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)t, (uint8_t)(t >> 8) } };
        if (lindy_co_master_push(m, &f)) return LINDY_CO_MASTER_ERR_FULL;
        queued++;
    }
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
