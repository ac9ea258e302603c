/* The cycle's on-line payload estimate; see cycle_payload.h. */
#include "cycle_payload.h"

#include <string.h>

#include "dyn/idm.h"
#include "kin/fkm.h"
#include "lindy_vec.h"

void lindy_cycle_pest_defaults(lindy_cycle_pest_opts_t *o)
{
    if (o == NULL) return;
    memset(o, 0, sizeof *o);
    o->use = 1;
    lindy_pest_defaults(&o->est);
    /* a prior of +-1 kg, not the estimator's +-2: the first rows after a hold (none is taken at
     * rest, qd_min) moved a +-2 kg prior by 0.3 kg on one Lissajous start, +-1 kg by 0.12 kg;
     * the settling after a change is the same (14 ms) */
    o->est.p0 = LINDY_R(1.0);
    o->est.p_max = 2 * o->est.p0;
    o->delay_periods = LINDY_R(1.1);
    o->instrument = 0;
    o->qd_min = LINDY_R(0.3);
}

int lindy_cycle_pest_check(const lindy_cycle_pest_opts_t *o)
{
    if (o == NULL || (o->on & ~1) || (o->use & ~1) || (o->instrument & ~1) || (o->use_izz & ~1)) return LINDY_ERR_ARG;
    if (!o->on) return LINDY_OK;
    if (!LINDY_PAYLOAD_EST) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->delay_periods) || o->delay_periods < 0 || o->delay_periods > LINDY_CYCLE_PEST_DELAY_MAX)
        return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->qd_min) || o->qd_min < 0 || o->qd_min > LINDY_CYCLE_PEST_QD_MAX) return LINDY_ERR_ARG;
    return lindy_pest_check_opts(&o->est);
}

#if LINDY_PAYLOAD_EST
/* The tent 1 - |s| over [-1, 1] integrated from -1 to s (s in periods from t_k-1). */
static lindy_real_t tent_cdf(lindy_real_t s)
{
    if (s <= -1) return 0;
    if (s >= 1) return 1;
    return s <= 0 ? LINDY_R(0.5) * (s + 1) * (s + 1) : 1 - LINDY_R(0.5) * (1 - s) * (1 - s);
}

int lindy_cycle_pest_init(lindy_cycle_pest_t *p, const lindy_cycle_pest_opts_t *o, const lindy_model_t *m)
{
    if (p == NULL || m == NULL || lindy_cycle_pest_check(o) != LINDY_OK) return LINDY_ERR_ARG;
    memset(p, 0, sizeof *p);
    if (lindy_pest_init(&p->est, &o->est, NULL) != LINDY_OK) return LINDY_ERR_ARG;
    if (lindy_regr_layout(m, &p->layout) != LINDY_OK || lindy_pest_columns(&p->layout, p->col) != LINDY_OK)
        return LINDY_ERR_ARG;
    /* command k - 1 - m acts over [D - m, D - m + 1) periods from t_k-1 */
    for (int j = 0; j < LINDY_CYCLE_PEST_CMDS; j++) {
        const lindy_real_t lo = o->delay_periods - (lindy_real_t)j;
        p->w[j] = tent_cdf(lo + 1) - tent_cdf(lo);
    }
    return LINDY_OK;
}

void lindy_cycle_pest_command(lindy_cycle_pest_t *p, const lindy_real_t tau[LINDY_NQ_MAX], int ok)
{
    memmove(p->cmd[1], p->cmd[0], sizeof p->cmd[0] * (LINDY_CYCLE_PEST_CMDS - 1));
    memmove(p->cmd_ok + 1, p->cmd_ok, sizeof p->cmd_ok[0] * (LINDY_CYCLE_PEST_CMDS - 1));
    memcpy(p->cmd[0], tau, sizeof p->cmd[0]);
    p->cmd_ok[0] = ok && lindy_allfinite(tau, LINDY_CTL_NQ);
}

