/* The thesis test motions as absolute pose trajectories around the home
 * pose, for the plant's playback source and the IDM check:
 *   square      thesis 4.1.4: 0.08 m side, 0.25 m/s, 1 m/s^2, rotated 60 deg about x
 *   circle      thesis 3.3.4: 0.2 m diameter, 2 m/s, 4 G, in the XY, XZ and YZ planes
 *   halfcircle  thesis 3.2.3.3: the same as half circles
 *   hold        the home pose
 */
#ifndef LINDY_SIM_TRAJ_SOURCE_H
#define LINDY_SIM_TRAJ_SOURCE_H

#include "traj/circle.h"
#include "traj/profile.h"

typedef enum { LINDY_SRC_HOLD = 0, LINDY_SRC_SQUARE, LINDY_SRC_CIRCLE, LINDY_SRC_HALFCIRCLE } lindy_src_kind_t;

typedef struct {
    lindy_src_kind_t kind;
    double home[4];
    double duration_s;
    lindy_traj_path_t square;
    lindy_traj_circle_t circle;
} lindy_traj_source_t;

/** Kind by name ("square", "circle", "halfcircle", "hold"); -1 when unknown. */
int lindy_traj_source_kind(const char *name);

/** Plans the thesis motion of the given kind around home; 0 or a lindy_status_t code. */
int lindy_traj_source_init(lindy_traj_source_t *s, lindy_src_kind_t kind, const double home[4], double hold_s);

/** Pose, velocity and acceleration at t (rests at the ends outside [0, duration]). */
int lindy_traj_source_eval(const lindy_traj_source_t *s, double t, double x[4], double xd[4], double xdd[4]);

#endif
