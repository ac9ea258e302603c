/* The plant side of the emulated ROI camera: accepts roi_request_t, exposes
 * in simulated time, renders from the plant's true geometry and hands out
 * roi_frame_t (DESIGN §3, hal/lcmtypes/roi_*.lcm). No LCM and no wall clock
 * in here: the caller feeds requests and calls lindy_camlink_tick() at every
 * plant time, frames come back through a callback, and so a lockstep run
 * gives the same frames every time.
 *
 * Timeline of a request that arrives at plant time t_a (all integer sim us):
 *   start     start_us, or with start_us = 0 the next sensor slot: the first
 *             multiple of slot_us (100 us) at or after t_a. A start_us in
 *             the past by at most late_tol_us is served from the next slot
 *             (the frame says when the exposure really began); further in
 *             the past it is refused as late.
 *   exposure  [t0, t1 = t0 + exposure_us]
 *   snapshots the bodies (lindy_plant_capsules()) at the physics steps from
 *             the last one at or before t0 to the first one at or after t1,
 *             every k-th step so that at most LINDY_CAM_MAX_SNAPS are taken;
 *             the renderer interpolates between them for its sub-exposures
 *   readout   the window's w x h pixels at pixel_rate_mpx_s (80 Mpx/s: one
 *             8-bit tap at 80 MHz, what a CamLink base link carries at its
 *             usual pixel clock), 29 us for 48 x 48. Requests with the same
 *             exposure (start and length, as a controller sends the windows
 *             of one simultaneous acquisition) are one exposure of several
 *             windows: they are read out one after the other in request
 *             order, as a multi-ROI sensor reads its windows' rows in turn.
 *   publish   at the first tick at or after t1 + transfer_us (100 us) + the
 *             readout of the window and of the windows of its exposure
 *             before it, where the frame is rendered and handed out,
 *             timestamp_us = that tick's time. With ticks at every physics
 *             step (dt 0.25 ms) a frame goes out up to one step after that.
 * Refused requests give an error frame at once (timestamp_us = t_a), with the
 * status codes of roi_frame_t.lcm, and are counted. Exposures of several
 * pending requests may overlap; each is rendered on its own.
 *
 * Occluder (fault injection, sim/faults.h): an optional hook asked, for
 * every image frame about to be rendered, whether an opaque body covers the
 * window during its exposure. A covered frame is rendered as every pixel at
 * the silhouette level (render.h level_dark), so no contour can be found in
 * it; it is otherwise a normal image frame (status 0, exposure times set)
 * and is counted in stats.occluded. The hook may ask
 * lindy_camlink_view_shows() whether the window shows given bodies.
 *
 * Bodies (fault injection): an optional hook that adds capsules to the scene
 * at every snapshot, after the plant's (lindy_plant_capsules()), so that
 * they are rendered with the robot's bodies: something that is in front of
 * the legs but not part of the mechanism. It must give the same number of
 * bodies at every call (the renderer interpolates body k of one snapshot to
 * body k of the next), at most LINDY_CAM_MAX_BODIES minus the plant's.
 *
 * Memory: lindy_camlink_create() allocates everything (the renderer's ray
 * table, LINDY_CAMLINK_PENDING exposures of snapshots, one frame, the
 * occluder's scratch); submit and tick allocate nothing.
 */
#ifndef LINDY_SIM_CAMERA_LINK_H
#define LINDY_SIM_CAMERA_LINK_H

#include <stdint.h>

#include "camera/render.h"
#include "lindy_roi_frame_t.h"
#include "lindy_roi_request_t.h"
#include "plant.h"

#define LINDY_CAMLINK_PENDING 16           /**< requests exposing or waiting at once: a cycle's
                                                windows (up to 4) over 2-3 cycles */
#define LINDY_CAMLINK_EXPOSURE_MAX_US 20000
#define LINDY_CAMLINK_LEAD_MAX_US 1000000  /**< latest start accepted, after arrival */

/** Frame status (roi_frame_t.status). */
enum {
    LINDY_CAMLINK_OK = 0,
    LINDY_CAMLINK_OFF_SENSOR = -1, /**< window not inside the sensor */
    LINDY_CAMLINK_OVERSIZE = -2,   /**< w or h above LINDY_CAM_ROI_MAX */
    LINDY_CAMLINK_MALFORMED = -3,  /**< w or h < 1, exposure outside 1..20000 us, start too far ahead */
    LINDY_CAMLINK_LATE = -4,       /**< start in the past beyond late_tol_us */
    LINDY_CAMLINK_BUSY = -5,       /**< LINDY_CAMLINK_PENDING requests already pending */
    LINDY_CAMLINK_RENDER = -6,     /**< the renderer failed (non-finite plant state) */
};
#define LINDY_CAMLINK_NSTATUS 7

