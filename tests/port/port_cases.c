/* The golden-vector cases (see port_cases.h). */
#include "port_cases.h"

#include <string.h>

#include "dyn/idm.h"
#include "kin/fkm.h"
#include "la/la.h"
#include "port_inputs.h"
#include "port_lockstep.h"

/* Scales of the quantities that can be near zero (port_emit_scaled): velocities on that of
 * the motion (1 m/s, and rad/s for theta; the thesis circle runs at 2 m/s), which at rest
 * are noise of 1e-4, and image errors on one pixel. */
#define UNIT_SPEED 1.0
#define UNIT_PX 1.0

static lindy_edge_result_t g_fit; /* the edge and VVS cases' fit, outside the cycle */

static lindy_real_t real_of(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return (lindy_real_t)d;
}

static void reals_of(lindy_real_t *out, const uint64_t *in, int n)
{
    for (int i = 0; i < n; i++) out[i] = real_of(in[i]);
}

static void emit_int(int c, long v)
{
    const lindy_real_t r = (lindy_real_t)v;
    port_emit(c, &r, 1);
}

static void emit_ints(int c, const long *v, int n)
{
    lindy_real_t r[16];
    for (int i = 0; i < n && i < 16; i++) r[i] = (lindy_real_t)v[i];
    port_emit(c, r, n < 16 ? n : 16);
}

static void case_kin(port_fw_t *fw)
{
    const lindy_model_t *m = &fw->model;
    lindy_kin_t *k = &fw->cy.scratch.kin;
    lindy_la_work_t *w = &fw->cy.scratch.work;
    for (int n = 0; n < PORT_NPOSE; n++) {
        const port_in_pose_t *p = &port_in_poses[n];
        lindy_real_t x[4], xd[4], xdd[4], q[4], pose[4];
        reals_of(x, p->x, 4);
        reals_of(xd, p->xd, 4);
        reals_of(xdd, p->xdd, 4);
        reals_of(q, p->q, 4);
        emit_int(PORT_CASE_IKM, lindy_kin_ikm(m, x, k));
        port_emit(PORT_CASE_IKM, k->q, 4);
        port_emit(PORT_CASE_IKM, &k->b[0][0], 3 * LINDY_MAX_LEGS);
        port_emit(PORT_CASE_IKM, k->joint_cond, LINDY_MAX_LEGS);

        lindy_fkm_info_t info;
        emit_int(PORT_CASE_FKM, lindy_fkm(m, q, m->p.home, NULL, k, w, pose, &info));
        port_emit(PORT_CASE_FKM, pose, 4);
        emit_int(PORT_CASE_FKM, info.iterations);

        emit_int(PORT_CASE_DKM, lindy_kin_state(m, x, xd, xdd, k));
        port_emit(PORT_CASE_DKM, k->qd, 4);
        port_emit(PORT_CASE_DKM, k->qdd, 4);
        port_emit(PORT_CASE_DKM, k->mq, 16);
        lindy_real_t mqd[LINDY_NQ_MAX * 4] = { 0 };
        (void)lindy_kin_mq_dot(m, k, mqd);
        port_emit(PORT_CASE_DKM, mqd, 16);
        port_emit(PORT_CASE_DKM, &k->lb6[0][0], 18 * LINDY_MAX_LEGS);

        lindy_idm_t *idm = &fw->cy.scratch.stage.ctc.phase.idm;
        emit_int(PORT_CASE_IDM, lindy_idm(m, k, idm, w));
        port_emit(PORT_CASE_IDM, idm->tau, 4);
        port_emit(PORT_CASE_IDM, idm->a, 16);
        port_emit(PORT_CASE_IDM, idm->b, 4);
    }
}

static void emit_fit(int c, const lindy_edge_result_t *r)
{
    for (int s = 0; s < 2; s++) {
        const lindy_edge_side_t *sd = &r->side[s];
        emit_int(c, sd->found);
        emit_int(c, sd->npoints);
        emit_int(c, sd->ninliers);
        if (!sd->found) continue;
        port_emit(c, sd->n, 3);
        port_emit(c, &sd->rms_px, 1);
        port_emit(c, &sd->uv[0][0], 2 * sd->npoints);
        port_emit(c, sd->weight, sd->npoints);
    }
}

