/* The scenario runner's evaluator; see run_metrics.h. */
#include "run_metrics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ctrl/safety.h"
#include "dyn/idm.h"
#include "kin/kin.h"
#include "kin/pose_se3.h"
#include "../observe/observe_metrics.h"
#include "wire_pose.h"

#define MAX_OFFSET 50
#define RAD2DEG 57.29577951308232

static const lindy_ground_truth_t *find_gt(const lindy_ground_truth_t *gt, long ngt, int64_t seq)
{
    /* gt is sorted by seq and nearly gap-free: look where seq should be, then bisect */
    long lo = 0, hi = ngt - 1;
    while (lo <= hi) {
        const long mid = lo + (hi - lo) / 2;
        if (gt[mid].seq == seq) return &gt[mid];
        if (gt[mid].seq < seq) lo = mid + 1;
        else hi = mid - 1;
    }
    return NULL;
}

/* A recorded pose as X4; a free rotation's (the record's checks, run_record.h, let no other
 * through) as [E, |r|], the angle it is turned from home, which the CSV's theta columns show. */
static void x4(const double wire[LINDY_WIRE_POSE_DIM], double out[4])
{
    if (lindy_wire_to_x4(wire, out)) {
        memcpy(out, wire, 3 * sizeof out[0]);
        out[3] = sqrt(wire[3] * wire[3] + wire[4] * wire[4] + wire[5] * wire[5]);
    }
}

/* The angle between the orientations of two wire poses (their rotation vectors), rad. */
static double rot_angle(const double *a, const double *b)
{
    lindy_real_t ra[3], rb[3], ma[9], mb[9];
    for (int i = 0; i < 3; i++) ra[i] = (lindy_real_t)a[3 + i], rb[i] = (lindy_real_t)b[3 + i];
    lindy_se3_rot_exp(ra, ma);
    lindy_se3_rot_exp(rb, mb);
    return (double)lindy_se3_rot_dist(ma, mb);
}

static int free_rot(const lindy_model_t *model) { return model && model->p.free_rotation; }

static double q_mismatch(const lindy_ctl_telemetry_t *tel, long ntel, const lindy_ground_truth_t *gt, long ngt,
                         int off, long *used)
{
    double s = 0;
    long n = 0;
    for (long k = 0; k < ntel; k++) {
        const lindy_ground_truth_t *g = find_gt(gt, ngt, tel[k].seq + off);
        if (!g || tel[k].stale) continue;
        for (int i = 0; i < 4; i++) {
            const double d = tel[k].q[i] - g->q[i];
            s += d * d;
        }
        n++;
    }
    *used = n;
    return n ? sqrt(s / (4.0 * (double)n)) : INFINITY;
}

