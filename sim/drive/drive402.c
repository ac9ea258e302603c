/* Emulated CiA 402 drive: NMT slave, heartbeat, SYNC-driven PDOs, the power
 * drive system state machine, EMCY and an expedited SDO server. The
 * behaviour choices are documented in drive402.h. */
#include "drive/drive402.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "canopen/co_402.h"
#include "canopen/co_sdo.h"

#define TWO_PI 6.283185307179586
#define STOPPED_PERMILLE 1.0 /* quick stop / fault reaction done below this |torque| */

//---------------------------------- small helpers ------------------------------

typedef struct {
    lindy_co_frame_t *buf;
    int cap, n;
    lindy_drive402_stat_t *stat;
} tx_t;

static lindy_co_frame_t *tx_next(tx_t *tx)
{
    if (tx->n >= tx->cap) {
        tx->stat->tx_dropped++;
        return NULL;
    }
    lindy_co_frame_t *f = &tx->buf[tx->n++];
    memset(f, 0, sizeof *f);
    return f;
}

static void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }

static int16_t u16_to_i16(uint16_t u) { return u <= 0x7FFF ? (int16_t)u : (int16_t)(-(int32_t)(0xFFFFu - u) - 1); }

static int32_t u32_to_i32(uint32_t u)
{
    return u <= 0x7FFFFFFFu ? (int32_t)u : (int32_t)(-(int64_t)(0xFFFFFFFFu - u) - 1);
}

static int8_t u8_to_i8(uint8_t u) { return u <= 0x7F ? (int8_t)u : (int8_t)(-(int)(0xFFu - u) - 1); }

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* Rounds or floors into int32 with two's-complement wrap, as an encoder counter does. */
static int32_t wrap_i32(double x)
{
    if (!isfinite(x)) return 0;
    double m = fmod(x, 4294967296.0);
    if (m < 0) m += 4294967296.0;
    return u32_to_i32((uint32_t)m);
}

static int32_t sat_i32(double x)
{
    if (!isfinite(x)) return 0;
    x = nearbyint(x);
    return x > 2147483647.0 ? INT32_MAX : (x < -2147483648.0 ? INT32_MIN : (int32_t)x);
}

static int16_t sat_i16(double x)
{
    if (!isfinite(x)) return 0;
    x = nearbyint(x);
    return x > 32767.0 ? INT16_MAX : (x < -32768.0 ? INT16_MIN : (int16_t)x);
}

static double rated_nm(const lindy_drive402_t *d) { return (double)d->od_6076_rated_torque_mnm * 1e-3; }

//---------------------------------- torque lag ---------------------------------

static int torque_state(const lindy_drive402_t *d)
{
    switch (d->state) {
    case LINDY_CO_402_OPERATION_ENABLED: return d->od_6061_mode_display == LINDY_CO_MODE_CST;
    case LINDY_CO_402_QUICK_STOP_ACTIVE:
    case LINDY_CO_402_FAULT_REACTION_ACTIVE: return 1;
    default: return 0;
    }
}

/* Motor-side torque of the current lag segment at t. */
static double seg_eval(const lindy_drive402_t *d, int64_t t_us)
{
    if (t_us <= d->seg_t0_us) return d->seg_tau0_nm;
    if (!(d->cfg.torque_tau_s > 0)) return d->seg_target_nm;
    double a = exp(-(double)(t_us - d->seg_t0_us) * 1e-6 / d->cfg.torque_tau_s);
    return d->seg_target_nm + (d->seg_tau0_nm - d->seg_target_nm) * a;
}

static double motor_torque(const lindy_drive402_t *d, int64_t t_us)
{
    return torque_state(d) ? seg_eval(d, t_us) : 0.0;
}

/* Starts a new lag segment at t from the torque the motor has then. */
static void seg_restart(lindy_drive402_t *d, int64_t t_us, double target_nm)
{
    d->seg_tau0_nm = motor_torque(d, t_us);
    d->seg_t0_us = t_us;
    d->seg_target_nm = target_nm;
}

/* The clipped set-point of 0x6071, motor side. */
static double target_nm(lindy_drive402_t *d)
{
    double pm = d->od_6071_target_torque, lim = d->od_6072_max_torque;
    double clipped = clampd(pm, -lim, lim) * rated_nm(d) * 1e-3;
    double out = clampd(clipped, -d->peak_nm, d->peak_nm);
    d->limit_active = pm > lim || pm < -lim || out != clipped;
    return out;
}

//---------------------------------- EMCY and faults ----------------------------

static void emcy_queue(lindy_drive402_t *d, uint16_t code)
{
    if (d->emcy_n >= LINDY_DRIVE402_EMCY_QUEUE) {
        d->stat.tx_dropped++;
        return;
    }
    lindy_co_frame_t *f = &d->emcy_q[d->emcy_n++];
    memset(f, 0, sizeof *f);
    f->cob_id = (uint16_t)(LINDY_CO_COB_EMCY + d->node_id);
    f->dlc = 8;
    put_u16(&f->data[0], code);
    f->data[2] = d->od_1001_error_register;
}

static void set_state(lindy_drive402_t *d, lindy_co_402_state_t s, int64_t t_us)
{
    if (s == d->state) return;
    double tau = motor_torque(d, t_us);
    d->state = s;
    /* The motor current, and so the torque, is continuous across a change
     * between torque-producing states; it is off in the others. */
    d->seg_t0_us = t_us;
    d->seg_tau0_nm = torque_state(d) ? tau : 0.0;
    d->seg_target_nm = 0.0;
    if (s != LINDY_CO_402_OPERATION_ENABLED) d->limit_active = 0;
}

