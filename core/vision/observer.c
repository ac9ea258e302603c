/* Sequential VVS observer (thesis 3.2.2.5-3.2.2.8, 3.2.3); see observer.h. */
#include "observer.h"

#include <math.h>
#include <string.h>

#include "kin/fkm.h"
#include "la/qr_stream.h"
#include "la/spd.h"
#include "lindy_vec.h"
#include "vision/edge_kin.h"
#include "vision/rod.h"
#include "vision/vvs_rows.h"

#define NP LINDY_NPOSE

/* The stacked system goes to core/la whole: dls for the thesis variant, Cholesky for the filter. */
_Static_assert(LINDY_OBS_MAX_ROWS <= LINDY_LA_MAX_ROWS, "observer rows exceed LINDY_LA_MAX_ROWS");
_Static_assert(LINDY_OBS_MAX_STATES <= LINDY_LA_MAX_COLS, "observer states exceed LINDY_LA_MAX_COLS");

void lindy_obs_defaults(lindy_obs_opts_t *o)
{
    o->window = 4;
    o->rois_per_update = 1;
    o->evolution = LINDY_OBS_CONST_ACCEL;
    o->velocity = LINDY_OBS_VEL_FILTER;
    o->damping = LINDY_R(1e-3);
    o->gain = 1;
    o->period_s = (lindy_real_t)(1e-6 * LINDY_PERIOD_US);
    o->exposure_time = 1;
    o->accel_prior = 1;
    o->fusion = 0;
    o->image_sigma_px = LINDY_R(0.3);
    o->accel_noise[0] = 5;
    o->accel_noise[1] = 50;
    o->jerk_noise[0] = 4000;
    o->jerk_noise[1] = 40000;
    o->encoder_sigma_rad = LINDY_R(2.5e-5);
    o->model_sigma_rad = LINDY_R(2e-4);
    o->div_resid_px = 3;
    o->div_count = 10;
}

static int finite_pos(lindy_real_t v) { return isfinite(v) && v > 0; }

int lindy_obs_check_opts(const lindy_obs_opts_t *o)
{
    if (!o || o->window < 1 || o->window > LINDY_OBS_MAX_WINDOW) return LINDY_ERR_ARG;
    if (o->rois_per_update < 1 || o->rois_per_update > o->window) return LINDY_ERR_ARG;
    if (o->evolution != LINDY_OBS_CONST_VEL && o->evolution != LINDY_OBS_CONST_ACCEL) return LINDY_ERR_ARG;
    if (o->velocity != LINDY_OBS_VEL_FILTER && o->velocity != LINDY_OBS_VEL_THESIS) return LINDY_ERR_ARG;
    if (!isfinite(o->damping) || o->damping < 0 || !finite_pos(o->period_s)) return LINDY_ERR_ARG;
    if (!finite_pos(o->gain) || o->gain > 1) return LINDY_ERR_ARG;
    if (!finite_pos(o->image_sigma_px) || !finite_pos(o->encoder_sigma_rad)) return LINDY_ERR_ARG;
    for (int i = 0; i < 2; i++)
        if (!finite_pos(o->accel_noise[i]) || !finite_pos(o->jerk_noise[i])) return LINDY_ERR_ARG;
    if (!isfinite(o->model_sigma_rad) || o->model_sigma_rad < 0) return LINDY_ERR_ARG;
    if (!finite_pos(o->div_resid_px) || o->div_count < 1) return LINDY_ERR_ARG;
    if ((o->exposure_time | o->accel_prior | o->fusion) & ~1) return LINDY_ERR_ARG;
    return LINDY_OK;
}

