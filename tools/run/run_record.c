/* lindy-run's recording; see run_record.h. */
#define _GNU_SOURCE
#include "run_record.h"

#include <errno.h>
#include <lcm/eventlog.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ctrl/safety.h"
#include "cycle/cycle.h"
#include "lindy_types.h"
#include "run_grow.h"

/* Generous bounds: they refuse garbage, never a genuine run's numbers (a pose within a
 * kilometre, rates and torques within a million). */
#define POS_MAX 1e3
#define BIG_MAX 1e6
#define NSPACE 5 /* lcs, bs, es, ee, joint: ctl_telemetry_t.lcm */

static double mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* 0 when every v[i] is finite and within max, NONFINITE or RANGE otherwise. */
static lindy_lcm_reject_t bounded(const double *v, int n, double max)
{
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i])) return LINDY_LCM_REJ_NONFINITE;
        if (fabs(v[i]) > max) return LINDY_LCM_REJ_RANGE;
    }
    return LINDY_LCM_REJ_NONE;
}

#define CHECK(expr)                                                                                                    \
    do {                                                                                                               \
        const lindy_lcm_reject_t why_ = (expr);                                                                        \
        if (why_ != LINDY_LCM_REJ_NONE) return why_;                                                                   \
    } while (0)

#define NP LINDY_WIRE_POSE_DIM
#define NM LINDY_WIRE_NUM_MOTORS

const lindy_run_robot_t lindy_run_four_axis = { 4, 0 };

/* A four-axis robot's poses and their derivatives have r_x = r_y = 0 (hal/wire_pose.h), or the
 * message is not its; a free rotation's rotation vector is at most pi long. */
static lindy_lcm_reject_t pose_kind(const lindy_run_robot_t *rb, const double *x, const double *xd, const double *xdd)
{
    if (rb->free_rotation) return lindy_wire_rot_ok(x) ? LINDY_LCM_REJ_NONE : LINDY_LCM_REJ_RANGE;
    double x4[LINDY_WIRE_X4_DIM];
    return lindy_wire_to_x4(x, x4) || lindy_wire_to_x4(xd, x4) || lindy_wire_to_x4(xdd, x4) ? LINDY_LCM_REJ_RANGE
                                                                                          : LINDY_LCM_REJ_NONE;
}

static lindy_lcm_reject_t seq_time(int64_t seq, int64_t ts_us, int64_t seq_max)
{
    if (seq < 0 || seq > seq_max) return LINDY_LCM_REJ_SEQ;
    return ts_us == seq * LINDY_PERIOD_US ? LINDY_LCM_REJ_NONE : LINDY_LCM_REJ_TIMESTAMP;
}

lindy_lcm_reject_t lindy_run_check_truth(const lindy_ground_truth_t *g, const lindy_run_robot_t *rb, int64_t seq_max)
{
    CHECK(seq_time(g->seq, g->timestamp_us, seq_max));
    CHECK(bounded(g->pose, NP, POS_MAX));
    CHECK(bounded(g->pose_vel, NP, BIG_MAX));
    CHECK(bounded(g->pose_acc, NP, BIG_MAX));
    CHECK(pose_kind(rb, g->pose, g->pose_vel, g->pose_acc));
    CHECK(bounded(g->q, NM, POS_MAX));
    CHECK(bounded(g->qd, NM, BIG_MAX));
    CHECK(bounded(g->tau_applied, NM, BIG_MAX));
    /* unit directions, or zeros for the legs a robot does not have */
    CHECK(bounded(g->x_p, 3 * NM, 1.0 + 1e-6));
    CHECK(bounded(g->x_a, 3 * NM, 1.0 + 1e-6));
    CHECK(bounded(g->x_e, 3, 1.0 + 1e-6));
    CHECK(bounded(&g->loop_violation_m, 1, POS_MAX));
    const double load = g->bus_load;
    CHECK(bounded(&load, 1, BIG_MAX));
    /* a four-axis robot's legs in use: 4, 3 for the Delta; a free rotation's, one per motor */
    if ((rb->free_rotation ? g->n_legs != rb->motors : g->n_legs < 3 || g->n_legs > 4) || g->loop_violation_m < 0 || g->rejected_inputs < 0 || g->bus_load < 0)
        return LINDY_LCM_REJ_RANGE;
    return LINDY_LCM_REJ_NONE;
}