static void fault_raise(lindy_drive402_t *d, uint16_t code, uint8_t err_reg_bits, int64_t t_us)
{
    if (d->state == LINDY_CO_402_FAULT || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE) return;
    d->od_603F_error_code = code;
    d->od_1001_error_register |= (uint8_t)(LINDY_CO_ERR_REG_GENERIC | err_reg_bits);
    emcy_queue(d, code);
    set_state(d, LINDY_CO_402_FAULT_REACTION_ACTIVE, t_us);
}

static void fault_clear(lindy_drive402_t *d)
{
    d->od_603F_error_code = 0;
    d->od_1001_error_register = 0;
    d->rpdo_timeout_latched = 0;
    d->rpdo_missed = 0;
    emcy_queue(d, LINDY_CO_EMCY_NO_ERROR);
}

//---------------------------------- CiA 402 state machine ----------------------

typedef enum {
    CMD_NONE = 0,
    CMD_SHUTDOWN,
    CMD_SWITCH_ON,       /* also "disable operation": the same bit pattern */
    CMD_ENABLE_OPERATION,
    CMD_DISABLE_VOLTAGE,
    CMD_QUICK_STOP,
    CMD_FAULT_RESET
} cmd_t;

static int cw_is(uint16_t cw, uint16_t mask, uint16_t value) { return (cw & mask) == value; }

static cmd_t cw_decode(uint16_t cw, uint16_t cw_prev)
{
    if ((cw & LINDY_CO_CW_FAULT_RESET) && !(cw_prev & LINDY_CO_CW_FAULT_RESET)) return CMD_FAULT_RESET;
    if (cw_is(cw, LINDY_CO_CW_CMD_DISABLE_VOLTAGE_MASK, LINDY_CO_CW_CMD_DISABLE_VOLTAGE)) return CMD_DISABLE_VOLTAGE;
    if (cw_is(cw, LINDY_CO_CW_CMD_QUICK_STOP_MASK, LINDY_CO_CW_CMD_QUICK_STOP)) return CMD_QUICK_STOP;
    if (cw_is(cw, LINDY_CO_CW_CMD_SHUTDOWN_MASK, LINDY_CO_CW_CMD_SHUTDOWN)) return CMD_SHUTDOWN;
    if (cw_is(cw, LINDY_CO_CW_CMD_SWITCH_ON_MASK, LINDY_CO_CW_CMD_SWITCH_ON)) return CMD_SWITCH_ON;
    if (cw_is(cw, LINDY_CO_CW_CMD_ENABLE_OPERATION_MASK, LINDY_CO_CW_CMD_ENABLE_OPERATION)) return CMD_ENABLE_OPERATION;
    return CMD_NONE;
}

static lindy_co_402_state_t st_switch_on_disabled(cmd_t c)
{
    return c == CMD_SHUTDOWN ? LINDY_CO_402_READY_TO_SWITCH_ON : LINDY_CO_402_SWITCH_ON_DISABLED; /* 2 */
}

static lindy_co_402_state_t st_ready_to_switch_on(cmd_t c)
{
    switch (c) {
    case CMD_SWITCH_ON: return LINDY_CO_402_SWITCHED_ON;                 /* 3 */
    case CMD_ENABLE_OPERATION: return LINDY_CO_402_OPERATION_ENABLED;    /* 3 + 4 */
    case CMD_DISABLE_VOLTAGE:
    case CMD_QUICK_STOP: return LINDY_CO_402_SWITCH_ON_DISABLED;         /* 7 */
    default: return LINDY_CO_402_READY_TO_SWITCH_ON;
    }
}

static lindy_co_402_state_t st_switched_on(cmd_t c)
{
    switch (c) {
    case CMD_ENABLE_OPERATION: return LINDY_CO_402_OPERATION_ENABLED;    /* 4 */
    case CMD_SHUTDOWN: return LINDY_CO_402_READY_TO_SWITCH_ON;           /* 6 */
    case CMD_DISABLE_VOLTAGE:
    case CMD_QUICK_STOP: return LINDY_CO_402_SWITCH_ON_DISABLED;         /* 10 */
    default: return LINDY_CO_402_SWITCHED_ON;
    }
}

static lindy_co_402_state_t st_operation_enabled(cmd_t c, int16_t qs_option)
{
    switch (c) {
    case CMD_SWITCH_ON: return LINDY_CO_402_SWITCHED_ON;                 /* 5 */
    case CMD_SHUTDOWN: return LINDY_CO_402_READY_TO_SWITCH_ON;           /* 8 */
    case CMD_DISABLE_VOLTAGE: return LINDY_CO_402_SWITCH_ON_DISABLED;    /* 9 */
    case CMD_QUICK_STOP:                                                  /* 11 */
        return qs_option == LINDY_CO_QS_OPT_DISABLE ? LINDY_CO_402_SWITCH_ON_DISABLED : LINDY_CO_402_QUICK_STOP_ACTIVE;
    default: return LINDY_CO_402_OPERATION_ENABLED;
    }
}

static lindy_co_402_state_t st_quick_stop_active(cmd_t c, int16_t qs_option)
{
    if (c == CMD_DISABLE_VOLTAGE) return LINDY_CO_402_SWITCH_ON_DISABLED; /* 12 */
    if (c == CMD_ENABLE_OPERATION && qs_option == LINDY_CO_QS_OPT_RAMP_STAY)
        return LINDY_CO_402_OPERATION_ENABLED;                            /* 16 */
    return LINDY_CO_402_QUICK_STOP_ACTIVE;
}

static lindy_co_402_state_t st_fault(cmd_t c)
{
    return c == CMD_FAULT_RESET ? LINDY_CO_402_SWITCH_ON_DISABLED : LINDY_CO_402_FAULT; /* 15 */
}

