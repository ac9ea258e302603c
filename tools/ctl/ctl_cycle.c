/* One 2 ms cycle of lindy-ctl (DESIGN 1) and its fault records; see ctl_app.h. */
#define _GNU_SOURCE
#include "ctl_app.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    f->cycle = a->k;
    fprintf(stderr, "lindy-ctl: t %.3f s, cycle %ld: fault %s: %s\n", f->t_s, f->cycle, kind, cause);
}

/* The master's events: runtime faults go to the supervisor; all are recorded. */
int lindy_ctl_drive_events(app_t *a, int64_t t_us, int *node)
{
    lindy_co_event_t ev;
    int fault = 0;
    while (lindy_co_master_event_pop(&a->drv.m, &ev) == 1) {
        if (ev.kind == LINDY_CO_FAULT_STALE_TPDO && a->sm.state == LINDY_SM_INIT && ev.node < a->drv.m.n) {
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

int64_t lindy_ctl_sim_us(long k) { return (int64_t)k * PERIOD_US; }

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform_pm1(uint64_t *s) { return 2.0 * ((double)(splitmix(s) >> 11) * (1.0 / 9007199254740992.0)) - 1.0; }

/* The reference at t_us (cycle time) for the action of this cycle. */
static void reference(app_t *a, lindy_sm_action_t act, int64_t t_us, lindy_ctc_ref_t *ref)
{
    memset(ref, 0, sizeof *ref);
    if (act == LINDY_ACT_BRAKE) {
        memcpy(ref->x, a->sm.frozen_pose, sizeof ref->x);
        return;
    }
    if (act == LINDY_ACT_TRACK) {
        lindy_traj_eval(&a->traj, (lindy_real_t)(1e-6 * (double)(t_us - a->t_run_us)), ref->x, ref->xd, ref->xdd);
        return;
    }
    if (a->finished || a->t_ready_us < 0) {
        memcpy(ref->x, a->finished ? a->end_pose : a->start_pose, sizeof ref->x);
        return;
    }
    /* READY before the run: from where the robot was enabled to the trajectory's start,
     * a cosine blend over approach_s (3.48's reference must start where the robot is) */
    const double tau = 1e-6 * (double)(t_us - a->t_ready_us) / a->approach_s;
    const double c = tau >= 1 ? 1.0 : tau <= 0 ? 0.0 : 0.5 * (1.0 - cos(M_PI * tau));
    const double w = M_PI / a->approach_s;
    const double cd = tau > 0 && tau < 1 ? 0.5 * w * sin(M_PI * tau) : 0.0;
    const double cdd = tau > 0 && tau < 1 ? 0.5 * w * w * cos(M_PI * tau) : 0.0;
    for (int i = 0; i < 4; i++) {
        const double dp = (double)(a->start_pose[i] - a->ready_pose[i]);
        ref->x[i] = (lindy_real_t)((double)a->ready_pose[i] + c * dp);
        ref->xd[i] = (lindy_real_t)(cd * dp);
        ref->xdd[i] = (lindy_real_t)(cdd * dp);
    }
}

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

static int nonfinite4(const lindy_real_t *v)
{
    for (int i = 0; i < 4; i++)
        if (!isfinite(v[i])) return 1;
    return 0;
}

typedef struct {
    lindy_real_t q[NQ], qd[NQ], tau[NQ];
    int stale_mask, all_seen, enabled, off, fault, node;
} drive_read_t;

static void read_drives(app_t *a, int64_t t_us, drive_read_t *r)
{
    memset(r, 0, sizeof *r);
    r->all_seen = r->enabled = r->off = 1;
    for (int i = 0; i < NQ; i++) {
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
        const int64_t unheard_us = (int64_t)n->tpdo1_missed * PERIOD_US;
        const int silent = (n->faults & (1u << LINDY_CO_FAULT_HEARTBEAT_LOST)) != 0 ||
                           (n->rpdo_timer_set && unheard_us >= (int64_t)a->drv.m.opts.rpdo_timeout_ms * 1000 + 2 * PERIOD_US);
        r->off &= !powered || silent;
    }
    r->fault = lindy_ctl_drive_events(a, t_us, &r->node);
    /* A stale node's position is the previous SYNC's: carried forward one period with its last
     * rate (at 4 G about 80 um of pose, where the held value would be millimetres), for the
     * joint law's differences; the observer does not fuse it (observe()). */
    for (int i = 0; i < NQ && a->have_q_prev >= 2; i++)
        if (r->stale_mask & (1 << i)) r->q[i] = 2 * a->q_prev[i] - a->q_prev2[i];
}

/* Observer: start from the encoders, then one update per frame (with the encoders when fused).
 * The update takes the state from its last instant (the previous frame's exposure mid-time,
 * t_k-1 + 250 us) to this frame's (t_k + 250 us). Over that interval the drives applied the
 * torque of cycle k - 2 (latched at SYNC k - 1, lagged 0.2 ms), so its commanded acceleration,
 * not the newest one, is the prior. The newest command acts a period later:
 * taken as the prior it leads the truth by 2 ms, a bias of 2 ms times the jerk that the filter
 * turns into a lag of the estimate (on a circle the jerk is opposite to the velocity), which
 * a lead of 4.5 ms tuned on the thesis circle used to absorb and other motions did not. */
static void observe(app_t *a, const drive_read_t *d, int64_t t_sim, int degraded, double *vvs_us)
{
    *vvs_us = 0;
    if (!a->started) {
        if (!d->all_seen) return;
        if (lindy_obs_start(&a->obs, t_sim, d->q, NULL, a->start_pose) == LINDY_OK) a->started = 1;
        return;
    }
    lindy_ctl_frame_t *f = &a->vis.last;
    if (f->valid) {
        f->valid = 0;
        if (lindy_obs_push(&a->obs, f->pred.leg, f->pred.rod, f->t_mid_us, &f->fit) == LINDY_OK) {
            /* encoder rows only from the TPDOs of this SYNC: a held position is the last period's */
            const int fuse = a->cfg.base.obs.fusion && d->stale_mask == 0;
            const lindy_obs_input_t in = { fuse ? d->q : NULL, t_sim, a->pose_acc_acting };
            const double t0 = lindy_ctl_now_us();
            if (lindy_obs_update(&a->obs, &in) != LINDY_OK) a->obs_errors++;
            *vvs_us = lindy_ctl_now_us() - t0;
        }
    }
    if (degraded) {
        /* encoder-only: the state is the FKM of the encoders, from the last estimate */
        lindy_real_t guess[4];
        memcpy(guess, a->obs.x, sizeof guess);
        if (lindy_obs_start(&a->obs, t_sim, d->q, d->qd, guess) != LINDY_OK) a->obs_errors++;
    }
}

/* The measured state at t_apply: the observer's prediction; for EE the end-effector sensor's
 * sample carried forward with its own rate and the commanded acceleration; the encoders
 * (JOINT) carried forward with their rate. From the observer's instant (t_k + 250 us) to
 * t_k+1 + 0.2 ms acts the last command, a->pose_acc; after it the command this cycle computes,
 * not known yet, for which the last one stands. */
static void fill_meas(app_t *a, const drive_read_t *d, int64_t t_sim, int64_t t_apply, lindy_ctc_meas_t *m)
{
    memset(m, 0, sizeof *m);
    lindy_obs_predict(&a->obs, t_apply, a->pose_acc, m->x, m->xd);
    if (a->cfg.space == LINDY_SPACE_EE && a->have_gt) {
        /* thesis 3.3.4.4: an end-effector sensor of 100 um / 0.01 deg, uniform noise */
        const double dt = 1e-6 * (double)(t_apply - a->gt.timestamp_us);
        for (int i = 0; i < 4; i++) {
            const double noise = i < 3 ? a->cfg.ee_noise_m : a->cfg.ee_noise_deg * M_PI / 180.0;
            m->x[i] = (lindy_real_t)(a->gt.pose[i] + noise * uniform_pm1(&a->ee_rng) + dt * a->gt.pose_vel[i] +
                                     0.5 * dt * dt * (double)a->pose_acc[i]);
            m->xd[i] = (lindy_real_t)(a->gt.pose_vel[i] + dt * (double)a->pose_acc[i]);
        }
    }
    /* Joint rates and accelerations from the encoders (TPDO1, every SYNC): the drives'
     * velocity actual comes with TPDO2, only every 4th SYNC. The backward difference is the
     * rate half a period back and the second difference the acceleration; at 4 G the
     * quadratic term of the extrapolation to t_apply is worth millimetres. */
    const lindy_real_t T = (lindy_real_t)(1e-6 * PERIOD_US);
    const lindy_real_t dt = (lindy_real_t)(1e-6 * (double)(t_apply - t_sim));
    for (int i = 0; i < NQ; i++) {
        lindy_real_t qd = d->qd[i], qdd = 0;
        if (a->have_q_prev >= 1) qd = (d->q[i] - a->q_prev[i]) / T;
        if (a->have_q_prev >= 2) {
            qdd = (d->q[i] - 2 * a->q_prev[i] + a->q_prev2[i]) / (T * T);
            qd += LINDY_R(0.5) * T * qdd;
        }
        m->q[i] = d->q[i] + dt * qd + LINDY_R(0.5) * dt * dt * qdd;
        m->qd[i] = qd + dt * qdd;
    }
    memcpy(a->q_prev2, a->q_prev, sizeof a->q_prev2);
    memcpy(a->q_prev, d->q, sizeof a->q_prev);
    if (a->have_q_prev < 2) a->have_q_prev++;
}

/* Telemetry holds the reference and the estimate at the cycle instant t_us, the instant of
 * the plant's ground truth of the same period (the control law uses both 1.5 periods later). */
static void publish(app_t *a, int64_t t_us, lindy_sm_action_t act, const lindy_ctc_meas_t *meas_apply,
                    const lindy_ctc_out_t *out, const drive_read_t *d, const float stage[4], float wake_us, int missed)
{
    lindy_ctc_ref_t ref_now;
    reference(a, act, t_us, &ref_now);
    const lindy_ctc_ref_t *ref = &ref_now;
    lindy_ctc_meas_t now = *meas_apply;
    if (a->started) lindy_obs_predict(&a->obs, t_us, a->pose_acc, now.x, now.xd);
    const lindy_ctc_meas_t *meas = &now;
    lindy_ctl_telemetry_t *t = &a->tel;
    memset(t, 0, sizeof *t);
    t->timestamp_us = t_us;
    t->seq = a->k;
    t->state = (int8_t)a->sm.state;
    t->action = (int8_t)act;
    t->fault_cause = (int8_t)a->sm.fault.cause;
    t->degraded = (int8_t)a->sm.degraded;
    t->space = (int8_t)a->cfg.space;
    for (int i = 0; i < 4; i++) {
        t->pose_ref[i] = ref->x[i];
        t->vel_ref[i] = ref->xd[i];
        t->pose_est[i] = meas->x[i];
        t->vel_est[i] = meas->xd[i];
        t->q[i] = d->q[i];
        t->tau_cmd[i] = out->tau[i];
        t->tau_meas[i] = d->tau[i];
        if (out->saturated[i]) t->saturated |= (int8_t)(1 << i);
    }
    t->stale = (int8_t)d->stale_mask;
    const double dx = ref->x[0] - meas->x[0], dy = ref->x[1] - meas->x[1], dz = ref->x[2] - meas->x[2];
    t->track_err_m = sqrt(dx * dx + dy * dy + dz * dz);
    t->track_err_rad = fabs((double)(ref->x[3] - meas->x[3]));
    t->roi_leg = -1;
    t->roi_pred_err_px = -1;
    t->roi_resid_px = (float)a->obs.stats.resid_px;
    t->wake_late_us = wake_us;
    t->edgefit_us = stage[0];
    t->vvs_us = stage[1];
    t->ctc_us = stage[2];
    t->core_us = stage[0] + stage[1] + stage[2];
    t->deadline_missed = (int8_t)missed;
    const lindy_ctl_frame_t *f = &a->vis.last;
    if (stage[3] > 0) {
        t->roi_leg = (int8_t)f->pred.leg;
        t->roi_sides = (int8_t)f->sides;
        t->roi_pred_err_px = (float)f->pred_err_px;
    }
    lindy_lcm_publish_ctl_telemetry(&a->link, NULL, t);
}

/* Run-plan transitions after the supervisor's step: settle, run, hold. */
static void plan(app_t *a, int64_t t_sim)
{
    if (a->sm.state == LINDY_SM_READY && a->t_ready_us < 0) {
        a->t_ready_us = t_sim;
        a->t_end_us = t_sim + (int64_t)llround(a->cfg.base.plant.duration_s * 1e6);
        memcpy(a->ready_pose, a->sm.frozen_pose, sizeof a->ready_pose);
        double d2 = 0;
        for (int i = 0; i < 3; i++) d2 += (double)((a->start_pose[i] - a->ready_pose[i]) * (a->start_pose[i] - a->ready_pose[i]));
        /* a cosine blend of length d over T peaks at pi^2 d / (2 T^2): keep it under APPROACH_ACCEL */
        a->approach_s = fmax(APPROACH_MIN_S, sqrt(M_PI * M_PI * sqrt(d2) / (2.0 * APPROACH_ACCEL)));
    }
    if (a->sm.state == LINDY_SM_READY && !a->finished && a->t_run_us < 0 &&
        t_sim >= a->t_ready_us + (int64_t)llround((a->approach_s + a->cfg.settle_s) * 1e6)) {
        if (lindy_sm_start(&a->sm, t_sim) == LINDY_OK) a->t_run_us = t_sim;
    }
    if (a->sm.state == LINDY_SM_RUN) {
        const int64_t traj_end = a->t_run_us + (int64_t)llround((double)lindy_traj_duration(&a->traj) * 1e6);
        if (t_sim >= traj_end || t_sim >= a->t_end_us - (int64_t)llround(a->cfg.hold_s * 1e6)) {
            lindy_sm_finish(&a->sm, t_sim);
            a->finished = 1;
        }
    }
}

/* [fault.N] kind = nan_torque: the control law's output of the target motor(s) becomes NaN
 * (the plant's parser validated the sections; duration 0 here means one cycle). */
static void inject_nan(const app_t *a, int64_t t_sim, lindy_ctc_out_t *out)
{
    const lindy_plant_config_t *pc = &a->cfg.base.plant;
    for (int f = 0; f < pc->nfaults; f++) {
        const lindy_fault_spec_t *n = &pc->faults[f];
        if (n->kind != LINDY_FAULT_NAN_TORQUE) continue;
        const int64_t t0 = (int64_t)llround(n->at_s * 1e6);
        const int64_t t1 = t0 + (n->duration_s > 0 ? (int64_t)llround(n->duration_s * 1e6) : PERIOD_US);
        if (t_sim < t0 || t_sim >= t1) continue;
        for (int i = 0; i < NQ; i++)
            if (n->target == 0 || n->target == i + 1) out->tau[i] = (lindy_real_t)NAN;
    }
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

/* Lockstep: the TPDOs of SYNC k, until all have come or the plant has published period k's
 * truth (sent after them), bounded by the long wait. Two transports do not keep their order
 * (SocketCAN's vcan delivers from a softirq, as the loopback UDP does), so after the truth
 * the missing frames get a grace of LOCKSTEP_GRACE_MS: only what is still missing then was
 * dropped. */
static int lockstep_receive(app_t *a, int64_t t_m, long k)
{
    const unsigned what = LINDY_CO_RX_TPDO1 | LINDY_CO_RX_TPDO2;
    const double end = lindy_ctl_now_us() + 1e3 * LOCKSTEP_WAIT_MS;
    a->vis.now_us = lindy_ctl_sim_us(k);
    for (;;) {
        if (lindy_ctl_drives_receive(&a->drv, t_m, what, 1)) return 0;
        if (lindy_lcm_handle(&a->link, 0) < 0) return -1;
        if (a->gt_seq >= k) {
            lindy_ctl_drives_receive(&a->drv, t_m, what, LOCKSTEP_GRACE_MS);
            return 0;
        }
        if (lindy_ctl_now_us() > end) return 0;
    }
}

int lindy_ctl_cycle(app_t *a)
{
    const long k = a->k;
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
    /* the frame requested last cycle */
    float stage[4] = { 0, 0, 0, 0 };
    if (a->req_start[k % REQ_RING] >= 0) {
        const int got = lindy_ctl_vision_wait(&a->vis, t_sim, a->o.realtime ? budget_ms(a, REALTIME_FRAME_BY_US)
                                                        : a->frame_misses >= 2 ? LOCKSTEP_SHORT_WAIT_MS : LOCKSTEP_FRAME_WAIT_MS,
                                              a->req_seq[k % REQ_RING]);
        a->frame_misses = got ? 0 : a->frame_misses + 1;
        if (got < 0) return lindy_ctl_fail(a, "camera", a->vis.err);
        if (got) { stage[0] = (float)a->vis.last.fit_us; stage[3] = 1; }
    }
    const int camera_ok = stage[3] > 0 && a->vis.last.sides > 0;
    double vvs_us;
    observe(a, &d, t_sim, a->sm.degraded, &vvs_us);
    stage[1] = (float)vvs_us;
    /* The torque of this cycle acts over the next period, after the drive's lag: the law
     * takes the state and the reference at t_sim + lead_s ([controller] lead_s; by default
     * 1.5 periods + the drive's lag, lindy_ctl_model_lead_s()). */
    const int64_t t_apply = t_sim + a->lead_us;
    lindy_ctc_meas_t meas;
    fill_meas(a, &d, t_sim, t_apply, &meas);
    lindy_sm_input_t in;
    memset(&in, 0, sizeof in);
    in.t_us = t_sim;
    in.drive_fault = d.fault;
    in.drive_node = d.node;
    in.drives_enabled = d.enabled;
    in.drives_off = d.off;
    in.camera_ok = camera_ok;
    in.observer_diverged = a->obs.diverged;
    /* How long the drives applied the last set-point (SYNC to SYNC), and how old it is when
     * this cycle's goes out (the law takes some 10 us more). In lockstep the plant computes one
     * period per SYNC, so both are one period whatever the wall clock did. */
    if (!a->o.realtime) {
        in.sync_gap_us = in.setpoint_age_us = PERIOD_US;
    } else {
        if (a->t_sync_prev_ns > 0) in.sync_gap_us = (a->t_sync_ns - a->t_sync_prev_ns) / 1000;
        if (a->t_rpdo_ns > 0) in.setpoint_age_us = (lindy_clock_mono_ns() - a->t_rpdo_ns) / 1000;
    }
    in.nonfinite = nonfinite4(meas.x) || nonfinite4(meas.xd) || nonfinite4(d.q);
    for (int i = 0; i < NQ; i++) in.tau_meas_nm[i] = d.tau[i];
    memcpy(in.pose, meas.x, sizeof in.pose);
    in.have_pose = a->started;
    /* the trajectory at t_apply: the tracking limit's input, and the law's reference in RUN */
    lindy_ctc_ref_t track;
    const int tracking = a->sm.state == LINDY_SM_RUN;
    if (tracking) {
        reference(a, LINDY_ACT_TRACK, t_apply, &track);
        const double dx = track.x[0] - meas.x[0], dy = track.x[1] - meas.x[1], dz = track.x[2] - meas.x[2];
        in.track_err_m = (lindy_real_t)sqrt(dx * dx + dy * dy + dz * dz);
        in.track_err_rad = (lindy_real_t)fabs((double)(track.x[3] - meas.x[3]));
    }
    const lindy_sm_state_t before = a->sm.state;
    const long late_before = a->sm.late_cycles;
    const lindy_sm_action_t act = lindy_sm_step(&a->sm, &in);
    if (a->sm.late_cycles > late_before) {
        /* a late cycle is reported in every state; it can stop the robot only while the drives
         * produce torque (READY, RUN) */
        const int torque = before == LINDY_SM_READY || before == LINDY_SM_RUN || before == LINDY_SM_STOPPING;
        if (torque) a->late_torque++;
        else a->late_idle++;
    }
    if (a->sm.state != before && a->sm.fault.cause != LINDY_CAUSE_NONE && before != LINDY_SM_STOPPING &&
        (a->sm.state == LINDY_SM_STOPPING || a->sm.state == LINDY_SM_SAFE)) {
        char cause[96];
        describe_cause(&a->sm, cause, sizeof cause);
        if (a->sm.fault.cause != LINDY_CAUSE_DRIVE) lindy_ctl_record_fault(a, lindy_sm_cause_name(a->sm.fault.cause), cause, t_sim);
    }
    lindy_ctc_ref_t ref;
    if (act == LINDY_ACT_TRACK && tracking) ref = track;
    else reference(a, act, t_apply, &ref);
    lindy_ctc_out_t out;
    memset(&out, 0, sizeof out);
    if (act == LINDY_ACT_HOLD || act == LINDY_ACT_TRACK || act == LINDY_ACT_BRAKE) {
        const double t0 = lindy_ctl_now_us();
        const int rc = lindy_ctc_step(&a->ctc, &ref, &meas, &out);
        stage[2] = (float)(lindy_ctl_now_us() - t0);
        if (rc != LINDY_OK) a->ctc_errors++;
        /* the observer's prior is the commanded acceleration, unless a motor saturates and the
         * command will not be realised */
        memcpy(a->pose_acc_acting, a->pose_acc, sizeof a->pose_acc_acting);
        if (out.nsaturated == 0) memcpy(a->pose_acc, out.pose_acc, sizeof a->pose_acc);
        else memset(a->pose_acc, 0, sizeof a->pose_acc);
    } else {
        memcpy(a->pose_acc_acting, a->pose_acc, sizeof a->pose_acc_acting);
        memset(a->pose_acc, 0, sizeof a->pose_acc);
    }
    inject_nan(a, t_sim, &out);
    if (nonfinite4(out.tau) && act != LINDY_ACT_TORQUE_OFF) {
        /* A NaN must never reach the drives: zero torque this cycle, and the supervisor stops. */
        for (int i = 0; i < NQ; i++) out.tau[i] = 0;
        if (a->sm.fault.cause == LINDY_CAUSE_NONE) lindy_ctl_record_fault(a, "nonfinite", "NaN in the control law's torque", t_sim);
        lindy_sm_raise(&a->sm, LINDY_CAUSE_NONFINITE, 0, t_sim);
    }
    if (act == LINDY_ACT_TORQUE_OFF && !a->shutdown_sent) {
        lindy_co_master_shutdown(m, t_m, LINDY_CO_SHUTDOWN_DISABLE);
        a->shutdown_sent = 1;
    }
    for (int i = 0; i < NQ; i++) lindy_co_master_set_torque(m, i, act == LINDY_ACT_TORQUE_OFF ? 0.0 : (double)out.tau[i]);
    lindy_co_master_cycle_send(m, t_m);
    lindy_ctl_drives_flush(&a->drv);
    a->t_rpdo_ns = lindy_clock_mono_ns();
    /* The window of the leg two cycles ahead, exposed from that period's start (thesis
     * 3.48-3.49). Two, not one: the plant takes LCM requests when its period starts, and the
     * request of this cycle has no ordering against the SYNC that starts the next period, so
     * a lead of one period would make the exposure depend on which came first. */
    a->req_start[(k + 2) % REQ_RING] = -1;
    if (a->started) {
        lindy_real_t xp[4], xdp[4];
        const int64_t t_exp = t_sim + 2 * PERIOD_US;
        lindy_obs_predict(&a->obs, t_exp + a->cfg.base.exposure_us / 2, a->pose_acc, xp, xdp);
        const int sent = lindy_ctl_vision_request(&a->vis, (int)((k + 2) % NQ), t_sim, t_exp, xp);
        if (sent < 0) return lindy_ctl_fail(a, "camera", a->vis.err);
        a->req_start[(k + 2) % REQ_RING] = t_exp;
        a->req_seq[(k + 2) % REQ_RING] = lindy_ctl_vision_last_seq(&a->vis);
    }
    plan(a, t_sim);
    const int missed = a->o.realtime && (lindy_clock_mono_ns() - lindy_clock_deadline_ns(&a->clk, k)) > PERIOD_US * 1000LL;
    if (missed) a->deadline_misses++;
    publish(a, t_sim, act, &meas, &out, &d, stage, wake_us, missed);
    a->k++;
    return 0;
}
