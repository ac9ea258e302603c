/* Sequencing of the CiA 402 master: boot (NMT reset, SDO set-up, NMT
 * start), the DS402 enable and shutdown sequences, and the heartbeat
 * consumer. co_master.h documents the behaviour; this file only decides,
 * from the data co_master.c has received, what to send next. */
#include "canopen/co_master_seq.h"

#include <stddef.h>

//---------------------------------- SDO set-up list ----------------------------

typedef enum {
    CFG_MODE = 0,
    CFG_RATED,
    CFG_TPDO2,
    CFG_HEARTBEAT,
    CFG_RPDO_TIMER,
    CFG_ABORT,
    CFG_HB_CONSUMER,
    CFG_N
} cfg_step_t;

typedef struct {
    uint16_t index;
    uint8_t sub;
    uint8_t size;     /* bytes */
    uint8_t write;    /* 1 download, 0 upload */
    uint8_t optional; /* absent object: skipped, not a failure */
} cfg_entry_t;

static const cfg_entry_t g_cfg[CFG_N] = {
    [CFG_MODE] = { LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, 1, 1, 0 },
    [CFG_RATED] = { LINDY_CO_OD_6076_RATED_TORQUE, 0, 4, 0, 0 },
    [CFG_TPDO2] = { LINDY_CO_OD_1801_TPDO2_COMM, LINDY_CO_PDO_COMM_SUB_TRANS_TYPE, 1, 0, 1 },
    [CFG_HEARTBEAT] = { LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 2, 1, 0 },
    [CFG_RPDO_TIMER] = { LINDY_CO_OD_1400_RPDO1_COMM, LINDY_CO_PDO_COMM_SUB_EVENT_TIMER, 2, 1, 1 },
    [CFG_ABORT] = { LINDY_CO_OD_6007_ABORT_CONNECTION, 0, 2, 1, 1 },
    [CFG_HB_CONSUMER] = { LINDY_CO_OD_1016_CONSUMER_HB, 1, 4, 1, 1 },
};

static uint32_t cfg_value(const lindy_co_master_t *m, int step)
{
    switch (step) {
    case CFG_MODE: return LINDY_CO_MODE_CST;
    case CFG_HEARTBEAT: return m->opts.heartbeat_ms;
    case CFG_RPDO_TIMER: return m->opts.rpdo_timeout_ms;
    case CFG_ABORT: return (uint16_t)m->opts.abort_option;
    case CFG_HB_CONSUMER: return LINDY_CO_HB_CONSUMER_ENTRY(m->opts.master_id, m->opts.hb_consumer_ms);
    default: return 0;
    }
}

static int cfg_skipped(const lindy_co_master_t *m, int step)
{
    if (step == CFG_HB_CONSUMER) return m->opts.hb_consumer_ms == 0 || m->opts.master_hb_ms == 0;
    return step == CFG_RPDO_TIMER && m->opts.rpdo_timeout_ms == 0;
}

static int hb_consumer_on(const lindy_co_master_t *m)
{
    return m->opts.heartbeat_ms > 0 && m->opts.hb_timeout_factor > 0;
}

//---------------------------------- shared steps -------------------------------

static void stop_now(lindy_co_master_t *m)
{
    (void)lindy_co_master_push_nmt(m, LINDY_CO_NMT_CMD_STOP);
    m->nmt_started = 0;
    m->cycle_open = 0;
    m->rpdo_due = 0;
    m->phase = m->boot_failed ? LINDY_CO_PHASE_FAILED : LINDY_CO_PHASE_STOPPED;
}

/* A failed boot stops what it started: after NMT start the drives are
 * disabled first, so none is left enabled without SYNCs. */
static void boot_fail(lindy_co_master_t *m)
{
    m->boot_failed = 1;
    if (m->nmt_started) lindy_co_master_seq_shutdown(m, LINDY_CO_SHUTDOWN_DISABLE);
    else m->phase = LINDY_CO_PHASE_FAILED;
}