int lindy_obs_init(lindy_obs_t *ob, const lindy_model_t *m, const lindy_camera_t *cam, const lindy_obs_opts_t *o,
                   lindy_scratch_t *scratch)
{
    if (!ob || !m || !cam || !scratch || lindy_obs_check_opts(o) != LINDY_OK) return LINDY_ERR_ARG;
    if (m->nleg != LINDY_NPOSE || m->npose != LINDY_NPOSE) return LINDY_ERR_ARG; /* its states are all of X4 */
    memset(ob, 0, sizeof *ob);
    ob->model = m;
    ob->cam = cam;
    ob->scratch = scratch;
    ob->o = *o;
    ob->nstates = o->evolution == LINDY_OBS_CONST_ACCEL && !o->accel_prior ? 3 * NP : 2 * NP;
    return LINDY_OK;
}

int lindy_obs_start(lindy_obs_t *ob, int64_t t_us, const lindy_real_t q[LINDY_NQ_MAX], const lindy_real_t *qd,
                    const lindy_real_t *guess)
{
    if (!ob || !ob->model || !q) return LINDY_ERR_ARG;
    const lindy_model_t *m = ob->model;
    lindy_real_t x[NP], xd[NP] = { 0 };
    lindy_fkm_info_t info;
    int rc = lindy_fkm(m, q, guess ? guess : m->p.home, NULL, &ob->scratch->kin, &ob->scratch->work, x, &info);
    if (rc != LINDY_OK) return rc;
    if (qd) {
        const lindy_real_t zero[NP] = { 0 };
        rc = lindy_kin_dkm1(m, zero, &ob->scratch->kin);
        if (rc != LINDY_OK) return rc;
        /* q-dot = M_q X-dot (3.115) */
        rc = lindy_la_solve(xd, ob->scratch->kin.mq, qd, NP, 0, &ob->scratch->work, NULL);
        if (rc != LINDY_OK) return rc;
    }
    memcpy(ob->x, x, sizeof x);
    memcpy(ob->xd, xd, sizeof xd);
    memset(ob->xdd, 0, sizeof ob->xdd);
    /* Started at rest from the encoders: the pose to the model's accuracy, small rates. */
    static const lindy_real_t sd0[3][2] = { { LINDY_R(1e-3), LINDY_R(1e-2) }, { LINDY_R(1e-2), LINDY_R(0.1) },
                                            { 1, 10 } };
    const int n = ob->nstates;
    memset(ob->cov, 0, sizeof ob->cov);
    for (int i = 0; i < n; i++) {
        const lindy_real_t sd = sd0[i / NP][(i % NP) == 3];
        ob->cov[i * n + i] = sd * sd;
    }
    ob->t_us = t_us;
    ob->grid_t0_us = t_us;
    ob->hist_next = ob->hist_count = 0;
    memset(&ob->stats, 0, sizeof ob->stats);
    ob->diverged = 0;
    ob->started = 1;
    return LINDY_OK;
}

/* U of sqrt(w) P*^T (3.15-3.16): the side's rows folded into 3 x 3. */
static int compress_side(const lindy_edge_side_t *sd, lindy_real_t u[3][3])
{
    lindy_real_t rows[LINDY_EDGE_MAX_POINTS * 3];
    int m = 0;
    for (int i = 0; i < sd->npoints && i < LINDY_EDGE_MAX_POINTS; i++) {
        const lindy_real_t w = sd->weight[i];
        if (!(w > 0)) continue;
        const lindy_real_t sw = LINDY_SQRT(w);
        rows[m * 3 + 0] = sw * sd->xy[i][0];
        rows[m * 3 + 1] = sw * sd->xy[i][1];
        rows[m * 3 + 2] = sw;
        if (!isfinite(rows[m * 3]) || !isfinite(rows[m * 3 + 1])) return LINDY_ERR_NONFINITE;
        m++;
    }
    if (m < 3) return 0;
    lindy_qrs_t q;
    if (lindy_qrs_from_rows(&q, rows, m, 3) != LINDY_OK) return 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) u[i][j] = j >= i ? q.r[i][j] : 0;
    return m;
}

