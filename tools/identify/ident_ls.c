/* The estimate of lindy-identify (ident_ls.h). */
#include "ident_ls.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_text.h"
#include "kin/kin.h"
#include "la/qr_pivot.h"

#define MAXP LINDY_REGR_MAX_NP

//---------------------------------------------------------------- structural base set

/* xorshift64*: reproducible states for a seed */
static double uni(uint64_t *s, double lo, double hi)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    const double u = (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
    return lo + (hi - lo) * u;
}

/* A random state of the workspace's central 80 %, rates up to 1.5 m/s, 30 m/s^2 (x6 in rad for theta). */
static void random_state(const lindy_model_t *m, uint64_t *s, lindy_real_t x[4], lindy_real_t xd[4], lindy_real_t xdd[4])
{
    for (int c = 0; c < 4; c++) {
        const double lo = m->p.work_min[c], hi = m->p.work_max[c], mid = 0.5 * (lo + hi), half = 0.4 * (hi - lo);
        x[c] = (lindy_real_t)uni(s, mid - half, mid + half);
        xd[c] = (lindy_real_t)uni(s, -1.5, 1.5) * (c == 3 ? 6 : 1);
        xdd[c] = (lindy_real_t)uni(s, -30, 30) * (c == 3 ? 6 : 1);
    }
}

int ident_base_structural(const lindy_model_t *m, const lindy_regr_layout_t *l, int nstates, uint64_t seed,
                          lindy_regr_base_t *out)
{
    if (!m || !l || !out || nstates < 1 || nstates * m->nleg < l->np) return LINDY_ERR_ARG;
    const int np = l->np, nq = m->nleg;
    const size_t rows = (size_t)nstates * (size_t)nq;
    lindy_real_t *w = malloc(sizeof *w * rows * (size_t)np);
    lindy_kin_t *k = malloc(sizeof *k);
    lindy_regr_t *r = malloc(sizeof *r);
    int rc = (w && k && r) ? LINDY_OK : LINDY_ERR_CAPACITY;
    uint64_t s = seed ? seed : 0x9E3779B97F4A7C15ULL;
    for (int n = 0, tries = 0; n < nstates && rc == LINDY_OK; tries++) {
        if (tries > 100 * nstates) rc = LINDY_ERR_UNREACHABLE;
        lindy_real_t x[4], xd[4], xdd[4];
        random_state(m, &s, x, xd, xdd);
        if (rc != LINDY_OK || lindy_kin_state(m, x, xd, xdd, k) != LINDY_OK || lindy_regressor(m, k, l, r) != LINDY_OK) continue;
        memcpy(&w[(size_t)n * (size_t)nq * (size_t)np], r->y, sizeof *w * (size_t)(nq * np));
        n++;
    }
    /* unscaled, as tests/core/test_regressor.c finds the 42 of the Quattro: scaled to unit norm, the columns that
     * are zero but for rounding would count as directions of their own */
    if (rc == LINDY_OK) rc = lindy_regr_base(w, (int)rows, np, IDENT_RCOND, out);
    free(w);
    free(k);
    free(r);
    return rc;
}

//---------------------------------------------------------------- small dense algebra

/* Singular values of the n x n matrix a (row stride lda), by one-sided Jacobi on a copy. */
static void singular_values(const double *a, int n, int lda, double *sv)
{
    double *u = malloc(sizeof *u * (size_t)n * (size_t)n);
    if (!u) {
        for (int i = 0; i < n; i++) sv[i] = NAN;
        return;
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) u[i * n + j] = a[i * lda + j];
    for (int sweep = 0; sweep < 60; sweep++) {
        double off = 0;
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double al = 0, be = 0, ga = 0;
                for (int i = 0; i < n; i++) {
                    al += u[i * n + p] * u[i * n + p];
                    be += u[i * n + q] * u[i * n + q];
                    ga += u[i * n + p] * u[i * n + q];
                }
                if (ga == 0 || fabs(ga) <= 1e-15 * sqrt(al * be)) continue;
                off = fmax(off, fabs(ga) / sqrt(al * be));
                const double zeta = (be - al) / (2 * ga);
                const double t = (zeta >= 0 ? 1 : -1) / (fabs(zeta) + sqrt(1 + zeta * zeta));
                const double c = 1 / sqrt(1 + t * t), s = c * t;
                for (int i = 0; i < n; i++) {
                    const double x = u[i * n + p], y = u[i * n + q];
                    u[i * n + p] = c * x - s * y;
                    u[i * n + q] = s * x + c * y;
                }
            }
        if (off < 1e-15) break;
    }
    for (int j = 0; j < n; j++) {
        double ss = 0;
        for (int i = 0; i < n; i++) ss += u[i * n + j] * u[i * n + j];
        sv[j] = sqrt(ss);
    }
    free(u);
}

