/* The scenario trajectory: one reference motion built from a parsed
 * [trajectory] section (DESIGN.md section 5), evaluated once per cycle.
 *
 * Why a dispatcher. The controller and the tools should not know how each
 * test motion is planned; they fill a lindy_traj_spec_t (every key already a
 * number or an enum, defaults from lindy_traj_spec_defaults()), call
 * lindy_traj_init() once, and lindy_traj_eval() each cycle, which does a
 * bounded amount of work and allocates nothing. Positions in the spec are
 * offsets from the robot's home pose in the base frame (m, rad); the
 * evaluation returns the absolute pose X4 = [E, theta] (thesis 3.50) and its
 * first and second time derivatives.
 *
 * Types and the keys they read (all types read offset_m; every field is
 * validated whatever the type, so a bad value in an unused key still shows):
 *   circle, halfcircle  core/traj/circle.h: size_m (diameter), planes,
 *       rotate_x_deg, peak_speed_mps, peak_accel_mps2, theta_amp_rad, repeat.
 *       The tool rotation must also keep theta_speed_radps and
 *       theta_accel_radps2: circle.h bounds |theta-dot| by |theta_amp| V / r
 *       and |theta-ddot| by |theta_amp| peak_accel / r, and a spec whose
 *       bounds exceed them is rejected.
 *   square  the thesis square (4.1.4) of core/traj/profile.h with the
 *       half-cosine law, as sim/traj_source.c plays it: size_m (side), one
 *       square per plane in the listed order (each starting and ending on its
 *       corner (-h, -h) of the plane's (u, v) axes, consecutive squares joined
 *       by a straight segment, and with more than one plane a last segment
 *       back to the first corner, so that every pass is closed; at most 3
 *       planes), rotate_x_deg (the thesis: 60), peak_speed_mps,
 *       peak_accel_mps2, repeat. theta stays at home.
 *   lissajous  core/traj/lissajous.h: size_m, freq_ratio, rotate_x_deg,
 *       peak_speed_mps, peak_accel_mps2, theta_amp_rad, theta_speed_radps,
 *       theta_accel_radps2, repeat (full periods).
 *   waypoints  core/traj/waypoints.h: waypoints, rotate_x_deg, peak_speed_mps,
 *       peak_accel_mps2, jerk_mps3, theta_speed_radps, theta_accel_radps2,
 *       theta_jerk_radps3, repeat.
 *   hold  the pose home + offset_m, theta at home, for hold_s (0 by default;
 *       the pose rests there after the end anyway).
 * Every type rotates about the base x axis through the path centre
 * home + offset_m. Before 0 the pose rests on the start of the motion, from
 * the duration on at its end; circle, halfcircle and lissajous start and end
 * at the centre, square on its first corner, waypoints on the first and the
 * last point.
 *
 * Keys added to DESIGN section 5 (with their defaults): jerk_mps3 = 3924
 * (peak_accel_mps2 39.24 reached in 10 ms), theta_speed_radps = 10,
 * theta_accel_radps2 = 200, theta_jerk_radps3 = 20000 (200 rad/s^2 in 10 ms);
 * hold_s = 0 is not an INI key but set by the caller.
 */
#ifndef LINDY_TRAJ_TRAJ_H
#define LINDY_TRAJ_TRAJ_H

#include "../lindy_types.h"
#include "circle.h"
#include "lissajous.h"
#include "profile.h"
#include "waypoints.h"

#define LINDY_TRAJ_MAX_PLANES LINDY_TRAJ_CIRCLE_MAX_PLANES /**< entries of planes */
#ifndef LINDY_TRAJ_SQUARE_MAX_PLANES
#define LINDY_TRAJ_SQUARE_MAX_PLANES 3 /**< squares in one pass: 5 corners each + 1 fit LINDY_TRAJ_MAX_CORNERS */
#endif
#define LINDY_TRAJ_MAX_REPEAT 1000     /**< repeat, every type */

/** Values of the key `type`. */
typedef enum {
    LINDY_TRAJ_TYPE_CIRCLE = 0,
    LINDY_TRAJ_TYPE_HALFCIRCLE = 1,
    LINDY_TRAJ_TYPE_SQUARE = 2,
    LINDY_TRAJ_TYPE_LISSAJOUS = 3,
    LINDY_TRAJ_TYPE_WAYPOINTS = 4,
    LINDY_TRAJ_TYPE_HOLD = 5
} lindy_traj_type_t;

