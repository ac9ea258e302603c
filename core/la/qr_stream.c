/* Streaming Givens least squares (qr_stream.h). */
#include "qr_stream.h"

#include <math.h>
#include <string.h>

int lindy_qrs_reset(lindy_qrs_t *q, int n)
{
    if (q == NULL || n < 1 || n > LINDY_QRS_MAX_COLS) return LINDY_ERR_ARG;
    memset(q, 0, sizeof *q);
    q->n = n;
    return LINDY_OK;
}

void lindy_qrs_add(lindy_qrs_t *q, const lindy_real_t *a, lindy_real_t b, lindy_real_t w)
{
    const int n = q->n;
    lindy_real_t row[LINDY_QRS_MAX_COLS + 1];
    for (int j = 0; j < n; j++) row[j] = w * a[j];
    row[n] = w * b;
    for (int i = 0; i < n; i++) {
        const lindy_real_t x = q->r[i][i], y = row[i];
        if (y == LINDY_R(0.0)) continue;
        /* sqrt rather than hypot: several times faster, and the rows of the
         * vision fits are scaled to order one, far from overflow. */
        const lindy_real_t h = (lindy_real_t)sqrt(x * x + y * y);
        const lindy_real_t c = x / h, s = y / h;
        for (int j = i; j <= n; j++) {
            const lindy_real_t rj = q->r[i][j], yj = row[j];
            q->r[i][j] = c * rj + s * yj;
            row[j] = -s * rj + c * yj;
        }
    }
    /* What is left of the rhs is the residual of this row against the fit. */
    q->r[n][n] = (lindy_real_t)sqrt(q->r[n][n] * q->r[n][n] + row[n] * row[n]);
    q->rows++;
}

int lindy_qrs_from_rows(lindy_qrs_t *q, lindy_real_t *A, int m, int n)
{
    if (lindy_qrs_reset(q, n) != LINDY_OK || A == NULL || m < 1) return LINDY_ERR_ARG;
    const int kmax = m < n ? m : n;
    for (int k = 0; k < kmax; k++) {
        lindy_real_t norm2 = LINDY_R(0.0);
        for (int i = k; i < m; i++) norm2 += A[i * n + k] * A[i * n + k];
        const lindy_real_t norm = (lindy_real_t)sqrt(norm2);
        if (!(norm > LINDY_R(0.0))) continue;
        /* v = x + sign(x_k) ||x|| e_k, stored over column k; H = I - 2 v v^T / (v^T v). */
        const lindy_real_t xk = A[k * n + k];
        const lindy_real_t alpha = xk >= LINDY_R(0.0) ? -norm : norm;
        A[k * n + k] = xk - alpha;
        const lindy_real_t vtv = norm2 - xk * xk + A[k * n + k] * A[k * n + k];
        for (int j = k + 1; j < n; j++) {
            lindy_real_t d = LINDY_R(0.0);
            for (int i = k; i < m; i++) d += A[i * n + k] * A[i * n + j];
            const lindy_real_t f = LINDY_R(2.0) * d / vtv;
            for (int i = k; i < m; i++) A[i * n + j] -= f * A[i * n + k];
        }
        A[k * n + k] = alpha;
    }
    for (int i = 0; i < kmax; i++)
        for (int j = i; j < n; j++) q->r[i][j] = A[i * n + j];
    q->rows = m;
    return LINDY_OK;
}

static lindy_real_t max_diag(const lindy_qrs_t *q)
{
    lindy_real_t m = LINDY_R(0.0);
    for (int i = 0; i < q->n; i++) {
        const lindy_real_t d = (lindy_real_t)fabs(q->r[i][i]);
        if (d > m) m = d;
    }
    return m;
}