static lindy_co_402_state_t state_next(const lindy_drive402_t *d, cmd_t c)
{
    switch (d->state) {
    case LINDY_CO_402_SWITCH_ON_DISABLED: return st_switch_on_disabled(c);
    case LINDY_CO_402_READY_TO_SWITCH_ON: return st_ready_to_switch_on(c);
    case LINDY_CO_402_SWITCHED_ON: return st_switched_on(c);
    case LINDY_CO_402_OPERATION_ENABLED: return st_operation_enabled(c, d->od_605A_quick_stop_option);
    case LINDY_CO_402_QUICK_STOP_ACTIVE: return st_quick_stop_active(c, d->od_605A_quick_stop_option);
    case LINDY_CO_402_FAULT: return st_fault(c);
    case LINDY_CO_402_FAULT_REACTION_ACTIVE: /* leaves on its own (14) */
    case LINDY_CO_402_NOT_READY:             /* leaves on its own (1) */
    default: return d->state;
    }
}

/* A new controlword, from an RPDO at SYNC or from an SDO write. */
static void controlword_apply(lindy_drive402_t *d, uint16_t cw, int64_t t_us)
{
    cmd_t c = cw_decode(cw, d->od_6040_controlword);
    d->od_6040_controlword = cw;
    lindy_co_402_state_t next = state_next(d, c);
    if (d->state == LINDY_CO_402_FAULT && next != LINDY_CO_402_FAULT) fault_clear(d);
    set_state(d, next, t_us);
}

/* Automatic transitions: the end of a quick stop or of a fault reaction. */
static void state_auto(lindy_drive402_t *d, int64_t t_us)
{
    int stopping = d->state == LINDY_CO_402_QUICK_STOP_ACTIVE || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE;
    if (!stopping || fabs(seg_eval(d, t_us)) > STOPPED_PERMILLE * 1e-3 * rated_nm(d)) return;
    if (d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE)
        set_state(d, LINDY_CO_402_FAULT, t_us);                          /* 14 */
    else if (d->od_605A_quick_stop_option != LINDY_CO_QS_OPT_RAMP_STAY)
        set_state(d, LINDY_CO_402_SWITCH_ON_DISABLED, t_us);              /* 12 */
}

uint16_t lindy_drive402_statusword(const lindy_drive402_t *d)
{
    if (!d) return 0;
    uint16_t sw = LINDY_CO_SW_REMOTE;
    const uint16_t rtso = LINDY_CO_SW_READY_TO_SWITCH_ON, so = LINDY_CO_SW_SWITCHED_ON,
                   oe = LINDY_CO_SW_OPERATION_ENABLED, ve = LINDY_CO_SW_VOLTAGE_ENABLED, qs = LINDY_CO_SW_QUICK_STOP;
    switch (d->state) {
    case LINDY_CO_402_SWITCH_ON_DISABLED: sw |= LINDY_CO_SW_SWITCH_ON_DISABLED; break;
    case LINDY_CO_402_READY_TO_SWITCH_ON: sw |= rtso | qs | ve; break;
    case LINDY_CO_402_SWITCHED_ON: sw |= rtso | so | qs | ve; break;
    case LINDY_CO_402_OPERATION_ENABLED:
        sw |= rtso | so | oe | qs | ve;
        if (d->od_6061_mode_display == LINDY_CO_MODE_CST) sw |= LINDY_CO_SW_CST_FOLLOWING;
        if (d->limit_active) sw |= LINDY_CO_SW_INTERNAL_LIMIT;
        break;
    case LINDY_CO_402_QUICK_STOP_ACTIVE: sw |= rtso | so | oe | ve; break;
    case LINDY_CO_402_FAULT_REACTION_ACTIVE: sw |= rtso | so | oe | LINDY_CO_SW_FAULT | ve; break;
    case LINDY_CO_402_FAULT: sw |= LINDY_CO_SW_FAULT; break;
    case LINDY_CO_402_NOT_READY:
    default: break;
    }
    if (d->rpdo_missed > 0 && d->state != LINDY_CO_402_FAULT) sw |= LINDY_CO_SW_WARNING;
    return sw;
}

const char *lindy_drive402_state_name(lindy_co_402_state_t s) { return lindy_co_402_state_name(s); }

//---------------------------------- object dictionary --------------------------

typedef enum { OD_RO = 0, OD_RW = 1 } od_access_t;

typedef struct {
    uint16_t index;
    uint8_t sub;
    uint8_t size;   /* bytes */
    uint8_t access; /* od_access_t */
} od_entry_t;

