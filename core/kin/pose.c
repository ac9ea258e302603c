/* The two pose forms of the Quattro-type end effector and the map between
 * them (thesis (3.50)-(3.51), (3.79), (3.104)-(3.105)). */
#include "pose.h"

#include "../lindy_vec.h"

void lindy_pose_t64(lindy_real_t t64[LINDY_NPOSE6 * LINDY_NPOSE], const lindy_real_t ye[3])
{
    /* thesis (3.79): X6-dot = [I 0; 0 y_e] X4-dot, since x_e-dot = theta-dot y_e */
    lindy_zero(t64, LINDY_NPOSE6 * LINDY_NPOSE);
    t64[0 * 4 + 0] = 1;
    t64[1 * 4 + 1] = 1;
    t64[2 * 4 + 2] = 1;
    t64[3 * 4 + 3] = ye[0];
    t64[4 * 4 + 3] = ye[1];
    t64[5 * 4 + 3] = ye[2];
}

static void nacelle_axes(const lindy_model_t *m, real_t theta, real_t xe[3], real_t ye[3])
{
    real_t ye0[3];
    lindy_v3_cross(ye0, m->p.ze, m->p.xe0);
    real_t c = LINDY_COS(theta), s = LINDY_SIN(theta);
    for (int j = 0; j < 3; j++) xe[j] = c * m->p.xe0[j] + s * ye0[j];
    lindy_v3_cross(ye, m->p.ze, xe); /* (3.105) */
}

void lindy_pose_6_from_4(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], lindy_real_t pose6[LINDY_NPOSE6])
{
    real_t ye[3];
    lindy_copy(pose6, pose, 3);
    nacelle_axes(m, pose[3], pose6 + 3, ye);
}

int lindy_pose_4_from_6(const lindy_model_t *m, const lindy_real_t pose6[LINDY_NPOSE6], lindy_real_t pose[LINDY_NPOSE])
{
    if (m == NULL || pose6 == NULL || pose == NULL) return LINDY_ERR_ARG;
    if (!lindy_allfinite(pose6, LINDY_NPOSE6)) return LINDY_ERR_NONFINITE;
    const real_t *xe = pose6 + 3;
    if (LINDY_FABS(lindy_v3_norm(xe) - 1) > LINDY_R(1e-6) || LINDY_FABS(lindy_v3_dot(xe, m->p.ze)) > LINDY_R(1e-6))
        return LINDY_ERR_ARG;
    real_t ye0[3];
    lindy_v3_cross(ye0, m->p.ze, m->p.xe0);
    lindy_copy(pose, pose6, 3);
    pose[3] = LINDY_ATAN2(lindy_v3_dot(xe, ye0), lindy_v3_dot(xe, m->p.xe0));
    return LINDY_OK;
}
