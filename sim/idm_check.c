/* The exact IDM check: the core's linear IDM against the plant's reference
 * torques along a thesis trajectory (see idm_check.h). */
#include "idm_check.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn/idm.h"
#include "plant.h"
#include "playback.h"
#include "traj/traj_se3.h"

#define SETTLE_S 0.2

typedef struct {
    long n;
    double se_ref[LINDY_MAX_LEGS], se_app[LINDY_MAX_LEGS];
    double tmin[LINDY_MAX_LEGS], tmax[LINDY_MAX_LEGS];   /* range of the ideal core torques */
    double fmin[LINDY_MAX_LEGS], fmax[LINDY_MAX_LEGS];   /* range of the full core torques */
    double viol_max, resid_max, track_max_m;
} stats_t;

static lindy_playback_t g_pb;
static lindy_model_t g_model, g_ideal; /* full model, and the same without dry friction */
static lindy_kin_t g_kin;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_traj_source_t g_src;
static lindy_traj_se3_t g_se3; /* the motion of a free rotation, in place of g_src */
static int g_free;
static double g_duration_s;

/* A free rotation's IDM from the platform's E, R, twist and its derivative. */
static int core_idm_se3(const lindy_model_t *m, const lindy_plant_state_t *s, double tau[LINDY_MAX_LEGS])
{
    lindy_real_t e[3], r[9], v[6], a[6];
    for (int j = 0; j < 3; j++) e[j] = s->pose[j];
    for (int j = 0; j < 9; j++) r[j] = s->rot[j];
    for (int j = 0; j < 6; j++) v[j] = s->twist[j], a[j] = s->twist_d[j];
    int rc = lindy_kin_ikm_se3(m, e, r, &g_kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(m, v, &g_kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm2_twist(m, a, &g_kin);
    if (rc == LINDY_OK) rc = lindy_idm(m, &g_kin, &g_idm, &g_work);
    for (int i = 0; i < m->nleg; i++) tau[i] = g_idm.tau[i];
    return rc;
}

static int core_idm(const lindy_model_t *m, const lindy_plant_state_t *s, double tau[LINDY_MAX_LEGS])
{
    if (g_free) return core_idm_se3(m, s, tau);
    lindy_real_t x[4], v[4], a[4];
    for (int j = 0; j < 4; j++) x[j] = s->pose[j], v[j] = s->pose_d[j], a[j] = s->pose_dd[j];
    int rc = lindy_kin_state(m, x, v, a, &g_kin);
    if (rc == LINDY_OK) rc = lindy_idm(m, &g_kin, &g_idm, &g_work);
    for (int i = 0; i < m->nleg; i++) tau[i] = g_idm.tau[i];
    return rc;
}

/* The parameter set with every Coulomb coefficient at zero. */
static lindy_robot_params_t without_dry_friction(const lindy_robot_params_t *p)
{
    lindy_robot_params_t q = *p;
    for (int i = 0; i < q.nleg; i++) {
        q.leg[i].act.friction.coulomb = 0;
        q.leg[i].elbow.coulomb = q.leg[i].wrist.coulomb = q.leg[i].slide.coulomb = 0;
    }
    for (int k = 0; k < q.nnacelle; k++) q.nacelle[k].joint.coulomb = 0;
    return q;
}

static void score(stats_t *st, int nleg, const double *core, const double *full, const double *ref,
                  const lindy_plant_state_t *s)
{
    for (int i = 0; i < nleg; i++) {
        double dr = ref[i] - core[i], da = s->tau_applied[i] - full[i];
        st->se_ref[i] += dr * dr;
        st->se_app[i] += da * da;
        if (st->n == 0 || core[i] < st->tmin[i]) st->tmin[i] = core[i];
        if (st->n == 0 || core[i] > st->tmax[i]) st->tmax[i] = core[i];
        if (st->n == 0 || full[i] < st->fmin[i]) st->fmin[i] = full[i];
        if (st->n == 0 || full[i] > st->fmax[i]) st->fmax[i] = full[i];
    }
    if (s->loop_violation_m > st->viol_max) st->viol_max = s->loop_violation_m;
    st->n++;
}

/* One control period: torques from the playback source, then the scores. */
static void summarize(const stats_t *st, int nleg, lindy_idm_check_t *o)
{
    memset(o, 0, sizeof *o);
    o->nleg = nleg;
    o->samples = st->n;
    for (int i = 0; i < nleg; i++) {
        o->nrmse[i] = sqrt(st->se_ref[i] / (double)st->n) / (st->tmax[i] - st->tmin[i]);
        o->nrmse_vs_applied[i] = sqrt(st->se_app[i] / (double)st->n) / (st->fmax[i] - st->fmin[i]);
        o->tau_min[i] = st->tmin[i];
        o->tau_max[i] = st->tmax[i];
        if (o->nrmse[i] > o->nrmse_max) o->nrmse_max = o->nrmse[i];
    }
    o->loop_violation_max_m = st->viol_max;
    o->reference_resid_max = st->resid_max;
    o->tracking_err_max_m = st->track_max_m;
}

static int period(lindy_plant_t *pl, double t, stats_t *st, double tau[LINDY_MAX_LEGS], char *err, int errsz)
{
    lindy_plant_state_t s;
    double x[4], xd[4], xdd[4], core[LINDY_MAX_LEGS], full[LINDY_MAX_LEGS], ref[LINDY_MAX_LEGS], resid;
    if (lindy_plant_sample(pl, tau, &s) != 0) return snprintf(err, (size_t)errsz, "plant evaluation failed"), -1;
    double tm = t - SETTLE_S;
    int rc;
    if (g_free) {
        double rot[9], tw[6], twd[6];
        lindy_traj_se3_eval(&g_se3, tm, x, rot, tw, twd);
        rc = lindy_playback_torque_se3(&g_pb, x, rot, tw, twd, s.q, s.qd, tau);
    } else {
        lindy_traj_source_eval(&g_src, tm, x, xd, xdd);
        rc = lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau);
    }
    if (rc != LINDY_OK) return snprintf(err, (size_t)errsz, "playback: %s", lindy_status_name(rc)), -1;
    if (lindy_plant_sample(pl, tau, &s) != 0) return snprintf(err, (size_t)errsz, "plant evaluation failed"), -1;
    if (tm < 0 || tm > g_duration_s) return 0;
    if (lindy_plant_reference_torque(pl, ref, &resid) != 0) return snprintf(err, (size_t)errsz, "reference failed"), -1;
    rc = core_idm(&g_ideal, &s, core);
    if (rc == LINDY_OK) rc = core_idm(&g_model, &s, full);
    if (rc != LINDY_OK) return snprintf(err, (size_t)errsz, "core IDM: %s", lindy_status_name(rc)), -1;
    score(st, g_model.nleg, core, full, ref, &s);
    if (resid > st->resid_max) st->resid_max = resid;
    double e = sqrt(pow(s.pose[0] - x[0], 2) + pow(s.pose[1] - x[1], 2) + pow(s.pose[2] - x[2], 2));
    if (e > st->track_max_m) st->track_max_m = e;
    return 0;
}

/* A free rotation plays the circle of traj_se3.h from the spec: its
 * diameter and speed, theta_amp_rad as the amplitude of each of the three
 * rotations, repeat (at least 1) as its laps. */
static int se3_motion(const lindy_traj_spec_t *traj, const double home[4], char *err, int errsz)
{
    if (traj->type != LINDY_TRAJ_TYPE_CIRCLE) {
        snprintf(err, (size_t)errsz, "a free rotation (Gough-Stewart) plays the circle only");
        return -1;
    }
    const double amp[3] = { traj->theta_amp_rad, traj->theta_amp_rad, traj->theta_amp_rad };
    const int laps = traj->repeat > 1 ? (int)traj->repeat : 1;
    if (lindy_traj_se3_circle(&g_se3, home, (double)traj->size_m, (double)traj->peak_speed_mps, laps, amp) != 0) {
        snprintf(err, (size_t)errsz, "trajectory planning failed");
        return -1;
    }
    return 0;
}

int lindy_idm_check_run(const lindy_robot_params_t *p, const lindy_traj_spec_t *traj, const lindy_plant_noise_t *noise,
                        lindy_idm_check_t *out, char *err, int errsz)
{
    stats_t stv, *st = &stv;
    lindy_plant_t *pl = lindy_plant_create(p, noise, NULL, err, errsz);
    if (!pl) return -1;
    int rc = -1;
    double home[4] = { p->home[0], p->home[1], p->home[2], p->home[3] }, tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    lindy_robot_params_t ideal = without_dry_friction(p);
    if (lindy_playback_init(&g_pb, p, 0, 0) != LINDY_OK || lindy_model_init(&g_model, p, NULL) != LINDY_OK ||
        lindy_model_init(&g_ideal, &ideal, NULL) != LINDY_OK) {
        snprintf(err, (size_t)errsz, "core model rejected the parameter set");
        goto out;
    }
    g_free = LINDY_FREE_ROT(&g_model);
    if (g_free) {
        if (se3_motion(traj, home, err, errsz) != 0) goto out;
        g_duration_s = g_se3.duration_s;
    } else {
        if (lindy_traj_source_init(&g_src, traj, home, NULL) != LINDY_OK) {
            snprintf(err, (size_t)errsz, "trajectory planning failed");
            goto out;
        }
        g_duration_s = g_src.duration_s;
    }
    int sub = (int)lround(LINDY_PERIOD_S / lindy_plant_dt(pl));
    long periods = (long)ceil((SETTLE_S + g_duration_s) / LINDY_PERIOD_S) + 1;
    memset(st, 0, sizeof *st);
    for (long k = 0; k < periods; k++) {
        if (period(pl, k * LINDY_PERIOD_S, st, tau, err, errsz) != 0) goto out;
        for (int j = 0; j < sub; j++)
            if (lindy_plant_step(pl, tau, err, errsz) != 0) goto out;
    }
    rc = st->n > 0 ? 0 : -1;
    if (rc == 0) summarize(st, g_model.nleg, out);
    else snprintf(err, (size_t)errsz, "no samples");
out:
    lindy_plant_destroy(pl);
    return rc;
}

