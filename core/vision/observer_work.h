/* The observer's working arrays of one update (observer.h): the stacked
 * system and the information matrix. They live in the caller's
 * lindy_scratch_t, not in lindy_obs_t: every update writes the part it uses
 * before reading it, and only what lindy_obs_update copies out of them (into
 * the state and its covariance) outlives the call. */
#ifndef LINDY_OBSERVER_WORK_H
#define LINDY_OBSERVER_WORK_H

#include "robot/robot_params.h"

#ifndef LINDY_OBS_MAX_WINDOW
#define LINDY_OBS_MAX_WINDOW 8 /**< largest K of the stacked error (3.17) */
#endif
#define LINDY_OBS_MAX_ROWS (LINDY_OBS_MAX_WINDOW * 6 + LINDY_MAX_LEGS)
#define LINDY_OBS_MAX_STATES (3 * LINDY_NPOSE)

typedef struct {
    lindy_real_t a[LINDY_OBS_MAX_ROWS * LINDY_OBS_MAX_STATES]; /**< stacked system (3.17), row-major, ncol wide */
    lindy_real_t b[LINDY_OBS_MAX_ROWS];
    lindy_real_t h[LINDY_OBS_MAX_STATES * LINDY_OBS_MAX_STATES]; /**< filter: predicted, then corrected covariance */
} lindy_obs_work_t;

#endif /* LINDY_OBSERVER_WORK_H */
