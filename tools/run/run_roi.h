/* lindy-run's recording of the controller's ROI requests and the camera's
 * frames (LINDY_ROI_REQUEST, LINDY_ROI_FRAME), the images an off-line replay
 * (lindy-replay) fits again. Checked whole before kept, like the truth and
 * the telemetry (run_record.h): seq within 1 .. the run's most requests (one
 * per controller cycle), timestamp a cycle instant (requests) or within the
 * run (frames), the window on the sensor, the exposure and the status in
 * their documented ranges (roi_request_t.lcm, roi_frame_t.lcm), and a frame's
 * pixels beyond its w x h zero, as the camera sends them: that is what lets
 * a frame be kept compact, its header and its w x h pixels (a 48 x 48 ROI:
 * 2.4 KB, not the type's fixed 16.4 KB) and be written back byte for byte.
 * Duplicates and conflicts as in run_record.h. After a restart of the
 * controller its requests count from 1 again: they are recorded renumbered
 * after the first controller's, and their frames with them (a frame that
 * comes before the restarted controller's first request answers one of the
 * first's), so the seqs stay one key. */
#ifndef LINDY_TOOLS_RUN_ROI_H
#define LINDY_TOOLS_RUN_ROI_H

#include <stdint.h>

#include "lcm_link.h"
#include "run_json.h"

/** A kept frame: its header, and its w x h pixels at pix in the pool (none for an error frame). */
typedef struct {
    int64_t timestamp_us, seq, exposure_start_us, exposure_end_us;
    int16_t x, y, w, h;
    int32_t status, error_count;
    long pix;
} lindy_run_frame_t;

typedef struct {
    lindy_roi_request_t *req;        /**< accepted, sorted by (timestamp, seq) after lindy_run_roi_finish() */
    long nreq, req_cap;
    lindy_run_frame_t *frm;
    long nfrm, frm_cap;
    uint8_t *pool;                   /**< the frames' pixels */
    long npool, pool_cap;
    int32_t *req_at, *frm_at;        /**< per seq of the window: index in req / frm, -1 none */
    uint8_t *req_conflict, *frm_conflict;
    int64_t seq_max;                 /**< the most requests the run can make */
    int64_t t_max_us;                /**< no message of the run is later */
    int sensor_w, sensor_h;
    int64_t base, newest;            /**< seq shift after a restart; the highest recorded seq */
    int restarted, base_set;
    long req_conflicts, frm_conflicts, no_memory;
    lindy_lcm_sub_t req_sub, frm_sub;
    lindy_roi_request_t req_msg;
    lindy_roi_frame_t frm_msg;
} lindy_run_roi_t;

/** Subscribes both channels with their checks. 0, or -1 (no memory, LCM). */
int lindy_run_roi_open(lindy_run_roi_t *r, lindy_lcm_link_t *link, int64_t seq_max, int64_t t_max_us, int sensor_w,
                       int sensor_h);
void lindy_run_roi_restart(lindy_run_roi_t *r);
void lindy_run_roi_free(lindy_run_roi_t *r);
/** After the run: drops the conflicts' seqs, sorts both by (timestamp, seq). */
void lindy_run_roi_finish(lindy_run_roi_t *r);
/** Adds the refusals, by channel and reason, to c. */
void lindy_run_roi_rejected(const lindy_run_roi_t *r, lindy_json_counts_t *c);
/** Frame i as the LCM message it came as (pixels beyond w x h zero). */
void lindy_run_roi_frame(const lindy_run_roi_t *r, long i, lindy_roi_frame_t *f);

/** The checks, exposed for tests and for lindy-replay: a reason, or LINDY_LCM_REJ_NONE. */
lindy_lcm_reject_t lindy_run_check_roi_request(const lindy_roi_request_t *q, int64_t seq_max, int64_t t_max_us,
                                               int sensor_w, int sensor_h);
lindy_lcm_reject_t lindy_run_check_roi_frame(const lindy_roi_frame_t *f, int64_t seq_max, int64_t t_max_us, int sensor_w,
                                             int sensor_h);

#endif
