/* lindy-run's recording of the plant's ground truth and the controller's
 * telemetry (and, in run_roi.h, of the ROI requests and frames). Both arrive over an open multicast group, which any program on
 * the host may publish to, so every message is checked whole before it is
 * kept (hal/lcm_link.h checks): its seq within the window the run can
 * produce (0 .. the longest the processes can run) and not taken before,
 * its timestamp the seq's period, every number finite and in range, every
 * code a known one. A refused message is counted per channel and reason and
 * is not recorded. A seq that comes twice with the same bytes is a
 * duplicate; with different bytes one of the two is forged and neither can
 * be told genuine, so both are dropped (reason conflict; the cycle is then
 * neither recorded nor counted lost). After the run the messages beyond the
 * processes' own records (the controller's cycles, the plant's periods) are
 * dropped the same way. Nothing of the recording decides the verdict: that
 * is the controller's record's (DIR/ctl.json).
 * After a restart of the controller (lindy-run --restart-ctl) its cycles count
 * from 0 again: its telemetry is recorded renumbered, seq and timestamp
 * shifted by tel_base (the plant's newest period when its first message
 * came, or one past the last cycle before, whichever is later), so that the
 * record, the log and the join with the ground truth keep one time line;
 * the cycles between the two are not counted lost. */
#ifndef LINDY_TOOLS_RUN_RECORD_H
#define LINDY_TOOLS_RUN_RECORD_H

#include <stdint.h>

#include "lcm_link.h"
#include "run_canlog.h"
#include "run_json.h"
#include "run_roi.h"

/** What a robot's messages hold (hal/wire_pose.h): the four-axis robots' four motors and X4
 *  poses, r_x = r_y = 0; or a free rotation's motor per leg and poses [E, log R]. */
typedef struct {
    int motors;        /**< per-motor entries and mask bits in use */
    int free_rotation; /**< 1: the rotation vector is any of length at most pi */
} lindy_run_robot_t;

/** The four-axis robots' messages (the Quattro, the Delta). */
extern const lindy_run_robot_t lindy_run_four_axis;

typedef struct {
    lindy_run_robot_t robot;           /**< whose messages these are */
    lindy_ground_truth_t *gt;          /**< accepted, sorted by seq after lindy_run_rec_finish() */
    long ngt, gt_cap;
    lindy_ctl_telemetry_t *tel;
    long ntel, tel_cap;
    int32_t *gt_at, *tel_at;           /**< per seq of the window: its index in gt / tel, -1 none */
    uint8_t *gt_conflict, *tel_conflict; /**< per seq: 1 when two different messages claimed it */
    int64_t gt_seq_max, tel_seq_max;   /**< the highest seq either process can send */
    int64_t gt_newest, tel_newest;     /**< newest accepted seq, -1 before the first */
    double progress_s;                 /**< CLOCK_MONOTONIC of the last accepted message, 0 before */
    long gt_beyond, tel_beyond;        /**< dropped by lindy_run_rec_finish() */
    long gt_conflicts, tel_conflicts;  /**< seqs dropped for a conflict */
    long no_memory;                    /**< accepted but not kept: the arrays could not grow */
    int restarted;                     /**< lindy_run_rec_restart() was called */
    int tel_base_set;                  /**< the restarted controller's first message has come */
    int64_t tel_base;                  /**< what its seqs are shifted by */
    lindy_lcm_sub_t gt_sub, tel_sub;
    lindy_ground_truth_t gt_msg;
    lindy_ctl_telemetry_t tel_msg;
    lindy_run_roi_t roi;               /**< the ROI requests and frames (run_roi.h) */
} lindy_run_rec_t;

/** Subscribes both channels of link with their checks, for robot's messages. 0, or -1 (no memory, LCM). */
int lindy_run_rec_open(lindy_run_rec_t *r, lindy_lcm_link_t *link, const lindy_run_robot_t *robot, int64_t gt_seq_max,
                       int64_t tel_seq_max);

/** Subscribes the ROI channels too (run_roi.h), after lindy_run_rec_open(): requests and frames
 *  up to one per controller cycle of the window, on a sensor of sensor_w x sensor_h. 0 or -1. */
int lindy_run_rec_open_roi(lindy_run_rec_t *r, lindy_lcm_link_t *link, int sensor_w, int sensor_h);

/** The controller was started again: its telemetry from now on is the second segment. */
void lindy_run_rec_restart(lindy_run_rec_t *r);

/** Frees the arrays (the subscriptions end with the link). */
void lindy_run_rec_free(lindy_run_rec_t *r);

/** After the run: drops telemetry of seq >= ctl_cycles (after a restart: of the restarted
 *  controller's own seq >= ctl_cycles) and truth of seq >= plant_periods (a negative bound: the
 *  record is missing, nothing dropped), then sorts both by seq. */
void lindy_run_rec_finish(lindy_run_rec_t *r, long ctl_cycles, long plant_periods);

/** Adds lindy-run's own refusals, by channel and reason, to c. */
void lindy_run_rec_rejected(const lindy_run_rec_t *r, lindy_json_counts_t *c);

/** Messages missing between the first and the last accepted seq (a conflict's seq is not missing). */
long lindy_run_rec_lost_gt(const lindy_run_rec_t *r);
long lindy_run_rec_lost_tel(const lindy_run_rec_t *r);

/** The checks, exposed for tests: a reason, or LINDY_LCM_REJ_NONE. */
lindy_lcm_reject_t lindy_run_check_truth(const lindy_ground_truth_t *g, const lindy_run_robot_t *robot, int64_t seq_max);
lindy_lcm_reject_t lindy_run_check_telemetry(const lindy_ctl_telemetry_t *t, const lindy_run_robot_t *robot,
                                             int64_t seq_max);

/**
 * DIR/run.lcmlog: every recorded message in LCM log format, in (time, channel) order: at one
 * instant the CAN frames of the bus (can, run_canlog.h, in the order heard; NULL: none), the
 * ground truth of a period, that cycle's telemetry, its ROI request, then frames (a frame's time
 * is its publication's). An event's time is epoch_us plus the message's time on the run's time
 * line (sim us), so that the log's times are wall-clock times as lcm-logger writes them (the
 * messages keep their sim us). *tel_hash: FNV-1a 64 of the encoded telemetry in seq order with
 * the measured compute and wake-up times zeroed. 0 or -1.
 */
int lindy_run_rec_write_log(const lindy_run_rec_t *r, const lindy_run_canlog_t *can, int64_t epoch_us, const char *path,
                            uint64_t *tel_hash);

#endif