int lindy_obs_push(lindy_obs_t *ob, int leg, int rod, int64_t t_us, const lindy_edge_result_t *fit)
{
    if (!ob || !ob->model || !fit || lindy_rod_count(ob->model, leg) == 0 || (rod != 0 && rod != 1)) return LINDY_ERR_ARG;
    lindy_obs_roi_t r;
    memset(&r, 0, sizeof r);
    r.leg = leg;
    r.rod = rod;
    r.t_us = t_us;
    if (!ob->o.exposure_time) {
        /* The thesis's uniform acquisition grid t_c - i T_c (3.17). */
        const int64_t T = (int64_t)llround((double)ob->o.period_s * 1e6);
        const int64_t k = (t_us - ob->grid_t0_us + T / 2) / T;
        r.t_us = ob->grid_t0_us + k * T;
    }
    for (int s = 0; s < 2; s++) {
        if (!fit->side[s].found) continue;
        const int m = compress_side(&fit->side[s], r.u[s]);
        if (m < 0) return m;
        if (m == 0) continue;
        r.found[s] = 1;
        r.npoints[s] = m;
        r.nsides++;
    }
    ob->hist[ob->hist_next] = r;
    ob->hist_next = (ob->hist_next + 1) % LINDY_OBS_MAX_WINDOW;
    if (ob->hist_count < LINDY_OBS_MAX_WINDOW) ob->hist_count++;
    ob->stats.rois++;
    if (r.nsides == 0) {
        ob->stats.rois_no_edges++;
        if (++ob->stats.empty_in_row >= ob->o.div_count) ob->diverged = 1;
    } else {
        ob->stats.empty_in_row = 0;
    }
    return LINDY_OK;
}

/* Acceleration that drives the evolution: commanded (b), the filter's own, or none. */
static void evolution_accel(const lindy_obs_t *ob, const lindy_real_t *accel, lindy_real_t a[NP])
{
    const int thesis = ob->o.velocity == LINDY_OBS_VEL_THESIS;
    for (int j = 0; j < NP; j++) {
        if (thesis) a[j] = 0;
        else if (ob->nstates > 2 * NP) a[j] = ob->xdd[j];
        else if (ob->o.accel_prior && accel) a[j] = accel[j];
        else a[j] = 0;
    }
}

void lindy_obs_predict(const lindy_obs_t *ob, int64_t t_us, const lindy_real_t *accel, lindy_real_t x[NP],
                       lindy_real_t xd[NP])
{
    lindy_real_t a[NP];
    evolution_accel(ob, accel, a);
    const lindy_real_t dt = (lindy_real_t)(t_us - ob->t_us) * LINDY_R(1e-6);
    for (int j = 0; j < NP; j++) {
        x[j] = ob->x[j] + dt * ob->xd[j] + LINDY_R(0.5) * dt * dt * a[j]; /* thesis (3.48) */
        xd[j] = ob->xd[j] + dt * a[j];
    }
}

typedef struct {
    int ncol;         /* unknowns: 4, 8 or 12, in blocks of NP */
    lindy_real_t tw;  /* window length scaling the later blocks */
    lindy_real_t wi;  /* whitening of image rows */
    int rows;
    lindy_real_t resid2;
    long npts;
} system_t;

/* Appends one block row set: coefficient c[k] on the k-th block of unknowns. */
static void add_rows(lindy_obs_t *ob, system_t *sy, const lindy_real_t g[NP], lindy_real_t rhs, const lindy_real_t c[3])
{
    lindy_obs_work_t *w = &ob->scratch->stage.obs;
    lindy_real_t *row = &w->a[sy->rows * sy->ncol];
    for (int blk = 0; blk * NP < sy->ncol; blk++)
        for (int j = 0; j < NP; j++) row[blk * NP + j] = c[blk] * g[j];
    w->b[sy->rows] = rhs;
    sy->rows++;
}

