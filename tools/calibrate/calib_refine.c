/* Non-linear refinement of the camera-robot calibration (calib_refine.h). */
#include "calib_refine.h"

#include <math.h>
#include <string.h>

#include "calib_la.h"
#include "calib_linear.h"
#include "lindy_vec.h"
#include "vision/edge_kin.h"

#define NP LINDY_CALIB_NPARAM
/* Residuals of one edge: its contour points, or its (at most 2) axis points for (4.2). */
#define MAXPT (LINDY_CALIB_MAX_POINTS > 2 ? LINDY_CALIB_MAX_POINTS : 2)

/* The camera being estimated: the extrinsics of camera.h and the six intrinsics. */
typedef struct {
    lindy_real_t rot[9], pos[3];
    lindy_real_t in[6]; /* fx, fy, cx, cy, k1, k2 */
} model_t;

/* Central-difference steps: about eps^(1/3) of each parameter's scale (1 rad,
 * 1 m, 500 px, 1), which balances truncation against rounding. */
static const lindy_real_t k_step[NP] = { 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-3, 1e-3, 1e-3, 1e-3, 1e-6, 1e-6 };

void lindy_calib_refine_defaults(lindy_calib_refine_opts_t *o)
{
    o->resid = LINDY_CALIB_RES_IMAGE;
    o->free_intr = 0;
    o->points = LINDY_CALIB_POINTS_B;
    o->max_iter = 100;
    o->huber_k = LINDY_R(1.345);
    o->trim_k = LINDY_R(3.0);
    o->trim_passes = 3;
    o->min_scale = LINDY_R(0.02);
    o->rel_tol = LINDY_R(1e-14);
}

static int check_opts(const lindy_calib_refine_opts_t *o)
{
    if (o->resid != LINDY_CALIB_RES_IMAGE && o->resid != LINDY_CALIB_RES_CONSTRAINT) return LINDY_ERR_ARG;
    if (o->free_intr & ~(LINDY_CALIB_FREE_FOCAL | LINDY_CALIB_FREE_PP | LINDY_CALIB_FREE_K1 | LINDY_CALIB_FREE_K2))
        return LINDY_ERR_ARG;
    if (o->resid == LINDY_CALIB_RES_CONSTRAINT && o->free_intr) return LINDY_ERR_ARG; /* (4.2) does not see them */
    if (o->points != LINDY_CALIB_POINTS_B && o->points != LINDY_CALIB_POINTS_AB) return LINDY_ERR_ARG;
    if (o->max_iter < 1 || o->max_iter > 500 || o->trim_passes < 0 || o->trim_passes > 10) return LINDY_ERR_ARG;
    if (!(o->huber_k >= 0) || !(o->trim_k >= 0) || !(o->min_scale > 0) || !(o->rel_tol >= 0)) return LINDY_ERR_ARG;
    if (!isfinite(o->huber_k) || !isfinite(o->trim_k) || !isfinite(o->min_scale) || !isfinite(o->rel_tol)) return LINDY_ERR_ARG;
    return LINDY_OK;
}

/* Indices of the free parameters into the full vector. */
static int free_params(unsigned bits, int idx[NP])
{
    int n = 0;
    for (int k = 0; k < 6; k++) idx[n++] = k;
    if (bits & LINDY_CALIB_FREE_FOCAL) { idx[n++] = LINDY_CALIB_P_FX; idx[n++] = LINDY_CALIB_P_FY; }
    if (bits & LINDY_CALIB_FREE_PP) { idx[n++] = LINDY_CALIB_P_CX; idx[n++] = LINDY_CALIB_P_CY; }
    if (bits & LINDY_CALIB_FREE_K1) idx[n++] = LINDY_CALIB_P_K1;
    if (bits & LINDY_CALIB_FREE_K2) idx[n++] = LINDY_CALIB_P_K2;
    return n;
}

static void model_from_camera(model_t *m, const lindy_camera_params_t *c)
{
    memcpy(m->rot, c->rot, sizeof m->rot);
    memcpy(m->pos, c->pos_m, sizeof m->pos);
    const lindy_real_t in[6] = { c->fx, c->fy, c->cx, c->cy, c->k1, c->k2 };
    memcpy(m->in, in, sizeof in);
}

