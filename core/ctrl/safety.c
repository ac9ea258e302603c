/* Safety state machine, limits and watchdogs; see safety.h. */
#include "safety.h"

#include <math.h>
#include <string.h>

#define US_PER_S LINDY_R(1e6)
#define THETA_PER_M LINDY_R(10.0) /* workspace margin on theta: 0.1 m of margin is 1 rad */

void lindy_sm_defaults(lindy_sm_opts_t *o)
{
    memset(o, 0, sizeof *o);
    for (int i = 0; i < LINDY_CTL_NQ; i++) o->torque_limit_nm[i] = LINDY_R(78.0);
    o->torque_margin = LINDY_R(0.05);
    o->work_min[0] = o->work_min[1] = LINDY_R(-0.15);
    o->work_max[0] = o->work_max[1] = LINDY_R(0.15);
    o->work_min[2] = LINDY_R(-1.02);
    o->work_max[2] = LINDY_R(-0.76);
    o->work_min[3] = LINDY_R(-0.5);
    o->work_max[3] = LINDY_R(0.5);
    o->workspace_margin_m = LINDY_R(0.02);
    o->track_err_max_m = LINDY_R(0.02);
    o->track_err_max_rad = LINDY_R(0.2);
    o->camera_miss_max = 8;
    o->degraded_max_s = LINDY_R(0.2);
    o->setpoint_age_max_s = LINDY_R(0.008);
    o->late_gap_s = LINDY_R(0.0025);
    o->period_s = (lindy_real_t)(1e-6 * LINDY_PERIOD_US);
    o->lateness_allow_s = LINDY_R(0.001);
    o->lateness_budget_s = LINDY_R(0.025);
    o->stop_s = LINDY_R(0.006);
    o->sto_timeout_s = LINDY_R(0.02);
}

static int positive(lindy_real_t v) { return isfinite(v) && v > 0; }

int lindy_sm_check_opts(const lindy_sm_opts_t *o)
{
    if (!o) return LINDY_ERR_ARG;
    /* a four-axis robot's four motors need a limit; past them (a six-legged robot's) 0 is no
     * motor, which the cycle of such a robot replaces by its law's limit (cycle_se3.c) */
    for (int i = 0; i < LINDY_NQ_MAX; i++)
        if (!(i < LINDY_CTL_NQ ? positive(o->torque_limit_nm[i]) : isfinite(o->torque_limit_nm[i]) && o->torque_limit_nm[i] >= 0))
            return LINDY_ERR_ARG;
    for (int i = 0; i < 4; i++)
        if (!isfinite(o->work_min[i]) || !isfinite(o->work_max[i]) || !(o->work_min[i] < o->work_max[i]))
            return LINDY_ERR_ARG;
    if (!(isfinite(o->torque_margin) && o->torque_margin >= 0)) return LINDY_ERR_ARG;
    if (!(isfinite(o->workspace_margin_m) && o->workspace_margin_m >= 0)) return LINDY_ERR_ARG;
    if (!positive(o->track_err_max_m) || !positive(o->track_err_max_rad) || !positive(o->degraded_max_s))
        return LINDY_ERR_ARG;
    if (o->camera_miss_max < 1) return LINDY_ERR_ARG;
    if (!positive(o->period_s) || !(isfinite(o->lateness_allow_s) && o->lateness_allow_s >= 0 && o->lateness_allow_s <= o->period_s) ||
        !positive(o->lateness_budget_s) || o->lateness_budget_s > LINDY_R(1.0))
        return LINDY_ERR_ARG;
    if (!positive(o->late_gap_s) || !(o->setpoint_age_max_s > o->late_gap_s) || o->setpoint_age_max_s > LINDY_R(1.0))
        return LINDY_ERR_ARG;
    if (!positive(o->stop_s) || o->stop_s > LINDY_R(0.1) || !positive(o->sto_timeout_s)) return LINDY_ERR_ARG;
    return LINDY_OK;
}