/* The recorded frame of cycle n, when it answers a placed request, and its fit. */
static int frame_fit(const port_fw_t *fw, int n, int *rc)
{
    const port_in_cycle_t *c = &port_in_cycles[n];
    if (!c->frame || !c->placed) return 0;
    const lindy_roi_t roi = { c->pix, c->x0, c->y0, PORT_ROI, PORT_ROI };
    lindy_real_t pred[2][3];
    reals_of(pred[0], c->pred[0], 3);
    reals_of(pred[1], c->pred[1], 3);
    *rc = lindy_edge_fit(&fw->cam, &roi, (const lindy_real_t(*)[3])pred, &fw->cm.edge, &g_fit);
    return 1;
}

static void case_edge(port_fw_t *fw)
{
    for (int n = 0; n < PORT_NCYCLE; n++) {
        int rc;
        if (!frame_fit(fw, n, &rc)) continue;
        emit_int(PORT_CASE_EDGE, rc);
        emit_fit(PORT_CASE_EDGE, &g_fit);
    }
}

/* Observer updates from the image alone, started from the encoders of cycle 0: one step per
 * fitted frame, at its exposure mid-time, as the cycle pushes it. */
static int case_vvs(port_fw_t *fw)
{
    lindy_obs_opts_t oo = fw->cm.obs;
    oo.fusion = 0;
    lindy_obs_t *ob = &fw->cy.obs;
    lindy_real_t q0[4];
    reals_of(q0, port_in_cycles[0].q, 4);
    if (lindy_obs_init(ob, &fw->model, &fw->cam, &oo, &fw->cy.scratch) != LINDY_OK ||
        lindy_obs_start(ob, port_in_cycles[0].t_us, q0, NULL, fw->cy.start_pose) != LINDY_OK)
        return -1;
    for (int n = 0; n < PORT_NCYCLE; n++) {
        int rc;
        if (!frame_fit(fw, n, &rc)) continue;
        const port_in_cycle_t *c = &port_in_cycles[n];
        if (rc == LINDY_OK) rc = lindy_obs_push(ob, c->leg, c->rod, c->t_us + fw->cm.exposure_us / 2, &g_fit);
        const lindy_obs_input_t oin = { NULL, c->t_us, NULL };
        if (rc == LINDY_OK) rc = lindy_obs_update(ob, &oin);
        emit_int(PORT_CASE_VVS, rc);
        port_emit(PORT_CASE_VVS, ob->x, 4);
        port_emit_scaled(PORT_CASE_VVS, ob->xd, 4, UNIT_SPEED);
        port_emit_scaled(PORT_CASE_VVS, &ob->stats.resid_px, 1, UNIT_PX);
    }
    return 0;
}

/* CTC steps on the true state of the lockstep run, off by a fixed small error. */
static void case_ctc(port_fw_t *fw)
{
    static const lindy_real_t dx[4] = { LINDY_R(1e-3), LINDY_R(-5e-4), LINDY_R(2e-4), LINDY_R(3e-3) };
    for (int n = 0; n < PORT_NCYCLE; n++) {
        const port_in_cycle_t *c = &port_in_cycles[n];
        lindy_ctc_ref_t ref;
        reals_of(ref.x, c->x, 4);
        reals_of(ref.xd, c->xd, 4);
        reals_of(ref.xdd, c->xdd, 4);
        lindy_ctc_meas_t meas;
        memset(&meas, 0, sizeof meas);
        for (int j = 0; j < 4; j++) {
            meas.x[j] = ref.x[j] + dx[j];
            meas.xd[j] = ref.xd[j] * LINDY_R(0.9);
        }
        lindy_ctc_out_t out;
        emit_int(PORT_CASE_CTC, lindy_ctc_step(&fw->cy.ctc, &ref, &meas, &out));
        port_emit(PORT_CASE_CTC, out.tau, 4);
        port_emit(PORT_CASE_CTC, out.tau_idm, 4);
        port_emit(PORT_CASE_CTC, out.omega, out.ncv);
    }
}

