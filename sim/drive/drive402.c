/* The emulated CiA 402 drive as a CANopen node: set-up and the two resets,
 * the receive entry that sorts frames into their mailboxes, the NMT slave with
 * its boot-up message and heartbeat, and the process() cycle. The cycle runs
 * the stages of every concern in one fixed order (NMT, boot-up, SDO, SYNC,
 * timers, EMCY), and that order is itself behaviour (an SDO write acts before
 * the SYNC of the same call, EMCYs raised anywhere in the call go out last),
 * so it stays here in one place while the stages live with their concerns:
 * drive402_state.c, drive402_pdo.c, drive402_sdo.c. The behaviour choices are
 * documented in drive402.h. */
#include "drive/drive402.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "drive/drive402_internal.h"

//---------------------------------- init and reset -----------------------------

void lindy_drive402_cfg_default(lindy_drive402_cfg_t *cfg)
{
    if (!cfg) return;
    memset(cfg, 0, sizeof *cfg);
    cfg->heartbeat_ms = 100;
    cfg->rpdo_event_timer_ms = 0;
    cfg->rpdo_timeout_syncs = 3;
    cfg->tpdo2_every = 4;
    cfg->tpdo2_stagger = 1;
    cfg->mode_default = LINDY_CO_MODE_CST;
    cfg->quick_stop_option = LINDY_CO_QS_OPT_RAMP;
    cfg->abort_option = LINDY_CO_ABORT_OPT_FAULT;
    cfg->hb_consumer = 0;
    cfg->torque_slope_pm_s = 2000000;
    cfg->torque_tau_s = 0.2e-3;
}

/* CiA 301 "reset communication": the 0x1000..0x1FFF area back to defaults. */
static void reset_comm(lindy_drive402_t *d)
{
    d->od_1017_heartbeat_ms = d->cfg.heartbeat_ms;
    d->od_1400_event_timer_ms = d->cfg.rpdo_event_timer_ms;
    d->nmt = LINDY_CO_NMT_INITIALISING;
    d->boot_pending = 1;
    d->sync_count = 0;
    d->rpdo_monitoring = 0;
    d->rpdo_missed = 0;
    d->rpdo_timeout_latched = 0;
    d->rpdo_seen_count = d->rx.rpdo_count;
    d->sync_prev_us = -1;
    d->sync_gap_us = 0;
    d->sdo_seg.active = 0;
    lindy_d402_conn_comm_ok(d, LINDY_CO_EMCY_RPDO_TIMEOUT); /* the RPDO watch starts again */
    lindy_d402_hbc_reset(d);
}

/* CiA 301 "reset application": the device profile area back to defaults. */
static void reset_app(lindy_drive402_t *d)
{
    d->state = LINDY_CO_402_SWITCH_ON_DISABLED; /* through not ready to switch on (0, 1) at once */
    d->od_1001_error_register = 0;
    d->od_603F_error_code = 0;
    d->od_6040_controlword = 0;
    d->od_6007_abort_option = d->cfg.abort_option;
    d->od_605A_quick_stop_option = d->cfg.quick_stop_option;
    d->od_6087_torque_slope = d->cfg.torque_slope_pm_s;
    d->od_6060_mode = d->cfg.mode_default;
    d->od_6061_mode_display = d->cfg.mode_default;
    d->od_6064_position = 0;
    d->od_606C_velocity = 0;
    d->od_6071_target_torque = 0;
    d->od_6076_rated_torque_mnm = (uint32_t)nearbyint(d->rated_default_mnm);
    d->od_6072_max_torque = (uint16_t)clampd(floor(d->peak_nm / rated_nm(d) * 1e3), 0, 65535);
    d->od_6077_torque_actual = 0;
    d->limit_active = 0;
    d->seg_t0_us = 0;
    d->seg_tau0_nm = 0;
    d->seg_target_nm = 0;
    d->qs_t0_us = 0;
    d->qs_tau0_nm = 0;
    d->emcy_n = 0;
    d->comm_errors = 0;
}

static int cfg_ok(const lindy_drive402_cfg_t *c)
{
    return c->tpdo2_every >= 1 && c->tpdo2_every <= 240 && c->tpdo2_stagger <= 1 &&
           (c->mode_default == LINDY_CO_MODE_NONE || c->mode_default == LINDY_CO_MODE_CST) &&
           (c->quick_stop_option == LINDY_CO_QS_OPT_DISABLE || c->quick_stop_option == LINDY_CO_QS_OPT_RAMP ||
            c->quick_stop_option == LINDY_CO_QS_OPT_RAMP_STAY) &&
           c->abort_option >= LINDY_CO_ABORT_OPT_NONE && c->abort_option <= LINDY_CO_ABORT_OPT_QUICK_STOP &&
           !(c->hb_consumer & LINDY_CO_HB_CONSUMER_RESERVED) &&
           c->torque_slope_pm_s > 0 && isfinite(c->torque_tau_s) && c->torque_tau_s >= 0 && c->torque_tau_s < 1.0;
}

