/* The playback source's motion: a scenario's [trajectory] spec planned by the
 * core's dispatcher (core/traj/traj.h), evaluated in doubles for the plant,
 * plus the thesis test motions that the command lines of lindy-plant,
 * lindy-idm-check and lindy-camera-shot name with --traj:
 *   square      thesis 4.1.4: 0.08 m side in the xy plane rotated 60 deg about x,
 *               0.25 m/s, 1 m/s^2 (half-cosine sides)
 *   circle      thesis 3.3.4: 0.2 m diameter, 2 m/s, 4 G, in the xy, xz and yz planes
 *   halfcircle  thesis 3.2.3.3: the same as half circles
 *   hold        the home pose
 * Each is a lindy_traj_spec_t like any scenario's, so --traj circle and a
 * scenario that writes the same keys play the same motion bit for bit.
 */
#ifndef LINDY_SIM_TRAJ_SOURCE_H
#define LINDY_SIM_TRAJ_SOURCE_H

#include "traj/traj.h"

typedef struct {
    lindy_traj_t traj;
    double duration_s; /**< lindy_traj_duration() of traj */
} lindy_traj_source_t;

/** The thesis motion of that name ("square", "circle", "halfcircle", "hold") as a spec; 0, or -1 when unknown. */
int lindy_traj_thesis_spec(const char *name, lindy_traj_spec_t *spec);

/** Plans spec around home; 0 or a lindy_status_t code, with the planner's reason in *why (may be NULL). */
int lindy_traj_source_init(lindy_traj_source_t *s, const lindy_traj_spec_t *spec, const double home[4], const char **why);

/** Pose, velocity and acceleration at t (rests at the ends outside [0, duration]). */
int lindy_traj_source_eval(const lindy_traj_source_t *s, double t, double x[4], double xd[4], double xdd[4]);

#endif
