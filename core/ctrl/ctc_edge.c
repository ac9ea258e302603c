/* The edge space of ES-CTC (ctc_edge.h). */
#include "ctc_edge.h"

#include "../lindy_vec.h"
#include "../vision/edge_kin.h"
#include "../vision/rod.h"
#include "../vision/observer.h"

#define NP LINDY_NPOSE

/* L_n's columns come from 4 x 4 solves. */
_Static_assert(NP <= LINDY_LA_MAX_COLS, "edge map exceeds the LA capacity");

/* r = K^-T v for the pinhole K of the camera: the pixel line of normal v (3.82) */
static void kinv_t(const lindy_camera_t *cam, const real_t v[3], real_t r[3])
{
    const lindy_camera_params_t *p = &cam->p;
    r[0] = v[0] * cam->inv_fx;
    r[1] = v[1] * cam->inv_fy;
    r[2] = v[2] - p->cx * r[0] - p->cy * r[1];
}

/* r = K^T v */
static void k_t(const lindy_camera_t *cam, const real_t v[3], real_t r[3])
{
    const lindy_camera_params_t *p = &cam->p;
    r[0] = p->fx * v[0];
    r[1] = p->fy * v[1];
    r[2] = p->cx * v[0] + p->cy * v[1] + v[2];
}

/* Base-frame 3 x 4 block to camera axes: R^T b, column by column. */
static void block_to_camera(const lindy_camera_t *cam, const real_t *b, real_t *c)
{
    for (int j = 0; j < NP; j++) {
        const real_t v[3] = { b[j], b[NP + j], b[2 * NP + j] };
        real_t w[3];
        lindy_camera_dir_to_camera(cam, v, w);
        for (int i = 0; i < 3; i++) c[i * NP + j] = w[i];
    }
}

/* Edge acceleration: the time derivative of n-dot = alpha x + beta (x x n)
 * with alpha = -n.x-dot (3.5) and beta = (-n.B-dot + (B.x)(n.x-dot)) / B.(x x n) (3.7). */
static void side_accel(const real_t x[3], const real_t xd[3], const real_t xdd[3], const real_t b[3], const real_t bd[3],
                       const real_t bdd[3], const real_t n[3], real_t ndd[3])
{
    real_t xn[3], nd[3], xnd[3], t[3];
    lindy_v3_cross(xn, x, n);
    const real_t den = lindy_v3_dot(b, xn), bx = lindy_v3_dot(b, x), nxd = lindy_v3_dot(n, xd);
    const real_t alpha = -nxd;
    const real_t beta = (-lindy_v3_dot(n, bd) + bx * nxd) / den;
    for (int i = 0; i < 3; i++) nd[i] = alpha * x[i] + beta * xn[i];
    const real_t nxd_d = lindy_v3_dot(nd, xd) + lindy_v3_dot(n, xdd);
    const real_t alpha_d = -nxd_d;
    const real_t bx_d = lindy_v3_dot(bd, x) + lindy_v3_dot(b, xd);
    const real_t num_d = -(lindy_v3_dot(nd, bd) + lindy_v3_dot(n, bdd)) + bx_d * nxd + bx * nxd_d;
    lindy_v3_cross(xnd, xd, n);
    lindy_v3_cross(t, x, nd);
    lindy_v3_add(xnd, xnd, t);
    const real_t den_d = lindy_v3_dot(bd, xn) + lindy_v3_dot(b, xnd);
    const real_t beta_d = (num_d - beta * den_d) / den;
    for (int i = 0; i < 3; i++) ndd[i] = alpha_d * x[i] + alpha * xd[i] + beta_d * xn[i] + beta * xnd[i];
}

/* pi(v) = I - v v^T for a unit v (3.86) */
static void proj(const real_t v[3], real_t p[9])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) p[r * 3 + c] = (r == c ? 1 : 0) - v[r] * v[c];
}

