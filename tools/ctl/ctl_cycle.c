/* One 2 ms cycle of lindy-ctl (DESIGN 1) and its fault records; see ctl_app.h. */
#define _GNU_SOURCE
#include "ctl_app.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kin/pose_se3.h"

int lindy_ctl_fail(app_t *a, const char *what, const char *why)
{
    snprintf(a->err, sizeof a->err, "%.200s: %.300s", what, why);
    return -1;
}

double lindy_ctl_now_us(void) { return 1e-3 * (double)lindy_clock_mono_ns(); }

//---------------------------------------------------------------- faults

void lindy_ctl_record_fault(app_t *a, const char *kind, const char *cause, int64_t t_us)
{
    if (a->nfaults >= MAX_FAULTS) return;
    fault_rec_t *f = &a->faults[a->nfaults++];
    snprintf(f->kind, sizeof f->kind, "%s", kind);
    snprintf(f->cause, sizeof f->cause, "%s", cause);
    f->t_s = 1e-6 * (double)t_us;
    f->reaction_ms = -1;
    f->cycle = a->cy.k;
    fprintf(stderr, "lindy-ctl: t %.3f s, cycle %ld: fault %s: %s\n", f->t_s, f->cycle, kind, cause);
}

/* The master's events: runtime faults go to the supervisor; all are recorded. */
int lindy_ctl_drive_events(app_t *a, int64_t t_us, int *node)
{
    lindy_co_event_t ev;
    int fault = 0;
    while (lindy_co_master_event_pop(&a->drv.m, &ev) == 1) {
        if (ev.kind == LINDY_CO_FAULT_STALE_TPDO && a->cy.sm.state == LINDY_SM_INIT && ev.node < a->drv.m.n) {
            /* While the power stages are being enabled no drive produces torque: late answers
             * (a stalled host) are counted, not a stop. The node's flag is cleared so that it
             * fires again if the silence lasts into READY; a dead bus ends INIT by the boot
             * timeout. */
            a->stale_idle++;
            a->drv.m.node[ev.node].faults &= ~(1u << LINDY_CO_FAULT_STALE_TPDO);
            continue;
        }
        char cause[96];
        snprintf(cause, sizeof cause, "%s on node %u (code 0x%x)", lindy_co_fault_name(ev.kind), ev.node_id, ev.code);
        lindy_ctl_record_fault(a, "drive", cause, t_us);
        if (!fault) *node = ev.node_id;
        fault = 1;
    }
    return fault;
}

//---------------------------------------------------------------- one cycle

int64_t lindy_ctl_sim_us(long k) { return (int64_t)k * LINDY_PERIOD_US; }

/* The supervisor's latched cause in words, with what its detail means. */
static void describe_cause(const lindy_sm_t *sm, char *out, size_t outsz)
{
    const int d = sm->fault.detail;
    switch (sm->fault.cause) {
    case LINDY_CAUSE_DEADLINE:
        snprintf(out, outsz, "set-point held %d ms, as long as the drives' RPDO timer (%d ms): a stalled cycle", d,
                 LINDY_CTL_RPDO_TIMEOUT_MS);
        break;
    case LINDY_CAUSE_LATENESS:
        snprintf(out, outsz, "sustained lateness: %d late cycles, extra delay %.1f ms beyond %.1f ms a cycle", d,
                 1e-3 * (double)sm->late_level_us, 1e3 * (double)sm->o.lateness_allow_s);
        break;
    case LINDY_CAUSE_CAMERA: snprintf(out, outsz, "no usable frame for %d cycles, encoder-only too long", d); break;
    case LINDY_CAUSE_TORQUE: snprintf(out, outsz, "measured torque of motor %d over its limit", d); break;
    default: snprintf(out, outsz, "%s (detail %d)", lindy_sm_cause_name(sm->fault.cause), d); break;
    }
}

typedef struct {
    lindy_real_t q[LINDY_NQ_MAX], qd[LINDY_NQ_MAX], tau[LINDY_NQ_MAX];
    int stale_mask, all_seen, enabled, off, fault, node;
} drive_read_t;

