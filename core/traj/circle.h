/* The thesis circle and half-circle test motions as a pose trajectory.
 *
 * Thesis 3.3.4 plans "a 0.2 m diameter reference circle motion with 2 m/s
 * maximum velocity and 4G maximum acceleration ... such that it spans XY,
 * XZ and YZ planes"; thesis 3.2.3.3 uses the same motion as half-circles.
 * The output is the minimal pose X4 = [E; theta] of (3.51)-(3.52) with its
 * first and second time derivatives, in closed form at any time t.
 *
 * Shape. The motion starts at rest at the centre c = offset (offset 0 is the
 * robot's home), runs a straight segment to the first arc, plays one arc per
 * listed plane, joins consecutive arcs with straight segments where their end
 * and start differ, and returns to c. With repeat > 1 the list of arcs plays
 * again, identically, after a straight segment from the last arc's end back to
 * the first arc's start. The whole path is finally turned by rotate_x_deg
 * about the base x axis through c, as the thesis square (4.1.4) is.
 *
 * Arcs. The plane with in-plane axes (u, v) is xy: (x, y), xz: (x, z) or
 * yz: (y, z). Every arc starts on one of the four axis points +u, +v, -u, -v
 * (quarter k = 0, 1, 2, 3) and turns from quarter k towards quarter k + 1,
 * that is counter-clockwise about u x v. A circle comes back to its start
 * after 360 deg; a half-circle ends after 180 deg at the opposite end of the
 * diameter. The start is the axis point nearest to where the motion is (the
 * previous arc's end, or c for the first arc); among equally near ones, one
 * whose end lies on the next plane's circle; then the lowest quarter. Two
 * planes share the points on their common axis (xy and xz share +-x, xz and
 * yz +-z, xy and yz +-y), so consecutive arcs in different planes join with
 * no straight segment where the geometry allows it (the look-ahead is one
 * arc deep, so a long list may keep a join that a deeper search would
 * avoid). For xy xz yz that is
 * circle: +x (xy) -> +x (xz) -> join r sqrt 2 -> +y (yz);
 * half-circle: +x -> -x (xy), -x -> +x (xz), join r sqrt 2, +y -> -y (yz).
 *
 * Speed. Every segment follows the same rest-to-rest law with continuous
 * acceleration: a half-cosine ramp s-dot = V (1 - cos(pi t / T)) / 2 over T,
 * a cruise at V, and the mirrored ramp. On an arc of radius r the total
 * acceleration is a^2 = s-ddot^2 + (s-dot^2 / r)^2; the ramp keeps it at most
 * the peak (see circle.c for the argument) with cruise speed V at most
 * min(peak speed, sqrt(peak_accel r)). Straight segments use the same ramp
 * with tangential peak just under peak_accel and V at most the peak speed.
 * Speeds and the straight segments' acceleration are planned 2.3e-5 below
 * the limits, the arcs' grid margin (circle.c), so that rounding cannot cross
 * them.
 * Thesis case (r = 0.1 m, 2 m/s, 39.24 m/s^2): V = 1.98089 m/s (the
 * centripetal bound, below 2 m/s), T = 0.08346 s, an arc lasts 0.40065 s
 * (circle) or 0.24206 s (half-circle), and the whole motion over xy xz yz,
 * approach and return included, 1.6055 s (circle) or 1.1297 s (half-circle).
 * The peak total acceleration is 39.2396 m/s^2.
 *
 * Tool rotation. Along an arc at angle phi (0 at its start) the tool turns by
 * theta = theta_amp sin(phi); theta is 0 on straight segments and at every
 * arc end. Since phi = s / r, |theta-dot| <= |theta_amp| V / r and
 * |theta-ddot| <= |theta_amp| peak_accel / r, both continuous.
 */
#ifndef LINDY_TRAJ_CIRCLE_H
#define LINDY_TRAJ_CIRCLE_H

#include "../lindy_types.h"
#include "profile.h"

#ifndef LINDY_TRAJ_CIRCLE_MAX_PLANES
#define LINDY_TRAJ_CIRCLE_MAX_PLANES 6 /**< arcs in one pass */
#endif
#ifndef LINDY_TRAJ_CIRCLE_MAX_REPEAT
#define LINDY_TRAJ_CIRCLE_MAX_REPEAT 1000 /**< passes; keeps t resolvable in float */
#endif

/** Arc kind of lindy_traj_circle_cfg_t.kind. */
typedef enum {
    LINDY_TRAJ_CIRCLE_FULL = 0, /**< 360 deg arcs */
    LINDY_TRAJ_CIRCLE_HALF = 1  /**< 180 deg arcs, end to end of a diameter */
} lindy_traj_circle_kind_t;