static const od_entry_t g_od[] = {
    { LINDY_CO_OD_1000_DEVICE_TYPE, 0, 4, OD_RO },
    { LINDY_CO_OD_1001_ERROR_REGISTER, 0, 1, OD_RO },
    { LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 2, OD_RW },
    { LINDY_CO_OD_1018_IDENTITY, 0, 1, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 1, 4, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 2, 4, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 3, 4, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 4, 4, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 0, 1, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 1, 4, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 2, 1, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 5, 2, OD_RW },
    { LINDY_CO_OD_1600_RPDO1_MAP, 0, 1, OD_RO },
    { LINDY_CO_OD_1600_RPDO1_MAP, 1, 4, OD_RO },
    { LINDY_CO_OD_1600_RPDO1_MAP, 2, 4, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 0, 1, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 1, 4, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 2, 1, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 3, 2, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 5, 2, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 6, 1, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 0, 1, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 1, 4, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 2, 1, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 3, 2, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 5, 2, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 6, 1, OD_RO },
    { LINDY_CO_OD_1A00_TPDO1_MAP, 0, 1, OD_RO },
    { LINDY_CO_OD_1A00_TPDO1_MAP, 1, 4, OD_RO },
    { LINDY_CO_OD_1A00_TPDO1_MAP, 2, 4, OD_RO },
    { LINDY_CO_OD_1A01_TPDO2_MAP, 0, 1, OD_RO },
    { LINDY_CO_OD_1A01_TPDO2_MAP, 1, 4, OD_RO },
    { LINDY_CO_OD_1A01_TPDO2_MAP, 2, 4, OD_RO },
    { LINDY_CO_OD_603F_ERROR_CODE, 0, 2, OD_RO },
    { LINDY_CO_OD_6040_CONTROLWORD, 0, 2, OD_RW },
    { LINDY_CO_OD_6041_STATUSWORD, 0, 2, OD_RO },
    { LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, 2, OD_RW },
    { LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, 1, OD_RW },
    { LINDY_CO_OD_6061_MODES_DISPLAY, 0, 1, OD_RO },
    { LINDY_CO_OD_6064_POSITION_ACTUAL, 0, 4, OD_RO },
    { LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0, 4, OD_RO },
    { LINDY_CO_OD_6071_TARGET_TORQUE, 0, 2, OD_RW },
    { LINDY_CO_OD_6072_MAX_TORQUE, 0, 2, OD_RW },
    { LINDY_CO_OD_6076_RATED_TORQUE, 0, 4, OD_RW },
    { LINDY_CO_OD_6077_TORQUE_ACTUAL, 0, 2, OD_RO },
    { LINDY_CO_OD_6502_SUPPORTED_MODES, 0, 4, OD_RO },
};
#define OD_N ((int)(sizeof g_od / sizeof g_od[0]))

/* The PDO layout (CiA 301 "PDO mapping"), fixed in this emulator. */
static const uint32_t g_map_1600[2] = { LINDY_CO_PDO_MAP_ENTRY(0x6040, 0, 16), LINDY_CO_PDO_MAP_ENTRY(0x6071, 0, 16) };
static const uint32_t g_map_1A00[2] = { LINDY_CO_PDO_MAP_ENTRY(0x6041, 0, 16), LINDY_CO_PDO_MAP_ENTRY(0x6064, 0, 32) };
static const uint32_t g_map_1A01[2] = { LINDY_CO_PDO_MAP_ENTRY(0x606C, 0, 32), LINDY_CO_PDO_MAP_ENTRY(0x6077, 0, 16) };

static uint32_t od_find(uint16_t index, uint8_t sub, const od_entry_t **e)
{
    int index_seen = 0;
    for (int i = 0; i < OD_N; i++) {
        if (g_od[i].index != index) continue;
        index_seen = 1;
        if (g_od[i].sub == sub) {
            *e = &g_od[i];
            return 0;
        }
    }
    return index_seen ? LINDY_CO_SDO_ABORT_NO_SUB : LINDY_CO_SDO_ABORT_NO_OBJECT;
}

#define PDO_COB_NO_RTR 0x40000000u /* CiA 301 PDO COB-ID bit 30 */

static uint8_t tpdo2_sync_start(const lindy_drive402_t *d) { return d->cfg.tpdo2_stagger ? d->node_id : 0; }

static uint32_t pdo_comm_value(const lindy_drive402_t *d, uint16_t index, uint8_t sub)
{
    uint16_t base = index == LINDY_CO_OD_1400_RPDO1_COMM ? LINDY_CO_COB_RPDO1
                  : index == LINDY_CO_OD_1800_TPDO1_COMM ? LINDY_CO_COB_TPDO1 : LINDY_CO_COB_TPDO2;
    switch (sub) {
    case 0: return index == LINDY_CO_OD_1400_RPDO1_COMM ? 5u : 6u;
    case LINDY_CO_PDO_COMM_SUB_COB_ID:
        /* bit 30 on a TPDO: no RTR allowed, since remote frames get no answer */
        return (uint32_t)base + d->node_id + (index == LINDY_CO_OD_1400_RPDO1_COMM ? 0u : PDO_COB_NO_RTR);
    case LINDY_CO_PDO_COMM_SUB_TRANS_TYPE: return index == LINDY_CO_OD_1801_TPDO2_COMM ? d->cfg.tpdo2_every : 1u;
    case LINDY_CO_PDO_COMM_SUB_EVENT_TIMER: return index == LINDY_CO_OD_1400_RPDO1_COMM ? d->od_1400_event_timer_ms : 0u;
    case LINDY_CO_PDO_COMM_SUB_SYNC_START: return index == LINDY_CO_OD_1801_TPDO2_COMM ? tpdo2_sync_start(d) : 0u;
    default: return 0; /* inhibit time: none */
    }
}

static uint32_t pdo_map_value(uint16_t index, uint8_t sub)
{
    const uint32_t *m = index == LINDY_CO_OD_1600_RPDO1_MAP ? g_map_1600
                      : index == LINDY_CO_OD_1A00_TPDO1_MAP ? g_map_1A00 : g_map_1A01;
    return sub == 0 ? 2u : m[sub - 1];
}

