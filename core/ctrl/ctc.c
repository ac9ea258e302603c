/* Versatile computed-torque control (thesis 3.3); see ctc.h. */
#include "ctc.h"

#include <string.h>

#include "../dyn/idm.h"
#include "../lindy_vec.h"

#define NP LINDY_NPOSE
#define OMEGA_MAX LINDY_R(1000.0) /* rad/s: far beyond what a 500 Hz loop can follow */
#define ZETA_MAX LINDY_R(10.0)
#define RCOND LINDY_R(1e-9)

/* The direction fit is LINDY_CTC_NDIR_MAX x 4 (BS, ES); the joint law solves 4 x 4. */
_Static_assert(LINDY_CTC_NDIR_MAX <= LINDY_LA_MAX_ROWS && NP <= LINDY_LA_MAX_COLS, "CTC fit exceeds the LA capacity");

void lindy_ctc_defaults(lindy_ctc_opts_t *o)
{
    if (o == NULL) return;
    memset(o, 0, sizeof *o);
    o->space = LINDY_CTC_LCS;
    o->omega_radps = 60; /* DESIGN §5 [controller] */
    o->zeta = 1;
    o->torque_scale = 1;
    o->min_joint_cond = LINDY_R(0.1); /* the Quattro's workspace box stays above 0.84 */
}

static int in_range(lindy_real_t v, lindy_real_t lo, lindy_real_t hi) { return lindy_isfinite(v) && v > lo && v <= hi; }

int lindy_ctc_check_opts(const lindy_ctc_opts_t *o)
{
    if (o == NULL) return LINDY_ERR_ARG;
    if ((int)o->space < 0 || (int)o->space >= LINDY_CTC_NSPACES) return LINDY_ERR_ARG;
    if (!in_range(o->omega_radps, 0, OMEGA_MAX) || !in_range(o->zeta, 0, ZETA_MAX)) return LINDY_ERR_ARG;
    if (!in_range(o->torque_scale, 0, 1)) return LINDY_ERR_ARG;
    for (int i = 0; i < LINDY_CTL_NQ; i++)
        if (!lindy_isfinite(o->torque_limit_nm[i]) || o->torque_limit_nm[i] < 0) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->min_joint_cond) || o->min_joint_cond < 0 || o->min_joint_cond >= 1) return LINDY_ERR_ARG;
    return LINDY_OK;
}

int lindy_ctc_init(lindy_ctc_t *c, const lindy_model_t *m, const lindy_camera_t *cam, const lindy_ctc_opts_t *o,
                   lindy_scratch_t *scratch)
{
    lindy_ctc_opts_t opts;
    if (o) opts = *o;
    else lindy_ctc_defaults(&opts);
    if (c == NULL || m == NULL || scratch == NULL || lindy_ctc_check_opts(&opts) != LINDY_OK) return LINDY_ERR_ARG;
    if (m->nleg < 1 || m->nleg > LINDY_NQ_MAX) return LINDY_ERR_ARG;
    if (m->npose != LINDY_NPOSE) return LINDY_ERR_ARG; /* its errors and gains are in all of X4 */
    const int dirs = opts.space == LINDY_CTC_BS || opts.space == LINDY_CTC_ES;
    if (dirs && !lindy_ctc_dirs_supported(m)) return LINDY_ERR_ARG;
    if (opts.space == LINDY_CTC_ES && cam == NULL) return LINDY_ERR_ARG;
    lindy_real_t lim[LINDY_NQ_MAX] = { 0 };
    for (int i = 0; i < m->nleg; i++) {
        const lindy_actuator_params_t *a = &m->p.leg[i].act;
        const lindy_real_t peak = a->peak_torque_nm * a->gear_ratio; /* joint side */
        if (opts.torque_limit_nm[i] > peak) return LINDY_ERR_ARG;
        lim[i] = opts.torque_limit_nm[i] > 0 ? opts.torque_limit_nm[i] : opts.torque_scale * peak;
    }
    memset(c, 0, sizeof *c);
    c->model = m;
    c->cam = cam;
    c->scratch = scratch;
    c->o = opts;
    c->kp = opts.omega_radps * opts.omega_radps; /* (3.66) critically damped for zeta = 1 */
    c->kd = 2 * opts.zeta * opts.omega_radps;
    lindy_copy(c->tau_max, lim, LINDY_NQ_MAX);
    return LINDY_OK;
}

