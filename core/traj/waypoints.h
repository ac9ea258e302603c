/* A path through listed poses, stopping at each one, with jerk-limited
 * rest-to-rest segments.
 *
 * Why jerk-limited. The half-cosine law of profile.h bounds speed and
 * acceleration but lets the jerk follow from them; a user who lists points
 * wants to set how hard the robot may be shaken as well, so each segment runs
 * the double-S (7-segment) law: jerk +J, 0, -J, 0 (cruise), -J, 0, +J, the
 * acceleration a trapezoid between 0 and +-A, the speed capped at V. Short
 * segments drop the cruise, then the constant-acceleration parts, as the
 * closed form in waypoints.c explains.
 *
 * Why one law per segment for all four axes. A segment from P to Q is the
 * straight line P + s (Q - P), s from 0 to 1, in the 4-D pose X4 = [E, theta]
 * of (3.50). The law s(t) is planned on s itself, with the slowest of the
 * translation limits over |E_Q - E_P| and the rotation limits over
 * |theta_Q - theta_P| (a segment where only theta changes takes only the
 * rotation limits, one where only E changes only the translation limits), so
 * |E-dot| <= peak speed, |E-ddot| <= peak acceleration, |E-dddot| <= jerk and
 * the same for theta with its own limits, and the four axes start, cruise and
 * stop together: the pose never leaves the line.
 *
 * Shape of the motion. The pose starts at rest on the first point, visits
 * every listed point in order, resting on each, and ends at rest on the last.
 * With repeat > 1 it returns from the last point to the first and plays the
 * list again. Consecutive equal points (a zero-length segment in all four
 * axes) are skipped: the pose is already at rest there; a list whose points
 * all coincide is rejected. Points are offsets from the centre c = offset_m
 * (itself an offset from home), turned by rotate_x_deg about the base x axis
 * through c, as every [trajectory] type is; theta is not rotated.
 *
 * Limits are planned 8 units in the last place below the given values, so
 * that rounding cannot lift a sample over a limit.
 */
#ifndef LINDY_TRAJ_WAYPOINTS_H
#define LINDY_TRAJ_WAYPOINTS_H

#include "../lindy_types.h"

#ifndef LINDY_TRAJ_MAX_WAYPOINTS
#define LINDY_TRAJ_MAX_WAYPOINTS 32 /**< listed points of a waypoints path */
#endif
#ifndef LINDY_TRAJ_WAYPOINTS_MAX_REPEAT
#define LINDY_TRAJ_WAYPOINTS_MAX_REPEAT 1000 /**< passes; keeps t resolvable in float */
#endif

//---------------------------------- double-S law ---------------------------------

/** Jerk-limited rest-to-rest law over a distance, set by lindy_traj_scurve_init(). */
typedef struct {
    lindy_real_t dist;     /**< D, distance travelled (any unit u) */
    lindy_real_t jerk;     /**< J of the jerk phases, u/s^3 */
    lindy_real_t a_peak;   /**< acceleration reached, J t_jerk, <= amax */
    lindy_real_t v_peak;   /**< speed reached, a_peak (t_acc - t_jerk), <= vmax */
    lindy_real_t t_jerk_s; /**< duration of each jerk phase */
    lindy_real_t t_acc_s;  /**< duration of the whole acceleration (and of the deceleration) */
    lindy_real_t t_flat_s; /**< duration at v_peak */
    lindy_real_t t_end_s;  /**< 2 t_acc + t_flat */
} lindy_traj_scurve_t;

/**
 * Fastest double-S motion over dist with |s-dot| <= vmax, |s-ddot| <= amax
 * and |s-dddot| <= jmax. dist = 0 gives a motion of zero duration.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       p NULL, dist < 0, a limit <= 0, or a duration that overflows
 * @retval LINDY_ERR_NONFINITE dist or a limit is NaN or Inf
 * On error *p is untouched.
 */
int lindy_traj_scurve_init(lindy_traj_scurve_t *p, lindy_real_t dist, lindy_real_t vmax, lindy_real_t amax,
                           lindy_real_t jmax);

/** s, s-dot, s-ddot, s-dddot at t (rests at 0 before 0 and at dist from the end on;
 *  each jerk phase includes its start instant). p must have been initialised. */