/* Cholesky of the n x n SPD matrix a in place (lower); 0, or -1 on a pivot below tol. */
static int cholesky(double *a, int n, double tol)
{
    for (int j = 0; j < n; j++) {
        double d = a[j * n + j];
        for (int k = 0; k < j; k++) d -= a[j * n + k] * a[j * n + k];
        if (!(d > tol)) return -1;
        d = sqrt(d);
        a[j * n + j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = a[i * n + j];
            for (int k = 0; k < j; k++) s -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = s / d;
        }
    }
    return 0;
}

static void chol_solve(const double *l, int n, double *b)
{
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= l[i * n + k] * b[k];
        b[i] = s / l[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int k = i + 1; k < n; k++) s -= l[k * n + i] * b[k];
        b[i] = s / l[i * n + i];
    }
}

//---------------------------------------------------------------- weighted least squares

/* One least-squares solve on the base columns with row weights wt; beta and the factor's
 * covariance (R^T R)^-1 in parameter units; rank of the data. Residuals into res. */
static int solve_pass(const ident_stack_t *s, const lindy_regr_base_t *bs, const double *wt, ident_fit_t *fit, double *res,
                      int want_cov)
{
    const int r = bs->rank, np = s->np;
    const size_t rows = (size_t)s->rows;
    double *a = malloc(sizeof *a * rows * (size_t)r), *b = malloc(sizeof *b * rows);
    double norm[MAXP], tau[MAXP], work[MAXP], x[MAXP];
    int perm[MAXP], rank = 0, rc = 0;
    if (!a || !b) rc = -1;
    for (int c = 0; rc == 0 && c < r; c++) {
        double ss = 0;
        for (size_t i = 0; i < rows; i++) {
            const double v = s->y[i * (size_t)np + (size_t)bs->perm[c]] * wt[s->motor[i]];
            ss += v * v;
        }
        norm[c] = ss > 0 ? sqrt(ss) : 1;
        for (size_t i = 0; i < rows; i++) a[i * (size_t)r + (size_t)c] = s->y[i * (size_t)np + (size_t)bs->perm[c]] * wt[s->motor[i]] / norm[c];
    }
    for (size_t i = 0; rc == 0 && i < rows; i++) b[i] = s->tau[i] * wt[s->motor[i]];
    if (rc == 0 && lindy_qrp_factor(a, (int)rows, r, r, tau, perm, work, IDENT_RCOND, &rank) != LINDY_OK) rc = -1;
    if (rc == 0) {
        fit->rank_data = rank;
        double sv[MAXP], rr[MAXP * MAXP];
        for (int i = 0; i < r; i++)
            for (int j = 0; j < r; j++) rr[i * r + j] = j >= i ? a[(size_t)i * (size_t)r + (size_t)j] : 0;
        singular_values(rr, r, r, sv);
        double smax = 0, smin = HUGE_VAL;
        for (int i = 0; i < r; i++) {
            smax = fmax(smax, sv[i]);
            smin = fmin(smin, sv[i]);
        }
        fit->cond = smin > 0 ? smax / smin : HUGE_VAL;
    }
    if (rc == 0 && rank == r) {
        lindy_qrp_solve(a, (int)rows, r, r, tau, perm, rank, b, x);
        for (int c = 0; c < r; c++) fit->beta[c] = x[c] / norm[c];
        for (size_t i = 0; i < rows; i++) {
            double p = 0;
            for (int c = 0; c < r; c++) p += s->y[i * (size_t)np + (size_t)bs->perm[c]] * fit->beta[c];
            res[i] = s->tau[i] - p;
        }
        if (want_cov) {
            /* (R^T R)^-1 = R^-1 R^-T, R upper in a's first r rows, columns in the order perm */
            double ri[MAXP * MAXP];
            memset(ri, 0, sizeof ri);
            for (int j = 0; j < r; j++) {
                ri[j * r + j] = 1 / a[(size_t)j * (size_t)r + (size_t)j];
                for (int i = j - 1; i >= 0; i--) {
                    double t = 0;
                    for (int k = i + 1; k <= j; k++) t += a[(size_t)i * (size_t)r + (size_t)k] * ri[k * r + j];
                    ri[i * r + j] = -t / a[(size_t)i * (size_t)r + (size_t)i];
                }
            }
            for (int p1 = 0; p1 < r; p1++)
                for (int p2 = 0; p2 < r; p2++) {
                    double c = 0;
                    for (int k = 0; k < r; k++) c += ri[p1 * r + k] * ri[p2 * r + k];
                    const int c1 = perm[p1], c2 = perm[p2];
                    fit->cov[c1 * MAXP + c2] = c / (norm[c1] * norm[c2]);
                }
        }
    }
    free(a);
    free(b);
    return rc;
}

