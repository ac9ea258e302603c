/* A lindy_cycle_model_t for tests and benches: the Quattro holding home for 0.1 s, LCS with
 * the default gains, the filter observer with encoder fusion, the defaults elsewhere. */
#ifndef LINDY_TEST_CYCLE_UTIL_H
#define LINDY_TEST_CYCLE_UTIL_H

#include <string.h>

#include "../../core/cycle/cycle.h"

/** The hold trajectory at home, 0.1 s. LINDY_OK or the planner's error. */
static inline int test_hold_traj(lindy_traj_t *traj)
{
    lindy_traj_spec_t spec;
    lindy_traj_spec_defaults(&spec);
    spec.type = LINDY_TRAJ_TYPE_HOLD;
    spec.hold_s = (lindy_real_t)0.1;
    const char *why = NULL;
    return lindy_traj_init(traj, &spec, lindy_params_quattro.home, &why);
}

/** The cycle model on model, cam and traj (kept by pointer). */
static inline void test_cycle_model(lindy_cycle_model_t *cm, const lindy_model_t *model, const lindy_camera_t *cam,
                                    const lindy_traj_t *traj)
{
    memset(cm, 0, sizeof *cm);
    cm->model = model;
    cm->cam = cam;
    cm->traj = traj;
    lindy_edge_defaults(&cm->edge);
    lindy_roipred_defaults(&cm->roi);
    lindy_obs_defaults(&cm->obs);
    cm->obs.fusion = 1;
    lindy_ctc_defaults(&cm->ctc);
    lindy_sm_defaults(&cm->sm);
    for (int i = 0; i < LINDY_NQ_MAX; i++) cm->sm.torque_limit_nm[i] = 0; /* the law's */
    cm->period_us = 2000;
    cm->lead_us = 3200;
    cm->exposure_us = 500;
    cm->duration_us = 600000;
    cm->settle_s = (lindy_real_t)0.05;
    cm->hold_s = (lindy_real_t)0.05;
    cm->approach_min_s = (lindy_real_t)0.05;
    cm->approach_accel = (lindy_real_t)5;
}

#endif