/* M_n of one leg (3.84), 3 x 6, from the unit normals of its two edges:
 * x = n_L x n_R, so x-dot = -[n_R]x n_L-dot + [n_L]x n_R-dot, each unit
 * normal moving as pi(n) K^T n-dot, and x_a-dot = pi(x_a) x-dot / |x|. Out of
 * line, so that its temporaries are not on the stack during build_ln()'s solves. */
static LINDY_NOINLINE int leg_mn(const lindy_camera_t *cam, const real_t nl[3], const real_t nr[3], real_t mn[18])
{
    real_t x[3], px[9], pl[9], pr[9], sl[9], sr[9], al[9], ar[9], bl[9], br[9];
    lindy_v3_cross(x, nl, nr);
    const real_t sx = lindy_v3_norm(x);
    if (!(sx > LINDY_REAL_EPS)) return LINDY_ERR_SINGULAR;
    lindy_v3_scl(x, x, 1 / sx);
    proj(x, px);
    proj(nl, pl);
    proj(nr, pr);
    lindy_m3_skew(sl, nl);
    lindy_m3_skew(sr, nr);
    lindy_mat_mul(al, sr, pl, 3, 3, 3);
    lindy_mat_mul(ar, sl, pr, 3, 3, 3);
    lindy_mat_mul(bl, px, al, 3, 3, 3);
    lindy_mat_mul(br, px, ar, 3, 3, 3);
    for (int r = 0; r < 3; r++) {
        /* times K^T: rows of the blocks act on K^T n-dot, so column c of B K^T is B K^T e_c */
        const real_t rl[3] = { -bl[r * 3 + 0] / sx, -bl[r * 3 + 1] / sx, -bl[r * 3 + 2] / sx };
        const real_t rr[3] = { br[r * 3 + 0] / sx, br[r * 3 + 1] / sx, br[r * 3 + 2] / sx };
        real_t kl[3], kr[3];
        /* (B K^T)_{r,:} = (K B^T_{:,r})^T = (K rowvec)^T: K v = (fx v0 + cx v2, fy v1 + cy v2, v2) */
        const lindy_camera_params_t *p = &cam->p;
        kl[0] = p->fx * rl[0] + p->cx * rl[2];
        kl[1] = p->fy * rl[1] + p->cy * rl[2];
        kl[2] = rl[2];
        kr[0] = p->fx * rr[0] + p->cx * rr[2];
        kr[1] = p->fy * rr[1] + p->cy * rr[2];
        kr[2] = rr[2];
        for (int c = 0; c < 3; c++) {
            mn[r * 6 + c] = kl[c];
            mn[r * 6 + 3 + c] = kr[c];
        }
    }
    return LINDY_OK;
}

/* Edges, their velocity map and (order 2) accelerations for the rod of one leg. */
static int leg_edges(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, int leg,
                     lindy_ctc_edges_t *o)
{
    const int e = m->leg_ke[leg][1];
    lindy_edge_kin_t ek;
    int rc = lindy_rod_edges(m, cam, k, leg, o->rod[leg], &ek);
    if (rc != LINDY_OK) return rc;
    real_t xd[3], xdd[3], bd[3], bdd[3];
    if (k->order >= 2) {
        /* either rod's end is B plus a constant offset along the fixed motor axis, and both
         * rods move with the leg's direction x_a */
        lindy_camera_dir_to_camera(cam, k->ke[e].xd, xd);
        lindy_camera_dir_to_camera(cam, k->ke[e].xdd, xdd);
        lindy_camera_dir_to_camera(cam, k->bd[leg], bd);
        lindy_camera_dir_to_camera(cam, k->bdd[leg], bdd);
    }
    for (int s = 0; s < 2; s++) {
        const int ed = 2 * leg + s;
        real_t jn[3 * NP]; /* this edge's rows of J_N: N-dot = J_N X4-dot */
        lindy_copy(o->nc[ed], ek.n[s], 3);
        kinv_t(cam, ek.n[s], o->n + 3 * ed);
        for (int j = 0; j < NP; j++) {
            const real_t col[3] = { ek.mn[s][j], ek.mn[s][NP + j], ek.mn[s][2 * NP + j] };
            real_t r[3];
            kinv_t(cam, col, r);
            for (int i = 0; i < 3; i++) jn[i * NP + j] = r[i];
        }
        lindy_mat_mulv(o->nd + 3 * ed, jn, k->pose_d, 3, NP);
        lindy_zero(o->ndd + 3 * ed, 3);
        if (k->order >= 2) {
            real_t ndd[3];
            side_accel(ek.x, xd, xdd, ek.b, bd, bdd, ek.n[s], ndd);
            kinv_t(cam, ndd, o->ndd + 3 * ed);
        }
    }
    return LINDY_OK;
}