int lindy_sm_init(lindy_sm_t *sm, const lindy_sm_opts_t *o)
{
    if (!sm || lindy_sm_check_opts(o) != LINDY_OK) return LINDY_ERR_ARG;
    memset(sm, 0, sizeof *sm);
    sm->o = *o;
    sm->state = LINDY_SM_BOOT;
    sm->fault.reaction_us = -1;
    sm->off_requested_us = -1;
    return LINDY_OK;
}

/* The first cause is the one reported; every cause is counted. */
static void latch(lindy_sm_t *sm, lindy_sm_cause_t cause, int detail, int64_t t_us)
{
    sm->causes[cause]++;
    if (sm->fault.cause != LINDY_CAUSE_NONE) return;
    sm->fault.cause = cause;
    sm->fault.t_us = t_us;
    sm->fault.detail = detail;
    sm->fault.reaction_us = -1;
}

static void begin_stop(lindy_sm_t *sm, int64_t t_us, int brake)
{
    sm->state = LINDY_SM_STOPPING;
    /* Without braking the stop window is already over: torque off now. */
    sm->stop_since_us = brake ? t_us : t_us - (int64_t)(sm->o.stop_s * US_PER_S) - 1;
    sm->off_requested_us = -1;
}

int lindy_sm_booted(lindy_sm_t *sm, int64_t t_us)
{
    (void)t_us;
    if (!sm || sm->state != LINDY_SM_BOOT) return LINDY_ERR_ARG;
    sm->state = LINDY_SM_INIT;
    return LINDY_OK;
}

int lindy_sm_start(lindy_sm_t *sm, int64_t t_us)
{
    (void)t_us;
    if (!sm || sm->state != LINDY_SM_READY) return LINDY_ERR_ARG;
    sm->state = LINDY_SM_RUN;
    return LINDY_OK;
}

int lindy_sm_finish(lindy_sm_t *sm, int64_t t_us)
{
    (void)t_us;
    if (!sm || sm->state != LINDY_SM_RUN) return LINDY_ERR_ARG;
    sm->state = LINDY_SM_READY;
    return LINDY_OK;
}

void lindy_sm_raise(lindy_sm_t *sm, lindy_sm_cause_t cause, int detail, int64_t t_us)
{
    if (!sm || cause <= LINDY_CAUSE_NONE || cause >= LINDY_CAUSE_COUNT) return;
    latch(sm, cause, detail, t_us);
    switch (sm->state) {
    case LINDY_SM_BOOT:
        /* Nothing is enabled yet: the torque is off already. */
        sm->state = LINDY_SM_SAFE;
        if (sm->fault.reaction_us < 0) sm->fault.reaction_us = 0;
        break;
    case LINDY_SM_INIT:
        begin_stop(sm, t_us, 0);
        break;
    case LINDY_SM_READY:
    case LINDY_SM_RUN:
        begin_stop(sm, t_us, cause != LINDY_CAUSE_DRIVE && cause != LINDY_CAUSE_BOOT);
        break;
    default:
        break;
    }
}

int lindy_sm_reset(lindy_sm_t *sm)
{
    if (!sm || (sm->state != LINDY_SM_SAFE && sm->state != LINDY_SM_FAULT)) return LINDY_ERR_ARG;
    const lindy_sm_opts_t o = sm->o;
    return lindy_sm_init(sm, &o);
}

static int outside_workspace(const lindy_sm_t *sm, const lindy_real_t pose[4])
{
    for (int i = 0; i < 4; i++) {
        const lindy_real_t m = sm->o.workspace_margin_m * (i == 3 ? THETA_PER_M : LINDY_R(1.0));
        if (pose[i] < sm->o.work_min[i] - m || pose[i] > sm->o.work_max[i] + m) return 1;
    }
    return 0;
}