static int in(int v, int lo, int hi) { return v >= lo && v <= hi; }

lindy_lcm_reject_t lindy_run_check_telemetry(const lindy_ctl_telemetry_t *t, const lindy_run_robot_t *rb, int64_t seq_max)
{
    CHECK(seq_time(t->seq, t->timestamp_us, seq_max));
    CHECK(bounded(t->pose_ref, NP, POS_MAX));
    CHECK(bounded(t->pose_est, NP, POS_MAX));
    CHECK(bounded(t->vel_ref, NP, BIG_MAX));
    CHECK(bounded(t->vel_est, NP, BIG_MAX));
    CHECK(bounded(t->pose_acc, NP, BIG_MAX));
    CHECK(pose_kind(rb, t->pose_ref, t->vel_ref, t->pose_acc));
    CHECK(pose_kind(rb, t->pose_est, t->vel_est, t->pose_est));
    CHECK(bounded(t->q, NM, POS_MAX));
    CHECK(bounded(t->tau_cmd, NM, BIG_MAX));
    CHECK(bounded(t->tau_meas, NM, BIG_MAX));
    CHECK(bounded(t->qd, NM, BIG_MAX));
    CHECK(bounded(&t->track_err_m, 1, POS_MAX));
    CHECK(bounded(&t->track_err_rad, 1, BIG_MAX));
    const double f[7] = { t->roi_pred_err_px, t->roi_resid_px, t->wake_late_us, t->core_us,
                          t->edgefit_us,      t->vvs_us,       t->ctc_us };
    CHECK(bounded(f, 7, 1e9));
    if (!in(t->state, LINDY_SM_BOOT, LINDY_SM_FAULT) || !in(t->action, LINDY_ACT_NONE, LINDY_ACT_TORQUE_OFF) ||
        !in(t->fault_cause, 0, LINDY_CAUSE_COUNT - 1) || !in(t->degraded, 0, 1) || !in(t->space, 0, NSPACE - 1) ||
        !in(t->saturated, 0, (1 << rb->motors) - 1) || !in(t->stale, 0, (1 << rb->motors) - 1) ||
        !in(t->roi_leg, -1, rb->motors - 1) || !in(t->roi_sides, 0, 2 * rb->motors) ||
        !in(t->roi_frames, 0, rb->motors) || !in(t->roi_lost, 0, t->roi_frames) || 2 * t->roi_frames < t->roi_sides ||
        !in(t->deadline_missed, 0, 1) || !in(t->all_seen, 0, 1))
        return LINDY_LCM_REJ_RANGE;
    if (t->track_err_m < 0 || t->track_err_rad < 0 || t->roi_resid_px < 0 || t->core_us < 0 || t->edgefit_us < 0 ||
        t->vvs_us < 0 || t->ctc_us < 0 || (t->roi_pred_err_px < 0 && t->roi_pred_err_px != -1.0f))
        return LINDY_LCM_REJ_RANGE;
    /* a frame taken answers a request for this cycle or an earlier one (up to LINDY_CYCLE_WINDOWS
     * requests a cycle); none: seq 0, cycle -1 */
    if (t->roi_frame_seq < 0 || t->roi_frame_seq > (seq_max + 1) * LINDY_CYCLE_WINDOWS ||
        (t->roi_frame_seq == 0 ? t->roi_frame_cycle != -1 : t->roi_frame_cycle < 0 || t->roi_frame_cycle > t->seq))
        return LINDY_LCM_REJ_RANGE;
    return LINDY_LCM_REJ_NONE;
}