/* R <- R exp([w]x) (an increment about the camera's own axes), pos and the
 * intrinsics additively. */
static void model_step(const model_t *base, const lindy_real_t dp[NP], model_t *out)
{
    lindy_real_t e[9], r[9];
    lindy_calib_rot_exp(e, dp + LINDY_CALIB_P_ROT);
    lindy_mat_mul(r, base->rot, e, 3, 3, 3);
    memcpy(out->rot, r, sizeof r);
    for (int i = 0; i < 3; i++) out->pos[i] = base->pos[i] + dp[LINDY_CALIB_P_POS + i];
    for (int i = 0; i < 6; i++) out->in[i] = base->in[i] + dp[LINDY_CALIB_P_FX + i];
}

/* Pixel to undistorted normalized coordinates by Newton on the radial map of
 * camera.h (the intrinsics change every step, so camera.h's fitted direct
 * inverse, built at init, cannot be used); a fixed 8 steps from r = r_d keep
 * the residual a smooth function of the parameters. */
static int undistort(const model_t *m, lindy_real_t u, lindy_real_t v, lindy_real_t xy[2])
{
    const lindy_real_t xd = (u - m->in[2]) / m->in[0], yd = (v - m->in[3]) / m->in[1];
    const lindy_real_t rd = (lindy_real_t)sqrt(xd * xd + yd * yd);
    const lindy_real_t k1 = m->in[4], k2 = m->in[5];
    lindy_real_t rho = rd;
    for (int it = 0; it < 8; it++) {
        const lindy_real_t r2 = rho * rho;
        const lindy_real_t f = rho * (LINDY_R(1.0) + r2 * (k1 + k2 * r2)) - rd;
        const lindy_real_t fp = LINDY_R(1.0) + r2 * (LINDY_R(3.0) * k1 + LINDY_R(5.0) * k2 * r2);
        if (!(fp > LINDY_R(0.0))) return LINDY_ERR_SINGULAR;
        rho -= f / fp;
    }
    const lindy_real_t s = rd > LINDY_R(0.0) ? rho / rd : LINDY_R(1.0);
    xy[0] = xd * s;
    xy[1] = yd * s;
    return LINDY_OK;
}

static int edge_count(const lindy_calib_edge_t *e, const lindy_calib_refine_opts_t *o)
{
    if (!e->found) return 0;
    return o->resid == LINDY_CALIB_RES_IMAGE ? e->npoints : lindy_calib_points_per_edge(o->points);
}

int lindy_calib_resid_offset(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, int p, int j)
{
    int off = 0;
    for (int q = 0; q < s->npose; q++)
        for (int k = 0; k < s->pose[q].nedge; k++) {
            if (q == p && k == j) return off;
            off += edge_count(&s->pose[q].edge[k], o);
        }
    return off;
}

/* The contour point's signed pixel distance to the rod's contour predicted
 * through m: the point undistorted, its foot on the predicted
 * interpretation-plane line n . (x, y, 1) = 0, the foot distorted back. */
static int image_residuals(const model_t *m, const lindy_calib_edge_t *e, lindy_real_t *r)
{
    lindy_real_t xc[3], bc[3], d[3], n[2][3];
    lindy_m3_tmulv(xc, m->rot, e->x_o);
    lindy_v3_sub(d, e->b_o, m->pos);
    lindy_m3_tmulv(bc, m->rot, d);
    const int rc = lindy_edge_normals(xc, bc, e->radius_m, n);
    if (rc != LINDY_OK) return rc;
    const lindy_real_t *nn = n[e->side];
    const lindy_real_t g = nn[0] * nn[0] + nn[1] * nn[1];
    if (!(g > LINDY_REAL_EPS)) return LINDY_ERR_SINGULAR;
    for (int i = 0; i < e->npoints; i++) {
        lindy_real_t xy[2];
        if (undistort(m, e->uv[i][0], e->uv[i][1], xy) != LINDY_OK) return LINDY_ERR_SINGULAR;
        const lindy_real_t dist = nn[0] * xy[0] + nn[1] * xy[1] + nn[2];
        const lindy_real_t fx = xy[0] - dist * nn[0] / g, fy = xy[1] - dist * nn[1] / g;
        const lindy_real_t r2 = fx * fx + fy * fy, sc = LINDY_R(1.0) + r2 * (m->in[4] + m->in[5] * r2);
        const lindy_real_t du = e->uv[i][0] - (m->in[0] * fx * sc + m->in[2]);
        const lindy_real_t dv = e->uv[i][1] - (m->in[1] * fy * sc + m->in[3]);
        const lindy_real_t len = (lindy_real_t)sqrt(du * du + dv * dv);
        r[i] = dist < LINDY_R(0.0) ? -len : len;
    }
    return LINDY_OK;
}

