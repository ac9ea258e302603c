/* What lindy-ctl takes from LCM besides the camera's frames (those are the
 * driver's, hal/camera/roi_camera.h): the rig's signals (rig_io_t) and, in
 * lockstep, the plant's ground truth as its mark that a period is answered.
 * The group is open to any sender on the host, so every field of a message is
 * checked before any of it is used (lindy_lcm_set_check()); a refused message
 * is counted by reason and changes nothing. The plausible window of a seq is
 * the controller's own cycle count: the plant computes period k when SYNC k
 * starts it, so no genuine message of either channel is ahead of the cycle
 * that sent that SYNC. See ctl_app.h. */
#include "ctl_app.h"

#include <math.h>
#include <string.h>

/* Bounds of a genuine sample: a pose within 10 m and 100 rad, taken at most 1 s before its
 * message (the sensor's latency is at most 0.02 s, sim/plant_config.h). */
#define RIG_POSE_MAX 10.0
#define RIG_ANGLE_MAX 100.0
#define RIG_SAMPLE_AGE_MAX_US 1000000

static int all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* seq: newer than the last taken, not ahead of this cycle; the period's time. */
static lindy_lcm_reject_t seq_window(int64_t seq, int64_t ts_us, int64_t last, long k)
{
    if (seq < 0 || seq > (int64_t)k) return LINDY_LCM_REJ_SEQ;
    if (seq <= last) return LINDY_LCM_REJ_DUPLICATE;
    return ts_us == seq * LINDY_PERIOD_US ? LINDY_LCM_REJ_NONE : LINDY_LCM_REJ_TIMESTAMP;
}

static lindy_lcm_reject_t rig_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    const app_t *a = user;
    const lindy_rig_io_t *m = msg;
    const lindy_lcm_reject_t w = seq_window(m->seq, m->timestamp_us, a->rig_seq, a->cy.k);
    if (w != LINDY_LCM_REJ_NONE) return w;
    if ((m->ee_valid != 0 && m->ee_valid != 1) || m->nan_mask < 0 || m->nan_mask >= (1 << a->model.nleg))
        return LINDY_LCM_REJ_RANGE;
    if (!all_finite(m->ee_pose, LINDY_WIRE_POSE_DIM)) return LINDY_LCM_REJ_NONFINITE;
    if (!m->ee_valid) {
        /* no sample: its fields are the sender's zeros */
        for (int i = 0; i < LINDY_WIRE_POSE_DIM; i++)
            if (m->ee_pose[i] != 0) return LINDY_LCM_REJ_RANGE;
        return m->ee_t_us == 0 ? LINDY_LCM_REJ_NONE : LINDY_LCM_REJ_TIMESTAMP;
    }
    /* a sample is older than its message by the sensor's latency, never newer, and it never
     * goes back behind the last one accepted */
    if (m->ee_t_us < 0 || m->ee_t_us > m->timestamp_us || m->timestamp_us - m->ee_t_us > RIG_SAMPLE_AGE_MAX_US)
        return LINDY_LCM_REJ_TIMESTAMP;
    if (a->rig_seq >= 0 && a->rig.ee_valid && m->ee_t_us < a->rig.ee_t_us) return LINDY_LCM_REJ_TIMESTAMP;
    /* a four-axis robot turns about z_0 only: a pose with r_x or r_y is not its; a free
     * rotation's angle |r| is bounded as theta is */
    double x[LINDY_WIRE_X4_DIM];
    if (a->p->free_rotation) {
        const double *r = m->ee_pose + 3;
        memcpy(x, m->ee_pose, 3 * sizeof *x);
        x[3] = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    } else if (lindy_wire_to_x4(m->ee_pose, x)) {
        return LINDY_LCM_REJ_RANGE;
    }
    for (int i = 0; i < LINDY_WIRE_X4_DIM; i++)
        if (fabs(x[i]) > (i < 3 ? RIG_POSE_MAX : RIG_ANGLE_MAX)) return LINDY_LCM_REJ_RANGE;
    return LINDY_LCM_REJ_NONE;
}

static void on_rig(const lindy_lcm_sub_t *sub, void *user)
{
    app_t *a = user;
    a->rig = *(const lindy_rig_io_t *)sub->dst;
    a->rig_seq = a->rig.seq;
    a->rig_fresh = 1;
}

/* The truth's content is not read, but a message is the mark only when all of it is sound. */
static lindy_lcm_reject_t truth_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    const app_t *a = user;
    const lindy_ground_truth_t *g = msg;
    const lindy_lcm_reject_t w = seq_window(g->seq, g->timestamp_us, a->gt_seq, a->cy.k);
    if (w != LINDY_LCM_REJ_NONE) return w;
    const int np = LINDY_WIRE_POSE_DIM, nm = LINDY_WIRE_NUM_MOTORS;
    if (!all_finite(g->pose, np) || !all_finite(g->pose_vel, np) || !all_finite(g->pose_acc, np) || !all_finite(g->q, nm) ||
        !all_finite(g->qd, nm) || !all_finite(g->x_p, 3 * nm) || !all_finite(g->x_a, 3 * nm) || !all_finite(g->x_e, 3) ||
        !all_finite(g->tau_applied, nm) || !isfinite(g->loop_violation_m) || !isfinite(g->bus_load))
        return LINDY_LCM_REJ_NONFINITE;
    if (g->n_legs != a->model.nleg || g->loop_violation_m < 0 || g->rejected_inputs < 0 || g->bus_load < 0)
        return LINDY_LCM_REJ_RANGE;
    /* a four-axis robot's pose and its derivatives: r_x = r_y = 0 (hal/wire_pose.h); a free
     * rotation's rotation vector is at most pi long */
    double x[LINDY_WIRE_X4_DIM];
    if (a->p->free_rotation) {
        if (!lindy_wire_rot_ok(g->pose)) return LINDY_LCM_REJ_RANGE;
    } else if (lindy_wire_to_x4(g->pose, x) || lindy_wire_to_x4(g->pose_vel, x) || lindy_wire_to_x4(g->pose_acc, x)) {
        return LINDY_LCM_REJ_RANGE;
    }
    return LINDY_LCM_REJ_NONE;
}