/* A seq taken before: the same bytes again are a duplicate, other bytes a conflict (flagged,
 * and the one kept goes at the end of the run). */
static lindy_lcm_reject_t taken(const int32_t *at, uint8_t *conflict, int64_t seq, const void *kept, const void *msg,
                                size_t size)
{
    if (at[seq] < 0 && !conflict[seq]) return LINDY_LCM_REJ_NONE;
    if (at[seq] >= 0 && !conflict[seq] && !memcmp(kept, msg, size)) return LINDY_LCM_REJ_DUPLICATE;
    conflict[seq] = 1;
    return LINDY_LCM_REJ_CONFLICT;
}

static lindy_lcm_reject_t gt_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    lindy_run_rec_t *r = user;
    const lindy_ground_truth_t *g = msg;
    CHECK(lindy_run_check_truth(g, &r->robot, r->gt_seq_max));
    const int32_t i = r->gt_at[g->seq];
    return taken(r->gt_at, r->gt_conflict, g->seq, i >= 0 ? &r->gt[i] : NULL, g, sizeof *g);
}

/* Where a telemetry message of seq is recorded: at seq, or after a restart at seq + tel_base
 * (before the restarted controller's first message, the base that message would set). */
static int64_t tel_shift(const lindy_run_rec_t *r, int64_t seq)
{
    if (!r->restarted) return 0;
    if (r->tel_base_set) return r->tel_base;
    const int64_t at_plant = r->gt_newest - seq, after = r->tel_newest + 1 - seq;
    return at_plant > after ? at_plant : after;
}

/* The message as it is recorded: renumbered after a restart (the bytes compared for a duplicate
 * are the recorded ones). */
static lindy_ctl_telemetry_t tel_recorded(const lindy_run_rec_t *r, const lindy_ctl_telemetry_t *t)
{
    lindy_ctl_telemetry_t m = *t;
    const int64_t b = tel_shift(r, t->seq);
    m.seq += b;
    m.timestamp_us += b * LINDY_PERIOD_US;
    return m;
}

static lindy_lcm_reject_t tel_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    lindy_run_rec_t *r = user;
    const lindy_ctl_telemetry_t *t = msg;
    CHECK(lindy_run_check_telemetry(t, &r->robot, r->tel_seq_max));
    const lindy_ctl_telemetry_t m = tel_recorded(r, t);
    if (m.seq > r->tel_seq_max) return LINDY_LCM_REJ_SEQ;
    const int32_t i = r->tel_at[m.seq];
    return taken(r->tel_at, r->tel_conflict, m.seq, i >= 0 ? &r->tel[i] : NULL, &m, sizeof m);
}

static void on_gt(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_run_rec_t *r = user;
    const lindy_ground_truth_t *g = sub->dst;
    if (lindy_run_grow((void **)&r->gt, &r->gt_cap, r->ngt + 1, sizeof *r->gt)) {
        r->no_memory++;
        return;
    }
    r->gt_at[g->seq] = (int32_t)r->ngt;
    r->gt[r->ngt++] = *g;
    if (g->seq > r->gt_newest) r->gt_newest = g->seq;
    r->progress_s = mono_s();
}

static void on_tel(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_run_rec_t *r = user;
    if (lindy_run_grow((void **)&r->tel, &r->tel_cap, r->ntel + 1, sizeof *r->tel)) {
        r->no_memory++;
        return;
    }
    const lindy_ctl_telemetry_t *raw = sub->dst, t = tel_recorded(r, raw);
    if (r->restarted && !r->tel_base_set) {
        r->tel_base = t.seq - raw->seq;
        r->tel_base_set = 1;
    }
    r->tel_at[t.seq] = (int32_t)r->ntel;
    r->tel[r->ntel++] = t;
    if (t.seq > r->tel_newest) r->tel_newest = t.seq;
    r->progress_s = mono_s();
}

