/* The whole sensor's view for lindy-video: the robot at its true pose (the
 * plant's ground truth in the run log) as the camera's renderer draws it
 * (sim/camera/render.h, as lindy-camera-shot does). The log holds the
 * plant's pose, not its full multibody state, so the bodies are the core
 * model's at that pose: the lower-leg rods (vision/rod.h), the upper arms
 * and the nacelle as the ROI prediction's capsules; the plant's own
 * geometry differs from the model only by its [noise] geometry_m
 * (a fraction of a pixel). The recorded frames go on top of it
 * (lindy-video), so the windows show what the camera saw.
 */
#ifndef LINDY_TOOLS_VIDEO_SCENE_H
#define LINDY_TOOLS_VIDEO_SCENE_H

#include <stdint.h>

#include "camera/render.h"
#include "kin/kin.h"
#include "lcm_link.h"
#include "robot/model.h"

#define LINDY_VIDEO_ARM_RADIUS_M 0.02     /**< the plant's arm capsules (sim/plant.h) */
#define LINDY_VIDEO_NACELLE_RADIUS_M 0.01 /**< ... and nacelle bars */

/**
 * The true pose at t_us from the ground truth (gt, ngt samples in time
 * order): the last sample at or before t carried to t by its velocity and
 * acceleration (the first sample for an earlier t). -1 when ngt < 1 or the
 * result is not finite.
 */
int lindy_video_truth_pose(const lindy_ground_truth_t *gt, long ngt, int64_t t_us, double pose[4]);

/** The bodies of the model at pose, into s at time t_s (k: scratch). 0, or -1 when the IKM refuses the pose. */
int lindy_video_scene(const lindy_model_t *m, const double pose[4], double t_s, lindy_kin_t *k, lindy_cam_snapshot_t *s);

#endif
