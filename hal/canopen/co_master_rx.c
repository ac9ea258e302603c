/* CiA 402 master: the receive path (co_master.h "Frames"). Every field of a
 * frame is checked here before any of it reaches the node's data, and a
 * refused frame is counted by its reason; apart from co_master.c because
 * this is the part that faces whatever the bus carries, the rest only ever
 * sees what passed. */
#include "canopen/co_master.h"

#include <math.h>
#include <stddef.h>

#include "canopen/co_master_seq.h"

#define TWO_PI 6.283185307179586
#define PLAUSIBLE_DT_MIN_S 1e-3 /* a step bound never shorter than this, for two samples close together */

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

static int node_index(const lindy_co_master_t *m, uint8_t id)
{
    for (int i = 0; i < m->n; i++)
        if (m->node[i].id == id) return i;
    return -1;
}

static int malformed(lindy_co_master_t *m, lindy_co_rx_reason_t why)
{
    m->stat.rx_malformed++;
    m->stat.rx_bad[why]++;
    return LINDY_CO_MASTER_ERR_FRAME;
}

static int rejected(lindy_co_master_t *m, lindy_co_rx_reason_t why)
{
    m->stat.rx_rejected++;
    m->stat.rx_bad[why]++;
    return 0;
}

//---------------------------------- foreign frames -----------------------------

/* A frame only a master sends, on a bus where the master never hears itself:
 * another device is commanding the drives. i is the node it addresses, -1
 * for all of them. Raised only once the drives may produce torque. */
static int foreign(lindy_co_master_t *m, int i, const lindy_co_frame_t *f)
{
    for (int k = 0; k < m->n; k++) {
        if (i >= 0 && k != i) continue;
        m->node[k].rx_foreign++;
        if (lindy_co_master_cyclic(m))
            lindy_co_master_raise(m, k, LINDY_CO_FAULT_FOREIGN_FRAME, f->cob_id, 0, 0, LINDY_CO_STEP_NONE);
    }
    return rejected(m, LINDY_CO_REJ_FOREIGN);
}

static int rx_nmt(lindy_co_master_t *m, const lindy_co_frame_t *f)
{
    if (f->dlc != 2) return malformed(m, LINDY_CO_REJ_DLC);
    if (f->data[1] == 0) return foreign(m, -1, f);
    const int i = node_index(m, f->data[1]);
    return i >= 0 ? foreign(m, i, f) : rejected(m, LINDY_CO_REJ_UNKNOWN);
}

//---------------------------------- TPDOs --------------------------------------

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

/* Whether a statusword codes one of the CiA 402 states: lindy_co_402_state()
 * maps every undefined pattern to "not ready", which has its own pattern. */
static int sw_defined(uint16_t sw)
{
    return lindy_co_402_state(sw) != LINDY_CO_402_NOT_READY ||
           (sw & LINDY_CO_SW_STATE_MASK_SHORT) == LINDY_CO_SW_STATE_NOT_READY;
}

static double speed_bound_inc_s(const lindy_co_master_t *m, const lindy_co_node_t *nd)
{
    return nd->counts_per_rev > 0 && m->opts.max_speed_rps > 0 ? nd->counts_per_rev * m->opts.max_speed_rps : 0.0;
}

/* A position step the motor cannot make: more than twice the speed bound
 * over the time since the last accepted sample. */
static int step_implausible(const lindy_co_master_t *m, const lindy_co_node_t *nd, int32_t pos)
{
    const double v = speed_bound_inc_s(m, nd);
    if (!(v > 0) || !nd->tpdo1_seen) return 0;
    double dt = 1e-6 * (double)(m->now_us - nd->tpdo1_t_us);
    if (dt < PLAUSIBLE_DT_MIN_S) dt = PLAUSIBLE_DT_MIN_S;
    const double step = (double)u32_to_i32((uint32_t)pos - (uint32_t)nd->pos_raw);
    return fabs(step) > 2.0 * v * dt;
}

static int rx_tpdo1(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    if (f->dlc != 6) return malformed(m, LINDY_CO_REJ_DLC);
    if (!lindy_co_master_cyclic(m)) return rejected(m, LINDY_CO_REJ_PHASE);
    const uint16_t sw = get_u16(&f->data[0]);
    const int32_t pos = u32_to_i32(get_u32(&f->data[2]));
    if (!sw_defined(sw)) return malformed(m, LINDY_CO_REJ_CONTENT);
    if (step_implausible(m, nd, pos)) return malformed(m, LINDY_CO_REJ_IMPLAUSIBLE);
    /* unwrap: the int32 counter wraps, the difference of two samples does not */
    nd->pos_inc = nd->tpdo1_seen ? nd->pos_inc + u32_to_i32((uint32_t)pos - (uint32_t)nd->pos_raw) : (int64_t)pos;
    nd->pos_raw = pos;
    nd->q_rad = inc_to_rad(nd, (double)nd->pos_inc);
    nd->statusword = sw;
    nd->state = lindy_co_402_state(sw);
    nd->state_by_abort = 0;
    nd->op_seen = 1; /* PDOs only in operational */
    nd->tpdo1_seen = 1;
    nd->tpdo1_t_us = m->now_us;
    in_window(m, nd, &nd->tpdo1_rx);
    return 1;
}

