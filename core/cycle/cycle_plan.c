/* The run plan of the cycle (cycle.h): the approach from where the robot was
 * enabled to the trajectory's start, the settle, the trajectory, the hold,
 * and the reference each part gives the law. */
#include "cycle_int.h"

#include <math.h>
#include <string.h>

#define US_TO_S(t) ((lindy_real_t)(1e-6 * (double)(t)))
#define PI_R LINDY_R(3.14159265358979323846)

void lindy_cycle_blend(const lindy_cycle_t *c, int64_t t_us, double *cb, double *cd, double *cdd)
{
    const double tau = 1e-6 * (double)(t_us - c->t_ready_us) / (double)c->approach_s;
    const double w = (double)PI_R / (double)c->approach_s;
    *cb = tau >= 1 ? 1.0 : tau <= 0 ? 0.0 : 0.5 * (1.0 - cos((double)PI_R * tau));
    *cd = tau > 0 && tau < 1 ? 0.5 * w * sin((double)PI_R * tau) : 0.0;
    *cdd = tau > 0 && tau < 1 ? 0.5 * w * w * cos((double)PI_R * tau) : 0.0;
}

void lindy_cycle_reference(const lindy_cycle_model_t *m, const lindy_cycle_t *c, lindy_sm_action_t act, int64_t t_us,
                           lindy_ctc_ref_t *ref)
{
    memset(ref, 0, sizeof *ref);
    if (act == LINDY_ACT_BRAKE) {
        memcpy(ref->x, c->sm.frozen_pose, sizeof ref->x);
        return;
    }
    if (act == LINDY_ACT_TRACK) {
        lindy_traj_eval(m->traj, US_TO_S(t_us - c->t_run_us), ref->x, ref->xd, ref->xdd);
        return;
    }
    if (c->finished || c->t_ready_us < 0) {
        memcpy(ref->x, c->finished ? c->end_pose : c->start_pose, sizeof ref->x);
        return;
    }
    /* READY before the run: from where the robot was enabled to the trajectory's start, a
     * cosine blend over approach_s (3.48's reference must start where the robot is) */
    double cb, cd, cdd;
    lindy_cycle_blend(c, t_us, &cb, &cd, &cdd);
    for (int i = 0; i < 4; i++) {
        const double dp = (double)(c->start_pose[i] - c->ready_pose[i]);
        ref->x[i] = (lindy_real_t)((double)c->ready_pose[i] + cb * dp);
        ref->xd[i] = (lindy_real_t)(cd * dp);
        ref->xdd[i] = (lindy_real_t)(cdd * dp);
    }
}

int lindy_cycle_done(const lindy_cycle_t *c, int64_t t_us)
{
    return c->sm.state == LINDY_SM_READY && c->t_ready_us >= 0 && t_us >= c->t_end_us;
}

/* The trajectory's length, s. */
static double motion_s(const lindy_cycle_model_t *m)
{
#if LINDY_WITH_FREE_ROTATION
    if (m->model->p.free_rotation) return m->traj_se3->duration_s;
#endif
    return (double)lindy_traj_duration(m->traj);
}

void lindy_cycle_plan(const lindy_cycle_model_t *m, lindy_cycle_t *c, int64_t t)
{
    if (c->sm.state == LINDY_SM_READY && c->t_ready_us < 0) {
        c->t_ready_us = t;
        c->t_end_us = t + m->duration_us;
        memcpy(c->ready_pose, c->sm.frozen_pose, sizeof c->ready_pose);
        double d2 = 0;
        for (int i = 0; i < 3; i++) d2 += (double)((c->start_pose[i] - c->ready_pose[i]) * (c->start_pose[i] - c->ready_pose[i]));
        /* a cosine blend of length d over T peaks at pi^2 d / (2 T^2): keep it under approach_accel */
        const double pi = (double)PI_R;
        c->approach_s = (lindy_real_t)fmax((double)m->approach_min_s, sqrt(pi * pi * sqrt(d2) / (2.0 * (double)m->approach_accel)));
        /* The motion is never cut: a path stopped before its end would make the reference jump to
         * the end pose (tens of mm at speed). duration_us is the least time from READY to the end;
         * the plan takes as long as the approach, the settle, the whole path and the hold need. */
        const double plan_s = (double)c->approach_s + (double)m->settle_s + motion_s(m) + (double)m->hold_s;
        const int64_t plan_end = t + (int64_t)ceil(plan_s * 1e6);
        if (plan_end > c->t_end_us) c->t_end_us = plan_end;
    }
    if (c->sm.state == LINDY_SM_READY && !c->finished && c->t_run_us < 0 &&
        t >= c->t_ready_us + (int64_t)llround(((double)c->approach_s + (double)m->settle_s) * 1e6)) {
        if (lindy_sm_start(&c->sm, t) == LINDY_OK) c->t_run_us = t;
    }
    if (c->sm.state == LINDY_SM_RUN) {
        const int64_t traj_end = c->t_run_us + (int64_t)llround(motion_s(m) * 1e6);
        if (t >= traj_end) {
            lindy_sm_finish(&c->sm, t);
            c->finished = 1;
        }
    }
}
