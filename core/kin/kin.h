/* Kinematics of a parallel robot written in its kinematic elements
 * (thesis 2.10-2.13, 2.18.2-2.18.4, A.2.3-A.2.5, 3.3.4.1).
 *
 * lindy_kin_t is the mutable data of one robot state; it is filled in
 * three stages that mirror the thesis' zeroth-, first- and second-order
 * models:
 *   lindy_kin_ikm   pose X        -> q, element directions, points (IKM)
 *   lindy_kin_dkm1  pose velocity -> M matrices (2.141)-(2.152), velocities
 *   lindy_kin_dkm2  pose accel.   -> M-dot (3.114)-(3.116), accelerations
 * Each stage requires the previous one on the same data. Matrices that map
 * the pose velocity come in both pose forms: 6 columns for X6 = [E, x_e]
 * and 4 columns for X4 = [E, theta], related by 6T4 of (3.79). The
 * accelerations need only the X6 form of M-dot, so the X4 form of a
 * component's M-dot is not kept: lindy_kin_m4_dot computes it on request.
 *
 * A robot whose platform turns freely (the Gough-Stewart, free_rotation in
 * robot_params.h) enters through lindy_kin_ikm_se3 and the twist stages
 * instead: its 6 columns are those of the twist zeta = [E-dot, omega]
 * (3.36), which is its minimal velocity, and the X4 forms (m4, mq, t64)
 * are not filled.
 */
#ifndef LINDY_KIN_H
#define LINDY_KIN_H

#include "../robot/model.h"
#include "pose.h"

/** State of one kinematic element (2.24). */
typedef struct {
    lindy_real_t x[3], xd[3], xdd[3]; /**< unit direction and its derivatives */
    lindy_real_t y[3], z[3];          /**< element frame completing x (2.25): z from a fixed axis when set */
    lindy_real_t d, dd, ddd;          /**< length and derivatives, m */
    lindy_real_t th, thd, thdd;       /**< self-rotation and derivatives, rad */
    lindy_real_t a[3];                /**< input point A */
    lindy_real_t s[3], sd[3], sdd[3]; /**< mass centre and derivatives (2.27), (2.30), (2.33) */
    lindy_real_t w[3], wd[3];         /**< rotational velocity (2.37) and acceleration (2.48) */
} lindy_ke_state_t;

/** Motion constraint of one motion-basis component: u = M X-dot (2.108). */
typedef struct {
    lindy_real_t m6[18], m6d[18]; /**< dim x 6 and its time derivative */
    lindy_real_t m4[12];          /**< dim x 4 (M 6T4); its derivative: lindy_kin_m4_dot */
    lindy_real_t u[3], ud[3];     /**< the component's velocity and acceleration */
} lindy_comp_state_t;

typedef struct {
    int order;                              /**< -1 empty, 0 after ikm, 1 after dkm1, 2 after dkm2 */
    lindy_real_t pose[LINDY_NPOSE], pose_d[LINDY_NPOSE], pose_dd[LINDY_NPOSE];
    lindy_real_t pose6[LINDY_NPOSE6], pose6_d[LINDY_NPOSE6], pose6_dd[LINDY_NPOSE6]; /**< a free rotation: [E, x_e],
                                               the twist and its derivative; pose, pose_d, pose_dd then hold E only */
    lindy_real_t xe[3], ye[3], ze[3];       /**< nacelle frame (3.104)-(3.105); the platform's R for a free rotation */
    lindy_real_t t64[LINDY_NPOSE6 * LINDY_NPOSE];  /**< 6T4 (3.79) */
    lindy_real_t t64d[LINDY_NPOSE6 * LINDY_NPOSE]; /**< its time derivative */
    lindy_real_t q[LINDY_NQ_MAX], qd[LINDY_NQ_MAX], qdd[LINDY_NQ_MAX]; /**< active joints */
    lindy_real_t mq6[LINDY_NQ_MAX * 6], mq6d[LINDY_NQ_MAX * 6]; /**< q-dot = Mq X6-dot (2.91), (A.74) */
    lindy_real_t mq[LINDY_NQ_MAX * 4];      /**< the same for X4-dot (3.115); its derivative: lindy_kin_mq_dot */
    lindy_real_t b[LINDY_MAX_LEGS][3];      /**< leg end points B_i */
    lindy_real_t bd[LINDY_MAX_LEGS][3], bdd[LINDY_MAX_LEGS][3];
    lindy_real_t lb6[LINDY_MAX_LEGS][18];   /**< B_i-dot = L_Bi X6-dot (2.141) */
    lindy_real_t joint_cond[LINDY_MAX_LEGS];/**< |x_a^T y_p| of (2.146): 0 at a serial singularity */
    lindy_ke_state_t ke[LINDY_MAX_KE];
    lindy_comp_state_t comp[LINDY_MAX_COMP];
} lindy_kin_t;