static int rx_tpdo2(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    if (f->dlc != 6) return malformed(m, LINDY_CO_REJ_DLC);
    if (!lindy_co_master_cyclic(m)) return rejected(m, LINDY_CO_REJ_PHASE);
    const int32_t vel = u32_to_i32(get_u32(&f->data[0]));
    const double v = speed_bound_inc_s(m, nd);
    if (v > 0 && fabs((double)vel) > v) return malformed(m, LINDY_CO_REJ_IMPLAUSIBLE);
    nd->vel_inc_s = vel;
    nd->torque_pm = u16_to_i16(get_u16(&f->data[4]));
    nd->qd_radps = inc_to_rad(nd, (double)nd->vel_inc_s);
    nd->tau_nm = (double)nd->torque_pm * 1e-3 * (1e-3 * (double)nd->rated_mnm) * nd->gear_ratio;
    nd->tpdo2_seen = 1;
    if (!in_window(m, nd, &nd->tpdo2_rx)) nd->tpdo2_age = 0; /* it answered the SYNC just closed */
    return 1;
}

//---------------------------------- heartbeat, EMCY, SDO -----------------------

static int powered(lindy_co_402_state_t s)
{
    return s == LINDY_CO_402_SWITCHED_ON || s == LINDY_CO_402_OPERATION_ENABLED || s == LINDY_CO_402_QUICK_STOP_ACTIVE;
}

/* A node this master started says by heartbeat it is no longer operational (nmt_left in
 * co_master.h): its state becomes what its abort connection option makes of that, where the
 * option's end is known and the power stage was on. */
static void nmt_watch(lindy_co_master_t *m, int i, uint8_t s)
{
    lindy_co_node_t *nd = &m->node[i];
    if (s == LINDY_CO_NMT_OPERATIONAL) {
        nd->op_seen = 1;
        return;
    }
    if (!nd->op_seen) return; /* a heartbeat from before NMT start, still on its way */
    lindy_co_master_raise(m, i, LINDY_CO_FAULT_NMT_LEFT, s, 0, 0, LINDY_CO_STEP_NONE);
    if (!nd->abort_set || !powered(nd->state)) return;
    if (m->opts.abort_option == LINDY_CO_ABORT_OPT_FAULT) nd->state = LINDY_CO_402_FAULT;
    else if (m->opts.abort_option == LINDY_CO_ABORT_OPT_DISABLE_VOLTAGE) nd->state = LINDY_CO_402_SWITCH_ON_DISABLED;
    else return;
    nd->state_by_abort = 1;
}

static int rx_heartbeat(lindy_co_master_t *m, int i, const lindy_co_frame_t *f)
{
    lindy_co_node_t *nd = &m->node[i];
    uint8_t s = f->data[0];
    if (f->dlc != 1) return malformed(m, LINDY_CO_REJ_DLC);
    if (s != LINDY_CO_NMT_INITIALISING && s != LINDY_CO_NMT_STOPPED && s != LINDY_CO_NMT_OPERATIONAL &&
        s != LINDY_CO_NMT_PRE_OPERATIONAL)
        return malformed(m, LINDY_CO_REJ_CONTENT);
    nd->nmt_state = s;
    nd->hb_last_us = m->now_us;
    if (s == LINDY_CO_NMT_INITIALISING) {
        nd->bootups++;
        nd->booted = 1;
    } else {
        nd->heartbeats++;
    }
    if (lindy_co_master_cyclic(m)) nmt_watch(m, i, s);
    return 1;
}

/* Before NMT start no drive is powered by this master: an EMCY then reports a fault from
 * before, or the NMT reset's own abort connection reaction, which the enable sequence's
 * fault reset clears (co_master.h, Boot). */
static int before_start(const lindy_co_master_t *m)
{
    return m->phase == LINDY_CO_PHASE_IDLE || m->phase == LINDY_CO_PHASE_RESET || m->phase == LINDY_CO_PHASE_CONFIG;
}

static int rx_emcy(lindy_co_master_t *m, int i, const lindy_co_frame_t *f)
{
    lindy_co_node_t *nd = &m->node[i];
    uint8_t id = 0;
    lindy_co_emcy_t e;
    if (f->dlc != 8 || lindy_co_emcy_decode(f, m->now_us, &id, &e)) return malformed(m, LINDY_CO_REJ_DLC);
    /* CiA 301: bit 0 of the error register is set in every error situation */
    if (e.code != LINDY_CO_EMCY_NO_ERROR && !(e.error_register & LINDY_CO_ERR_REG_GENERIC))
        return malformed(m, LINDY_CO_REJ_CONTENT);
    nd->emcy = e;
    nd->emcy_count++;
    if (e.code == LINDY_CO_EMCY_NO_ERROR) return 1;
    if (before_start(m)) m->stat.emcy_before_start++;
    else lindy_co_master_raise(m, i, LINDY_CO_FAULT_EMCY, e.code, 0, 0, LINDY_CO_STEP_NONE);
    return 1;
}

