/* The playback motion of a robot whose platform turns freely (the
 * Gough-Stewart, thesis A.1): the pose [E, R] rather than X4 = [E, theta].
 *
 * The circle: E on a horizontal circle through home (its centre radius_m
 * along -x_o of it), the platform turning about all three axes with it,
 *   R = Rz(a) Ry(b) Rx(c),  c = amp[0] sin(phi), b = amp[1] sin(2 phi),
 *                           a = amp[2] sin(3 phi)
 * where phi is the angle along the circle: harmonics 1, 2, 3 keep the three
 * rotations independent of one another and all of them back at 0 when E is.
 * phi-dot rises from 0 to V / r over one lap's time with a half-cosine law
 * (continuous acceleration), holds, and falls back the same way; the ramps
 * together take one lap, so `laps` is the motion's length in laps.
 * The twist is [E-dot, omega] with omega in the base frame,
 *   omega = a' z + b' Rz y + c' Rz Ry x,
 * and its derivative [E-ddot, omega-dot], analytic (thesis (3.36), (3.40)).
 */
#ifndef LINDY_TRAJ_SE3_H
#define LINDY_TRAJ_SE3_H

#include "traj.h"

typedef struct {
    double home[3];
    double radius_m, speed_mps, amp[3];
    int laps;
    double ramp_s, cruise_s, duration_s;
} lindy_traj_se3_t;

/** Plans the circle; 0, or -1 when the radius, the speed or the laps are not positive or an amplitude not finite. */
int lindy_traj_se3_circle(lindy_traj_se3_t *s, const double home[3], double diameter_m, double speed_mps, int laps,
                          const double amp[3]);

/**
 * The circle a trajectory spec (traj.h) asks of such a robot, the one both lindy-plant's playback
 * and lindy-ctl plan from a scenario's [trajectory]: type circle only; size_m its diameter,
 * peak_speed_mps its speed, repeat its laps, and theta_amp_rad the amplitude of each of the three
 * turns. 0, or -1 with *why (a static string) when the spec is not that or cannot be planned.
 */
int lindy_traj_se3_from_spec(lindy_traj_se3_t *s, const lindy_traj_spec_t *spec, const double home[3],
                             const char **why);

/** E, R (row-major, columns x_e y_e z_e), the twist and its derivative at t (at rest at home outside [0, duration]). */
void lindy_traj_se3_eval(const lindy_traj_se3_t *s, double t, double e[3], double rot[9], double twist[6],
                         double twist_d[6]);

#endif