int lindy_ctc_set_payload(lindy_ctc_t *c, const lindy_pest_t *est, const lindy_regr_layout_t *layout, int izz)
{
    if (c == NULL || (izz & ~1)) return LINDY_ERR_ARG;
    c->pest = NULL;
    c->pest_layout = NULL;
    if (est == NULL) return LINDY_OK;
    if (!LINDY_PAYLOAD_EST) return LINDY_ERR_ARG; /* built without it: no scratch for its regressor */
    if (layout == NULL || layout->nq != c->model->nleg || lindy_pest_columns(layout, c->pest_col) != LINDY_OK)
        return LINDY_ERR_ARG;
    c->pest = est;
    c->pest_layout = layout;
    c->pest_izz = izz;
    return LINDY_OK;
}

const char *lindy_ctc_space_name(int space)
{
    /* a switch, not a table of pointers: that would need a relocated, writable-at-load section */
    switch (space) {
    case LINDY_CTC_LCS: return "lcs";
    case LINDY_CTC_BS: return "bs";
    case LINDY_CTC_ES: return "es";
    case LINDY_CTC_EE: return "ee";
    case LINDY_CTC_JOINT: return "joint";
    default: return "unknown";
    }
}

int lindy_ctc_space_parse(const char *name, lindy_ctc_space_t *space)
{
    if (name == NULL || space == NULL) return LINDY_ERR_ARG;
    for (int s = 0; s < LINDY_CTC_NSPACES; s++)
        if (strcmp(name, lindy_ctc_space_name(s)) == 0) {
            *space = (lindy_ctc_space_t)s;
            return LINDY_OK;
        }
    return LINDY_ERR_ARG;
}

//---------------------------------- inputs ---------------------------------------

static int check_inputs(const lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas)
{
    const lindy_model_t *m = c->model;
    if (!lindy_allfinite(ref->x, NP) || !lindy_allfinite(ref->xd, NP) || !lindy_allfinite(ref->xdd, NP))
        return LINDY_ERR_NONFINITE;
    if (!lindy_allfinite(meas->x, NP) || !lindy_allfinite(meas->xd, NP)) return LINDY_ERR_NONFINITE;
    if (c->o.space == LINDY_CTC_JOINT) {
        if (!lindy_allfinite(meas->q, m->nleg) || !lindy_allfinite(meas->qd, m->nleg)) return LINDY_ERR_NONFINITE;
        for (int i = 0; i < m->nleg; i++)
            if (meas->q[i] < m->p.leg[i].q_min_rad || meas->q[i] > m->p.leg[i].q_max_rad) return LINDY_ERR_ARG;
    }
    if (c->o.space == LINDY_CTC_ES) {
        if (meas->have_edges != 0 && meas->have_edges != 1) return LINDY_ERR_ARG;
        /* one source of measured edges at a time */
        if (meas->edge_legs < 0 || meas->edge_legs >= (1 << m->nleg) || (meas->have_edges && meas->edge_legs))
            return LINDY_ERR_ARG;
        for (int i = 0; i < m->nleg; i++)
            if (meas->edge_rod[i] != 0 && meas->edge_rod[i] != 1) return LINDY_ERR_ARG;
        const int nn = 6 * m->nleg;
        if (meas->have_edges && (!lindy_allfinite(meas->edges, nn) || !lindy_allfinite(meas->edges_d, nn)))
            return LINDY_ERR_NONFINITE;
        for (int i = 0; i < m->nleg; i++)
            if ((meas->edge_legs >> i & 1) && !lindy_allfinite(meas->edge_off + 6 * i, 6)) return LINDY_ERR_NONFINITE;
    }
    return LINDY_OK;
}

/* Kinematic state with the singularity margin of ctc.h. */
static int state_at(const lindy_ctc_t *c, const lindy_real_t *x, const lindy_real_t *xd, const lindy_real_t *xdd,
                    lindy_kin_t *k)
{
    int rc = xd ? lindy_kin_state(c->model, x, xd, xdd, k) : lindy_kin_ikm(c->model, x, k);
    if (rc != LINDY_OK) return rc;
    for (int i = 0; i < c->model->nleg; i++)
        if (c->model->p.leg[i].type == LINDY_LEG_RSS && k->joint_cond[i] < c->o.min_joint_cond) return LINDY_ERR_SINGULAR;
    return LINDY_OK;
}

