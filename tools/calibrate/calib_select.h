/* Choosing the calibration poses: the subset of candidate images whose
 * stacked linear system (4.5) is best conditioned.
 *
 * Greedy forward selection: each step adds the candidate that gives the
 * stacked system the most useful rank, then (once the 12 unknowns of (4.4)
 * are all fixed) the smallest condition number sigma_max / sigma_min, then
 * (while some are not) the largest product of the singular values that are
 * not zero, which is how far the set already fixes the ones it does. Each
 * candidate's rows are reduced once to their 12 x 12 R (calib_la.h), so a
 * step costs one 24-row fold and one 12 x 12 SVD per candidate. Candidates
 * equal to a pose already chosen (within 1e-9) are skipped: a repeated
 * image adds noise averaging but no geometry.
 */
#ifndef LINDY_TOOLS_CALIB_SELECT_H
#define LINDY_TOOLS_CALIB_SELECT_H

#include "calib_set.h"

typedef struct {
    int n;                                     /**< poses chosen */
    int idx[LINDY_CALIB_MAX_POSES];            /**< candidates' indices, in the order chosen */
    lindy_real_t cond[LINDY_CALIB_MAX_POSES];  /**< condition number after each addition (INFINITY while rank < 12) */
    int rank[LINDY_CALIB_MAX_POSES];           /**< numerical rank after each addition */
} lindy_calib_selection_t;

/**
 * Picks `want` of the candidate poses (rows from `pts`). Returns LINDY_OK,
 * LINDY_ERR_ARG (NULL, want above the number of candidates or the
 * capacity), lindy_calib_check_set()'s refusals for the whole candidate set
 * (too few, identical, coplanar: no subset can do better), the same for the
 * chosen subset (want below LINDY_CALIB_MIN_POSES, fewer distinct poses
 * than want), LINDY_CALIB_ERR_RANK when the chosen subset's
 * sigma_min / sigma_max is below rcond. The selection is written in every
 * case but the first.
 */
int lindy_calib_select(const lindy_calib_set_t *cand, int want, lindy_calib_points_t pts, lindy_real_t rcond,
                       lindy_calib_selection_t *out);

#endif /* LINDY_TOOLS_CALIB_SELECT_H */
