/* The 2 ms cycle in stages; see cycle.h. */
#include "cycle.h"
#include "cycle_int.h"

#include <math.h>
#include <string.h>

#include "vision/rod.h"

#define US_TO_S(t) ((lindy_real_t)(1e-6 * (double)(t)))

static double timer_now(const lindy_cycle_model_t *m) { return m->timer ? m->timer(m->timer_user) : 0.0; }

int lindy_cycle_init(const lindy_cycle_model_t *m, lindy_cycle_t *c)
{
#if LINDY_WITH_FREE_ROTATION
    if (c && m && m->model && m->model->p.free_rotation) return lindy_cycle_se3_init(m, c);
#endif
    if (!c || !m || !m->model || !m->cam || !m->traj || m->period_us <= 0 || m->lead_us < 0 || m->exposure_us <= 0 ||
        m->duration_us <= 0 || !(m->settle_s >= 0) || !(m->hold_s >= 0) || !(m->approach_min_s > 0) ||
        !(m->approach_accel > 0) || m->model->p.nleg != LINDY_CTL_NQ ||
        (m->es_edges != LINDY_CYCLE_ES_MEASURED && m->es_edges != LINDY_CYCLE_ES_ESTIMATE) ||
        (m->acquisition != LINDY_CYCLE_SEQUENTIAL && m->acquisition != LINDY_CYCLE_SIMULTANEOUS) ||
        !(m->gate_px >= 0) || (m->regrab & ~1) ||
        m->obs.rois_per_update != (m->acquisition == LINDY_CYCLE_SIMULTANEOUS ? LINDY_CTL_NQ : 1))
        return LINDY_ERR_ARG;
    memset(c, 0, sizeof *c);
    if (lindy_obs_init(&c->obs, m->model, m->cam, &m->obs, &c->scratch) != LINDY_OK) return LINDY_ERR_ARG;
    if (lindy_ctc_init(&c->ctc, m->model, m->cam, &m->ctc, &c->scratch) != LINDY_OK) return LINDY_ERR_ARG;
#if LINDY_PAYLOAD_EST
    if (lindy_cycle_pest_check(&m->pest) != LINDY_OK) return LINDY_ERR_ARG;
    if (m->pest.on && (lindy_cycle_pest_init(&c->pest, &m->pest, m->model) != LINDY_OK ||
                       lindy_ctc_set_payload(&c->ctc, m->pest.use ? &c->pest.est : NULL, &c->pest.layout, m->pest.use_izz) != LINDY_OK))
        return LINDY_ERR_ARG;
#else
    if (m->pest.on) return LINDY_ERR_ARG; /* built without it (payload_est.h) */
#endif
    /* a torque limit of 0 is the law's (the parameter set's peak at the law's scale) */
    lindy_sm_opts_t so = m->sm;
    for (int i = 0; i < LINDY_CTL_NQ; i++)
        if (!(so.torque_limit_nm[i] > 0)) so.torque_limit_nm[i] = c->ctc.tau_max[i];
    if (lindy_sm_init(&c->sm, &so) != LINDY_OK) return LINDY_ERR_ARG;
    if (lindy_edge_check_opts(&m->edge) != LINDY_OK || lindy_roipred_check_opts(&m->roi, m->cam) != LINDY_OK)
        return LINDY_ERR_ARG;
    /* a window of samples never spans a dropout of more than five of the sensor's 500 Hz samples */
    if (lindy_ee_rate_init(&c->ee, m->ee_window ? m->ee_window : LINDY_CYCLE_EE_WINDOW, 5 * m->period_us) != LINDY_OK)
        return LINDY_ERR_ARG;
    lindy_real_t v[4], acc[4];
    if (lindy_traj_eval(m->traj, 0, c->start_pose, v, acc) != LINDY_OK ||
        lindy_traj_eval(m->traj, lindy_traj_duration(m->traj) + 1, c->end_pose, v, acc) != LINDY_OK)
        return LINDY_ERR_ARG;
    for (int i = 0; i < LINDY_CYCLE_LEGS; i++) {
        c->last_rod[i] = 1; /* the first visit of a leg takes rod 0 */
        c->edge_seen[i].cycle = -1;
    }
    if ((c->nseen = lindy_cycle_seen_legs(m->model, c->seen_leg)) == 0) return LINDY_ERR_ARG;
    for (int i = 0; i < LINDY_CYCLE_REQ_RING; i++) c->req[i].cycle = -1;
    c->t_ready_us = c->t_run_us = -1;
    return LINDY_OK;
}

