/* The cycle's stages for a platform that turns freely; see cycle_se3.h. */
#include "cycle_int.h"

#include <math.h>
#include <string.h>

#if LINDY_WITH_FREE_ROTATION

#include "kin/fkm.h"
#include "kin/pose_se3.h"
#include "lindy_vec.h"

#define US_TO_S(t) ((lindy_real_t)(1e-6 * (double)(t)))

static const lindy_real_t k_zero6[6] = { 0, 0, 0, 0, 0, 0 };

static void set_motion(lindy_se3_motion_t *x, const double e[3], const double rot[9], const double tw[6],
                       const double twd[6])
{
    for (int j = 0; j < 3; j++) x->e[j] = (lindy_real_t)e[j];
    for (int j = 0; j < 9; j++) x->rot[j] = (lindy_real_t)rot[j];
    for (int j = 0; j < 6; j++) x->twist[j] = (lindy_real_t)tw[j], x->twist_d[j] = (lindy_real_t)twd[j];
}

/* The trajectory at t (s from the run's start), as a motion. */
static void traj_at(const lindy_traj_se3_t *tr, double t, lindy_se3_motion_t *x)
{
    double e[3], rot[9], tw[6], twd[6];
    lindy_traj_se3_eval(tr, t, e, rot, tw, twd);
    set_motion(x, e, rot, tw, twd);
}

/* The motion x carried over dt by (3.45) with the constant twist derivative acc. */
static void carry(lindy_se3_motion_t *x, const lindy_real_t acc[6], lindy_real_t dt)
{
    lindy_se3_advance(x->e, x->rot, x->twist, acc, dt, x->e, x->rot);
    for (int j = 0; j < 6; j++) x->twist[j] += dt * acc[j];
}

static void set_pose(lindy_real_t e[3], lindy_real_t rot[9], const lindy_real_t es[3], const lindy_real_t rs[9])
{
    memcpy(e, es, 3 * sizeof *e);
    memcpy(rot, rs, 9 * sizeof *rot);
}

int lindy_cycle_se3_init(const lindy_cycle_model_t *m, lindy_cycle_t *c)
{
    const lindy_model_t *mo = m->model;
    if (!m->cam || !m->traj_se3 || m->period_us <= 0 || m->lead_us < 0 || m->exposure_us <= 0 || m->duration_us <= 0 ||
        !(m->settle_s >= 0) || !(m->hold_s >= 0) || !(m->approach_min_s > 0) || !(m->approach_accel > 0) ||
        mo->nleg > LINDY_CYCLE_LEGS || m->acquisition != LINDY_CYCLE_SIMULTANEOUS || m->ctc.space != LINDY_CTC_LCS ||
        m->pest.on || !(m->gate_px >= 0) || (m->regrab & ~1) || !(m->ctc_se3.omega_radps > 0) || !(m->ctc_se3.zeta > 0) ||
        !(m->ctc_se3.torque_scale > 0 && m->ctc_se3.torque_scale <= 1) || !(m->vvs_se3.gain > 0 && m->vvs_se3.gain <= 1) ||
        !(m->vvs_se3.damping >= 0))
        return LINDY_ERR_ARG;
    for (int i = 0; i < mo->nleg; i++)
        if (mo->p.leg[i].type != LINDY_LEG_SPS) return LINDY_ERR_ARG; /* the windows are on pistons */
    memset(c, 0, sizeof *c);
    /* a torque limit of 0 is the law's: the actuator's peak at the law's scale (ctc_se3.h) */
    lindy_sm_opts_t so = m->sm;
    for (int i = 0; i < mo->nleg; i++)
        if (!(so.torque_limit_nm[i] > 0))
            so.torque_limit_nm[i] = m->ctc_se3.torque_scale * mo->p.leg[i].act.peak_torque_nm * mo->p.leg[i].act.gear_ratio;
    if (lindy_sm_init(&c->sm, &so) != LINDY_OK) return LINDY_ERR_ARG;
    if (lindy_edge_check_opts(&m->edge) != LINDY_OK || lindy_roipred_check_opts(&m->roi, m->cam) != LINDY_OK)
        return LINDY_ERR_ARG;
    lindy_cycle_se3_t *s = &c->se3;
    lindy_se3_motion_t x;
    traj_at(m->traj_se3, 0, &x);
    set_pose(s->start_e, s->start_rot, x.e, x.rot);
    traj_at(m->traj_se3, m->traj_se3->duration_s + 1, &x);
    set_pose(s->end_e, s->end_rot, x.e, x.rot);
    /* the run plan (cycle.c) measures the approach on E alone */
    memcpy(c->start_pose, s->start_e, sizeof s->start_e);
    memcpy(c->end_pose, s->end_e, sizeof s->end_e);
    c->nseen = mo->nleg;
    for (int i = 0; i < mo->nleg; i++) {
        c->seen_leg[i] = i;
        c->edge_seen[i].cycle = -1;
    }
    for (int i = 0; i < LINDY_CYCLE_REQ_RING; i++) c->req[i].cycle = -1;
    c->t_ready_us = c->t_run_us = -1;
    return LINDY_OK;
}

