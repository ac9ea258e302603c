/* The calibration's measurements from a lindy-run log: the holds at the
 * planned poses, the rods' edges in the frames exposed during them.
 *
 * Holds. A hold is a run of the controller's cycles in which every drive's
 * rate (telemetry qd) stays below still_radps for at least min_hold_s. Its
 * pose is the forward kinematics of the mean of the encoders over it (the
 * telemetry's q, what the controller read): the known pose of 4.1.3, from
 * the robot's own sensors, never from the plant's ground truth. A hold is
 * matched to the nearest planned pose within reach_m; a planned pose no hold
 * matches was not reached and is left out (counted, named by the caller).
 *
 * Edges. In each frame exposed within a hold, every rod whose axis images
 * across the window through the camera given (the believed one, or an
 * estimate) is searched in two steps. The coarse step finds the window's
 * image shift: the believed camera may be degrees and millimetres off, so
 * the rods can lie tens of pixels from their predicted contours, while
 * edge_fit searches only +-range_px (5) about its prediction. Every
 * predicted contour of every rod seen in the window is moved by one common
 * pixel shift (du, dv), on a grid of +-search_px (2 px steps, then 0.5 px
 * about the best), scored by the mean gradient across each contour, dark
 * inside to bright outside, and summed. Moving the rods together keeps the
 * search from taking a leg's neighbouring rod (some 45 px away) for the
 * predicted one whenever both are in the window. Each rod's shift is then
 * refined alone along its normal (+-3 px), and edge_fit runs about the
 * shifted contours. A rod whose two sides are not both found with at least
 * min_inliers points is dropped and counted.
 *
 * Of every rod's fits within a hold, the two farthest apart along the rod
 * are kept (the observer's windows visit each rod near both ends of its
 * visible span): the first goes into the hold's first entry of the set, the
 * second into a second entry at the same pose. An entry is thus one image
 * per rod, as the estimator's set expects, and the two ends give each
 * edge's direction a long lever.
 */
#ifndef LINDY_TOOLS_CALIB_COLLECT_H
#define LINDY_TOOLS_CALIB_COLLECT_H

#include <stddef.h>

#include "calib_poses.h"
#include "calib_set.h"
#include "../replay/replay_log.h"

typedef struct {
    int search_px;          /**< coarse search half-range of the window shift, 0 .. 80 (40) */
    double still_radps;     /**< a hold's largest drive rate (0.02) */
    double min_hold_s;      /**< shortest hold (0.1) */
    double reach_m;         /**< a hold matches a planned pose this close (0.003) */
    int min_inliers;        /**< points a side needs (8) */
    int max_frames;         /**< frames searched per hold (256) */
} lindy_calib_collect_opts_t;

typedef struct {
    int reached;                 /**< 1: a hold matched this planned pose */
    double t0_s, t1_s;           /**< the hold, controller time */
    lindy_real_t pose[LINDY_NPOSE]; /**< FKM of the encoders over the hold */
    double err_m;                /**< |E - E planned| */
    int frames;                  /**< frames searched */
    int windows_empty;           /**< of them without any rod fitted with both sides */
    int rods_tried, rods_missed; /**< rods searched, and of them without both sides */
    int edges;                   /**< edges in the set from this hold */
    int entry[2];                /**< its entries in the set, -1 none */
} lindy_calib_hold_t;

typedef struct {
    int nplanned;
    lindy_calib_hold_t hold[LINDY_CALIB_PLAN_MAX_POSES]; /**< per planned pose */
    int reached, unreached;
    int holds_unmatched;         /**< holds near no planned pose (home before the motion, say) */
    int frames, windows_empty, rods_tried, rods_missed, edges;
} lindy_calib_collect_t;

void lindy_calib_collect_defaults(lindy_calib_collect_opts_t *o);

/**
 * Fills set (its entries in hold order) from the log. planned: the plan's
 * absolute poses. 0, or -1 with the reason in err (no telemetry, the
 * forward kinematics failing on a hold's encoders).
 */
int lindy_calib_collect(const lindy_replay_log_t *log, const lindy_model_t *m, const lindy_camera_t *cam,
                        const lindy_real_t (*planned)[LINDY_NPOSE], int nplanned, const lindy_calib_collect_opts_t *o,
                        lindy_calib_set_t *set, lindy_calib_collect_t *out, char *err, size_t errsz);

#endif /* LINDY_TOOLS_CALIB_COLLECT_H */