int ident_condition(const ident_stack_t *s, const lindy_regr_base_t *bs, int *rank, double *cond)
{
    static ident_fit_t fit;
    double wt[LINDY_NQ_MAX];
    for (int i = 0; i < LINDY_NQ_MAX; i++) wt[i] = 1;
    double *res = malloc(sizeof *res * (size_t)(s->rows > 0 ? s->rows : 1));
    memset(&fit, 0, sizeof fit);
    const int rc = (!res || s->rows < bs->rank) ? -1 : solve_pass(s, bs, wt, &fit, res, 0);
    free(res);
    *rank = fit.rank_data;
    *cond = fit.cond;
    return rc;
}

int ident_wls(const ident_stack_t *s, const lindy_regr_base_t *bs, ident_fit_t *fit, char *err, int errsz)
{
    memset(fit, 0, sizeof *fit);
    if (!s || !bs || s->np != bs->np || s->nq < 1 || s->nq > LINDY_NQ_MAX || bs->rank < 1)
        return lindy_cfg_fail(err, (size_t)errsz, "identification: bad arguments");
    fit->rank = bs->rank;
    if (s->rows < 2 * bs->rank)
        return lindy_cfg_fail(err, (size_t)errsz, "identification: too few samples: %d rows of data for %d base parameters", s->rows, bs->rank);
    for (size_t i = 0; i < (size_t)s->rows * (size_t)s->np; i++)
        if (!isfinite(s->y[i])) return lindy_cfg_fail(err, (size_t)errsz, "identification: a non-finite regressor entry");
    for (int i = 0; i < s->rows; i++)
        if (!isfinite(s->tau[i]) || s->motor[i] < 0 || s->motor[i] >= s->nq)
            return lindy_cfg_fail(err, (size_t)errsz, "identification: a non-finite torque or a bad motor index");
    double *res = malloc(sizeof *res * (size_t)s->rows);
    if (!res) return lindy_cfg_fail(err, (size_t)errsz, "identification: out of memory");
    double wt[LINDY_NQ_MAX];
    for (int i = 0; i < s->nq; i++) wt[i] = 1;
    int rc = solve_pass(s, bs, wt, fit, res, 0);
    if (rc == 0 && fit->rank_data < bs->rank) {
        free(res);
        return lindy_cfg_fail(err, (size_t)errsz, "degenerate excitation: the motion excites %d of the %d base parameters (condition number %.3g)",
                    fit->rank_data, bs->rank, fit->cond);
    }
    if (rc == 0) {
        /* sigma_i: the OLS residual's standard deviation per motor, with the fit's degrees of freedom shared out */
        double ss[LINDY_NQ_MAX] = { 0 }, ts[LINDY_NQ_MAX] = { 0 };
        int n[LINDY_NQ_MAX] = { 0 };
        for (int i = 0; i < s->rows; i++) {
            ss[s->motor[i]] += res[i] * res[i];
            ts[s->motor[i]] += s->tau[i] * s->tau[i];
            n[s->motor[i]]++;
        }
        const double dof = (double)s->rows / (double)(s->rows - bs->rank);
        for (int i = 0; i < s->nq; i++) {
            fit->sigma[i] = n[i] ? sqrt(ss[i] / n[i] * dof) : 0;
            /* noise-free data: a floor far below any measurement keeps the weights finite */
            const double floor = 1e-12 * (n[i] ? sqrt(ts[i] / n[i]) : 1) + 1e-300;
            wt[i] = 1 / fmax(fit->sigma[i], floor);
        }
        rc = solve_pass(s, bs, wt, fit, res, 1);
    }
    if (rc == 0) {
        double ssw = 0, ss[LINDY_NQ_MAX] = { 0 };
        int n[LINDY_NQ_MAX] = { 0 };
        for (int i = 0; i < s->rows; i++) {
            ssw += res[i] * res[i] * wt[s->motor[i]] * wt[s->motor[i]];
            ss[s->motor[i]] += res[i] * res[i];
            n[s->motor[i]]++;
        }
        for (int i = 0; i < s->nq; i++) fit->rms_resid[i] = n[i] ? sqrt(ss[i] / n[i]) : 0;
        /* the a posteriori variance factor: the weights' sigma are themselves estimates */
        const double f = ssw / (double)(s->rows - bs->rank);
        for (int a = 0; a < bs->rank; a++) {
            for (int b = 0; b < bs->rank; b++) fit->cov[a * MAXP + b] *= f;
            fit->beta_sd[a] = sqrt(fmax(fit->cov[a * MAXP + a], 0));
        }
    }
    free(res);
    return rc ? lindy_cfg_fail(err, (size_t)errsz, "identification: the least-squares solve failed") : 0;
}