/* (4.2): n^T R^T (p - pos) + r at each axis point. */
static void constraint_residuals(const model_t *m, const lindy_calib_edge_t *e, int per, lindy_real_t *r)
{
    for (int k = 0; k < per; k++) {
        lindy_real_t d[3], c[3];
        lindy_v3_sub(d, lindy_calib_axis_point(e, k), m->pos);
        lindy_m3_tmulv(c, m->rot, d);
        r[k] = lindy_v3_dot(e->n, c) + e->radius_m;
    }
}

static int edge_residuals(const model_t *m, const lindy_calib_edge_t *e, const lindy_calib_refine_opts_t *o, lindy_real_t *r)
{
    if (!e->found) return LINDY_OK;
    if (o->resid == LINDY_CALIB_RES_IMAGE) return image_residuals(m, e, r);
    constraint_residuals(m, e, lindy_calib_points_per_edge(o->points), r);
    return LINDY_OK;
}

static int all_residuals(const model_t *m, const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, lindy_real_t *r)
{
    int off = 0;
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            const int rc = edge_residuals(m, e, o, r + off);
            if (rc != LINDY_OK) return rc;
            off += edge_count(e, o);
        }
    return LINDY_OK;
}

static int total_residuals(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o)
{
    return lindy_calib_resid_offset(s, o, s->npose, 0);
}

static lindy_real_t prior_weight(const lindy_calib_edge_t *e, const lindy_calib_refine_opts_t *o, int i)
{
    return o->resid == LINDY_CALIB_RES_IMAGE ? e->w[i] : LINDY_R(1.0);
}

/* k-th smallest of v[0..n-1] (reordered), Hoare's selection. */
static lindy_real_t select_kth(lindy_real_t *v, int n, int k)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        const lindy_real_t piv = v[(lo + hi) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (v[i] < piv) i++;
            while (v[j] > piv) j--;
            if (i <= j) {
                const lindy_real_t t = v[i];
                v[i] = v[j];
                v[j] = t;
                i++;
                j--;
            }
        }
        if (k <= j) hi = j; else if (k >= i) lo = i; else break;
    }
    return v[k];
}

/* 1.4826 MAD of the kept residuals about 0 (the residuals of a correct
 * camera are centred), at least min_scale. */
static lindy_real_t robust_scale(const lindy_real_t *res, const unsigned char *keep, int n, lindy_real_t *tmp,
                                 lindy_real_t min_scale)
{
    int m = 0;
    for (int i = 0; i < n; i++)
        if (keep[i]) tmp[m++] = (lindy_real_t)fabs(res[i]);
    if (m == 0) return min_scale;
    const lindy_real_t med = select_kth(tmp, m, m / 2);
    return (lindy_real_t)fmax(LINDY_R(1.4826) * med, min_scale);
}

static void set_weights(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, lindy_calib_work_t *w,
                        lindy_real_t scale)
{
    int off = 0;
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            const int c = edge_count(e, o);
            for (int i = 0; i < c; i++) {
                const int k = off + i;
                lindy_real_t wt = w->keep[k] ? prior_weight(e, o, i) : LINDY_R(0.0);
                const lindy_real_t a = (lindy_real_t)fabs(w->res[k]), th = o->huber_k * scale;
                if (o->huber_k > 0 && a > th) wt *= th / a; /* Huber: linear beyond th */
                w->wt[k] = wt;
            }
            off += c;
        }
}

static lindy_real_t weighted_cost(const lindy_real_t *r, const lindy_real_t *wt, int n)
{
    lindy_real_t c = 0;
    for (int i = 0; i < n; i++) c += wt[i] * r[i] * r[i];
    return c;
}