/* What the HAL hands the cycle at cycle n of the recorded run. */
static void cycle_input(const port_fw_t *fw, int n, lindy_cycle_in_t *in)
{
    const port_in_cycle_t *c = &port_in_cycles[n];
    memset(in, 0, sizeof *in);
    in->t_us = c->t_us;
    reals_of(in->q, c->q, 4);
    reals_of(in->qd, c->qd, 4);
    reals_of(in->tau_nm, c->tau, 4);
    in->all_seen = 1;
    in->drives_enabled = c->enabled;
    in->drives_off = !c->enabled;
    in->sync_gap_us = in->setpoint_age_us = fw->cm.period_us;
    if (!c->frame) return;
    in->frame[0].present = 1;
    in->frame[0].cycle = n;
    in->frame[0].pixels = c->pix;
    in->frame[0].x = c->x0;
    in->frame[0].y = c->y0;
    in->frame[0].w = in->frame[0].h = PORT_ROI;
    in->frame[0].exposure_start_us = c->t_us;
    in->frame[0].exposure_end_us = c->t_us + fw->cm.exposure_us;
}

/* Every stage's result: the states and decisions exactly, then the estimate, the state the
 * law took, the torque, the frame's prediction error and the next window's prediction. */
static void emit_cycle(int rc, const lindy_cycle_t *cy, const lindy_cycle_out_t *o)
{
    const long flow[] = { rc, o->state_before, o->state_supervised, o->state, o->act, o->nan_guarded,
                          o->frame_fitted, o->frame_fit_rc, o->frame_sides, o->obs_rc, o->law_rc,
                          o->law.nsaturated, o->roi_request, o->roi_placed[0], o->roi[0].leg, o->roi[0].rod };
    emit_ints(PORT_CASE_CYCLE, flow, (int)(sizeof flow / sizeof flow[0]));
    port_emit(PORT_CASE_CYCLE, cy->obs.x, 4);
    port_emit_scaled(PORT_CASE_CYCLE, cy->obs.xd, 4, UNIT_SPEED);
    port_emit(PORT_CASE_CYCLE, o->meas.x, 4);
    port_emit_scaled(PORT_CASE_CYCLE, o->meas.xd, 4, UNIT_SPEED);
    port_emit(PORT_CASE_CYCLE, o->tau, 4);
    if (o->frame_fitted) port_emit_scaled(PORT_CASE_CYCLE, &o->frame_pred_err_px, 1, UNIT_PX);
    if (o->roi_placed[0]) {
        port_emit(PORT_CASE_CYCLE, o->roi[0].center_uv, 2);
        port_emit(PORT_CASE_CYCLE, &o->roi[0].pred[0][0], 6);
    }
}

static void case_cycle(port_fw_t *fw)
{
    for (int n = 0; n < PORT_NCYCLE; n++) {
        lindy_cycle_in_t in;
        lindy_cycle_out_t out;
        cycle_input(fw, n, &in);
        port_cycle_begin();
        const int rc = lindy_cycle_step(&fw->cm, &fw->cy, &in, &out);
        port_cycle_end();
        emit_cycle(rc, &fw->cy, &out);
    }
}

int port_run_cases(port_fw_t *fw)
{
    port_fw_opts_t o;
    port_lockstep_opts(&o);
    if (port_fw_init(fw, &o, NULL) != LINDY_OK) return -1;
    case_kin(fw);
    case_edge(fw);
    if (case_vvs(fw) != 0) return -1;
    if (port_fw_init(fw, &o, NULL) != LINDY_OK) return -1;
    case_ctc(fw);
    if (port_fw_init(fw, &o, NULL) != LINDY_OK || lindy_cycle_booted(&fw->cy, 0) != LINDY_OK) return -1;
    case_cycle(fw);
    return PORT_NCASES;
}
