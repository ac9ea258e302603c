/* lindy-identify's data (ident_data.h). */
#include "ident_data.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_text.h"
#include "ctrl/safety.h"
#include "ident_signal.h"
#include "kin/fkm.h"
#include "kin/kin.h"
#include "wire_pose.h"

void ident_data_free(ident_data_t *d)
{
    double **f[] = { &d->x, &d->xd, &d->xdd, &d->tau, &d->tau_raw, &d->obs, &d->gx, &d->gxd, &d->gxdd, &d->gtau };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        free(*f[i]);
        *f[i] = NULL;
    }
    free(d->fresh);
    d->fresh = NULL;
    d->n = 0;
}

int ident_data_read(const lindy_replay_log_t *log, const lindy_model_t *m, double cutoff_hz, ident_data_t *d, char *err,
                    int errsz)
{
    memset(d, 0, sizeof *d);
    d->h = LINDY_PERIOD_S;
    if (log->ntel < 1 || log->ngt < 1) return lindy_cfg_fail(err, (size_t)errsz, "the run's log holds no telemetry or no ground truth");
    int64_t smax = 0;
    for (long i = 0; i < log->ngt; i++) smax = log->gt[i].seq > smax ? log->gt[i].seq : smax;
    long *gt_at = malloc(sizeof *gt_at * (size_t)(smax + 1));
    if (!gt_at) return lindy_cfg_fail(err, (size_t)errsz, "out of memory");
    for (int64_t s = 0; s <= smax; s++) gt_at[s] = -1;
    for (long i = 0; i < log->ngt; i++)
        if (log->gt[i].seq >= 0) gt_at[log->gt[i].seq] = i;
    const size_t cap = (size_t)log->ntel * 4;
    double **f[] = { &d->x, &d->xd, &d->xdd, &d->tau, &d->tau_raw, &d->obs, &d->gx, &d->gxd, &d->gxdd, &d->gtau };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
        if (!(*f[i] = calloc(cap, sizeof(double)))) {
            free(gt_at);
            ident_data_free(d);
            return lindy_cfg_fail(err, (size_t)errsz, "out of memory");
        }
    d->fresh = calloc((size_t)log->ntel * 4, 1);
    if (!d->fresh) {
        free(gt_at);
        ident_data_free(d);
        return lindy_cfg_fail(err, (size_t)errsz, "out of memory");
    }
    static lindy_kin_t k;
    static lindy_la_work_t w;
    lindy_real_t guess[4];
    memcpy(guess, m->p.home, sizeof guess);
    int n = 0, first = 1;
    int64_t last_seq = -1;
    double so = 0, sor = 0, sf = 0;
    for (long i = 0; i < log->ntel; i++) {
        const lindy_ctl_telemetry_t *t = &log->tel[i];
        if (t->state != LINDY_SM_RUN || t->seq < 0 || t->seq > smax || gt_at[t->seq] < 0) continue;
        /* one unbroken stretch: a lost cycle would break the differences; what follows a gap is not used,
         * and said (dropped_after_gap) */
        if (!first && t->seq != last_seq + 1) {
            for (long r = i; r < log->ntel; r++) d->dropped_after_gap += log->tel[r].state == LINDY_SM_RUN;
            break;
        }
        const lindy_ground_truth_t *g = &log->gt[gt_at[t->seq]];
        lindy_real_t q[LINDY_NQ_MAX], pose[4];
        for (int j = 0; j < 4; j++) q[j] = (lindy_real_t)t->q[j];
        lindy_fkm_info_t info;
        if (lindy_fkm(m, q, guess, NULL, &k, &w, pose, &info) != LINDY_OK) {
            free(gt_at);
            ident_data_free(d);
            return lindy_cfg_fail(err, (size_t)errsz, "the forward kinematics of the encoders failed at cycle %lld", (long long)t->seq);
        }
        memcpy(guess, pose, sizeof guess);
        /* the log's poses as X4 (its checks refused the others, tools/run/run_record.h) */
        double est[4], gx[4], gxd[4], gxdd[4];
        if (lindy_wire_to_x4(t->pose_est, est) || lindy_wire_to_x4(g->pose, gx) || lindy_wire_to_x4(g->pose_vel, gxd) ||
            lindy_wire_to_x4(g->pose_acc, gxdd)) {
            free(gt_at);
            ident_data_free(d);
            return lindy_cfg_fail(err, (size_t)errsz, "cycle %lld: not a four-axis robot's pose", (long long)t->seq);
        }
        for (int j = 0; j < 4; j++) {
            d->x[n * 4 + j] = pose[j];
            d->tau[n * 4 + j] = d->tau_raw[n * 4 + j] = t->tau_meas[j];
            d->obs[n * 4 + j] = est[j];
            d->gx[n * 4 + j] = gx[j];
            d->gxd[n * 4 + j] = gxd[j];
            d->gxdd[n * 4 + j] = gxdd[j];
            d->gtau[n * 4 + j] = g->tau_applied[j];
        }
        for (int j = 0; j < 3; j++) {
            so += (est[j] - pose[j]) * (est[j] - pose[j]);
            sf += (gx[j] - pose[j]) * (gx[j] - pose[j]);
        }
        sor += (est[3] - pose[3]) * (est[3] - pose[3]);
        n++;
        first = 0;
        last_seq = t->seq;
    }
    free(gt_at);
    d->n = n;
    if (n < 50) {
        ident_data_free(d);
        return lindy_cfg_fail(err, (size_t)errsz, "the run has %d cycles in RUN with telemetry and ground truth, too few to identify from", n);
    }
    /* each drive's torque refresh: the longest period (and its phase) at which nearly all its changes fall;
     * the drives are staggered, so each has its own phase */
    d->tau_period = 0;
    for (int j = 0; j < 4; j++) {
        int changes = 0, period = 0;
        for (int i = 1; i < n; i++) changes += d->tau_raw[i * 4 + j] != d->tau_raw[(i - 1) * 4 + j];
        for (int per = 8; per >= 1 && !period; per--)
            for (int ph = 0; ph < per && !period; ph++) {
                int on = 0;
                for (int i = 1; i < n; i++) on += (i - ph) % per == 0 && d->tau_raw[i * 4 + j] != d->tau_raw[(i - 1) * 4 + j];
                if (changes > 0 && on >= 0.98 * changes) {
                    period = per;
                    for (int i = 0; i < n; i++) d->fresh[i * 4 + j] = (i - ph) % per == 0;
                }
            }
        if (!period) {
            ident_data_free(d);
            return lindy_cfg_fail(err, (size_t)errsz, "drive %d's torque actual changes at no regular instants (%d changes in %d cycles)", j + 1, changes, n);
        }
        d->tau_period = period > d->tau_period ? period : d->tau_period;
    }
    d->obs_rms_m = sqrt(so / n);
    d->obs_rms_rad = sqrt(sor / n);
    d->fkm_rms_m = sqrt(sf / n);
    for (int j = 0; j < 4; j++) {
        if (ident_filtfilt(d->x + j, n, 4, cutoff_hz, 1 / d->h)) {
            ident_data_free(d);
            return lindy_cfg_fail(err, (size_t)errsz, "the filter refuses cutoff %g Hz at %g Hz", cutoff_hz, 1 / d->h);
        }
        ident_diff(d->x + j, n, 4, d->h, d->xd + j, d->xdd + j);
    }
    return 0;
}

