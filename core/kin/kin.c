/* The three kinematic stages of a robot state: IKM, first- and
 * second-order models (thesis 2.18.2-2.18.3, A.2.3-A.2.4, (3.112)-(3.116)). */
#include "kin.h"

#include "../lindy_vec.h"
#include "element.h"
#include "leg_prism.h"
#include "leg_rss.h"
#include "leg_screw.h"
#include "leg_sps.h"

void lindy_kin_reset(lindy_kin_t *k)
{
    if (k) k->order = -1;
}

/* The part of B_i - E that turns with a free platform, R r_i. */
static void turning_arm(const lindy_model_t *m, int leg, const lindy_kin_t *k, real_t r[3])
{
    lindy_v3_sub(r, k->b[leg], k->pose);
    lindy_v3_sub(r, r, m->p.leg[leg].attach_fix_m);
}

/* L_Bi = [I, r_x I + r_y [z_e]x] (2.141) for B_i = E + r_x x_e + r_y y_e + c_i; for a free
 * rotation B_i-dot = E-dot + omega x R r_i, so L_Bi = [I, -[R r_i]x] on the twist (A.18 with
 * omega in place of [x_e-dot, theta_e-dot]). */
static void leg_end_jacobian(const lindy_model_t *m, int leg, lindy_kin_t *k)
{
    if (LINDY_FREE_ROT(m)) {
        real_t arm[3], sk[9];
        turning_arm(m, leg, k, arm);
        lindy_m3_skew(sk, arm);
        real_t *lb = k->lb6[leg];
        for (int row = 0; row < 3; row++)
            for (int c = 0; c < 3; c++) {
                lb[row * 6 + c] = row == c ? 1 : 0;
                lb[row * 6 + 3 + c] = -sk[row * 3 + c];
            }
        return;
    }
    const real_t *r = m->p.leg[leg].attach_rot_m;
    real_t zs[9];
    lindy_m3_skew(zs, k->ze);
    real_t *lb = k->lb6[leg];
    for (int row = 0; row < 3; row++)
        for (int c = 0; c < 3; c++) {
            lb[row * 6 + c] = row == c ? 1 : 0;
            lb[row * 6 + 3 + c] = (row == c ? r[0] : 0) + r[1] * zs[row * 3 + c];
        }
}

/* L_Bi-dot of (2.141): z_e is fixed, so L_B is constant in the redundant pose.
 * For a free rotation it is [0, -[omega x R r_i]x]. Only the second-order
 * step uses it, so it lives there and is not stored. */
static void leg_end_jacobian_dot(const lindy_model_t *m, int leg, const lindy_kin_t *k, real_t lbd[18])
{
    lindy_zero(lbd, 18);
    if (!LINDY_FREE_ROT(m)) return;
    real_t arm[3], v[3], sk[9];
    turning_arm(m, leg, k, arm);
    lindy_v3_cross(v, k->pose6_d + 3, arm);
    lindy_m3_skew(sk, v);
    for (int row = 0; row < 3; row++)
        for (int c = 0; c < 3; c++) lbd[row * 6 + 3 + c] = -sk[row * 3 + c];
}

/* y_e-dot = z_e x x_e-dot = -theta-dot x_e (3.109), the one quantity 6T4-dot
 * (3.79) is made of */
static void ye_dot(const lindy_kin_t *k, real_t yed[3])
{
    lindy_v3_cross(yed, k->ze, k->pose6_d + 3);
}

/* The legs' IKM once the platform frame and E are in k. */
static int legs_ikm(const lindy_model_t *m, lindy_kin_t *k)
{
    for (int i = 0; i < m->nleg; i++) {
        const lindy_leg_params_t *l = &m->p.leg[i];
        lindy_v3_add(k->b[i], k->pose, l->attach_fix_m);
        lindy_v3_addscl(k->b[i], k->xe, l->attach_rot_m[0]);
        lindy_v3_addscl(k->b[i], k->ye, l->attach_rot_m[1]);
        if (LINDY_FREE_ROT(m)) lindy_v3_addscl(k->b[i], k->ze, l->attach_rot_m[2]);
        int rc;
        if (l->type == LINDY_LEG_RSS) rc = lindy_leg_rss_ikm(m, i, k);
#if LINDY_WITH_PARTIAL_POSE
        else if (l->type == LINDY_LEG_PRISM) rc = lindy_leg_prism_ikm(m, i, k);
#endif
#if LINDY_WITH_FREE_ROTATION
        else if (l->type == LINDY_LEG_SPS) rc = lindy_leg_sps_ikm(m, i, k);
#endif
        else rc = lindy_leg_screw_ikm(m, i, k);
        if (rc != LINDY_OK) return rc;
        leg_end_jacobian(m, i, k);
    }
    lindy_ke_positions(m, k);
    k->order = 0;
    return LINDY_OK;
}