//---------------------------------- control laws ---------------------------------

/* LCS and EE: (3.75)-(3.79). */
static int law_lcs(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    real_t w[NP], e2 = 0;
    for (int j = 0; j < NP; j++) {
        const real_t e = ref->x[j] - meas->x[j], ed = ref->xd[j] - meas->xd[j]; /* (3.75) */
        w[j] = ref->xdd[j] + c->kp * e + c->kd * ed;                         /* (3.76) */
        e2 += e * e;
    }
    /* the reference is only checked: reachable and away from singularities */
    int rc = state_at(c, ref->x, NULL, NULL, &c->scratch->kin);
    /* u = M-dot X-dot + M omega (3.77)-(3.78) is the second-order kinematics with X4-ddot = omega */
    if (rc == LINDY_OK) rc = state_at(c, meas->x, meas->xd, w, &c->scratch->kin);
    out->ncv = NP;
    lindy_copy(out->omega, w, NP);
    lindy_copy(out->pose_acc, w, NP);
    out->err_norm = LINDY_SQRT(e2);
    return rc;
}

/* JOINT: computed torque on q-ddot, mapped through (3.115)-(3.116). */
static int law_joint(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    static const real_t zero[NP] = { 0, 0, 0, 0 };
    const lindy_model_t *m = c->model;
    lindy_kin_t *k = &c->scratch->kin;
    /* The reference's joint motion is kept before the kin holds the current state. */
    int rc = state_at(c, ref->x, ref->xd, ref->xdd, k);
    if (rc != LINDY_OK) return rc;
    real_t qr[LINDY_NQ_MAX], qdr[LINDY_NQ_MAX], qddr[LINDY_NQ_MAX];
    lindy_copy(qr, k->q, m->nleg);
    lindy_copy(qdr, k->qd, m->nleg);
    lindy_copy(qddr, k->qdd, m->nleg);
    rc = state_at(c, meas->x, meas->xd, zero, k); /* qdd = M_q-dot X-dot */
    if (rc != LINDY_OK) return rc;
    real_t rhs[LINDY_NQ_MAX], e2 = 0;
    for (int i = 0; i < m->nleg; i++) {
        const real_t e = qr[i] - meas->q[i], ed = qdr[i] - meas->qd[i];
        out->omega[i] = qddr[i] + c->kp * e + c->kd * ed;
        rhs[i] = out->omega[i] - c->scratch->kin.qdd[i];
        e2 += e * e;
    }
    out->ncv = m->nleg;
    out->err_norm = LINDY_SQRT(e2);
    rc = lindy_la_solve(out->pose_acc, c->scratch->kin.mq, rhs, NP, RCOND, &c->scratch->work, NULL);
    if (rc != LINDY_OK) return rc == LINDY_ERR_NONFINITE ? rc : LINDY_ERR_SINGULAR;
    return lindy_kin_dkm2(m, out->pose_acc, &c->scratch->kin);
}

/* Diagnostic pose acceleration of direction accelerations u: min |M_X a - (u - M_X-dot X-dot)|. */
static int dirs_fit(lindy_ctc_t *c, lindy_ctc_out_t *out)
{
    const lindy_model_t *m = c->model;
    const int nd = lindy_ctc_ndirs(m);
    real_t rhs[LINDY_CTC_NDIR_MAX], mx[LINDY_CTC_NDIR_MAX * NP];
    const lindy_kin_t *k = &c->scratch->kin;
    const lindy_ctc_work_t *w = &c->scratch->stage.ctc;
    for (int j = 0; j <= 2 * m->nleg; j++) lindy_copy(mx + 3 * j * NP, k->comp[lindy_ctc_dir_comp(m, j)].m4, 3 * NP);
    for (int r = 0; r < nd; r++) rhs[r] = w->u[r] - w->xdd0[r];
    int rc = lindy_la_lstsq(out->pose_acc, mx, rhs, nd, NP, RCOND, &c->scratch->work, NULL);
    return rc == LINDY_OK || rc == LINDY_ERR_NONFINITE ? rc : LINDY_ERR_SINGULAR;
}

/* Both states for BS and ES: the reference at its acceleration, the current one at zero
 * pose acceleration, so that its direction accelerations are M_X-dot X-dot (3.114). The
 * two pass through the one scratch kin in turn, and with edges through the one edge
 * space: the reference's directions (BS) or N*, N*-dot, N*-ddot (ES) are taken out
 * before the current state replaces it. */
