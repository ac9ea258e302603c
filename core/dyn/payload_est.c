/* On-line payload estimate by recursive least squares (payload_est.h). */
#include "payload_est.h"

#include "lindy_vec.h"

#define NP LINDY_PEST_NP
_Static_assert(NP == 2, "the prior and the trace bound name M and IZZ");

void lindy_pest_defaults(lindy_pest_opts_t *o)
{
    if (o == NULL) return;
    o->lambda = LINDY_R(0.995);
    o->sigma_nm = LINDY_R(0.4);
    o->p0 = LINDY_R(4.0);
    o->p0_izz = LINDY_R(1e-4);
    o->p_max = LINDY_R(8.0);
    o->gate_k = LINDY_R(6.0);
    o->reset_after = 5;
}

int lindy_pest_check_opts(const lindy_pest_opts_t *o)
{
    if (o == NULL) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->lambda) || !(o->lambda > LINDY_R(0.9) && o->lambda <= LINDY_R(1.0))) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->sigma_nm) || !(o->sigma_nm > 0)) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->p0) || !(o->p0 > 0)) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->p0_izz) || !(o->p0_izz > 0)) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->p_max) || !(o->p_max >= LINDY_R(2.0) * o->p0)) return LINDY_ERR_ARG;
    if (!lindy_isfinite(o->gate_k) || o->gate_k < 0) return LINDY_ERR_ARG;
    if (o->reset_after < 1 || o->reset_after > 100000) return LINDY_ERR_ARG;
    return LINDY_OK;
}

/* the initial covariance diag(p0, p0_izz) */
static void p_reset(lindy_pest_t *e)
{
    const lindy_real_t d[NP] = { e->o.p0, e->o.p0_izz };
    for (int i = 0; i < NP; i++)
        for (int j = 0; j < NP; j++) e->p[NP * i + j] = i == j ? d[i] : LINDY_R(0.0);
}

int lindy_pest_init(lindy_pest_t *e, const lindy_pest_opts_t *o, const lindy_real_t *theta0)
{
    if (e == NULL || lindy_pest_check_opts(o) != LINDY_OK) return LINDY_ERR_ARG;
    if (theta0 != NULL && !lindy_allfinite(theta0, NP)) return LINDY_ERR_ARG;
    e->o = *o;
    for (int i = 0; i < NP; i++) e->theta[i] = theta0 ? theta0[i] : LINDY_R(0.0);
    p_reset(e);
    e->updates = e->rows_taken = e->rows_gated = e->rejected = e->resets = 0;
    e->gated_run = 0;
    return LINDY_OK;
}

int lindy_pest_columns(const lindy_regr_layout_t *l, int col[LINDY_PEST_NP])
{
    if (l == NULL || col == NULL) return LINDY_ERR_ARG;
    static const lindy_par_kind_t kinds[NP] = { LINDY_PAR_M, LINDY_PAR_IZZ };
    for (int k = 0; k < NP; k++) {
        col[k] = -1;
        for (int j = 0; j < l->np && j < LINDY_REGR_MAX_NP; j++)
            if (l->par[j].owner == LINDY_PAR_PAYLOAD && l->par[j].kind == kinds[k]) col[k] = j;
        if (col[k] < 0) return LINDY_ERR_ARG;
    }
    return LINDY_OK;
}

static int cols_ok(int np, const int col[NP])
{
    if (np <= 0 || np > LINDY_REGR_MAX_NP || col == NULL) return 0;
    for (int k = 0; k < NP; k++)
        if (col[k] < 0 || col[k] >= np) return 0;
    return 1;
}

int lindy_pest_update(lindy_pest_t *e, const lindy_real_t *y, int np, const int col[LINDY_PEST_NP], const lindy_real_t *r, int nq)
{
    if (e == NULL || y == NULL || r == NULL || nq < 1 || nq > LINDY_NQ_MAX || !cols_ok(np, col)) return LINDY_ERR_ARG;
    for (int i = 0; i < nq; i++) {
        if (!lindy_isfinite(r[i])) goto nonfinite;
        for (int k = 0; k < NP; k++)
            if (!lindy_isfinite(y[np * i + col[k]])) goto nonfinite;
    }
    /* forgetting, bounded: the covariance grows back only while its trace, the inertia's variance
     * scaled to the mass's prior, is below p_max */
    const lindy_real_t tr = e->p[0] + e->p[NP * 1 + 1] * (e->o.p0 / e->o.p0_izz);
    if (e->o.lambda < LINDY_R(1.0) && tr / e->o.lambda <= e->o.p_max)
        for (int j = 0; j < NP * NP; j++) e->p[j] /= e->o.lambda;
    /* gated rows in reset_after updates in a row: the payload changed; start over from the prior */
    if (e->gated_run >= e->o.reset_after) {
        p_reset(e);
        e->gated_run = 0;
        e->resets++;
    }
    const lindy_real_t s2 = e->o.sigma_nm * e->o.sigma_nm;
    int taken = 0, gated = 0;
    for (int i = 0; i < nq; i++) {
        lindy_real_t h[NP], ph[NP];
        for (int k = 0; k < NP; k++) h[k] = y[np * i + col[k]];
        lindy_real_t pred = 0, hph = 0;
        for (int a = 0; a < NP; a++) {
            ph[a] = 0;
            for (int b = 0; b < NP; b++) ph[a] += e->p[NP * a + b] * h[b];
            pred += h[a] * e->theta[a];
        }
        for (int a = 0; a < NP; a++) hph += h[a] * ph[a];
        const lindy_real_t s = s2 + hph, innov = r[i] - pred;
        if (e->o.gate_k > 0 && innov * innov > e->o.gate_k * e->o.gate_k * s) {
            e->rows_gated++;
            gated++;
            continue;
        }
        for (int a = 0; a < NP; a++) e->theta[a] += ph[a] * innov / s;
        /* P - P h h' P / s, kept symmetric */
        for (int a = 0; a < NP; a++)
            for (int b = a; b < NP; b++) {
                const lindy_real_t v = e->p[NP * a + b] - ph[a] * ph[b] / s;
                e->p[NP * a + b] = e->p[NP * b + a] = v;
            }
        taken++;
    }
    e->rows_taken += taken;
    if (taken) e->updates++;
    e->gated_run = gated ? e->gated_run + 1 : 0;
    return LINDY_OK;
nonfinite:
    e->rejected++;
    return LINDY_ERR_NONFINITE;
}

void lindy_pest_torque(const lindy_pest_t *e, const lindy_real_t *y, int np, const int col[LINDY_PEST_NP], int nq, lindy_real_t *tau)
{
    if (e == NULL || y == NULL || tau == NULL || nq < 1 || nq > LINDY_NQ_MAX || !cols_ok(np, col)) return;
    for (int i = 0; i < nq; i++) {
        tau[i] = 0;
        for (int k = 0; k < NP; k++) tau[i] += y[np * i + col[k]] * e->theta[k];
    }
}