int lindy_cycle_seen_legs(const lindy_model_t *m, int seen[LINDY_CYCLE_LEGS])
{
    int n = 0;
    for (int i = 0; i < LINDY_CYCLE_LEGS; i++)
        if (lindy_rod_count(m, i) > 0) seen[n++] = i;
    return n;
}

int lindy_cycle_booted(lindy_cycle_t *c, int64_t t_us) { return c ? lindy_sm_booted(&c->sm, t_us) : LINDY_ERR_ARG; }

static int nonfinite4(const lindy_real_t *v) { return lindy_cycle_nonfinite(v, 4); }

static void stages_x4(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in, lindy_cycle_out_t *out);

const lindy_roipred_t *lindy_cycle_fit_frame(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                                             int f, lindy_cycle_out_t *out, lindy_edge_result_t *fit)
{
    const long fc = in->frame[f].cycle;
    const int win = in->frame[f].window;
    if (!in->frame[f].present || fc < 0 || fc > c->k || win < 0 || win >= LINDY_CYCLE_WINDOWS) return NULL;
    const int slot = (int)(fc % LINDY_CYCLE_REQ_RING);
    /* a frame older than the ring, whose prediction is gone, or a placeholder: nothing to fit */
    if (c->req[slot].cycle != fc || win >= c->req[slot].nwin || !c->req[slot].placed[win]) return NULL;
    const lindy_roipred_t *pr = &c->req[slot].pred[win];
    const lindy_roi_t roi = { in->frame[f].pixels, in->frame[f].x, in->frame[f].y, in->frame[f].w, in->frame[f].h };
    const double t0 = timer_now(m);
    const int rc = lindy_edge_fit(m->cam, &roi, (const lindy_real_t(*)[3])pr->pred, &m->edge, fit); /* (1.88-1.92) */
    out->stage_us[0] += (lindy_real_t)(timer_now(m) - t0);
    out->frame_fit_rc = rc;
    if (rc != LINDY_OK) {
        c->fit_errors++;
        return NULL;
    }
    const lindy_real_t err = lindy_roipred_error_px(m->cam, pr, fit);
    /* the gate (cycle.h): a pair whose width is off loses its worse side, a lone side that is off goes */
    int worse = -1;
    if (m->gate_px > 0) {
        const lindy_real_t widened = lindy_roipred_width_error_px(m->cam, pr, fit, &worse);
        if (worse >= 0) {
            if (!((lindy_real_t)fabs((double)widened) > m->gate_px)) worse = -1;
        } else {
            const int lone = fit->side[0].found ? 0 : 1;
            if (fit->side[lone].found && lindy_roipred_side_error_px(m->cam, pr, fit, lone) > m->gate_px) worse = lone;
        }
    }
    if (worse >= 0) {
        fit->side[worse].found = 0; /* not the rod's edge: the observer and ES skip it */
        out->frame_gated++;
        c->gated++;
    }
    const int sides = fit->side[0].found + fit->side[1].found;
    if (sides == 0 && m->regrab && !c->req[slot].regrab[win]) {
        c->regrab_mask |= 1u << pr->leg;
        c->regrab_rod[pr->leg] = 1 - pr->rod;
    }
    if (out->frame_fitted == 0) out->frame_leg = pr->leg;
    out->frame_fitted++;
    out->frame_sides += sides;
    out->frame_partial += sides == 1;
    out->frame_lost += sides == 0;
    if (sides == 2) {
        const int l = out->frame_nlines++;
        out->frame_line_leg[l] = pr->leg;
        out->frame_line_rod[l] = pr->rod;
        for (int sd = 0; sd < 2; sd++) memcpy(out->frame_lines[l][sd], fit->side[sd].n, sizeof out->frame_lines[l][sd]);
    }
    if (err > out->frame_pred_err_px) out->frame_pred_err_px = err;
    c->frames++;
    if (sides == 0) c->losses++;
    c->last_rod[pr->leg] = pr->rod;
    c->visits[pr->leg]++;
    return pr;
}

