/* Accuracy figures; see observe_metrics.h. */
#include "observe_metrics.h"

#include "nearest.h"

#include <math.h>
#include <stdlib.h>

static double dist3(const double a[3], const double b[3]) { return lindy_nearest_dist(a, b); }

/* h(A, B) of (3.57) over the positions, and the theta error at the matches: for each sample of
 * one path its nearest of the other (nearest.h: what the full scan finds, the earliest on a
 * tie). Returns -1 when the tree cannot be allocated. */
static int directed(const lindy_observe_sample_t *s, int i0, int n, int est_to_true, double *h, double *hth)
{
    const int m = n - i0;
    double *other = malloc((size_t)m * 3 * sizeof *other);
    lindy_nearest_t t;
    if (!other) return -1;
    for (int j = 0; j < m; j++)
        for (int a = 0; a < 3; a++) other[3 * j + a] = est_to_true ? s[i0 + j].tru[a] : s[i0 + j].est[a];
    if (lindy_nearest_build(&t, other, 3, m)) {
        free(other);
        return -1;
    }
    for (int i = i0; i < n; i++) {
        const double *a = est_to_true ? s[i].est : s[i].tru;
        double best;
        const int bj = i0 + lindy_nearest_query(&t, a, &best);
        if (best > *h) *h = best;
        const double dth = fabs((est_to_true ? s[i].est[3] : s[i].tru[3]) - (est_to_true ? s[bj].tru[3] : s[bj].est[3]));
        if (dth > *hth) *hth = dth;
    }
    lindy_nearest_free(&t);
    free(other);
    return 0;
}

void lindy_observe_metrics(const lindy_observe_sample_t *s, int n, double from_s, lindy_observe_metrics_t *m)
{
    *m = (lindy_observe_metrics_t){ 0 };
    int i0 = 0;
    while (i0 < n && s[i0].t_s < from_s) i0++;
    double sp = 0, sr = 0, sv = 0, sw = 0;
    for (int i = i0; i < n; i++) {
        const double e = dist3(s[i].est, s[i].tru);
        const double v = dist3(s[i].est_d, s[i].tru_d);
        sp += e * e;
        sr += (s[i].est[3] - s[i].tru[3]) * (s[i].est[3] - s[i].tru[3]);
        sv += v * v;
        sw += (s[i].est_d[3] - s[i].tru_d[3]) * (s[i].est_d[3] - s[i].tru_d[3]);
        if (e > m->pos_err_max_m) m->pos_err_max_m = e;
    }
    m->n = n - i0;
    if (m->n <= 0) return;
    m->pos_rmse_m = sqrt(sp / m->n); /* thesis (3.55) */
    m->rot_rmse_rad = sqrt(sr / m->n);
    m->vel_rmse_mps = sqrt(sv / m->n);
    m->angvel_rmse_radps = sqrt(sw / m->n);
    double h1 = 0, h2 = 0, t1 = 0, t2 = 0;
    if (directed(s, i0, n, 1, &h1, &t1) || directed(s, i0, n, 0, &h2, &t2)) {
        m->pos_hausdorff_m = m->rot_hausdorff_rad = NAN; /* no memory: not known, said as null */
        return;
    }
    m->pos_hausdorff_m = h1 > h2 ? h1 : h2; /* thesis (3.56) */
    m->rot_hausdorff_rad = t1 > t2 ? t1 : t2;
}

