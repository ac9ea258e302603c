/* Householder QR with column pivoting (Golub & Van Loan 5.4.1). */
#include "dense_lsq.h"

#include <math.h>

static double col_norm2(const double *c, int from, int m)
{
    double s = 0;
    for (int i = from; i < m; i++) s += c[i] * c[i];
    return s;
}

static void swap_cols(double *A, int m, int a, int b, int *perm)
{
    if (a == b) return;
    for (int i = 0; i < m; i++) {
        double t = A[a * m + i];
        A[a * m + i] = A[b * m + i];
        A[b * m + i] = t;
    }
    int t = perm[a];
    perm[a] = perm[b];
    perm[b] = t;
}

/* Reflect columns k.. of A and b by the Householder vector that zeros A[k+1.., k]. */
static void reflect(double *A, double *b, int m, int n, int k)
{
    double *c = A + k * m;
    double alpha = sqrt(col_norm2(c, k, m));
    if (alpha == 0) return;
    if (c[k] > 0) alpha = -alpha;
    c[k] -= alpha;
    double vv = col_norm2(c, k, m);
    for (int j = k + 1; j <= n; j++) {
        double *t = j < n ? A + j * m : b;
        double s = 0;
        for (int i = k; i < m; i++) s += c[i] * t[i];
        s = 2 * s / vv;
        for (int i = k; i < m; i++) t[i] -= s * c[i];
    }
    c[k] = alpha;
}

int lindy_dense_lsq(double *x, double *A, double *b, int m, int n, double rcond, double *work, int *perm)
{
    if (m < 1 || n < 1) return -1;
    for (int j = 0; j < n; j++) perm[j] = j;
    int steps = m < n ? m : n, rank = 0;
    double r00 = 0;
    for (int k = 0; k < steps; k++) {
        int best = k;
        double bn = -1;
        for (int j = k; j < n; j++) {
            double cn = col_norm2(A + j * m, k, m);
            if (cn > bn) bn = cn, best = j;
        }
        swap_cols(A, m, k, best, perm);
        reflect(A, b, m, n, k);
        double rkk = fabs(A[k * m + k]);
        if (k == 0) r00 = rkk;
        if (rkk > rcond * r00 && rkk > 0) rank = k + 1;
        else break;
    }
    for (int j = 0; j < n; j++) work[j] = 0;
    for (int k = rank - 1; k >= 0; k--) {
        double s = b[k];
        for (int j = k + 1; j < rank; j++) s -= A[j * m + k] * work[j];
        work[k] = s / A[k * m + k];
    }
    for (int j = 0; j < n; j++) x[perm[j]] = work[j];
    return rank;
}