/* ES: the offset of the lines just fitted on rod `rod` of leg `leg`, exposed around t_us, from
 * the virtual robot's at the observer's estimate of t_us (cycle.h). The estimate is taken after
 * the update that used the ROI, so the law's edges at t_us are the fitted ones. A pose the
 * model cannot place leaves the leg's last offset as it was. */
static void edges_seen(const lindy_cycle_model_t *m, lindy_cycle_t *c, int leg, int rod, int64_t t_us,
                       const lindy_real_t meas[2][3])
{
    lindy_real_t x[4], xd[4], b[3], xc[3], bc[3], virt[2][3], off[6];
    lindy_obs_predict(&c->obs, t_us, c->pose_acc, x, xd);
    lindy_kin_t *k = &c->scratch.kin;
    if (lindy_kin_ikm(m->model, x, k) != LINDY_OK) return;
    lindy_rod_end(m->model, k, leg, rod, b);
    lindy_camera_dir_to_camera(m->cam, k->ke[m->model->leg_ke[leg][1]].x, xc);
    lindy_camera_to_camera(m->cam, b, bc);
    if (lindy_edge_normals(xc, bc, m->model->p.leg[leg].rod_radius_m, virt) != LINDY_OK) return; /* (1.97-1.98) */
    if (lindy_ctc_edge_offset(m->cam, (const lindy_real_t(*)[3])virt, meas, off) != LINDY_OK) return;
    c->edge_seen[leg].cycle = c->k;
    c->edge_seen[leg].rod = rod;
    memcpy(c->edge_seen[leg].off, off, sizeof off);
}

/* Stages 1 and 2: fit and push every frame, then one update (with the encoder rows when fused).
 * The update takes the state from its last instant (the previous frames' exposure mid-time) to
 * this cycle's; over that interval the drives applied the torque of two cycles back, so that
 * command's acceleration is the prior (pose_acc_acting). The fit lives in the scratch the update
 * reuses, and each fit is dead once pushed: ES keeps the lines it needs first. */
void lindy_cycle_vision(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                        const lindy_real_t q[LINDY_NQ_MAX], lindy_cycle_out_t *out)
{
    out->frame_pred_err_px = -1;
    if (!c->started) {
        if (!in->all_seen) return;
        if (lindy_obs_start(&c->obs, in->t_us, q, NULL, c->start_pose) == LINDY_OK) c->started = 1;
        return;
    }
    lindy_edge_result_t *fit = &c->scratch.stage.fit;
    struct {
        int leg, rod;
        int64_t t_mid;
        lindy_real_t lines[2][3];
    } es[LINDY_CYCLE_WINDOWS];
    int nes = 0, pushed = 0;
    for (int f = 0; f < LINDY_CYCLE_WINDOWS; f++) {
        const lindy_roipred_t *pr = lindy_cycle_fit_frame(m, c, in, f, out, fit);
        if (!pr) continue;
        const int64_t t_mid = (in->frame[f].exposure_start_us + in->frame[f].exposure_end_us) / 2;
        if (m->ctc.space == LINDY_CTC_ES && m->es_edges == LINDY_CYCLE_ES_MEASURED && fit->side[0].found &&
            fit->side[1].found) {
            es[nes].leg = pr->leg;
            es[nes].rod = pr->rod;
            es[nes].t_mid = t_mid;
            for (int s = 0; s < 2; s++) memcpy(es[nes].lines[s], fit->side[s].n, sizeof es[nes].lines[s]);
            nes++;
        }
        if (lindy_obs_push(&c->obs, pr->leg, pr->rod, t_mid, fit) == LINDY_OK) pushed++;
    }
    if (pushed) {
        /* Encoder rows only from the TPDOs of this SYNC: a held position is the last
         * period's. Nor in the cycle after a miss: a TPDO1 that missed its SYNC comes in the
         * next cycle, so the one sample that cycle gets may be the old one, and a position
         * 2 ms old taken as fresh pulls the estimate by millimetres at 2 m/s. */
        const int fuse = m->obs.fusion && in->stale_mask == 0 && c->stale_prev == 0;
        const lindy_obs_input_t oi = { fuse ? q : NULL, in->t_us, c->pose_acc_acting };
        const double t0 = timer_now(m);
        out->obs_rc = lindy_obs_update(&c->obs, &oi); /* (3.13-3.32) */
        out->stage_us[1] = (lindy_real_t)(timer_now(m) - t0);
        for (int i = 0; i < nes && out->obs_rc == LINDY_OK; i++)
            edges_seen(m, c, es[i].leg, es[i].rod, es[i].t_mid, (const lindy_real_t(*)[3])es[i].lines);
    }
    if (c->sm.degraded) {
        /* encoder-only: the state is the FKM of the encoders, from the last estimate */
        lindy_real_t guess[4];
        memcpy(guess, c->obs.x, sizeof guess);
        const int rc = lindy_obs_start(&c->obs, in->t_us, q, in->qd, guess);
        if (rc != LINDY_OK) out->obs_rc = rc;
    }
}