/** Plane codes of lindy_traj_circle_cfg_t.plane. */
typedef enum {
    LINDY_TRAJ_PLANE_XY = 0,
    LINDY_TRAJ_PLANE_XZ = 1,
    LINDY_TRAJ_PLANE_YZ = 2
} lindy_traj_plane_t;

/** Inputs, one field per key of the scenario's [trajectory] section. */
typedef struct {
    int kind;                                    /**< lindy_traj_circle_kind_t */
    lindy_real_t size_m;                         /**< diameter, m */
    int nplane;                                  /**< arcs in one pass, 1..LINDY_TRAJ_CIRCLE_MAX_PLANES */
    int plane[LINDY_TRAJ_CIRCLE_MAX_PLANES];     /**< lindy_traj_plane_t, in playing order */
    lindy_real_t rotate_x_deg;                   /**< rotation of the whole path about base x, deg */
    lindy_real_t offset_m[3];                    /**< centre c of the arcs, offset from home, m */
    lindy_real_t peak_speed_mps;                 /**< bound on |E-dot| */
    lindy_real_t peak_accel_mps2;                /**< bound on |E-ddot| */
    lindy_real_t theta_amp_rad;                  /**< tool rotation amplitude along the arcs */
    int repeat;                                  /**< passes, 1..LINDY_TRAJ_CIRCLE_MAX_REPEAT */
} lindy_traj_circle_cfg_t;


/** One straight segment or arc. */
typedef struct {
    int is_arc;                /**< 1 arc, 0 straight segment */
    lindy_real_t p0[3];        /**< segment: start point; arc: centre, m */
    lindy_real_t a[3];         /**< segment: unit direction (0 if empty); arc: unit vector centre -> start */
    lindy_real_t b[3];         /**< arc: unit tangent at the start, direction of travel */
    lindy_real_t radius_m;     /**< arc radius */
    lindy_real_t t_start_s;    /**< start time within its phase (see lindy_traj_circle_t) */
    lindy_traj_cosramp_t prof; /**< arc length law */
} lindy_traj_circle_seg_t;

/** Planned motion, set by lindy_traj_circle_init(). */
typedef struct {
    int nseg;                  /**< segments of one pass, 2 nplane - 1; 0 marks it unusable */
    int repeat;                /**< passes */
    lindy_real_t theta_amp_rad;
    lindy_real_t centre[3];    /**< start and end of the motion, m */
    lindy_traj_circle_seg_t approach; /**< c -> first arc, from t = 0 */
    /** arc 0, join 0-1, arc 1, ...; times from the pass start */
    lindy_traj_circle_seg_t pass[2 * LINDY_TRAJ_CIRCLE_MAX_PLANES - 1];
    lindy_traj_circle_seg_t wrap;     /**< last arc -> first arc between passes, times from the pass end */
    lindy_traj_circle_seg_t ret;      /**< last arc -> c after the last pass, times from the pass end */
    lindy_real_t t_pass_s;     /**< duration of one pass */
    lindy_real_t t_end_s;      /**< total duration */
} lindy_traj_circle_t;

/**
 * Plans the motion of cfg. Checks run in this order.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       c or cfg NULL
 * @retval LINDY_ERR_NONFINITE size, rotation, offset, limits or theta_amp NaN or Inf
 * @retval LINDY_ERR_ARG       unknown kind, size <= 0, a limit <= 0, nplane < 1,
 *                             unknown plane code, repeat < 1, or a duration
 *                             that overflows
 * @retval LINDY_ERR_CAPACITY  nplane > LINDY_TRAJ_CIRCLE_MAX_PLANES or
 *                             repeat > LINDY_TRAJ_CIRCLE_MAX_REPEAT
 * On error (c not NULL) the motion is marked unusable, which
 * lindy_traj_circle_eval() rejects.
 */
int lindy_traj_circle_init(lindy_traj_circle_t *c, const lindy_traj_circle_cfg_t *cfg);

/**
 * X4 = [E; theta] (m, rad), its velocity and acceleration at time t (s).
 * Before 0 and from the total duration on, the pose rests at the centre.
 * vel and acc may be NULL.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       pose or c NULL, or c unusable
 * @retval LINDY_ERR_NONFINITE t is NaN (t = +-Inf is clamped)
 */
int lindy_traj_circle_eval(lindy_real_t pose[4], lindy_real_t vel[4], lindy_real_t acc[4],
                           const lindy_traj_circle_t *c, lindy_real_t t);

/** Total duration in s (0 for NULL or unusable). */
lindy_real_t lindy_traj_circle_duration(const lindy_traj_circle_t *c);

#endif /* LINDY_TRAJ_CIRCLE_H */