int lindy_run_rec_open(lindy_run_rec_t *r, lindy_lcm_link_t *link, const lindy_run_robot_t *robot, int64_t gt_seq_max,
                       int64_t tel_seq_max)
{
    memset(r, 0, sizeof *r);
    r->robot = *robot;
    r->gt_seq_max = gt_seq_max;
    r->tel_seq_max = tel_seq_max;
    r->gt_newest = r->tel_newest = -1;
    r->gt_at = malloc((size_t)(gt_seq_max + 1) * sizeof *r->gt_at);
    r->tel_at = malloc((size_t)(tel_seq_max + 1) * sizeof *r->tel_at);
    r->gt_conflict = calloc((size_t)gt_seq_max + 1, 1);
    r->tel_conflict = calloc((size_t)tel_seq_max + 1, 1);
    if (!r->gt_at || !r->tel_at || !r->gt_conflict || !r->tel_conflict || gt_seq_max >= INT32_MAX || tel_seq_max >= INT32_MAX)
        return -1;
    memset(r->gt_at, 0xff, (size_t)(gt_seq_max + 1) * sizeof *r->gt_at);
    memset(r->tel_at, 0xff, (size_t)(tel_seq_max + 1) * sizeof *r->tel_at);
    if (lindy_lcm_subscribe_ground_truth(link, &r->gt_sub, NULL, &r->gt_msg, on_gt, r) ||
        lindy_lcm_set_check(&r->gt_sub, gt_check) ||
        lindy_lcm_subscribe_ctl_telemetry(link, &r->tel_sub, NULL, &r->tel_msg, on_tel, r) ||
        lindy_lcm_set_check(&r->tel_sub, tel_check))
        return -1;
    return 0;
}

int lindy_run_rec_open_roi(lindy_run_rec_t *r, lindy_lcm_link_t *link, int sensor_w, int sensor_h)
{
    /* a request per controller cycle; a frame is published up to 1 s after its request (the
     * exposure may start that far ahead) */
    const int64_t t_max = (r->gt_seq_max > r->tel_seq_max ? r->gt_seq_max : r->tel_seq_max) * LINDY_PERIOD_US + 1000000;
    /* up to one request per window of every cycle (simultaneous acquisition) */
    return lindy_run_roi_open(&r->roi, link, (r->tel_seq_max + 1) * LINDY_CYCLE_WINDOWS, t_max, sensor_w, sensor_h);
}

void lindy_run_rec_restart(lindy_run_rec_t *r)
{
    lindy_run_roi_restart(&r->roi);
    r->restarted = 1;
    r->tel_base_set = 0;
}

void lindy_run_rec_free(lindy_run_rec_t *r)
{
    free(r->gt);
    free(r->tel);
    free(r->gt_at);
    free(r->tel_at);
    free(r->gt_conflict);
    free(r->tel_conflict);
    lindy_run_roi_free(&r->roi);
    r->gt = NULL;
    r->tel = NULL;
    r->gt_at = r->tel_at = NULL;
    r->gt_conflict = r->tel_conflict = NULL;
    r->ngt = r->ntel = 0;
}

static int cmp_gt(const void *a, const void *b)
{
    const int64_t x = ((const lindy_ground_truth_t *)a)->seq, y = ((const lindy_ground_truth_t *)b)->seq;
    return (x > y) - (x < y);
}

static int cmp_tel(const void *a, const void *b)
{
    const int64_t x = ((const lindy_ctl_telemetry_t *)a)->seq, y = ((const lindy_ctl_telemetry_t *)b)->seq;
    return (x > y) - (x < y);
}

