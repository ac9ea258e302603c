/* CiA 402 state decoding and the master's controlword choice (co_402.h). */
#include "canopen/co_402.h"

#include <stddef.h>

static int sw_is(uint16_t sw, uint16_t mask, uint16_t value) { return (sw & mask) == value; }

lindy_co_402_state_t lindy_co_402_state(uint16_t sw)
{
    const uint16_t s = LINDY_CO_SW_STATE_MASK_SHORT, l = LINDY_CO_SW_STATE_MASK_LONG;
    if (sw_is(sw, s, LINDY_CO_SW_STATE_FAULT_REACTION)) return LINDY_CO_402_FAULT_REACTION_ACTIVE;
    if (sw_is(sw, s, LINDY_CO_SW_STATE_FAULT)) return LINDY_CO_402_FAULT;
    if (sw_is(sw, s, LINDY_CO_SW_STATE_SWITCH_ON_DISABLED)) return LINDY_CO_402_SWITCH_ON_DISABLED;
    if (sw_is(sw, l, LINDY_CO_SW_STATE_READY_TO_SWITCH_ON)) return LINDY_CO_402_READY_TO_SWITCH_ON;
    if (sw_is(sw, l, LINDY_CO_SW_STATE_SWITCHED_ON)) return LINDY_CO_402_SWITCHED_ON;
    if (sw_is(sw, l, LINDY_CO_SW_STATE_OPERATION_ENABLED)) return LINDY_CO_402_OPERATION_ENABLED;
    if (sw_is(sw, l, LINDY_CO_SW_STATE_QUICK_STOP_ACTIVE)) return LINDY_CO_402_QUICK_STOP_ACTIVE;
    return LINDY_CO_402_NOT_READY;
}

const char *lindy_co_402_state_name(lindy_co_402_state_t s)
{
    switch (s) {
    case LINDY_CO_402_NOT_READY: return "not ready to switch on";
    case LINDY_CO_402_SWITCH_ON_DISABLED: return "switch on disabled";
    case LINDY_CO_402_READY_TO_SWITCH_ON: return "ready to switch on";
    case LINDY_CO_402_SWITCHED_ON: return "switched on";
    case LINDY_CO_402_OPERATION_ENABLED: return "operation enabled";
    case LINDY_CO_402_QUICK_STOP_ACTIVE: return "quick stop active";
    case LINDY_CO_402_FAULT_REACTION_ACTIVE: return "fault reaction active";
    case LINDY_CO_402_FAULT: return "fault";
    default: return "?";
    }
}

const char *lindy_co_step_name(lindy_co_step_t step)
{
    switch (step) {
    case LINDY_CO_STEP_NONE: return "no statusword";
    case LINDY_CO_STEP_FAULT_RESET: return "fault reset";
    case LINDY_CO_STEP_DISABLE_VOLTAGE: return "disable voltage";
    case LINDY_CO_STEP_SHUTDOWN: return "shutdown";
    case LINDY_CO_STEP_SWITCH_ON: return "switch on";
    case LINDY_CO_STEP_ENABLE_OPERATION: return "enable operation";
    case LINDY_CO_STEP_ENABLED: return "enabled";
    case LINDY_CO_STEP_DISABLE: return "disable";
    case LINDY_CO_STEP_QUICK_STOP: return "quick stop";
    case LINDY_CO_STEP_STOPPED: return "stopped";
    default: return "?";
    }
}

lindy_co_step_t lindy_co_402_enable_cw(lindy_co_402_state_t s, uint16_t cw_prev, uint16_t *cw)
{
    uint16_t dummy = 0;
    if (!cw) cw = &dummy;
    switch (s) {
    case LINDY_CO_402_FAULT:
        *cw = (cw_prev & LINDY_CO_CW_FAULT_RESET) ? LINDY_CO_CW_CMD_DISABLE_VOLTAGE : LINDY_CO_CW_CMD_FAULT_RESET;
        return LINDY_CO_STEP_FAULT_RESET;
    case LINDY_CO_402_FAULT_REACTION_ACTIVE: /* bit 7 low, so the reset edge is ready when Fault is reached */
        *cw = LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_FAULT_RESET;
    case LINDY_CO_402_QUICK_STOP_ACTIVE: /* transition 12; shutdown would be ignored here */
        *cw = LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_DISABLE_VOLTAGE;
    case LINDY_CO_402_READY_TO_SWITCH_ON:
        *cw = LINDY_CO_CW_CMD_SWITCH_ON;
        return LINDY_CO_STEP_SWITCH_ON;
    case LINDY_CO_402_SWITCHED_ON:
        *cw = LINDY_CO_CW_CMD_ENABLE_OPERATION;
        return LINDY_CO_STEP_ENABLE_OPERATION;
    case LINDY_CO_402_OPERATION_ENABLED:
        *cw = LINDY_CO_CW_CMD_ENABLE_OPERATION;
        return LINDY_CO_STEP_ENABLED;
    case LINDY_CO_402_NOT_READY:
    case LINDY_CO_402_SWITCH_ON_DISABLED:
    default:
        *cw = LINDY_CO_CW_CMD_SHUTDOWN;
        return LINDY_CO_STEP_SHUTDOWN;
    }
}

/* Power off by the shutdown command: operation enabled and switched on go
 * to ready to switch on, where the power stage is off and the drive stays. */
static lindy_co_step_t disable_plain(lindy_co_402_state_t s, uint16_t *cw)
{
    switch (s) {
    case LINDY_CO_402_OPERATION_ENABLED:
    case LINDY_CO_402_SWITCHED_ON:
        *cw = LINDY_CO_CW_CMD_SHUTDOWN;
        return LINDY_CO_STEP_DISABLE;
    case LINDY_CO_402_READY_TO_SWITCH_ON:
        *cw = LINDY_CO_CW_CMD_SHUTDOWN;
        return LINDY_CO_STEP_STOPPED;
    case LINDY_CO_402_QUICK_STOP_ACTIVE:
    case LINDY_CO_402_FAULT_REACTION_ACTIVE:
        *cw = LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_DISABLE;
    default: /* not ready, switch on disabled, fault: already without power; 0 keeps them there */
        *cw = LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_STOPPED;
    }
}

static lindy_co_step_t disable_quick(lindy_co_402_state_t s, int hold, uint16_t *cw)
{
    switch (s) {
    case LINDY_CO_402_OPERATION_ENABLED:
    case LINDY_CO_402_SWITCHED_ON:
    case LINDY_CO_402_READY_TO_SWITCH_ON:
        *cw = LINDY_CO_CW_CMD_QUICK_STOP;
        return LINDY_CO_STEP_QUICK_STOP;
    case LINDY_CO_402_QUICK_STOP_ACTIVE:
        *cw = hold ? LINDY_CO_CW_CMD_QUICK_STOP : LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_QUICK_STOP;
    case LINDY_CO_402_FAULT_REACTION_ACTIVE:
        *cw = LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_QUICK_STOP;
    default:
        *cw = LINDY_CO_CW_CMD_DISABLE_VOLTAGE;
        return LINDY_CO_STEP_STOPPED;
    }
}

lindy_co_step_t lindy_co_402_disable_cw(lindy_co_402_state_t s, int quick_stop, int hold_quick_stop, uint16_t *cw)
{
    uint16_t dummy = 0;
    if (!cw) cw = &dummy;
    return quick_stop ? disable_quick(s, hold_quick_stop, cw) : disable_plain(s, cw);
}