static void read_drives(app_t *a, int64_t t_us, drive_read_t *r)
{
    memset(r, 0, sizeof *r);
    r->all_seen = r->enabled = r->off = 1;
    for (int i = 0; i < a->model.nleg; i++) {
        const lindy_co_node_t *n = lindy_co_master_node(&a->drv.m, i);
        r->q[i] = (lindy_real_t)n->q_rad;
        r->qd[i] = (lindy_real_t)n->qd_radps;
        r->tau[i] = (lindy_real_t)n->tau_nm;
        if (n->tpdo1_stale) r->stale_mask |= 1 << i;
        r->all_seen &= n->tpdo1_seen != 0;
        r->enabled &= n->state == LINDY_CO_402_OPERATION_ENABLED;
        /* Torque is off in every state but the three with the power stage on. A node that has
         * not been heard for longer than the RPDO event timer the master wrote into it
         * (0x1400:05) has, by that timer, stopped itself: a cut bus still ends torque-free. */
        const int powered = n->state == LINDY_CO_402_OPERATION_ENABLED || n->state == LINDY_CO_402_SWITCHED_ON ||
                            n->state == LINDY_CO_402_QUICK_STOP_ACTIVE;
        const int64_t unheard_us = (int64_t)n->tpdo1_missed * LINDY_PERIOD_US;
        const int silent = (n->faults & (1u << LINDY_CO_FAULT_HEARTBEAT_LOST)) != 0 ||
                           (n->rpdo_timer_set && unheard_us >= (int64_t)a->drv.m.opts.rpdo_timeout_ms * 1000 + 2 * LINDY_PERIOD_US);
        r->off &= !powered || silent;
    }
    /* recorded at the cycle's time (the plant's), as every other fault: the master's clock runs
     * ahead of it by the boot */
    r->fault = lindy_ctl_drive_events(a, t_us - a->t_nmt_us, &r->node);
}

/* An X4 of the cycle on the wire (hal/wire_pose.h). */
static void wire_x4(const lindy_real_t x[4], double w[LINDY_WIRE_POSE_DIM])
{
    double d[LINDY_WIRE_X4_DIM];
    for (int i = 0; i < LINDY_WIRE_X4_DIM; i++) d[i] = (double)x[i];
    lindy_wire_from_x4(d, w);
}

#if LINDY_WITH_FREE_ROTATION
/* A free rotation's pose [E, R] on the wire as [E, log R] (hal/wire_pose.h). */
static void wire_se3(const lindy_real_t e[3], const lindy_real_t rot[9], double w[LINDY_WIRE_POSE_DIM])
{
    static const lindy_real_t eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    lindy_real_t r[3];
    lindy_se3_rot_log(rot, eye, r);
    for (int i = 0; i < 3; i++) w[i] = (double)e[i], w[3 + i] = (double)r[i];
}

/* The telemetry's poses of a free rotation: reference and estimate at t_us, on the wire. */
static void publish_se3(const app_t *a, int64_t t_us, lindy_sm_action_t act, lindy_ctl_telemetry_t *t)
{
    lindy_se3_motion_t ref, est;
    lindy_cycle_se3_reference(&a->cm, &a->cy, act, t_us, &ref);
    lindy_cycle_se3_estimate(&a->cy, t_us, &est);
    wire_se3(ref.e, ref.rot, t->pose_ref);
    wire_se3(est.e, est.rot, t->pose_est);
    for (int i = 0; i < 6; i++) {
        t->vel_ref[i] = (double)ref.twist[i];
        t->vel_est[i] = (double)est.twist[i];
        t->pose_acc[i] = (double)a->cy.se3.acc[i];
    }
    double d2 = 0;
    for (int i = 0; i < 3; i++) d2 += (double)((ref.e[i] - est.e[i]) * (ref.e[i] - est.e[i]));
    t->track_err_m = sqrt(d2);
    t->track_err_rad = (double)lindy_se3_rot_dist(ref.rot, est.rot);
    /* the VVS step's residual, normalized image units, in pixels of the focal length */
    t->roi_resid_px = (float)((double)a->cy.se3.vvs.resid * (double)a->cam.p.fx);
}
#endif

/* The rig's signals for this cycle: the end-effector sample (space = ee) and the fault-injection
 * line, whose mask acts on one cycle per message (in lockstep the message of this period). */