static void step_set(lindy_co_master_t *m, lindy_co_node_t *nd, lindy_co_step_t st)
{
    if (st == nd->step && nd->state == nd->step_state) return;
    nd->step = st;
    nd->step_state = nd->state;
    nd->step_since_us = m->now_us;
}

//---------------------------------- boot: reset --------------------------------

static void send_reset(lindy_co_master_t *m)
{
    /* every node boots again on each reset: only boot-ups after the last one count */
    for (int i = 0; i < m->n; i++) m->node[i].booted = 0;
    (void)lindy_co_master_push_nmt(m, LINDY_CO_NMT_CMD_RESET_COMM);
    m->reset_sent_us = m->now_us;
    m->stat.resets_sent++;
}

void lindy_co_master_seq_start(lindy_co_master_t *m) { send_reset(m); }

static void config_step(lindy_co_master_t *m);

static void reset_step(lindy_co_master_t *m)
{
    int missing = 0;
    for (int i = 0; i < m->n; i++) missing += !m->node[i].booted;
    if (!missing) {
        m->phase = LINDY_CO_PHASE_CONFIG;
        config_step(m);
        return;
    }
    int64_t deadline = m->boot_start_us + m->opts.boot_timeout_us;
    if (m->now_us >= deadline) {
        for (int i = 0; i < m->n; i++)
            if (!m->node[i].booted) lindy_co_master_raise(m, i, LINDY_CO_FAULT_BOOT_TIMEOUT, 0, 0, 0, LINDY_CO_STEP_NONE);
        boot_fail(m);
        return;
    }
    /* the last reset leaves a whole resend period for its boot-ups */
    int64_t resend = m->opts.reset_resend_us;
    if (m->now_us - m->reset_sent_us >= resend && m->now_us + resend <= deadline) send_reset(m);
}

//---------------------------------- boot: SDO set-up ---------------------------

static void sdo_request(lindy_co_master_t *m, lindy_co_node_t *nd)
{
    const cfg_entry_t *e = &g_cfg[nd->sdo_step];
    lindy_co_frame_t f;
    int rc = e->write ? lindy_co_sdo_download_req(&f, nd->id, e->index, e->sub, cfg_value(m, nd->sdo_step), e->size)
                      : lindy_co_sdo_upload_req(&f, nd->id, e->index, e->sub);
    nd->sdo_busy = 1;
    nd->sdo_answered = 0;
    nd->sdo_index = e->index;
    nd->sdo_sub = e->sub;
    nd->sdo_deadline_us = m->now_us + m->opts.sdo_timeout_us;
    if (rc == 0) (void)lindy_co_master_push(m, &f); /* a lost request ends as a timeout */
}

/* CiA 301: the client aborts a transfer it gives up, so that the server
 * does not hold it open. */
static void sdo_abort_send(lindy_co_master_t *m, const lindy_co_node_t *nd, uint32_t code)
{
    lindy_co_frame_t f;
    if (lindy_co_sdo_abort(&f, LINDY_CO_COB_SDO_RX, nd->id, nd->sdo_index, nd->sdo_sub, code) == 0)
        (void)lindy_co_master_push(m, &f);
}

static int sdo_fail(lindy_co_master_t *m, int i, lindy_co_fault_kind_t kind, uint32_t code)
{
    lindy_co_node_t *nd = &m->node[i];
    lindy_co_master_raise(m, i, kind, code, nd->sdo_index, nd->sdo_sub, LINDY_CO_STEP_NONE);
    return -1;
}

