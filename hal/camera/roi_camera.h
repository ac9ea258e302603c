/* Driver of the CamLink-style ROI camera (DESIGN §3): requests out, frames
 * in, matched by sequence number.
 *
 * The protocol logic is transport-free (the CO_driver way): the caller
 * publishes the roi_request_t this module fills, and hands every received
 * roi_frame_t to lindy_roicam_accept(). Time is sim (or sensor) time in µs,
 * passed in. All memory is the struct itself: a table of pending requests, a
 * ring of recently answered sequence numbers and a ring of frame slots.
 *
 * A received frame is, in this order of checks (every field is checked
 * before any of it is used or remembered):
 *   malformed  window not w, h in 1..128 or not on the sensor, status not a
 *              known code, a negative timestamp or error count, an image
 *              whose exposure is empty, negative, longer than 20000 us or
 *              ends after its timestamp, an error frame with exposure times
 *              or pixels, or pixels set beyond the first w*h;
 *   unknown    seq never issued (above the last one sent, or <= 0);
 *   duplicate  seq already answered (one of the last LINDY_ROICAM_ANSWERED;
 *              an older answered seq counts as stale);
 *   stale      seq issued but no longer pending (it timed out);
 *   mismatch   seq pending, but window different from the request's, or an
 *              image whose exposure is not the one requested (its length, or
 *              a start before the requested one);
 *   error      the camera refused the request (status < 0): it is answered;
 *   accepted   an image, copied into a frame slot.
 * Every outcome but accepted is counted and leaves no frame.
 */
#ifndef LINDY_HAL_ROI_CAMERA_H
#define LINDY_HAL_ROI_CAMERA_H

#include <stdint.h>

#include "lindy_roi_frame_t.h"
#include "lindy_roi_request_t.h"

#define LINDY_ROICAM_MAX_PENDING 16 /**< requests in flight: a cycle's windows (up to 4) over 2-3 cycles */
#define LINDY_ROICAM_FRAME_SLOTS 16 /**< frames kept, oldest overwritten */
#define LINDY_ROICAM_ANSWERED 32    /**< answered seqs remembered, to tell duplicates from stale frames */
#define LINDY_ROICAM_MAX_SIDE 128
#define LINDY_ROICAM_MAX_EXPOSURE_US 20000

typedef enum {
    LINDY_ROICAM_ACCEPTED = 0,
    LINDY_ROICAM_ERR_ARG = -1,       /**< NULL or bad request parameters */
    LINDY_ROICAM_ERR_BUSY = -2,      /**< LINDY_ROICAM_MAX_PENDING requests in flight */
    LINDY_ROICAM_MALFORMED = -3,
    LINDY_ROICAM_UNKNOWN = -4,
    LINDY_ROICAM_DUPLICATE = -5,
    LINDY_ROICAM_STALE = -6,
    LINDY_ROICAM_MISMATCH = -7,
    LINDY_ROICAM_CAMERA_ERROR = -8   /**< an error frame answered the request */
} lindy_roicam_status_t;

typedef struct {
    long sent, accepted, malformed, unknown, duplicate, stale, mismatch, camera_error, timeouts, busy;
} lindy_roicam_stats_t;

/** Frames refused for what they are (malformed, unknown, duplicate, stale, mismatch): the
 *  camera's own error frames are answers, not refusals, and are not counted here. */
long lindy_roicam_refused(const lindy_roicam_stats_t *s);

/** An accepted frame. */
typedef struct {
    int64_t seq;
    long tag;                     /**< the caller's tag of its request (the controller: the cycle it is for) */
    int64_t request_us;           /**< when it was requested */
    int64_t exposure_start_us, exposure_end_us;
    int64_t received_us;
    int x, y, w, h;
    uint8_t pixels[LINDY_ROICAM_MAX_SIDE * LINDY_ROICAM_MAX_SIDE]; /**< row stride w */
} lindy_roicam_frame_t;

/** A request in flight: the one table that ties a frame to what asked for it. */
typedef struct {
    int64_t seq;                 /**< 0: free */
    int64_t sent_us;
    long tag;
    int x, y, w, h;
    int64_t start_us;            /**< the requested exposure start, 0: the next sensor slot */
    int32_t exposure_us;         /**< the requested exposure */
} lindy_roicam_pending_t;

typedef struct {
    int sensor_w, sensor_h;
    int64_t timeout_us;
    int64_t last_seq;
    lindy_roicam_pending_t pending[LINDY_ROICAM_MAX_PENDING];
    int64_t answered[LINDY_ROICAM_ANSWERED];
    int answered_next;
    lindy_roicam_frame_t slot[LINDY_ROICAM_FRAME_SLOTS];
    int slot_next;
    lindy_roicam_stats_t stats;
} lindy_roicam_t;

/** Empty driver for a sensor of sensor_w x sensor_h px; timeout_us > 0. Returns 0 or ERR_ARG. */
int lindy_roicam_init(lindy_roicam_t *c, int sensor_w, int sensor_h, int64_t timeout_us);

/**
 * Fills msg with the next request (window x, y, w, h; exposure start_us, 0
 * for the next sensor slot; exposure_us) and records it as pending with the
 * caller's tag, which its frame carries back. Returns the seq (> 0), ERR_ARG
 * for a window off the sensor or larger than 128 x 128 or an exposure outside
 * 1..20000 µs, or ERR_BUSY (counted).
 */
int64_t lindy_roicam_request(lindy_roicam_t *c, int64_t now_us, int x, int y, int w, int h, int64_t start_us,
                             int32_t exposure_us, long tag, lindy_roi_request_t *msg);

/** The seq of the request pending with tag, 0 when none is. */
int64_t lindy_roicam_pending_seq(const lindy_roicam_t *c, long tag);

/**
 * Classifies a received frame (see above). On ACCEPTED *out points to the
 * frame slot holding it, valid until LINDY_ROICAM_FRAME_SLOTS more frames
 * are accepted; otherwise *out is NULL.
 */
lindy_roicam_status_t lindy_roicam_accept(lindy_roicam_t *c, int64_t now_us, const lindy_roi_frame_t *f,
                                          const lindy_roicam_frame_t **out);

/** Drops the requests pending for longer than the timeout; returns how many (counted). */
int lindy_roicam_expire(lindy_roicam_t *c, int64_t now_us);

/** Requests in flight. */
int lindy_roicam_pending_count(const lindy_roicam_t *c);

/** Short stable name of a status ("accepted", "stale", ...). */
const char *lindy_roicam_status_name(int status);

#endif /* LINDY_HAL_ROI_CAMERA_H */
