/* Streaming least squares by Givens rotations: rows are folded one at a time
 * into an upper-triangular R (and the rotated right-hand side), so a fit over
 * any number of samples needs only (n+1)^2 numbers and never forms A^T A.
 * Used for the small fits of the vision path (lines through contour points,
 * the undistortion polynomial), where n <= LINDY_QRS_MAX_COLS.
 */
#ifndef LINDY_QR_STREAM_H
#define LINDY_QR_STREAM_H

#include "lindy_types.h"

#define LINDY_QRS_MAX_COLS 6

typedef struct {
    int n;                                                  /**< unknowns */
    int rows;                                               /**< rows folded in */
    lindy_real_t r[LINDY_QRS_MAX_COLS + 1][LINDY_QRS_MAX_COLS + 1]; /**< [R | Q^T b; 0 | residual] */
} lindy_qrs_t;

/** Empty accumulator for n unknowns (1 <= n <= LINDY_QRS_MAX_COLS); LINDY_ERR_ARG otherwise. */
int lindy_qrs_reset(lindy_qrs_t *q, int n);

/** Folds the row (a[0..n-1] | b) in, scaled by weight w >= 0 (the row is multiplied by w). */
void lindy_qrs_add(lindy_qrs_t *q, const lindy_real_t *a, lindy_real_t b, lindy_real_t w);

/**
 * Replaces q by the R of the m x n row-major matrix A (destroyed), by
 * Householder reflections: for a batch of rows already in memory this costs
 * n square roots instead of one per row and column. The right-hand side is
 * zero (for lindy_qrs_null). LINDY_ERR_ARG for n out of range or m < 1.
 */
int lindy_qrs_from_rows(lindy_qrs_t *q, lindy_real_t *A, int m, int n);

/**
 * Solves R x = Q^T b. LINDY_ERR_SINGULAR (x untouched) when a diagonal of R is
 * below rcond times the largest one, or fewer rows than unknowns were added.
 */
int lindy_qrs_solve(const lindy_qrs_t *q, lindy_real_t rcond, lindy_real_t *x);

/** Residual norm ||A x - b|| of the least-squares solution. */
lindy_real_t lindy_qrs_residual(const lindy_qrs_t *q);

/**
 * Unit vector x minimising ||A x|| (the right-hand sides are ignored): the
 * null space of a homogeneous system such as thesis 1.89, by two steps of
 * inverse iteration on R^T R from the largest of the R^{-1} e_k; a zero diagonal entry of R is
 * lifted to eps times the largest so that an exactly rank-deficient system
 * gives its null vector. Returns ||A x|| (the smallest singular value when
 * the iteration has converged), or -1 with x untouched when no row was added.
 */
lindy_real_t lindy_qrs_null(const lindy_qrs_t *q, lindy_real_t *x);

#endif /* LINDY_QR_STREAM_H */
