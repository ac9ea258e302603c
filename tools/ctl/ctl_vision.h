/* The controller's vision front end: the ROI camera driver (hal/camera/
 * roi_camera.h) on its LCM link (hal/camera/roi_link.h). Transport only: the
 * window of each request and the edge fit of each frame are the cycle's
 * (core/cycle/cycle.h).
 *
 * Per cycle the app sends the windows the cycle predicted for two cycles
 * ahead (one, or one per leg in one exposure), each tagged with that cycle and
 * its window (lindy_ctl_vision_request), and, when that cycle comes, waits for
 * its frames (lindy_ctl_vision_wait). The driver's pending table is the one
 * table that ties a frame to its cycle: the frame comes back with the tag. The receive path only checks, copies and flags;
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

/** The driver tag of window `window` of cycle `cycle`'s request: its frame comes back with it. */
long lindy_ctl_vision_tag(long cycle, int window);

/**
 * Sends the request for window (x, y, w, h), exposure from start_us, as window `window` of the
 * request for cycle `cycle` (the windows of one request share start_us: one exposure). Returns
 * 1 sent; 0 when every driver slot waits for a frame (counted as busy); -1 on a driver or
 * transport failure (v->err).
 */
int lindy_ctl_vision_request(lindy_ctl_vision_t *v, long cycle, int window, int64_t now_us, int64_t start_us, int x,
                             int y, int w, int h);

/** The seq of the last window of cycle `cycle` still in flight, 0 when none is. */
int64_t lindy_ctl_vision_pending(const lindy_ctl_vision_t *v, long cycle);

/**
 * The frames of cycle `cycle`: while its windows are in flight, receives for up to timeout_ms
 * of wall time or until a frame message at least as new as the last window's has come (a
 * refused frame also answers it; an older frame that comes late is kept but does not end the
 * wait), or a signal came (v->stop, seen within VISION_WAIT_SLICE_MS). Returns how many frames
 * of that cycle are in (0 when none), -1 on a transport error (v->err). Frames that came are
 * taken with lindy_ctl_vision_take().
 */
int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, long cycle, int64_t now_us, double timeout_ms);

/**
 * The frames received and not taken yet, as the cycle's input: those of the newest cycle among
 * them, in in->frame[0..), the pixels staying in the driver's slots. Returns how many; *seq gets
 * the first one's seq and *cycle that cycle (0 and -1 when none).
 */
int lindy_ctl_vision_take(lindy_ctl_vision_t *v, lindy_cycle_in_t *in, int64_t *seq, long *cycle);

/** A driver frame (tagged by lindy_ctl_vision_tag) as the cycle's input frame k of this cycle
 *  (the pixels stay in the driver's slot). */
void lindy_ctl_vision_frame_in(const lindy_roicam_frame_t *f, lindy_cycle_in_t *in, int k);

#endif