static uint32_t od_value(const lindy_drive402_t *d, uint16_t index, uint8_t sub)
{
    switch (index) {
    case LINDY_CO_OD_1000_DEVICE_TYPE: return LINDY_CO_DEVICE_TYPE_402_SERVO;
    case LINDY_CO_OD_1001_ERROR_REGISTER: return d->od_1001_error_register;
    case LINDY_CO_OD_1017_HEARTBEAT_MS: return d->od_1017_heartbeat_ms;
    case LINDY_CO_OD_1018_IDENTITY: /* sub 0 count, vendor 0 (none), product "LD", revision 1, serial = node id */
        return sub == 0 ? 4u : sub == 2 ? 0x4C44u : sub == 3 ? 1u : sub == 4 ? d->node_id : 0u;
    case LINDY_CO_OD_1400_RPDO1_COMM:
    case LINDY_CO_OD_1800_TPDO1_COMM:
    case LINDY_CO_OD_1801_TPDO2_COMM: return pdo_comm_value(d, index, sub);
    case LINDY_CO_OD_1600_RPDO1_MAP:
    case LINDY_CO_OD_1A00_TPDO1_MAP:
    case LINDY_CO_OD_1A01_TPDO2_MAP: return pdo_map_value(index, sub);
    case LINDY_CO_OD_603F_ERROR_CODE: return d->od_603F_error_code;
    case LINDY_CO_OD_6040_CONTROLWORD: return d->od_6040_controlword;
    case LINDY_CO_OD_6041_STATUSWORD: return lindy_drive402_statusword(d);
    case LINDY_CO_OD_605A_QUICK_STOP_OPTION: return (uint16_t)d->od_605A_quick_stop_option;
    case LINDY_CO_OD_6060_MODES_OF_OPERATION: return (uint8_t)d->od_6060_mode;
    case LINDY_CO_OD_6061_MODES_DISPLAY: return (uint8_t)d->od_6061_mode_display;
    case LINDY_CO_OD_6064_POSITION_ACTUAL: return (uint32_t)d->od_6064_position;
    case LINDY_CO_OD_606C_VELOCITY_ACTUAL: return (uint32_t)d->od_606C_velocity;
    case LINDY_CO_OD_6071_TARGET_TORQUE: return (uint16_t)d->od_6071_target_torque;
    case LINDY_CO_OD_6072_MAX_TORQUE: return d->od_6072_max_torque;
    case LINDY_CO_OD_6076_RATED_TORQUE: return d->od_6076_rated_torque_mnm;
    case LINDY_CO_OD_6077_TORQUE_ACTUAL: return (uint16_t)d->od_6077_torque_actual;
    case LINDY_CO_OD_6502_SUPPORTED_MODES: return LINDY_CO_SUPPORTED_MODE_CST;
    default: return 0;
    }
}

/* Samples the actual-value objects 0x6064, 0x606C, 0x6077 at time t. */
static void actuals_update(lindy_drive402_t *d, int64_t t_us)
{
    double motor_rev = d->gear_ratio / TWO_PI * d->counts_per_rev;
    d->od_6064_position = wrap_i32(floor(d->q_rad * motor_rev));
    d->od_606C_velocity = sat_i32(d->qd_radps * motor_rev);
    d->od_6077_torque_actual = sat_i16(motor_torque(d, t_us) / rated_nm(d) * 1e3);
}

static uint32_t od_read(void *ctx, uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size)
{
    lindy_drive402_t *d = ctx;
    const od_entry_t *e = NULL;
    uint32_t code = od_find(index, sub, &e);
    if (code) return code;
    *value = od_value(d, index, sub);
    *size = e->size;
    return 0;
}

static uint32_t od_write_value(lindy_drive402_t *d, uint16_t index, uint32_t v)
{
    switch (index) {
    case LINDY_CO_OD_1017_HEARTBEAT_MS:
        d->od_1017_heartbeat_ms = (uint16_t)v;
        d->hb_next_us = d->now_us + (int64_t)d->od_1017_heartbeat_ms * 1000;
        return 0;
    case LINDY_CO_OD_1400_RPDO1_COMM: d->od_1400_event_timer_ms = (uint16_t)v; return 0;
    case LINDY_CO_OD_6040_CONTROLWORD: controlword_apply(d, (uint16_t)v, d->now_us); return 0;
    case LINDY_CO_OD_605A_QUICK_STOP_OPTION: {
        int16_t o = u16_to_i16((uint16_t)v);
        if (o != LINDY_CO_QS_OPT_DISABLE && o != LINDY_CO_QS_OPT_RAMP && o != LINDY_CO_QS_OPT_RAMP_STAY)
            return LINDY_CO_SDO_ABORT_VALUE_RANGE;
        d->od_605A_quick_stop_option = o;
        return 0;
    }
    case LINDY_CO_OD_6060_MODES_OF_OPERATION: {
        int8_t m = u8_to_i8((uint8_t)v);
        if (m != LINDY_CO_MODE_NONE && m != LINDY_CO_MODE_CST) return LINDY_CO_SDO_ABORT_VALUE_RANGE;
        d->od_6060_mode = m;
        d->od_6061_mode_display = m; /* mode changes are immediate in this drive */
        return 0;
    }
    case LINDY_CO_OD_6071_TARGET_TORQUE: d->od_6071_target_torque = u16_to_i16((uint16_t)v); return 0;
    case LINDY_CO_OD_6072_MAX_TORQUE: d->od_6072_max_torque = (uint16_t)v; return 0;
    case LINDY_CO_OD_6076_RATED_TORQUE:
        if (v == 0) return LINDY_CO_SDO_ABORT_VALUE_LOW;
        d->od_6076_rated_torque_mnm = v;
        return 0;
    default: return LINDY_CO_SDO_ABORT_READ_ONLY;
    }
}

static uint32_t od_write(void *ctx, uint16_t index, uint8_t sub, uint32_t value, uint8_t size)
{
    lindy_drive402_t *d = ctx;
    const od_entry_t *e = NULL;
    uint32_t code = od_find(index, sub, &e);
    if (code) return code;
    if (e->access != OD_RW) return LINDY_CO_SDO_ABORT_READ_ONLY;
    if (size != 0 && size != e->size) return LINDY_CO_SDO_ABORT_TYPE_LEN;
    if (e->size < 4) value &= (1u << (8u * e->size)) - 1u;
    return od_write_value(d, index, value);
}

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
    d->sdo_seg.active = 0;
}