/* The 3 rows of one side: U M_s (sum c_k u_k) = -U n (3.13, 3.27), scaled by w. */
static void side_rows(lindy_obs_t *ob, system_t *sy, const lindy_real_t u[3][3], const lindy_real_t *ms,
                      const lindy_real_t n[3], const lindy_real_t c[3], lindy_real_t w)
{
    for (int r = 0; r < 3; r++) {
        lindy_real_t un = 0, ug[NP] = { 0 };
        for (int k = r; k < 3; k++) {
            un += u[r][k] * n[k];
            for (int j = 0; j < NP; j++) ug[j] += u[r][k] * ms[k * NP + j];
        }
        for (int j = 0; j < NP; j++) ug[j] *= w * sy->wi;
        add_rows(ob, sy, ug, -w * sy->wi * un, c);
        sy->resid2 += un * un;
    }
}

/* Coefficients of the unknown blocks for an instant t (see observer.h); d = (t - t_new) / T_w <= 0.
 * Filter: dX + tau dXdot + tau^2/2 dXddot. Thesis: the rows of L_e (3.27) with H(t, tau) of (3.24),
 * [M_n, tau/2 M_n] for a sub-image tau before the estimate, on [T Xdot_u, T Xddot_u T_w]. */
static void coefficients(const lindy_obs_t *ob, const system_t *sy, int64_t t_us, int64_t t_new, lindy_real_t c[3])
{
    const lindy_real_t d = (lindy_real_t)(t_us - t_new) * LINDY_R(1e-6) / sy->tw;
    c[0] = 1;
    if (ob->o.velocity == LINDY_OBS_VEL_THESIS) {
        c[1] = LINDY_R(0.5) * d; /* thesis (3.24) */
        c[2] = 0;
    } else {
        c[1] = d;
        c[2] = LINDY_R(0.5) * d * d;
    }
}

/* The image rows of the held ROIs, edges evolved back from the pose in the scratch kin. */
static int image_rows(lindy_obs_t *ob, system_t *sy, int64_t t_new, const lindy_real_t xdm[NP], const lindy_real_t a[NP])
{
    const int k = ob->hist_count < ob->o.window ? ob->hist_count : ob->o.window;
    /* In the filter every ROI serves in K / rois_per_update updates: weight rois_per_update / K
     * keeps its information counted once. */
    const lindy_real_t w = ob->o.velocity == LINDY_OBS_VEL_FILTER
                               ? LINDY_SQRT((lindy_real_t)ob->o.rois_per_update / (lindy_real_t)k) : 1;
    for (int i = 0; i < k; i++) {
        const lindy_obs_roi_t *h = &ob->hist[(ob->hist_next - 1 - i + 2 * LINDY_OBS_MAX_WINDOW) % LINDY_OBS_MAX_WINDOW];
        if (!h->nsides) continue;
        lindy_edge_kin_t ek;
        const int rc = lindy_rod_edges(ob->model, ob->cam, &ob->scratch->kin, h->leg, h->rod, &ek);
        if (rc != LINDY_OK) return rc;
        const lindy_real_t tau = (lindy_real_t)(h->t_us - t_new) * LINDY_R(1e-6);
        lindy_real_t dx[NP];
        for (int j = 0; j < NP; j++)
            dx[j] = tau * xdm[j] + LINDY_R(0.5) * tau * tau * a[j]; /* thesis (3.18), (3.21) */
        lindy_real_t c[3] = { 0, 0, 0 };
        coefficients(ob, sy, h->t_us, t_new, c);
        for (int s = 0; s < 2; s++) {
            if (!h->found[s]) continue;
            lindy_real_t n[3];
            for (int r = 0; r < 3; r++) {
                n[r] = ek.n[s][r];
                for (int j = 0; j < NP; j++) n[r] += ek.mn[s][r * NP + j] * dx[j]; /* thesis (3.19)-(3.20) */
            }
            side_rows(ob, sy, h->u[s], ek.mn[s], n, c, w);
            sy->npts += h->npoints[s];
        }
    }
    return LINDY_OK;
}

