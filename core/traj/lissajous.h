/* A Lissajous test motion: a figure that sweeps a plane at a steady rate, for
 * tracking tests that excite both in-plane axes at two frequencies at once.
 *
 * Curve. With phase phi,
 *     E(phi) = c + R_x(rot) [A sin(a phi), A sin(b phi), 0],  theta(phi) = theta_amp sin(phi),
 * c = offset_m (an offset from home), A = size_m / 2, a:b = freq_ratio reduced
 * to lowest terms (2:4 is the curve of 1:2), R_x the rotation by rotate_x_deg
 * about the base x axis through c. The phase offset of the x axis is 0: it is
 * the one value for which every a:b curve passes through c (at phi = 0 and at
 * every multiple of pi), which lets the motion start and end at rest on c
 * without leaving the curve. For a = b the curve is the diagonal segment x = y.
 *
 * Rate. The phase runs at a constant rate w for `repeat` full turns of 2 pi
 * (one period 2 pi / w each), after a ramp-up and before a ramp-down along the
 * same curve. w is the largest rate, on a grid of 64 steps of w_max / 64, for
 * which a ramp exists that keeps every limit (below); w_max is the largest
 * rate for which the steady motion keeps them: the smallest of
 * peak_speed / G1, sqrt(peak_accel / G2), theta_speed / |theta_amp| and
 * sqrt(theta_accel / |theta_amp|), 1e-5 below, where G1 = max |dE/dphi| and
 * G2 = max |d2E/dphi2| over one turn. G1 and G2 are computed numerically, as
 * upper bounds: the largest |dE/dphi|^2 and |d2E/dphi2|^2 on 512 max(a, b)
 * phases over a turn, plus the most these smooth functions can rise between
 * two grid points (h^2 / 8 times an analytic bound on their second
 * derivative, built from B_n = A sqrt(a^(2n) + b^(2n)) >= |d^n E / dphi^n|).
 *
 * Ramps. The phase rate rises as w (1 - cos(pi t / T)) / 2 over T, the
 * half-cosine law of profile.h, so the acceleration is continuous; the ramp
 * covers k pi / 2 of phase with T = k pi / w, k = 1..8, which puts the end of
 * the ramp-down on a multiple of pi, that is on c. The ramp-down is the
 * ramp-up played backwards through the symmetry E(k pi - phi) - c = R M
 * (E(phi) - c) with M = diag(+-1, +-1, 1), so both have the same speed and
 * acceleration magnitudes. On a ramp the speed |dE/dphi| phi-dot stays below
 * G1 w; the acceleration d2E/dphi2 phi-dot^2 + dE/dphi phi-ddot (and the same
 * for theta) is checked numerically on 1024 max(a, b) instants of the ramp-up, each
 * with the most the jerk can add before the next instant (the analytic bound
 * of |E-dddot| times half the spacing). k is the smallest that passes at the
 * largest w that has one.
 * Defaults (0.2 m, 1:2, 2 m/s, 39.24 m/s^2): w = w_max = 8.944 rad/s, set by
 * the speed at the centre (G1 = A sqrt(a^2 + b^2)); peak acceleration
 * 32.5 m/s^2, k = 1, ramps of 0.351 s, 1.405 s in all for one period. With
 * the acceleration binding (same, 100 m/s) w = w_max = 9.828 rad/s, sampled
 * peak 39.238 m/s^2.
 */
#ifndef LINDY_TRAJ_LISSAJOUS_H
#define LINDY_TRAJ_LISSAJOUS_H

#include "../lindy_types.h"

#ifndef LINDY_TRAJ_LISSAJOUS_MAX_FREQ
#define LINDY_TRAJ_LISSAJOUS_MAX_FREQ 16 /**< largest term of freq_ratio */
#endif
#ifndef LINDY_TRAJ_LISSAJOUS_MAX_REPEAT
#define LINDY_TRAJ_LISSAJOUS_MAX_REPEAT 1000 /**< periods; keeps t resolvable in float */
#endif