/* Lateness, in every state: the count, the longest intervals and the bucket of extra delay. */
static void count_lateness(lindy_sm_t *sm, const lindy_sm_input_t *in)
{
    if (in->sync_gap_us > sm->sync_gap_max_us) sm->sync_gap_max_us = in->sync_gap_us;
    if (in->setpoint_age_us > sm->setpoint_age_max_us) sm->setpoint_age_max_us = in->setpoint_age_us;
    if ((lindy_real_t)in->sync_gap_us > sm->o.late_gap_s * US_PER_S) sm->late_cycles++;
    const int64_t period_us = (int64_t)(sm->o.period_s * US_PER_S), allow_us = (int64_t)(sm->o.lateness_allow_s * US_PER_S);
    const int64_t extra_us = in->sync_gap_us > period_us ? in->sync_gap_us - period_us : 0;
    sm->late_level_us += extra_us - allow_us;
    if (sm->late_level_us < 0) sm->late_level_us = 0;
    if (sm->late_level_us > sm->late_level_max_us) sm->late_level_max_us = sm->late_level_us;
}

static int late_bucket_full(const lindy_sm_t *sm)
{
    return (lindy_real_t)sm->late_level_us > sm->o.lateness_budget_s * US_PER_S;
}

static int held_too_long(const lindy_sm_t *sm, const lindy_sm_input_t *in)
{
    return (lindy_real_t)in->setpoint_age_us >= sm->o.setpoint_age_max_s * US_PER_S;
}

/* The watchdogs and limits of a moving or holding robot; the first cause found, or NONE. */
static lindy_sm_cause_t check(lindy_sm_t *sm, const lindy_sm_input_t *in, int *detail)
{
    lindy_sm_cause_t found = LINDY_CAUSE_NONE;
    *detail = 0;
#define FOUND(c, d) do { if (found == LINDY_CAUSE_NONE) { found = (c); *detail = (d); } else sm->causes[c]++; } while (0)
    if (in->nonfinite) FOUND(LINDY_CAUSE_NONFINITE, 0);
    if (in->observer_diverged) FOUND(LINDY_CAUSE_OBSERVER, 0);
    if (late_bucket_full(sm)) FOUND(LINDY_CAUSE_LATENESS, (int)sm->late_cycles);
    if (in->camera_ok) {
        sm->camera_misses = 0;
        sm->degraded = 0;
    } else if (++sm->camera_misses >= sm->o.camera_miss_max && !sm->degraded) {
        sm->degraded = 1;
        sm->degraded_since_us = in->t_us;
    }
    if (sm->degraded && (lindy_real_t)(in->t_us - sm->degraded_since_us) > sm->o.degraded_max_s * US_PER_S)
        FOUND(LINDY_CAUSE_CAMERA, sm->camera_misses);
    for (int i = 0; i < LINDY_NQ_MAX; i++) {
        if (!(sm->o.torque_limit_nm[i] > 0)) continue; /* no motor i (lindy_sm_check_opts) */
        const lindy_real_t lim = sm->o.torque_limit_nm[i] * (LINDY_R(1.0) + sm->o.torque_margin);
        if (!(fabs(in->tau_meas_nm[i]) <= lim) && isfinite(in->tau_meas_nm[i])) FOUND(LINDY_CAUSE_TORQUE, i + 1);
    }
    if (in->have_pose && !in->nonfinite && outside_workspace(sm, in->pose)) FOUND(LINDY_CAUSE_WORKSPACE, 0);
    if (sm->state == LINDY_SM_RUN && (in->track_err_m > sm->o.track_err_max_m || in->track_err_rad > sm->o.track_err_max_rad))
        FOUND(LINDY_CAUSE_TRACKING, 0);
#undef FOUND
    return found;
}

static lindy_sm_action_t stopping(lindy_sm_t *sm, const lindy_sm_input_t *in)
{
    if ((lindy_real_t)(in->t_us - sm->stop_since_us) < sm->o.stop_s * US_PER_S) return LINDY_ACT_BRAKE;
    if (sm->off_requested_us < 0) sm->off_requested_us = in->t_us;
    if (in->drives_off) {
        sm->state = LINDY_SM_SAFE;
        if (sm->fault.reaction_us < 0) sm->fault.reaction_us = in->t_us - sm->fault.t_us;
    } else if ((lindy_real_t)(in->t_us - sm->off_requested_us) > sm->o.sto_timeout_s * US_PER_S) {
        sm->state = LINDY_SM_FAULT;
        sm->causes[LINDY_CAUSE_STOP_TIMEOUT]++;
    }
    return LINDY_ACT_TORQUE_OFF;
}