//---------------------------------------------------------------- feasibility

double ident_par_scale(const lindy_regr_layout_t *l, int j, double nominal)
{
    const lindy_regr_par_t *p = &l->par[j];
    const int pay = p->owner == LINDY_PAR_PAYLOAD;
    double floor;
    switch (p->kind) {
    case LINDY_PAR_M: floor = pay ? 1.0 : 0.1; break; /* a payload's: that of the 1 kg the scenarios carry */
    case LINDY_PAR_MX:
    case LINDY_PAR_MZ: floor = pay ? 0.05 : 0.01; break;
    case LINDY_PAR_FV: floor = 1e-3; break;
    case LINDY_PAR_FC: floor = 1e-2; break;
    default: floor = pay ? 1e-3 : 1e-4; break; /* moments of inertia, rotor inertia */
    }
    return fmax(fabs(nominal), floor);
}

static double lower_bound(const lindy_regr_layout_t *l, int j, double nominal)
{
    const lindy_regr_par_t *p = &l->par[j];
    if (p->kind == LINDY_PAR_MX || p->kind == LINDY_PAR_MZ) return -HUGE_VAL;
    if (p->kind == LINDY_PAR_M && p->owner != LINDY_PAR_PAYLOAD && nominal > 0) return 0.01 * nominal;
    return 0;
}

/* 1 when the model can hold pi as a parameter set (lindy_regr_unpack: masses, mass centres, central moments). */
static int holds_physically(const lindy_model_t *m, const lindy_regr_layout_t *l, const double *pi_d, int np)
{
    lindy_real_t pi[MAXP];
    for (int j = 0; j < np; j++) pi[j] = (lindy_real_t)pi_d[j];
    lindy_robot_params_t p;
    lindy_regr_payload_t pl;
    return lindy_regr_unpack(m, l, pi, &p, &pl) == LINDY_OK;
}