void lindy_traj_scurve_eval(lindy_real_t sva[4], const lindy_traj_scurve_t *p, lindy_real_t t);

//---------------------------------- waypoints path -------------------------------

/** Inputs, from the scenario's [trajectory] section. */
typedef struct {
    int npoint;                                   /**< listed points, 2..LINDY_TRAJ_MAX_WAYPOINTS */
    lindy_real_t point[LINDY_TRAJ_MAX_WAYPOINTS][4]; /**< x y z (m, offsets from c), theta (rad) */
    lindy_real_t rotate_x_deg;                    /**< rotation of the points about base x through c, deg */
    lindy_real_t offset_m[3];                     /**< c, offset from home, m */
    lindy_real_t peak_speed_mps;                  /**< bound on |E-dot| */
    lindy_real_t peak_accel_mps2;                 /**< bound on |E-ddot| */
    lindy_real_t jerk_mps3;                       /**< bound on |E-dddot| */
    lindy_real_t theta_speed_radps;               /**< bound on |theta-dot| */
    lindy_real_t theta_accel_radps2;              /**< bound on |theta-ddot| */
    lindy_real_t theta_jerk_radps3;               /**< bound on |theta-dddot| */
    int repeat;                                   /**< passes, 1..LINDY_TRAJ_WAYPOINTS_MAX_REPEAT */
} lindy_traj_waypoints_cfg_t;

/** One straight segment P -> Q of the 4-D pose. */
typedef struct {
    lindy_real_t p0[4];        /**< P, relative to home */
    lindy_real_t p1[4];        /**< Q, relative to home */
    lindy_real_t d[4];         /**< Q - P */
    lindy_real_t t_start_s;    /**< start within its pass */
    lindy_traj_scurve_t law;   /**< s from 0 to 1 */
} lindy_traj_wp_seg_t;

/** Planned path, set by lindy_traj_waypoints_init(). */
typedef struct {
    int nseg;                  /**< non-empty segments of one pass; 0 marks it unusable */
    int repeat;                /**< passes */
    lindy_traj_wp_seg_t seg[LINDY_TRAJ_MAX_WAYPOINTS - 1]; /**< one pass, times from its start */
    lindy_traj_wp_seg_t ret;   /**< last point -> first point between passes (t_end 0 if they coincide) */
    lindy_real_t start[4];     /**< first point, relative to home */
    lindy_real_t end[4];       /**< last point, relative to home */
    lindy_real_t t_pass_s;     /**< duration of one pass */
    lindy_real_t t_end_s;      /**< total duration */
} lindy_traj_waypoints_t;

/**
 * Plans the path of cfg. Every rejection returns LINDY_ERR_ARG and, when why
 * is not NULL, points *why at a short static reason ("waypoints: fewer than
 * 2"); on success *why is "ok". On error (w not NULL) the path is marked
 * unusable, which lindy_traj_waypoints_eval() rejects.
 * Rejected: NULL w or cfg; npoint < 2 or > LINDY_TRAJ_MAX_WAYPOINTS; a NaN or
 * Inf point, rotation, offset or limit; a limit <= 0; repeat < 1 or >
 * LINDY_TRAJ_WAYPOINTS_MAX_REPEAT; all points equal; a duration that overflows.
 */
int lindy_traj_waypoints_init(lindy_traj_waypoints_t *w, const lindy_traj_waypoints_cfg_t *cfg, const char **why);

/**
 * X4 = [E; theta] relative to home (m, rad), its velocity and acceleration at
 * time t (s). Before 0 it rests on the first point, from the total duration on
 * on the last. vel and acc may be NULL.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       pose or w NULL, or w unusable
 * @retval LINDY_ERR_NONFINITE t is NaN (t = +-Inf is clamped)
 */
int lindy_traj_waypoints_eval(lindy_real_t pose[4], lindy_real_t vel[4], lindy_real_t acc[4],
                              const lindy_traj_waypoints_t *w, lindy_real_t t);

/** Total duration in s (0 for NULL or unusable). */
lindy_real_t lindy_traj_waypoints_duration(const lindy_traj_waypoints_t *w);

#endif /* LINDY_TRAJ_WAYPOINTS_H */