/** The [trajectory] section, parsed. Plane codes are lindy_traj_plane_t (circle.h). */
typedef struct {
    int type;                                          /**< lindy_traj_type_t */
    lindy_real_t size_m;                               /**< diameter, side, or 2 x lissajous amplitude, m */
    int nplane;                                        /**< entries of plane, 1..LINDY_TRAJ_MAX_PLANES */
    int plane[LINDY_TRAJ_MAX_PLANES];                  /**< lindy_traj_plane_t, playing order */
    lindy_real_t rotate_x_deg;                         /**< about base x through home + offset, deg */
    lindy_real_t offset_m[3];                          /**< path centre from home, m */
    lindy_real_t peak_speed_mps;                       /**< bound on |E-dot| */
    lindy_real_t peak_accel_mps2;                      /**< bound on |E-ddot| */
    lindy_real_t theta_amp_rad;                        /**< tool rotation amplitude (lissajous, circle) */
    int freq_ratio[2];                                 /**< lissajous x:y, 1..LINDY_TRAJ_LISSAJOUS_MAX_FREQ */
    int nwaypoint;                                     /**< rows of waypoint, 0..LINDY_TRAJ_MAX_WAYPOINTS */
    lindy_real_t waypoint[LINDY_TRAJ_MAX_WAYPOINTS][4]; /**< x y z (m) theta (rad), offsets from home */
    int repeat;                                        /**< 1..LINDY_TRAJ_MAX_REPEAT */
    lindy_real_t jerk_mps3;                            /**< bound on |E-dddot| (waypoints) */
    lindy_real_t theta_speed_radps;                    /**< bound on |theta-dot| */
    lindy_real_t theta_accel_radps2;                   /**< bound on |theta-ddot| */
    lindy_real_t theta_jerk_radps3;                    /**< bound on |theta-dddot| (waypoints) */
    lindy_real_t hold_s;                               /**< duration of hold, >= 0 */
} lindy_traj_spec_t;

/** A planned trajectory, set by lindy_traj_init(). */
typedef struct {
    int type;                  /**< lindy_traj_type_t; -1 marks it unusable */
    int repeat;                /**< square: passes of the closed path */
    lindy_real_t home[4];      /**< home pose X4, added to every relative pose */
    lindy_real_t hold[3];      /**< hold: offset_m */
    lindy_real_t t_end_s;      /**< total duration */
    union {
        lindy_traj_circle_t circle;       /**< circle, halfcircle */
        lindy_traj_path_t square;         /**< square: one pass */
        lindy_traj_lissajous_t lissajous;
        lindy_traj_waypoints_t waypoints;
    } u;
} lindy_traj_t;

//---------------------------------- spec ----------------------------------------

/** DESIGN section 5 defaults: circle, 0.2 m, planes xy xz yz, no rotation, no
 *  offset, 2.0 m/s, 39.24 m/s^2, theta_amp 0, freq_ratio 1 2, no waypoints,
 *  repeat 1, and the added keys listed above. NULL is ignored. */
void lindy_traj_spec_defaults(lindy_traj_spec_t *spec);

/** Type code of a name ("circle", "halfcircle", "square", "lissajous",
 *  "waypoints", "hold"); -1 when unknown or NULL. */
int lindy_traj_type_from_name(const char *name);

/** Name of a type code; "unknown" for any other value. */
const char *lindy_traj_type_name(int type);

/** Plane code of a name ("xy", "xz", "yz"); -1 when unknown or NULL. */
int lindy_traj_plane_from_name(const char *name);

/** Name of a plane code; "unknown" for any other value. */
const char *lindy_traj_plane_name(int plane);

//---------------------------------- trajectory ----------------------------------

/**
 * Validates spec and plans its motion around home (X4, absolute).
 * Every rejection returns LINDY_ERR_ARG and, when why is not NULL, points
 * *why at a short static reason naming the key ("waypoints: fewer than 2",
 * "planes: unknown plane code"); on success *why is "ok". On error (traj not
 * NULL) the trajectory is marked unusable, which lindy_traj_eval() rejects.
 * Not for the cycle: planning a lissajous samples its ramps, a search bounded
 * by 64 x 8 checks of 1024 max(a, b) instants that usually stops after one
 * or two (0.2 ms for 1:2, 1.7 ms for 1:16 on an x86-64 development host;
 * circle 0.015 ms). lindy_traj_eval() takes 50 to 70 ns there.
 */
int lindy_traj_init(lindy_traj_t *traj, const lindy_traj_spec_t *spec, const lindy_real_t home[4], const char **why);

/**
 * Absolute pose x = X4 (m, rad), velocity xd and acceleration xdd at time t
 * (s from the start of the motion). Bounded work, no allocation; xd and xdd
 * may be NULL.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       traj or x NULL, or traj unusable
 * @retval LINDY_ERR_NONFINITE t is NaN (t = +-Inf is clamped)
 */
int lindy_traj_eval(const lindy_traj_t *traj, lindy_real_t t, lindy_real_t x[4], lindy_real_t xd[4],
                    lindy_real_t xdd[4]);

/** Total duration in s (0 for NULL or unusable). */
lindy_real_t lindy_traj_duration(const lindy_traj_t *traj);

#endif /* LINDY_TRAJ_TRAJ_H */
