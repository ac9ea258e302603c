/* The golden-vector cases (see port_cases.h). */
#include "port_cases.h"

#include <string.h>

#include "dyn/idm.h"
#include "kin/fkm.h"
#include "la/la.h"
#include "port_inputs.h"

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

static void cycle_in(int n, port_cycle_in_t *in)
{
    const port_in_cycle_t *c = &port_in_cycles[n];
    in->roi = (lindy_roi_t){ c->pix, c->x, c->y, PORT_ROI, PORT_ROI };
    in->leg = c->leg;
    reals_of(in->pred[0], c->pred[0], 3);
    reals_of(in->pred[1], c->pred[1], 3);
    in->t_us = c->t_us;
    reals_of(in->q, c->q, 4);
    reals_of(in->ref.x, c->ref_x, 4);
    reals_of(in->ref.xd, c->ref_xd, 4);
    reals_of(in->ref.xdd, c->ref_xdd, 4);
}

static void case_kin(port_fw_t *fw)
{
    const lindy_model_t *m = &fw->model;
    lindy_kin_t *k = &fw->scratch.kin;
    lindy_la_work_t *w = &fw->scratch.work;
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

        lindy_idm_t *idm = &fw->scratch.stage.ctc.phase.idm;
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

static void case_edge(port_fw_t *fw)
{
    port_cycle_in_t in;
    for (int n = 0; n < PORT_NCYCLE; n++) {
        cycle_in(n, &in);
        emit_int(PORT_CASE_EDGE, lindy_edge_fit(&fw->cam, &in.roi, (const lindy_real_t(*)[3])in.pred, &fw->eo, &fw->fit));
        emit_fit(PORT_CASE_EDGE, &fw->fit);
    }
}

/* Observer updates from the image alone: one single-iteration VVS step per ROI. */
static void case_vvs(port_fw_t *fw)
{
    port_cycle_in_t in;
    for (int n = 0; n < PORT_NCYCLE; n++) {
        cycle_in(n, &in);
        int rc = lindy_edge_fit(&fw->cam, &in.roi, (const lindy_real_t(*)[3])in.pred, &fw->eo, &fw->fit);
        if (rc == LINDY_OK) rc = lindy_obs_push(&fw->obs, in.leg, 0, in.t_us, &fw->fit);
        const lindy_obs_input_t oin = { NULL, in.t_us, NULL };
        if (rc == LINDY_OK) rc = lindy_obs_update(&fw->obs, &oin);
        emit_int(PORT_CASE_VVS, rc);
        port_emit(PORT_CASE_VVS, fw->obs.x, 4);
        port_emit(PORT_CASE_VVS, fw->obs.xd, 4);
        port_emit(PORT_CASE_VVS, &fw->obs.stats.resid_px, 1);
    }
}

/* CTC steps on the true state of the lockstep run, off by a fixed small error. */
static void case_ctc(port_fw_t *fw)
{
    port_cycle_in_t in;
    static const lindy_real_t dx[4] = { LINDY_R(1e-3), LINDY_R(-5e-4), LINDY_R(2e-4), LINDY_R(3e-3) };
    for (int n = 0; n < PORT_NCYCLE; n++) {
        cycle_in(n, &in);
        lindy_ctc_meas_t meas;
        memset(&meas, 0, sizeof meas);
        for (int j = 0; j < 4; j++) {
            meas.x[j] = in.ref.x[j] + dx[j];
            meas.xd[j] = in.ref.xd[j] * LINDY_R(0.9);
        }
        lindy_ctc_out_t out;
        emit_int(PORT_CASE_CTC, lindy_ctc_step(&fw->ctc, &in.ref, &meas, &out));
        port_emit(PORT_CASE_CTC, out.tau, 4);
        port_emit(PORT_CASE_CTC, out.tau_idm, 4);
        port_emit(PORT_CASE_CTC, out.omega, out.ncv);
    }
}

static void case_cycle(port_fw_t *fw)
{
    port_cycle_in_t in;
    for (int n = 0; n < PORT_NCYCLE; n++) {
        cycle_in(n, &in);
        lindy_ctc_out_t out;
        port_cycle_begin();
        const int rc = port_fw_cycle(fw, &in, &out);
        port_cycle_end();
        emit_int(PORT_CASE_CYCLE, rc);
        port_emit(PORT_CASE_CYCLE, fw->fit.side[0].n, 3);
        port_emit(PORT_CASE_CYCLE, fw->fit.side[1].n, 3);
        port_emit(PORT_CASE_CYCLE, fw->obs.x, 4);
        port_emit(PORT_CASE_CYCLE, fw->obs.xd, 4);
        port_emit(PORT_CASE_CYCLE, out.tau, 4);
    }
}

int port_run_cases(port_fw_t *fw)
{
    lindy_real_t q0[4];
    reals_of(q0, port_in_q0, 4);
    if (port_fw_init(fw, q0, 0) != LINDY_OK) return -1;
    case_kin(fw);
    case_edge(fw);
    case_vvs(fw);
    if (port_fw_init(fw, q0, 0) != LINDY_OK) return -1;
    case_ctc(fw);
    if (port_fw_init(fw, q0, 1) != LINDY_OK) return -1;
    case_cycle(fw);
    return PORT_NCASES;
}
