/* Dense least squares for the plant's reference torques: sizes are set by
 * the simulated multibody (tens of rows and columns), so the core's
 * fixed-capacity linear algebra is not used here. */
#ifndef LINDY_SIM_DENSE_LSQ_H
#define LINDY_SIM_DENSE_LSQ_H

/**
 * min ||A x - b|| by Householder QR with column pivoting; basic solution
 * (zeros on the columns beyond the numerical rank, |R_kk| <= rcond |R_00|).
 * A is m x n column-major and b has m entries; both are overwritten.
 * work needs n doubles, perm n ints. Returns the rank, or -1 for bad sizes.
 */
int lindy_dense_lsq(double *x, double *A, double *b, int m, int n, double rcond, double *work, int *perm);

#endif
