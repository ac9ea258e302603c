/* Transport of the ROI camera, as hal/can.h is CAN's: requests out, frames
 * in, through one ops table with two backends:
 *   lcm     roi_request_t on LINDY_ROI_REQUEST, roi_frame_t on LINDY_ROI_FRAME
 *           (the plant's emulated camera, sim/camera_link.h), over the
 *           caller's LCM link, whose other subscriptions are served while it
 *           waits;
 *   memory  the requests kept for the caller, the frames it pushes delivered
 *           on the next wait (tests, cameras in the same process).
 * The protocol is the driver's (roi_camera.h): the link hands every received
 * frame to lindy_roicam_accept() at once, which checks it, copies an accepted
 * one into a frame slot, and the link queues it (`queue`). Nothing of a frame
 * is used before the driver's verdict: a frame it refuses (a forged seq, a
 * random payload) changes nothing but the driver's counters, so it can
 * neither end a wait nor hide the frames that follow. Nothing else runs in
 * the receive path: the edge fit is the cycle's (core/cycle/cycle.h).
 *
 * All memory is the structs themselves, owned by the caller; no call
 * allocates. A link is used from one thread.
 */
#ifndef LINDY_HAL_ROI_LINK_H
#define LINDY_HAL_ROI_LINK_H

#include <stdint.h>

#include "camera/roi_camera.h"
#include "lcm_link.h"

typedef struct lindy_roilink lindy_roilink_t;

typedef struct {
    const char *name;
    /** Sends one request: 0, or -1 with l->err. */
    int (*send)(lindy_roilink_t *l, const lindy_roi_request_t *rq);
    /** Receives for up to timeout_us of wall time, or until a request with seq >= until_seq has
     *  been answered (answered_seq; any accepted frame when until_seq <= 0): 0, or -1 with l->err. */
    int (*wait)(lindy_roilink_t *l, int64_t timeout_us, int64_t until_seq);
} lindy_roilink_ops_t;

#define LINDY_ROILINK_MEM_FRAMES 8 /**< frames a memory link holds until its next wait */
/** Accepted frames a link holds until taken: a cycle's windows and a late one, within the
 *  driver's slots (a queued frame must not be overwritten before it is taken). */
#define LINDY_ROILINK_QUEUE LINDY_ROICAM_FRAME_SLOTS
#define LINDY_ROILINK_MEM_REQUESTS 8

/** The memory backend's queues. */
typedef struct {
    lindy_roi_frame_t frame[LINDY_ROILINK_MEM_FRAMES];
    int nframes;
    lindy_roi_request_t request[LINDY_ROILINK_MEM_REQUESTS]; /**< the newest requests sent, oldest dropped */
    int nrequests;
    long sent;
} lindy_roilink_mem_t;

struct lindy_roilink {
    const lindy_roilink_ops_t *ops;
    lindy_roicam_t *drv;                 /**< the driver frames are handed to */
    int64_t now_us;                      /**< the time the driver is given for received frames */
    int64_t answered_seq;                /**< seq of the newest request answered (an accepted image, or
                                              the camera's error frame for it); refused frames never move it */
    const lindy_roicam_frame_t *queue[LINDY_ROILINK_QUEUE]; /**< accepted frames not yet taken, oldest first */
    int nqueue;
    lindy_lcm_link_t *lcm;               /**< lcm backend */
    lindy_lcm_sub_t sub;
    lindy_roi_frame_t rx;                /**< its receive buffer */
    lindy_roilink_mem_t *mem;            /**< memory backend */
    char err[160];
};

/** The LCM backend on an open link. 0, or -1 with l->err. */
int lindy_roilink_open_lcm(lindy_roilink_t *l, lindy_roicam_t *drv, lindy_lcm_link_t *lcm);

/** The memory backend on the caller's queues (emptied). 0, or -1 on NULL. */
int lindy_roilink_open_mem(lindy_roilink_t *l, lindy_roicam_t *drv, lindy_roilink_mem_t *mem);

/** Memory backend: queues a frame for the next wait. 0, or -1 when the queue is full (dropped). */
int lindy_roilink_mem_push(lindy_roilink_mem_t *mem, const lindy_roi_frame_t *f);

/** The receive path both backends share: the driver's verdict on f, and the flag when accepted. */
lindy_roicam_status_t lindy_roilink_deliver(lindy_roilink_t *l, const lindy_roi_frame_t *f);

/** Takes the queued frames, oldest first, into out[0..cap) and empties the queue; returns how
 *  many (those beyond cap, the oldest, are dropped). */
int lindy_roilink_take(lindy_roilink_t *l, const lindy_roicam_frame_t **out, int cap);

#endif /* LINDY_HAL_ROI_LINK_H */