/* H = J^T W J and g = J^T W r of the free parameters, J by central
 * differences one edge at a time. */
static int normal_equations(const model_t *m, const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o,
                            const lindy_calib_work_t *w, const int *idx, int nf, lindy_real_t *h, lindy_real_t *g)
{
    memset(h, 0, (size_t)(nf * nf) * sizeof h[0]);
    memset(g, 0, (size_t)nf * sizeof g[0]);
    int off = 0;
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            const int c = edge_count(e, o);
            if (c == 0) continue;
            lindy_real_t jac[MAXPT][NP], rp[MAXPT], rm[MAXPT];
            for (int a = 0; a < nf; a++) {
                lindy_real_t dp[NP] = { 0 };
                model_t mp, mm;
                dp[idx[a]] = k_step[idx[a]];
                model_step(m, dp, &mp);
                dp[idx[a]] = -k_step[idx[a]];
                model_step(m, dp, &mm);
                if (edge_residuals(&mp, e, o, rp) != LINDY_OK || edge_residuals(&mm, e, o, rm) != LINDY_OK)
                    return LINDY_ERR_SINGULAR;
                for (int i = 0; i < c; i++) jac[i][a] = (rp[i] - rm[i]) / (LINDY_R(2.0) * k_step[idx[a]]);
            }
            for (int i = 0; i < c; i++) {
                const lindy_real_t wt = w->wt[off + i];
                if (wt == LINDY_R(0.0)) continue;
                for (int a = 0; a < nf; a++) {
                    g[a] += wt * jac[i][a] * w->res[off + i];
                    for (int b = 0; b <= a; b++) h[a * nf + b] += wt * jac[i][a] * jac[i][b];
                }
            }
            off += c;
        }
    for (int a = 0; a < nf; a++)
        for (int b = a + 1; b < nf; b++) h[a * nf + b] = h[b * nf + a];
    return LINDY_OK;
}

/* Keeps R a rotation to the last bit after many products of increments. */
static void reorthonormalise(model_t *m)
{
    lindy_calib_nearest_rot(m->rot, m->rot, NULL);
}

/* One Levenberg-Marquardt minimisation with the kept set fixed and the
 * Huber weights recomputed every iteration. *iters counts the iterations. */
static int minimise(model_t *m, const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, lindy_calib_work_t *w,
                    const int *idx, int nf, int n, int *iters, lindy_real_t *scale)
{
    lindy_real_t lambda = LINDY_R(1e-3);
    for (int it = 0; it < o->max_iter; it++) {
        if (all_residuals(m, s, o, w->res) != LINDY_OK) return LINDY_ERR_SINGULAR;
        *scale = robust_scale(w->res, w->keep, n, w->trial, o->min_scale);
        set_weights(s, o, w, *scale);
        lindy_real_t h[NP * NP], g[NP];
        if (normal_equations(m, s, o, w, idx, nf, h, g) != LINDY_OK) return LINDY_ERR_SINGULAR;
        const lindy_real_t cost = weighted_cost(w->res, w->wt, n);
        (*iters)++;
        int accepted = 0;
        lindy_real_t pred = 0;
        for (int tries = 0; tries < 40 && !accepted; tries++) {
            /* Marquardt: (H + lambda diag H) d = -g */
            lindy_real_t a[NP * NP], d[NP], mg[NP];
            memcpy(a, h, sizeof a);
            for (int k = 0; k < nf; k++) {
                a[k * nf + k] += lambda * (lindy_real_t)fmax(h[k * nf + k], LINDY_REAL_EPS);
                mg[k] = -g[k];
            }
            if (lindy_calib_chol_solve(a, mg, nf, d) != LINDY_OK) {
                lambda *= 10;
                continue;
            }
            lindy_real_t dp[NP] = { 0 }, hd = 0, gd = 0;
            for (int k = 0; k < nf; k++) {
                dp[idx[k]] = d[k];
                gd += g[k] * d[k];
                for (int l = 0; l < nf; l++) hd += d[k] * h[k * nf + l] * d[l];
            }
            pred = -(LINDY_R(2.0) * gd + hd);
            model_t mt;
            model_step(m, dp, &mt);
            reorthonormalise(&mt);
            if (all_residuals(&mt, s, o, w->trial) == LINDY_OK && weighted_cost(w->trial, w->wt, n) < cost) {
                *m = mt;
                accepted = 1;
                lambda = (lindy_real_t)fmax(lambda * LINDY_R(0.1), LINDY_R(1e-12));
            } else {
                lambda *= 10;
            }
        }
        /* No step lowers the cost any more, or the model promises next to nothing: at the minimum. */
        if (!accepted || pred <= o->rel_tol * cost) return LINDY_OK;
    }
    return LINDY_ERR_NOT_CONVERGED;
}