int lindy_kin_ikm(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], lindy_kin_t *k)
{
    if (m == NULL || pose == NULL || k == NULL) return LINDY_ERR_ARG;
    k->order = -1;
    if (LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(pose, LINDY_NPOSE)) return LINDY_ERR_NONFINITE;
    lindy_copy(k->pose, pose, LINDY_NPOSE);
    lindy_pose_6_from_4(m, pose, k->pose6);
    lindy_copy(k->xe, k->pose6 + 3, 3);
    lindy_copy(k->ze, m->p.ze, 3);
    lindy_v3_cross(k->ye, k->ze, k->xe);
    lindy_pose_t64(k->t64, k->ye);
    return legs_ikm(m, k);
}

#if LINDY_WITH_FREE_ROTATION
int lindy_kin_ikm_se3(const lindy_model_t *m, const lindy_real_t e[3], const lindy_real_t rot[9], lindy_kin_t *k)
{
    if (m == NULL || e == NULL || rot == NULL || k == NULL) return LINDY_ERR_ARG;
    k->order = -1;
    if (!LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(e, 3) || !lindy_allfinite(rot, 9)) return LINDY_ERR_NONFINITE;
    real_t col[3][3];
    for (int c = 0; c < 3; c++)
        for (int r = 0; r < 3; r++) col[c][r] = rot[r * 3 + c];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (LINDY_FABS(lindy_v3_dot(col[i], col[j]) - (i == j ? 1 : 0)) > LINDY_R(1e-6)) return LINDY_ERR_ARG;
    real_t zc[3];
    lindy_v3_cross(zc, col[0], col[1]);
    if (lindy_v3_dot(zc, col[2]) < 0) return LINDY_ERR_ARG; /* a reflection */
    lindy_copy(k->pose, e, 3);
    k->pose[3] = 0;
    lindy_copy(k->xe, col[0], 3);
    lindy_copy(k->ye, col[1], 3);
    lindy_copy(k->ze, col[2], 3);
    lindy_copy(k->pose6, e, 3);
    lindy_copy(k->pose6 + 3, col[0], 3);
    lindy_zero(k->t64, LINDY_NPOSE6 * LINDY_NPOSE);
    return legs_ikm(m, k);
}
#endif

int lindy_kin_ikm6(const lindy_model_t *m, const lindy_real_t pose6[LINDY_NPOSE6], lindy_kin_t *k)
{
    if (m == NULL || pose6 == NULL || k == NULL) return LINDY_ERR_ARG;
    real_t pose[LINDY_NPOSE];
    int rc = lindy_pose_4_from_6(m, pose6, pose);
    if (rc != LINDY_OK) {
        k->order = -1;
        return rc;
    }
    return lindy_kin_ikm(m, pose, k);
}

/* r = M6 6T4 for a dim x 6 block: 6T4 only copies E-dot and maps
 * theta-dot onto y_e (3.79), so the product is a copy plus one column. */
static void times_t64(real_t *r, const real_t *m6, const real_t ye[3], int dim)
{
    for (int i = 0; i < dim; i++) {
        const real_t *row = m6 + 6 * i;
        r[4 * i + 0] = row[0];
        r[4 * i + 1] = row[1];
        r[4 * i + 2] = row[2];
        r[4 * i + 3] = row[3] * ye[0] + row[4] * ye[1] + row[5] * ye[2];
    }
}

/* r = M6-dot 6T4 + M6 6T4-dot, the time derivative of M6 6T4 */
static void times_t64_dot(real_t *r, const real_t *m6, const real_t *m6d, const real_t ye[3], const real_t yed[3],
                          int dim)
{
    times_t64(r, m6d, ye, dim);
    for (int i = 0; i < dim; i++) {
        const real_t *row = m6 + 6 * i;
        r[4 * i + 3] += row[3] * yed[0] + row[4] * yed[1] + row[5] * yed[2];
    }
}

/* u = M6 X6-dot and M4 = M6 6T4 for every component (2.108), (3.78) */
static void comps_first_order(const lindy_model_t *m, lindy_kin_t *k)
{
    for (int c = 0; c < m->ncomp; c++) {
        lindy_comp_state_t *cs = &k->comp[c];
        int dim = m->comp[c].dim;
        times_t64(cs->m4, cs->m6, k->ye, dim);
        lindy_mat_mulv(cs->u, cs->m6, k->pose6_d, dim, 6);
    }
}

