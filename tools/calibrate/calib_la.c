/* The calibration's small dense linear algebra (calib_la.h). */
#include "calib_la.h"

#include <math.h>
#include <string.h>

#include "lindy_vec.h"

#define NMAX LINDY_CALIB_LA_MAX_N

int lindy_calib_qr_reset(lindy_calib_qr_t *q, int n)
{
    if (q == NULL || n < 1 || n > NMAX) return LINDY_ERR_ARG;
    memset(q, 0, sizeof *q);
    q->n = n;
    return LINDY_OK;
}

/* One Givens rotation per column zeroes the new row against R (Golub and Van
 * Loan 5.1.8); what is left of its right-hand side is its share of the residual. */
void lindy_calib_qr_add(lindy_calib_qr_t *q, const lindy_real_t *a, lindy_real_t b, lindy_real_t w)
{
    const int n = q->n;
    lindy_real_t row[NMAX + 1];
    for (int j = 0; j < n; j++) row[j] = w * a[j];
    row[n] = w * b;
    for (int k = 0; k < n; k++) {
        if (row[k] == LINDY_R(0.0)) continue;
        const lindy_real_t rk = q->r[k][k];
        const lindy_real_t h = (lindy_real_t)hypot(rk, row[k]);
        const lindy_real_t c = rk / h, s = row[k] / h;
        for (int j = k; j <= n; j++) {
            const lindy_real_t x = q->r[k][j], y = row[j];
            q->r[k][j] = c * x + s * y;
            row[j] = -s * x + c * y;
        }
    }
    q->resid2 += row[n] * row[n];
    q->rows++;
}

void lindy_calib_qr_merge(lindy_calib_qr_t *q, const lindy_calib_qr_t *other)
{
    const lindy_real_t resid2 = other->resid2;
    for (int k = 0; k < other->n; k++) lindy_calib_qr_add(q, other->r[k], other->r[k][other->n], LINDY_R(1.0));
    q->rows += other->rows - other->n;
    q->resid2 += resid2;
}

int lindy_calib_qr_solve(const lindy_calib_qr_t *q, lindy_real_t rcond, lindy_real_t *x)
{
    const int n = q->n;
    lindy_real_t dmax = LINDY_R(0.0);
    for (int k = 0; k < n; k++) dmax = (lindy_real_t)fmax(dmax, fabs(q->r[k][k]));
    if (q->rows < n || !(dmax > LINDY_R(0.0))) return LINDY_ERR_SINGULAR;
    for (int k = 0; k < n; k++)
        if (!((lindy_real_t)fabs(q->r[k][k]) > rcond * dmax)) return LINDY_ERR_SINGULAR;
    lindy_real_t y[NMAX];
    for (int k = n - 1; k >= 0; k--) {
        lindy_real_t s = q->r[k][n];
        for (int j = k + 1; j < n; j++) s -= q->r[k][j] * y[j];
        y[k] = s / q->r[k][k];
    }
    memcpy(x, y, (size_t)n * sizeof y[0]);
    return LINDY_OK;
}

void lindy_calib_qr_rmat(const lindy_calib_qr_t *q, lindy_real_t *r)
{
    for (int i = 0; i < q->n; i++)
        for (int j = 0; j < q->n; j++) r[i * q->n + j] = j >= i ? q->r[i][j] : LINDY_R(0.0);
}

/* Hestenes' one-sided Jacobi: rotate pairs of columns until all are
 * orthogonal; the column norms are then the singular values, each computed
 * to a relative accuracy that does not depend on the largest (Demmel and
 * Veselic 1992), which a condition number near 1e8 needs. */
void lindy_calib_svd(lindy_real_t *a, int n, lindy_real_t *sv, lindy_real_t *v)
{
    lindy_real_t vv[NMAX * NMAX];
    memset(vv, 0, sizeof vv);
    for (int i = 0; i < n; i++) vv[i * n + i] = LINDY_R(1.0);
    for (int sweep = 0; sweep < 60; sweep++) {
        int rotated = 0;
        for (int p = 0; p < n - 1; p++)
            for (int qq = p + 1; qq < n; qq++) {
                lindy_real_t alpha = 0, beta = 0, gamma = 0;
                for (int i = 0; i < n; i++) {
                    alpha += a[i * n + p] * a[i * n + p];
                    beta += a[i * n + qq] * a[i * n + qq];
                    gamma += a[i * n + p] * a[i * n + qq];
                }
                if (!((lindy_real_t)fabs(gamma) > LINDY_REAL_EPS * (lindy_real_t)sqrt(alpha * beta))) continue;
                rotated = 1;
                const lindy_real_t zeta = (beta - alpha) / (LINDY_R(2.0) * gamma);
                const lindy_real_t t = (zeta >= 0 ? LINDY_R(1.0) : LINDY_R(-1.0)) /
                                       ((lindy_real_t)fabs(zeta) + (lindy_real_t)sqrt(LINDY_R(1.0) + zeta * zeta));
                const lindy_real_t c = LINDY_R(1.0) / (lindy_real_t)sqrt(LINDY_R(1.0) + t * t), s = c * t;
                for (int i = 0; i < n; i++) {
                    const lindy_real_t x = a[i * n + p], y = a[i * n + qq];
                    a[i * n + p] = c * x - s * y;
                    a[i * n + qq] = s * x + c * y;
                    const lindy_real_t vx = vv[i * n + p], vy = vv[i * n + qq];
                    vv[i * n + p] = c * vx - s * vy;
                    vv[i * n + qq] = s * vx + c * vy;
                }
            }
        if (!rotated) break;
    }
    int order[NMAX];
    lindy_real_t norm[NMAX];
    for (int j = 0; j < n; j++) {
        lindy_real_t s = 0;
        for (int i = 0; i < n; i++) s += a[i * n + j] * a[i * n + j];
        norm[j] = (lindy_real_t)sqrt(s);
        order[j] = j;
    }
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && norm[order[j]] > norm[order[j - 1]]; j--) {
            const int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    lindy_real_t av[NMAX * NMAX];
    memcpy(av, a, (size_t)(n * n) * sizeof a[0]);
    for (int j = 0; j < n; j++) {
        sv[j] = norm[order[j]];
        for (int i = 0; i < n; i++) {
            a[i * n + j] = av[i * n + order[j]];
            if (v) v[i * n + j] = vv[i * n + order[j]];
        }
    }
}