static void init_keep(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, lindy_calib_work_t *w)
{
    int off = 0;
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            const int c = edge_count(e, o);
            for (int i = 0; i < c; i++) w->keep[off + i] = prior_weight(e, o, i) > LINDY_R(0.0);
            off += c;
        }
}

/* Drops the residuals beyond trim_k scales (re-admitting those back
 * within); 1 when the kept set changed. */
static int trim(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, lindy_calib_work_t *w, lindy_real_t scale)
{
    int changed = 0, off = 0;
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            const int c = edge_count(e, o);
            for (int i = 0; i < c; i++) {
                const int k = off + i;
                const unsigned char keep =
                    prior_weight(e, o, i) > LINDY_R(0.0) && (lindy_real_t)fabs(w->res[k]) <= o->trim_k * scale;
                changed |= keep != w->keep[k];
                w->keep[k] = keep;
            }
            off += c;
        }
    return changed;
}

static void summarise(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, const lindy_calib_work_t *w,
                      lindy_calib_refine_t *out)
{
    int off = 0;
    lindy_real_t sum = 0;
    out->nresid = out->ninliers = 0;
    for (int p = 0; p < s->npose; p++) {
        lindy_calib_pose_resid_t *pr = &out->pose[p];
        lindy_real_t ps = 0;
        memset(pr, 0, sizeof *pr);
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            const int c = edge_count(e, o);
            for (int i = 0; i < c; i++) {
                const int k = off + i;
                if (!(prior_weight(e, o, i) > LINDY_R(0.0))) continue;
                pr->nresid++;
                if (!w->keep[k]) continue;
                pr->ninliers++;
                ps += w->res[k] * w->res[k];
                pr->max_abs = (lindy_real_t)fmax(pr->max_abs, fabs(w->res[k]));
            }
            off += c;
        }
        pr->rms = pr->ninliers ? (lindy_real_t)sqrt(ps / pr->ninliers) : LINDY_R(0.0);
        out->nresid += pr->nresid;
        out->ninliers += pr->ninliers;
        sum += ps;
    }
    out->rms = out->ninliers ? (lindy_real_t)sqrt(sum / out->ninliers) : LINDY_R(0.0);
}

/* w with R_end = R_start exp([w]x). */
static void rot_log(lindy_real_t w[3], const lindy_real_t r0[9], const lindy_real_t r1[9])
{
    lindy_real_t d[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) d[i * 3 + j] = r0[0 * 3 + i] * r1[0 * 3 + j] + r0[1 * 3 + i] * r1[1 * 3 + j] + r0[2 * 3 + i] * r1[2 * 3 + j];
    const lindy_real_t th = lindy_calib_rot_angle(r0, r1);
    const lindy_real_t f = th < LINDY_R(1e-8) ? LINDY_R(0.5) : th / (LINDY_R(2.0) * (lindy_real_t)sin(th));
    w[0] = f * (d[7] - d[5]);
    w[1] = f * (d[2] - d[6]);
    w[2] = f * (d[3] - d[1]);
}