static void on_truth(const lindy_lcm_sub_t *sub, void *user)
{
    app_t *a = user;
    a->gt_seq = ((const lindy_ground_truth_t *)sub->dst)->seq;
}

int lindy_ctl_rx_subscribe(app_t *a)
{
    a->gt_seq = -1;
    a->rig_seq = -1;
    if (!a->o.realtime && (lindy_lcm_subscribe_ground_truth(&a->link, &a->gt_sub, NULL, &a->gt, on_truth, a) != LINDY_LCM_OK ||
                           lindy_lcm_set_check(&a->gt_sub, truth_check) != LINDY_LCM_OK))
        return lindy_ctl_fail(a, "LCM", "cannot subscribe to the ground truth");
    if (lindy_lcm_subscribe_rig_io(&a->link, &a->rig_sub, NULL, &a->rig_msg, on_rig, a) != LINDY_LCM_OK ||
        lindy_lcm_set_check(&a->rig_sub, rig_check) != LINDY_LCM_OK)
        return lindy_ctl_fail(a, "LCM", "cannot subscribe to the rig's signals");
    return 0;
}

long lindy_ctl_rx_refused(const app_t *a, int channel)
{
    switch (channel) {
    case LINDY_CTL_RX_FRAME:
        return lindy_roicam_refused(&a->vis.drv.stats) + (long)a->vis.link.sub.stats.rejected[LINDY_LCM_REJ_DECODE];
    case LINDY_CTL_RX_RIG: return (long)lindy_lcm_rejected_total(&a->rig_sub.stats);
    case LINDY_CTL_RX_TRUTH: return (long)lindy_lcm_rejected_total(&a->gt_sub.stats);
    default: return 0;
    }
}

/* {"reason": count, ...} of the frames: the link's decode errors, then the driver's refusals. */
static void frame_rejected_json(const app_t *a, FILE *f)
{
    const lindy_roicam_stats_t *c = &a->vis.drv.stats;
    const struct { const char *name; long n; } r[] = {
        { "decode", (long)a->vis.link.sub.stats.rejected[LINDY_LCM_REJ_DECODE] },
        { "malformed", c->malformed }, { "unknown", c->unknown }, { "duplicate", c->duplicate },
        { "stale", c->stale }, { "mismatch", c->mismatch },
    };
    int first = 1;
    fputc('{', f);
    for (size_t i = 0; i < sizeof r / sizeof r[0]; i++)
        if (r[i].n > 0) fprintf(f, "%s\"%s\": %ld", first ? "" : ", ", r[i].name, r[i].n), first = 0;
    fputc('}', f);
}

/* {"reason": count, ...} of the CAN frames: the bus layer's malformed datagrams and kernel
 * overflows, then the master's refusals by reason (hal/canopen/co_master.h). */
static void can_rejected_json(const app_t *a, FILE *f)
{
    lindy_can_stats_t cs;
    memset(&cs, 0, sizeof cs);
    if (a->drv.can) lindy_can_stats(a->drv.can, &cs);
    int first = 1;
    fputc('{', f);
    const struct { const char *name; unsigned long long n; } bus[] = {
        { "bad_size", (unsigned long long)cs.rx_bad_size }, { "bad_header", (unsigned long long)cs.rx_bad_header },
        { "bad_frame", (unsigned long long)cs.rx_bad_frame }, { "overflow", (unsigned long long)cs.rx_overflow },
    };
    for (size_t i = 0; i < sizeof bus / sizeof bus[0]; i++)
        if (bus[i].n > 0) fprintf(f, "%s\"%s\": %llu", first ? "" : ", ", bus[i].name, bus[i].n), first = 0;
    for (int r = 0; r < LINDY_CO_REJ_REASONS; r++)
        if (a->drv.m.stat.rx_bad[r] > 0)
            fprintf(f, "%s\"%s\": %u", first ? "" : ", ", lindy_co_rx_reason_name((lindy_co_rx_reason_t)r), a->drv.m.stat.rx_bad[r]),
                first = 0;
    fputc('}', f);
}

void lindy_ctl_rx_rejected_json(const app_t *a, FILE *f)
{
    char rig[256], gt[256];
    if (lindy_lcm_rejected_json(&a->rig_sub.stats, rig, sizeof rig) < 0) snprintf(rig, sizeof rig, "{}");
    if (lindy_lcm_rejected_json(&a->gt_sub.stats, gt, sizeof gt) < 0) snprintf(gt, sizeof gt, "{}");
    fprintf(f, "{\"%s\": ", LINDY_LCM_CH_ROI_FRAME);
    frame_rejected_json(a, f);
    fprintf(f, ", \"%s\": %s", LINDY_LCM_CH_RIG_IO, rig);
    if (!a->o.realtime) fprintf(f, ", \"%s\": %s", LINDY_LCM_CH_GROUND_TRUTH, gt);
    fputs(", \"CAN\": ", f);
    can_rejected_json(a, f);
    fputc('}', f);
}
