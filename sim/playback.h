/* Playback motion source: follows a pose trajectory with joint PD plus the
 * feedforward of the core's IDM on the nominal model, so that tests can move
 * the plant without the firmware. */
#ifndef LINDY_SIM_PLAYBACK_H
#define LINDY_SIM_PLAYBACK_H

#include "dyn/idm.h"
#include "kin/kin.h"

typedef struct {
    lindy_model_t model;
    lindy_kin_t kin;
    lindy_idm_t idm;
    lindy_la_work_t work;
    double kp, kd; /**< joint PD gains, Nm/rad and Nm s/rad */
    double kp_joint[LINDY_MAX_LEGS], kd_joint[LINDY_MAX_LEGS]; /**< per joint: kp, kd, scaled for a screw leg */
    double q_ref[LINDY_MAX_LEGS], qd_ref[LINDY_MAX_LEGS];
} lindy_playback_t;

/** Default gains: kp = 4000 Nm/rad, kd = 60 Nm s/rad (~140 rad/s on the arm inertia);
 *  a screw leg's joint gets them scaled by its inertia / 0.2 kg m^2, and so do
 *  the legs of a robot with fewer than four pose coordinates (3-RRR, five-bar,
 *  Orthoglide: a slide's gains in N/m and N s/m, scaled by its mass in kg)
 *  and the Gough-Stewart's telescopic legs (scaled by the rotor's mass on the
 *  leg and the piston's). */
int lindy_playback_init(lindy_playback_t *pb, const lindy_robot_params_t *p, double kp, double kd);

/**
 * Torques for the reference pose state (x, xd, xdd) given the measured
 * joints: tau = IDM(x, xd, xdd) + kp (q_ref - q) + kd (qd_ref - qd).
 * Returns a lindy_status_t code of the core (reference unreachable, ...).
 */
int lindy_playback_torque(lindy_playback_t *pb, const double x[4], const double xd[4], const double xdd[4],
                          const double q[LINDY_MAX_LEGS], const double qd[LINDY_MAX_LEGS], double tau[LINDY_MAX_LEGS]);

/**
 * The same for a robot whose platform turns freely (the Gough-Stewart):
 * the reference pose [E, R] (R row-major, columns x_e, y_e, z_e), its twist
 * [E-dot, omega] and the twist's derivative, omega in the base frame.
 */
int lindy_playback_torque_se3(lindy_playback_t *pb, const double e[3], const double rot[9], const double twist[6],
                              const double twist_d[6], const double q[LINDY_MAX_LEGS], const double qd[LINDY_MAX_LEGS],
                              double tau[LINDY_MAX_LEGS]);

#endif
