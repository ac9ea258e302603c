/* Householder QR with column pivoting (Businger-Golub) on caller-owned
 * matrices of any size: A P = Q R, in place.
 *
 * core/la's lindy_la_* routines are sized for the small systems of the
 * cycle (LINDY_LA_MAX_ROWS x LINDY_LA_MAX_COLS); this one works on whatever
 * the caller hands in, with the row stride given, and keeps its scratch in
 * caller arrays too. It is meant for the off-line sized problems of
 * identification: the rank and the base columns of a regressor stacked over
 * many states, the linear combinations of the dependent columns, and the
 * least-squares solve on the base columns. No routine allocates.
 *
 * Storage after lindy_qrp_factor (LAPACK's convention): R on and above the
 * diagonal, the Householder vectors v_k below it (v_k[k] = 1 implied), their
 * factors in tau, and perm[j] the original column now at position j.
 * The pivot column at step k is the remaining one of largest norm (the norms
 * are recomputed at every step, not downdated), so |R_00| >= |R_11| >= ...
 * and the numerical rank is the number of |R_kk| > rcond |R_00|.
 */
#ifndef LINDY_QR_PIVOT_H
#define LINDY_QR_PIVOT_H

#include "lindy_types.h"

/**
 * Factorises the m x n row-major matrix a (row stride lda >= n) in place.
 * @param tau   [out] min(m, n) Householder factors
 * @param perm  [out] n column indices
 * @param work  scratch of n reals
 * @param rcond relative pivot threshold of the rank (> 0 and < 1)
 * @param rank  [out] numerical rank
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL, m or n < 1, lda < n, rcond out of range
 * @retval LINDY_ERR_NONFINITE a not finite (a partly overwritten, rank not written)
 */
int lindy_qrp_factor(lindy_real_t *a, int m, int n, int lda, lindy_real_t *tau, int *perm, lindy_real_t *work,
                     lindy_real_t rcond, int *rank);

/** b (m) := Q^T b, with the first k = min(m, n) reflections of a factorisation. */
void lindy_qrp_qt_mulv(const lindy_real_t *a, int m, int n, int lda, const lindy_real_t *tau, lindy_real_t *b);

/** b (m) := Q b, the inverse of lindy_qrp_qt_mulv. */
void lindy_qrp_q_mulv(const lindy_real_t *a, int m, int n, int lda, const lindy_real_t *tau, lindy_real_t *b);

/**
 * Basic least-squares solution from a factorisation of rank r: x[perm[j]] for
 * j < r from R11 x_b = (Q^T b)[0..r), and 0 on the n - r dropped columns.
 * b (m) is overwritten by Q^T b. Returns the residual norm ||A x - b||, the
 * norm of (Q^T b)[r..m).
 */
lindy_real_t lindy_qrp_solve(const lindy_real_t *a, int m, int n, int lda, const lindy_real_t *tau, const int *perm,
                             int rank, lindy_real_t *b, lindy_real_t *x);

/**
 * K = R11^{-1} R12, rank x (n - rank) row-major with row stride ldk >= n - rank:
 * the dependent columns (positions rank..n-1 of A P) as combinations of the
 * independent ones, A P[:, r:] = A P[:, :r] K up to the dropped R22.
 */
void lindy_qrp_dependent(const lindy_real_t *a, int n, int lda, int rank, lindy_real_t *k, int ldk);

#endif /* LINDY_QR_PIVOT_H */
