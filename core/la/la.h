/* lindy core linear algebra: one small C interface, two backends.
 *
 * Matrices are dense, row-major, passed as (pointer, rows, cols) with
 * rows <= LINDY_LA_MAX_ROWS and cols <= LINDY_LA_MAX_COLS. All scratch memory
 * lives in a caller-owned lindy_la_work_t, so no routine allocates or keeps
 * state between calls.
 *
 * Backends (selected at link time, same symbols):
 *   la_ref.c    plain C11 reference (Householder QR with column pivoting)
 *   la_eigen.cpp Eigen 3.4 shim (ColPivHouseholderQR on fixed-maximum-size
 *               matrices, no heap, no exceptions)
 *
 * Rank-deficient behaviour (both backends): the factorisation is
 * A P = Q R with column pivoting. A diagonal entry with
 * |R_kk| <= rcond * |R_00| counts as zero; rank is the number of the others.
 * When rank < n the routine returns LINDY_ERR_RANK (LINDY_ERR_SINGULAR for
 * lindy_la_solve) and still writes the basic least-squares solution: the
 * components of x on the n - rank dropped pivot columns are zero. That
 * solution minimises ||A x - b|| but is not the minimum-norm one, and which
 * columns get dropped may differ between backends when columns tie.
 */
#ifndef LINDY_LA_H
#define LINDY_LA_H

#include "../lindy_types.h"

/** Scratch memory for one call; reuse it freely between calls. */
typedef struct {
    lindy_real_t qr[(LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS) * LINDY_LA_MAX_COLS]; /**< factorised copy */
    lindy_real_t rhs[LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS];                     /**< transformed rhs */
    lindy_real_t aux[4 * LINDY_LA_MAX_COLS];                                      /**< norms, tau, temp */
    int perm[LINDY_LA_MAX_COLS];                                                  /**< column pivots */
} lindy_la_work_t;

/** Diagnostics of one solve. */
typedef struct {
    int rank;               /**< numerical rank found by the pivoted QR */
    lindy_real_t rdiag_max; /**< |R_00|, the largest pivot */
    lindy_real_t rdiag_min; /**< smallest |R_kk| over k < n */
    lindy_real_t resid;     /**< ||A x - b||_2 of the returned x (augmented system for dls) */
} lindy_la_info_t;

/** Default relative rank threshold used when rcond <= 0: n * machine epsilon. */
lindy_real_t lindy_la_default_rcond(int n);

/**
 * Least squares min ||A x - b|| by Householder QR (m >= n).
 * @param x     [out] n
 * @param A     m x n row-major
 * @param b     m
 * @param rcond relative pivot threshold, <= 0 for the default
 * @param info  [out] may be NULL
 * @retval LINDY_OK, LINDY_ERR_RANK (basic solution written), LINDY_ERR_ARG
 *         (NULL, m < n, n < 1, sizes above capacity, rcond not finite),
 *         LINDY_ERR_NONFINITE (A or b not finite, or the solution overflows;
 *         x untouched, info not written)
 */
int lindy_la_lstsq(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int m, int n,
                   lindy_real_t rcond, lindy_la_work_t *w, lindy_la_info_t *info);

/**
 * Damped least squares: solves [A; mu I] x = [b; 0] by QR, thesis (3.31)-(3.32).
 * Requires m + n <= LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS, m >= 0, mu >= 0.
 * With mu > 0 the augmented matrix has full column rank, so the call cannot
 * return LINDY_ERR_RANK unless mu is below the rank threshold.
 */
int lindy_la_dls(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int m, int n,
                 lindy_real_t mu, lindy_la_work_t *w, lindy_la_info_t *info);

/**
 * Square solve A x = b (n x n) by pivoted QR.
 * @retval LINDY_OK, LINDY_ERR_SINGULAR (rank < n, basic solution written),
 *         LINDY_ERR_ARG, LINDY_ERR_NONFINITE
 */
int lindy_la_solve(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int n,
                   lindy_real_t rcond, lindy_la_work_t *w, lindy_la_info_t *info);

/** Name of the backend linked in: "ref" or "eigen". */
const char *lindy_la_backend(void);

#endif /* LINDY_LA_H */
