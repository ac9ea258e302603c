/* Leg-based Cartesian-space computed-torque control (LCS-CTC, thesis
 * Proposition II, (3.74)-(3.77)) of a platform that turns freely (the
 * Gough-Stewart): the control variable is the pose [E, R], its error
 *   e = [E* - E; log(R* R^T)]
 * (3.75) on SE(3), its rate the twist error zeta* - zeta, and the
 * pseudo-control the twist derivative
 *   omega = zeta*-dot + Kp e + Kd (zeta* - zeta),  Kp = w^2, Kd = 2 zeta_d w
 * (3.76). As for X4 (ctc.h), u = M-dot zeta + M omega (3.77) is the
 * second-order kinematics at the estimated state with zeta-dot = omega
 * (lindy_kin_dkm2_twist), and Gamma = IDM(u, zeta, X) (3.71). Each force is
 * clamped to its own limit, scale * peak_torque * gear_ratio (joint side),
 * for the reasons ctc.h gives.
 */
#ifndef LINDY_CTC_SE3_H
#define LINDY_CTC_SE3_H

#include "../dyn/idm.h"
#include "../kin/kin.h"

/** A motion of the freely turning platform at one instant. */
typedef struct {
    lindy_real_t e[3], rot[9]; /**< [E, R], R row-major, its columns x_e, y_e, z_e */
    lindy_real_t twist[6];     /**< [E-dot, omega], base frame */
    lindy_real_t twist_d[6];   /**< its derivative (the reference's feed-forward; unused for the estimate) */
} lindy_se3_motion_t;

typedef struct {
    lindy_real_t omega_radps;  /**< w of (3.66), > 0 */
    lindy_real_t zeta;         /**< damping ratio, > 0 */
    lindy_real_t torque_scale; /**< limit as a fraction of the peak, (0, 1] */
} lindy_ctc_se3_opts_t;

typedef struct {
    lindy_real_t tau[LINDY_NQ_MAX];     /**< joint-side efforts after the clamp (N for a leg) */
    lindy_real_t tau_idm[LINDY_NQ_MAX]; /**< before it */
    int nsaturated;                     /**< efforts clamped */
    lindy_real_t err_m, err_rad;        /**< |E* - E|, |log(R* R^T)| */
} lindy_ctc_se3_out_t;

/**
 * One step at the estimated state est for the reference ref.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG  NULL, a model without a free rotation, or options out of range
 * @retval the kinematics' and the IDM's errors (unreachable, singular, non-finite); out->tau zeroed
 */
int lindy_ctc_se3_step(const lindy_model_t *m, const lindy_ctc_se3_opts_t *o, const lindy_se3_motion_t *ref,
                       const lindy_se3_motion_t *est, lindy_kin_t *k, lindy_idm_t *idm, lindy_la_work_t *w,
                       lindy_ctc_se3_out_t *out);

#endif /* LINDY_CTC_SE3_H */
