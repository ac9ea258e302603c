/* The small dense linear algebra of the calibration estimator.
 *
 * core/la holds at most 52 rows and its streaming QR (qr_stream.h) at most 6
 * columns, while the linear calibration system (4.5) has 12 unknowns and 16
 * rows per image for up to LINDY_CALIB_MAX_POSES images; so these helpers are
 * local to tools/calibrate: a streaming Givens QR of up to 12 columns (rows
 * are folded in one at a time, so A is never stored and A^T A never formed),
 * the singular values of a small square matrix by one-sided Jacobi (accurate
 * down to the smallest one, which the condition number needs), the nearest
 * rotation of a 3 x 3 matrix (4.7)-(4.8), and a Cholesky solve for the
 * damped normal equations of the refinement. Row-major, nothing allocated.
 */
#ifndef LINDY_TOOLS_CALIB_LA_H
#define LINDY_TOOLS_CALIB_LA_H

#include "lindy_types.h"

#define LINDY_CALIB_LA_MAX_N 12 /**< unknowns of the streaming QR and the Cholesky solve */

typedef struct {
    int n;                                                     /**< unknowns */
    int rows;                                                  /**< rows folded in */
    lindy_real_t r[LINDY_CALIB_LA_MAX_N][LINDY_CALIB_LA_MAX_N + 1]; /**< [R | Q^T b], upper triangular */
    lindy_real_t resid2;                                       /**< squared residual of the rows folded in */
} lindy_calib_qr_t;

/** Empty accumulator; LINDY_ERR_ARG unless 1 <= n <= LINDY_CALIB_LA_MAX_N. */
int lindy_calib_qr_reset(lindy_calib_qr_t *q, int n);

/** Folds the row (a[0..n-1] | b) in, both multiplied by w. */
void lindy_calib_qr_add(lindy_calib_qr_t *q, const lindy_real_t *a, lindy_real_t b, lindy_real_t w);

/** Folds every row of another accumulator's [R | Q^T b] in (the two systems stacked). */
void lindy_calib_qr_merge(lindy_calib_qr_t *q, const lindy_calib_qr_t *other);

/** R x = Q^T b; LINDY_ERR_SINGULAR (x untouched) when a diagonal is below rcond times the largest. */
int lindy_calib_qr_solve(const lindy_calib_qr_t *q, lindy_real_t rcond, lindy_real_t *x);

/** The accumulator's R as an n x n row-major matrix (its singular values are A's). */
void lindy_calib_qr_rmat(const lindy_calib_qr_t *q, lindy_real_t *r);

/**
 * Singular values of the n x n row-major matrix a (n <= LINDY_CALIB_LA_MAX_N),
 * descending, by one-sided Jacobi on the columns; v (n x n, may be NULL)
 * receives the right singular vectors as columns, in the same order, and a
 * is overwritten with A V (its columns sigma_k u_k).
 */
void lindy_calib_svd(lindy_real_t *a, int n, lindy_real_t *sv, lindy_real_t *v);

/** sigma_max / sigma_min of the singular values sv (descending, n of them); INFINITY when sigma_min is 0. */
lindy_real_t lindy_calib_cond(const lindy_real_t *sv, int n);

/**
 * The rotation nearest m in the Frobenius norm (4.7)-(4.8): m = U D V^T and
 * R = U diag(1, 1, det(U V^T)) V^T, so that the result is proper even when m
 * is close to a reflection. sv (may be NULL) receives D. m and r may alias.
 */
void lindy_calib_nearest_rot(lindy_real_t r[9], const lindy_real_t m[9], lindy_real_t sv[3]);

/** Solves the symmetric positive definite n x n system h x = g by Cholesky; LINDY_ERR_SINGULAR when not positive. */
int lindy_calib_chol_solve(const lindy_real_t *h, const lindy_real_t *g, int n, lindy_real_t *x);

/** Rotation exp([w]x) by Rodrigues' formula. */
void lindy_calib_rot_exp(lindy_real_t r[9], const lindy_real_t w[3]);

/** Geodesic angle between two rotations, rad: acos((tr(A^T B) - 1) / 2), computed by atan2 for small angles. */
lindy_real_t lindy_calib_rot_angle(const lindy_real_t a[9], const lindy_real_t b[9]);

#endif /* LINDY_TOOLS_CALIB_LA_H */
