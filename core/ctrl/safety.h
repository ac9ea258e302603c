/* The controller's safety state machine, limits and watchdogs.
 *
 * States (DESIGN §5 final_state):
 *   BOOT      the drives are being booted and configured (the app's master)
 *   INIT      booted, power stages being enabled
 *   READY     enabled and holding position, no motion
 *   RUN       following the trajectory
 *   STOPPING  a controlled stop: the reference freezes at the estimated pose
 *             and the control law brakes onto it, for stop_s at most
 *   SAFE      the power stages are disabled (safe torque off); reached from
 *             STOPPING, or at once when the drives cannot be commanded
 *   FAULT     the stop could not be confirmed: the drives did not report
 *             torque off within sto_timeout_s. Always a bug or a dead bus.
 * A fault is latched: its first cause, time and detail stay until
 * lindy_sm_reset(), which is only accepted in SAFE or FAULT and returns to
 * BOOT. Later causes are counted but do not replace the first one.
 *
 * Watchdogs, fed once per cycle through lindy_sm_input_t:
 *   drives      a fault event of the CiA 402 master (stale TPDOs beyond its
 *               own N, heartbeat loss, EMCY, DS402 fault): stop at once,
 *               torque off (the drive is already reacting; braking through it
 *               is not trusted)
 *   camera      a cycle without a frame, or a frame without any contour,
 *               counts a camera miss. camera_miss_max misses in a row degrade
 *               the state to encoder-only (the observer keeps running on the
 *               encoder rows) for at most degraded_max_s, then a controlled
 *               stop. Any good frame ends the degraded period.
 *   observer    its divergence flag: controlled stop
 *   deadline    in CiA 402 CST each drive applies the set-point latched at a
 *               SYNC until the next SYNC, and stops by itself when no RPDO
 *               has come for its RPDO event timer (0x1400:05). Two ages are
 *               fed each cycle: sync_gap_us, how long the last set-point was
 *               applied (SYNC to SYNC), and setpoint_age_us, the time since
 *               the previous RPDOs when this cycle's go out (what the
 *               drives' timer watches).
 *               setpoint_age_us >= setpoint_age_max_s (that timer) is a
 *               stall the drives have already reacted to: torque off at
 *               once, as for a drive fault (cause deadline, detail the ms).
 *               A cycle is late when sync_gap_us > late_gap_s: it costs
 *               tracking, not safety, and is counted. What lateness adds is
 *               delay the law does not compensate, sync_gap_us - period_s
 *               per cycle; the loop (omega 60 rad/s, zeta 1) has a delay
 *               margin of about 10 ms, so a mean extra delay of
 *               lateness_allow_s (half a period) is tolerated for ever,
 *               and more only for a while: a leaky bucket gains the extra
 *               delay of every cycle and loses lateness_allow_s per cycle,
 *               and above lateness_budget_s the host cannot hold the
 *               cycle: controlled stop (cause lateness, detail the late
 *               cycles counted so far). Both rules are checked in READY and
 *               RUN only: while no drive produces torque a late cycle is
 *               counted, never a stop.
 *   non-finite  a NaN or Inf anywhere in the cycle's numbers: controlled
 *               stop on the last finite estimate
 *   limits      measured joint torque above torque_limit_nm by more than
 *               torque_margin; pose estimate outside the workspace box
 *               widened by workspace_margin_m; tracking error above
 *               track_err_max_m or track_err_max_rad: controlled stop
 * The reaction is bounded: stop_s of braking (<= 10 ms with the defaults,
 * minus one cycle for the disable to take effect), then disable operation.
 *
 * Time is passed in (µs); nothing allocates; the struct is the whole state.
 */
#ifndef LINDY_CTRL_SAFETY_H
#define LINDY_CTRL_SAFETY_H

#include <stdint.h>

#include "lindy_types.h"
#include "robot/model.h"


typedef enum {
    LINDY_SM_BOOT = 0,
    LINDY_SM_INIT,
    LINDY_SM_READY,
    LINDY_SM_RUN,
    LINDY_SM_STOPPING,
    LINDY_SM_SAFE,
    LINDY_SM_FAULT
} lindy_sm_state_t;

typedef enum {
    LINDY_CAUSE_NONE = 0,
    LINDY_CAUSE_DRIVE,          /**< the drive master raised a fault event */
    LINDY_CAUSE_BOOT,           /**< boot or enable did not complete */
    LINDY_CAUSE_CAMERA,         /**< encoder-only for longer than degraded_max_s */
    LINDY_CAUSE_OBSERVER,       /**< the observer's divergence flag */
    LINDY_CAUSE_DEADLINE,       /**< a set-point held for the drives' RPDO timer (a stall) */
    LINDY_CAUSE_NONFINITE,      /**< NaN or Inf in the cycle */
    LINDY_CAUSE_TORQUE,         /**< measured torque over the limit */
    LINDY_CAUSE_WORKSPACE,      /**< estimate outside the workspace */
    LINDY_CAUSE_TRACKING,       /**< tracking error over its bound */
    LINDY_CAUSE_STOP_TIMEOUT,   /**< torque off not confirmed in time */
    LINDY_CAUSE_OPERATOR,       /**< stop requested from outside */
    LINDY_CAUSE_LATENESS,       /**< late cycles sustained beyond the bucket (see deadline) */
    LINDY_CAUSE_COUNT
} lindy_sm_cause_t;

/** What the app does with the drives and the control law this cycle. */
typedef enum {
    LINDY_ACT_NONE = 0,     /**< BOOT/INIT: no torque commands yet */
    LINDY_ACT_HOLD,         /**< READY: control law on the hold reference */
    LINDY_ACT_TRACK,        /**< RUN: control law on the trajectory */
    LINDY_ACT_BRAKE,        /**< STOPPING: control law on the frozen pose, zero velocity */
    LINDY_ACT_TORQUE_OFF    /**< SAFE/FAULT: disable operation, zero torque */
} lindy_sm_action_t;