/* Constant motion constraints: nacelle (2.150) and tool (2.152) components. */
static void fixed_constraints(const lindy_model_t *m, lindy_kin_t *k)
{
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        if (kd->role == LINDY_ROLE_NACELLE && kd->comp_x >= 0) {
            real_t *mm = k->comp[kd->comp_x].m6;
            lindy_zero(mm, 18);
            for (int r = 0; r < 3; r++) mm[r * 6 + 3 + r] = (real_t)kd->dir_sign;
            lindy_zero(k->comp[kd->comp_x].m6d, 18);
        }
    }
    real_t *mp = k->comp[m->comp_pos].m6, *mx = k->comp[m->comp_xe].m6;
    lindy_zero(mp, 18);
    lindy_zero(mx, 18);
    for (int r = 0; r < 3; r++) {
        mp[r * 6 + r] = 1;
        mx[r * 6 + 3 + r] = 1;
    }
    lindy_zero(k->comp[m->comp_pos].m6d, 18);
    lindy_zero(k->comp[m->comp_xe].m6d, 18);
}

/* The first-order stage once k->pose6_d holds X6-dot (or the twist). */
static int legs_dkm1(const lindy_model_t *m, lindy_kin_t *k)
{
    for (int i = 0; i < m->nleg; i++) {
        if (m->p.leg[i].type == LINDY_LEG_RSS) lindy_leg_rss_dkm1(m, i, k);
#if LINDY_WITH_PARTIAL_POSE
        else if (m->p.leg[i].type == LINDY_LEG_PRISM) lindy_leg_prism_dkm1(m, i, k);
#endif
#if LINDY_WITH_FREE_ROTATION
        else if (m->p.leg[i].type == LINDY_LEG_SPS) lindy_leg_sps_dkm1(m, i, k);
#endif
        else lindy_leg_screw_dkm1(m, i, k);
        lindy_mat_mulv(k->bd[i], k->lb6[i], k->pose6_d, 3, 6);
    }
    fixed_constraints(m, k);
    if (!LINDY_FREE_ROT(m)) {
        comps_first_order(m, k);
        times_t64(k->mq, k->mq6, k->ye, m->nleg);
    } else {
        for (int c = 0; c < m->ncomp; c++) lindy_mat_mulv(k->comp[c].u, k->comp[c].m6, k->pose6_d, m->comp[c].dim, 6);
    }
    lindy_mat_mulv(k->qd, k->mq6, k->pose6_d, m->nleg, 6); /* (3.115) */
    lindy_ke_velocities(m, k);
    k->order = 1;
    return LINDY_OK;
}

int lindy_kin_dkm1(const lindy_model_t *m, const lindy_real_t pose_d[LINDY_NPOSE], lindy_kin_t *k)
{
    if (m == NULL || pose_d == NULL || k == NULL) return LINDY_ERR_ARG;
    if (k->order < 0 || LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(pose_d, LINDY_NPOSE)) return LINDY_ERR_NONFINITE;
    k->order = 0;
    lindy_copy(k->pose_d, pose_d, LINDY_NPOSE);
    lindy_mat_mulv(k->pose6_d, k->t64, pose_d, 6, 4);
    return legs_dkm1(m, k);
}

#if LINDY_WITH_FREE_ROTATION
int lindy_kin_dkm1_twist(const lindy_model_t *m, const lindy_real_t twist[LINDY_NPOSE6], lindy_kin_t *k)
{
    if (m == NULL || twist == NULL || k == NULL) return LINDY_ERR_ARG;
    if (k->order < 0 || !LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(twist, LINDY_NPOSE6)) return LINDY_ERR_NONFINITE;
    k->order = 0;
    lindy_copy(k->pose_d, twist, 3);
    k->pose_d[3] = 0;
    lindy_copy(k->pose6_d, twist, LINDY_NPOSE6);
    return legs_dkm1(m, k);
}
#endif

static int legs_dkm2(const lindy_model_t *m, lindy_kin_t *k);

int lindy_kin_dkm2(const lindy_model_t *m, const lindy_real_t pose_dd[LINDY_NPOSE], lindy_kin_t *k)
{
    if (m == NULL || pose_dd == NULL || k == NULL) return LINDY_ERR_ARG;
    if (k->order < 1 || LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(pose_dd, LINDY_NPOSE)) return LINDY_ERR_NONFINITE;
    k->order = 1;
    lindy_copy(k->pose_dd, pose_dd, LINDY_NPOSE);
    real_t yed[3];
    ye_dot(k, yed);
    lindy_pose_t64(k->t64d, yed);
    for (int r = 0; r < 3; r++) k->t64d[r * 4 + r] = 0;
    /* X6-ddot = 6T4-dot X4-dot + 6T4 X4-ddot */
    real_t tmp[6];
    lindy_mat_mulv(k->pose6_dd, k->t64, pose_dd, 6, 4);
    lindy_mat_mulv(tmp, k->t64d, k->pose_d, 6, 4);
    for (int j = 0; j < 6; j++) k->pose6_dd[j] += tmp[j];
    return legs_dkm2(m, k);
}

