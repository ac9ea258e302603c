/* Forward kinematics of a freely turning platform: Newton on the IKM as in
 * fkm.c (thesis Table 4.2), with the step a twist that moves the pose
 * through the exponential map (3.44) instead of being added to it. */
#include "fkm.h"

#include "../lindy_vec.h"
#include "pose_se3.h"

#if LINDY_WITH_FREE_ROTATION

#define FKM_MAX_BACKTRACK 12

_Static_assert(LINDY_NQ_MAX <= LINDY_LA_MAX_COLS && LINDY_NPOSE6 <= LINDY_LA_MAX_COLS, "FKM exceeds the LA capacity");

static real_t residual(const lindy_model_t *m, const real_t *q_m, const lindy_kin_t *k, real_t dq[LINDY_NQ_MAX])
{
    real_t r = 0;
    for (int i = 0; i < m->nleg; i++) {
        dq[i] = q_m[i] - k->q[i];
        if (LINDY_FABS(dq[i]) > r) r = LINDY_FABS(dq[i]);
    }
    return r;
}

/* zeta = Mq^-1 dq on the twist (6 x 6), its translation and its rotation each clipped to max_step. */
static int newton_step(const lindy_model_t *m, lindy_kin_t *k, lindy_la_work_t *w, const real_t *dq, real_t max_step,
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
        rc = newton_step(m, k, w, dq, o.max_step, z);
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