void lindy_cycle_se3_estimate(const lindy_cycle_t *c, int64_t t_us, lindy_se3_motion_t *est)
{
    *est = c->se3.est;
    carry(est, c->se3.acc, US_TO_S(t_us - c->se3.est_t_us));
}

void lindy_cycle_se3_reference(const lindy_cycle_model_t *m, const lindy_cycle_t *c, lindy_sm_action_t act, int64_t t_us,
                               lindy_se3_motion_t *ref)
{
    const lindy_cycle_se3_t *s = &c->se3;
    memset(ref, 0, sizeof *ref);
    if (act == LINDY_ACT_BRAKE) {
        set_pose(ref->e, ref->rot, s->frozen_e, s->frozen_rot);
        return;
    }
    if (act == LINDY_ACT_TRACK) {
        traj_at(m->traj_se3, 1e-6 * (double)(t_us - c->t_run_us), ref);
        return;
    }
    if (c->finished || c->t_ready_us < 0) {
        if (c->finished) set_pose(ref->e, ref->rot, s->end_e, s->end_rot);
        else set_pose(ref->e, ref->rot, s->start_e, s->start_rot);
        return;
    }
    /* READY before the run: the cosine blend of cycle.c from where the robot was enabled to the
     * trajectory's start, the rotation along the one turn phi from the one to the other,
     * R = exp([cb phi]x) R_ready, so omega = cb-dot phi in the base frame */
    double cb, cd, cdd;
    lindy_cycle_blend(c, t_us, &cb, &cd, &cdd);
    lindy_real_t phi[3], turn[3], dr[9];
    lindy_se3_rot_log(s->start_rot, s->ready_rot, phi);
    for (int i = 0; i < 3; i++) {
        const double dp = (double)(s->start_e[i] - s->ready_e[i]);
        ref->e[i] = (lindy_real_t)((double)s->ready_e[i] + cb * dp);
        ref->twist[i] = (lindy_real_t)(cd * dp);
        ref->twist_d[i] = (lindy_real_t)(cdd * dp);
        turn[i] = (lindy_real_t)(cb * (double)phi[i]);
        ref->twist[3 + i] = (lindy_real_t)(cd * (double)phi[i]);
        ref->twist_d[3 + i] = (lindy_real_t)(cdd * (double)phi[i]);
    }
    lindy_se3_rot_exp(turn, dr);
    for (int r = 0; r < 3; r++)
        for (int col = 0; col < 3; col++) {
            lindy_real_t v = 0;
            for (int j = 0; j < 3; j++) v += dr[3 * r + j] * s->ready_rot[3 * j + col];
            ref->rot[3 * r + col] = v;
        }
}

/* The twist from the encoders' rates, q-dot = M_q zeta (3.115), at the estimate's pose. The rates
 * are the backward difference of the positions with the second difference's half period, as the
 * four-axis cycle takes them (cycle.c measure: the velocity actual comes every 4th SYNC only). */