#if LINDY_WITH_FREE_ROTATION
int lindy_kin_dkm2_twist(const lindy_model_t *m, const lindy_real_t twist_d[LINDY_NPOSE6], lindy_kin_t *k)
{
    if (m == NULL || twist_d == NULL || k == NULL) return LINDY_ERR_ARG;
    if (k->order < 1 || !LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(twist_d, LINDY_NPOSE6)) return LINDY_ERR_NONFINITE;
    k->order = 1;
    lindy_copy(k->pose_dd, twist_d, 3);
    k->pose_dd[3] = 0;
    lindy_copy(k->pose6_dd, twist_d, LINDY_NPOSE6);
    return legs_dkm2(m, k);
}
#endif

/* The second-order stage once k->pose6_dd holds X6-ddot (or the twist's derivative). */
static int legs_dkm2(const lindy_model_t *m, lindy_kin_t *k)
{
    for (int i = 0; i < m->nleg; i++) {
        real_t lbd[18], a[3], b[3];
        leg_end_jacobian_dot(m, i, k, lbd);
        if (m->p.leg[i].type == LINDY_LEG_RSS) lindy_leg_rss_dkm2(m, i, lbd, k);
#if LINDY_WITH_PARTIAL_POSE
        else if (m->p.leg[i].type == LINDY_LEG_PRISM) lindy_leg_prism_dkm2(m, i, lbd, k);
#endif
#if LINDY_WITH_FREE_ROTATION
        else if (m->p.leg[i].type == LINDY_LEG_SPS) lindy_leg_sps_dkm2(m, i, lbd, k);
#endif
        else lindy_leg_screw_dkm2(m, i, lbd, k);
        /* B_i-ddot = L_Bi X6-ddot + L_Bi-dot X6-dot, the derivative of (2.141) */
        lindy_mat_mulv(a, k->lb6[i], k->pose6_dd, 3, 6);
        lindy_mat_mulv(b, lbd, k->pose6_d, 3, 6);
        lindy_v3_add(k->bdd[i], a, b);
    }
    /* x-ddot = M-dot X-dot + M X-ddot (3.114) in the X6 form; the X4 form of
     * M-dot is lindy_kin_m4_dot */
    for (int c = 0; c < m->ncomp; c++) {
        lindy_comp_state_t *cs = &k->comp[c];
        int dim = m->comp[c].dim;
        real_t v1[3], v2[3];
        lindy_mat_mulv(v1, cs->m6d, k->pose6_d, dim, 6);
        lindy_mat_mulv(v2, cs->m6, k->pose6_dd, dim, 6);
        for (int r = 0; r < dim; r++) cs->ud[r] = v1[r] + v2[r];
    }
    /* q-ddot = Mq-dot X-dot + Mq X-ddot (3.116) in the X6 form; the X4 form of
     * Mq-dot is lindy_kin_mq_dot */
    real_t a4[LINDY_NQ_MAX], b4[LINDY_NQ_MAX];
    lindy_mat_mulv(a4, k->mq6d, k->pose6_d, m->nleg, 6);
    lindy_mat_mulv(b4, k->mq6, k->pose6_dd, m->nleg, 6);
    for (int i = 0; i < m->nleg; i++) k->qdd[i] = a4[i] + b4[i];
    lindy_ke_accelerations(m, k);
    k->order = 2;
    return LINDY_OK;
}

int lindy_kin_m4_dot(const lindy_model_t *m, const lindy_kin_t *k, int c, lindy_real_t m4d[12])
{
    if (m == NULL || k == NULL || m4d == NULL || k->order < 2 || LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    if (c < 0 || c >= m->ncomp) return LINDY_ERR_ARG;
    const lindy_comp_state_t *cs = &k->comp[c];
    real_t yed[3];
    ye_dot(k, yed);
    times_t64_dot(m4d, cs->m6, cs->m6d, k->ye, yed, m->comp[c].dim);
    return LINDY_OK;
}

int lindy_kin_mq_dot(const lindy_model_t *m, const lindy_kin_t *k, lindy_real_t mqd[LINDY_NQ_MAX * 4])
{
    if (m == NULL || k == NULL || mqd == NULL || k->order < 2 || LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    real_t yed[3];
    ye_dot(k, yed);
    times_t64_dot(mqd, k->mq6, k->mq6d, k->ye, yed, m->nleg); /* (3.116) */
    return LINDY_OK;
}

int lindy_kin_state(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], const lindy_real_t pose_d[LINDY_NPOSE],
                    const lindy_real_t pose_dd[LINDY_NPOSE], lindy_kin_t *k)
{
    int rc = lindy_kin_ikm(m, pose, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1(m, pose_d, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm2(m, pose_dd, k);
    if (rc != LINDY_OK && k != NULL) k->order = -1;
    return rc;
}
