/* The CiA 402 power drive system as a master sees it: the state a
 * statusword codes [402 "state coding"] and the controlword that moves a
 * drive one step toward operation enabled [402 "command coding"].
 *
 * Kept apart from the master (co_master.h) because both directions of the
 * DS402 handshake are pure functions of the last statusword and the last
 * controlword: no time, no frames, testable on their own, and the same
 * table serves boot-time enabling and any later re-enabling.
 */
#ifndef LINDY_CO_402_H
#define LINDY_CO_402_H

#include <stdint.h>

#include "canopen/co_defs.h"

/** Where a drive is on its way to operation enabled (or back): the step
 *  names the command the master is sending, so that a timeout can say which
 *  transition did not happen. */
typedef enum {
    LINDY_CO_STEP_NONE = 0,          /**< no statusword yet */
    LINDY_CO_STEP_FAULT_RESET,       /**< fault / fault reaction: fault reset (rising edge of bit 7) */
    LINDY_CO_STEP_DISABLE_VOLTAGE,   /**< quick stop active: disable voltage, to switch on disabled */
    LINDY_CO_STEP_SHUTDOWN,          /**< switch on disabled (or not ready): shutdown, to ready to switch on */
    LINDY_CO_STEP_SWITCH_ON,         /**< ready to switch on: switch on, to switched on */
    LINDY_CO_STEP_ENABLE_OPERATION,  /**< switched on: enable operation */
    LINDY_CO_STEP_ENABLED,           /**< operation enabled: nothing left to do */
    LINDY_CO_STEP_DISABLE,           /**< shutdown sequence: shutdown command, to ready to switch on */
    LINDY_CO_STEP_QUICK_STOP,        /**< shutdown sequence: quick stop, to switch on disabled */
    LINDY_CO_STEP_STOPPED            /**< shutdown sequence: power stage off, nothing left to do */
} lindy_co_step_t;

/** The state a statusword codes; LINDY_CO_402_NOT_READY for any pattern
 *  the state coding table does not define. */
lindy_co_402_state_t lindy_co_402_state(uint16_t statusword);

/** Short name of a state ("operation enabled", ...); "?" when out of range. */
const char *lindy_co_402_state_name(lindy_co_402_state_t s);

/** Short name of a step ("switch on", "fault reset", ...); "?" when out of range. */
const char *lindy_co_step_name(lindy_co_step_t step);

/** The controlword that moves a drive in state s one transition toward
 *  operation enabled, and the step it is. cw_prev is the controlword sent
 *  last: fault reset acts on the 0 -> 1 edge of bit 7, so in fault the
 *  result alternates between 0x0080 and 0x0000 until the drive leaves it.
 *  A drive that has no transition of its own to offer (not ready, fault
 *  reaction active) gets the harmless command of the next step. */
lindy_co_step_t lindy_co_402_enable_cw(lindy_co_402_state_t s, uint16_t cw_prev, uint16_t *cw);

/** The controlword that takes a drive in state s toward a power-off state:
 *  with quick_stop 0 toward ready to switch on (shutdown command, transition
 *  8 / 6 / 2), with quick_stop 1 through quick stop active to switch on
 *  disabled (transitions 11, 12; 7, 10 when not enabled). A drive already in
 *  switch on disabled, in fault, or (without quick stop) in ready to switch
 *  on is done: LINDY_CO_STEP_STOPPED, and the command keeps it there.
 *  hold_quick_stop 1 keeps a drive in quick stop active on the quick stop
 *  command (its own ramp), 0 sends disable voltage to end it. */
lindy_co_step_t lindy_co_402_disable_cw(lindy_co_402_state_t s, int quick_stop, int hold_quick_stop, uint16_t *cw);

#endif /* LINDY_CO_402_H */