/* EE: the commanded pose acceleration acting at t: the past commands at their instants, linear
 * between them, the newest held after it and the oldest before it (none: zero). */
static void accel_at(const lindy_cycle_t *c, int64_t t, double a[4])
{
    for (int i = 0; i < 4; i++) a[i] = 0;
    for (int k = 0; k < c->acc_count; k++) {
        const int j = (c->acc_next - 1 - k + 2 * LINDY_CYCLE_ACC_HIST) % LINDY_CYCLE_ACC_HIST;
        const int64_t tj = c->acc_hist[j].t_us;
        if (t < tj && k + 1 < c->acc_count) continue;
        if (t >= tj && k > 0) {
            /* between this command and the next newer one */
            const int jn = (j + 1) % LINDY_CYCLE_ACC_HIST;
            const double w = (double)(t - tj) / (double)(c->acc_hist[jn].t_us - tj);
            for (int i = 0; i < 4; i++)
                a[i] = (1 - w) * (double)c->acc_hist[j].a[i] + w * (double)c->acc_hist[jn].a[i];
        } else {
            for (int i = 0; i < 4; i++) a[i] = (double)c->acc_hist[j].a[i];
        }
        return;
    }
}

/* EE: the first command instant after t, or `end`. */
static int64_t next_command(const lindy_cycle_t *c, int64_t t, int64_t end)
{
    int64_t n = end;
    for (int k = 0; k < c->acc_count; k++) {
        const int64_t tj = c->acc_hist[k].t_us;
        if (tj > t && tj < n) n = tj;
    }
    return n;
}

/* EE: the sensor's newest sample xs at t_s and its velocity vc at t_c carried to t_apply through
 * the commanded accelerations (cycle.h). They are linear between the commands' instants, so each
 * piece is integrated exactly: over h from a0 to a1, v gains h (a0 + a1) / 2 and the pose
 * h v + h^2 (2 a0 + a1) / 6. */
static void ee_carry(const lindy_cycle_t *c, const lindy_real_t xs[4], int64_t t_s, const lindy_real_t vc[4],
                     int64_t t_c, int64_t t_apply, lindy_real_t x[4], lindy_real_t xd[4])
{
    double v[4], p[4] = { 0, 0, 0, 0 }, a0[4], a1[4];
    for (int i = 0; i < 4; i++) v[i] = (double)vc[i];
    for (int64_t t = t_c; t < t_apply;) {
        const int64_t t1 = next_command(c, t, t < t_s ? t_s : t_apply);
        const double h = 1e-6 * (double)(t1 - t);
        accel_at(c, t, a0);
        accel_at(c, t1, a1);
        for (int i = 0; i < 4; i++) {
            if (t >= t_s) p[i] += h * v[i] + h * h * (2 * a0[i] + a1[i]) / 6; /* the pose from the sample on */
            v[i] += 0.5 * h * (a0[i] + a1[i]);
        }
        t = t1;
    }
    for (int i = 0; i < 4; i++) {
        x[i] = (lindy_real_t)((double)xs[i] + p[i]);
        xd[i] = (lindy_real_t)v[i];
    }
}

