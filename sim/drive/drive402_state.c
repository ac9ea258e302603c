/* The power drive system of the emulated drive: the CiA 402 state machine
 * the controlword drives, the torque it lets the motor produce (lag, limits,
 * scaling, the quick stop ramp) with the actual values sampled from it, and
 * the faults with their EMCYs. One file, because these are one mechanism:
 * every state change moves the torque (continuous between the
 * torque-producing states, off in the others), a quick stop or fault
 * reaction ends when the torque has reached zero, and a fault is a state
 * change; apart, the torque segment would be written from two places. */
#include "drive/drive402.h"

#include <math.h>
#include <string.h>

#include "canopen/co_402.h"
#include "drive/drive402_internal.h"

#define TWO_PI 6.283185307179586
#define STOPPED_PERMILLE 1.0 /* quick stop / fault reaction done below this |torque| */

//---------------------------------- number helpers -----------------------------

static int32_t u32_to_i32(uint32_t u)
{
    return u <= 0x7FFFFFFFu ? (int32_t)u : (int32_t)(-(int64_t)(0xFFFFFFFFu - u) - 1);
}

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

/* Motor-side torque of the quick stop ramp at t: linear to zero with the slope 0x6087. */
static double qs_eval(const lindy_drive402_t *d, int64_t t_us)
{
    const double dt = t_us > d->qs_t0_us ? (double)(t_us - d->qs_t0_us) * 1e-6 : 0.0;
    const double mag = fabs(d->qs_tau0_nm) - (double)d->od_6087_torque_slope * 1e-3 * rated_nm(d) * dt;
    return mag > 0 ? copysign(mag, d->qs_tau0_nm) : 0.0;
}

static double motor_torque(const lindy_drive402_t *d, int64_t t_us)
{
    if (d->state == LINDY_CO_402_QUICK_STOP_ACTIVE) return qs_eval(d, t_us);
    return torque_state(d) ? seg_eval(d, t_us) : 0.0;
}

/* Starts a new lag segment at t from the torque the motor has then. */
void lindy_d402_seg_restart(lindy_drive402_t *d, int64_t t_us, double target_nm)
{
    d->seg_tau0_nm = motor_torque(d, t_us);
    d->seg_t0_us = t_us;
    d->seg_target_nm = target_nm;
}

/* The clipped set-point of 0x6071, motor side. */
double lindy_d402_target_nm(lindy_drive402_t *d)
{
    double pm = d->od_6071_target_torque, lim = d->od_6072_max_torque;
    double clipped = clampd(pm, -lim, lim) * rated_nm(d) * 1e-3;
    double out = clampd(clipped, -d->peak_nm, d->peak_nm);
    d->limit_active = pm > lim || pm < -lim || out != clipped;
    return out;
}

//---------------------------------- actual values ------------------------------

/* Samples the actual-value objects 0x6064, 0x606C, 0x6077 at time t. */
void lindy_d402_actuals_update(lindy_drive402_t *d, int64_t t_us)
{
    double motor_rev = d->gear_ratio / TWO_PI * d->counts_per_rev;
    d->od_6064_position = wrap_i32(floor(d->q_rad * motor_rev));
    d->od_606C_velocity = sat_i32(d->qd_radps * motor_rev);
    d->od_6077_torque_actual = sat_i16(motor_torque(d, t_us) / rated_nm(d) * 1e3);
}

//---------------------------------- EMCY and faults ----------------------------

void lindy_d402_emcy_queue(lindy_drive402_t *d, uint16_t code)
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
    if (s == LINDY_CO_402_QUICK_STOP_ACTIVE) {
        d->qs_t0_us = t_us;
        d->qs_tau0_nm = d->seg_tau0_nm;
    }
    if (s != LINDY_CO_402_OPERATION_ENABLED) d->limit_active = 0;
}

void lindy_d402_fault_raise(lindy_drive402_t *d, uint16_t code, uint8_t err_reg_bits, int64_t t_us)
{
    if (d->state == LINDY_CO_402_FAULT || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE) return;
    d->od_603F_error_code = code;
    d->od_1001_error_register |= (uint8_t)(LINDY_CO_ERR_REG_GENERIC | err_reg_bits);
    lindy_d402_emcy_queue(d, code);
    set_state(d, LINDY_CO_402_FAULT_REACTION_ACTIVE, t_us);
}

static void fault_clear(lindy_drive402_t *d)
{
    d->od_603F_error_code = 0;
    d->od_1001_error_register = 0;
    d->rpdo_timeout_latched = 0;
    d->rpdo_missed = 0;
    d->comm_errors = 0;
    lindy_d402_emcy_queue(d, LINDY_CO_EMCY_NO_ERROR);
}

void lindy_d402_stage_emcy(lindy_drive402_t *d, tx_t *tx)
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
void lindy_d402_controlword_apply(lindy_drive402_t *d, uint16_t cw, int64_t t_us)
{
    cmd_t c = cw_decode(cw, d->od_6040_controlword);
    d->od_6040_controlword = cw;
    lindy_co_402_state_t next = state_next(d, c);
    if (d->state == LINDY_CO_402_FAULT && next != LINDY_CO_402_FAULT) fault_clear(d);
    set_state(d, next, t_us);
}

/* The abort connection options 2 and 3 (0x6007): the command as if a
 * controlword had carried it, so that the same transitions apply (9 or 12
 * for disable voltage, 11 for quick stop, 7 and 10 from the states below). */
void lindy_d402_command_disable_voltage(lindy_drive402_t *d, int64_t t_us)
{
    set_state(d, state_next(d, CMD_DISABLE_VOLTAGE), t_us);
}

void lindy_d402_command_quick_stop(lindy_drive402_t *d, int64_t t_us)
{
    set_state(d, state_next(d, CMD_QUICK_STOP), t_us);
}

/* Automatic transitions: the end of a quick stop or of a fault reaction. A
 * quick stop outlives the instant it began, so that the statusword sampled
 * then (the TPDO1 of the SYNC that latched it) reports it even from zero
 * torque. */
void lindy_d402_state_auto(lindy_drive402_t *d, int64_t t_us)
{
    int stopping = d->state == LINDY_CO_402_QUICK_STOP_ACTIVE || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE;
    if (!stopping || fabs(motor_torque(d, t_us)) > STOPPED_PERMILLE * 1e-3 * rated_nm(d)) return;
    if (d->state == LINDY_CO_402_QUICK_STOP_ACTIVE && t_us <= d->qs_t0_us) return;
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

int lindy_drive402_inject_fault(lindy_drive402_t *d, uint16_t code, int64_t now_us)
{
    if (!d || code == LINDY_CO_EMCY_NO_ERROR) return -1;
    if (d->state == LINDY_CO_402_FAULT || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE) return 1;
    static const uint8_t class_bits[16] = { [2] = LINDY_CO_ERR_REG_CURRENT, [3] = LINDY_CO_ERR_REG_VOLTAGE,
                                            [4] = LINDY_CO_ERR_REG_TEMPERATURE, [8] = LINDY_CO_ERR_REG_COMM };
    lindy_d402_fault_raise(d, code, class_bits[code >> 12], now_us);
    d->stat.faults_injected++;
    return 0;
}

double lindy_drive402_torque_nm(const lindy_drive402_t *d, int64_t now_us)
{
    if (!d) return 0.0;
    return motor_torque(d, now_us) * d->gear_ratio;
}