lindy_real_t lindy_calib_cond(const lindy_real_t *sv, int n)
{
    if (n < 1 || !(sv[n - 1] > LINDY_R(0.0))) return (lindy_real_t)INFINITY;
    return sv[0] / sv[n - 1];
}

static lindy_real_t det3(const lindy_real_t m[9])
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

void lindy_calib_nearest_rot(lindy_real_t r[9], const lindy_real_t m[9], lindy_real_t sv[3])
{
    lindy_real_t a[9], v[9], d[3], u[9];
    memcpy(a, m, sizeof a);
    lindy_calib_svd(a, 3, d, v);
    /* u_k = m v_k / d_k for the two largest; the third completes a proper
     * frame, which also covers a rank-2 m (all points of a plane in 4.10). */
    for (int k = 0; k < 2; k++) {
        const lindy_real_t s = d[k] > LINDY_R(0.0) ? LINDY_R(1.0) / d[k] : LINDY_R(0.0);
        for (int i = 0; i < 3; i++) u[i * 3 + k] = a[i * 3 + k] * s;
    }
    const lindy_real_t u0[3] = { u[0], u[3], u[6] }, u1[3] = { u[1], u[4], u[7] };
    lindy_real_t u2[3];
    lindy_v3_cross(u2, u0, u1);
    for (int i = 0; i < 3; i++) u[i * 3 + 2] = u2[i];
    /* With det U = +1 the sign of the third singular direction is det V's. */
    const lindy_real_t s3 = det3(v) < LINDY_R(0.0) ? LINDY_R(-1.0) : LINDY_R(1.0);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[i * 3 + j] = u[i * 3 + 0] * v[j * 3 + 0] + u[i * 3 + 1] * v[j * 3 + 1] + s3 * u[i * 3 + 2] * v[j * 3 + 2];
    if (sv) memcpy(sv, d, sizeof d);
}

int lindy_calib_chol_solve(const lindy_real_t *h, const lindy_real_t *g, int n, lindy_real_t *x)
{
    lindy_real_t l[NMAX * NMAX], y[NMAX];
    if (n < 1 || n > NMAX) return LINDY_ERR_ARG;
    for (int i = 0; i < n; i++)
        for (int j = 0; j <= i; j++) {
            lindy_real_t s = h[i * n + j];
            for (int k = 0; k < j; k++) s -= l[i * n + k] * l[j * n + k];
            if (i == j) {
                if (!(s > LINDY_R(0.0))) return LINDY_ERR_SINGULAR;
                l[i * n + i] = (lindy_real_t)sqrt(s);
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    for (int i = 0; i < n; i++) {
        lindy_real_t s = g[i];
        for (int k = 0; k < i; k++) s -= l[i * n + k] * y[k];
        y[i] = s / l[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        lindy_real_t s = y[i];
        for (int k = i + 1; k < n; k++) s -= l[k * n + i] * x[k];
        x[i] = s / l[i * n + i];
    }
    return LINDY_OK;
}

void lindy_calib_rot_exp(lindy_real_t r[9], const lindy_real_t w[3])
{
    const lindy_real_t th = lindy_v3_norm(w);
    lindy_real_t k[9], k2[9];
    lindy_m3_skew(k, w);
    lindy_mat_mul(k2, k, k, 3, 3, 3);
    /* sin(th)/th and (1 - cos th)/th^2, by their series below 1e-4 rad */
    const lindy_real_t a = th < LINDY_R(1e-4) ? LINDY_R(1.0) - th * th / 6 : (lindy_real_t)sin(th) / th;
    const lindy_real_t b = th < LINDY_R(1e-4) ? LINDY_R(0.5) - th * th / 24 : (LINDY_R(1.0) - (lindy_real_t)cos(th)) / (th * th);
    lindy_m3_eye(r, LINDY_R(1.0));
    for (int i = 0; i < 9; i++) r[i] += a * k[i] + b * k2[i];
}

lindy_real_t lindy_calib_rot_angle(const lindy_real_t a[9], const lindy_real_t b[9])
{
    lindy_real_t d[9];
    /* d = A^T B */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) d[i * 3 + j] = a[0 * 3 + i] * b[0 * 3 + j] + a[1 * 3 + i] * b[1 * 3 + j] + a[2 * 3 + i] * b[2 * 3 + j];
    const lindy_real_t c = LINDY_R(0.5) * (d[0] + d[4] + d[8] - LINDY_R(1.0));
    const lindy_real_t sx = d[7] - d[5], sy = d[2] - d[6], sz = d[3] - d[1];
    const lindy_real_t s = LINDY_R(0.5) * (lindy_real_t)sqrt(sx * sx + sy * sy + sz * sz);
    return (lindy_real_t)atan2(s, c);
}