int lindy_drive402_init(lindy_drive402_t *d, uint8_t node_id, const lindy_actuator_params_t *act,
                        const lindy_drive402_cfg_t *cfg)
{
    if (!d || !act || node_id < LINDY_CO_NODE_ID_MIN || node_id > LINDY_CO_NODE_ID_MAX) return -1;
    double rated = act->rated_torque_nm;
    if (!(act->gear_ratio > 0) || !(rated > 0) || !(act->peak_torque_nm >= rated) || !(act->encoder_counts > 0) ||
        !isfinite(act->gear_ratio) || !isfinite(act->peak_torque_nm) || !isfinite(act->encoder_counts) ||
        rated * 1e3 > 4.0e9)
        return -1;
    memset(d, 0, sizeof *d);
    if (cfg) d->cfg = *cfg;
    else lindy_drive402_cfg_default(&d->cfg);
    if (!cfg_ok(&d->cfg)) return -2;
    d->node_id = node_id;
    if (((d->cfg.hb_consumer >> 16) & 0xFFu) == node_id && (d->cfg.hb_consumer & 0xFFFFu)) return -2;
    d->gear_ratio = act->gear_ratio;
    d->peak_nm = act->peak_torque_nm;
    d->counts_per_rev = act->encoder_counts;
    d->rated_default_mnm = rated * 1e3;
    reset_app(d);
    reset_comm(d);
    return 0;
}

//---------------------------------- receive ------------------------------------

static int rx_nmt(lindy_drive402_t *d, const lindy_co_frame_t *f)
{
    uint8_t cmd = f->data[0];
    int known = cmd == LINDY_CO_NMT_CMD_START || cmd == LINDY_CO_NMT_CMD_STOP || cmd == LINDY_CO_NMT_CMD_PREOP ||
                cmd == LINDY_CO_NMT_CMD_RESET_NODE || cmd == LINDY_CO_NMT_CMD_RESET_COMM;
    if (f->dlc != 2) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_DLC);
    if (!known) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_NMT_COMMAND);
    if (f->data[1] != 0 && f->data[1] != d->node_id) {
        d->stat.rx_ignored++;
        return 0;
    }
    if (d->rx.nmt_ready) d->stat.rx_overwritten++;
    d->rx.nmt_cmd = cmd;
    d->rx.nmt_ready = 1;
    return 1;
}

/* The COB-IDs this drive transmits on. Both transports hide a node's own
 * frames from it, so one of these on the bus comes from another node with the
 * same id: its data must not be mistaken for anything addressed to us. */
static int own_cob_id(const lindy_drive402_t *d, uint16_t cob)
{
    const uint16_t base[] = { LINDY_CO_COB_EMCY, LINDY_CO_COB_TPDO1, LINDY_CO_COB_TPDO2, LINDY_CO_COB_SDO_TX,
                              LINDY_CO_COB_HEARTBEAT };
    for (size_t i = 0; i < sizeof base / sizeof base[0]; i++)
        if (cob == base[i] + d->node_id) return 1;
    return 0;
}

int lindy_drive402_rx(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (!d) return -1;
    d->stat.rx_frames++;
    if (!f || f->cob_id > LINDY_CO_COB_ID_MAX || f->dlc > 8) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_FRAME);
    if (f->cob_id == LINDY_CO_COB_NMT) return rx_nmt(d, f);
    if (f->cob_id == LINDY_CO_COB_SYNC) return lindy_d402_rx_sync(d, f, now_us);
    if (f->cob_id == LINDY_CO_COB_RPDO1 + d->node_id) return lindy_d402_rx_rpdo(d, f, now_us);
    if (f->cob_id == LINDY_CO_COB_SDO_RX + d->node_id) return lindy_d402_rx_sdo(d, f);
    const uint16_t hb = lindy_d402_hbc_cob_id(d);
    if (hb && f->cob_id == hb) return lindy_d402_rx_heartbeat(d, f, now_us);
    if (own_cob_id(d, f->cob_id)) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_OWN_COB_ID);
    d->stat.rx_ignored++;
    return 0;
}

const char *lindy_drive402_rx_reason_name(lindy_drive402_rx_reason_t r)
{
    switch (r) {
    case LINDY_DRIVE402_RX_FRAME: return "frame";
    case LINDY_DRIVE402_RX_DLC: return "dlc";
    case LINDY_DRIVE402_RX_NMT_COMMAND: return "nmt_command";
    case LINDY_DRIVE402_RX_SYNC_COUNTER: return "sync_counter";
    case LINDY_DRIVE402_RX_HEARTBEAT: return "heartbeat";
    case LINDY_DRIVE402_RX_CONFLICT: return "conflict";
    case LINDY_DRIVE402_RX_OWN_COB_ID: return "own_cob_id";
    default: return "?";
    }
}

//---------------------------------- process stages -----------------------------

int lindy_d402_power_on(const lindy_drive402_t *d)
{
    return d->state == LINDY_CO_402_SWITCHED_ON || d->state == LINDY_CO_402_OPERATION_ENABLED ||
           d->state == LINDY_CO_402_QUICK_STOP_ACTIVE;
}