/* Encoder rows q_meas - IKM(X) ~ M_q (sum c_k u_k) (thesis 5.2.2). */
static void encoder_rows(lindy_obs_t *ob, system_t *sy, const lindy_obs_input_t *in, int64_t t_new,
                         const lindy_real_t xdm[NP])
{
    const lindy_real_t sq = LINDY_SQRT(ob->o.encoder_sigma_rad * ob->o.encoder_sigma_rad +
                                       ob->o.model_sigma_rad * ob->o.model_sigma_rad);
    const lindy_real_t wq = LINDY_R(1.0) / sq;
    const lindy_real_t tau = (lindy_real_t)(in->q_t_us - t_new) * LINDY_R(1e-6);
    lindy_real_t c[3] = { 0, 0, 0 };
    coefficients(ob, sy, in->q_t_us, t_new, c);
    for (int l = 0; l < ob->model->nleg; l++) {
        const lindy_real_t *mq = &ob->scratch->kin.mq[l * NP];
        lindy_real_t qp = ob->scratch->kin.q[l], g[NP];
        for (int j = 0; j < NP; j++) qp += tau * mq[j] * xdm[j];
        for (int j = 0; j < NP; j++) g[j] = wq * mq[j];
        add_rows(ob, sy, g, wq * (in->q[l] - qp), c);
    }
}


/* The solver's unknowns are u = D ds with D = diag(1, T_w, T_w^2) by block, so cov(u) = D P D. */
static lindy_real_t state_scale(const system_t *sy, int i)
{
    return i < NP ? 1 : (i < 2 * NP ? sy->tw : sy->tw * sy->tw);
}

/* Covariance prediction P- = F P F^T + Q over dt, per pose axis (white
 * acceleration for 8 states, white jerk for 12), into p (ob->cov is kept until
 * the update has succeeded, with no copy on the stack). F = I + dt S + dt^2/2 S^2
 * with S the shift by one block, so each row of F has its entries at i, i + NP
 * and i + 2 NP: the products add only those, in the order a full product would
 * (the zero terms it adds change nothing). */
static LINDY_NOINLINE void predict_cov(const lindy_obs_t *ob, lindy_real_t dt, lindy_real_t *p)
{
    const int n = ob->nstates, nb = n / NP;
    const lindy_real_t f2 = LINDY_R(0.5) * dt * dt;
    lindy_real_t fp[LINDY_OBS_MAX_STATES * LINDY_OBS_MAX_STATES];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            lindy_real_t s = 0;
            s += ob->cov[i * n + j];
            if (i + NP < n) s += dt * ob->cov[(i + NP) * n + j];
            if (i + 2 * NP < n) s += f2 * ob->cov[(i + 2 * NP) * n + j];
            fp[i * n + j] = s;
        }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            lindy_real_t s = 0;
            s += fp[i * n + j];
            if (j + NP < n) s += fp[i * n + j + NP] * dt;
            if (j + 2 * NP < n) s += fp[i * n + j + 2 * NP] * f2;
            p[i * n + j] = s;
        }
    const lindy_real_t d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
    for (int j = 0; j < NP; j++) {
        const int rot = j == 3;
        if (nb == 2) {
            const lindy_real_t q = ob->o.accel_noise[rot] * ob->o.accel_noise[rot];
            const lindy_real_t qm[2][2] = { { d4 / 4, d3 / 2 }, { d3 / 2, d2 } };
            for (int a = 0; a < 2; a++)
                for (int b = 0; b < 2; b++) p[(a * NP + j) * n + b * NP + j] += q * qm[a][b];
        } else {
            const lindy_real_t q = ob->o.jerk_noise[rot] * ob->o.jerk_noise[rot];
            const lindy_real_t qm[3][3] = { { d5 / 20, d4 / 8, d3 / 6 }, { d4 / 8, d3 / 3, d2 / 2 },
                                            { d3 / 6, d2 / 2, dt } };
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) p[(a * NP + j) * n + b * NP + j] += q * qm[a][b];
        }
    }
}

/* Filter correction: (A^T A + P_u^-1) u = A^T b in the scaled unknowns. h holds the
 * predicted covariance on entry and the corrected one on success. Out of line, like
 * predict_cov(), so that their matrices are not on the stack of the other solves. */