static void rig_inputs(app_t *a, lindy_cycle_in_t *in)
{
    if (a->rig_seq < 0) return;
    if (a->cfg.space == LINDY_SPACE_EE && a->rig.ee_valid) {
        in->ee_valid = 1;
        in->ee_t_us = a->rig.ee_t_us;
        double x[LINDY_WIRE_X4_DIM];
        (void)lindy_wire_to_x4(a->rig.ee_pose, x); /* rig_check() refused a pose it fails on */
        for (int i = 0; i < 4; i++) in->ee_pose[i] = (lindy_real_t)x[i];
    }
    if (a->rig_fresh) in->nan_mask = a->rig.nan_mask;
    a->rig_fresh = 0;
}

/* Telemetry holds the reference and the estimate at the cycle instant t_us, the instant of
 * the plant's ground truth of the same period (the control law uses both a lead later). */
static void publish(app_t *a, long k, int64_t t_us, const lindy_cycle_out_t *o, const drive_read_t *d, float wake_us,
                    int missed, int64_t frame_seq, long frame_cycle)
{
    const lindy_cycle_t *cy = &a->cy;
    lindy_ctc_ref_t ref;
    lindy_ctc_meas_t now = o->meas;
    if (!a->p->free_rotation) {
        lindy_cycle_reference(&a->cm, cy, o->act, t_us, &ref);
        if (cy->started) lindy_obs_predict(&cy->obs, t_us, cy->pose_acc, now.x, now.xd);
    }
    lindy_ctl_telemetry_t *t = &a->tel;
    memset(t, 0, sizeof *t);
    t->timestamp_us = t_us;
    t->seq = k;
    t->state = (int8_t)cy->sm.state;
    t->action = (int8_t)o->act;
    t->fault_cause = (int8_t)cy->sm.fault.cause;
    t->degraded = (int8_t)cy->sm.degraded;
    t->space = (int8_t)a->cfg.space;
    for (int i = 0; i < a->model.nleg; i++) {
        t->q[i] = o->q[i];
        t->tau_cmd[i] = o->tau[i];
        t->tau_meas[i] = d->tau[i];
        if (o->law.saturated[i]) t->saturated |= (int8_t)(1 << i);
    }
    t->stale = (int8_t)d->stale_mask;
#if LINDY_WITH_FREE_ROTATION
    if (a->p->free_rotation) {
        publish_se3(a, t_us, o->act, t);
    } else
#endif
    {
        wire_x4(ref.x, t->pose_ref);
        wire_x4(ref.xd, t->vel_ref);
        wire_x4(now.x, t->pose_est);
        wire_x4(now.xd, t->vel_est);
        wire_x4(cy->pose_acc, t->pose_acc);
        const double dx = ref.x[0] - now.x[0], dy = ref.x[1] - now.x[1], dz = ref.x[2] - now.x[2];
        t->track_err_m = sqrt(dx * dx + dy * dy + dz * dz);
        t->track_err_rad = fabs((double)(ref.x[3] - now.x[3]));
        t->roi_resid_px = (float)cy->obs.stats.resid_px;
    }
    t->roi_leg = -1;
    t->roi_pred_err_px = -1;
    t->wake_late_us = wake_us;
    t->edgefit_us = (float)o->stage_us[0];
    t->vvs_us = (float)o->stage_us[1];
    t->ctc_us = (float)o->stage_us[2];
    t->core_us = t->edgefit_us + t->vvs_us + t->ctc_us;
    t->deadline_missed = (int8_t)missed;
    for (int i = 0; i < a->model.nleg; i++) t->qd[i] = d->qd[i];
    t->roi_frame_seq = frame_seq;
    t->roi_frame_cycle = frame_seq > 0 ? frame_cycle : -1;
    t->all_seen = (int8_t)d->all_seen;
    if (o->frame_fitted) {
        t->roi_leg = (int8_t)o->frame_leg;
        t->roi_sides = (int8_t)o->frame_sides;
        t->roi_frames = (int8_t)o->frame_fitted;
        t->roi_lost = (int8_t)o->frame_lost;
        t->roi_pred_err_px = (float)o->frame_pred_err_px;
    }
    lindy_lcm_publish_ctl_telemetry(&a->link, NULL, t);
}

/* Milliseconds left until by_us after this cycle's SYNC went out (at least 0). The answers are
 * due relative to the SYNC, not to the deadline: a cycle that woke late still gives the
 * drives and the camera their whole time. */
static double budget_ms(const app_t *a, int64_t by_us)
{
    const int64_t left = a->t_sync_ns + by_us * 1000 - lindy_clock_mono_ns();
    return left > 0 ? 1e-6 * (double)left : 0.0;
}