/* Takes the answer of the transfer in flight. Returns 0, or -1 when the boot fails. */
static int sdo_answer(lindy_co_master_t *m, int i)
{
    lindy_co_node_t *nd = &m->node[i];
    const cfg_entry_t *e = &g_cfg[nd->sdo_step];
    const lindy_co_sdo_msg_t *r = &nd->sdo_resp;
    nd->sdo_busy = 0;
    nd->sdo_answered = 0;
    if (r->kind == LINDY_CO_SDO_ABORT) {
        int absent = r->abort_code == LINDY_CO_SDO_ABORT_NO_OBJECT || r->abort_code == LINDY_CO_SDO_ABORT_NO_SUB;
        if (e->optional && absent) {
            nd->sdo_step++;
            return 0;
        }
        return sdo_fail(m, i, LINDY_CO_FAULT_SDO_ABORT, r->abort_code);
    }
    if (r->kind != (e->write ? LINDY_CO_SDO_DOWNLOAD : LINDY_CO_SDO_UPLOAD)) {
        sdo_abort_send(m, nd, LINDY_CO_SDO_ABORT_CMD);
        return sdo_fail(m, i, LINDY_CO_FAULT_SDO_ABORT, LINDY_CO_SDO_ABORT_CMD);
    }
    switch (nd->sdo_step) {
    case CFG_RATED:
        if (r->value == 0) return sdo_fail(m, i, LINDY_CO_FAULT_SDO_ABORT, LINDY_CO_SDO_ABORT_VALUE_LOW);
        nd->rated_mnm = r->value;
        break;
    case CFG_TPDO2: nd->tpdo2_every = (uint8_t)(r->value >= 1 && r->value <= 240 ? r->value : 0); break;
    case CFG_HEARTBEAT:
        nd->hb_monitored = (uint8_t)hb_consumer_on(m);
        nd->hb_last_us = m->now_us; /* the drive restarts its period on this write */
        break;
    case CFG_RPDO_TIMER: nd->rpdo_timer_set = 1; break;
    case CFG_ABORT: nd->abort_set = 1; break;
    case CFG_HB_CONSUMER: nd->hb_consumer_set = 1; break;
    default: break;
    }
    nd->sdo_step++;
    return 0;
}

/* One node's set-up: the answer in, the next request out. Returns -1 when the boot fails. */
static int config_node(lindy_co_master_t *m, int i)
{
    lindy_co_node_t *nd = &m->node[i];
    if (nd->configured) return 0;
    if (nd->sdo_busy) {
        if (nd->sdo_answered) {
            if (sdo_answer(m, i)) return -1;
        } else if (m->now_us >= nd->sdo_deadline_us) {
            sdo_abort_send(m, nd, LINDY_CO_SDO_ABORT_TIMEOUT);
            nd->sdo_busy = 0;
            return sdo_fail(m, i, LINDY_CO_FAULT_SDO_TIMEOUT, LINDY_CO_SDO_ABORT_TIMEOUT);
        } else {
            return 0;
        }
    }
    while (nd->sdo_step < CFG_N && cfg_skipped(m, nd->sdo_step)) nd->sdo_step++;
    if (nd->sdo_step >= CFG_N) nd->configured = 1;
    else sdo_request(m, nd);
    return 0;
}

static void enter_cyclic(lindy_co_master_t *m)
{
    m->nmt_started = 1;
    m->phase = LINDY_CO_PHASE_ENABLE;
    m->enable_held = 0;
    m->cycle_open = 0;
    m->rpdo_due = 0;
    for (int i = 0; i < m->n; i++) {
        lindy_co_node_t *nd = &m->node[i];
        nd->step = LINDY_CO_STEP_NONE;
        nd->step_state = LINDY_CO_402_NOT_READY;
        nd->step_since_us = m->now_us;
        nd->controlword = LINDY_CO_CW_CMD_SHUTDOWN;
        nd->enable_resets = 0;
        nd->tpdo1_seen = nd->tpdo2_seen = 0;
        nd->tpdo1_missed = 0;
        nd->tpdo2_age = 0;
        nd->state = LINDY_CO_402_NOT_READY;
        nd->op_seen = 0;
        nd->state_by_abort = 0;
    }
}

/* One transfer at a time on the whole bus, node after node: the order of
 * the frames then never depends on when the answers come (a lockstep
 * plant's bus timing, and so its log, stays bit-identical from run to run),
 * and the set-up of one node does not crowd another's. */
static void config_step(lindy_co_master_t *m)
{
    for (int i = 0; i < m->n; i++) {
        if (config_node(m, i)) {
            boot_fail(m);
            return;
        }
        if (!m->node[i].configured) return;
    }
    (void)lindy_co_master_push_nmt(m, LINDY_CO_NMT_CMD_START);
    enter_cyclic(m);
    lindy_co_master_heartbeat_start(m);
}

