/* Rows of the virtual visual servoing system for one ROI (thesis 3.12-3.17,
 * 3.23-3.27): the posture error of the contour points measured on one
 * element against the virtual element's edges, and its interaction matrix.
 *
 * For every point p* (undistorted normalized, as [x, y, 1]) of side s with
 * robust weight w, one row:
 *   error        sqrt(w) p*^T n_s                                   (3.12)
 *   interaction  sqrt(w) p*^T [M_s, dt/2 M_s]    for 8 columns      (3.24), (3.27)
 *                sqrt(w) p*^T M_s                for 4 columns (pose only)
 * n_s is the virtual edge at the ROI's instant (the caller evolves it back
 * in time, 3.18) and dt the ROI's time offset from the estimate's instant
 * (negative for a past ROI). The unknowns are [X4-dot, X4-ddot] (8) or
 * X4-dot (4). Points of weight 0 and sides not found give no rows.
 */
#ifndef LINDY_VVS_ROWS_H
#define LINDY_VVS_ROWS_H

#include "lindy_types.h"
#include "vision/edge_fit.h"
#include "vision/edge_kin.h"

/**
 * Appends the rows of one ROI to e (column) and L (row-major, ncols wide),
 * starting at row *nrows, which is advanced. n[s] may differ from ek->n[s]
 * (an evolved edge); ek supplies M_L, M_R. Returns LINDY_OK,
 * LINDY_ERR_ARG (NULL, ncols not 4 or 8) or LINDY_ERR_CAPACITY (more than
 * max_rows rows in all; nothing appended).
 */
int lindy_vvs_rows(const lindy_edge_result_t *fit, const lindy_real_t n[2][3], const lindy_edge_kin_t *ek,
                   lindy_real_t dt, int ncols, lindy_real_t *e, lindy_real_t *L, int max_rows, int *nrows);

/** The largest column norm of the rows x ncol row-major A: the scale s of the damping mu s of (3.32). */
lindy_real_t lindy_vvs_max_col_norm(const lindy_real_t *a, int rows, int ncol);

#endif /* LINDY_VVS_ROWS_H */