void lindy_run_rec_finish(lindy_run_rec_t *r, long ctl_cycles, long plant_periods)
{
    long m = 0;
    for (long i = 0; i < r->ntel; i++) {
        const int64_t q = r->tel[i].seq, own = r->tel_base_set && q >= r->tel_base ? q - r->tel_base : q;
        if (r->tel_conflict[q]) r->tel_conflicts++;
        else if (ctl_cycles >= 0 && own >= ctl_cycles && (!r->tel_base_set || q >= r->tel_base)) r->tel_beyond++;
        else r->tel[m++] = r->tel[i];
    }
    r->ntel = m;
    m = 0;
    for (long i = 0; i < r->ngt; i++) {
        const int64_t q = r->gt[i].seq;
        if (r->gt_conflict[q]) r->gt_conflicts++;
        else if (plant_periods >= 0 && q >= plant_periods) r->gt_beyond++;
        else r->gt[m++] = r->gt[i];
    }
    r->ngt = m;
    if (r->ngt) qsort(r->gt, (size_t)r->ngt, sizeof *r->gt, cmp_gt);
    if (r->ntel) qsort(r->tel, (size_t)r->ntel, sizeof *r->tel, cmp_tel);
    lindy_run_roi_finish(&r->roi);
}

/* The kept message of a conflict is refused at the end: counted with the others. */
static void sub_rejected(const lindy_lcm_sub_t *s, const char *channel, long beyond, long conflicts, lindy_json_counts_t *c)
{
    for (int i = LINDY_LCM_REJ_NONE + 1; i < LINDY_LCM_REJ_COUNT; i++)
        lindy_json_counts_add(c, channel, lindy_lcm_reject_name(i),
                              (long long)s->stats.rejected[i] + (i == LINDY_LCM_REJ_CONFLICT ? conflicts : 0));
    lindy_json_counts_add(c, channel, "beyond_record", beyond);
}

void lindy_run_rec_rejected(const lindy_run_rec_t *r, lindy_json_counts_t *c)
{
    sub_rejected(&r->gt_sub, LINDY_LCM_CH_GROUND_TRUTH, r->gt_beyond, r->gt_conflicts, c);
    sub_rejected(&r->tel_sub, LINDY_LCM_CH_CTL_TELEMETRY, r->tel_beyond, r->tel_conflicts, c);
    if (r->roi.req_at) lindy_run_roi_rejected(&r->roi, c);
}

/* Missing between the first and the last seq kept, conflicts' seqs (which came) aside. */
static long missing(int64_t first, int64_t last, long n, const uint8_t *conflict)
{
    long c = 0;
    for (int64_t q = first; q <= last; q++) c += conflict[q];
    return (long)(last - first + 1) - n - c;
}

long lindy_run_rec_lost_gt(const lindy_run_rec_t *r)
{
    return r->ngt > 0 ? missing(r->gt[0].seq, r->gt[r->ngt - 1].seq, r->ngt, r->gt_conflict) : 0;
}

/* After a restart, within each controller's segment: the cycles between the two were never run. */
long lindy_run_rec_lost_tel(const lindy_run_rec_t *r)
{
    if (r->ntel <= 0) return 0;
    if (!r->tel_base_set) return missing(r->tel[0].seq, r->tel[r->ntel - 1].seq, r->ntel, r->tel_conflict);
    long n1 = 0;
    while (n1 < r->ntel && r->tel[n1].seq < r->tel_base) n1++;
    const long lost1 = n1 > 0 ? missing(r->tel[0].seq, r->tel[n1 - 1].seq, n1, r->tel_conflict) : 0;
    const long lost2 = n1 < r->ntel ? missing(r->tel[n1].seq, r->tel[r->ntel - 1].seq, r->ntel - n1, r->tel_conflict) : 0;
    return lost1 + lost2;
}

static uint64_t fnv1a(uint64_t h, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) { h ^= p[i]; h *= 1099511628211ULL; }
    return h;
}

/* The next message of the merge: the earliest, at one instant in the order of the streams (the
 * bus first: the SYNC starts the period). */
enum { S_CAN, S_GT, S_TEL, S_REQ, S_FRM, S_COUNT };