static int dirs_states(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, int edges)
{
    static const real_t zero[NP] = { 0, 0, 0, 0 };
    const lindy_model_t *m = c->model;
    lindy_kin_t *k = &c->scratch->kin;
    lindy_ctc_work_t *w = &c->scratch->stage.ctc;
    int rc = state_at(c, ref->x, ref->xd, ref->xdd, k);
    if (rc == LINDY_OK && edges) rc = lindy_ctc_edges_of(m, c->cam, k, meas->edge_rod, &w->phase.edges.cur, &c->scratch->work);
    if (rc == LINDY_OK && edges) rc = lindy_ctc_edge_ref_of(&w->phase.edges.cur, &w->phase.edges.ref);
    if (rc == LINDY_OK && !edges)
        rc = lindy_ctc_dirs_get(m, k, w->phase.dirs.ref[0], w->phase.dirs.ref[1], w->phase.dirs.ref[2]);
    if (rc == LINDY_OK) rc = state_at(c, meas->x, meas->xd, zero, k);
    if (rc == LINDY_OK)
        rc = lindy_ctc_dirs_get(m, k, edges ? NULL : w->phase.dirs.cur[0], edges ? NULL : w->phase.dirs.cur[1], w->xdd0);
    if (rc == LINDY_OK && edges) rc = lindy_ctc_edges_of(m, c->cam, k, meas->edge_rod, &w->phase.edges.cur, &c->scratch->work);
    return rc;
}

/* BS: (3.72)-(3.73), u = omega. */
static int law_bs(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    int rc = dirs_states(c, ref, meas, 0);
    if (rc != LINDY_OK) return rc;
    lindy_ctc_work_t *w = &c->scratch->stage.ctc;
    const real_t(*xr)[LINDY_CTC_NDIR_MAX] = w->phase.dirs.ref, (*xc)[LINDY_CTC_NDIR_MAX] = w->phase.dirs.cur;
    const int nd = lindy_ctc_ndirs(c->model);
    real_t e2 = 0;
    for (int r = 0; r < nd; r++) {
        const real_t e = xr[0][r] - xc[0][r], ed = xr[1][r] - xc[1][r]; /* (3.72) */
        w->u[r] = xr[2][r] + c->kp * e + c->kd * ed;                   /* (3.73) */
        e2 += e * e;
    }
    out->ncv = nd;
    lindy_copy(out->omega, w->u, nd);
    out->err_norm = LINDY_SQRT(e2);
    rc = dirs_fit(c, out);
    if (rc == LINDY_OK) rc = lindy_ctc_dirs_set_accel(c->model, &c->scratch->kin, w->u);
    return rc;
}

/* The ES law on the edge spaces dirs_states() left, with the measured edges when given;
 * kept out of line so that the normalized edges are not on the stack while the edge
 * spaces are built. */
static LINDY_NOINLINE int es_law(lindy_ctc_t *c, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    lindy_ctc_work_t *w = &c->scratch->stage.ctc;
    const real_t *nm = NULL, *ndm = NULL;
    real_t nmeas[2][LINDY_CTC_NN];
    if (meas->have_edges) {
        int rc = lindy_ctc_edges_normalize(c->cam, &w->phase.edges.cur, meas->edges, meas->edges_d, nmeas[0], nmeas[1]);
        if (rc != LINDY_OK) return rc;
        nm = nmeas[0];
        ndm = nmeas[1];
    } else if (meas->edge_legs) {
        /* sequential: the measured offset moves with the virtual edge, so N-dot is the
         * virtual one (ctc.h) */
        const lindy_ctc_edges_t *cur = &w->phase.edges.cur;
        for (int j = 0; j < 6 * c->model->nleg; j++)
            nmeas[0][j] = cur->n[j] + ((meas->edge_legs >> (j / 6) & 1) ? meas->edge_off[j] : 0);
        nm = nmeas[0];
    }
    int rc = lindy_ctc_edge_law(c->cam, &w->phase.edges.ref, &w->phase.edges.cur, nm, ndm, w->xdd0, c->kp, c->kd,
                                out->omega, w->u);
    if (rc != LINDY_OK) return rc;
    const int nn = 6 * c->model->nleg;
    real_t e2 = 0;
    for (int j = 0; j < nn; j++) {
        const real_t e = w->phase.edges.ref.n[j] - (nm ? nm[j] : w->phase.edges.cur.n[j]);
        e2 += e * e;
    }
    out->ncv = nn;
    out->err_norm = LINDY_SQRT(e2);
    return LINDY_OK;
}

