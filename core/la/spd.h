/* Small symmetric positive definite systems by Cholesky (n <= LINDY_LA_MAX_COLS):
 * the information matrices of the observer's filter. Row-major, in place. */
#ifndef LINDY_LA_SPD_H
#define LINDY_LA_SPD_H

#include "lindy_types.h"

/** A = L L^T, L written over the lower triangle of A. LINDY_ERR_SINGULAR when a pivot is not positive. */
int lindy_spd_chol(lindy_real_t *a, int n);

/** Solves L L^T x = b with the factor of lindy_spd_chol(); x may alias b. */
void lindy_spd_solve(const lindy_real_t *l, int n, const lindy_real_t *b, lindy_real_t *x);

/** inv = (L L^T)^-1 from the factor, full symmetric n x n. */
void lindy_spd_inverse(const lindy_real_t *l, int n, lindy_real_t *inv);

#endif
