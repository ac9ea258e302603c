/* Configuration of lindy-observe: the scenario file of DESIGN §5 as the plant
 * reads it (sim/plant_config.h), plus the keys the observer side reads.
 *
 * [observer] (defaults in parentheses):
 *   window = 4            K, 1..8 (3.17)
 *   evolution = const_accel   const_vel | const_accel (3.18, 3.21)
 *   fusion = encoders     encoders | none (improvement c); none is vision only
 *   damping = 1e-3        mu of (3.32), relative to the largest column norm
 *   velocity = filter     filter | thesis (3.2.3.3: velocity from the pose law)
 *   timestamps = exposure exposure | nominal (improvement a)
 *   accel_prior = on      on | off: the commanded acceleration as the evolution prior (b)
 *   robust = on           on | off: Tukey weights on contour points (d)
 *   roi_schedule = alternate  alternate | fixed: both rods of a leg at both ends of their
 *                         span in turn, or the thesis's one rod at mid-span (roi_predict.h)
 *   image_sigma_px = 1.2  (0, 100]: the contour noise the image rows are weighted for
 *   encoder_sigma_rad = quantisation of the encoders, from the parameter set
 *   model_sigma_rad = 2e-4 [0, 0.1]
 *   roi_px = 48           8..128
 *   exposure_us = 500     1..20000
 *   div_resid_px = 3      (0, 1000]
 *   div_count = 10        1..100000
 *   accel_noise_mps2 = 5, accel_noise_radps2 = 50       filter process noise, 8 states
 *   jerk_noise_mps3 = 4000, jerk_noise_radps3 = 40000   filter process noise, 12 states
 * [noise] calib_rot_deg, calib_pos_m: the error of the camera extrinsics the
 * observer believes (sim/camera/camera_model.h lindy_cam_believed()).
 * fusion and image_sigma_px differ from the core's lindy_obs_defaults() (vision
 * only, 0.3 px): the defaults here are the best measured configuration of the
 * controller's cases (README, "The firmware app and the scenario runner").
 * Any other [observer] key, or a bad value, is an error naming file:line.
 */
#ifndef LINDY_TOOLS_OBSERVE_CONFIG_H
#define LINDY_TOOLS_OBSERVE_CONFIG_H

#include <stddef.h>

#include "plant_config.h"
#include "vision/edge_fit.h"
#include "vision/observer.h"
#include "vision/roi_predict.h"

typedef struct {
    lindy_plant_config_t plant;
    lindy_obs_opts_t obs;
    lindy_edge_opts_t edge;
    lindy_roipred_opts_t roi;
    char name[128];          /**< [scenario] name */
    int exposure_us;
    int encoder_sigma_set;   /**< encoder_sigma_rad given in the file */
    double calib_rot_deg, calib_pos_m;
} lindy_observe_config_t;

/** Defaults (the plant's, the observer's, camera on, source playback). */
void lindy_observe_config_defaults(lindy_observe_config_t *c);

/** Reads the scenario file. Returns 0, or -1 with "file:line: ..." in err. */
int lindy_observe_config_load(lindy_observe_config_t *c, const char *path, char *err, size_t errsz);

/** Applies one "section.key=value" override (the --set option). 0 or -1 with err. */
int lindy_observe_config_set(lindy_observe_config_t *c, const char *assignment, char *err, size_t errsz);

/** Cross-checks the whole configuration against the robot and camera. 0 or -1 with err. */
int lindy_observe_config_check(const lindy_observe_config_t *c, char *err, size_t errsz);

#endif