typedef struct {
    lindy_real_t torque_limit_nm[LINDY_NQ_MAX]; /**< joint side, > 0; past the four-axis robots' four, 0: no motor */
    lindy_real_t torque_margin;       /**< relative, >= 0 (0.05) */
    lindy_real_t work_min[4], work_max[4]; /**< pose box [E, theta] */
    lindy_real_t workspace_margin_m;  /**< >= 0 (0.02); theta gets margin / 0.1 m rad */
    lindy_real_t track_err_max_m;     /**< > 0 (0.02) */
    lindy_real_t track_err_max_rad;   /**< > 0 (0.2) */
    int camera_miss_max;              /**< >= 1 (8: two rounds of the four legs) */
    lindy_real_t degraded_max_s;      /**< > 0 (0.2) */
    lindy_real_t setpoint_age_max_s;  /**< > late_gap_s, <= 1 (0.008: the drives' RPDO event timer) */
    lindy_real_t late_gap_s;          /**< > 0 (0.0025: a period and a quarter) */
    lindy_real_t period_s;            /**< > 0 (0.002): the nominal SYNC interval */
    lindy_real_t lateness_allow_s;    /**< [0, period_s] (0.001): mean extra delay tolerated for ever */
    lindy_real_t lateness_budget_s;   /**< (0, 1] (0.025): extra delay beyond it that stops */
    lindy_real_t stop_s;              /**< (0, 0.1] (0.006) */
    lindy_real_t sto_timeout_s;       /**< > 0 (0.02): torque off confirmed within */
} lindy_sm_opts_t;

/** One cycle's observations. */
typedef struct {
    int64_t t_us;
    int drive_fault;          /**< 1: the master raised a fault this cycle */
    int drive_node;           /**< its node, for the record (0 if none) */
    int drives_enabled;       /**< 1: every drive reports operation enabled */
    int drives_off;           /**< 1: every drive reports torque off (or fault) */
    int camera_ok;            /**< 1: a frame with at least one contour */
    int observer_diverged;
    int64_t sync_gap_us;      /**< since the previous SYNC: how long the last set-point was applied; 0 unknown */
    int64_t setpoint_age_us;  /**< since the previous RPDOs, as this cycle's go out; 0 unknown */
    int nonfinite;            /**< 1: a NaN or Inf was seen */
    lindy_real_t tau_meas_nm[LINDY_NQ_MAX];
    lindy_real_t pose[4];     /**< estimate */
    lindy_real_t track_err_m, track_err_rad;
    int have_pose;            /**< 0 until the observer has an estimate */
} lindy_sm_input_t;

typedef struct {
    lindy_sm_cause_t cause;
    int64_t t_us;             /**< detection time */
    int detail;               /**< node, leg or motor index, 0 when none */
    int64_t reaction_us;      /**< detection to torque off confirmed, -1 until then */
} lindy_sm_fault_t;

typedef struct {
    lindy_sm_opts_t o;
    lindy_sm_state_t state;
    lindy_sm_fault_t fault;       /**< the latched first fault */
    long causes[LINDY_CAUSE_COUNT];
    int camera_misses;
    int64_t late_level_us;        /**< the lateness bucket (see deadline above) */
    int64_t late_level_max_us;    /**< its highest level, in every state */
    long late_cycles;             /**< cycles with sync_gap_us > late_gap_s, in every state */
    int64_t sync_gap_max_us;      /**< the longest sync_gap_us seen, in every state */
    int64_t setpoint_age_max_us;  /**< the longest setpoint_age_us seen, in every state */
    int degraded;                 /**< 1: encoder-only state */
    int64_t degraded_since_us;
    int64_t stop_since_us;        /**< STOPPING or torque-off request start */
    int64_t off_requested_us;     /**< when torque off was first commanded, -1 before */
    lindy_real_t frozen_pose[4];  /**< STOPPING reference */
    long cycles;
} lindy_sm_t;

void lindy_sm_defaults(lindy_sm_opts_t *o);
int lindy_sm_check_opts(const lindy_sm_opts_t *o);
/** LINDY_ERR_ARG on NULL or bad options. Starts in BOOT. */
int lindy_sm_init(lindy_sm_t *sm, const lindy_sm_opts_t *o);

/** BOOT -> INIT when the master has booted and configured every drive. */
int lindy_sm_booted(lindy_sm_t *sm, int64_t t_us);
/** RUN from READY (the trajectory starts); LINDY_ERR_ARG in any other state. */
int lindy_sm_start(lindy_sm_t *sm, int64_t t_us);
/** RUN -> READY (the trajectory is over; hold). */
int lindy_sm_finish(lindy_sm_t *sm, int64_t t_us);
/** A fault from outside the cycle (boot timeout, operator stop). */
void lindy_sm_raise(lindy_sm_t *sm, lindy_sm_cause_t cause, int detail, int64_t t_us);
/** SAFE or FAULT -> BOOT, clearing the latched fault; LINDY_ERR_ARG elsewhere. */
int lindy_sm_reset(lindy_sm_t *sm);

/** One cycle: watchdogs, limits and transitions; returns the action. */
lindy_sm_action_t lindy_sm_step(lindy_sm_t *sm, const lindy_sm_input_t *in);

const char *lindy_sm_state_name(lindy_sm_state_t s);
const char *lindy_sm_cause_name(lindy_sm_cause_t c);

#endif /* LINDY_CTRL_SAFETY_H */