int lindy_qrs_solve(const lindy_qrs_t *q, lindy_real_t rcond, lindy_real_t *x)
{
    const int n = q->n;
    const lindy_real_t tol = rcond * max_diag(q);
    if (q->rows < n) return LINDY_ERR_SINGULAR;
    for (int i = 0; i < n; i++)
        if (!((lindy_real_t)fabs(q->r[i][i]) > tol)) return LINDY_ERR_SINGULAR;
    for (int i = n - 1; i >= 0; i--) {
        lindy_real_t s = q->r[i][n];
        for (int j = i + 1; j < n; j++) s -= q->r[i][j] * x[j];
        x[i] = s / q->r[i][i];
    }
    return LINDY_OK;
}

lindy_real_t lindy_qrs_residual(const lindy_qrs_t *q) { return q->r[q->n][q->n]; }

/* x <- R^{-1} x with the lifted diagonal d. */
static void back_subst(const lindy_qrs_t *q, const lindy_real_t *d, lindy_real_t *x)
{
    for (int i = q->n - 1; i >= 0; i--) {
        lindy_real_t s = x[i];
        for (int j = i + 1; j < q->n; j++) s -= q->r[i][j] * x[j];
        x[i] = s / d[i];
    }
}

/* x <- R^{-T} x with the lifted diagonal d. */
static void fwd_subst(const lindy_qrs_t *q, const lindy_real_t *d, lindy_real_t *x)
{
    for (int i = 0; i < q->n; i++) {
        lindy_real_t s = x[i];
        for (int j = 0; j < i; j++) s -= q->r[j][i] * x[j];
        x[i] = s / d[i];
    }
}

static void normalize(lindy_real_t *x, int n)
{
    lindy_real_t s = LINDY_R(0.0);
    for (int i = 0; i < n; i++) s += x[i] * x[i];
    s = (lindy_real_t)sqrt(s);
    for (int i = 0; i < n; i++) x[i] /= s;
}

lindy_real_t lindy_qrs_null(const lindy_qrs_t *q, lindy_real_t *x)
{
    const int n = q->n;
    if (q->rows == 0) return LINDY_R(-1.0);
    lindy_real_t big = max_diag(q);
    if (!(big > LINDY_R(0.0))) big = LINDY_R(1.0);
    const lindy_real_t floor_d = big * LINDY_REAL_EPS;
    lindy_real_t d[LINDY_QRS_MAX_COLS];
    for (int i = 0; i < n; i++) {
        const lindy_real_t di = q->r[i][i];
        d[i] = ((lindy_real_t)fabs(di) < floor_d) ? (di < LINDY_R(0.0) ? -floor_d : floor_d) : di;
    }
    /* Start from the R^{-1} e_k of largest norm: the e_k with the largest
     * component along the smallest singular direction. A fixed start such as
     * e_n can be an exact singular vector of another value (a column of ones
     * orthogonal to centred data) and would never move. */
    lindy_real_t best = LINDY_R(-1.0);
    for (int k = 0; k < n; k++) {
        lindy_real_t t[LINDY_QRS_MAX_COLS], s2 = LINDY_R(0.0);
        for (int i = 0; i < n; i++) t[i] = (i == k) ? LINDY_R(1.0) : LINDY_R(0.0);
        back_subst(q, d, t);
        for (int i = 0; i < n; i++) s2 += t[i] * t[i];
        if (s2 > best) {
            best = s2;
            for (int i = 0; i < n; i++) x[i] = t[i];
        }
    }
    normalize(x, n);
    for (int it = 0; it < 2; it++) {
        fwd_subst(q, d, x);
        back_subst(q, d, x);
        normalize(x, n);
    }
    /* ||A x|| = ||R x|| since Q is orthogonal. */
    lindy_real_t s = LINDY_R(0.0);
    for (int i = 0; i < n; i++) {
        lindy_real_t ri = LINDY_R(0.0);
        for (int j = i; j < n; j++) ri += q->r[i][j] * x[j];
        s += ri * ri;
    }
    return (lindy_real_t)sqrt(s);
}