/** Smallest |x_a^T y_p| accepted before a leg counts as singular. */
#ifndef LINDY_KIN_SING_TOL
#define LINDY_KIN_SING_TOL LINDY_R(1e-6)
#endif

/** Marks the data empty. */
void lindy_kin_reset(lindy_kin_t *k);

/**
 * Inverse kinematic model from the minimal pose X4 = [E, theta].
 * @retval LINDY_OK
 * @retval LINDY_ERR_NONFINITE  pose not finite
 * @retval LINDY_ERR_UNREACHABLE a leg cannot close (|K| > rho in the arm plane)
 * @retval LINDY_ERR_SINGULAR    a leg is at a serial singularity (x_a normal to y_p)
 * On error k->order is -1 and no output may be used.
 */
int lindy_kin_ikm(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], lindy_kin_t *k);

/**
 * The same from the redundant pose X6 = [E, x_e]; x_e must be a unit vector
 * normal to z_e (LINDY_ERR_ARG otherwise).
 */
int lindy_kin_ikm6(const lindy_model_t *m, const lindy_real_t pose6[LINDY_NPOSE6], lindy_kin_t *k);

/**
 * Inverse kinematic model of a free rotation from the pose [E, R]: R the
 * platform's frame [x_e y_e z_e] in F_o, row-major (its columns are x_e, y_e, z_e).
 * @retval LINDY_ERR_ARG  the model has no free rotation, or R not a rotation (tolerance 1e-6)
 * Otherwise as lindy_kin_ikm. lindy_kin_ikm refuses a free-rotation model.
 */
int lindy_kin_ikm_se3(const lindy_model_t *m, const lindy_real_t e[3], const lindy_real_t rot[9], lindy_kin_t *k);

/** First-order models and velocities of a free rotation from the twist [E-dot, omega] (3.36). Requires order >= 0. */
int lindy_kin_dkm1_twist(const lindy_model_t *m, const lindy_real_t twist[LINDY_NPOSE6], lindy_kin_t *k);

/** Second-order models and accelerations from the twist's derivative [E-ddot, omega-dot] (3.40). Requires order >= 1. */
int lindy_kin_dkm2_twist(const lindy_model_t *m, const lindy_real_t twist_d[LINDY_NPOSE6], lindy_kin_t *k);

/** M of component c in the minimal velocity, dim x LINDY_NMIN(m) row-major: M 6T4 (3.78), or the twist's M. */
static inline const lindy_real_t *lindy_kin_m_min(const lindy_model_t *m, const lindy_kin_t *k, int c)
{
    return LINDY_FREE_ROT(m) ? k->comp[c].m6 : k->comp[c].m4;
}

/** First-order models and velocities from X4-dot. Requires order >= 0. */
int lindy_kin_dkm1(const lindy_model_t *m, const lindy_real_t pose_d[LINDY_NPOSE], lindy_kin_t *k);

/** Second-order models and accelerations from X4-ddot. Requires order >= 1. */
int lindy_kin_dkm2(const lindy_model_t *m, const lindy_real_t pose_dd[LINDY_NPOSE], lindy_kin_t *k);

/**
 * M4-dot = d/dt (M6 6T4) of component c, dim x 4 row-major, the X4 form of
 * x-ddot = M-dot X-dot + M X-ddot (3.114), from the state of lindy_kin_dkm2.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG  NULL argument, c not a component of m, or k->order < 2
 */
int lindy_kin_m4_dot(const lindy_model_t *m, const lindy_kin_t *k, int c, lindy_real_t m4d[12]);

/**
 * Mq-dot in the X4 form, nleg x 4 row-major (3.115)-(3.116), from the state
 * of lindy_kin_dkm2.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG  NULL argument or k->order < 2
 */
int lindy_kin_mq_dot(const lindy_model_t *m, const lindy_kin_t *k, lindy_real_t mqd[LINDY_NQ_MAX * 4]);

/** All three stages at once. */
int lindy_kin_state(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], const lindy_real_t pose_d[LINDY_NPOSE],
                    const lindy_real_t pose_dd[LINDY_NPOSE], lindy_kin_t *k);

#endif /* LINDY_KIN_H */