int ident_stack_build(const lindy_model_t *m, const lindy_regr_layout_t *l, int n, const double *x, const double *xd,
                      const double *xdd, const double *tau, const unsigned char *use, double shift, double vmin,
                      int skip, ident_stack_t *s, char *err, int errsz)
{
    memset(s, 0, sizeof *s);
    const int np = l->np, nq = m->nleg;
    if (!(fabs(shift) < 4) || skip < 4) return lindy_cfg_fail(err, (size_t)errsz, "bad shift %g or skip %d", shift, skip);
    int ns = 0;
    for (int i = skip; i < n - skip; i++)
        for (int q = 0; q < nq; q++) ns += !use || use[i * 4 + q];
    if (ns < 1) return lindy_cfg_fail(err, (size_t)errsz, "no samples left after dropping %d at each end", skip);
    s->np = np;
    s->nq = nq;
    s->y = malloc(sizeof *s->y * (size_t)ns * (size_t)np);
    s->tau = malloc(sizeof *s->tau * (size_t)ns);
    s->motor = malloc(sizeof *s->motor * (size_t)ns);
    if (!s->y || !s->tau || !s->motor) {
        ident_stack_free(s);
        return lindy_cfg_fail(err, (size_t)errsz, "out of memory");
    }
    static lindy_kin_t k;
    static lindy_regr_t r;
    const int i0 = (int)floor(shift);
    const double fr = shift - i0;
    int rows = 0;
    if (!(vmin >= 0)) vmin = 0;
    for (int i = skip; i < n - skip; i++) {
        int any = !use;
        for (int q = 0; q < nq && !any; q++) any = use[i * 4 + q];
        if (!any) continue;
        lindy_real_t p[4], v[4], a[4];
        const int ia = i + i0, ib = ia + 1;
        for (int j = 0; j < 4; j++) {
            p[j] = (lindy_real_t)((1 - fr) * x[ia * 4 + j] + fr * x[ib * 4 + j]);
            v[j] = (lindy_real_t)((1 - fr) * xd[ia * 4 + j] + fr * xd[ib * 4 + j]);
            a[j] = (lindy_real_t)((1 - fr) * xdd[ia * 4 + j] + fr * xdd[ib * 4 + j]);
        }
        if (lindy_kin_state(m, p, v, a, &k) != LINDY_OK || lindy_regressor(m, &k, l, &r) != LINDY_OK) {
            ident_stack_free(s);
            return lindy_cfg_fail(err, (size_t)errsz, "the regressor failed at sample %d (pose %.4f %.4f %.4f %.4f)", i, p[0], p[1], p[2], p[3]);
        }
        for (int q = 0; q < nq; q++) {
            if ((use && !use[i * 4 + q]) || fabs((double)k.qd[q]) < vmin) continue;
            memcpy(&s->y[(size_t)rows * (size_t)np], &r.y[q * np], sizeof(double) * (size_t)np);
            s->motor[rows] = q;
            s->tau[rows] = tau[i * 4 + q];
            rows++;
        }
    }
    s->rows = rows;
    return 0;
}

