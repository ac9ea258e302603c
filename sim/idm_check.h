/* The exact IDM check (issue contract of lindy-idm-check).
 *
 * The plant (MuJoCo model of the real mechanism, optionally perturbed) plays
 * a thesis trajectory with the playback source (joint PD + feedforward of the
 * nominal core IDM). Every control period (2 ms) the check takes the plant's
 * own motion (pose, velocity, acceleration of E and theta), feeds it to the
 * core IDM of the nominal model, and compares
 *   - nrmse: the torques of the ideal IDM, M qacc + bias - passive =
 *     B tau + J_eq^T lambda in least squares (lindy_plant_reference_torque),
 *     with the core IDM of the same ideal model (viscous friction, no dry
 *     friction: in stiction a dry friction torque follows the other forces,
 *     not the motion, so no IDM of the motion can reproduce it);
 *   - nrmse_vs_applied: the torques the plant's motors applied, dry friction
 *     included, with the core IDM of the full model (smoothed Coulomb).
 * A robot whose platform turns freely (the Gough-Stewart) plays the circle
 * of traj_se3.h instead (the spec's size, speed, theta_amp_rad as each
 * rotation's amplitude, repeat as its laps) and feeds the core [E, R], the
 * twist and its derivative (lindy_kin_ikm_se3 and the twist stages).
 * NRMSE per motor as in thesis (4.18): RMSE / (max - min) of the core's
 * torques. The first 0.2 s at rest let the soft loop closures settle and are
 * not scored.
 */
#ifndef LINDY_SIM_IDM_CHECK_H
#define LINDY_SIM_IDM_CHECK_H

#include "plant_geom.h"
#include "traj_source.h"

typedef struct {
    int nleg;
    long samples;
    double nrmse[LINDY_MAX_LEGS], nrmse_max;
    double nrmse_vs_applied[LINDY_MAX_LEGS];
    double tau_min[LINDY_MAX_LEGS], tau_max[LINDY_MAX_LEGS]; /**< range of the ideal core torques, Nm */
    double loop_violation_max_m;
    double reference_resid_max;   /**< relative residual of the reference least squares */
    double tracking_err_max_m;    /**< playback tracking error of E */
} lindy_idm_check_t;

/** Runs the check; 0, or -1 with a message in err. */
int lindy_idm_check_run(const lindy_robot_params_t *p, const lindy_traj_spec_t *traj, const lindy_plant_noise_t *noise,
                        lindy_idm_check_t *out, char *err, int errsz);

#endif
