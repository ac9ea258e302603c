/* The controller's vision front end: the ROI camera over LCM (DESIGN §3),
 * through the HAL driver (hal/camera/roi_camera.h), and the core's window
 * prediction and edge fit.
 *
 * Per cycle the app asks for the window of the next leg at the predicted
 * pose (lindy_ctl_vision_request, thesis 3.48-3.49) and, one cycle later,
 * waits for its frame (lindy_ctl_vision_wait). A frame the driver accepts is
 * edge-fitted at once against the prediction kept with its request; the
 * result waits in `last` for the app to push into the observer. Frames the
 * driver refuses (malformed, unknown, duplicate, stale, mismatched) are
 * counted by it and never reach the fit.
 */
#ifndef LINDY_TOOLS_CTL_VISION_H
#define LINDY_TOOLS_CTL_VISION_H

#include "camera/roi_camera.h"
#include "lcm_link.h"
#include "vision/edge_fit.h"
#include "vision/roi_predict.h"

#define LINDY_CTL_VISION_LEGS 4

typedef struct {
    int valid;                 /**< 1: a frame was fitted and not yet taken */
    lindy_roipred_t pred;      /**< its window and prediction */
    lindy_edge_result_t fit;
    int64_t t_mid_us;          /**< mid-exposure */
    int sides;                 /**< contours found */
    double pred_err_px;        /**< prediction error, -1 when no contour */
    double fit_us;             /**< edge-fit compute time */
} lindy_ctl_frame_t;

typedef struct {
    lindy_roicam_t drv;
    lindy_lcm_link_t *link;
    lindy_lcm_sub_t sub;
    lindy_roi_frame_t msg;
    const lindy_model_t *model;
    const lindy_camera_t *cam;
    const lindy_edge_opts_t *edge;
    const lindy_roipred_opts_t *roi;
    lindy_kin_t kin;
    struct { int64_t seq; lindy_roipred_t pred; } pend[LINDY_ROICAM_MAX_PENDING];
    int last_rod[LINDY_CTL_VISION_LEGS];
    long visits[LINDY_CTL_VISION_LEGS];
    int exposure_us;
    int64_t now_us;            /**< cycle time handed to the driver while handling */
    lindy_ctl_frame_t last;
    int64_t last_msg_seq;      /**< seq of the newest frame message received, accepted or not */
    long requests, unplaced, frames, losses, fit_errors, busy;
    char err[256];
} lindy_ctl_vision_t;

/** Subscribes the frame channel; 0 or -1 with v->err. */
int lindy_ctl_vision_init(lindy_ctl_vision_t *v, lindy_lcm_link_t *link, const lindy_model_t *model,
                          const lindy_camera_t *cam, const lindy_edge_opts_t *edge, const lindy_roipred_opts_t *roi,
                          int exposure_us, int64_t timeout_us);

/**
 * Predicts the window of leg `leg` at pose (3.49) and publishes its request,
 * exposure from start_us. Returns 1 sent; 0 when no window could be placed
 * (counted): a placeholder window at the sensor's centre is requested
 * instead and its frame is not fitted, so that every cycle sends exactly
 * one request; -1 on a driver or LCM failure (v->err).
 */
int lindy_ctl_vision_request(lindy_ctl_vision_t *v, int leg, int64_t now_us, int64_t start_us,
                             const lindy_real_t pose[4]);

/** The seq of the newest request sent, 0 before the first. */
int64_t lindy_ctl_vision_last_seq(const lindy_ctl_vision_t *v);

/**
 * Handles LCM for up to timeout_ms of wall time, or until a frame message with
 * seq >= answer_seq has come (a refused frame also answers its request; an older frame that
 * comes late is fitted but does not end the wait; 0: the first fitted frame ends it).
 * 1 a fitted frame is there (the awaited one when it came), 0 none, -1 error.
 */
int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, int64_t now_us, double timeout_ms, int64_t answer_seq);

#endif