static LINDY_NOINLINE int filter_solve(lindy_obs_work_t *w, const system_t *sy, lindy_real_t *u)
{
    const int n = sy->ncol;
    lindy_real_t pu[LINDY_OBS_MAX_STATES * LINDY_OBS_MAX_STATES];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            pu[i * n + j] = w->h[i * n + j] * state_scale(sy, i) * state_scale(sy, j);
    int rc = lindy_spd_chol(pu, n);
    if (rc != LINDY_OK) return rc;
    lindy_spd_inverse(pu, n, w->h); /* prior information */
    lindy_real_t g[LINDY_OBS_MAX_STATES] = { 0 };
    for (int r = 0; r < sy->rows; r++) {
        const lindy_real_t *row = &w->a[r * n];
        for (int i = 0; i < n; i++) {
            if (row[i] == 0) continue;
            g[i] += row[i] * w->b[r];
            for (int j = i; j < n; j++) w->h[i * n + j] += row[i] * row[j];
        }
    }
    /* A^T A is symmetric: its lower half is the upper one (the same products in the same order) */
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) w->h[j * n + i] = w->h[i * n + j];
    rc = lindy_spd_chol(w->h, n);
    if (rc != LINDY_OK) return rc;
    lindy_spd_solve(w->h, n, g, u);
    lindy_spd_inverse(w->h, n, pu);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) w->h[i * n + j] = pu[i * n + j] / (state_scale(sy, i) * state_scale(sy, j));
    return LINDY_OK;
}

/* New state from the solution u (scaled unknowns). */
static void apply_update(lindy_obs_t *ob, const system_t *sy, const lindy_real_t u[LINDY_OBS_MAX_STATES],
                         int64_t t_new, const lindy_real_t xm[NP], const lindy_real_t xdm[NP], const lindy_real_t a[NP])
{
    const lindy_real_t dt = (lindy_real_t)(t_new - ob->t_us) * LINDY_R(1e-6);
    const lindy_real_t T = dt > 0 ? dt : ob->o.period_s;
    for (int j = 0; j < NP; j++) {
        if (ob->o.velocity == LINDY_OBS_VEL_FILTER) {
            ob->x[j] = xm[j] + u[j];
            ob->xd[j] = xdm[j] + u[NP + j] / sy->tw;
            ob->xdd[j] = sy->ncol > 2 * NP ? a[j] + u[2 * NP + j] / (sy->tw * sy->tw) : a[j];
        } else {
            /* u solves L_e u = -e in units of T; the law (3.30) is gain = lambda T times it */
            const lindy_real_t step = ob->o.gain * u[j];
            ob->x[j] += step;     /* thesis (3.53): X += T Xdot_u */
            ob->xd[j] = step / T; /* thesis 3.2.3.3: Xdot = Xdot_u, the pose step over T */
            ob->xdd[j] = sy->ncol > NP ? ob->o.gain * u[NP + j] / (sy->tw * T) : 0; /* Xddot_u */
        }
    }
    ob->t_us = t_new;
}

static void monitor(lindy_obs_t *ob, const system_t *sy)
{
    ob->stats.rows = sy->rows;
    if (sy->npts <= 0) return;
    ob->stats.resid_px = LINDY_SQRT(sy->resid2 / (lindy_real_t)sy->npts) * ob->cam->p.fx;
    if (ob->stats.resid_px > ob->o.div_resid_px) {
        if (++ob->stats.bad_in_row >= ob->o.div_count) ob->diverged = 1;
    } else {
        ob->stats.bad_in_row = 0;
    }
}

