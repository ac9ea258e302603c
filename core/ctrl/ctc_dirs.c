/* The element-direction vector (3.113) and the IDM of direction accelerations (ctc_dirs.h). */
#include "ctc_dirs.h"

#include "../kin/element.h"
#include "../lindy_vec.h"

int lindy_ctc_dirs_supported(const lindy_model_t *m)
{
    if (m == NULL || m->nleg < 1 || m->nleg > LINDY_MAX_LEGS) return 0;
    for (int i = 0; i < m->nleg; i++)
        if (m->p.leg[i].type != LINDY_LEG_RSS || m->leg_nchain[i] != 2) return 0;
    for (int c = 0; c < m->ncomp; c++)
        if (m->comp[c].kind == LINDY_COMP_LEN || m->comp[c].kind == LINDY_COMP_ROT) return 0;
    return 1;
}

int lindy_ctc_ndirs(const lindy_model_t *m) { return m ? 3 * (2 * m->nleg + 1) : 0; }

/* Element carrying direction block j: upper arms, lower legs, then the tool (x_e). */
static int dir_elem(const lindy_model_t *m, int j)
{
    if (j < m->nleg) return m->leg_ke[j][0];
    if (j < 2 * m->nleg) return m->leg_ke[j - m->nleg][1];
    return m->tool_ke;
}

int lindy_ctc_dir_comp(const lindy_model_t *m, int j)
{
    /* the tool element has no x-component of its own: x_e-dot is the pose's */
    return j == 2 * m->nleg ? m->comp_xe : m->ke[dir_elem(m, j)].comp_x;
}

int lindy_ctc_dirs_get(const lindy_model_t *m, const lindy_kin_t *k, lindy_real_t *x, lindy_real_t *xd,
                       lindy_real_t *xdd)
{
    if (m == NULL || k == NULL || !lindy_ctc_dirs_supported(m)) return LINDY_ERR_ARG;
    const int need = xdd ? 2 : (xd ? 1 : 0);
    if (k->order < need) return LINDY_ERR_ARG;
    for (int j = 0; j <= 2 * m->nleg; j++) {
        const lindy_ke_state_t *e = &k->ke[dir_elem(m, j)];
        if (x) lindy_copy(x + 3 * j, e->x, 3);
        if (xd) lindy_copy(xd + 3 * j, e->xd, 3);
        if (xdd) lindy_copy(xdd + 3 * j, e->xdd, 3);
    }
    return LINDY_OK;
}

int lindy_ctc_dirs_set_accel(const lindy_model_t *m, lindy_kin_t *k, const lindy_real_t *u)
{
    if (m == NULL || k == NULL || u == NULL || !lindy_ctc_dirs_supported(m) || k->order < 1) return LINDY_ERR_ARG;
    if (!lindy_allfinite(u, lindy_ctc_ndirs(m))) return LINDY_ERR_NONFINITE;
    const int n = m->nleg;
    const real_t *ue = u + 6 * n;
    real_t yedd[3], edd[3] = { 0, 0, 0 };
    lindy_v3_cross(yedd, k->ze, ue); /* y_e = z_e x x_e with z_e fixed (3.105) */
    for (int i = 0; i < n; i++) {
        const real_t *up = u + 3 * i, *ua = u + 3 * (n + i);
        const int ep = m->leg_ke[i][0], ea = m->leg_ke[i][1];
        lindy_copy(k->comp[m->ke[ep].comp_x].ud, up, 3);
        lindy_copy(k->comp[m->ke[ea].comp_x].ud, ua, 3);
        /* B = P + l_p x_p + l_a x_a, both lengths constant */
        lindy_v3_scl(k->bdd[i], up, k->ke[ep].d);
        lindy_v3_addscl(k->bdd[i], ua, k->ke[ea].d);
        /* E = B - r_x x_e - r_y y_e - c (2.135) */
        const real_t *r = m->p.leg[i].attach_rot_m;
        lindy_v3_add(edd, edd, k->bdd[i]);
        lindy_v3_addscl(edd, ue, -r[0]);
        lindy_v3_addscl(edd, yedd, -r[1]);
        k->qdd[i] = lindy_v3_dot(k->ke[ep].y, up);
    }
    lindy_v3_scl(edd, edd, LINDY_R(1.0) / (real_t)n);
    for (int e = 0; e < m->nke; e++) {
        const lindy_ke_desc_t *kd = &m->ke[e];
        if (kd->role == LINDY_ROLE_NACELLE && kd->comp_x >= 0) lindy_v3_scl(k->comp[kd->comp_x].ud, ue, (real_t)kd->dir_sign);
    }
    lindy_copy(k->comp[m->comp_pos].ud, edd, 3);
    lindy_copy(k->comp[m->comp_xe].ud, ue, 3);
    lindy_copy(k->pose_dd, edd, 3);
    k->pose_dd[3] = lindy_v3_dot(k->ye, ue);
    lindy_copy(k->pose6_dd, edd, 3);
    lindy_copy(k->pose6_dd + 3, ue, 3);
    lindy_ke_accelerations(m, k);
    k->order = 2;
    return LINDY_OK;
}