static int rx_sdo(lindy_co_master_t *m, lindy_co_node_t *nd, const lindy_co_frame_t *f)
{
    if (f->dlc != 8) return malformed(m, LINDY_CO_REJ_DLC);
    if (!nd->sdo_busy || nd->sdo_answered) return rejected(m, LINDY_CO_REJ_UNEXPECTED);
    lindy_co_sdo_msg_t r;
    lindy_co_sdo_kind_t k = lindy_co_sdo_parse_response(f, nd->id, &r);
    if (k == LINDY_CO_SDO_INVALID || k == LINDY_CO_SDO_UNSUPPORTED) return malformed(m, LINDY_CO_REJ_CONTENT);
    if (r.index != nd->sdo_index || r.sub != nd->sdo_sub) return rejected(m, LINDY_CO_REJ_UNEXPECTED);
    nd->sdo_resp = r;
    nd->sdo_answered = 1;
    return 1;
}

//---------------------------------- entry --------------------------------------

int lindy_co_master_rx(lindy_co_master_t *m, const lindy_co_frame_t *f, int64_t now_us)
{
    if (!m || !f) return LINDY_CO_MASTER_ERR_ARG;
    if (lindy_co_master_take_time(m, now_us)) return LINDY_CO_MASTER_ERR_TIME;
    m->stat.rx_frames++;
    if (f->cob_id > LINDY_CO_COB_ID_MAX || f->dlc > 8) return malformed(m, LINDY_CO_REJ_FRAME);
    if (f->cob_id == LINDY_CO_COB_NMT) return rx_nmt(m, f);
    if (f->cob_id == LINDY_CO_COB_SYNC) return foreign(m, -1, f);
    /* the drives take it for this master's heartbeat */
    if (f->cob_id == LINDY_CO_COB_HEARTBEAT + m->opts.master_id) return foreign(m, -1, f);
    uint16_t fn = f->cob_id & 0x780u; /* function code, CiA 301 pre-defined connection set */
    uint8_t id = (uint8_t)(f->cob_id & 0x7Fu);
    int i = id ? node_index(m, id) : -1;
    if (i < 0) return rejected(m, LINDY_CO_REJ_UNKNOWN); /* another node, or an id-less COB-ID (TIME) */
    lindy_co_node_t *nd = &m->node[i];
    switch (fn) {
    case LINDY_CO_COB_EMCY: return rx_emcy(m, i, f);
    case LINDY_CO_COB_TPDO1: return rx_tpdo1(m, nd, f);
    case LINDY_CO_COB_TPDO2: return rx_tpdo2(m, nd, f);
    case LINDY_CO_COB_SDO_TX: return rx_sdo(m, nd, f);
    case LINDY_CO_COB_HEARTBEAT: return rx_heartbeat(m, i, f);
    case LINDY_CO_COB_RPDO1:          /* RPDO1..4 of the pre-defined connection set */
    case LINDY_CO_COB_RPDO1 + 0x100u:
    case LINDY_CO_COB_RPDO1 + 0x200u:
    case LINDY_CO_COB_RPDO1 + 0x300u:
    case LINDY_CO_COB_SDO_RX: return foreign(m, i, f);
    default: return rejected(m, LINDY_CO_REJ_UNKNOWN); /* TPDO3/4 (unused), LSS */
    }
}

int lindy_co_master_rx_refused(lindy_co_master_t *m, lindy_co_rx_reason_t why)
{
    if (!m || (int)why < 0 || why >= LINDY_CO_REJ_REASONS) return LINDY_CO_MASTER_ERR_ARG;
    m->stat.rx_frames++;
    if (why <= LINDY_CO_REJ_IMPLAUSIBLE) (void)malformed(m, why);
    else (void)rejected(m, why);
    return 0;
}

const char *lindy_co_rx_reason_name(lindy_co_rx_reason_t r)
{
    switch (r) {
    case LINDY_CO_REJ_FRAME: return "frame";
    case LINDY_CO_REJ_DLC: return "dlc";
    case LINDY_CO_REJ_CONTENT: return "content";
    case LINDY_CO_REJ_IMPLAUSIBLE: return "implausible";
    case LINDY_CO_REJ_FOREIGN: return "foreign";
    case LINDY_CO_REJ_UNKNOWN: return "unknown";
    case LINDY_CO_REJ_PHASE: return "phase";
    case LINDY_CO_REJ_UNEXPECTED: return "unexpected";
    default: return "?";
    }
}