static int encoder_twist(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                         const lindy_real_t q[LINDY_NQ_MAX])
{
    const lindy_model_t *mo = m->model;
    const lindy_real_t T = US_TO_S(m->period_us);
    lindy_real_t qd[LINDY_NQ_MAX] = { 0 };
    for (int i = 0; i < mo->nleg; i++) {
        qd[i] = in->qd[i];
        if (c->have_q_prev >= 1) qd[i] = (q[i] - c->q_prev[i]) / T;
        if (c->have_q_prev >= 2) qd[i] += LINDY_R(0.5) * (q[i] - 2 * c->q_prev[i] + c->q_prev2[i]) / T;
    }
    memcpy(c->q_prev2, c->q_prev, sizeof c->q_prev2);
    memcpy(c->q_prev, q, sizeof c->q_prev);
    if (c->have_q_prev < 2) c->have_q_prev++;
    lindy_kin_t *k = &c->scratch.kin;
    lindy_real_t tw[6];
    int rc = lindy_kin_ikm_se3(mo, c->se3.est.e, c->se3.est.rot, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(mo, k_zero6, k);
    if (rc == LINDY_OK) rc = lindy_la_solve(tw, k->mq6, qd, mo->nleg, LINDY_R(1e-10), &c->scratch.work, NULL);
    if (rc != LINDY_OK || lindy_cycle_nonfinite(tw, 6)) {
        c->se3.twist_errors++;
        return rc != LINDY_OK ? rc : LINDY_ERR_NONFINITE;
    }
    memcpy(c->se3.est.twist, tw, sizeof tw);
    return LINDY_OK;
}

/* The estimate from the encoders alone: the FKM from the last estimate (or the start pose). */
static int encoder_pose(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_real_t q[LINDY_NQ_MAX],
                        const lindy_real_t guess_e[3], const lindy_real_t guess_rot[9])
{
    lindy_real_t e[3], rot[9];
    const int rc = lindy_fkm_se3(m->model, q, guess_e, guess_rot, NULL, &c->scratch.kin, &c->scratch.work, e, rot, NULL);
    if (rc != LINDY_OK) return rc;
    set_pose(c->se3.est.e, c->se3.est.rot, e, rot);
    return LINDY_OK;
}

/* Stages 1 and 2 (cycle_se3.h). The estimate is carried from its instant to the exposure's middle
 * with the command that acted over it, corrected there by one VVS step on every side the frames
 * showed, and carried to the cycle's instant; its twist is then the encoders'. */
static void vision(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                   const lindy_real_t q[LINDY_NQ_MAX], lindy_cycle_out_t *out)
{
    lindy_cycle_se3_t *s = &c->se3;
    out->frame_pred_err_px = -1;
    if (!c->started) {
        if (!in->all_seen) return;
        if (encoder_pose(m, c, q, s->start_e, s->start_rot) != LINDY_OK) return;
        s->est_t_us = in->t_us;
        memset(s->est.twist, 0, sizeof s->est.twist);
        c->started = 1;
        return;
    }
    lindy_edge_result_t *fits = c->scratch.stage.se3.fits;
    memset(fits, 0, sizeof c->scratch.stage.se3.fits);
    int64_t t_mid = 0;
    int sides = 0;
    const double t0 = m->timer ? m->timer(m->timer_user) : 0.0;
    for (int f = 0; f < LINDY_CYCLE_WINDOWS; f++) {
        const lindy_roipred_t *pr = lindy_cycle_fit_frame(m, c, in, f, out, &c->scratch.stage.se3.fit);
        if (!pr) continue;
        fits[pr->leg] = c->scratch.stage.se3.fit;
        sides += fits[pr->leg].side[0].found + fits[pr->leg].side[1].found;
        t_mid = (in->frame[f].exposure_start_us + in->frame[f].exposure_end_us) / 2;
    }
    if (m->timer) out->stage_us[0] = (lindy_real_t)(m->timer(m->timer_user) - t0);
    if (sides > 0) {
        const double t1 = m->timer ? m->timer(m->timer_user) : 0.0;
        carry(&s->est, s->acc_acting, US_TO_S(t_mid - s->est_t_us));
        lindy_real_t e[3], rot[9];
        set_pose(e, rot, s->est.e, s->est.rot);
        const int rc = lindy_vvs_se3_step(m->model, m->cam, fits, &m->vvs_se3, &c->scratch.kin,
                                          &c->scratch.stage.se3.vvs, e, rot, &s->vvs); /* (3.28)-(3.32), (3.44) */
        if (rc == LINDY_OK && !lindy_cycle_nonfinite(e, 3) && !lindy_cycle_nonfinite(rot, 9)) {
            set_pose(s->est.e, s->est.rot, e, rot);
            s->vvs_steps++;
        } else {
            s->vvs_errors++;
            out->obs_rc = rc != LINDY_OK ? rc : LINDY_ERR_NONFINITE;
        }
        s->est_t_us = t_mid;
        if (m->timer) out->stage_us[1] = (lindy_real_t)(m->timer(m->timer_user) - t1);
    }
    carry(&s->est, s->acc_acting, US_TO_S(in->t_us - s->est_t_us));
    s->est_t_us = in->t_us;
    if (c->sm.degraded) {
        /* encoder-only: the state is the FKM of the encoders, from the last estimate */
        lindy_real_t ge[3], gr[9];
        set_pose(ge, gr, s->est.e, s->est.rot);
        const int rc = encoder_pose(m, c, q, ge, gr);
        if (rc != LINDY_OK) out->obs_rc = rc;
    }
    const int rc = encoder_twist(m, c, in, q);
    if (rc != LINDY_OK && out->obs_rc == LINDY_OK) out->obs_rc = rc;
}

void lindy_cycle_se3_stages(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                            lindy_cycle_out_t *out)
{
    const lindy_model_t *mo = m->model;
    lindy_cycle_se3_t *s = &c->se3;
    /* 1. edge fit and 2. observer */
    vision(m, c, in, out->q, out);
    const int camera_ok = out->frame_fitted && out->frame_sides > 0;
    c->stale_prev = in->stale_mask;
    /* 3. the state and the reference at t + lead, when this cycle's forces act (cycle.h) */
    const int64_t t_apply = in->t_us + m->lead_us;
    lindy_se3_motion_t meas, ref;
    lindy_cycle_se3_estimate(c, t_apply, &meas);
    const int tracking = c->sm.state == LINDY_SM_RUN;
    lindy_real_t err_m = 0, err_rad = 0;
    if (tracking) {
        lindy_cycle_se3_reference(m, c, LINDY_ACT_TRACK, t_apply, &ref);
        lindy_real_t d2 = 0;
        for (int j = 0; j < 3; j++) d2 += (ref.e[j] - meas.e[j]) * (ref.e[j] - meas.e[j]);
        err_m = LINDY_SQRT(d2);
        err_rad = lindy_se3_rot_dist(ref.rot, meas.rot);
    }
    /* 4. supervision, on the workspace box's [E, theta] with theta the angle turned from the
     * base's orientation */
    static const lindy_real_t eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    const lindy_real_t pose4[4] = { meas.e[0], meas.e[1], meas.e[2], lindy_se3_rot_dist(meas.rot, eye) };
    const int bad = lindy_cycle_nonfinite(meas.e, 3) || lindy_cycle_nonfinite(meas.rot, 9) || lindy_cycle_nonfinite(meas.twist, 6) ||
                    lindy_cycle_nonfinite(out->q, mo->nleg);
    out->state_before = c->sm.state;
    const lindy_sm_action_t act = lindy_cycle_supervise(c, in, camera_ok, pose4, bad, tracking, err_m, err_rad);
    out->state_supervised = c->sm.state;
    if (c->started && !bad && (c->sm.state == LINDY_SM_READY || c->sm.state == LINDY_SM_RUN))
        set_pose(s->frozen_e, s->frozen_rot, meas.e, meas.rot); /* as the supervisor keeps its frozen pose */
    /* 5. control law */
    if (!(act == LINDY_ACT_TRACK && tracking)) lindy_cycle_se3_reference(m, c, act, t_apply, &ref);
    lindy_ctc_out_t *law = &out->law;
    memset(law, 0, sizeof *law);
    memcpy(s->acc_acting, s->acc, sizeof s->acc_acting);
    memset(s->acc, 0, sizeof s->acc);
    if (act == LINDY_ACT_HOLD || act == LINDY_ACT_TRACK || act == LINDY_ACT_BRAKE) {
        lindy_ctc_se3_out_t o;
        const double t0 = m->timer ? m->timer(m->timer_user) : 0.0;
        out->law_rc = lindy_ctc_se3_step(mo, &m->ctc_se3, &ref, &meas, &c->scratch.kin, &c->scratch.stage.se3_idm,
                                         &c->scratch.work, &o); /* (3.74)-(3.77) */
        if (m->timer) out->stage_us[2] = (lindy_real_t)(m->timer(m->timer_user) - t0);
        law->status = out->law_rc;
        law->space = LINDY_CTC_LCS;
        law->nsaturated = o.nsaturated;
        law->pos_err_m = o.err_m;
        law->theta_err_rad = o.err_rad;
        for (int i = 0; i < mo->nleg; i++) {
            law->tau[i] = o.tau[i];
            law->tau_idm[i] = o.tau_idm[i];
            law->saturated[i] = o.tau[i] != o.tau_idm[i];
        }
        /* the estimate's model is the commanded twist derivative, unless a force is clamped and
         * the command will not be realised */
        if (out->law_rc == LINDY_OK && o.nsaturated == 0) memcpy(s->acc, c->scratch.kin.pose6_dd, sizeof s->acc);
    }
    memcpy(out->tau, law->tau, sizeof out->tau);
    out->act = act;
}

void lindy_cycle_se3_roi(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                         lindy_cycle_out_t *out)
{
    const int slot = (int)((c->k + 2) % LINDY_CYCLE_REQ_RING);
    c->req[slot].cycle = -1;
    c->req[slot].nwin = 0;
    if (!c->started) return;
    const int64_t t_exp = in->t_us + 2 * m->period_us;
    lindy_se3_motion_t xp;
    lindy_cycle_se3_estimate(c, t_exp + m->exposure_us / 2, &xp); /* (3.48) */
    const int nwin = m->model->nleg;
    const int ik = lindy_kin_ikm_se3(m->model, xp.e, xp.rot, &c->scratch.kin);
    for (int w = 0; w < nwin; w++) {
        lindy_roipred_t *pr = &out->roi[w];
        const int rc = ik == LINDY_OK ? lindy_roi_predict_piston(m->model, m->cam, &m->roi, &c->scratch.kin, w, pr) /* (3.49) */
                                      : ik;
        out->roi_placed[w] = rc == LINDY_OK;
        out->roi_regrab[w] = 0;
        if (!out->roi_placed[w]) {
            c->unplaced++;
            lindy_cycle_placeholder(m, pr);
        }
        c->req[slot].placed[w] = out->roi_placed[w];
        c->req[slot].regrab[w] = 0;
        c->req[slot].pred[w] = *pr;
    }
    c->regrab_mask = 0; /* a lost piston's window is not asked again: every piston's comes the next cycle */
    out->roi_request = nwin;
    out->roi_start_us = t_exp;
    c->req[slot].cycle = c->k + 2;
    c->req[slot].nwin = nwin;
}

void lindy_cycle_se3_planned(lindy_cycle_t *c, int64_t t_us)
{
    if (c->t_ready_us == t_us) set_pose(c->se3.ready_e, c->se3.ready_rot, c->se3.frozen_e, c->se3.frozen_rot);
}

#else
typedef int lindy_cycle_se3_unused_t; /* the firmware leaves the free rotation out (robot_params.h) */
#endif /* LINDY_WITH_FREE_ROTATION */
