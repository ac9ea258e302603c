/* lcm-forge: publishes forged LCM messages into a run, as a hostile or
 * careless program on the host could (the run's multicast group is open to
 * it), for tests/tools/run_supervise_test.sh.
 *
 *   lcm-forge URL KIND [SEQ] [--count N] [--every-ms M]
 *
 * KIND (each with the right type fingerprint, so that only the receivers'
 * checks stand between it and the run):
 *   frame         a roi_frame_t answering request SEQ (the 2^62), status -3
 *   frame-random  a roi_frame_t of random bytes
 *   frame-nan     a roi_frame_t of 0xff bytes (every double would be NaN)
 *   telemetry     a ctl_telemetry_t of cycle SEQ in state FAULT, consistent otherwise
 *   telemetry-nan a ctl_telemetry_t of cycle SEQ with NaN poses
 *   truth         a ground_truth_t of period SEQ, consistent otherwise
 *   truth-nan     a ground_truth_t of period SEQ with a NaN pose
 *   truth-rot     a ground_truth_t of period SEQ whose pose turns about x (r_x = 0.1): not a
 *                 four-axis robot's (hal/wire_pose.h)
 *   rig           a rig_io_t of period SEQ asking for NaN torque on every motor
 *   rig-rot       a rig_io_t of period SEQ with a sample turned about y (r_y = 0.1)
 *   request       a roi_request_t with seq SEQ
 *   alien:CHANNEL a sim_tick_t on CHANNEL: another type's fingerprint
 * Exit status 0, or 1 on bad usage or a failed publish.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lcm_link.h"
#include "lindy_types.h"

static lindy_roi_frame_t g_frame;

/* The time of period seq as a genuine sender stamps it; wraps (as the wire would carry it) for
 * the forged seqs that have none. */
static int64_t period_time(int64_t seq) { return (int64_t)((uint64_t)seq * LINDY_PERIOD_US); }

static void random_bytes(uint8_t *p, size_t n, unsigned seed)
{
    srand(seed);
    for (size_t i = 0; i < n; i++) p[i] = (uint8_t)(rand() >> 7);
}

/* A frame of raw bytes after the type's fingerprint: encode a zero frame for the fingerprint,
 * then overwrite the rest. */
static int raw_frame(lindy_lcm_link_t *l, int random, unsigned seed)
{
    static uint8_t buf[LINDY_LCM_SIZE_ROI_FRAME];
    memset(&g_frame, 0, sizeof g_frame);
    if (lindy_roi_frame_t_encode(buf, 0, (int)sizeof buf, &g_frame) != (int)sizeof buf) return -1;
    if (random) random_bytes(buf + 8, sizeof buf - 8, seed);
    else memset(buf + 8, 0xff, sizeof buf - 8);
    return lcm_publish(l->lcm, LINDY_LCM_CH_ROI_FRAME, buf, sizeof buf);
}

static int forge(lindy_lcm_link_t *l, const char *kind, int64_t seq, unsigned n)
{
    if (!strcmp(kind, "frame")) {
        memset(&g_frame, 0, sizeof g_frame);
        g_frame.seq = seq;
        g_frame.status = -3;
        g_frame.w = g_frame.h = 48;
        g_frame.timestamp_us = 2000;
        return lindy_lcm_publish_roi_frame(l, NULL, &g_frame);
    }
    if (!strcmp(kind, "frame-random")) return raw_frame(l, 1, n + 1);
    if (!strcmp(kind, "frame-nan")) return raw_frame(l, 0, 0);
    if (!strcmp(kind, "telemetry") || !strcmp(kind, "telemetry-nan")) {
        lindy_ctl_telemetry_t t;
        memset(&t, 0, sizeof t);
        t.seq = seq;
        t.timestamp_us = period_time(seq);
        t.state = 6; /* FAULT */
        t.action = 4;
        t.fault_cause = 1;
        t.roi_leg = -1;
        t.roi_pred_err_px = -1;
        t.roi_frame_cycle = -1; /* no frame taken */
        if (kind[9]) t.pose_est[0] = t.pose_ref[2] = NAN;
        return lindy_lcm_publish_ctl_telemetry(l, NULL, &t);
    }
    if (!strcmp(kind, "truth") || !strcmp(kind, "truth-nan") || !strcmp(kind, "truth-rot")) {
        lindy_ground_truth_t g;
        memset(&g, 0, sizeof g);
        g.seq = seq;
        g.timestamp_us = period_time(seq);
        g.n_legs = 4;
        g.pose[2] = !strcmp(kind, "truth-nan") ? NAN : -0.8;
        if (!strcmp(kind, "truth-rot")) g.pose[3] = 0.1;
        return lindy_lcm_publish_ground_truth(l, NULL, &g);
    }
    if (!strcmp(kind, "rig") || !strcmp(kind, "rig-rot")) {
        lindy_rig_io_t r;
        memset(&r, 0, sizeof r);
        r.seq = seq;
        r.timestamp_us = period_time(seq);
        r.nan_mask = 15;
        if (!strcmp(kind, "rig-rot")) {
            r.nan_mask = 0;
            r.ee_valid = 1;
            r.ee_t_us = r.timestamp_us;
            r.ee_pose[2] = -0.8;
            r.ee_pose[4] = 0.1;
        }
        return lindy_lcm_publish_rig_io(l, NULL, &r);
    }
    if (!strcmp(kind, "request")) {
        lindy_roi_request_t q;
        memset(&q, 0, sizeof q);
        q.seq = seq;
        q.timestamp_us = 2000;
        q.w = q.h = 48;
        q.exposure_us = 500;
        return lindy_lcm_publish_roi_request(l, NULL, &q);
    }
    if (!strncmp(kind, "alien:", 6) && kind[6]) {
        lindy_sim_tick_t t = { .timestamp_us = 0, .seq = 1, .period_us = LINDY_PERIOD_US };
        return lindy_lcm_publish_sim_tick(l, kind + 6, &t);
    }
    fprintf(stderr, "lcm-forge: unknown kind '%s'\n", kind);
    return -2;
}

int main(int argc, char **argv)
{
    const char *url = NULL, *kind = NULL;
    int64_t seq = (int64_t)1 << 62;
    long count = 1, every_ms = 0;
    int pos = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--count") && i + 1 < argc) count = strtol(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--every-ms") && i + 1 < argc) every_ms = strtol(argv[++i], NULL, 10);
        else if (pos == 0) url = argv[i], pos++;
        else if (pos == 1) kind = argv[i], pos++;
        else if (pos == 2) seq = strtoll(argv[i], NULL, 10), pos++;
        else pos = 99;
    }
    if (!url || !kind || pos > 3 || count < 1 || every_ms < 0) {
        fprintf(stderr, "usage: lcm-forge URL KIND [SEQ] [--count N] [--every-ms M]\n");
        return 1;
    }
    lindy_lcm_link_t l;
    char err[256];
    if (lindy_lcm_open(&l, url, err, sizeof err)) {
        fprintf(stderr, "lcm-forge: %s\n", err);
        return 1;
    }
    int rc = 0;
    for (long n = 0; n < count && rc == 0; n++) {
        rc = forge(&l, kind, seq, (unsigned)n);
        if (every_ms > 0 && n + 1 < count) {
            const struct timespec ts = { every_ms / 1000, (every_ms % 1000) * 1000000L };
            nanosleep(&ts, NULL);
        }
    }
    lindy_lcm_close(&l);
    if (rc) fprintf(stderr, "lcm-forge: %s: publish failed (%d)\n", kind, rc);
    return rc ? 1 : 0;
}