/* L_n (3.87)-(3.89) in factors: the block-diagonal M_na (x_a rows) and
 * P = M_a^+ M_na, through which the x_p and x_e rows are M_X P. The full
 * matrix would be 27 x 24, mostly zeros and products of these. */
static int build_ln(const lindy_model_t *m, const lindy_camera_t *cam, lindy_ctc_edges_t *o, lindy_la_work_t *w)
{
    const int n = m->nleg, nn = 6 * n;
    for (int i = 0; i < n; i++) {
        int rc = leg_mn(cam, o->nc[2 * i], o->nc[2 * i + 1], o->mna[i]);
        if (rc != LINDY_OK) return rc;
    }
    /* G = M_a^T M_a; the 4 x 4 system of (3.88) solved through the columns of G^-1 */
    const real_t *ma = o->mx + 3 * n * NP;
    real_t g[NP * NP], ginv[NP * NP];
    for (int r = 0; r < NP; r++)
        for (int c = 0; c < NP; c++) {
            real_t s = 0;
            for (int l = 0; l < 3 * n; l++) s += ma[l * NP + r] * ma[l * NP + c];
            g[r * NP + c] = s;
        }
    for (int c = 0; c < NP; c++) {
        real_t ec[NP] = { 0, 0, 0, 0 }, col[NP];
        ec[c] = 1;
        int rc = lindy_la_solve(col, g, ec, NP, LINDY_R(1e-9), w, NULL);
        if (rc != LINDY_OK) return rc == LINDY_ERR_NONFINITE ? rc : LINDY_ERR_SINGULAR;
        for (int r = 0; r < NP; r++) ginv[r * NP + c] = col[r];
    }
    /* M_na is block diagonal, so H = M_a^T M_na and P = G^-1 H go one leg's six columns at a time. */
    for (int i = 0; i < n; i++) {
        real_t h[NP * 6];
        for (int r = 0; r < NP; r++)
            for (int c = 0; c < 6; c++) {
                real_t s = 0;
                for (int l = 0; l < 3; l++) s += ma[(3 * i + l) * NP + r] * o->mna[i][l * 6 + c];
                h[r * 6 + c] = s;
            }
        for (int r = 0; r < NP; r++)
            for (int c = 0; c < 6; c++) {
                real_t s = 0;
                for (int l = 0; l < NP; l++) s += ginv[r * NP + l] * h[l * 6 + c];
                o->pn[r * nn + 6 * i + c] = s;
            }
    }
    return LINDY_OK;
}

int lindy_ctc_edges_ln_mulv(const lindy_ctc_edges_t *e, const lindy_real_t *v, lindy_real_t *out)
{
    if (e == NULL || v == NULL || out == NULL || e->order < 1) return LINDY_ERR_ARG;
    const int n = e->nleg, nn = 6 * n;
    real_t pv[NP];
    lindy_mat_mulv(pv, e->pn, v, NP, nn);
    for (int row = 0; row < 3 * (2 * n + 1); row++) {
        if (row >= 3 * n && row < 6 * n) {
            const int i = (row - 3 * n) / 3, r = (row - 3 * n) % 3;
            const real_t *mr = e->mna[i] + 6 * r, *vi = v + 6 * i;
            real_t s = 0;
            for (int c = 0; c < 6; c++) s += mr[c] * vi[c];
            out[row] = s;
        } else {
            real_t s = 0;
            for (int l = 0; l < NP; l++) s += e->mx[row * NP + l] * pv[l];
            out[row] = s;
        }
    }
    return LINDY_OK;
}

