/* The Orthoglide's leg (A.4): a slider driven along the fixed axis x_p and
 * a parallelogram bar from the slider to B_i. The slider's joint point is
 * P_i + q x_p, and the closure (A.129) is |B_i - P_i - q x_p| = l_b. */
#include "leg_prism.h"

#include "../lindy_vec.h"

int lindy_leg_prism_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    lindy_ke_state_t *sl = &k->ke[m->leg_ke[leg][0]];
    lindy_ke_state_t *lo = &k->ke[m->leg_ke[leg][1]];
    real_t dv[3];
    lindy_v3_sub(dv, k->b[leg], l->base_m);
    /* q^2 - 2 q (x_p . D) + |D|^2 - l_b^2 = 0: the root with the slider behind B_i */
    const real_t u = lindy_v3_dot(dv, l->axis), lb = l->lower_len_m;
    const real_t disc = u * u - lindy_v3_dot(dv, dv) + lb * lb;
    if (!(disc >= 0)) return LINDY_ERR_UNREACHABLE;
    const real_t q = u - LINDY_SQRT(disc);
    k->q[leg] = q;
    lindy_copy(sl->x, l->axis, 3);
    lindy_copy(sl->a, l->base_m, 3);
    sl->d = q;
    lindy_copy(lo->a, l->base_m, 3);
    lindy_v3_addscl(lo->a, l->axis, q);
    real_t ab[3];
    lindy_v3_sub(ab, k->b[leg], lo->a);
    lindy_v3_scl(lo->x, ab, 1 / lb);
    lo->d = lb;
    /* x_b^T x_p of (A.132): 0 when the bar stands across the slide, a serial singularity */
    const real_t s = lindy_v3_dot(lo->x, l->axis);
    k->joint_cond[leg] = LINDY_FABS(s);
    if (LINDY_FABS(s) < LINDY_KIN_SING_TOL) return LINDY_ERR_SINGULAR;
    return LINDY_OK;
}

void lindy_leg_prism_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    const lindy_ke_desc_t *sd = &m->ke[m->leg_ke[leg][0]], *ld = &m->ke[m->leg_ke[leg][1]];
    const lindy_ke_state_t *lo = &k->ke[m->leg_ke[leg][1]];
    const real_t *lb = k->lb6[leg];
    const real_t s = lindy_v3_dot(lo->x, l->axis);
    /* M_d = x_b^T L_B / (x_b^T x_p) (A.132) */
    real_t *md = k->comp[sd->comp_d].m6;
    lindy_v3_tmulm(md, lo->x, lb, 6);
    for (int j = 0; j < 6; j++) md[j] /= s;
    /* M_b = (L_B - x_p M_d) / l_b (A.134) */
    real_t *mb = k->comp[ld->comp_x].m6;
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 6; j++) mb[r * 6 + j] = (lb[r * 6 + j] - l->axis[r] * md[j]) / l->lower_len_m;
    lindy_copy(k->mq6 + leg * 6, md, 6);
}

void lindy_leg_prism_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    const lindy_ke_desc_t *sd = &m->ke[m->leg_ke[leg][0]], *ld = &m->ke[m->leg_ke[leg][1]];
    const lindy_ke_state_t *lo = &k->ke[m->leg_ke[leg][1]];
    const real_t *lb = k->lb6[leg], *md = k->comp[sd->comp_d].m6;
    const real_t s = lindy_v3_dot(lo->x, l->axis), sdot = lindy_v3_dot(lo->xd, l->axis);
    /* d/dt [x_b^T L_B / s] = (x_b-dot^T L_B + x_b^T L_B-dot) / s - M_d s-dot / s */
    real_t *mdd = k->comp[sd->comp_d].m6d, a[6], b[6];
    lindy_v3_tmulm(a, lo->xd, lb, 6);
    lindy_v3_tmulm(b, lo->x, lbd, 6);
    for (int j = 0; j < 6; j++) mdd[j] = (a[j] + b[j] - md[j] * sdot) / s;
    real_t *mbd = k->comp[ld->comp_x].m6d;
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 6; j++) mbd[r * 6 + j] = (lbd[r * 6 + j] - l->axis[r] * mdd[j]) / l->lower_len_m;
    lindy_copy(k->mq6d + leg * 6, mdd, 6);
}
