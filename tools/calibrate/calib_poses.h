/* The calibration poses lindy-calibrate brings the robot to, and the
 * waypoints motion that visits them (thesis 4.1.3: "a set of poses spread
 * over the workspace").
 *
 * Candidates are drawn in the parameter set's workspace box (work_min,
 * work_max, shrunk about its centre so that the supervisor's limits stay
 * clear), at theta 0 (see the hold below). A candidate is refused when the
 * IKM cannot reach it, or when a rod's leg end B, or its point
 * LINDY_CALIB_SEEN_FRAC of the way up to the elbow A, would image outside
 * the sensor's inner part through the believed camera (a camera at the base
 * sees the lower part of the rods only): such a pose cannot be measured
 * whole. The kept candidates get the edge normals the
 * believed camera predicts, so that calib_select can choose the best
 * conditioned subset before the robot moves; the chosen poses are then
 * ordered as a nearest-neighbour tour from home.
 *
 * The hold. The waypoints planner (core/traj/waypoints.h) rests on each
 * point only for an instant and skips repeated points, so a hold at a pose
 * is written as one more point at the same E with theta turned by
 * LINDY_CALIB_HOLD_DTHETA_RAD, under theta limits chosen so that this
 * segment lasts hold_s (the double-S law's jerk-only case: four phases of
 * hold_s / 4). The nacelle's turn over a hold moves a leg end by about
 * 2 micrometres, and the encoders' forward kinematics measures it anyway.
 * Every other segment changes E only, so only the translation limits apply
 * to it: the theta limits make theta changes between poses impossible,
 * which is why the poses are all at theta 0 (or the hold's small turn).
 */
#ifndef LINDY_TOOLS_CALIB_POSES_H
#define LINDY_TOOLS_CALIB_POSES_H

#include <stddef.h>
#include <stdint.h>

#include "calib_set.h"
#include "robot/robot_params.h"

#define LINDY_CALIB_HOLD_DTHETA_RAD 2e-5 /**< theta turned over a hold */
#define LINDY_CALIB_MAX_CAND LINDY_CALIB_MAX_POSES
#define LINDY_CALIB_SEEN_FRAC 0.15 /**< share of a rod from B up that must image inside the sensor */
/** Two waypoints a pose (its arrival and its hold) within the planner's LINDY_TRAJ_MAX_WAYPOINTS. */
#define LINDY_CALIB_PLAN_MAX_POSES 16

typedef struct {
    int npose;             /**< poses to visit, LINDY_CALIB_MIN_POSES .. LINDY_CALIB_PLAN_MAX_POSES (12) */
    int ncand;             /**< candidates drawn, npose .. LINDY_CALIB_MAX_CAND (48) */
    double box_frac;       /**< share of the workspace box the candidates fill, (0, 1] (0.8) */
    double hold_s;         /**< hold at each pose, [0.1, 5] s (0.3) */
    double speed_mps;      /**< peak speed between poses, (0, 2] (0.5) */
    double accel_mps2;     /**< peak acceleration, (0, 40] (5) */
    double jerk_mps3;      /**< jerk, (0, 4000] (100) */
    double margin_px;      /**< the seen part of a rod must image this far inside the sensor, [0, 200] (24) */
} lindy_calib_plan_opts_t;

typedef struct {
    int nchosen;
    lindy_real_t pose[LINDY_CALIB_MAX_POSES][LINDY_NPOSE]; /**< absolute poses, in visiting order */
    lindy_real_t cond;                                     /**< condition number of (4.5) predicted for them */
    int ncand, unreachable, unseen;                        /**< candidates kept; refused by the IKM; by the image */
} lindy_calib_plan_t;

/** The documented defaults. */
void lindy_calib_plan_defaults(lindy_calib_plan_opts_t *o);

/** Range checks of the options: 0, or -1 with "[calibration] key: ..." in err. */
int lindy_calib_plan_check(const lindy_calib_plan_opts_t *o, char *err, size_t errsz);

/** Sets one [calibration] key from its text: 0, or -1 with the reason in err. */
int lindy_calib_plan_set(lindy_calib_plan_opts_t *o, const char *key, const char *value, char *err, size_t errsz);

/**
 * Draws the candidates (seeded), chooses npose of them with calib_select and
 * orders them. cand is scratch (about 0.9 MB: keep it static). 0, or -1 with
 * the reason in err: too few candidates visible and reachable, or
 * calib_select's refusal (named by lindy_calib_status_name).
 */
int lindy_calib_plan_poses(const lindy_model_t *m, const lindy_robot_params_t *p, const lindy_camera_t *believed,
                           const lindy_calib_plan_opts_t *o, uint64_t seed, lindy_calib_set_t *cand, lindy_calib_plan_t *out,
                           char *err, size_t errsz);

/**
 * The [trajectory] section visiting the plan's poses with a hold at each
 * (above), relative to home, into buf. 0, or -1 when buf is too small.
 */
int lindy_calib_plan_trajectory(const lindy_calib_plan_t *plan, const lindy_robot_params_t *p, const lindy_calib_plan_opts_t *o,
                                char *buf, size_t bufsz);

#endif /* LINDY_TOOLS_CALIB_POSES_H */