void ident_stack_free(ident_stack_t *s)
{
    free(s->y);
    free(s->tau);
    free(s->motor);
    memset(s, 0, sizeof *s);
}

double ident_nrmse(const ident_stack_t *s, const double *pi, double *per_motor)
{
    double se[LINDY_NQ_MAX] = { 0 }, lo[LINDY_NQ_MAX], hi[LINDY_NQ_MAX];
    int c[LINDY_NQ_MAX] = { 0 };
    for (int q = 0; q < LINDY_NQ_MAX; q++) {
        lo[q] = HUGE_VAL;
        hi[q] = -HUGE_VAL;
    }
    for (int r = 0; r < s->rows; r++) {
        double p = 0;
        for (int j = 0; j < s->np; j++) p += s->y[(size_t)r * (size_t)s->np + (size_t)j] * pi[j];
        const int q = s->motor[r];
        se[q] += (p - s->tau[r]) * (p - s->tau[r]);
        lo[q] = fmin(lo[q], s->tau[r]);
        hi[q] = fmax(hi[q], s->tau[r]);
        c[q]++;
    }
    double mx = 0;
    for (int q = 0; q < s->nq; q++) {
        per_motor[q] = c[q] && hi[q] > lo[q] ? sqrt(se[q] / c[q]) / (hi[q] - lo[q]) : 0;
        mx = fmax(mx, per_motor[q]);
    }
    return mx;
}