/* CiA 301 "reset application": the device profile area back to defaults. */
static void reset_app(lindy_drive402_t *d)
{
    d->state = LINDY_CO_402_SWITCH_ON_DISABLED; /* through not ready to switch on (0, 1) at once */
    d->od_1001_error_register = 0;
    d->od_603F_error_code = 0;
    d->od_6040_controlword = 0;
    d->od_605A_quick_stop_option = d->cfg.quick_stop_option;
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
    d->emcy_n = 0;
}

static int cfg_ok(const lindy_drive402_cfg_t *c)
{
    return c->tpdo2_every >= 1 && c->tpdo2_every <= 240 && c->tpdo2_stagger <= 1 &&
           (c->mode_default == LINDY_CO_MODE_NONE || c->mode_default == LINDY_CO_MODE_CST) &&
           (c->quick_stop_option == LINDY_CO_QS_OPT_DISABLE || c->quick_stop_option == LINDY_CO_QS_OPT_RAMP ||
            c->quick_stop_option == LINDY_CO_QS_OPT_RAMP_STAY) &&
           isfinite(c->torque_tau_s) && c->torque_tau_s >= 0 && c->torque_tau_s < 1.0;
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
    if (f->dlc != 2 || !known) {
        d->stat.rx_malformed++;
        return -1;
    }
    if (f->data[1] != 0 && f->data[1] != d->node_id) {
        d->stat.rx_ignored++;
        return 0;
    }
    if (d->rx.nmt_ready) d->stat.rx_overwritten++;
    d->rx.nmt_cmd = cmd;
    d->rx.nmt_ready = 1;
    return 1;
}

/* SYNC latches the RPDO received before it [301 synchronous RPDO]. */
static int rx_sync(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (f->dlc > 1) {
        d->stat.rx_malformed++;
        return -1;
    }
    if (d->rx.sync_ready) d->stat.sync_overrun++;
    d->rx.sync_has_counter = f->dlc == 1;
    d->rx.sync_counter = f->dlc == 1 ? f->data[0] : 0;
    d->rx.sync_us = now_us;
    d->rx.sync_has_rpdo = d->rx.rpdo_ready;
    memcpy(d->rx.sync_rpdo, d->rx.rpdo, sizeof d->rx.sync_rpdo);
    d->rx.rpdo_ready = 0;
    d->rx.sync_ready = 1;
    return 1;
}

static int rx_rpdo(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (f->dlc != 4) {
        d->stat.rx_malformed++;
        return -1;
    }
    if (d->rx.rpdo_ready) d->stat.rx_overwritten++;
    memcpy(d->rx.rpdo, f->data, 4);
    d->rx.rpdo_ready = 1;
    d->rx.rpdo_count++;
    d->rx.rpdo_last_us = now_us;
    return 1;
}

static int rx_sdo(lindy_drive402_t *d, const lindy_co_frame_t *f)
{
    if (f->dlc != 8) {
        d->stat.rx_malformed++;
        return -1;
    }
    if (d->rx.sdo_ready) d->stat.rx_overwritten++;
    d->rx.sdo = *f;
    d->rx.sdo_ready = 1;
    return 1;
}

int lindy_drive402_rx(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (!d) return -1;
    d->stat.rx_frames++;
    if (!f || f->cob_id > LINDY_CO_COB_ID_MAX || f->dlc > 8) {
        d->stat.rx_malformed++;
        return -1;
    }
    if (f->cob_id == LINDY_CO_COB_NMT) return rx_nmt(d, f);
    if (f->cob_id == LINDY_CO_COB_SYNC) return rx_sync(d, f, now_us);
    if (f->cob_id == LINDY_CO_COB_RPDO1 + d->node_id) return rx_rpdo(d, f, now_us);
    if (f->cob_id == LINDY_CO_COB_SDO_RX + d->node_id) return rx_sdo(d, f);
    d->stat.rx_ignored++;
    return 0;
}

//---------------------------------- process stages -----------------------------

static int power_on(const lindy_drive402_t *d)
{
    return d->state == LINDY_CO_402_SWITCHED_ON || d->state == LINDY_CO_402_OPERATION_ENABLED ||
           d->state == LINDY_CO_402_QUICK_STOP_ACTIVE;
}