static int solve(lindy_obs_t *ob, const system_t *sy, lindy_real_t *u)
{
    lindy_obs_work_t *w = &ob->scratch->stage.obs;
    int rc;
    if (ob->o.velocity == LINDY_OBS_VEL_FILTER) {
        rc = filter_solve(w, sy, u);
    } else {
        if (sy->rows == 0) return LINDY_OK;
        const lindy_real_t mu = ob->o.damping * lindy_vvs_max_col_norm(w->a, sy->rows, sy->ncol);
        rc = lindy_la_dls(u, w->a, w->b, sy->rows, sy->ncol, mu, &ob->scratch->work, NULL); /* thesis (3.31)-(3.32) */
        if (rc == LINDY_ERR_RANK) rc = LINDY_OK;
    }
    if (rc != LINDY_OK) return rc;
    for (int j = 0; j < sy->ncol; j++)
        if (!isfinite(u[j])) return LINDY_ERR_NONFINITE;
    return LINDY_OK;
}

int lindy_obs_update(lindy_obs_t *ob, const lindy_obs_input_t *in)
{
    if (!ob || !ob->started || ob->hist_count == 0) return LINDY_ERR_ARG;
    const lindy_obs_roi_t *newest = &ob->hist[(ob->hist_next - 1 + LINDY_OBS_MAX_WINDOW) % LINDY_OBS_MAX_WINDOW];
    const int64_t t_new = newest->t_us;
    if (t_new < ob->t_us) return LINDY_ERR_ARG;
    const lindy_model_t *m = ob->model;
    const int thesis = ob->o.velocity == LINDY_OBS_VEL_THESIS;
    /* The thesis's first estimate uses the first K sub-images together (3.2.3.3). */
    if (thesis && ob->hist_count < ob->o.window) return LINDY_OK;
    lindy_real_t a[NP], xm[NP], xdm[NP];
    evolution_accel(ob, in ? in->accel : NULL, a);
    if (thesis) {
        memcpy(xm, ob->x, sizeof xm);
        memcpy(xdm, ob->xd, sizeof xdm);
    } else {
        lindy_obs_predict(ob, t_new, in ? in->accel : NULL, xm, xdm);
    }
    int rc = lindy_kin_ikm(m, xm, &ob->scratch->kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1(m, xdm, &ob->scratch->kin);
    if (rc != LINDY_OK) { ob->stats.solve_errors++; return rc; }

    system_t sy = { 0 };
    sy.ncol = thesis ? (ob->o.evolution == LINDY_OBS_CONST_VEL ? NP : 2 * NP) : ob->nstates;
    const int k = ob->hist_count < ob->o.window ? ob->hist_count : ob->o.window;
    /* the window's length in time: k ROIs, rois_per_update of them at each instant */
    sy.tw = (lindy_real_t)((k + ob->o.rois_per_update - 1) / ob->o.rois_per_update) * ob->o.period_s;
    sy.wi = ob->cam->p.fx / ob->o.image_sigma_px;
    rc = image_rows(ob, &sy, t_new, xdm, a);
    if (rc != LINDY_OK) { ob->stats.solve_errors++; return rc; }
    const int image = sy.rows;
    if (ob->o.fusion && in && in->q) encoder_rows(ob, &sy, in, t_new, xdm);
    monitor(ob, &sy);
    lindy_real_t *h = ob->scratch->stage.obs.h;
    if (!thesis) predict_cov(ob, (lindy_real_t)(t_new - ob->t_us) * LINDY_R(1e-6), h);
    lindy_real_t u[LINDY_OBS_MAX_STATES] = { 0 };
    rc = solve(ob, &sy, u);
    if (rc != LINDY_OK) {
        ob->stats.solve_errors++; /* the covariance is untouched: only h held the new one */
        return rc;
    }
    /* n x n only: the rest of h holds whatever last used the scratch; cov's rest stays 0 */
    if (!thesis) memcpy(ob->cov, h, (size_t)(ob->nstates * ob->nstates) * sizeof *h);
    if (image == 0 && thesis) {
        ob->t_us = t_new; /* nothing seen: the thesis variant holds its pose */
    } else {
        apply_update(ob, &sy, u, t_new, xm, xdm, a);
    }
    ob->stats.updates++;
    return LINDY_OK;
}
