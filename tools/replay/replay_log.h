/* lindy-replay's reader of a run log (DIR/run.lcmlog, written by lindy-run:
 * tools/run/run_record.h). The file is input like any other: every event is
 * taken only when it is whole and sound, or the read fails naming the event
 * and its byte offset: the LCM log framing contiguous (no bytes skipped by
 * the reader's resync, no event cut short by the end of the file), event
 * numbers counting from 0, times in order, a known channel, the payload of
 * that type's fixed size whose fingerprint decodes, and then the recorder's
 * own checks of each message (run_record.h, run_roi.h, run_canlog.h). */
#ifndef LINDY_TOOLS_REPLAY_LOG_H
#define LINDY_TOOLS_REPLAY_LOG_H

#include <stddef.h>
#include <stdint.h>

#include "lcm_link.h"
#include "../run/run_roi.h"

typedef struct {
    lindy_ground_truth_t *gt;           /**< in log order (by seq) */
    long ngt;
    lindy_ctl_telemetry_t *tel;         /**< in log order (by seq) */
    long ntel;
    lindy_roi_request_t *req;
    long nreq;
    lindy_run_frame_t *frm;             /**< sorted by seq after the read */
    long nfrm;
    uint8_t *pool;                      /**< the frames' w x h pixels */
    long npool;
    long ncan;                          /**< CAN frames (LINDY_CAN_FRAME): checked, counted, not kept */
    long events;
} lindy_replay_log_t;

/** Reads path (sensor_w x sensor_h: the camera's, for the ROI checks). 0, or -1 with a reason in err. */
int lindy_replay_log_read(lindy_replay_log_t *l, const char *path, int sensor_w, int sensor_h, char *err, size_t errsz);

/** The frame of seq, NULL when the log has none. */
const lindy_run_frame_t *lindy_replay_log_frame(const lindy_replay_log_t *l, int64_t seq);

void lindy_replay_log_free(lindy_replay_log_t *l);

#endif
