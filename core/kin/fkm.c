/* Forward kinematics by Newton iteration on the IKM (thesis Table 4.2), in X4 and on the twist
 * of a freely turning platform. */
#include "fkm.h"

#include "../lindy_vec.h"
#include "pose_se3.h"

#define FKM_MAX_BACKTRACK 12

/* Each Newton step solves M_q (nq x npose, square; nq x 6 on the twist of a free rotation) for
 * the pose step. */
_Static_assert(LINDY_NQ_MAX <= LINDY_LA_MAX_COLS && LINDY_NDOF_MAX <= LINDY_LA_MAX_COLS, "FKM exceeds the LA capacity");

lindy_fkm_opts_t lindy_fkm_defaults(void)
{
    lindy_fkm_opts_t o;
    o.max_iter = 50;
    o.tol_q = LINDY_R(1e-12);
#ifdef LINDY_REAL_FLOAT
    o.tol_q = LINDY_R(2e-6);
#endif
    o.max_step = LINDY_R(0.05);
    return o;
}

static real_t residual(const lindy_model_t *m, const real_t *q_m, const lindy_kin_t *k, real_t dq[LINDY_NQ_MAX])
{
    real_t r = 0;
    for (int i = 0; i < m->nleg; i++) {
        dq[i] = q_m[i] - k->q[i];
        if (LINDY_FABS(dq[i]) > r) r = LINDY_FABS(dq[i]);
    }
    return r;
}

/* Newton step dX = Mq^-1 dq (Table 4.2), with the position part clipped so
 * that a poor guess cannot throw the iterate out of the workspace. */
static int newton_step(const lindy_model_t *m, lindy_kin_t *k, lindy_la_work_t *w, const real_t *dq, real_t max_step,
                       real_t dx[LINDY_NPOSE])
{
    static const real_t zero[LINDY_NPOSE] = { 0, 0, 0, 0 };
    int rc = lindy_kin_dkm1(m, zero, k);
    if (rc != LINDY_OK) return rc;
#if LINDY_WITH_PARTIAL_POSE
    /* the columns of the robot's degrees of freedom: the others stay where the guess has them */
    real_t mqs[LINDY_NQ_MAX * LINDY_NPOSE], dxs[LINDY_NPOSE];
    for (int r = 0; r < m->nleg; r++)
        for (int c = 0; c < m->npose; c++) mqs[r * m->npose + c] = k->mq[r * LINDY_NPOSE + m->pose_idx[c]];
    rc = lindy_la_solve(dxs, mqs, dq, m->nleg, LINDY_R(1e-10), w, NULL);
    if (rc != LINDY_OK) return rc == LINDY_ERR_NONFINITE ? rc : LINDY_ERR_SINGULAR;
    lindy_zero(dx, LINDY_NPOSE);
    for (int c = 0; c < m->npose; c++) dx[m->pose_idx[c]] = dxs[c];
#else
    rc = lindy_la_solve(dx, k->mq, dq, m->nleg, LINDY_R(1e-10), w, NULL);
    if (rc != LINDY_OK) return rc == LINDY_ERR_NONFINITE ? rc : LINDY_ERR_SINGULAR;
#endif
    real_t n = lindy_v3_norm(dx);
    if (n > max_step) for (int j = 0; j < LINDY_NPOSE; j++) dx[j] *= max_step / n;
    return LINDY_OK;
}

static int check_args(const lindy_model_t *m, const real_t *q_m, const real_t *guess, const lindy_fkm_opts_t *o,
                      lindy_kin_t *k, lindy_la_work_t *w, real_t *pose)
{
    if (m == NULL || q_m == NULL || guess == NULL || k == NULL || w == NULL || pose == NULL) return LINDY_ERR_ARG;
    if (o->max_iter < 1 || !(o->tol_q > 0) || !(o->max_step > 0)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(q_m, m->nleg) || !lindy_allfinite(guess, LINDY_NPOSE)) return LINDY_ERR_NONFINITE;
    return LINDY_OK;
}

int lindy_fkm(const lindy_model_t *m, const lindy_real_t q_m[LINDY_NQ_MAX], const lindy_real_t guess[LINDY_NPOSE],
              const lindy_fkm_opts_t *opts, lindy_kin_t *k, lindy_la_work_t *w, lindy_real_t pose[LINDY_NPOSE],
              lindy_fkm_info_t *info)
{
    lindy_fkm_opts_t o = opts ? *opts : lindy_fkm_defaults();
    int rc = check_args(m, q_m, guess, &o, k, w, pose);
    if (rc != LINDY_OK) return rc;
    lindy_fkm_info_t inf = { 0, 0, 0 };
    real_t x[LINDY_NPOSE], dq[LINDY_NQ_MAX], dx[LINDY_NPOSE];
    lindy_copy(x, guess, LINDY_NPOSE);
    rc = lindy_kin_ikm(m, x, k);
    if (rc == LINDY_OK) inf.resid_q = residual(m, q_m, k, dq);
    while (rc == LINDY_OK && inf.resid_q >= o.tol_q) {
        if (inf.iterations >= o.max_iter) {
            rc = LINDY_ERR_NOT_CONVERGED;
            break;
        }
        rc = newton_step(m, k, w, dq, o.max_step, dx);
        if (rc != LINDY_OK) break;
        inf.iterations++;
        /* Halve the step until the iterate is reachable again. */
        real_t trial[LINDY_NPOSE];
        int tries = 0;
        for (;;) {
            for (int j = 0; j < LINDY_NPOSE; j++) trial[j] = x[j] + dx[j];
            rc = lindy_kin_ikm(m, trial, k);
            if (rc == LINDY_OK || tries >= FKM_MAX_BACKTRACK) break;
            for (int j = 0; j < LINDY_NPOSE; j++) dx[j] *= LINDY_R(0.5);
            tries++;
        }
        inf.backtracks += tries;
        if (rc != LINDY_OK) break;
        lindy_copy(x, trial, LINDY_NPOSE);
        inf.resid_q = residual(m, q_m, k, dq);
    }
    lindy_copy(pose, x, LINDY_NPOSE);
    if (info) *info = inf;
    if (rc == LINDY_ERR_NOT_CONVERGED) {
        /* k still holds the IKM of the last iterate */
        return rc;
    }
    if (rc != LINDY_OK) lindy_kin_reset(k);
    return rc;
}