//---------------------------------- heartbeat consumer -------------------------

static void heartbeat_check(lindy_co_master_t *m)
{
    if (m->phase == LINDY_CO_PHASE_IDLE || m->phase == LINDY_CO_PHASE_STOPPED || m->phase == LINDY_CO_PHASE_FAILED ||
        !hb_consumer_on(m))
        return;
    int64_t timeout_us = (int64_t)(m->opts.hb_timeout_factor * (double)m->opts.heartbeat_ms * 1000.0);
    for (int i = 0; i < m->n; i++) {
        const lindy_co_node_t *nd = &m->node[i];
        if (!nd->hb_monitored) continue;
        int64_t age = m->now_us - nd->hb_last_us;
        if (age > timeout_us)
            lindy_co_master_raise(m, i, LINDY_CO_FAULT_HEARTBEAT_LOST, (uint32_t)(age / 1000), 0, 0,
                                  LINDY_CO_STEP_NONE);
    }
}

void lindy_co_master_seq_process(lindy_co_master_t *m)
{
    if (m->phase == LINDY_CO_PHASE_RESET) reset_step(m);
    else if (m->phase == LINDY_CO_PHASE_CONFIG) config_step(m);
    heartbeat_check(m);
    /* in the cyclic phases cycle_send sends it, after the RPDOs */
    if (!lindy_co_master_cyclic(m)) lindy_co_master_heartbeat_due(m);
}

//---------------------------------- DS402 per cycle ----------------------------

/* The warm-up: shutdown commands only (ready to switch on, power stage off), with the step
 * timer held, until enable_hold_syncs cycles have run. */
static int enable_hold(lindy_co_master_t *m)
{
    if (m->enable_held >= m->opts.enable_hold_syncs) return 0;
    m->enable_held++;
    for (int i = 0; i < m->n; i++) {
        lindy_co_node_t *nd = &m->node[i];
        uint16_t cw = 0;
        lindy_co_402_enable_cw(nd->state, nd->controlword, &cw);
        /* a fault reset or disable voltage is part of reaching ready to switch on; switch on is not */
        nd->controlword = cw == LINDY_CO_CW_CMD_FAULT_RESET || cw == LINDY_CO_CW_CMD_DISABLE_VOLTAGE ? cw : LINDY_CO_CW_CMD_SHUTDOWN;
        nd->step_since_us = m->now_us;
    }
    return 1;
}

static void enable_cycle(lindy_co_master_t *m)
{
    if (enable_hold(m)) return;
    int all = 1, failed = 0;
    for (int i = 0; i < m->n; i++) {
        lindy_co_node_t *nd = &m->node[i];
        if (nd->tpdo1_fresh) { /* a stale statusword repeats the last command */
            uint16_t cw = 0;
            step_set(m, nd, lindy_co_402_enable_cw(nd->state, nd->controlword, &cw));
            if (cw == LINDY_CO_CW_CMD_FAULT_RESET) {
                nd->fault_resets++;
                if (++nd->enable_resets > LINDY_CO_MASTER_MAX_FAULT_RESETS) {
                    lindy_co_master_raise(m, i, LINDY_CO_FAULT_DRIVE_FAULT, nd->statusword, 0, 0, nd->step);
                    failed = 1;
                }
            }
            nd->controlword = cw;
        }
        if (nd->step == LINDY_CO_STEP_ENABLED) continue;
        all = 0;
        if (m->now_us - nd->step_since_us > m->opts.enable_timeout_us) {
            lindy_co_master_raise(m, i, LINDY_CO_FAULT_ENABLE_TIMEOUT, nd->statusword, 0, 0, nd->step);
            failed = 1;
        }
    }
    if (failed) boot_fail(m);
    else if (all) m->phase = LINDY_CO_PHASE_RUN;
}

static int faulted(const lindy_co_node_t *nd)
{
    return nd->state == LINDY_CO_402_FAULT || nd->state == LINDY_CO_402_FAULT_REACTION_ACTIVE;
}