int lindy_run_join(const lindy_ctl_telemetry_t *tel, long ntel, const lindy_ground_truth_t *gt, long ngt,
                   lindy_run_joined_t *out, double *q_match_rad)
{
    int best = 0;
    double best_e = INFINITY;
    long best_n = 0;
    for (int off = -MAX_OFFSET; off <= MAX_OFFSET; off++) {
        long used;
        const double e = q_mismatch(tel, ntel, gt, ngt, off, &used);
        /* prefer the offset that matches more cycles, then the smaller mismatch */
        if (used > best_n + best_n / 10 || (used * 10 >= best_n * 9 && e < best_e)) {
            best = off;
            best_e = e;
            best_n = used;
        }
    }
    for (long k = 0; k < ntel; k++) {
        out[k].tel = &tel[k];
        out[k].gt = find_gt(gt, ngt, tel[k].seq + best);
    }
    if (q_match_rad) *q_match_rad = best_e;
    return best;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* p-quantile of v[0..n) (sorted in place). */
static double quantile(double *v, long n, double p)
{
    if (n <= 0) return 0;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    long i = (long)ceil(p * (double)n) - 1;
    if (i < 0) i = 0;
    if (i >= n) i = n - 1;
    return v[i];
}

static void timing(const lindy_run_joined_t *j, long n, lindy_run_metrics_t *m)
{
    double *v = malloc((size_t)(n > 0 ? n : 1) * sizeof *v);
    if (!v) return;
    const size_t offs[5] = { offsetof(lindy_ctl_telemetry_t, core_us), offsetof(lindy_ctl_telemetry_t, wake_late_us),
                             offsetof(lindy_ctl_telemetry_t, edgefit_us), offsetof(lindy_ctl_telemetry_t, vvs_us),
                             offsetof(lindy_ctl_telemetry_t, ctc_us) };
    double *p50[5] = { &m->core_us_p50, &m->wake_us_p50, &m->edgefit_us_p50, &m->vvs_us_p50, &m->ctc_us_p50 };
    for (int f = 0; f < 5; f++) {
        long c = 0;
        for (long k = 0; k < n; k++) {
            float x;
            memcpy(&x, (const char *)j[k].tel + offs[f], sizeof x);
            if (j[k].tel->state >= LINDY_SM_READY) v[c++] = x;
        }
        *p50[f] = quantile(v, c, 0.5);
        if (f == 0) { m->core_us_p99 = quantile(v, c, 0.99); m->core_us_max = c ? v[c - 1] : 0; }
        if (f == 1) { m->wake_us_p99 = quantile(v, c, 0.99); m->wake_us_max = c ? v[c - 1] : 0; }
    }
    free(v);
}

static void observer_block(const lindy_run_joined_t *j, long n, const lindy_model_t *model, lindy_run_metrics_t *m)
{
    lindy_observe_sample_t *s = calloc((size_t)(n > 0 ? n : 1), sizeof *s);
    if (!s) return;
    int c = 0;
    for (long k = 0; k < n; k++) {
        if (!j[k].gt || j[k].tel->state != LINDY_SM_RUN) continue;
        lindy_observe_sample_t *x = &s[c++];
        x->t_s = 1e-6 * (double)j[k].tel->timestamp_us;
        x->leg = j[k].tel->roi_leg;
        if (free_rot(model)) {
            memcpy(x->est, j[k].tel->pose_est, 3 * sizeof x->est[0]);
            memcpy(x->est_d, j[k].tel->vel_est, 3 * sizeof x->est_d[0]);
            memcpy(x->tru, j[k].gt->pose, 3 * sizeof x->tru[0]);
            memcpy(x->tru_d, j[k].gt->pose_vel, 3 * sizeof x->tru_d[0]);
        } else {
            x4(j[k].tel->pose_est, x->est);
            x4(j[k].tel->vel_est, x->est_d);
            x4(j[k].gt->pose, x->tru);
            x4(j[k].gt->pose_vel, x->tru_d);
        }
        x->pred_err_px = j[k].tel->roi_pred_err_px;
        x->sides = j[k].tel->roi_sides;
    }
    lindy_observe_metrics_t om;
    lindy_observe_metrics(s, c, -1e300, &om);
    if (free_rot(model)) {
        /* x4() left a free rotation's poses at zero: the position and velocity blocks from [E, E-dot],
         * the rotation's from the angles between the orientations and the angular velocities */
        double r2 = 0, rmax = 0, w2 = 0;
        int nr = 0;
        for (long k = 0; k < n; k++) {
            if (!j[k].gt || j[k].tel->state != LINDY_SM_RUN) continue;
            const double a = rot_angle(j[k].tel->pose_est, j[k].gt->pose);
            double dw = 0;
            for (int i = 3; i < 6; i++) dw += (j[k].tel->vel_est[i] - j[k].gt->pose_vel[i]) * (j[k].tel->vel_est[i] - j[k].gt->pose_vel[i]);
            r2 += a * a;
            w2 += dw;
            if (a > rmax) rmax = a;
            nr++;
        }
        om.rot_rmse_rad = nr ? sqrt(r2 / nr) : 0;
        om.rot_hausdorff_rad = rmax;
        om.angvel_rmse_radps = nr ? sqrt(w2 / nr) : 0;
    }
    m->obs_n = om.n;
    m->obs_pos_rmse_m = om.pos_rmse_m;
    m->obs_pos_hausdorff_m = om.pos_hausdorff_m;
    m->obs_rot_rmse_rad = om.rot_rmse_rad;
    m->obs_rot_hausdorff_rad = om.rot_hausdorff_rad;
    m->obs_vel_rmse_mps = om.vel_rmse_mps;
    m->obs_angvel_rmse_radps = om.angvel_rmse_radps;
    free(s);
}

/* thesis (4.18): rms of the IDM's error over the range of the applied torque, per motor. */
static void idm_block(const lindy_run_joined_t *j, long n, const lindy_model_t *model, lindy_run_metrics_t *m)
{
    if (!model) return;
    static lindy_kin_t k;
    static lindy_idm_t idm;
    static lindy_la_work_t w;
    const int nm = m->motors;
    double se[6] = { 0 }, lo[6], hi[6];
    long c = 0;
    for (int i = 0; i < nm; i++) { lo[i] = INFINITY; hi[i] = -INFINITY; }
    for (long t = 0; t < n; t++) {
        const lindy_ground_truth_t *g = j[t].gt;
        if (!g || j[t].tel->state != LINDY_SM_RUN) continue;
#if LINDY_WITH_FREE_ROTATION
        if (free_rot(model)) {
            /* [E, exp(r)], the twist and its derivative (A.18)-(A.22), then (2.174) */
            lindy_real_t e[3], r[3], rot[9], tw[6], twd[6];
            for (int i = 0; i < 3; i++) e[i] = (lindy_real_t)g->pose[i], r[i] = (lindy_real_t)g->pose[3 + i];
            for (int i = 0; i < 6; i++) tw[i] = (lindy_real_t)g->pose_vel[i], twd[i] = (lindy_real_t)g->pose_acc[i];
            lindy_se3_rot_exp(r, rot);
            if (lindy_kin_ikm_se3(model, e, rot, &k) != LINDY_OK || lindy_kin_dkm1_twist(model, tw, &k) != LINDY_OK ||
                lindy_kin_dkm2_twist(model, twd, &k) != LINDY_OK || lindy_idm(model, &k, &idm, &w) != LINDY_OK)
                continue;
        } else
#endif
        {
        lindy_real_t x[4], xd[4], xdd[4];
        double gx[4], gxd[4], gxdd[4];
        x4(g->pose, gx);
        x4(g->pose_vel, gxd);
        x4(g->pose_acc, gxdd);
        for (int i = 0; i < 4; i++) {
            x[i] = (lindy_real_t)gx[i];
            xd[i] = (lindy_real_t)gxd[i];
            xdd[i] = (lindy_real_t)gxdd[i];
        }
        if (lindy_kin_state(model, x, xd, xdd, &k) != LINDY_OK || lindy_idm(model, &k, &idm, &w) != LINDY_OK) continue;
        }
        for (int i = 0; i < nm; i++) {
            const double d = (double)idm.tau[i] - g->tau_applied[i];
            se[i] += d * d;
            if (g->tau_applied[i] < lo[i]) lo[i] = g->tau_applied[i];
            if (g->tau_applied[i] > hi[i]) hi[i] = g->tau_applied[i];
        }
        c++;
    }
    m->idm_nrmse_max = 0;
    for (int i = 0; i < nm; i++) {
        const double range = hi[i] - lo[i];
        m->idm_nrmse[i] = (c > 0 && range > 0) ? sqrt(se[i] / (double)c) / range : 0;
        if (m->idm_nrmse[i] > m->idm_nrmse_max) m->idm_nrmse_max = m->idm_nrmse[i];
    }
}

void lindy_run_metrics(const lindy_run_joined_t *j, long n, const lindy_model_t *model, lindy_run_metrics_t *m)
{
    memset(m, 0, sizeof *m);
    m->motors = free_rot(model) ? model->nleg : 4;
    m->cycles = n;
    m->final_state = n > 0 ? j[n - 1].tel->state : LINDY_SM_BOOT;
    double sp = 0, sp2 = 0, sr = 0, sr2 = 0;
    long nt = 0;
    for (long k = 0; k < n; k++) {
        const lindy_ctl_telemetry_t *t = j[k].tel;
        m->deadline_misses += t->deadline_missed != 0;
        if (!j[k].gt) { m->missing_truth++; continue; }
        m->joined++;
        if (t->state >= LINDY_SM_READY && t->state <= LINDY_SM_STOPPING) {
            for (int i = 0; i < m->motors; i++)
                if (fabs(t->tau_cmd[i]) > m->tau_max_abs_nm[i]) m->tau_max_abs_nm[i] = fabs(t->tau_cmd[i]);
            m->saturated_cycles += t->saturated != 0;
        }
        if (t->roi_leg >= 0) {
            m->rois += t->roi_frames;
            m->tracking_losses += t->roi_lost;
            if (t->roi_pred_err_px > m->roi_pred_err_px_max) m->roi_pred_err_px_max = t->roi_pred_err_px;
        }
        if (t->state != LINDY_SM_RUN) continue;
        m->run_cycles++;
        double g[4], ref[4], er;
        if (free_rot(model)) {
            memcpy(g, j[k].gt->pose, 3 * sizeof g[0]);
            memcpy(ref, t->pose_ref, 3 * sizeof ref[0]);
            er = rot_angle(j[k].gt->pose, t->pose_ref) * RAD2DEG;
        } else {
            x4(j[k].gt->pose, g);
            x4(t->pose_ref, ref);
            er = fabs(g[3] - ref[3]) * RAD2DEG;
        }
        const double dx = g[0] - ref[0], dy = g[1] - ref[1], dz = g[2] - ref[2];
        const double ep = sqrt(dx * dx + dy * dy + dz * dz);
        sp += ep; sp2 += ep * ep; sr += er; sr2 += er * er;
        if (ep > m->pos_err_max_m) m->pos_err_max_m = ep;
        if (er > m->rot_err_max_deg) m->rot_err_max_deg = er;
        nt++;
    }
    if (nt > 0) {
        m->pos_err_mean_m = sp / (double)nt;
        m->pos_err_std_m = sqrt(fmax(0, sp2 / (double)nt - m->pos_err_mean_m * m->pos_err_mean_m));
        m->rot_err_mean_deg = sr / (double)nt;
        m->rot_err_std_deg = sqrt(fmax(0, sr2 / (double)nt - m->rot_err_mean_deg * m->rot_err_mean_deg));
    }
    observer_block(j, n, model, m);
    idm_block(j, n, model, m);
    timing(j, n, m);
}

int lindy_run_write_csv(FILE *f, const lindy_run_joined_t *j, long n)
{
    /* every column's unit in its name; the state as its number (lindy_sm_state_t) and its name */
    if (fprintf(f, "t_s,state,state_name,x_ref_m,y_ref_m,z_ref_m,th_ref_rad,x_m,y_m,z_m,th_rad,x_est_m,y_est_m,z_est_m,"
                   "th_est_rad,tau1_nm,tau2_nm,tau3_nm,tau4_nm,core_us,edgefit_us,vvs_us,ctc_us,wake_us,pred_err_px,sides\n") < 0)
        return -1;
    for (long k = 0; k < n; k++) {
        const lindy_ctl_telemetry_t *t = j[k].tel;
        double g[4], ref[4], est[4];
        x4(j[k].gt ? j[k].gt->pose : t->pose_est, g);
        x4(t->pose_ref, ref);
        x4(t->pose_est, est);
        if (fprintf(f,
                    "%.6f,%d,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.3f,%.3f,"
                    "%.3f,%.3f,%.3f,%.4f,%d\n",
                    1e-6 * (double)t->timestamp_us, t->state, lindy_sm_state_name((lindy_sm_state_t)t->state),
                    ref[0], ref[1], ref[2], ref[3], g[0], g[1], g[2], g[3],
                    est[0], est[1], est[2], est[3], t->tau_cmd[0], t->tau_cmd[1],
                    t->tau_cmd[2], t->tau_cmd[3], t->core_us, t->edgefit_us, t->vvs_us, t->ctc_us, t->wake_late_us,
                    t->roi_pred_err_px, t->roi_sides) < 0)
            return -1;
    }
    return 0;
}