#if LINDY_WITH_FREE_ROTATION
/* A freely turning platform: the same Newton iteration with the step a twist that moves the
 * pose through the exponential map (3.44) instead of being added to it. */

/* zeta = Mq^-1 dq on the twist (6 x 6), its translation and its rotation each clipped to max_step. */
static int newton_step_twist(const lindy_model_t *m, lindy_kin_t *k, lindy_la_work_t *w, const real_t *dq, real_t max_step,
                       real_t z[LINDY_NPOSE6])
{
    static const real_t zero[LINDY_NPOSE6] = { 0, 0, 0, 0, 0, 0 };
    int rc = lindy_kin_dkm1_twist(m, zero, k);
    if (rc != LINDY_OK) return rc;
    rc = lindy_la_solve(z, k->mq6, dq, m->nleg, LINDY_R(1e-10), w, NULL);
    if (rc != LINDY_OK) return rc == LINDY_ERR_NONFINITE ? rc : LINDY_ERR_SINGULAR;
    for (int part = 0; part < 2; part++) {
        const real_t n = lindy_v3_norm(z + 3 * part);
        if (n > max_step) lindy_v3_scl(z + 3 * part, z + 3 * part, max_step / n);
    }
    return LINDY_OK;
}

int lindy_fkm_se3(const lindy_model_t *m, const lindy_real_t q_m[LINDY_NQ_MAX], const lindy_real_t guess_e[3],
                  const lindy_real_t guess_rot[9], const lindy_fkm_opts_t *opts, lindy_kin_t *k, lindy_la_work_t *w,
                  lindy_real_t e[3], lindy_real_t rot[9], lindy_fkm_info_t *info)
{
    const lindy_fkm_opts_t o = opts ? *opts : lindy_fkm_defaults();
    if (m == NULL || q_m == NULL || guess_e == NULL || guess_rot == NULL || k == NULL || w == NULL || e == NULL ||
        rot == NULL)
        return LINDY_ERR_ARG;
    if (!LINDY_FREE_ROT(m) || o.max_iter < 1 || !(o.tol_q > 0) || !(o.max_step > 0)) return LINDY_ERR_ARG;
    if (!lindy_allfinite(q_m, m->nleg) || !lindy_allfinite(guess_e, 3) || !lindy_allfinite(guess_rot, 9))
        return LINDY_ERR_NONFINITE;
    lindy_fkm_info_t inf = { 0, 0, 0 };
    real_t x[3], r[9], dq[LINDY_NQ_MAX], z[LINDY_NPOSE6];
    lindy_copy(x, guess_e, 3);
    lindy_copy(r, guess_rot, 9);
    int rc = lindy_kin_ikm_se3(m, x, r, k);
    if (rc == LINDY_OK) inf.resid_q = residual(m, q_m, k, dq);
    while (rc == LINDY_OK && inf.resid_q >= o.tol_q) {
        if (inf.iterations >= o.max_iter) {
            rc = LINDY_ERR_NOT_CONVERGED;
            break;
        }
        rc = newton_step_twist(m, k, w, dq, o.max_step, z);
        if (rc != LINDY_OK) break;
        inf.iterations++;
        /* halve the step until the iterate is reachable again */
        real_t te[3], tr[9];
        int tries = 0;
        for (;;) {
            lindy_se3_advance(x, r, z, NULL, 1, te, tr);
            rc = lindy_kin_ikm_se3(m, te, tr, k);
            if (rc == LINDY_OK || tries >= FKM_MAX_BACKTRACK) break;
            for (int j = 0; j < LINDY_NPOSE6; j++) z[j] *= LINDY_R(0.5);
            tries++;
        }
        inf.backtracks += tries;
        if (rc != LINDY_OK) break;
        lindy_copy(x, te, 3);
        lindy_copy(r, tr, 9);
        inf.resid_q = residual(m, q_m, k, dq);
    }
    lindy_copy(e, x, 3);
    lindy_copy(rot, r, 9);
    if (info) *info = inf;
    if (rc != LINDY_OK && rc != LINDY_ERR_NOT_CONVERGED) lindy_kin_reset(k);
    return rc;
}
#endif /* LINDY_WITH_FREE_ROTATION */
