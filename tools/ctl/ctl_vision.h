/* The controller's vision front end: the ROI camera over LCM (DESIGN §3),
 * through the HAL driver (hal/camera/roi_camera.h). Transport only: the
 * window of each request and the edge fit of each frame are the cycle's
 * (core/cycle/cycle.h).
 *
 * Per cycle the app publishes the window the cycle predicted for the leg two
 * cycles ahead (lindy_ctl_vision_request) and, when its turn comes, waits for
 * its frame (lindy_ctl_vision_wait). The receive path only checks, copies a
 * pointer and flags: a frame the driver accepts is kept in `last` (the
 * driver's frame slot, valid for LINDY_ROICAM_FRAME_SLOTS more frames) with
 * the cycle whose request it answers; frames the driver refuses (malformed,
 * unknown, duplicate, stale, mismatched) are counted by it.
 */
#ifndef LINDY_TOOLS_CTL_VISION_H
#define LINDY_TOOLS_CTL_VISION_H

#include "camera/roi_camera.h"
#include "lcm_link.h"

typedef struct {
    int valid;                         /**< 1: a frame was accepted and not yet taken */
    long cycle;                        /**< the cycle whose request it answers */
    const lindy_roicam_frame_t *f;     /**< in the driver's frame slots */
} lindy_ctl_frame_t;

typedef struct {
    lindy_roicam_t drv;
    lindy_lcm_link_t *link;
    lindy_lcm_sub_t sub;
    lindy_roi_frame_t msg;
    struct { int64_t seq; long cycle; } pend[LINDY_ROICAM_MAX_PENDING];
    int exposure_us;
    int64_t now_us;            /**< cycle time handed to the driver while handling */
    lindy_ctl_frame_t last;
    int64_t last_msg_seq;      /**< seq of the newest frame message received, accepted or not */
    long requests, busy;
    char err[256];
} lindy_ctl_vision_t;

/** Subscribes the frame channel; 0 or -1 with v->err. */
int lindy_ctl_vision_init(lindy_ctl_vision_t *v, lindy_lcm_link_t *link, int width_px, int height_px, int exposure_us,
                          int64_t timeout_us);

/**
 * Publishes the request for window (x, y, w, h), exposure from start_us, for the frame of
 * cycle `cycle`. Returns 1 sent; 0 when every driver slot waits for a frame (counted as
 * busy); -1 on a driver or LCM failure (v->err).
 */
int lindy_ctl_vision_request(lindy_ctl_vision_t *v, long cycle, int64_t now_us, int64_t start_us, int x, int y, int w, int h);

/** The seq of the newest request sent, 0 before the first. */
int64_t lindy_ctl_vision_last_seq(const lindy_ctl_vision_t *v);

/**
 * Handles LCM for up to timeout_ms of wall time, or until a frame message with
 * seq >= answer_seq has come (a refused frame also answers its request; an older frame that
 * comes late is kept but does not end the wait; 0: the first accepted frame ends it).
 * 1 an accepted frame is there (the awaited one when it came), 0 none, -1 error.
 */
int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, int64_t now_us, double timeout_ms, int64_t answer_seq);

#endif
