/* The [observer] section of a scenario file (DESIGN §5): the observer's, the
 * edge fit's and the ROI prediction's options and the ROIs' exposure, read by
 * the controller (tools/ctl/ctl_config.h) and by lindy-observe
 * (tools/observe/observe_config.h) alike.
 *
 * Keys (defaults in parentheses):
 *   acquisition = sequential  sequential | simultaneous: one leg's window a cycle, or every
 *                         leg's in one exposure with one observer update on them
 *                         (core/cycle/cycle.h; README, "Simultaneous acquisition")
 *   window = 4            K, 1..LINDY_OBS_MAX_WINDOW (3.17); 8 (two exposures) when
 *                         simultaneous, and at least 4 there
 *   evolution = const_accel   const_vel | const_accel (3.18, 3.21)
 *   fusion = encoders     encoders | none (improvement c); none is vision only
 *   damping = 1e-3        mu of (3.32), relative to the largest column norm
 *   gain = 1              (0, 1]: lambda T of (3.28)-(3.30), the thesis variant's step
 *   velocity = filter     filter | thesis (3.2.3.3: velocity from the pose law)
 *   timestamps = exposure exposure | nominal (improvement a)
 *   accel_prior = on      on | off: the commanded acceleration as the evolution prior (b)
 *   robust = on           on | off: Tukey weights on contour points (d)
 *   roi_schedule = alternate  alternate | fixed: both rods of a leg at both ends of their
 *                         span in turn, or the thesis's one rod at mid-span (roi_predict.h)
 *   image_sigma_px = 1.2  (0, 100]: the contour noise the image rows are weighted for
 *   encoder_sigma_rad = quantisation of the encoders, from the parameter set
 *   model_sigma_rad = 2e-4 [0, 0.1]
 *   gate_px = 2           [0, 100]: a contour pair this much wider or narrower than predicted
 *                         loses its side farther from its prediction, a lone side this far
 *                         from its prediction is dropped (an occluder's border); 0 keeps
 *                         every side (cycle.h)
 *   regrab = off          on | off: a window that came back without a usable side is asked
 *                         again on the same leg's other rod (cycle.h, thesis 3.2.3.1 (i))
 *   roi_px = 48           8..128
 *   exposure_us = 500     1..1999: shorter than the 2 ms cycle
 *   div_resid_px = 3      (0, 1000]
 *   div_count = 10        1..100000
 *   accel_noise_mps2 = 5, accel_noise_radps2 = 50       filter process noise, 8 states
 *   jerk_noise_mps3 = 4000, jerk_noise_radps3 = 40000   filter process noise, 12 states
 * fusion and image_sigma_px differ from the core's lindy_obs_defaults() (vision
 * only, 0.3 px), and gate_px from a cycle model's 0: the defaults here are the
 * best measured configuration of the controller's cases (README, "The firmware
 * app and the scenario runner", "Occlusion").
 * Any other key, or a bad value, is an error.
 */
#ifndef LINDY_HAL_CONF_OBSERVER_H
#define LINDY_HAL_CONF_OBSERVER_H

#include <stddef.h>

#include "cycle/cycle.h"
#include "robot/robot_params.h"
#include "vision/edge_fit.h"
#include "vision/observer.h"
#include "vision/roi_predict.h"

typedef struct {
    lindy_obs_opts_t obs;
    lindy_edge_opts_t edge;
    lindy_roipred_opts_t roi;
    int exposure_us;
    int encoder_sigma_set;   /**< encoder_sigma_rad given: else the parameter set's quantisation */
    int simultaneous;        /**< acquisition = simultaneous: every leg's window in one exposure */
    int window_set;          /**< window given: else 4 sequential, 8 (two exposures) simultaneous */
    double gate_px;          /**< core/cycle/cycle.h: a side farther from its prediction is dropped, 0 off */
    int regrab;              /**< core/cycle/cycle.h: a lost window's leg asked again on its other rod */
} lindy_conf_observer_t;

/** The documented defaults. */
void lindy_conf_observer_defaults(lindy_conf_observer_t *o);

/** Sets one [observer] key from its text. 0, or -1 with "[observer] key ...: ..." in err. */
int lindy_conf_observer_set(lindy_conf_observer_t *o, const char *key, const char *value, char *err, size_t errsz);

/** Cross-checks the options (the core's own checks, the exposure within the cycle). 0 or -1 with err. */
int lindy_conf_observer_check(const lindy_conf_observer_t *o, char *err, size_t errsz);

/**
 * The section's part of a cycle model (core/cycle/cycle.h), as every program that steps the
 * cycle takes it: the edge fit, ROI prediction and observer options, the acquisition, the gate,
 * the re-grab and the exposure; encoder_sigma_rad, when not given, the quantisation's rms of the
 * parameter set's encoders (one increment over sqrt(12)). The rest of cm is left as it is.
 */
void lindy_conf_observer_to_cycle(const lindy_conf_observer_t *o, const lindy_robot_params_t *p, lindy_cycle_model_t *cm);

#endif /* LINDY_HAL_CONF_OBSERVER_H */