/* Stage 3, the state at t_apply: the observer's prediction; for EE the end-effector sensor's
 * sample and its velocity from the samples, carried forward with the commands (cycle.h); the
 * encoders (JOINT) carried forward with their rate. From the observer's instant to the next SYNC
 * plus the drive's lag acts the last command; after it the command this cycle computes, for which
 * the last stands. */
static void measure(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                    const lindy_real_t q[LINDY_NQ_MAX], int64_t t_apply, lindy_ctc_meas_t *me)
{
    memset(me, 0, sizeof *me);
    lindy_obs_predict(&c->obs, t_apply, c->pose_acc, me->x, me->xd);
    /* ES: the legs' latest measured edges, as offsets the law adds to the virtual ones at t_apply */
    for (int i = 0; i < LINDY_CYCLE_LEGS && m->ctc.space == LINDY_CTC_ES; i++) {
        if (c->edge_seen[i].cycle < 0 || c->k - c->edge_seen[i].cycle > LINDY_CYCLE_EDGE_AGE_MAX) continue;
        me->edge_legs |= 1 << i;
        me->edge_rod[i] = c->edge_seen[i].rod;
        memcpy(me->edge_off + 6 * i, c->edge_seen[i].off, sizeof c->edge_seen[i].off);
    }
    if (m->ctc.space == LINDY_CTC_EE) {
        lindy_real_t xs[4], vc[4];
        int64_t t_s, t_c;
        /* a sample stamped after the cycle's instant is not one the sensor can have given */
        if (in->ee_valid && in->ee_t_us <= in->t_us && lindy_ee_rate_push(&c->ee, in->ee_t_us, in->ee_pose) == 1)
            c->ee_k = c->k;
        /* a sensor silent for LINDY_CYCLE_EE_SILENT cycles: the observer's state until it is back */
        if (c->k - c->ee_k <= LINDY_CYCLE_EE_SILENT && lindy_ee_rate_get(&c->ee, vc, &t_c) == LINDY_OK &&
            lindy_ee_rate_last(&c->ee, &t_s, xs) == LINDY_OK)
            ee_carry(c, xs, t_s, vc, t_c, t_apply, me->x, me->xd);
    }
    /* Joint rates and accelerations from the encoders (TPDO1, every SYNC): the drives' velocity
     * actual comes with TPDO2, only every 4th SYNC. The backward difference is the rate half a
     * period back and the second difference the acceleration; at 4 G the quadratic term of the
     * extrapolation to t_apply is worth millimetres. */
    const lindy_real_t T = US_TO_S(m->period_us);
    const lindy_real_t dt = US_TO_S(t_apply - in->t_us);
    for (int i = 0; i < LINDY_CTL_NQ; i++) {
        lindy_real_t qd = in->qd[i], qdd = 0;
        if (c->have_q_prev >= 1) qd = (q[i] - c->q_prev[i]) / T;
        if (c->have_q_prev >= 2) {
            qdd = (q[i] - 2 * c->q_prev[i] + c->q_prev2[i]) / (T * T);
            qd += LINDY_R(0.5) * T * qdd;
        }
        me->q[i] = q[i] + dt * qd + LINDY_R(0.5) * dt * dt * qdd;
        me->qd[i] = qd + dt * qdd;
    }
    memcpy(c->q_prev2, c->q_prev, sizeof c->q_prev2);
    memcpy(c->q_prev, q, sizeof c->q_prev);
    if (c->have_q_prev < 2) c->have_q_prev++;
}