int ident_feasible(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
                   const ident_fit_t *fit, const double *pi_nom, ident_feasible_t *out, char *err, int errsz)
{
    if (!m || !l || !bs || !fit || !pi_nom || !out || bs->np != l->np) return lindy_cfg_fail(err, (size_t)errsz, "feasibility: bad arguments");
    memset(out, 0, sizeof *out);
    const int np = l->np, r = bs->rank;
    static double pmat[MAXP * MAXP], g[MAXP * MAXP], h[MAXP * MAXP];
    double sc[MAXP];
    /* P pi = beta: row i is the base parameter perm[i] plus K's dependents */
    memset(pmat, 0, sizeof pmat);
    for (int i = 0; i < r; i++) {
        pmat[i * MAXP + bs->perm[i]] = 1;
        for (int c = 0; c < np - r; c++) pmat[i * MAXP + bs->perm[r + c]] += bs->k[(size_t)i * (size_t)np + (size_t)c];
    }
    for (int j = 0; j < np; j++) {
        sc[j] = ident_par_scale(l, j, pi_nom[j]);
        out->lb[j] = lower_bound(l, j, pi_nom[j]);
    }
    out->exact = 1;
    for (int iter = 0; iter <= np; iter++) {
        /* G = (P S)_F (P S)_F^T, c = beta - P_A lb_A - P_F pi_nom_F */
        double c[MAXP];
        for (int i = 0; i < r; i++) {
            c[i] = fit->beta[i];
            for (int j = 0; j < np; j++) c[i] -= pmat[i * MAXP + j] * (out->at_bound[j] ? out->lb[j] : pi_nom[j]);
            for (int k = 0; k < r; k++) {
                double s = 0;
                for (int j = 0; j < np; j++)
                    if (!out->at_bound[j]) s += pmat[i * MAXP + j] * pmat[k * MAXP + j] * sc[j] * sc[j];
                g[i * r + k] = s;
            }
        }
        double tr = 0;
        for (int i = 0; i < r; i++) tr += g[i * r + i];
        if (cholesky(g, r, 1e-13 * tr / r)) {
            /* a base parameter all of whose contributors sit at bounds: beta in least squares */
            out->exact = 0;
            for (int i = 0; i < r; i++) {
                for (int k = 0; k < r; k++) {
                    double s = 0;
                    for (int j = 0; j < np; j++)
                        if (!out->at_bound[j]) s += pmat[i * MAXP + j] * pmat[k * MAXP + j] * sc[j] * sc[j];
                    g[i * r + k] = s + (i == k ? 1e-10 * tr / r : 0);
                }
            }
            if (cholesky(g, r, 0)) return lindy_cfg_fail(err, (size_t)errsz, "feasibility: singular system");
        }
        /* H = S_F (P S)_F^T G^-1, row j: pi_j = pi_nom_j + H_j c */
        for (int j = 0; j < np; j++) {
            double row[MAXP];
            for (int i = 0; i < r; i++) row[i] = out->at_bound[j] ? 0 : pmat[i * MAXP + j] * sc[j] * sc[j];
            chol_solve(g, r, row); /* G symmetric: (row^T G^-1)^T = G^-1 row */
            for (int i = 0; i < r; i++) h[j * MAXP + i] = row[i];
        }
        int worst = -1;
        double wv = 0;
        for (int j = 0; j < np; j++) {
            if (out->at_bound[j]) {
                out->pi[j] = out->lb[j];
                continue;
            }
            double v = pi_nom[j];
            for (int i = 0; i < r; i++) v += h[j * MAXP + i] * c[i];
            out->pi[j] = v;
            const double viol = (out->lb[j] - v) / sc[j];
            if (viol > 1e-12 && viol > wv) {
                wv = viol;
                worst = j;
            }
        }
        if (worst < 0) break;
        out->at_bound[worst] = 1;
        out->nbound++;
    }
    /* cov(pi) = H cov(beta) H^T, beta the only random input */
    for (int j = 0; j < np; j++) {
        double v = 0;
        for (int a = 0; a < r; a++)
            for (int b = 0; b < r; b++) v += h[j * MAXP + a] * fit->cov[a * MAXP + b] * h[j * MAXP + b];
        out->pi_sd[j] = out->at_bound[j] ? 0 : sqrt(fmax(v, 0));
    }
    double e = 0, bmax = 1e-12;
    for (int i = 0; i < r; i++) {
        double v = 0;
        for (int j = 0; j < np; j++) v += pmat[i * MAXP + j] * out->pi[j];
        e = fmax(e, fabs(v - fit->beta[i]));
        bmax = fmax(bmax, fabs(fit->beta[i]));
    }
    out->beta_err = e / bmax;
    if (out->beta_err > 1e-9) out->exact = 0;
    out->physical = holds_physically(m, l, out->pi, np);
    return 0;
}

