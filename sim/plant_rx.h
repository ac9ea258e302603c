/* What lindy-plant takes from LCM, checked before any of it is used: the
 * group is open to every sender on the host, so a message is judged whole
 * (its seq against the window the plant can expect, its time, its numbers)
 * and a refused one is counted by reason (hal/lcm_link.h) and never acted
 * on. Pure functions: the plant's state they judge against is passed in.
 *   sim_ack_t      (source lcm) the ack of the awaited tick, once: its
 *                  timestamp the tick's, tau_valid 0 or 1, torques finite
 *                  and within PLANT_RX_TAU_MAX_NM (zero without tau_valid);
 *   roi_request_t  (camera on) seq above the last accepted and at most
 *                  PLANT_RX_ROI_SEQ_WINDOW above it (the controller counts
 *                  +1 a request), stamped with a cycle time (a multiple of
 *                  the period) not before the last request's nor more than
 *                  two periods ahead of the plant. The window and exposure
 *                  are the camera's to judge: it answers a bad one with an
 *                  error frame (sim/camera_link.h), as a camera would.
 * The plant's record, the last line of its log, carries the counts to
 * lindy-run (metrics.json "rejected"). */
#ifndef LINDY_SIM_PLANT_RX_H
#define LINDY_SIM_PLANT_RX_H

#include <stdint.h>
#include <stdio.h>

#include "lcm_link.h"

#define PLANT_RX_TAU_MAX_NM 1e4      /**< no controller's torque (the drives' peak is some 80 Nm) */
#define PLANT_RX_ROI_SEQ_WINDOW 64   /**< requests the controller may have sent unseen */
#define PLANT_RX_RECORD_PREFIX "lindy-plant record: "

/** An ack received while the plant waits for the ack of seq `expect` (`got`: it came already). */
lindy_lcm_reject_t lindy_plant_rx_check_ack(const lindy_sim_ack_t *a, int64_t expect, int got, int nleg);

/** A request received at plant time now_us, after the last accepted one (last_seq 0 and
 *  last_us -1 before the first). */
lindy_lcm_reject_t lindy_plant_rx_check_roi(const lindy_roi_request_t *q, int64_t last_seq, int64_t last_us,
                                            int64_t now_us);

/** The record line: PLANT_RX_RECORD_PREFIX {"periods": n, "rejected": {channel: {reason: count}}}
 *  of the channels the plant took (a NULL stats: not subscribed). */
void lindy_plant_rx_record(FILE *f, long periods, const lindy_lcm_rx_stats_t *ack, const lindy_lcm_rx_stats_t *roi);

#endif