int lindy_ctc_edges(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, lindy_ctc_edges_t *out,
                    lindy_la_work_t *w)
{
    return lindy_ctc_edges_of(m, cam, k, NULL, out, w);
}

int lindy_ctc_edges_of(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, const int *rod,
                       lindy_ctc_edges_t *out, lindy_la_work_t *w)
{
    if (m == NULL || cam == NULL || k == NULL || out == NULL || w == NULL) return LINDY_ERR_ARG;
    if (!lindy_ctc_dirs_supported(m) || k->order < 1) return LINDY_ERR_ARG;
    for (int i = 0; i < m->nleg; i++) {
        if (rod && rod[i] != 0 && rod[i] != 1) return LINDY_ERR_ARG;
        out->rod[i] = rod ? rod[i] : 0;
    }
    out->nleg = m->nleg;
    out->order = 0;
    for (int j = 0; j <= 2 * m->nleg; j++)
        block_to_camera(cam, k->comp[lindy_ctc_dir_comp(m, j)].m4, out->mx + 3 * j * NP);
    for (int i = 0; i < m->nleg; i++) {
        int rc = leg_edges(m, cam, k, i, out);
        if (rc != LINDY_OK) return rc;
    }
    int rc = build_ln(m, cam, out, w);
    if (rc != LINDY_OK) return rc;
    if (!lindy_allfinite(out->pn, NP * 6 * m->nleg) || !lindy_allfinite(&out->mna[0][0], 18 * m->nleg) ||
        !lindy_allfinite(out->ndd, 6 * m->nleg))
        return LINDY_ERR_NONFINITE;
    out->order = k->order >= 2 ? 2 : 1;
    return LINDY_OK;
}

int lindy_ctc_edges_normalize(const lindy_camera_t *cam, const lindy_ctc_edges_t *virt, const lindy_real_t *n,
                              const lindy_real_t *nd, lindy_real_t *n_out, lindy_real_t *nd_out)
{
    if (cam == NULL || virt == NULL || n == NULL || nd == NULL || n_out == NULL || nd_out == NULL) return LINDY_ERR_ARG;
    const int ne = 2 * virt->nleg;
    if (!lindy_allfinite(n, 3 * ne) || !lindy_allfinite(nd, 3 * ne)) return LINDY_ERR_NONFINITE;
    for (int ed = 0; ed < ne; ed++) {
        real_t c[3], cd[3], v[3], vd[3];
        lindy_copy(v, n + 3 * ed, 3);
        lindy_copy(vd, nd + 3 * ed, 3);
        k_t(cam, v, c);
        k_t(cam, vd, cd);
        const real_t s = lindy_v3_norm(c);
        if (!(s > LINDY_REAL_EPS)) return LINDY_ERR_SINGULAR;
        /* n / s with s = |K^T n|: d/dt = n-dot / s - n s-dot / s^2, s-dot = c^T c-dot / s */
        const real_t sgn = lindy_v3_dot(c, virt->nc[ed]) < 0 ? LINDY_R(-1.0) : LINDY_R(1.0);
        const real_t sd = lindy_v3_dot(c, cd) / s;
        for (int i = 0; i < 3; i++) {
            n_out[3 * ed + i] = sgn * v[i] / s;
            nd_out[3 * ed + i] = sgn * (vd[i] / s - v[i] * sd / (s * s));
        }
    }
    return LINDY_OK;
}