lindy_sm_action_t lindy_sm_step(lindy_sm_t *sm, const lindy_sm_input_t *in)
{
    if (!sm || !in) return LINDY_ACT_TORQUE_OFF;
    sm->cycles++;
    count_lateness(sm, in);
    const int active = sm->state == LINDY_SM_INIT || sm->state == LINDY_SM_READY || sm->state == LINDY_SM_RUN;
    if (active && in->drive_fault) {
        latch(sm, LINDY_CAUSE_DRIVE, in->drive_node, in->t_us);
        begin_stop(sm, in->t_us, 0);
    } else if ((sm->state == LINDY_SM_READY || sm->state == LINDY_SM_RUN) && held_too_long(sm, in)) {
        /* the drives' RPDO timer has stopped them: braking through them is not trusted */
        latch(sm, LINDY_CAUSE_DEADLINE, (int)(in->setpoint_age_us / 1000), in->t_us);
        begin_stop(sm, in->t_us, 0);
    }
    switch (sm->state) {
    case LINDY_SM_BOOT:
        return LINDY_ACT_NONE;
    case LINDY_SM_INIT:
        if (in->drives_enabled && in->have_pose && !in->nonfinite) {
            sm->state = LINDY_SM_READY;
            memcpy(sm->frozen_pose, in->pose, sizeof sm->frozen_pose);
            return LINDY_ACT_HOLD;
        }
        return LINDY_ACT_NONE;
    case LINDY_SM_READY:
    case LINDY_SM_RUN: {
        int detail;
        const lindy_sm_cause_t c = check(sm, in, &detail);
        if (c != LINDY_CAUSE_NONE) {
            latch(sm, c, detail, in->t_us);
            begin_stop(sm, in->t_us, 1);
            return stopping(sm, in);
        }
        if (in->have_pose) memcpy(sm->frozen_pose, in->pose, sizeof sm->frozen_pose);
        return sm->state == LINDY_SM_RUN ? LINDY_ACT_TRACK : LINDY_ACT_HOLD;
    }
    case LINDY_SM_STOPPING:
        return stopping(sm, in);
    case LINDY_SM_SAFE:
    case LINDY_SM_FAULT:
    default:
        return LINDY_ACT_TORQUE_OFF;
    }
}

const char *lindy_sm_state_name(lindy_sm_state_t s)
{
    switch (s) {
    case LINDY_SM_BOOT: return "BOOT";
    case LINDY_SM_INIT: return "INIT";
    case LINDY_SM_READY: return "READY";
    case LINDY_SM_RUN: return "RUN";
    case LINDY_SM_STOPPING: return "STOPPING";
    case LINDY_SM_SAFE: return "SAFE";
    case LINDY_SM_FAULT: return "FAULT";
    default: return "?";
    }
}

const char *lindy_sm_cause_name(lindy_sm_cause_t c)
{
    switch (c) {
    case LINDY_CAUSE_NONE: return "none";
    case LINDY_CAUSE_DRIVE: return "drive";
    case LINDY_CAUSE_BOOT: return "boot";
    case LINDY_CAUSE_CAMERA: return "camera";
    case LINDY_CAUSE_OBSERVER: return "observer";
    case LINDY_CAUSE_DEADLINE: return "deadline";
    case LINDY_CAUSE_NONFINITE: return "nonfinite";
    case LINDY_CAUSE_TORQUE: return "torque_limit";
    case LINDY_CAUSE_WORKSPACE: return "workspace";
    case LINDY_CAUSE_TRACKING: return "tracking";
    case LINDY_CAUSE_STOP_TIMEOUT: return "stop_timeout";
    case LINDY_CAUSE_OPERATOR: return "operator";
    case LINDY_CAUSE_LATENESS: return "lateness";
    default: return "?";
    }
}
