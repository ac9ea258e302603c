/* Reference trajectories: rest-to-rest velocity profiles and polyline paths.
 *
 * A profile moves a scalar s from 0 to a distance D with |s-dot| <= vmax and
 * |s-ddot| <= amax: constant acceleration, constant velocity, constant
 * deceleration (trapezoid), or, when D is too short to reach vmax, the
 * triangle with peak velocity sqrt(D amax). A path is a 3-D polyline that
 * stops at every corner; each segment runs one profile along its direction,
 * so the speed bound and the acceleration bound hold on the path itself.
 * The thesis reference square (thesis 4.1.4) is such a path.
 *
 * Nothing here reads a clock: the caller passes the time t in seconds from
 * the start of the motion. Before 0 the motion rests at its start, after the
 * end at its end.
 */
#ifndef LINDY_TRAJ_PROFILE_H
#define LINDY_TRAJ_PROFILE_H

#include "../lindy_types.h"

#ifndef LINDY_TRAJ_MAX_CORNERS
#define LINDY_TRAJ_MAX_CORNERS 16 /**< points of a polyline path, start and end included */
#endif

//---------------------------------- 1-D profile ---------------------------------

/** Rest-to-rest profile, set by lindy_traj_profile_init(). */
typedef struct {
    lindy_real_t dist_m;   /**< D, distance travelled (m, or rad for an angle) */
    lindy_real_t amax;     /**< acceleration of the ramps, per s^2 */
    lindy_real_t vpeak;    /**< velocity reached: vmax (trapezoid) or sqrt(D amax) (triangle) */
    lindy_real_t t_ramp_s; /**< duration of each ramp, vpeak / amax */
    lindy_real_t t_flat_s; /**< duration at constant vpeak; 0 for a triangle */
    lindy_real_t t_end_s;  /**< total duration, 2 t_ramp + t_flat */
} lindy_traj_profile_t;

/**
 * Plans the fastest rest-to-rest motion over dist within vmax and amax.
 * dist = 0 gives a motion of zero duration.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       p NULL, dist < 0, vmax <= 0, amax <= 0, or the
 *                             duration overflows (amax tiny against dist)
 * @retval LINDY_ERR_NONFINITE dist, vmax or amax is NaN or Inf
 * On error *p is untouched.
 */
int lindy_traj_profile_init(lindy_traj_profile_t *p, lindy_real_t dist, lindy_real_t vmax, lindy_real_t amax);

/**
 * s, s-dot and s-ddot at time t; sva = {s, s-dot, s-ddot}. Each phase
 * includes its start instant, so s-ddot at t = 0 is +amax and at t_end 0.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL argument
 * @retval LINDY_ERR_NONFINITE t is NaN (t = +-Inf is clamped like any other t)
 */
int lindy_traj_profile_eval(lindy_real_t sva[3], const lindy_traj_profile_t *p, lindy_real_t t);

/** Total duration in s (0 for NULL). */
lindy_real_t lindy_traj_profile_duration(const lindy_traj_profile_t *p);

//---------------------------------- half-cosine law ------------------------------

/** Half-cosine rest-to-rest law: the speed rises as V (1 - cos(pi t / T)) / 2 over
 *  a ramp of T, cruises at V, and falls back the same way, so the acceleration
 *  is continuous (peak pi V / (2 T)). */
typedef struct {
    lindy_real_t dist_m;   /**< distance travelled */
    lindy_real_t v_mps;    /**< cruise speed V */
    lindy_real_t t_ramp_s; /**< T, duration of each ramp */
    lindy_real_t t_flat_s; /**< duration at V */
    lindy_real_t t_end_s;  /**< 2 T + t_flat */
} lindy_traj_cosramp_t;

/** Sets the law from its cruise speed and ramp duration (no validation). */
void lindy_traj_cosramp_set(lindy_traj_cosramp_t *p, lindy_real_t dist, lindy_real_t v, lindy_real_t t_ramp);

/**
 * Fastest half-cosine law over dist with speed <= vmax and |acceleration| <= amax.
 * @retval LINDY_OK, LINDY_ERR_ARG (p NULL, dist < 0, vmax or amax <= 0),
 *         LINDY_ERR_NONFINITE; on error *p is untouched
 */
int lindy_traj_cosramp_init(lindy_traj_cosramp_t *p, lindy_real_t dist, lindy_real_t vmax, lindy_real_t amax);

