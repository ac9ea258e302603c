/* The firmware's cycle model and state for the Quattro (see port_fw.h). */
#include "port_fw.h"

#include <math.h>
#include <string.h>

void port_fw_defaults(port_fw_opts_t *o)
{
    memset(o, 0, sizeof *o);
    lindy_traj_spec_defaults(&o->traj);
    o->space = LINDY_CTC_LCS;
    o->omega_radps = 60;
    o->zeta = 1;
    o->torque_frac = 1;
    o->window = 4;
    o->fusion = 1;
    o->image_sigma_px = LINDY_R(0.3);
    o->period_us = LINDY_PERIOD_US;
    o->lead_us = 3200;
    o->exposure_us = 500;
    o->duration_us = 2400000;
    o->settle_s = LINDY_R(0.2);
    o->hold_s = LINDY_R(0.2);
    o->approach_min_s = LINDY_R(0.05);
    o->approach_accel = 5;
}

static int fail(const char **why, const char *what, int rc)
{
    if (why) *why = what;
    return rc;
}

/* The supervisor's options as lindy-ctl sets them: the law's torque limits, the robot's
 * workspace box, the cycle's period. */
static void sm_options(const lindy_robot_params_t *p, int64_t period_us, lindy_sm_opts_t *so)
{
    lindy_sm_defaults(so);
    for (int i = 0; i < LINDY_NQ_MAX; i++) so->torque_limit_nm[i] = 0; /* the law's (lindy_cycle_init) */
    for (int i = 0; i < 4; i++) {
        so->work_min[i] = p->work_min[i];
        so->work_max[i] = p->work_max[i];
    }
    so->period_s = (lindy_real_t)(1e-6 * (double)period_us);
}

int port_fw_init(port_fw_t *fw, const port_fw_opts_t *o, const char **why)
{
    const lindy_robot_params_t *p = &lindy_params_quattro;
    if (!fw || !o) return fail(why, "no state or options", LINDY_ERR_ARG);
    memset(fw, 0, sizeof *fw);
    int rc = lindy_model_init(&fw->model, p, NULL);
    if (rc != LINDY_OK) return fail(why, "robot: parameter set rejected", rc);
    rc = lindy_camera_init(&fw->cam, &p->camera);
    if (rc != LINDY_OK) return fail(why, "camera: model rejected", rc);
    const char *tw = NULL;
    rc = lindy_traj_init(&fw->traj, &o->traj, p->home, &tw);
    if (rc != LINDY_OK) return fail(why, tw ? tw : "trajectory: cannot be planned", rc);
    lindy_cycle_model_t *cm = &fw->cm;
    cm->model = &fw->model;
    cm->cam = &fw->cam;
    cm->traj = &fw->traj;
    lindy_edge_defaults(&cm->edge);
    lindy_roipred_defaults(&cm->roi);
    lindy_obs_defaults(&cm->obs);
    cm->obs.window = o->window;
    cm->obs.fusion = o->fusion;
    cm->obs.image_sigma_px = o->image_sigma_px;
    cm->obs.period_s = (lindy_real_t)(1e-6 * (double)o->period_us);
    cm->obs.encoder_sigma_rad = o->encoder_sigma_rad;
    if (!(o->encoder_sigma_rad > 0)) {
        /* a uniform quantisation error of one count has the standard deviation count / sqrt 12 */
        const double counts = (double)p->leg[0].act.encoder_counts * (double)p->leg[0].act.gear_ratio;
        cm->obs.encoder_sigma_rad = (lindy_real_t)(2 * 3.14159265358979323846 / counts / sqrt(12.0));
    }
    lindy_ctc_defaults(&cm->ctc);
    cm->ctc.space = (lindy_ctc_space_t)o->space;
    cm->ctc.omega_radps = o->omega_radps;
    cm->ctc.zeta = o->zeta;
    cm->ctc.torque_scale = o->torque_frac;
    sm_options(p, o->period_us, &cm->sm);
    cm->period_us = o->period_us;
    cm->lead_us = o->lead_us;
    cm->exposure_us = o->exposure_us;
    cm->duration_us = o->duration_us;
    cm->settle_s = o->settle_s;
    cm->hold_s = o->hold_s;
    cm->approach_min_s = o->approach_min_s;
    cm->approach_accel = o->approach_accel;
    rc = lindy_cycle_init(cm, &fw->cy);
    if (rc != LINDY_OK) return fail(why, "cycle: options rejected", rc);
    return fail(why, "ok", LINDY_OK);
}