/** Inputs, from the scenario's [trajectory] section. */
typedef struct {
    lindy_real_t size_m;             /**< 2 A, peak-to-peak extent along x and y before rotation, m */
    int freq_ratio[2];               /**< a:b, each 1..LINDY_TRAJ_LISSAJOUS_MAX_FREQ */
    lindy_real_t rotate_x_deg;       /**< rotation about base x through c, deg */
    lindy_real_t offset_m[3];        /**< c, offset from home, m */
    lindy_real_t peak_speed_mps;     /**< bound on |E-dot| */
    lindy_real_t peak_accel_mps2;    /**< bound on |E-ddot| */
    lindy_real_t theta_amp_rad;      /**< tool rotation amplitude (any sign; 0: no rotation) */
    lindy_real_t theta_speed_radps;  /**< bound on |theta-dot| */
    lindy_real_t theta_accel_radps2; /**< bound on |theta-ddot| */
    int repeat;                      /**< full periods at the rate w, 1..LINDY_TRAJ_LISSAJOUS_MAX_REPEAT */
} lindy_traj_lissajous_cfg_t;

/** Planned motion, set by lindy_traj_lissajous_init(). */
typedef struct {
    int usable;                /**< 1 once planned */
    int a, b;                  /**< frequency ratio in lowest terms */
    int repeat;                /**< periods at the rate w */
    int ramp_quarters;         /**< k: each ramp covers k pi / 2 of phase */
    lindy_real_t amp_m;        /**< A */
    lindy_real_t theta_amp_rad;
    lindy_real_t centre[3];    /**< c, start and end of the motion, relative to home */
    lindy_real_t cos_rot, sin_rot; /**< of rotate_x_deg */
    lindy_real_t w_radps;      /**< phase rate between the ramps */
    lindy_real_t w_max_radps;  /**< largest rate the steady motion allows */
    lindy_real_t speed_bound_mps;  /**< G1 w: no speed of the motion exceeds it */
    lindy_real_t accel_bound_mps2; /**< G2 w^2: bound on the acceleration between the ramps */
    lindy_real_t t_ramp_s;     /**< T */
    lindy_real_t t_period_s;   /**< 2 pi / w */
    lindy_real_t t_end_s;      /**< 2 T + repeat 2 pi / w */
} lindy_traj_lissajous_t;

/**
 * Plans the motion of cfg. Every rejection returns LINDY_ERR_ARG and, when why
 * is not NULL, points *why at a short static reason; on success *why is "ok".
 * On error (l not NULL) the motion is marked unusable, which
 * lindy_traj_lissajous_eval() rejects.
 * Rejected: NULL l or cfg; a NaN or Inf size, rotation, offset, amplitude or
 * limit; size <= 0; a limit <= 0; a frequency term outside
 * 1..LINDY_TRAJ_LISSAJOUS_MAX_FREQ; repeat outside
 * 1..LINDY_TRAJ_LISSAJOUS_MAX_REPEAT; limits so small that no rate is found
 * or the duration overflows.
 */
int lindy_traj_lissajous_init(lindy_traj_lissajous_t *l, const lindy_traj_lissajous_cfg_t *cfg, const char **why);

/**
 * X4 = [E; theta] relative to home (m, rad), its velocity and acceleration at
 * time t (s). Before 0 and from the total duration on, the pose rests at c.
 * vel and acc may be NULL.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       pose or l NULL, or l unusable
 * @retval LINDY_ERR_NONFINITE t is NaN (t = +-Inf is clamped)
 */
int lindy_traj_lissajous_eval(lindy_real_t pose[4], lindy_real_t vel[4], lindy_real_t acc[4],
                              const lindy_traj_lissajous_t *l, lindy_real_t t);

/** Total duration in s (0 for NULL or unusable). */
lindy_real_t lindy_traj_lissajous_duration(const lindy_traj_lissajous_t *l);

#endif /* LINDY_TRAJ_LISSAJOUS_H */