static void nmt_enter(lindy_drive402_t *d, uint8_t nmt)
{
    if (d->nmt == LINDY_CO_NMT_OPERATIONAL && nmt != LINDY_CO_NMT_OPERATIONAL && power_on(d))
        fault_raise(d, LINDY_CO_EMCY_COMM, LINDY_CO_ERR_REG_COMM, d->now_us);
    if (nmt == LINDY_CO_NMT_OPERATIONAL && d->nmt != LINDY_CO_NMT_OPERATIONAL) {
        d->sync_count = 0;
        d->rpdo_monitoring = 0;
        d->rpdo_missed = 0;
        d->rpdo_seen_count = d->rx.rpdo_count;
        d->rx.rpdo_ready = 0; /* data received before operational is not valid PDO data */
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

//---------------------------------- segmented SDO download ---------------------

#define SDO_SEG_LAST 0x01u   /* c: last segment */
#define SDO_SEG_TOGGLE 0x10u /* t */
#define SDO_SCS_DOWNLOAD_SEG 0x20u /* scs 1: download segment response */

static void sdo_frame(lindy_drive402_t *d, lindy_co_frame_t *f, uint8_t cmd, uint16_t index, uint8_t sub)
{
    memset(f, 0, sizeof *f);
    f->cob_id = (uint16_t)(LINDY_CO_COB_SDO_TX + d->node_id);
    f->dlc = 8;
    f->data[0] = cmd;
    put_u16(&f->data[1], index);
    f->data[3] = sub;
}

static void sdo_seg_abort(lindy_drive402_t *d, lindy_co_frame_t *f, uint32_t code)
{
    lindy_drive402_sdo_seg_t *sg = &d->sdo_seg;
    sdo_frame(d, f, LINDY_CO_SDO_CS_ABORT, sg->index, sg->sub);
    for (int i = 0; i < 4; i++) f->data[4 + i] = (uint8_t)(code >> (8 * i));
    d->stat.sdo_aborts++;
    sg->active = 0;
}

/* Initiate download without the e bit: checks the object now, so that a
 * missing or read-only object is refused before any segment is sent. */
static void sdo_seg_start(lindy_drive402_t *d, const lindy_co_frame_t *req, lindy_co_frame_t *f)
{
    lindy_drive402_sdo_seg_t *sg = &d->sdo_seg;
    memset(sg, 0, sizeof *sg);
    sg->index = get_u16(&req->data[1]);
    sg->sub = req->data[3];
    sg->size_known = (req->data[0] & LINDY_CO_SDO_BIT_SIZE) != 0;
    sg->size = (uint32_t)req->data[4] | (uint32_t)req->data[5] << 8 | (uint32_t)req->data[6] << 16 |
               (uint32_t)req->data[7] << 24;
    const od_entry_t *e = NULL;
    uint32_t code = od_find(sg->index, sg->sub, &e);
    if (!code && e->access != OD_RW) code = LINDY_CO_SDO_ABORT_READ_ONLY;
    if (!code && sg->size_known && sg->size != e->size)
        code = sg->size > e->size ? LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH : LINDY_CO_SDO_ABORT_TYPE_LEN_LOW;
    if (code) {
        sdo_seg_abort(d, f, code);
        return;
    }
    sg->active = 1;
    sdo_frame(d, f, LINDY_CO_SDO_SCS_DOWNLOAD_INIT, sg->index, sg->sub);
}

static void sdo_seg_data(lindy_drive402_t *d, const lindy_co_frame_t *req, lindy_co_frame_t *f)
{
    lindy_drive402_sdo_seg_t *sg = &d->sdo_seg;
    uint8_t cmd = req->data[0];
    uint8_t t = cmd & SDO_SEG_TOGGLE;
    if (t != sg->toggle) {
        sdo_seg_abort(d, f, LINDY_CO_SDO_ABORT_TOGGLE);
        return;
    }
    unsigned n = 7u - ((cmd >> 1) & 7u);
    if (sg->len + n > sizeof sg->buf) {
        sdo_seg_abort(d, f, LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH);
        return;
    }
    memcpy(&sg->buf[sg->len], &req->data[1], n);
    sg->len = (uint8_t)(sg->len + n);
    sg->toggle ^= SDO_SEG_TOGGLE;
    if (!(cmd & SDO_SEG_LAST)) {
        sdo_frame(d, f, (uint8_t)(SDO_SCS_DOWNLOAD_SEG | t), 0, 0);
        f->data[1] = f->data[2] = f->data[3] = 0; /* segment responses carry no multiplexer */
        return;
    }
    if (sg->size_known && sg->len != sg->size) {
        sdo_seg_abort(d, f, sg->len > sg->size ? LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH : LINDY_CO_SDO_ABORT_TYPE_LEN_LOW);
        return;
    }
    uint32_t v = 0;
    for (unsigned i = 0; i < sg->len; i++) v |= (uint32_t)sg->buf[i] << (8 * i);
    uint32_t code = od_write(d, sg->index, sg->sub, v, sg->len);
    if (code) {
        sdo_seg_abort(d, f, code);
        return;
    }
    sg->active = 0;
    sdo_frame(d, f, (uint8_t)(SDO_SCS_DOWNLOAD_SEG | t), 0, 0);
    f->data[1] = f->data[2] = f->data[3] = 0;
}

/* Handles the segmented-download requests; returns 0 for any other request,
 * which the expedited server then answers (and which ends a transfer). */
static int sdo_seg_handle(lindy_drive402_t *d, const lindy_co_frame_t *req, tx_t *tx)
{
    uint8_t cs = req->data[0] & LINDY_CO_SDO_CS_MASK;
    int initiate_seg = cs == LINDY_CO_SDO_CCS_DOWNLOAD_INIT && !(req->data[0] & LINDY_CO_SDO_BIT_EXPEDITED);
    int segment = cs == LINDY_CO_SDO_CCS_DOWNLOAD_SEG && d->sdo_seg.active;
    if (cs == LINDY_CO_SDO_CS_ABORT) d->sdo_seg.active = 0;
    if (!initiate_seg && !segment) {
        d->sdo_seg.active = 0;
        return 0;
    }
    lindy_co_frame_t *f = tx_next(tx);
    lindy_co_frame_t scratch;
    if (!f) f = &scratch; /* the transfer state still advances; the master times out */
    if (initiate_seg) sdo_seg_start(d, req, f);
    else sdo_seg_data(d, req, f);
    return 1;
}

static void stage_sdo(lindy_drive402_t *d, tx_t *tx)
{
    if (!d->rx.sdo_ready) return;
    d->rx.sdo_ready = 0;
    if (d->nmt != LINDY_CO_NMT_PRE_OPERATIONAL && d->nmt != LINDY_CO_NMT_OPERATIONAL) {
        d->stat.rx_not_allowed++;
        return;
    }
    actuals_update(d, d->now_us);
    if (sdo_seg_handle(d, &d->rx.sdo, tx)) return;
    const lindy_co_sdo_od_t od = { od_read, od_write, d };
    lindy_co_frame_t resp;
    uint32_t abort_code = 0;
    int r = lindy_co_sdo_server_handle(&d->rx.sdo, d->node_id, &od, &resp, &abort_code);
    if (abort_code) d->stat.sdo_aborts++;
    if (r != 1) return;
    lindy_co_frame_t *f = tx_next(tx);
    if (f) *f = resp;
}

static void rpdo_timeout(lindy_drive402_t *d, int64_t t_us)
{
    if (d->rpdo_timeout_latched) return;
    d->rpdo_timeout_latched = 1;
    d->stat.rpdo_timeouts++;
    fault_raise(d, LINDY_CO_EMCY_RPDO_TIMEOUT, LINDY_CO_ERR_REG_COMM, t_us);
}

/* Monitoring starts with the first RPDO in operational; a new RPDO re-arms it. */
static void rpdo_watch(lindy_drive402_t *d)
{
    if (d->rx.rpdo_count == d->rpdo_seen_count) return;
    d->rpdo_seen_count = d->rx.rpdo_count;
    if (d->nmt != LINDY_CO_NMT_OPERATIONAL) return;
    d->rpdo_monitoring = 1;
    if (d->state != LINDY_CO_402_FAULT && d->state != LINDY_CO_402_FAULT_REACTION_ACTIVE)
        d->rpdo_timeout_latched = 0;
}

/* Only an RPDO received before this SYNC counts for it: one received after
 * it belongs to the next cycle, even when both arrive before process(). */
static void sync_rpdo(lindy_drive402_t *d, int64_t t_us)
{
    if (d->rx.sync_has_rpdo) {
        d->rpdo_monitoring = 1;
        d->rpdo_missed = 0;
        d->od_6071_target_torque = u16_to_i16(get_u16(&d->rx.sync_rpdo[2]));
        controlword_apply(d, get_u16(&d->rx.sync_rpdo[0]), t_us);
        return;
    }
    if (!d->rpdo_monitoring) return;
    if (d->rpdo_missed < 255) d->rpdo_missed++;
    if (d->cfg.rpdo_timeout_syncs && d->rpdo_missed >= d->cfg.rpdo_timeout_syncs) rpdo_timeout(d, t_us);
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
    return (c + n - tpdo2_sync_start(d) % n) % n == 0;
}

static void stage_sync(lindy_drive402_t *d, tx_t *tx)
{
    if (!d->rx.sync_ready) return;
    d->rx.sync_ready = 0;
    if (d->nmt != LINDY_CO_NMT_OPERATIONAL) {
        if (d->rx.sync_has_rpdo) d->stat.rx_not_allowed++;
        return;
    }
    int64_t t = d->rx.sync_us;
    d->sync_count++;
    d->stat.syncs++;
    sync_rpdo(d, t);
    state_auto(d, t);
    actuals_update(d, t); /* the sample this SYNC reports: torque before the new set-point */
    seg_restart(d, t, d->state == LINDY_CO_402_OPERATION_ENABLED ? target_nm(d) : 0.0);
    tpdo_send(d, tx, LINDY_CO_COB_TPDO1, lindy_drive402_statusword(d), 2, (uint32_t)d->od_6064_position, 4);
    if (tpdo2_due(d))
        tpdo_send(d, tx, LINDY_CO_COB_TPDO2, (uint32_t)d->od_606C_velocity, 4, (uint16_t)d->od_6077_torque_actual, 2);
}

/* nmt_changed: the NMT state changed in this call without a boot-up message,
 * which is itself the announcement of its state. */
static void stage_timers(lindy_drive402_t *d, tx_t *tx, int nmt_changed)
{
    rpdo_watch(d);
    if (d->nmt == LINDY_CO_NMT_OPERATIONAL && d->rpdo_monitoring && d->od_1400_event_timer_ms &&
        d->now_us - d->rx.rpdo_last_us > (int64_t)d->od_1400_event_timer_ms * 1000)
        rpdo_timeout(d, d->now_us);
    state_auto(d, d->now_us);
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

static void stage_emcy(lindy_drive402_t *d, tx_t *tx)
{
    int allowed = d->nmt == LINDY_CO_NMT_PRE_OPERATIONAL || d->nmt == LINDY_CO_NMT_OPERATIONAL;
    for (int i = 0; i < d->emcy_n; i++) {
        if (!allowed) {
            d->stat.tx_dropped++;
            continue;
        }
        lindy_co_frame_t *f = tx_next(tx);
        if (f) *f = d->emcy_q[i];
    }
    d->emcy_n = 0;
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
    stage_sdo(d, &tx);
    stage_sync(d, &tx);
    stage_timers(d, &tx, !booting && d->nmt != nmt_before);
    stage_emcy(d, &tx);
    *n_out = tx.n;
    return 0;
}

int lindy_drive402_inject_fault(lindy_drive402_t *d, uint16_t code, int64_t now_us)
{
    if (!d || code == LINDY_CO_EMCY_NO_ERROR) return -1;
    if (d->state == LINDY_CO_402_FAULT || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE) return 1;
    static const uint8_t class_bits[16] = { [2] = LINDY_CO_ERR_REG_CURRENT, [3] = LINDY_CO_ERR_REG_VOLTAGE,
                                            [4] = LINDY_CO_ERR_REG_TEMPERATURE, [8] = LINDY_CO_ERR_REG_COMM };
    fault_raise(d, code, class_bits[code >> 12], now_us);
    d->stat.faults_injected++;
    return 0;
}

double lindy_drive402_torque_nm(const lindy_drive402_t *d, int64_t now_us)
{
    if (!d) return 0.0;
    return motor_torque(d, now_us) * d->gear_ratio;
}