int lindy_ctc_edge_offset(const lindy_camera_t *cam, const lindy_real_t virt[2][3], const lindy_real_t meas[2][3],
                          lindy_real_t off[6])
{
    if (cam == NULL || virt == NULL || meas == NULL || off == NULL) return LINDY_ERR_ARG;
    for (int s = 0; s < 2; s++) {
        if (!lindy_allfinite(virt[s], 3) || !lindy_allfinite(meas[s], 3)) return LINDY_ERR_NONFINITE;
        /* a fitted normal is unit (edge_fit.h); anything else is not a line of this space */
        if (!(LINDY_FABS(lindy_v3_norm(meas[s]) - 1) < LINDY_R(1e-3))) return LINDY_ERR_SINGULAR;
        const real_t sgn = lindy_v3_dot(meas[s], virt[s]) < 0 ? LINDY_R(-1.0) : LINDY_R(1.0);
        real_t d[3];
        for (int i = 0; i < 3; i++) d[i] = sgn * meas[s][i] - virt[s][i];
        kinv_t(cam, d, off + 3 * s); /* K^-T is linear: the difference of the two pixel lines */
    }
    return LINDY_OK;
}

int lindy_ctc_edge_ref_of(const lindy_ctc_edges_t *e, lindy_ctc_edge_ref_t *ref)
{
    if (e == NULL || ref == NULL) return LINDY_ERR_ARG;
    ref->nleg = e->nleg;
    ref->order = e->order;
    lindy_copy(ref->n, e->n, LINDY_CTC_NN);
    lindy_copy(ref->nd, e->nd, LINDY_CTC_NN);
    lindy_copy(ref->ndd, e->ndd, LINDY_CTC_NN);
    return LINDY_OK;
}

int lindy_ctc_edge_law(const lindy_camera_t *cam, const lindy_ctc_edge_ref_t *ref, const lindy_ctc_edges_t *cur,
                       const lindy_real_t *n_meas, const lindy_real_t *nd_meas, const lindy_real_t *xdd0,
                       lindy_real_t kp, lindy_real_t kd, lindy_real_t *omega, lindy_real_t *u)
{
    if (cam == NULL || ref == NULL || cur == NULL || xdd0 == NULL || omega == NULL || u == NULL) return LINDY_ERR_ARG;
    if (ref->order < 2 || cur->order < 2 || ref->nleg != cur->nleg) return LINDY_ERR_ARG;
    const int n = cur->nleg, nn = 6 * n, nd = 3 * (2 * n + 1);
    const real_t *nm = n_meas ? n_meas : cur->n, *ndm = nd_meas ? nd_meas : cur->nd;
    real_t v[LINDY_CTC_NN] = { 0 };
    for (int j = 0; j < nn; j++) {
        omega[j] = kp * (ref->n[j] - nm[j]) + kd * (ref->nd[j] - ndm[j]) + ref->ndd[j]; /* (3.80), (3.91) */
        v[j] = omega[j] - cur->ndd[j];
    }
    /* (3.90) with L_n-dot N-dot = M_X-dot X4-dot - L_n J_N-dot X4-dot: u = xdd0 + L_n (omega - N-ddot0) */
    real_t uc[LINDY_CTC_NDIR_MAX];
    lindy_ctc_edges_ln_mulv(cur, v, uc);
    for (int j = 0; j <= 2 * n; j++) {
        real_t b[3];
        const real_t *r = cam->p.rot;
        /* camera axes to base: R c */
        for (int i = 0; i < 3; i++) b[i] = r[i * 3 + 0] * uc[3 * j] + r[i * 3 + 1] * uc[3 * j + 1] + r[i * 3 + 2] * uc[3 * j + 2];
        lindy_v3_add(u + 3 * j, xdd0 + 3 * j, b);
    }
    return lindy_allfinite(u, nd) ? LINDY_OK : LINDY_ERR_NONFINITE;
}