lindy_sm_action_t lindy_cycle_supervise(lindy_cycle_t *c, const lindy_cycle_in_t *in, int camera_ok,
                                        const lindy_real_t pose[4], int nonfinite, int tracking, lindy_real_t err_m,
                                        lindy_real_t err_rad)
{
    lindy_sm_input_t si;
    memset(&si, 0, sizeof si);
    si.t_us = in->t_us;
    si.drive_fault = in->drive_fault;
    si.drive_node = in->drive_node;
    si.drives_enabled = in->drives_enabled;
    si.drives_off = in->drives_off;
    si.camera_ok = camera_ok;
    si.observer_diverged = c->obs.diverged;
    si.sync_gap_us = in->sync_gap_us;
    si.setpoint_age_us = in->setpoint_age_us;
    si.nonfinite = nonfinite;
    for (int i = 0; i < LINDY_NQ_MAX; i++) si.tau_meas_nm[i] = in->tau_nm[i];
    memcpy(si.pose, pose, sizeof si.pose);
    si.have_pose = c->started;
    if (tracking) {
        si.track_err_m = err_m;
        si.track_err_rad = err_rad;
    }
    return lindy_sm_step(&c->sm, &si);
}

/* Stage 4 on the four-axis state. */
static lindy_sm_action_t supervise(lindy_cycle_t *c, const lindy_cycle_in_t *in, const lindy_real_t q[LINDY_NQ_MAX],
                                   int camera_ok, const lindy_ctc_meas_t *meas, int tracking, const lindy_ctc_ref_t *track)
{
    lindy_real_t err_m = 0, err_rad = 0;
    if (tracking) {
        const double dx = track->x[0] - meas->x[0], dy = track->x[1] - meas->x[1], dz = track->x[2] - meas->x[2];
        err_m = (lindy_real_t)sqrt(dx * dx + dy * dy + dz * dz);
        err_rad = (lindy_real_t)fabs((double)(track->x[3] - meas->x[3]));
    }
    return lindy_cycle_supervise(c, in, camera_ok, meas->x, nonfinite4(meas->x) || nonfinite4(meas->xd) || nonfinite4(q),
                                 tracking, err_m, err_rad);
}

void lindy_cycle_placeholder(const lindy_cycle_model_t *m, lindy_roipred_t *pr)
{
    memset(pr, 0, sizeof *pr);
    pr->leg = -1;
    pr->w = m->roi.roi_w;
    pr->h = m->roi.roi_h;
    pr->x = (m->cam->p.width_px - pr->w) / 2;
    pr->y = (m->cam->p.height_px - pr->h) / 2;
}

/* Stage 7: the windows of cycle k + 2, exposed from that period's start (3.48-3.49): the leg
 * whose turn it is (sequential), or every leg (simultaneous). */