static int64_t stream_time(const lindy_run_rec_t *r, const lindy_run_canlog_t *can, int s, const long *at)
{
    switch (s) {
    case S_CAN: return can && at[s] < can->n ? can->f[at[s]].t_us : INT64_MAX;
    case S_GT: return at[s] < r->ngt ? r->gt[at[s]].timestamp_us : INT64_MAX;
    case S_TEL: return at[s] < r->ntel ? r->tel[at[s]].timestamp_us : INT64_MAX;
    case S_REQ: return at[s] < r->roi.nreq ? r->roi.req[at[s]].timestamp_us : INT64_MAX;
    default: return at[s] < r->roi.nfrm ? r->roi.frm[at[s]].timestamp_us : INT64_MAX;
    }
}

int lindy_run_rec_write_log(const lindy_run_rec_t *r, const lindy_run_canlog_t *can, int64_t epoch_us, const char *path,
                            uint64_t *tel_hash)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "w");
    if (!log) { fprintf(stderr, "lindy-run: cannot create %s: %s\n", path, strerror(errno)); return -1; }
    static uint8_t buf[LINDY_LCM_SIZE_ROI_FRAME];
    static lindy_roi_frame_t frame;
    lindy_canbus_frame_t cf;
    long at[S_COUNT] = { 0 }, ev = 0;
    *tel_hash = 1469598103934665603ULL;
    for (;;) {
        int s = -1;
        int64_t t = INT64_MAX;
        for (int k = 0; k < S_COUNT; k++) {
            const int64_t tk = stream_time(r, can, k, at);
            if (tk < t) t = tk, s = k;
        }
        if (s < 0) break;
        lcm_eventlog_event_t e;
        memset(&e, 0, sizeof e);
        int n;
        e.timestamp = epoch_us + t;
        if (s == S_CAN) {
            lindy_run_canlog_msg(can, at[s], &cf);
            n = lindy_canbus_frame_t_encode(buf, 0, (int)sizeof buf, &cf);
            e.channel = (char *)LINDY_LCM_CH_CAN_FRAME;
        } else if (s == S_GT) {
            n = lindy_ground_truth_t_encode(buf, 0, (int)sizeof buf, &r->gt[at[s]]);
            e.channel = (char *)LINDY_LCM_CH_GROUND_TRUTH;
        } else if (s == S_TEL) {
            /* The hash leaves out the measured compute and wake times: they are the machine's, not the run's. */
            lindy_ctl_telemetry_t h = r->tel[at[s]];
            h.wake_late_us = h.core_us = h.edgefit_us = h.vvs_us = h.ctc_us = 0;
            h.deadline_missed = 0;
            n = lindy_ctl_telemetry_t_encode(buf, 0, (int)sizeof buf, &h);
            if (n > 0) *tel_hash = fnv1a(*tel_hash, buf, (size_t)n);
            n = lindy_ctl_telemetry_t_encode(buf, 0, (int)sizeof buf, &r->tel[at[s]]);
            e.channel = (char *)LINDY_LCM_CH_CTL_TELEMETRY;
        } else if (s == S_REQ) {
            n = lindy_roi_request_t_encode(buf, 0, (int)sizeof buf, &r->roi.req[at[s]]);
            e.channel = (char *)LINDY_LCM_CH_ROI_REQUEST;
        } else {
            lindy_run_roi_frame(&r->roi, at[s], &frame);
            n = lindy_roi_frame_t_encode(buf, 0, (int)sizeof buf, &frame);
            e.channel = (char *)LINDY_LCM_CH_ROI_FRAME;
        }
        at[s]++;
        if (n <= 0) continue;
        e.eventnum = ev++;
        e.channellen = (int32_t)strlen(e.channel);
        e.datalen = n;
        e.data = buf;
        if (lcm_eventlog_write_event(log, &e) != 0) { lcm_eventlog_destroy(log); return -1; }
    }
    lcm_eventlog_destroy(log);
    return 0;
}
