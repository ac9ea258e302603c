/* lindy-observe's cycle model; see observe_cycle.h. */
#define _GNU_SOURCE
#include "observe_cycle.h"

#include <math.h>
#include <string.h>

/* lindy-ctl's approach to the trajectory's start (LINDY_CTL_APPROACH_MIN_S, LINDY_CTL_APPROACH_ACCEL) and its
 * [controller] defaults, taken from lindy-ctl itself so that the two cannot drift apart */
#include "../ctl/ctl_config.h"

int lindy_observe_cycle_model(const lindy_observe_config_t *c, const lindy_robot_params_t *p,
                              const lindy_model_t *model, const lindy_camera_t *cam, const lindy_traj_t *traj,
                              lindy_cycle_model_t *cm)
{
    if (!c || !p || !model || !cam || !traj || !cm || p->nleg != LINDY_CTL_NQ) return LINDY_ERR_ARG;
    lindy_ctl_config_t ctl;
    lindy_ctl_config_defaults(&ctl);
    memset(cm, 0, sizeof *cm);
    cm->model = model;
    cm->cam = cam;
    cm->traj = traj;
    lindy_conf_observer_to_cycle(&c->ob, p, cm);
    lindy_ctc_defaults(&cm->ctc);
    lindy_sm_opts_t *so = &cm->sm;
    lindy_sm_defaults(so);
    for (int i = 0; i < LINDY_CTL_NQ; i++) so->torque_limit_nm[i] = 0; /* the law's limits (lindy_cycle_init) */
    for (int i = 0; i < 4; i++) {
        so->work_min[i] = p->work_min[i];
        so->work_max[i] = p->work_max[i];
    }
    so->track_err_max_m = (lindy_real_t)ctl.track_err_max_m;
    so->track_err_max_rad = (lindy_real_t)ctl.track_err_max_rad;
    so->degraded_max_s = (lindy_real_t)ctl.degraded_max_s;
    so->period_s = (lindy_real_t)LINDY_PERIOD_S;
    cm->period_us = LINDY_PERIOD_US;
    cm->lead_us = (int64_t)llround(lindy_ctl_model_lead_s() * 1e6);
    /* [scenario] duration_s counts from READY, as in lindy-ctl */
    cm->duration_us = (int64_t)llround(c->plant.duration_s * 1e6);
    cm->settle_s = (lindy_real_t)ctl.settle_s;
    cm->hold_s = (lindy_real_t)ctl.hold_s;
    cm->approach_min_s = (lindy_real_t)LINDY_CTL_APPROACH_MIN_S;
    cm->approach_accel = (lindy_real_t)LINDY_CTL_APPROACH_ACCEL;
    return LINDY_OK;
}
