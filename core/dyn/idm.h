/* Linear inverse dynamic model in the leg orientations (thesis 2.14-2.16,
 * 2.18.5-2.18.7, A.2.6-A.2.7): local forces (Table 2.4) projected on the
 * kinematic coordinates give the dynamic coordinates (2.165), the motion
 * constraints turn them into the dynamic constraints (2.167), and the
 * actuator efforts follow from A Gamma + b = 0 by QR (2.173)-(2.175).
 *
 * The constraint rows are taken in the minimal pose basis X4 (through
 * 6T4, (3.78)-(3.79)): in the redundant basis X6 the components of x_e-dot
 * along x_e and z_e are not motions of the robot, so the virtual work of the
 * dynamic coordinates need not vanish on them and those two rows would bias
 * the least-squares solution. A free rotation takes them on the twist
 * [E-dot, omega], its minimal velocity.
 */
#ifndef LINDY_IDM_H
#define LINDY_IDM_H

#include "../kin/kin.h"
#include "../la/la.h"

#ifndef LINDY_IDM_RCOND
#define LINDY_IDM_RCOND LINDY_R(1e-9) /**< relative pivot below which A counts as singular */
#endif

typedef struct {
    lindy_real_t force[LINDY_MAX_KE][3];  /**< sum of gravity and inertial force at each mass centre */
    lindy_real_t torque[LINDY_MAX_KE][3]; /**< sum of inertial, friction and actuator-reaction torques */
    lindy_real_t dyn[LINDY_MAX_COMP][3];  /**< dynamic coordinates without the actuator efforts (2.170) */
    lindy_real_t a[LINDY_NDOF_MAX * LINDY_NQ_MAX]; /**< A, npose x nq row-major (2.174): the rows of the model's
                                                        degrees of freedom (pose_idx), all four for the Quattro */
    lindy_real_t b[LINDY_NDOF_MAX];       /**< b (2.174), every row of the minimal velocity (LINDY_NMIN) */
    lindy_real_t tau[LINDY_NQ_MAX];       /**< Gamma, joint-side actuator torques (or forces) */
    lindy_real_t tau_act_inertia[LINDY_NQ_MAX]; /**< part of Gamma that drives the rotor inertia */
    lindy_real_t tau_act_friction[LINDY_NQ_MAX];/**< part of Gamma lost in actuator friction */
    lindy_la_info_t info;                 /**< QR diagnostics of the solve */
} lindy_idm_t;

/** Smoothed Coulomb sign s / sqrt(s^2 + band^2), documented in README. */
lindy_real_t lindy_coulomb_sign(lindy_real_t s, lindy_real_t band);

/**
 * Actuator efforts for the state in k (k->order must be 2).
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL or k not at order 2
 * @retval LINDY_ERR_SINGULAR  A rank deficient (parallel singularity); out->tau zeroed
 * @retval LINDY_ERR_NONFINITE the state produced a non-finite effort; out->tau zeroed
 */
int lindy_idm(const lindy_model_t *m, const lindy_kin_t *k, lindy_idm_t *out, lindy_la_work_t *w);

#endif /* LINDY_IDM_H */