static void nmt_enter(lindy_drive402_t *d, uint8_t nmt)
{
    if (d->nmt == LINDY_CO_NMT_OPERATIONAL && nmt != LINDY_CO_NMT_OPERATIONAL) lindy_d402_conn_nmt_left(d, d->now_us);
    if (nmt == LINDY_CO_NMT_OPERATIONAL && d->nmt != LINDY_CO_NMT_OPERATIONAL) {
        d->sync_count = 0;
        d->rpdo_monitoring = 0;
        d->rpdo_missed = 0;
        d->rpdo_seen_count = d->rx.rpdo_count;
        d->sync_prev_us = -1;
        d->sync_gap_us = 0;
        d->rx.rpdo_ready = 0; /* data received before operational is not valid PDO data */
        d->rx.rpdo_conflict = 0;
    }
    d->nmt = nmt;
}

static void stage_nmt(lindy_drive402_t *d)
{
    if (!d->rx.nmt_ready) return;
    d->rx.nmt_ready = 0;
    switch (d->rx.nmt_cmd) {
    case LINDY_CO_NMT_CMD_START:
        if (d->nmt != LINDY_CO_NMT_INITIALISING) nmt_enter(d, LINDY_CO_NMT_OPERATIONAL);
        break;
    case LINDY_CO_NMT_CMD_STOP:
        if (d->nmt != LINDY_CO_NMT_INITIALISING) nmt_enter(d, LINDY_CO_NMT_STOPPED);
        break;
    case LINDY_CO_NMT_CMD_PREOP:
        if (d->nmt != LINDY_CO_NMT_INITIALISING) nmt_enter(d, LINDY_CO_NMT_PRE_OPERATIONAL);
        break;
    case LINDY_CO_NMT_CMD_RESET_NODE:
        reset_app(d);
        reset_comm(d);
        break;
    case LINDY_CO_NMT_CMD_RESET_COMM:
        nmt_enter(d, LINDY_CO_NMT_PRE_OPERATIONAL); /* a fault reaction, if due, starts now */
        reset_comm(d);
        break;
    default: break;
    }
}

static void stage_boot(lindy_drive402_t *d, tx_t *tx)
{
    if (!d->boot_pending) return;
    d->boot_pending = 0;
    d->nmt = LINDY_CO_NMT_PRE_OPERATIONAL;
    d->hb_next_us = d->now_us + (int64_t)d->od_1017_heartbeat_ms * 1000;
    lindy_co_frame_t *f = tx_next(tx);
    if (!f) return;
    f->cob_id = (uint16_t)(LINDY_CO_COB_HEARTBEAT + d->node_id);
    f->dlc = 1;
    f->data[0] = LINDY_CO_NMT_INITIALISING;
}

/* nmt_changed: the NMT state changed in this call without a boot-up message,
 * which is itself the announcement of its state. */
static void stage_timers(lindy_drive402_t *d, tx_t *tx, int nmt_changed)
{
    lindy_d402_hbc_stage(d);
    lindy_d402_rpdo_watch(d);
    lindy_d402_rpdo_deadline(d, d->now_us, 0);
    lindy_d402_state_auto(d, d->now_us);
    if (d->od_1017_heartbeat_ms == 0 || (d->now_us < d->hb_next_us && !nmt_changed)) return;
    int64_t period = (int64_t)d->od_1017_heartbeat_ms * 1000;
    d->hb_next_us += period;
    /* late: re-phase, no burst; after a state change the period starts again */
    if (d->hb_next_us <= d->now_us || nmt_changed) d->hb_next_us = d->now_us + period;
    lindy_co_frame_t *f = tx_next(tx);
    if (!f) return;
    f->cob_id = (uint16_t)(LINDY_CO_COB_HEARTBEAT + d->node_id);
    f->dlc = 1;
    f->data[0] = d->nmt;
}

int lindy_drive402_process(lindy_drive402_t *d, int64_t now_us, double q_joint_rad, double qd_joint_radps,
                           lindy_co_frame_t *out, int out_cap, int *n_out)
{
    if (n_out) *n_out = 0;
    if (!d || (!out && out_cap > 0) || !n_out) return -1;
    tx_t tx = { out, out_cap < 0 ? 0 : out_cap, 0, &d->stat };
    d->now_us = now_us;
    d->q_rad = isfinite(q_joint_rad) ? q_joint_rad : d->q_rad;
    d->qd_radps = isfinite(qd_joint_radps) ? qd_joint_radps : d->qd_radps;
    const uint8_t nmt_before = d->nmt;
    stage_nmt(d);
    const int booting = d->boot_pending;
    stage_boot(d, &tx);
    lindy_d402_stage_sdo(d, &tx);
    lindy_d402_stage_sync(d, &tx);
    stage_timers(d, &tx, !booting && d->nmt != nmt_before);
    lindy_d402_stage_emcy(d, &tx);
    *n_out = tx.n;
    return 0;
}
