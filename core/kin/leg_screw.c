/* The screw-type fourth leg of the Delta, [P4 E] (thesis A.2.2, A.2.4):
 * its length d4 follows E, its direction x4 points from P4 to E and its
 * self-rotation theta4 is the tool rotation, driven by the fourth motor. */
#include "leg_screw.h"

#include "../lindy_vec.h"

int lindy_leg_screw_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    lindy_ke_state_t *e = &k->ke[m->leg_ke[leg][0]];
    real_t dv[3];
    lindy_v3_sub(dv, k->b[leg], l->base_m); /* (A.63) */
    real_t d = lindy_v3_norm(dv);
    if (!(d > LINDY_R(1e-6))) return LINDY_ERR_SINGULAR;
    lindy_v3_scl(e->x, dv, 1 / d);
    lindy_copy(e->a, l->base_m, 3);
    e->d = d;
    e->th = k->pose[3];
    k->q[leg] = k->pose[3];
    k->joint_cond[leg] = 1;
    return LINDY_OK;
}

/* P = I - x x^T, the projector of (3.86) */
static void projector(real_t p[9], const real_t x[3])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) p[r * 3 + c] = (r == c ? 1 : 0) - x[r] * x[c];
}

void lindy_leg_screw_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_ke_desc_t *kd = &m->ke[m->leg_ke[leg][0]];
    const lindy_ke_state_t *e = &k->ke[m->leg_ke[leg][0]];
    const real_t *lb = k->lb6[leg];
    real_t p[9];
    projector(p, e->x);
    /* M_4 = (I - x4 x4^T) L_B / d4 (A.69)-(A.70) */
    lindy_mat_mul(k->comp[kd->comp_x].m6, p, lb, 3, 3, 6);
    for (int i = 0; i < 18; i++) k->comp[kd->comp_x].m6[i] /= e->d;
    /* M_d4 = x4^T L_B (A.66)-(A.67) */
    lindy_v3_tmulm(k->comp[kd->comp_d].m6, e->x, lb, 6);
    /* theta4-dot = theta-dot = y_e^T x_e-dot: (A.71) in the redundant pose */
    real_t *mt = k->comp[kd->comp_th].m6;
    lindy_zero(mt, 6);
    lindy_copy(mt + 3, k->ye, 3);
    lindy_copy(k->mq6 + leg * 6, mt, 6);
}

void lindy_leg_screw_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k)
{
    const lindy_ke_desc_t *kd = &m->ke[m->leg_ke[leg][0]];
    const lindy_ke_state_t *e = &k->ke[m->leg_ke[leg][0]];
    const real_t *lb = k->lb6[leg];
    real_t p[9], pd[9], t1[18], t2[18];
    projector(p, e->x);
    /* d/dt [(I - x x^T) / d] = -(x-dot x^T + x x-dot^T) / d - (I - x x^T) d-dot / d^2 */
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            pd[r * 3 + c] = -(e->xd[r] * e->x[c] + e->x[r] * e->xd[c]) / e->d - p[r * 3 + c] * e->dd / (e->d * e->d);
    lindy_mat_mul(t1, pd, lb, 3, 3, 6);
    lindy_mat_mul(t2, p, lbd, 3, 3, 6);
    real_t *md = k->comp[kd->comp_x].m6d;
    for (int i = 0; i < 18; i++) md[i] = t1[i] + t2[i] / e->d;
    real_t a[6], b[6];
    lindy_v3_tmulm(a, e->xd, lb, 6);
    lindy_v3_tmulm(b, e->x, lbd, 6);
    for (int j = 0; j < 6; j++) k->comp[kd->comp_d].m6d[j] = a[j] + b[j];
    real_t *mtd = k->comp[kd->comp_th].m6d;
    real_t yed[3];
    lindy_v3_cross(yed, k->ze, k->pose6_d + 3); /* y_e-dot = z_e x x_e-dot (3.109) */
    lindy_zero(mtd, 6);
    lindy_copy(mtd + 3, yed, 3);
    lindy_copy(k->mq6d + leg * 6, mtd, 6);
}