int lindy_observe_write_csv(FILE *f, const lindy_observe_sample_t *s, int n)
{
    if (fprintf(f, "t_s,leg,rod,x,y,z,th,vx,vy,vz,w,tx,ty,tz,tth,tvx,tvy,tvz,tw,pred_err_px,sides,resid_px,d_m\n") < 0)
        return -1;
    for (int i = 0; i < n; i++) {
        const lindy_observe_sample_t *p = &s[i];
        if (fprintf(f, "%.6f,%d,%d", p->t_s, p->leg, p->rod) < 0) return -1;
        for (int j = 0; j < 4; j++) fprintf(f, ",%.9g", p->est[j]);
        for (int j = 0; j < 4; j++) fprintf(f, ",%.9g", p->est_d[j]);
        for (int j = 0; j < 4; j++) fprintf(f, ",%.9g", p->tru[j]);
        for (int j = 0; j < 4; j++) fprintf(f, ",%.9g", p->tru_d[j]);
        if (fprintf(f, ",%.4f,%d,%.4f,%.5f\n", p->pred_err_px, p->sides, p->resid_px, p->d_m) < 0) return -1;
    }
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double lindy_observe_percentile(double *v, int n, double q)
{
    if (!v || n <= 0) return 0;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    const int i = (int)floor(q * (n - 1) + 0.5);
    return v[i < 0 ? 0 : i >= n ? n - 1 : i];
}

int lindy_observe_write_observer(FILE *f, const lindy_observe_metrics_t *m, const lindy_obs_t *obs,
                                 const lindy_edge_opts_t *edge, const lindy_roipred_opts_t *roi, long update_errors)
{
    if (!f || !m || !obs || !edge || !roi) return -1;
    const lindy_obs_opts_t *o = &obs->o;
    const int n = fprintf(
        f,
        "  \"observer\": {\"pos_rmse_m\": %.6g, \"pos_hausdorff_m\": %.6g, \"rot_rmse_rad\": %.6g, "
        "\"rot_hausdorff_rad\": %.6g, \"vel_rmse_mps\": %.6g, \"angvel_rmse_radps\": %.6g,\n"
        "               \"pos_err_max_m\": %.6g, \"estimates\": %d, \"update_errors\": %ld, \"diverged\": %s,\n"
        "               \"variant\": \"%s\", \"evolution\": \"%s\", \"window\": %d, \"fusion\": \"%s\", "
        "\"timestamps\": \"%s\", \"accel_prior\": %s, \"robust\": %s, \"roi_schedule\": \"%s\"},\n",
        m->pos_rmse_m, m->pos_hausdorff_m, m->rot_rmse_rad, m->rot_hausdorff_rad, m->vel_rmse_mps, m->angvel_rmse_radps,
        m->pos_err_max_m, m->n, update_errors, obs->diverged ? "true" : "false",
        o->velocity == LINDY_OBS_VEL_THESIS ? "thesis" : "filter",
        o->evolution == LINDY_OBS_CONST_ACCEL ? "const_accel" : "const_vel", o->window, o->fusion ? "encoders" : "none",
        o->exposure_time ? "exposure" : "nominal", o->accel_prior ? "true" : "false", edge->robust ? "true" : "false",
        roi->schedule == LINDY_ROIPRED_FIXED ? "fixed" : "alternate");
    return n < 0 ? -1 : 0;
}

int lindy_observe_truth_init(lindy_observe_truth_t *t, int cap)
{
    if (!t || cap < 2) return -1;
    t->s = calloc((size_t)cap, sizeof *t->s);
    t->cap = t->s ? cap : 0;
    t->n = t->next = 0;
    return t->s ? 0 : -1;
}

void lindy_observe_truth_free(lindy_observe_truth_t *t)
{
    if (!t) return;
    free(t->s);
    t->s = NULL;
    t->cap = t->n = t->next = 0;
}

void lindy_observe_truth_push(lindy_observe_truth_t *t, const lindy_plant_state_t *s)
{
    if (!t || !s || t->cap <= 0) return;
    t->s[t->next] = *s;
    t->next = (t->next + 1) % t->cap;
    if (t->n < t->cap) t->n++;
}

const lindy_plant_state_t *lindy_observe_truth_newest(const lindy_observe_truth_t *t)
{
    return t && t->n > 0 ? &t->s[(t->next - 1 + t->cap) % t->cap] : NULL;
}

int lindy_observe_truth_at(const lindy_observe_truth_t *t, double t_s, double x[4], double xd[4])
{
    if (!t || !x || !xd) return -1;
    for (int i = 1; i < t->n; i++) {
        const lindy_plant_state_t *b = &t->s[(t->next - i + t->cap) % t->cap];
        const lindy_plant_state_t *a = &t->s[(t->next - i - 1 + t->cap) % t->cap];
        if (a->t_s <= t_s + 1e-12 && t_s <= b->t_s + 1e-12) {
            const double w = b->t_s > a->t_s ? (t_s - a->t_s) / (b->t_s - a->t_s) : 0;
            for (int j = 0; j < 4; j++) {
                x[j] = a->pose[j] + w * (b->pose[j] - a->pose[j]);
                xd[j] = a->pose_d[j] + w * (b->pose_d[j] - a->pose_d[j]);
            }
            return 0;
        }
    }
    return -1;
}