void lindy_cycle_roi_prediction(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in, lindy_cycle_out_t *out)
{
    const int slot = (int)((c->k + 2) % LINDY_CYCLE_REQ_RING);
    c->req[slot].cycle = -1;
    c->req[slot].nwin = 0;
    if (!c->started) return;
    const int64_t t_exp = in->t_us + 2 * m->period_us;
    lindy_real_t xp[4], xdp[4];
    lindy_obs_predict(&c->obs, t_exp + m->exposure_us / 2, c->pose_acc, xp, xdp);
    const int nwin = m->acquisition == LINDY_CYCLE_SIMULTANEOUS ? LINDY_CTL_NQ : 1;
    for (int w = 0; w < nwin; w++) {
        int leg = nwin > 1 ? w : c->seen_leg[(c->k + 2) % c->nseen];
        /* a lost window's leg is asked again (sequentially in place of this turn's) */
        if (nwin == 1 && c->regrab_mask)
            for (leg = 0; !(c->regrab_mask & (1u << leg)); leg++) {}
        int rod;
        lindy_real_t frac;
        lindy_roipred_schedule(&m->roi, c->visits[leg], c->last_rod[leg], &rod, &frac);
        const int again = (c->regrab_mask >> leg) & 1u;
        if (again) {
            rod = c->regrab_rod[leg];
            c->regrab_mask &= ~(1u << leg);
            c->regrabs++;
        }
        out->roi_regrab[w] = (int)again;
        c->req[slot].regrab[w] = (int)again;
        lindy_roipred_t *pr = &out->roi[w];
        /* a leg without rods gets the placeholder below (simultaneous acquisition keeps a window per leg) */
        const int rods = lindy_rod_count(m->model, leg);
        const int rc = rods ? lindy_roi_predict(m->model, m->cam, &m->roi, xp, leg, rod, frac, &c->scratch.kin, pr) /* (3.49) */
                            : LINDY_ERR_UNREACHABLE;
        out->roi_placed[w] = rc == LINDY_OK;
        if (!out->roi_placed[w]) {
            /* No window is inside the sensor and free: the request still goes out (a window at the
             * sensor's centre, not fitted), so that the camera sees the same requests every cycle. */
            if (rods) c->unplaced++;
            lindy_cycle_placeholder(m, pr);
        }
        c->req[slot].placed[w] = out->roi_placed[w];
        c->req[slot].pred[w] = *pr;
    }
    out->roi_request = nwin;
    out->roi_start_us = t_exp;
    c->req[slot].cycle = c->k + 2;
    c->req[slot].nwin = nwin;
}

int lindy_cycle_step(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in, lindy_cycle_out_t *out)
{
    if (!m || !c || !in || !out) return LINDY_ERR_ARG;
    memset(out, 0, sizeof *out);
    /* A stale node's position is the previous SYNC's: carried forward one period with its last
     * rate (at 4 G about 80 um of pose, where the held value would be millimetres); the
     * observer does not fuse it. */
    memcpy(out->q, in->q, sizeof out->q);
    for (int i = 0; i < m->model->nleg && c->have_q_prev >= 2; i++)
        if (in->stale_mask & (1 << i)) out->q[i] = 2 * c->q_prev[i] - c->q_prev2[i];
#if LINDY_WITH_FREE_ROTATION
    if (m->model->p.free_rotation) lindy_cycle_se3_stages(m, c, in, out);
    else
#endif
        stages_x4(m, c, in, out);
    lindy_sm_action_t act = out->act;
    lindy_ctc_out_t *law = &out->law;
    for (int i = 0; i < m->model->nleg; i++)
        if (in->nan_mask & (1 << i)) out->tau[i] = (lindy_real_t)NAN;
    /* 6. NaN guard: a NaN must never reach the drives; zero torque this cycle, and the stop */
    if (lindy_cycle_nonfinite(out->tau, m->model->nleg) && act != LINDY_ACT_TORQUE_OFF) {
        for (int i = 0; i < m->model->nleg; i++) out->tau[i] = 0;
        out->nan_guarded = 1;
        out->nan_first = c->sm.fault.cause == LINDY_CAUSE_NONE;
        lindy_sm_raise(&c->sm, LINDY_CAUSE_NONFINITE, 0, in->t_us);
    }
    if (act == LINDY_ACT_TORQUE_OFF)
        for (int i = 0; i < m->model->nleg; i++) out->tau[i] = 0;
#if LINDY_PAYLOAD_EST
    if (m->pest.on) {
        const int acts = (act == LINDY_ACT_HOLD || act == LINDY_ACT_TRACK || act == LINDY_ACT_BRAKE) && out->law_rc == LINDY_OK &&
                         law->nsaturated == 0 && !out->nan_guarded && in->drives_enabled;
        lindy_cycle_pest_command(&c->pest, out->tau, acts);
    }
#else
    (void)law;
#endif
    /* 7. ROI prediction */
#if LINDY_WITH_FREE_ROTATION
    if (m->model->p.free_rotation) lindy_cycle_se3_roi(m, c, in, out);
    else
#endif
        lindy_cycle_roi_prediction(m, c, in, out);
    lindy_cycle_plan(m, c, in->t_us);
#if LINDY_WITH_FREE_ROTATION
    if (m->model->p.free_rotation) lindy_cycle_se3_planned(c, in->t_us);
#endif
    out->state = c->sm.state;
    c->k++;
    return LINDY_OK;
}

