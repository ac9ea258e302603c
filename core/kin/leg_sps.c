/* The Gough-Stewart's leg (A.1): the closure (A.10) is B_i - A_i = d_a x_a,
 * so d_a and x_a follow from B_i alone, and their rates from B_i-dot = L_B
 * X-dot by splitting it along x_a and across it, (A.19)-(A.22). The cylinder
 * holds the constant part l_c of d_a and the piston the rest. */
#include "leg_sps.h"

#include "../lindy_vec.h"

#if LINDY_WITH_FREE_ROTATION

int lindy_leg_sps_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_leg_params_t *l = &m->p.leg[leg];
    lindy_ke_state_t *cy = &k->ke[m->leg_ke[leg][0]];
    lindy_ke_state_t *pi = &k->ke[m->leg_ke[leg][1]];
    real_t ab[3];
    lindy_v3_sub(ab, k->b[leg], l->base_m);
    const real_t da = lindy_v3_norm(ab);
    /* the piston must reach out of the cylinder's end: past that, no length closes the leg */
    if (!(da > l->upper_len_m)) return LINDY_ERR_UNREACHABLE;
    k->q[leg] = da;
    lindy_v3_scl(cy->x, ab, 1 / da);
    lindy_copy(cy->a, l->base_m, 3);
    cy->d = l->upper_len_m;
    lindy_copy(pi->x, cy->x, 3);
    lindy_copy(pi->a, l->base_m, 3);
    lindy_v3_addscl(pi->a, cy->x, l->upper_len_m);
    pi->d = da - l->upper_len_m;
    /* a telescopic leg has no serial singularity short of zero length */
    k->joint_cond[leg] = 1;
    return LINDY_OK;
}

void lindy_leg_sps_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    const lindy_ke_desc_t *pd = &m->ke[m->leg_ke[leg][1]];
    const lindy_ke_state_t *pi = &k->ke[m->leg_ke[leg][1]];
    const real_t *lb = k->lb6[leg];
    const real_t da = k->q[leg];
    /* M_d = x_a^T L_B (A.20) */
    real_t *md = k->comp[pd->comp_d].m6;
    lindy_v3_tmulm(md, pi->x, lb, 6);
    /* M_a = (L_B - x_a M_d) / d_a (A.22) */
    real_t *ma = k->comp[pd->comp_x].m6;
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 6; j++) ma[r * 6 + j] = (lb[r * 6 + j] - pi->x[r] * md[j]) / da;
    lindy_copy(k->mq6 + leg * 6, md, 6);
}

void lindy_leg_sps_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k)
{
    const lindy_ke_desc_t *pd = &m->ke[m->leg_ke[leg][1]];
    const lindy_ke_state_t *pi = &k->ke[m->leg_ke[leg][1]];
    const real_t *lb = k->lb6[leg];
    const real_t *md = k->comp[pd->comp_d].m6, *ma = k->comp[pd->comp_x].m6;
    const real_t da = k->q[leg];
    real_t xd[3], dd;
    lindy_mat_mulv(xd, ma, k->pose6_d, 3, 6);
    lindy_mat_mulv(&dd, md, k->pose6_d, 1, 6);
    /* M_d-dot = x_a-dot^T L_B + x_a^T L_B-dot */
    real_t *mdd = k->comp[pd->comp_d].m6d, a[6], b[6];
    lindy_v3_tmulm(a, xd, lb, 6);
    lindy_v3_tmulm(b, pi->x, lbd, 6);
    for (int j = 0; j < 6; j++) mdd[j] = a[j] + b[j];
    /* M_a-dot = (L_B-dot - x_a-dot M_d - x_a M_d-dot - d_a-dot M_a) / d_a */
    real_t *mad = k->comp[pd->comp_x].m6d;
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 6; j++)
            mad[r * 6 + j] = (lbd[r * 6 + j] - xd[r] * md[j] - pi->x[r] * mdd[j] - dd * ma[r * 6 + j]) / da;
    lindy_copy(k->mq6d + leg * 6, mdd, 6);
}

#endif /* LINDY_WITH_FREE_ROTATION */
