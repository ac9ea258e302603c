/* Linear inverse dynamic model (thesis 2.14-2.16, 2.18.5-2.18.7, A.2.6-A.2.7). */
#include "idm.h"

#include "../kin/ke_coords.h"
#include "../lindy_vec.h"

/* A is ndof x nq (2.174). */
_Static_assert(LINDY_NDOF_MAX <= LINDY_LA_MAX_ROWS && LINDY_NQ_MAX <= LINDY_LA_MAX_COLS, "IDM exceeds the LA capacity");

lindy_real_t lindy_coulomb_sign(lindy_real_t s, lindy_real_t band)
{
    /* sign() of (2.55)-(2.57) made smooth: the IDM is evaluated on estimated
     * velocities, and a hard switch at rest would chatter the torque */
    return s / LINDY_SQRT(s * s + band * band);
}

/* Friction torque of a joint with relative rotational velocity dw: the
 * vector form of (2.161)-(2.163), -(f_v dw + f_c dw / sqrt(|dw|^2 + band^2)). */
static void joint_friction(real_t r[3], const real_t dw[3], const lindy_friction_params_t *f, real_t band)
{
    real_t n = LINDY_SQRT(lindy_v3_dot(dw, dw) + band * band);
    lindy_v3_scl(r, dw, -(f->viscous + f->coulomb / n));
}

/* Central inertia dyadic in the base frame: sum of I_k e_k e_k^T over the element frame. */
static void world_inertia(real_t iw[9], const lindy_ke_desc_t *kd, const lindy_ke_state_t *e)
{
    const real_t *ax[3] = { e->x, e->y, e->z };
    lindy_zero(iw, 9);
    for (int k = 0; k < 3; k++)
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) iw[r * 3 + c] += kd->inertia[k] * ax[k][r] * ax[k][c];
}

/* Body efforts of every element: gravity (2.50) and Newton-Euler inertia (2.54). */
static void body_efforts(const lindy_model_t *m, const lindy_kin_t *k, lindy_idm_t *o)
{
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        const lindy_ke_state_t *e = &k->ke[i];
        real_t iw[9], iwv[3];
        for (int r = 0; r < 3; r++) o->force[i][r] = kd->mass * (m->p.gravity[r] - e->sdd[r]);
        world_inertia(iw, kd, e);
        lindy_m3_mulv(o->torque[i], iw, e->wd);
        lindy_m3_mulv(iwv, iw, e->w);
        lindy_v3_addcross(o->torque[i], e->w, iwv);
        lindy_v3_scl(o->torque[i], o->torque[i], -1);
    }
}

/* Passive-joint friction (2.162)-(2.163). Each joint torque acts on both
 * bodies it links, with opposite signs; the reaction on the parent is what
 * makes the dissipated power depend on the relative velocity only. Where
 * the body at B_i only translates (a lateral bar, the Delta's platform
 * parts) and on the lateral bars carrying the central bars, the reaction
 * does no work and is left out; a leg ending on the turning tool (the
 * 3-RRR's platform, m->end_ke) has its wrist on the rate relative to it. */
static void passive_friction(const lindy_model_t *m, const lindy_kin_t *k, lindy_idm_t *o)
{
    real_t band = m->p.coulomb_band_radps, t[3], dw[3];
    for (int i = 0; i < m->nleg; i++) {
        if (m->p.leg[i].type == LINDY_LEG_SCREW) continue; /* the parallelogram legs: RSS, PRISM; and SPS */
        int ep = m->leg_ke[i][0], ea = m->leg_ke[i][1];
        if (m->p.leg[i].type == LINDY_LEG_SPS) {
            /* the base ball joint on the leg's rate (A.34); cylinder and piston turn together */
            joint_friction(t, k->ke[ep].w, &m->p.leg[i].elbow, band);
            lindy_v3_add(o->torque[ep], o->torque[ep], t);
        } else {
            lindy_v3_sub(dw, k->ke[ea].w, k->ke[ep].w);
            joint_friction(t, dw, &m->p.leg[i].elbow, band);
            lindy_v3_add(o->torque[ea], o->torque[ea], t);
            lindy_v3_sub(o->torque[ep], o->torque[ep], t);
        }
        const int eb = LINDY_WITH_PARTIAL_POSE ? m->end_ke[i] : -1;
        lindy_copy(dw, k->ke[ea].w, 3);
        if (eb >= 0) lindy_v3_sub(dw, dw, k->ke[eb].w);
        joint_friction(t, dw, &m->p.leg[i].wrist, band);
        lindy_v3_add(o->torque[ea], o->torque[ea], t);
        if (eb >= 0) lindy_v3_sub(o->torque[eb], o->torque[eb], t);
    }
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        if (kd->role != LINDY_ROLE_NACELLE || kd->dir_sign == 0) continue;
        joint_friction(t, k->ke[i].w, &kd->joint, band);
        lindy_v3_add(o->torque[i], o->torque[i], t);
    }
}

/* Rotor inertia (2.157), (2.52) and actuator friction (2.161), (2.56): a torque on the element,
 * or for a slide a force at its mass centre, which moves with the slide. */
static void actuator_efforts(const lindy_model_t *m, const lindy_kin_t *k, lindy_idm_t *o)
{
    for (int i = 0; i < m->nleg; i++) {
        const lindy_friction_params_t *f = &m->p.leg[i].act.friction;
        o->tau_act_inertia[i] = m->act_inertia[i] * k->qdd[i];
        o->tau_act_friction[i] = f->viscous * k->qd[i] + f->coulomb * lindy_coulomb_sign(k->qd[i], m->p.coulomb_band_radps);
        real_t *effort = m->act_force[i] ? o->force[m->act_ke[i]] : o->torque[m->act_ke[i]];
        lindy_v3_addscl(effort, lindy_actuator_axis(m, k, i), -(o->tau_act_inertia[i] + o->tau_act_friction[i]));
    }
}