int lindy_cycle_pest_step(lindy_cycle_pest_t *p, const lindy_cycle_pest_opts_t *o, const lindy_model_t *m, lindy_scratch_t *s,
                          const lindy_real_t q[LINDY_NQ_MAX], int stale, const lindy_real_t guess[4], const lindy_ctc_ref_t *ref,
                          lindy_real_t period_s, int update)
{
    /* the poses: a stale encoder breaks the differences, so the history starts again */
    if (stale) {
        p->nx = 0;
        return 0;
    }
    lindy_real_t x[4];
    lindy_fkm_info_t info;
    const lindy_real_t *g = p->nx > 0 ? p->x[0] : guess;
    if (lindy_fkm(m, q, g, NULL, &s->kin, &s->work, x, &info) != LINDY_OK) {
        p->fkm_errors++;
        p->nx = 0;
        return 0;
    }
    memmove(p->x[1], p->x[0], sizeof p->x[0] * 2);
    memcpy(p->x[0], x, sizeof x);
    if (p->nx < 3) p->nx++;
    if (!update || p->nx < 3) return 0;
    /* the torque under the tent: every command it covers must have acted as sent */
    lindy_real_t tau[LINDY_NQ_MAX] = { 0 };
    for (int j = 0; j < LINDY_CYCLE_PEST_CMDS; j++) {
        if (!(p->w[j] > 0)) continue;
        if (!p->cmd_ok[j]) {
            p->skipped++;
            return 0;
        }
        for (int i = 0; i < m->nleg; i++) tau[i] += p->w[j] * p->cmd[j][i];
    }
    /* the state at t_k-1 (cycle_payload.h) */
    const lindy_real_t T = period_s;
    lindy_real_t xd[4], xdd[4];
    for (int i = 0; i < 4; i++) {
        xd[i] = (p->x[0][i] - p->x[2][i]) / (2 * T);
        xdd[i] = (p->x[0][i] - 2 * p->x[1][i] + p->x[2][i]) / (T * T);
    }
    /* r = Gamma - Gamma_IDM(nominal) = Y_p theta (payload_est.h): lindy_idm (2.175) is Y pi_nom to
     * rounding (regressor.h), and cheaper than the whole of Y, of which only the payload's columns
     * are needed */
    lindy_idm_t *idm = &s->stage.pest.idm;
    lindy_regr_t *rg = &s->stage.pest.regr;
    if (lindy_kin_state(m, p->x[1], xd, xdd, &s->kin) != LINDY_OK || lindy_idm(m, &s->kin, idm, &s->work) != LINDY_OK) {
        p->skipped++;
        return 0;
    }
    lindy_real_t r[LINDY_NQ_MAX], qd[LINDY_NQ_MAX];
    for (int i = 0; i < m->nleg; i++) {
        p->r[i] = r[i] = tau[i] - idm->tau[i];
        qd[i] = s->kin.qd[i];
    }
    /* the payload's columns: at the measured state, or the instrument's at the reference (cycle_payload.h) */
    if (o->instrument && (ref == NULL || lindy_kin_state(m, ref->x, ref->xd, ref->xdd, &s->kin) != LINDY_OK)) {
        p->skipped++;
        return 0;
    }
    if (lindy_regressor_columns(m, &s->kin, &p->layout, p->col, LINDY_PEST_NP, rg) != LINDY_OK) {
        p->skipped++;
        return 0;
    }
    /* the rows of the motors turning at least qd_min: about rest the plant's dry friction and
     * the IDM's smoothed Coulomb law differ by up to their whole Coulomb torque (0.8 Nm measured
     * as the drives catch the robot at READY, a 0.45 kg estimate from nothing); the rows kept
     * move up, in place, so that the estimator takes n of them */
    const int np = p->layout.np;
    int n = 0;
    for (int i = 0; i < m->nleg; i++) {
        for (int k = 0; k < LINDY_PEST_NP; k++) p->yp[i][k] = rg->y[np * i + p->col[k]];
        if (!(LINDY_FABS(qd[i]) >= o->qd_min)) continue;
        for (int k = 0; k < LINDY_PEST_NP; k++) rg->y[np * n + p->col[k]] = rg->y[np * i + p->col[k]];
        r[n++] = r[i];
    }
    if (n == 0) {
        p->slow++;
        return 0;
    }
    if (lindy_pest_update(&p->est, rg->y, np, p->col, r, n) != LINDY_OK) {
        p->skipped++;
        return 0;
    }
    return 1;
}
#else
int lindy_cycle_pest_init(lindy_cycle_pest_t *p, const lindy_cycle_pest_opts_t *o, const lindy_model_t *m)
{
    (void)p, (void)o, (void)m;
    return LINDY_ERR_ARG;
}

void lindy_cycle_pest_command(lindy_cycle_pest_t *p, const lindy_real_t tau[LINDY_NQ_MAX], int ok) { (void)p, (void)tau, (void)ok; }

int lindy_cycle_pest_step(lindy_cycle_pest_t *p, const lindy_cycle_pest_opts_t *o, const lindy_model_t *m, lindy_scratch_t *s,
                          const lindy_real_t q[LINDY_NQ_MAX], int stale, const lindy_real_t guess[4], const lindy_ctc_ref_t *ref,
                          lindy_real_t period_s, int update)
{
    (void)p, (void)o, (void)m, (void)s, (void)q, (void)stale, (void)guess, (void)ref, (void)period_s, (void)update;
    return 0;
}
#endif
