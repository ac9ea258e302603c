/* The velocity of the end-effector sensor's pose samples (space EE, thesis
 * 3.3.4.4). The sensor measures the pose only, as an optical or laser tracker
 * does; its velocity is the controller's own estimate from the samples, a
 * filtered finite difference: the least-squares line through the last n
 * samples on their own stamps (for evenly spaced samples the first-derivative
 * Savitzky-Golay filter of degree 1).
 *
 * Delay. The line's slope is the velocity at the samples' mean instant t_c,
 * exactly for a motion of constant acceleration a sampled evenly (the
 * symmetric window cancels the quadratic term; uneven stamps add
 * (a / 2) sum (t - t_c)^3 / sum (t - t_c)^2), so the filter lags its newest sample by
 * t_last - t_c = (n - 1) T / 2 for samples T apart: 5 ms for n = 6 at 500 Hz,
 * on top of the sensor's own latency. The caller carries the velocity from t_c
 * (core/cycle/cycle.c does so with its commanded accelerations).
 *
 * Noise. For independent pose noise of standard deviation sigma the slope's is
 * sigma sqrt(12 / (n (n^2 - 1))) / T: 0.239 sigma / T for n = 6, 6.9 mm/s for
 * the 58 um of a +-100 um uniform sensor at 500 Hz, against sqrt(2) sigma / T =
 * 41 mm/s for the difference of two samples. n trades that noise against the
 * delay. A motion with jerk j also bends the line: the slope is off by
 * j / 6 sum(t^4) / sum(t^2) about t_c, 2 mm/s for n = 6 on the thesis circle.
 *
 * A sample not newer than the last one taken is ignored (a repeated message);
 * one that comes more than max_gap_us after it restarts the window, so a line
 * never spans a dropout. Fixed memory, no allocation.
 */
#ifndef LINDY_CYCLE_EE_RATE_H
#define LINDY_CYCLE_EE_RATE_H

#include <stdint.h>

#include "lindy_types.h"

#define LINDY_EE_RATE_MAX 16 /**< the longest window */

typedef struct {
    int n;                                 /**< window, 2 .. LINDY_EE_RATE_MAX */
    int64_t max_gap_us;                    /**< > 0 */
    int count;                             /**< samples held, <= n */
    int next;                              /**< ring slot of the next sample */
    int64_t t_us[LINDY_EE_RATE_MAX];
    lindy_real_t x[LINDY_EE_RATE_MAX][4];  /**< [E (m), theta (rad)] */
} lindy_ee_rate_t;

/** Empty filter of window n; LINDY_ERR_ARG for NULL, n outside 2 .. LINDY_EE_RATE_MAX, or max_gap_us <= 0. */
int lindy_ee_rate_init(lindy_ee_rate_t *r, int n, int64_t max_gap_us);

/** Takes one sample: 1 taken, 0 ignored (not newer than the last), LINDY_ERR_ARG (NULL),
 *  LINDY_ERR_NONFINITE (a non-finite pose, not taken). */
int lindy_ee_rate_push(lindy_ee_rate_t *r, int64_t t_us, const lindy_real_t x[4]);

/** The newest sample taken; LINDY_ERR_ARG when there is none. */
int lindy_ee_rate_last(const lindy_ee_rate_t *r, int64_t *t_us, lindy_real_t x[4]);

/** The velocity v at the window's mean instant *t_c_us; LINDY_ERR_ARG with fewer than two samples. */
int lindy_ee_rate_get(const lindy_ee_rate_t *r, lindy_real_t v[4], int64_t *t_c_us);

#endif /* LINDY_CYCLE_EE_RATE_H */