static int all_tpdo2_seen(const lindy_co_master_t *m)
{
    for (int i = 0; i < m->n; i++)
        if (m->node[i].tpdo2_every > 0 && !m->node[i].tpdo2_seen) return 0;
    return 1;
}

/* Short waits: the plant has not answered the last cycle, or a signal asks for the stop. */
static int hurried(const app_t *a) { return a->plant_silent > 0 || *a->stop; }

/* Lockstep: the TPDOs of SYNC k, until all have come or the plant has published period k's
 * truth (sent after them), bounded by the long wait. Two transports do not keep their order
 * (SocketCAN's vcan delivers from a softirq, as the loopback UDP does), so after the truth
 * the missing frames get a grace of LOCKSTEP_GRACE_MS: only what is still missing then was
 * dropped. */
static int lockstep_receive(app_t *a, int64_t t_m, long k)
{
    const unsigned what = LINDY_CO_RX_TPDO1 | LINDY_CO_RX_TPDO2;
    const double start = lindy_ctl_now_us();
    a->vis.link.now_us = lindy_ctl_sim_us(k);
    for (;;) {
        if (lindy_ctl_drives_receive(&a->drv, t_m, what, 1)) return 0;
        if (lindy_lcm_handle(&a->link, 0) < 0) return -1;
        if (a->gt_seq >= k) {
            lindy_ctl_drives_receive(&a->drv, t_m, what, LOCKSTEP_GRACE_MS);
            return 0;
        }
        /* asked afresh: a signal during the long wait cuts it short */
        if (lindy_ctl_now_us() - start > 1e3 * (hurried(a) ? LOCKSTEP_SHORT_WAIT_MS : LOCKSTEP_WAIT_MS)) return 0;
    }
}

/* Lockstep: whether the plant answered cycle k (its TPDOs or its truth of period k), and the
 * end of the run when it has not for PLANT_SILENT_CYCLES in a row. */
static void plant_answered(app_t *a, long k, const drive_read_t *d, int64_t t_us)
{
    const int answered = a->gt_seq >= k || d->stale_mask != (1 << a->model.nleg) - 1;
    a->plant_silent = answered ? 0 : a->plant_silent + 1;
    if (a->plant_silent < PLANT_SILENT_CYCLES || a->plant_gone) return;
    a->plant_gone = 1;
    char cause[96];
    snprintf(cause, sizeof cause, "no answer from the plant (TPDOs, ground truth) for %d cycles: lindy-plant gone",
             a->plant_silent);
    lindy_ctl_record_fault(a, "plant", cause, t_us);
    lindy_sm_raise(&a->cy.sm, LINDY_CAUSE_DRIVE, 0, t_us);
}

/* What the cycle rode through (ctl_events.h): states of this cycle, refusals since the last. */
static void note_events(app_t *a, int64_t t_us, const drive_read_t *d, int frame_missed)
{
    lindy_ctl_events_t *e = &a->ev;
    if (a->cy.sm.degraded) lindy_ctl_events_note(e, LINDY_CTL_EV_DEGRADED, t_us, 1);
    if (d->stale_mask) lindy_ctl_events_note(e, LINDY_CTL_EV_STALE_TPDO, t_us, 1);
    if (frame_missed) lindy_ctl_events_note(e, LINDY_CTL_EV_FRAME_MISSED, t_us, 1);
    static const int kind[3] = { LINDY_CTL_EV_FRAME_REFUSED, LINDY_CTL_EV_RIG_REJECTED, LINDY_CTL_EV_TRUTH_REJECTED };
    for (int c = 0; c < 3; c++) {
        const long n = lindy_ctl_rx_refused(a, c);
        lindy_ctl_events_note(e, kind[c], t_us, n - a->refused_seen[c]);
        a->refused_seen[c] = n;
    }
    const long ce = a->vis.drv.stats.camera_error;
    lindy_ctl_events_note(e, LINDY_CTL_EV_CAMERA_ERROR, t_us, ce - a->camera_errors_seen);
    a->camera_errors_seen = ce;
}