int ident_map(const ident_stack_t *s, const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
              const ident_fit_t *fit, const double *pi_nom, double body_frac, double friction_frac, ident_feasible_t *out,
              char *err, int errsz)
{
    if (!s || !m || !l || !bs || !fit || !pi_nom || !out || s->np != l->np || !(body_frac > 0) || !(friction_frac > 0))
        return lindy_cfg_fail(err, (size_t)errsz, "map: bad arguments");
    memset(out, 0, sizeof *out);
    const int np = l->np;
    static double a[MAXP * MAXP], a0[MAXP * MAXP], b0[MAXP], c[MAXP * MAXP];
    double wt[LINDY_NQ_MAX], sd[MAXP];
    /* sigma floored at 1e-6 of the torque's rms: noise-free data would otherwise weigh 1e24 times the prior,
     * beyond what the normal equations can hold in double precision */
    double ts[LINDY_NQ_MAX] = { 0 };
    int tn[LINDY_NQ_MAX] = { 0 };
    for (int r = 0; r < s->rows; r++) {
        ts[s->motor[r]] += s->tau[r] * s->tau[r];
        tn[s->motor[r]]++;
    }
    for (int q = 0; q < s->nq; q++) wt[q] = 1 / fmax(fit->sigma[q], 1e-6 * (tn[q] ? sqrt(ts[q] / tn[q]) : 1) + 1e-300);
    memset(a0, 0, sizeof a0);
    memset(b0, 0, sizeof b0);
    for (int r = 0; r < s->rows; r++) {
        const double *y = &s->y[(size_t)r * (size_t)np], w2 = wt[s->motor[r]] * wt[s->motor[r]];
        for (int i = 0; i < np; i++) {
            if (y[i] == 0) continue;
            b0[i] += w2 * y[i] * s->tau[r];
            for (int j = 0; j < np; j++) a0[i * MAXP + j] += w2 * y[i] * y[j];
        }
    }
    for (int j = 0; j < np; j++) {
        const lindy_par_kind_t k = l->par[j].kind;
        const double f = (k == LINDY_PAR_FV || k == LINDY_PAR_FC) ? friction_frac : body_frac;
        /* a payload's nominal is none: its scale (that of 1 kg) is the prior's spread itself */
        sd[j] = l->par[j].owner == LINDY_PAR_PAYLOAD ? ident_par_scale(l, j, 0) : f * ident_par_scale(l, j, pi_nom[j]);
        a0[j * MAXP + j] += 1 / (sd[j] * sd[j]);
        b0[j] += pi_nom[j] / (sd[j] * sd[j]);
        out->lb[j] = lower_bound(l, j, pi_nom[j]);
    }
    int free_idx[MAXP];
    for (int iter = 0; iter <= np; iter++) {
        int nf = 0;
        for (int j = 0; j < np; j++)
            if (!out->at_bound[j]) free_idx[nf++] = j;
        double rhs[MAXP];
        for (int u = 0; u < nf; u++) {
            const int i = free_idx[u];
            rhs[u] = b0[i];
            for (int j = 0; j < np; j++)
                if (out->at_bound[j]) rhs[u] -= a0[i * MAXP + j] * out->lb[j];
            for (int v = 0; v < nf; v++) a[u * nf + v] = a0[i * MAXP + free_idx[v]];
        }
        if (cholesky(a, nf, 0)) return lindy_cfg_fail(err, (size_t)errsz, "map: the posterior is not positive definite");
        chol_solve(a, nf, rhs);
        int worst = -1;
        double wv = 0;
        for (int u = 0; u < nf; u++) {
            const int j = free_idx[u];
            out->pi[j] = rhs[u];
            const double viol = (out->lb[j] - rhs[u]) / sd[j];
            if (viol > 1e-12 && viol > wv) {
                wv = viol;
                worst = j;
            }
        }
        for (int j = 0; j < np; j++)
            if (out->at_bound[j]) out->pi[j] = out->lb[j];
        if (worst < 0) {
            /* the posterior covariance of the free parameters: the inverse of the factorised matrix */
            for (int u = 0; u < nf; u++) {
                double e[MAXP];
                for (int v = 0; v < nf; v++) e[v] = u == v;
                chol_solve(a, nf, e);
                c[u] = e[u];
            }
            for (int j = 0; j < np; j++) out->pi_sd[j] = 0;
            for (int u = 0; u < nf; u++) out->pi_sd[free_idx[u]] = sqrt(fmax(c[u], 0));
            break;
        }
        out->at_bound[worst] = 1;
        out->nbound++;
    }
    /* how far P pi is from the WLS's beta */
    double e = 0, bmax = 1e-12;
    for (int i = 0; i < bs->rank; i++) {
        double v = out->pi[bs->perm[i]];
        for (int d = 0; d < np - bs->rank; d++) v += bs->k[(size_t)i * (size_t)np + (size_t)d] * out->pi[bs->perm[bs->rank + d]];
        e = fmax(e, fabs(v - fit->beta[i]));
        bmax = fmax(bmax, fabs(fit->beta[i]));
    }
    out->beta_err = e / bmax;
    out->exact = out->beta_err < 1e-9;
    out->physical = holds_physically(m, l, out->pi, np);
    return 0;
}