/* Stages 1 to 5 of a four-axis robot; out->act and out->tau the law's, before the NaN guard. */
static void stages_x4(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in, lindy_cycle_out_t *out)
{
    /* 1. edge fit and 2. observer; each fit goes into the scratch, dead once the observer has
     * pushed it, before the update reuses the space (a 2.6 KB result on the stack was half the
     * firmware's stack) */
    lindy_cycle_vision(m, c, in, out->q, out);
    const int camera_ok = out->frame_fitted && out->frame_sides > 0;
    c->stale_prev = in->stale_mask;
    /* 3. reference: the torque of this cycle acts over the next period, after the drive's lag,
     * so the law takes the state and the reference at t + lead */
    const int64_t t_apply = in->t_us + m->lead_us;
    measure(m, c, in, out->q, t_apply, &out->meas);
    lindy_ctc_ref_t track;
    const int tracking = c->sm.state == LINDY_SM_RUN;
    if (tracking) lindy_cycle_reference(m, c, LINDY_ACT_TRACK, t_apply, &track);
    /* 4. supervision */
    out->state_before = c->sm.state;
    const lindy_sm_action_t act = supervise(c, in, out->q, camera_ok, &out->meas, tracking, &track);
    out->state_supervised = c->sm.state;
#if LINDY_PAYLOAD_EST
    /* 4b. payload estimate: before the law, which adds it; updates in READY and RUN with the
     * drives enabled (cycle_payload.h) */
    if (m->pest.on) {
        const int upd = in->drives_enabled && (c->sm.state == LINDY_SM_READY || c->sm.state == LINDY_SM_RUN);
        lindy_ctc_ref_t prev; /* the reference of t_k-1, the instant the update fits (its instrument) */
        if (m->pest.instrument) lindy_cycle_reference(m, c, act, in->t_us - m->period_us, &prev);
        out->pest_updated = lindy_cycle_pest_step(&c->pest, &m->pest, m->model, &c->scratch, in->q, in->stale_mask != 0,
                                                  c->started ? c->obs.x : c->start_pose,
                                                  m->pest.instrument ? &prev : NULL, US_TO_S(m->period_us), upd);
    }
#endif
    /* 5. control law */
    lindy_ctc_ref_t ref;
    if (act == LINDY_ACT_TRACK && tracking) ref = track;
    else lindy_cycle_reference(m, c, act, t_apply, &ref);
    lindy_ctc_out_t *law = &out->law;
    memcpy(c->pose_acc_acting, c->pose_acc, sizeof c->pose_acc_acting);
    if (act == LINDY_ACT_HOLD || act == LINDY_ACT_TRACK || act == LINDY_ACT_BRAKE) {
        const double t0 = timer_now(m);
        out->law_rc = lindy_ctc_step(&c->ctc, &ref, &out->meas, law); /* (3.58-3.116) */
        out->stage_us[2] = (lindy_real_t)(timer_now(m) - t0);
        /* the observer's prior is the commanded acceleration, unless a motor saturates and the
         * command will not be realised */
        if (law->nsaturated == 0) memcpy(c->pose_acc, law->pose_acc, sizeof c->pose_acc);
        else memset(c->pose_acc, 0, sizeof c->pose_acc);
    } else {
        memset(law, 0, sizeof *law);
        memset(c->pose_acc, 0, sizeof c->pose_acc);
    }
    c->acc_hist[c->acc_next].t_us = t_apply;
    memcpy(c->acc_hist[c->acc_next].a, c->pose_acc, sizeof c->pose_acc);
    c->acc_next = (c->acc_next + 1) % LINDY_CYCLE_ACC_HIST;
    if (c->acc_count < LINDY_CYCLE_ACC_HIST) c->acc_count++;
    memcpy(out->tau, law->tau, sizeof out->tau);
    out->act = act;
}