static void write_result(const model_t *m, const lindy_camera_params_t *start, const int *idx, int nf, const lindy_real_t *h,
                         lindy_real_t s2, lindy_calib_refine_t *out)
{
    out->cam = *start;
    memcpy(out->cam.rot, m->rot, sizeof m->rot);
    memcpy(out->cam.pos_m, m->pos, sizeof m->pos);
    out->cam.fx = m->in[0];
    out->cam.fy = m->in[1];
    out->cam.cx = m->in[2];
    out->cam.cy = m->in[3];
    out->cam.k1 = m->in[4];
    out->cam.k2 = m->in[5];
    rot_log(out->p, start->rot, m->rot);
    memcpy(out->p + LINDY_CALIB_P_POS, m->pos, sizeof m->pos);
    memcpy(out->p + LINDY_CALIB_P_FX, m->in, sizeof m->in);
    /* Covariance s^2 H^-1, column by column. */
    memset(out->sigma, 0, sizeof out->sigma);
    for (int a = 0; a < nf; a++) {
        lindy_real_t e[NP] = { 0 }, col[NP];
        e[a] = LINDY_R(1.0);
        if (lindy_calib_chol_solve(h, e, nf, col) == LINDY_OK && col[a] > 0)
            out->sigma[idx[a]] = (lindy_real_t)sqrt(s2 * col[a]);
    }
}

int lindy_calib_refine(const lindy_calib_set_t *s, const lindy_camera_params_t *start, const lindy_calib_refine_opts_t *o,
                       lindy_calib_work_t *w, lindy_calib_refine_t *out)
{
    if (s == NULL || start == NULL || o == NULL || w == NULL || out == NULL) return LINDY_ERR_ARG;
    int rc = check_opts(o);
    if (rc != LINDY_OK) return rc;
    memset(out, 0, sizeof *out);
    const lindy_real_t sv[] = { start->fx, start->fy, start->cx, start->cy, start->k1, start->k2 };
    if (!lindy_allfinite(sv, 6) || !lindy_allfinite(start->rot, 9) || !lindy_allfinite(start->pos_m, 3))
        return LINDY_ERR_NONFINITE;
    if (!(start->fx > 0) || !(start->fy > 0)) return LINDY_ERR_ARG;
    rc = lindy_calib_check_set(s, o->points);
    if (rc != LINDY_OK) return rc;

    int idx[NP];
    const int nf = free_params(o->free_intr, idx), n = total_residuals(s, o);
    out->nfree = nf;
    model_t m;
    model_from_camera(&m, start);
    reorthonormalise(&m);
    init_keep(s, o, w);
    if (all_residuals(&m, s, o, w->res) != LINDY_OK) return LINDY_ERR_SINGULAR;
    summarise(s, o, w, out);
    const lindy_real_t rms_start = out->rms;

    lindy_real_t h[NP * NP], scale = o->min_scale;
    int status = LINDY_OK;
    for (int pass = 0; pass <= o->trim_passes; pass++) {
        out->passes++;
        status = minimise(&m, s, o, w, idx, nf, n, &out->iterations, &scale);
        if (status == LINDY_ERR_SINGULAR) return status;
        if (all_residuals(&m, s, o, w->res) != LINDY_OK) return LINDY_ERR_SINGULAR;
        if (!(o->trim_k > 0) || pass == o->trim_passes) break;
        scale = robust_scale(w->res, w->keep, n, w->trial, o->min_scale);
        if (!trim(s, o, w, scale)) break;
    }
    /* Final weights and the covariance at the result. */
    scale = robust_scale(w->res, w->keep, n, w->trial, o->min_scale);
    set_weights(s, o, w, scale);
    if (normal_equations(&m, s, o, w, idx, nf, h, (lindy_real_t[NP]){ 0 }) != LINDY_OK) return LINDY_ERR_SINGULAR;
    summarise(s, o, w, out);
    out->rms_start = rms_start;
    out->scale = scale;
    const int dof = out->ninliers - nf;
    const lindy_real_t s2 = dof > 0 ? weighted_cost(w->res, w->wt, n) / dof : LINDY_R(0.0);
    write_result(&m, start, idx, nf, h, s2, out);
    out->constraint_rmse_m = lindy_calib_constraint_rmse(s, LINDY_CALIB_POINTS_B, m.rot, m.pos);
    /* A free parameter the kept residuals do not see leaves J^T W J singular at the result. */
    lindy_real_t x[NP], g0[NP] = { 0 };
    if (lindy_calib_chol_solve(h, g0, nf, x) != LINDY_OK) return LINDY_ERR_SINGULAR;
    return status;
}