static void run_cycle(lindy_co_master_t *m)
{
    for (int i = 0; i < m->n; i++) {
        const lindy_co_node_t *nd = &m->node[i];
        if (nd->tpdo1_fresh && nd->state != LINDY_CO_402_OPERATION_ENABLED)
            lindy_co_master_raise(m, i, LINDY_CO_FAULT_DRIVE_FAULT, nd->statusword, 0, 0, LINDY_CO_STEP_ENABLED);
    }
}

/* The controlword toward power off for one node; quick stop active is held
 * for quick_stop_hold_us (the drive's own stop), then ended. */
static lindy_co_step_t disable_step(lindy_co_master_t *m, lindy_co_node_t *nd, uint16_t *cw)
{
    int hold = 1;
    if (nd->state == LINDY_CO_402_QUICK_STOP_ACTIVE) {
        if (nd->qs_since_us < 0) nd->qs_since_us = m->now_us;
        hold = m->now_us - nd->qs_since_us < m->opts.quick_stop_hold_us;
    }
    return lindy_co_402_disable_cw(nd->state, m->shutdown_mode == LINDY_CO_SHUTDOWN_QUICK_STOP, hold, cw);
}

static void shutdown_cycle(lindy_co_master_t *m)
{
    int all = 1;
    for (int i = 0; i < m->n; i++) {
        lindy_co_node_t *nd = &m->node[i];
        if (nd->tpdo1_fresh && faulted(nd))
            lindy_co_master_raise(m, i, LINDY_CO_FAULT_DRIVE_FAULT, nd->statusword, 0, 0, nd->step);
        uint16_t cw = 0;
        step_set(m, nd, disable_step(m, nd, &cw));
        nd->controlword = cw;
        if (nd->step == LINDY_CO_STEP_STOPPED || (nd->faults & (1u << LINDY_CO_FAULT_SHUTDOWN_TIMEOUT))) continue;
        if (m->now_us - nd->step_since_us > m->opts.enable_timeout_us) {
            /* given up: the NMT stop below makes the drive remove its torque itself */
            lindy_co_master_raise(m, i, LINDY_CO_FAULT_SHUTDOWN_TIMEOUT, nd->statusword, 0, 0, nd->step);
            continue;
        }
        all = 0;
    }
    if (all) stop_now(m);
}

void lindy_co_master_seq_cycle(lindy_co_master_t *m)
{
    switch (m->phase) {
    case LINDY_CO_PHASE_ENABLE: enable_cycle(m); break;
    case LINDY_CO_PHASE_RUN: run_cycle(m); break;
    case LINDY_CO_PHASE_SHUTDOWN: shutdown_cycle(m); break;
    default: break;
    }
}

//---------------------------------- shutdown entry -----------------------------

void lindy_co_master_seq_shutdown(lindy_co_master_t *m, lindy_co_shutdown_t mode)
{
    switch (m->phase) {
    case LINDY_CO_PHASE_STOPPED: return;
    case LINDY_CO_PHASE_ENABLE:
    case LINDY_CO_PHASE_RUN: break;
    case LINDY_CO_PHASE_SHUTDOWN:
        if (mode <= m->shutdown_mode) return; /* only ever more abrupt */
        break;
    default: /* idle, reset, config, failed: nothing enabled, stop at once */
        stop_now(m);
        return;
    }
    if (mode == LINDY_CO_SHUTDOWN_NMT_STOP) {
        stop_now(m);
        return;
    }
    m->shutdown_mode = mode;
    m->phase = LINDY_CO_PHASE_SHUTDOWN;
    for (int i = 0; i < m->n; i++) {
        lindy_co_node_t *nd = &m->node[i];
        nd->target_pm = 0;
        nd->qs_since_us = -1;
        uint16_t cw = 0;
        lindy_co_step_t st = disable_step(m, nd, &cw);
        nd->step = st;
        nd->step_state = nd->state;
        nd->step_since_us = m->now_us;
        nd->controlword = cw;
    }
}