int lindy_ctl_cycle(app_t *a)
{
    lindy_cycle_t *cy = &a->cy;
    const long k = cy->k;
    float wake_us = 0;
    int64_t t_sim = lindy_ctl_sim_us(k), t_m = a->t_nmt_us + lindy_ctl_sim_us(k);
    /* The plant computes a period per SYNC in both modes, so plant time is the SYNC count;
     * in real time the absolute timer paces the SYNCs. */
    if (a->o.realtime) wake_us = (float)(1e-3 * (double)lindy_clock_wait_cycle(&a->clk, k));
    lindy_co_master_t *m = &a->drv.m;
    a->t_sync_prev_ns = a->t_sync_ns;
    a->t_sync_ns = lindy_clock_mono_ns();
    if (lindy_co_master_cycle_begin(m, t_m) < 0) return lindy_ctl_fail(a, "drives", "cycle refused");
    lindy_ctl_drives_flush(&a->drv);
    /* Real time: the answers are due within the cycle; the plant computes its period when the
     * SYNC arrives, like a drive that answers it, so they come well before the deadline. */
    if (a->o.realtime) {
        lindy_ctl_drives_receive(&a->drv, t_m, LINDY_CO_RX_TPDO1 | LINDY_CO_RX_TPDO2, budget_ms(a, REALTIME_TPDO_BY_US));
    } else if (lockstep_receive(a, t_m, k) < 0) {
        return lindy_ctl_fail(a, "LCM receive", "failed");
    }
    if (!a->o.realtime && m->phase >= LINDY_CO_PHASE_ENABLE && !all_tpdo2_seen(m)) {
        /* Until a drive's first TPDO2 the master cannot know on which SYNC it comes, so it
         * does not wait for it; in lockstep a short window keeps that first frame in the
         * cycle it answers, whatever the machine's load. */
        lindy_ctl_drives_receive(&a->drv, t_m, 0, LOCKSTEP_FIRST_TPDO2_MS);
    }
    lindy_co_master_cycle_end(m, t_m);
    if (a->o.realtime) {
        const double answer_us = 1e-3 * (double)(lindy_clock_mono_ns() - a->t_sync_ns);
        if (answer_us > a->answer_us_max) a->answer_us_max = answer_us;
    }
    drive_read_t d;
    read_drives(a, t_m, &d);
    if (d.stale_mask) a->stale_cycles++;
    if (!a->o.realtime) plant_answered(a, k, &d, t_sim);
    /* the frame requested for this cycle */
    lindy_cycle_in_t in;
    memset(&in, 0, sizeof in);
    int frame_missed = 0;
    if (lindy_ctl_vision_pending(&a->vis, k) > 0) {
        const int got = lindy_ctl_vision_wait(&a->vis, k, t_sim,
                                              a->o.realtime                          ? budget_ms(a, REALTIME_FRAME_BY_US)
                                              : a->frame_misses >= 2 || hurried(a) ? LOCKSTEP_SHORT_WAIT_MS
                                                                                     : LOCKSTEP_FRAME_WAIT_MS);
        if (got < 0) return lindy_ctl_fail(a, "camera", a->vis.err);
        a->frame_misses = got > 0 ? 0 : a->frame_misses + 1;
        frame_missed = got == 0;
    }
    int64_t frame_seq = 0;
    long frame_cycle = -1;
    if (lindy_ctl_vision_take(&a->vis, &in, &frame_seq, &frame_cycle) > 0 && frame_cycle == k)
        a->frame_misses = 0, frame_missed = 0; /* it came before its wait */
    in.t_us = t_sim;
    memcpy(in.q, d.q, sizeof in.q);
    memcpy(in.qd, d.qd, sizeof in.qd);
    memcpy(in.tau_nm, d.tau, sizeof in.tau_nm);
    in.stale_mask = d.stale_mask;
    in.all_seen = d.all_seen;
    in.drives_enabled = d.enabled;
    in.drives_off = d.off;
    in.drive_fault = d.fault;
    in.drive_node = d.node;
    /* How long the drives applied the last set-point (SYNC to SYNC), and how old it is when
     * this cycle's goes out (the law takes some 10 us more). In lockstep the plant computes one
     * period per SYNC, so both are one period whatever the wall clock did. */
    if (!a->o.realtime) {
        in.sync_gap_us = in.setpoint_age_us = LINDY_PERIOD_US;
    } else {
        if (a->t_sync_prev_ns > 0) in.sync_gap_us = (a->t_sync_ns - a->t_sync_prev_ns) / 1000;
        if (a->t_rpdo_ns > 0) in.setpoint_age_us = (lindy_clock_mono_ns() - a->t_rpdo_ns) / 1000;
    }
    rig_inputs(a, &in);
    const long late_before = cy->sm.late_cycles;
    lindy_cycle_out_t o;
    if (a->pil.active) {
        /* PIL: the target's step drives the robot, cy steps beside it as its shadow */
        if (lindy_pil_step(&a->pil, &a->cm, cy, &in, &o) == LINDY_PIL_FAILED)
            lindy_ctl_record_fault(a, "pil", a->pil.err, t_sim);
    } else {
        lindy_cycle_step(&a->cm, cy, &in, &o);
    }
    if (o.law_rc != LINDY_OK) a->ctc_errors++;
    if (a->cm.pest.on && (cy->sm.state == LINDY_SM_READY || cy->sm.state == LINDY_SM_RUN) && a->pest_n < LINDY_CTL_PEST_LOG) {
        a->pest_t[a->pest_n] = (float)(1e-6 * (double)t_sim);
        a->pest_mass[a->pest_n++] = (float)cy->pest.est.theta[0];
    }
    if (o.obs_rc != LINDY_OK) a->obs_errors++;
    if (cy->sm.late_cycles > late_before) {
        /* a late cycle is reported in every state; it can stop the robot only while the drives
         * produce torque (READY, RUN) */
        const lindy_sm_state_t b = o.state_before;
        if (b == LINDY_SM_READY || b == LINDY_SM_RUN || b == LINDY_SM_STOPPING) a->late_torque++;
        else a->late_idle++;
    }
    const lindy_sm_state_t sup = o.state_supervised;
    if (sup != o.state_before && cy->sm.fault.cause != LINDY_CAUSE_NONE && o.state_before != LINDY_SM_STOPPING &&
        (sup == LINDY_SM_STOPPING || sup == LINDY_SM_SAFE) && cy->sm.fault.cause != LINDY_CAUSE_DRIVE) {
        char cause[96];
        describe_cause(&cy->sm, cause, sizeof cause);
        lindy_ctl_record_fault(a, lindy_sm_cause_name(cy->sm.fault.cause), cause, t_sim);
    }
    if (o.nan_first) lindy_ctl_record_fault(a, "nonfinite", "NaN in the control law's torque", t_sim);
    if (o.act == LINDY_ACT_TORQUE_OFF && !a->shutdown_sent) {
        lindy_co_master_shutdown(m, t_m, LINDY_CO_SHUTDOWN_DISABLE);
        a->shutdown_sent = 1;
    }
    for (int i = 0; i < a->model.nleg; i++) lindy_co_master_set_torque(m, i, (double)o.tau[i]);
    lindy_co_master_cycle_send(m, t_m);
    lindy_ctl_drives_flush(&a->drv);
    a->t_rpdo_ns = lindy_clock_mono_ns();
    /* The window of the leg two cycles ahead, exposed from that period's start (thesis
     * 3.48-3.49). Two, not one: the plant takes LCM requests when its period starts, and the
     * request of this cycle has no ordering against the SYNC that starts the next period, so
     * a lead of one period would make the exposure depend on which came first. */
    for (int w = 0; w < o.roi_request; w++)
        if (lindy_ctl_vision_request(&a->vis, k + 2, w, t_sim, o.roi_start_us, o.roi[w].x, o.roi[w].y, o.roi[w].w,
                                     o.roi[w].h) < 0)
            return lindy_ctl_fail(a, "camera", a->vis.err);
    const int missed = a->o.realtime && (lindy_clock_mono_ns() - lindy_clock_deadline_ns(&a->clk, k)) > LINDY_PERIOD_US * 1000LL;
    if (missed) a->deadline_misses++;
    publish(a, k, t_sim, &o, &d, wake_us, missed, frame_seq, frame_cycle);
    if (cy->sm.state == LINDY_SM_RUN) {
        a->run_cycles++;
        if (o.act == LINDY_ACT_TRACK && o.law_rc == LINDY_OK && o.meas.edge_legs) {
            a->edges_measured++;
            a->edge_legs_measured += __builtin_popcount((unsigned)o.meas.edge_legs);
        }
    }
    note_events(a, t_sim, &d, frame_missed);
    return 0;
}
