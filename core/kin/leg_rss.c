/* The R-(S-S)2 leg of the Quattro and of the Delta: a motorised revolute
 * upper arm and a parallelogram lower leg closing on B_i. */
#include "leg_rss.h"

#include "../lindy_vec.h"

int lindy_leg_rss_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    lindy_ke_state_t *up = &k->ke[m->leg_ke[leg][0]];
    lindy_ke_state_t *lo = &k->ke[m->leg_ke[leg][1]];
    real_t w[3], dv[3];
    lindy_v3_cross(w, l->axis, l->zero_dir);
    lindy_v3_sub(dv, k->b[leg], l->base_m);
    /* |D - l_p x_p(q)| = l_a  <=>  Du cos q + Dw sin q = K (the closure (2.135)
     * of one leg written in the plane of its arm) */
    real_t du = lindy_v3_dot(dv, l->zero_dir), dw = lindy_v3_dot(dv, w);
    real_t lp = l->upper_len_m, la = l->lower_len_m;
    real_t kk = (lindy_v3_dot(dv, dv) + lp * lp - la * la) / (2 * lp);
    real_t rho = LINDY_SQRT(du * du + dw * dw);
    if (rho <= LINDY_REAL_EPS * (LINDY_FABS(kk) + 1)) return LINDY_ERR_SINGULAR;
    real_t c = kk / rho;
    if (!(c >= -1 && c <= 1)) return LINDY_ERR_UNREACHABLE;
    /* The elbow-out branch: the arm leaves the motor on the far side of B. */
    real_t q = LINDY_ATAN2(dw, du) - LINDY_ACOS(c);
    real_t cq = LINDY_COS(q), sq = LINDY_SIN(q);
    k->q[leg] = q;
    for (int j = 0; j < 3; j++) up->x[j] = cq * l->zero_dir[j] + sq * w[j];
    lindy_copy(up->z, l->axis, 3);
    lindy_v3_cross(up->y, l->axis, up->x); /* y_p = z_p x x_p (3.103) */
    lindy_copy(up->a, l->base_m, 3);
    up->d = lp;
    real_t elbow[3], ab[3];
    lindy_copy(elbow, l->base_m, 3);
    lindy_v3_addscl(elbow, up->x, lp);
    lindy_v3_sub(ab, k->b[leg], elbow);
    real_t nab = lindy_v3_norm(ab);
    lindy_v3_scl(lo->x, ab, 1 / nab);
    lindy_copy(lo->a, elbow, 3);
    lo->d = la;
    real_t s = lindy_v3_dot(lo->x, up->y);
    k->joint_cond[leg] = LINDY_FABS(s);
    if (LINDY_FABS(s) < LINDY_KIN_SING_TOL) return LINDY_ERR_SINGULAR;
    return LINDY_OK;
}

void lindy_leg_rss_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    const lindy_ke_state_t *up = &k->ke[m->leg_ke[leg][0]];
    const lindy_ke_state_t *lo = &k->ke[m->leg_ke[leg][1]];
    lindy_comp_state_t *cp = &k->comp[m->ke[m->leg_ke[leg][0]].comp_x];
    lindy_comp_state_t *ca = &k->comp[m->ke[m->leg_ke[leg][1]].comp_x];
    const real_t *lb = k->lb6[leg];
    real_t lp = l->upper_len_m, la = l->lower_len_m;
    real_t s = lindy_v3_dot(lo->x, up->y);
    real_t xtl[6];
    lindy_v3_tmulm(xtl, lo->x, lb, 6);
    /* M_p = y_p x_a^T L_B / (l_p x_a^T y_p), thesis (2.146) with the unit x_a
     * (the projection uses x_a^T x_a-dot = 0, (2.143)) */
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 6; j++) cp->m6[r * 6 + j] = up->y[r] * xtl[j] / (lp * s);
    /* M_a = (L_B - l_p M_p) / l_a, thesis (2.148) */
    for (int i = 0; i < 18; i++) ca->m6[i] = (lb[i] - lp * cp->m6[i]) / la;
    /* M_q = z_p^T [x_p]x M_p = y_p^T M_p, thesis (2.91), (A.74) */
    for (int j = 0; j < 6; j++) k->mq6[leg * 6 + j] = xtl[j] / (lp * s);
}

void lindy_leg_rss_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    const lindy_ke_state_t *up = &k->ke[m->leg_ke[leg][0]];
    const lindy_ke_state_t *lo = &k->ke[m->leg_ke[leg][1]];
    lindy_comp_state_t *cp = &k->comp[m->ke[m->leg_ke[leg][0]].comp_x];
    lindy_comp_state_t *ca = &k->comp[m->ke[m->leg_ke[leg][1]].comp_x];
    const real_t *lb = k->lb6[leg];
    real_t lp = l->upper_len_m, la = l->lower_len_m;
    real_t yd[3];
    lindy_v3_cross(yd, l->axis, up->xd); /* y_p-dot = z_p x x_p-dot */
    real_t s = lindy_v3_dot(lo->x, up->y);
    real_t sd = lindy_v3_dot(lo->xd, up->y) + lindy_v3_dot(lo->x, yd);
    real_t xtl[6], xdtl[6], xtld[6], g[6], gd[6];
    lindy_v3_tmulm(xtl, lo->x, lb, 6);
    lindy_v3_tmulm(xdtl, lo->xd, lb, 6);
    lindy_v3_tmulm(xtld, lo->x, lbd, 6);
    /* Differentiating (2.146) analytically: M_p = y_p g^T with
     * g = L_B^T x_a / (l_p s), so M_p-dot = y_p-dot g^T + y_p g-dot^T, which
     * is what (3.114) needs for the upper legs. */
    for (int j = 0; j < 6; j++) {
        g[j] = xtl[j] / (lp * s);
        gd[j] = (xdtl[j] + xtld[j]) / (lp * s) - g[j] * sd / s;
    }
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 6; j++) cp->m6d[r * 6 + j] = yd[r] * g[j] + up->y[r] * gd[j];
    /* derivative of (2.148) */
    for (int i = 0; i < 18; i++) ca->m6d[i] = (lbd[i] - lp * cp->m6d[i]) / la;
    /* M_q = g^T, so M_q-dot = g-dot^T, (3.116) */
    for (int j = 0; j < 6; j++) k->mq6d[leg * 6 + j] = gd[j];
}