/** s, s-dot, s-ddot at t (rests at 0 before and at dist after the motion). */
void lindy_traj_cosramp_eval(lindy_real_t sva[3], const lindy_traj_cosramp_t *p, lindy_real_t t);

//---------------------------------- polyline path -------------------------------

/** Speed law of the segments of a path. */
typedef enum {
    LINDY_TRAJ_TRAPEZOID = 0, /**< lindy_traj_profile_t: fastest, acceleration jumps at the switches */
    LINDY_TRAJ_COSINE = 1     /**< lindy_traj_cosramp_t: continuous acceleration */
} lindy_traj_shape_t;

/** Polyline stopping at each corner, set by lindy_traj_path_init(). */
typedef struct {
    int npoint;                                        /**< corners, start and end included */
    lindy_real_t point[3 * LINDY_TRAJ_MAX_CORNERS];    /**< corner i at point + 3 i, m */
    lindy_real_t dir[3 * LINDY_TRAJ_MAX_CORNERS];      /**< unit direction of segment i (0 if empty) */
    lindy_real_t t_start_s[LINDY_TRAJ_MAX_CORNERS];    /**< start time of segment i */
    int shape;                                         /**< lindy_traj_shape_t */
    lindy_traj_profile_t seg[LINDY_TRAJ_MAX_CORNERS];  /**< trapezoid law of segment i, i < npoint - 1 */
    lindy_traj_cosramp_t cseg[LINDY_TRAJ_MAX_CORNERS]; /**< half-cosine law of segment i */
    lindy_real_t t_end_s;                              /**< total duration */
} lindy_traj_path_t;

/**
 * Path through npoint corners (flat array, corner i at points + 3 i), each
 * segment a rest-to-rest profile within vmax and amax. Repeated corners give
 * segments of zero duration. On error the path is marked unusable
 * (npoint = 0, which lindy_traj_path_eval rejects).
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL argument, npoint < 2, vmax <= 0 or amax <= 0
 * @retval LINDY_ERR_CAPACITY  npoint > LINDY_TRAJ_MAX_CORNERS
 * @retval LINDY_ERR_NONFINITE a corner, vmax or amax is NaN or Inf
 */
int lindy_traj_path_init(lindy_traj_path_t *path, const lindy_real_t *points, int npoint, lindy_real_t vmax,
                         lindy_real_t amax);

/** The same with the given speed law (LINDY_ERR_ARG for an unknown shape). */
int lindy_traj_path_init_shaped(lindy_traj_path_t *path, const lindy_real_t *points, int npoint, lindy_real_t vmax,
                                lindy_real_t amax, lindy_traj_shape_t shape);

/**
 * Position, velocity and acceleration at time t. vel and acc may be NULL.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       path or pos NULL, or path not initialised
 * @retval LINDY_ERR_NONFINITE t is NaN
 */
int lindy_traj_path_eval(lindy_real_t pos[3], lindy_real_t vel[3], lindy_real_t acc[3], const lindy_traj_path_t *path,
                         lindy_real_t t);

/** Total duration in s (0 for NULL). */
lindy_real_t lindy_traj_path_duration(const lindy_traj_path_t *path);

//---------------------------------- thesis square -------------------------------

/**
 * The reference square of thesis 4.1.4: a side x side square in the xy-plane,
 * rotated by rot_x_deg about the base x axis and centred on centre. Its five
 * corners, in the plane's own coordinates (u, v) before the rotation, are
 * (-h, -h), (h, -h), (h, h), (-h, h) and again (-h, -h) with h = side / 2:
 * the path starts and ends at rest on the first corner, counter-clockwise
 * about the plane normal R_x(rot) z = (0, -sin rot, cos rot).
 * The thesis values are side 0.08 m, vmax 0.25 m/s, amax 1 m/s^2, rot 60 deg.
 * On error the path is marked unusable, as by lindy_traj_path_init().
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL argument, side <= 0, vmax <= 0 or amax <= 0
 * @retval LINDY_ERR_NONFINITE an argument is NaN or Inf
 */
int lindy_traj_square(lindy_traj_path_t *path, lindy_real_t side, lindy_real_t vmax, lindy_real_t amax,
                      lindy_real_t rot_x_deg, const lindy_real_t centre[3]);

/** The same with the given speed law on its sides. */
int lindy_traj_square_shaped(lindy_traj_path_t *path, lindy_real_t side, lindy_real_t vmax, lindy_real_t amax,
                             lindy_real_t rot_x_deg, const lindy_real_t centre[3], lindy_traj_shape_t shape);

#endif /* LINDY_TRAJ_PROFILE_H */