/* ES: (3.80)-(3.91). */
static int law_es(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    int rc = dirs_states(c, ref, meas, 1);
    if (rc == LINDY_OK) rc = es_law(c, meas, out);
    if (rc == LINDY_OK) rc = dirs_fit(c, out);
    if (rc == LINDY_OK) rc = lindy_ctc_dirs_set_accel(c->model, &c->scratch->kin, c->scratch->stage.ctc.u);
    return rc;
}

//---------------------------------- the step --------------------------------------

/* Independent clamping of every motor to its limit (see ctc.h). */
static void saturate(const lindy_ctc_t *c, lindy_ctc_out_t *out)
{
    for (int i = 0; i < c->model->nleg; i++) {
        const real_t t = out->tau_idm[i], lim = c->tau_max[i];
        out->tau[i] = t > lim ? lim : (t < -lim ? -lim : t);
        out->saturated[i] = out->tau[i] != t;
        out->nsaturated += out->saturated[i];
    }
}

static int step(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    if (c == NULL || c->model == NULL || ref == NULL || meas == NULL) return LINDY_ERR_ARG;
    int rc = check_inputs(c, ref, meas);
    if (rc != LINDY_OK) return rc;
    real_t de[3];
    lindy_v3_sub(de, ref->x, meas->x);
    out->pos_err_m = lindy_v3_norm(de);
    out->theta_err_rad = LINDY_FABS(ref->x[3] - meas->x[3]);
    switch (c->o.space) {
    case LINDY_CTC_LCS:
    case LINDY_CTC_EE: rc = law_lcs(c, ref, meas, out); break;
    case LINDY_CTC_BS: rc = law_bs(c, ref, meas, out); break;
    case LINDY_CTC_ES: rc = law_es(c, ref, meas, out); break;
    case LINDY_CTC_JOINT: rc = law_joint(c, ref, meas, out); break;
    default: rc = LINDY_ERR_ARG; break;
    }
    lindy_idm_t *idm = &c->scratch->stage.ctc.phase.idm;
    if (rc == LINDY_OK) rc = lindy_idm(c->model, &c->scratch->kin, idm, &c->scratch->work); /* (3.71) */
    if (rc != LINDY_OK) return rc;
    lindy_copy(out->tau_idm, idm->tau, c->model->nleg);
#if LINDY_PAYLOAD_EST
    if (c->pest) {
        /* the estimated payload's torques at the state the IDM took (the kin still holds it,
         * order 2): Gamma = Y pi is linear in pi (regressor.h, (2.175)), so the payload adds
         * Y_p theta_hat; the regressor overlays the IDM's work, done with */
        lindy_regr_t *rg = &c->scratch->stage.regr;
        rc = lindy_regressor_columns(c->model, &c->scratch->kin, c->pest_layout, c->pest_col, c->pest_izz ? 2 : 1, rg);
        if (rc != LINDY_OK) return rc;
        const int np = c->pest_layout->np;
        for (int i = 0; i < c->model->nleg; i++) {
            out->tau_idm[i] += rg->y[np * i + c->pest_col[0]] * c->pest->theta[0];
            if (c->pest_izz) out->tau_idm[i] += rg->y[np * i + c->pest_col[1]] * c->pest->theta[1];
        }
    }
#endif
    saturate(c, out);
    return LINDY_OK;
}

int lindy_ctc_step(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out)
{
    if (out == NULL) return LINDY_ERR_ARG;
    memset(out, 0, sizeof *out);
    out->space = c ? c->o.space : LINDY_CTC_LCS;
    int rc = step(c, ref, meas, out);
    out->status = rc;
    if (rc != LINDY_OK) {
        lindy_zero(out->tau, LINDY_NQ_MAX);
        lindy_zero(out->tau_idm, LINDY_NQ_MAX);
        memset(out->saturated, 0, sizeof out->saturated);
        out->nsaturated = 0;
        if (c) c->errors++;
        return rc;
    }
    c->steps++;
    if (out->nsaturated) c->saturated_steps++;
    return LINDY_OK;
}