/* r (dim) += blk^T v for a 3 x dim block */
static void add_block_t(real_t *r, const real_t *blk, const real_t v[3], int dim)
{
    for (int c = 0; c < dim; c++) r[c] += blk[0 * dim + c] * v[0] + blk[1 * dim + c] * v[1] + blk[2 * dim + c] * v[2];
}

/* Column a of A (2.174): a unit effort of actuator a along its axis,
 * projected like the other efforts through the kinematic coordinates of the
 * element it drives. */
static void actuator_column(const lindy_model_t *m, const lindy_kin_t *k, int a, const lindy_ke_coords_t *kc,
                            lindy_idm_t *o)
{
    const real_t *u = lindy_actuator_axis(m, k, a);
    const int nmin = LINDY_NMIN(m);
    real_t col[LINDY_NDOF_MAX];
    lindy_zero(col, LINDY_NDOF_MAX);
    for (int b = 0; b < kc->n; b++) {
        int c = kc->comp[b], dim = m->comp[c].dim;
        real_t g[3] = { 0, 0, 0 };
        /* e.g. [x_p]x^T z_p = y_p (2.169); a slide's force through the linear coordinates */
        add_block_t(g, m->act_force[a] ? kc->kv[b] : kc->kw[b], u, dim);
        lindy_mat_addtmulv(col, lindy_kin_m_min(m, k, c), g, dim, nmin);
    }
    /* the rows of the robot's degrees of freedom; the structure carries the others (robot_params.h) */
    for (int r = 0; r < LINDY_NDOF(m); r++) o->a[r * m->nleg + a] = col[LINDY_DOF_IDX(m, r)];
}

/* Everything element i contributes through its kinematic coordinates, which
 * are built once here for both uses: its local efforts to the dynamic
 * coordinates (2.105), (2.165), and the column of A of the actuator that
 * drives it, if any. */
static void project_element(const lindy_model_t *m, const lindy_kin_t *k, int i, lindy_idm_t *o)
{
    const lindy_ke_state_t *e = &k->ke[i];
    lindy_ke_coords_t kc;
    lindy_ke_coordinates(m, k, i, &kc);
    for (int b = 0; b < kc.n; b++) {
        int c = kc.comp[b], dim = m->comp[c].dim;
        add_block_t(o->dyn[c], kc.kv[b], o->force[i], dim);
        add_block_t(o->dyn[c], kc.kw[b], o->torque[i], dim);
    }
    /* The friction of an intrinsic prismatic joint (2.57) does virtual
     * work on the joint's own sliding rate d-dot, so it enters the
     * d-coordinate directly. */
    const lindy_ke_desc_t *kd = &m->ke[i];
    if (kd->comp_d >= 0 && kd->leg >= 0) {
        const lindy_friction_params_t *f = &m->p.leg[kd->leg].slide;
        o->dyn[kd->comp_d][0] -= f->viscous * e->dd + f->coulomb * lindy_coulomb_sign(e->dd, m->p.coulomb_band_radps);
    }
    for (int a = 0; a < m->nleg; a++)
        if (m->act_ke[a] == i) actuator_column(m, k, a, &kc, o);
}

/* A = sum_c M_c^T dF_c/dGamma, b = sum_c M_c^T F_c (2.167), (2.171)-(2.174),
 * with M taken in the minimal pose, M 6T4 (3.78), or on the twist of a free
 * rotation ((A.39) with zeta in place of [E-dot, x_e-dot, theta_e-dot]).
 * The dynamic coordinates F_c are summed per basis component over the
 * elements, so b follows once they are complete. */
static void constraint_system(const lindy_model_t *m, const lindy_kin_t *k, lindy_idm_t *o)
{
    for (int c = 0; c < m->ncomp; c++) lindy_zero(o->dyn[c], 3);
    lindy_zero(o->a, LINDY_NDOF_MAX * LINDY_NQ_MAX);
    for (int i = 0; i < m->nke; i++) project_element(m, k, i, o);
    lindy_zero(o->b, LINDY_NDOF_MAX);
    for (int c = 0; c < m->ncomp; c++)
        lindy_mat_addtmulv(o->b, lindy_kin_m_min(m, k, c), o->dyn[c], m->comp[c].dim, LINDY_NMIN(m));
}

int lindy_idm(const lindy_model_t *m, const lindy_kin_t *k, lindy_idm_t *out, lindy_la_work_t *w)
{
    if (m == NULL || k == NULL || out == NULL || w == NULL || k->order < 2) return LINDY_ERR_ARG;
    body_efforts(m, k, out);
    passive_friction(m, k, out);
    actuator_efforts(m, k, out);
    constraint_system(m, k, out);
    real_t rhs[LINDY_NDOF_MAX];
    for (int r = 0; r < LINDY_NDOF(m); r++) rhs[r] = -out->b[LINDY_DOF_IDX(m, r)];
    /* Gamma = -A^+ b by QR, never by the normal equations (2.114), (2.175) */
    int rc = lindy_la_lstsq(out->tau, out->a, rhs, LINDY_NDOF(m), m->nleg, LINDY_IDM_RCOND, w, &out->info);
    if (rc == LINDY_OK && !lindy_allfinite(out->tau, m->nleg)) rc = LINDY_ERR_NONFINITE;
    if (rc == LINDY_ERR_RANK) rc = LINDY_ERR_SINGULAR;
    if (rc != LINDY_OK) lindy_zero(out->tau, LINDY_NQ_MAX);
    return rc;
}
