/* The controller's vision front end: the ROI camera driver (hal/camera/
 * roi_camera.h) on its LCM link (hal/camera/roi_link.h). Transport only: the
 * window of each request and the edge fit of each frame are the cycle's
 * (core/cycle/cycle.h).
 *
 * Per cycle the app sends the window the cycle predicted for the leg two
 * cycles ahead, tagged with that cycle (lindy_ctl_vision_request), and, when
 * that cycle comes, waits for its frame (lindy_ctl_vision_wait). The driver's
 * pending table is the one table that ties a frame to its cycle: the frame
 * comes back with the tag. The receive path only checks, copies and flags;
 * frames the driver refuses (malformed, unknown, duplicate, stale, mismatched)
 * are counted by it.
 */
#ifndef LINDY_TOOLS_CTL_VISION_H
#define LINDY_TOOLS_CTL_VISION_H

#include <signal.h>

#include "camera/roi_camera.h"
#include "camera/roi_link.h"
#include "cycle/cycle.h"
#include "lcm_link.h"

typedef struct {
    lindy_roicam_t drv;
    lindy_roilink_t link;
    int exposure_us;
    long requests, busy;
    const volatile sig_atomic_t *stop; /* when set (a signal came), a wait ends at its next slice; may be NULL */
    char err[256];
} lindy_ctl_vision_t;

/** The driver for a sensor of width x height px on the LCM link; 0 or -1 with v->err. */
int lindy_ctl_vision_init(lindy_ctl_vision_t *v, lindy_lcm_link_t *lcm, int width_px, int height_px, int exposure_us,
                          int64_t timeout_us);

/**
 * Sends the request for window (x, y, w, h), exposure from start_us, for the frame of cycle
 * `cycle`. Returns 1 sent; 0 when every driver slot waits for a frame (counted as busy); -1 on
 * a driver or transport failure (v->err).
 */
int lindy_ctl_vision_request(lindy_ctl_vision_t *v, long cycle, int64_t now_us, int64_t start_us, int x, int y, int w, int h);

/**
 * The frame of cycle `cycle`: when its request is in flight, receives for up to timeout_ms of
 * wall time or until a frame message at least as new has come (a refused frame also answers
 * it; an older frame that comes late is kept but does not end the wait), or a signal came
 * (v->stop, seen within VISION_WAIT_SLICE_MS). Returns 1 when the
 * frame of that cycle is in, 0 when not, -1 on a transport error (v->err). A frame that came is
 * taken with lindy_ctl_vision_take().
 */
int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, long cycle, int64_t now_us, double timeout_ms);

/** The newest accepted frame not taken yet (its tag is its cycle), NULL when none. */
const lindy_roicam_frame_t *lindy_ctl_vision_take(lindy_ctl_vision_t *v);

/** A driver frame as the cycle's input of this cycle (the pixels stay in the driver's slot). */
void lindy_ctl_vision_frame_in(const lindy_roicam_frame_t *f, lindy_cycle_in_t *in);

#endif