typedef struct {
    int64_t slot_us;      /**< sensor slot grid, > 0 (100) */
    int64_t transfer_us;  /**< exposure end to publish, >= 0 (100) */
    double pixel_rate_mpx_s; /**< readout, > 0 (80) */
    int64_t late_tol_us;  /**< how far in the past start_us may lie, >= 0 (1000) */
    lindy_cam_render_opts_t render; /**< lindy_cam_render_defaults() */
} lindy_camlink_opts_t;

typedef struct {
    uint64_t requests;                     /**< submitted, good and bad */
    uint64_t frames;                       /**< image frames handed out */
    uint64_t rejected;                     /**< error frames handed out */
    uint64_t by_status[LINDY_CAMLINK_NSTATUS]; /**< index -status */
    uint64_t occluded;                     /**< image frames the occluder covered */
} lindy_camlink_stats_t;

/** Receives every frame (image or error); the frame is valid during the
 *  call only. A negative return is passed back by submit / tick. */
typedef int (*lindy_camlink_emit_fn)(const lindy_roi_frame_t *frame, void *user);

typedef struct lindy_camlink lindy_camlink_t;

/** The frame the occluder is asked about. */
typedef struct {
    const lindy_roi_request_t *req;  /**< its request (window, seq) */
    int64_t t0_us, t1_us;            /**< its exposure, sim us */
    lindy_camlink_t *cl;             /**< the camera's own, for lindy_camlink_view_shows() */
    int slot;
    int nplant;                      /**< the plant's bodies in its snapshots; the hook's follow them */
} lindy_camlink_view_t;

/** Returns 1 when the frame of v is covered, 0 when it is rendered as usual. */
typedef int (*lindy_camlink_occlude_fn)(void *user, const lindy_camlink_view_t *v);

/** Writes the extra bodies of the scene at plant time t_us (base frame) into
 *  out[0..cap) and returns how many, the same count at every call. */
typedef int (*lindy_camlink_bodies_fn)(void *user, int64_t t_us, lindy_cam_body_t *out, int cap);

/** The documented defaults. */
void lindy_camlink_defaults(lindy_camlink_opts_t *o);

/**
 * A camera watching the plant pl with the true camera cam (the plant's
 * physics step must be a whole number of microseconds). Returns NULL with a
 * message in err on bad options or no memory.
 */
lindy_camlink_t *lindy_camlink_create(lindy_plant_t *pl, const lindy_camera_params_t *cam,
                                      const lindy_camlink_opts_t *o, lindy_camlink_emit_fn emit, void *user,
                                      char *err, int errsz);
void lindy_camlink_destroy(lindy_camlink_t *cl);

/** Takes one request at the plant's current time; *status (may be NULL) gets
 *  0 when accepted, or the code of the error frame already emitted. Returns
 *  0, or the emit callback's negative return. */
int lindy_camlink_submit(lindy_camlink_t *cl, const lindy_roi_request_t *req, int *status);

/**
 * Advances the camera to the plant's current time: takes the snapshots due
 * and renders and emits the frames due. Call it once at every plant time
 * (after each physics step, and at the start); calling again at the same time
 * (e.g. after a submit) takes only what became due. Returns the number of frames emitted, or the emit callback's
 * negative return.
 */
int lindy_camlink_tick(lindy_camlink_t *cl);

/** Installs the occluder (NULL removes it). */
void lindy_camlink_set_occluder(lindy_camlink_t *cl, lindy_camlink_occlude_fn fn, void *user);

/** Installs the bodies hook (NULL removes it). Install it before the first
 *  request: an exposure whose snapshots were taken with and without it
 *  cannot be rendered (an error frame, LINDY_CAMLINK_RENDER). */
void lindy_camlink_set_bodies(lindy_camlink_t *cl, lindy_camlink_bodies_fn fn, void *user);

/** The true camera it renders with. */
const lindy_camera_params_t *lindy_camlink_camera(const lindy_camlink_t *cl);

/**
 * Whether the window of v shows any of the bodies in the mask (bit b: body b
 * of lindy_plant_capsules(); the rods of leg i are bodies 2i and 2i + 1)
 * during its exposure: the window is rendered with those bodies alone, and
 * "shows" means at least one pixel darker than halfway between the
 * background and the silhouette level. Returns 1, 0, or -1 when the render
 * fails. Allocation-free.
 */
int lindy_camlink_view_shows(const lindy_camlink_view_t *v, uint32_t bodies);

/** Requests exposing or waiting for their publish time. */
int lindy_camlink_pending(const lindy_camlink_t *cl);

const lindy_camlink_stats_t *lindy_camlink_stats(const lindy_camlink_t *cl);

/** The sim time in integer microseconds the camera uses for the plant now. */
int64_t lindy_camlink_now_us(const lindy_camlink_t *cl);

#endif
