/* Householder QR with column pivoting on caller-owned matrices (Golub & Van
 * Loan, Algorithm 5.4.1; LAPACK xGEQPF storage). */
#include "qr_pivot.h"

#include "../lindy_vec.h"

#define AT(r, c) a[(size_t)(r) * (size_t)lda + (size_t)(c)]

/* Squared norm of column c below row k - 1. */
static real_t col_norm2(const real_t *a, int m, int lda, int k, int c)
{
    real_t s = 0;
    for (int r = k; r < m; r++) s += AT(r, c) * AT(r, c);
    return s;
}

static void swap_cols(real_t *a, int m, int lda, int c1, int c2)
{
    for (int r = 0; r < m; r++) {
        real_t t = AT(r, c1);
        AT(r, c1) = AT(r, c2);
        AT(r, c2) = t;
    }
}

/* Reflection H = I - tau v v^T with H x = beta e_1 on column k, rows k..m-1;
 * v is stored below the diagonal with v[k] = 1 implied, beta on the diagonal. */
static real_t make_reflection(real_t *a, int m, int lda, int k)
{
    real_t x0 = AT(k, k), nrm = LINDY_SQRT(col_norm2(a, m, lda, k, k));
    if (nrm == 0) return 0;
    real_t beta = x0 >= 0 ? -nrm : nrm;
    real_t scale = 1 / (x0 - beta);
    for (int r = k + 1; r < m; r++) AT(r, k) *= scale;
    AT(k, k) = beta;
    return (beta - x0) / beta;
}

/* Applies the reflection of column k to the columns j > k of a. */
static void apply_reflection(real_t *a, int m, int n, int lda, int k, real_t tau)
{
    if (tau == 0) return;
    for (int j = k + 1; j < n; j++) {
        real_t s = AT(k, j);
        for (int r = k + 1; r < m; r++) s += AT(r, k) * AT(r, j);
        s *= tau;
        AT(k, j) -= s;
        for (int r = k + 1; r < m; r++) AT(r, j) -= s * AT(r, k);
    }
}

/* The same reflection on a vector b (m). */
static void reflect_vec(const real_t *a, int m, int lda, int k, real_t tau, real_t *b)
{
    if (tau == 0) return;
    real_t s = b[k];
    for (int r = k + 1; r < m; r++) s += AT(r, k) * b[r];
    s *= tau;
    b[k] -= s;
    for (int r = k + 1; r < m; r++) b[r] -= s * AT(r, k);
}

int lindy_qrp_factor(lindy_real_t *a, int m, int n, int lda, lindy_real_t *tau, int *perm, lindy_real_t *work,
                     lindy_real_t rcond, int *rank)
{
    if (a == NULL || tau == NULL || perm == NULL || work == NULL || rank == NULL || m < 1 || n < 1 || lda < n ||
        !(rcond > 0 && rcond < 1))
        return LINDY_ERR_ARG;
    for (int r = 0; r < m; r++)
        if (!lindy_allfinite(&AT(r, 0), n)) return LINDY_ERR_NONFINITE;
    const int kmax = m < n ? m : n;
    for (int j = 0; j < n; j++) perm[j] = j;
    for (int k = 0; k < kmax; k++) {
        /* pivot: the remaining column of largest norm below row k, recomputed
         * each step so that no downdating error can reorder close columns */
        int best = k;
        for (int j = k; j < n; j++) {
            work[j] = col_norm2(a, m, lda, k, j);
            if (work[j] > work[best]) best = j;
        }
        if (best != k) {
            swap_cols(a, m, lda, k, best);
            int t = perm[k];
            perm[k] = perm[best];
            perm[best] = t;
        }
        tau[k] = make_reflection(a, m, lda, k);
        apply_reflection(a, m, n, lda, k, tau[k]);
    }
    int r = 0;
    const real_t r00 = LINDY_FABS(AT(0, 0));
    while (r < kmax && LINDY_FABS(AT(r, r)) > rcond * r00) r++;
    *rank = r;
    return LINDY_OK;
}

void lindy_qrp_qt_mulv(const lindy_real_t *a, int m, int n, int lda, const lindy_real_t *tau, lindy_real_t *b)
{
    const int kmax = m < n ? m : n;
    for (int k = 0; k < kmax; k++) reflect_vec(a, m, lda, k, tau[k], b);
}

void lindy_qrp_q_mulv(const lindy_real_t *a, int m, int n, int lda, const lindy_real_t *tau, lindy_real_t *b)
{
    const int kmax = m < n ? m : n;
    for (int k = kmax - 1; k >= 0; k--) reflect_vec(a, m, lda, k, tau[k], b);
}

lindy_real_t lindy_qrp_solve(const lindy_real_t *a, int m, int n, int lda, const lindy_real_t *tau, const int *perm,
                             int rank, lindy_real_t *b, lindy_real_t *x)
{
    lindy_qrp_qt_mulv(a, m, n, lda, tau, b);
    for (int j = 0; j < n; j++) x[j] = 0;
    for (int i = rank - 1; i >= 0; i--) {
        real_t s = b[i];
        for (int j = i + 1; j < rank; j++) s -= AT(i, j) * x[perm[j]];
        x[perm[i]] = s / AT(i, i);
    }
    real_t res = 0;
    for (int r = rank; r < m; r++) res += b[r] * b[r];
    return LINDY_SQRT(res);
}

void lindy_qrp_dependent(const lindy_real_t *a, int n, int lda, int rank, lindy_real_t *k, int ldk)
{
    const int nd = n - rank;
    for (int c = 0; c < nd; c++)
        for (int i = rank - 1; i >= 0; i--) {
            real_t s = AT(i, rank + c);
            for (int j = i + 1; j < rank; j++) s -= AT(i, j) * k[(size_t)j * (size_t)ldk + (size_t)c];
            k[(size_t)i * (size_t)ldk + (size_t)c] = s / AT(i, i);
        }
}
