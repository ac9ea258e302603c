/* The linear camera-robot calibration from the leg edges (thesis 4.1.3.1,
 * 4.1-4.8).
 *
 * Every rod edge measured at a known pose gives the constraint
 * ^c n^T (^cR_o ^oB + ^ct_o) = -r (4.2): the axis point B lies at the rod's
 * radius behind the edge's interpretation plane. It is linear in the 12
 * numbers x = [r_1 r_2 r_3 ^ct_o] (4.4), the rows of ^cR_o and the
 * translation, so the rows of all edges of all images stack into A x = b
 * (4.5)-(4.6), solved here by least squares (a streaming Givens QR, so A is
 * never stored). The 3 x 3 part is then replaced by the nearest rotation
 * (4.7)-(4.8); the thesis keeps the translation of x, which was estimated
 * together with the unconstrained 3 x 3 part, so the translation is solved
 * once more with the rotation fixed (3 unknowns, the same rows), which is
 * what the reported pose uses (the thesis's own is kept in x).
 *
 * Every point of the axis satisfies (4.1), so besides the thesis's B
 * (LINDY_CALIB_POINTS_B) the elbow end A can give a second row per edge
 * (LINDY_CALIB_POINTS_AB); the two rows differ by n^T R (B - A) = 0, the
 * edge's direction constraint. With B only and the Quattro's nacelle, the B
 * points of one image lie in one horizontal plane, so the poses must differ
 * in height (lindy_calib_check_set).
 *
 * The condition number reported is sigma_max / sigma_min of A as built (SI
 * units: metres in the first nine columns, 1 in the last three).
 */
#ifndef LINDY_TOOLS_CALIB_LINEAR_H
#define LINDY_TOOLS_CALIB_LINEAR_H

#include "calib_la.h"
#include "calib_set.h"

typedef struct {
    lindy_calib_points_t points; /**< axis points giving rows (LINDY_CALIB_POINTS_B, the thesis's) */
    lindy_real_t rcond;          /**< smallest sigma_min / sigma_max of A accepted (1e-9) */
} lindy_calib_linear_opts_t;

typedef struct {
    lindy_real_t x[LINDY_CALIB_NX];  /**< least-squares solution of (4.5): r_1, r_2, r_3, ^ct_o */
    lindy_real_t rot[9];             /**< R = (^cR_o)^T after (4.7)-(4.8), camera-to-base as camera.h */
    lindy_real_t pos_m[3];           /**< optical centre in the base frame, from the translation re-solved with rot */
    lindy_real_t sv[LINDY_CALIB_NX]; /**< singular values of A, descending */
    lindy_real_t cond;               /**< sv[0] / sv[11] */
    lindy_real_t rot_sv[3];          /**< D of (4.7): all 1 for exact data */
    lindy_real_t rmse_x_m;           /**< RMSE of the residuals of (4.5) at x (before 4.8) */
    lindy_real_t rmse_m;             /**< RMSE of (4.1) at (rot, pos_m): Table 4.1's "linear solution" */
    int nrows;                       /**< rows of A */
} lindy_calib_linear_t;

/** points = LINDY_CALIB_POINTS_B, rcond = 1e-9. */
void lindy_calib_linear_defaults(lindy_calib_linear_opts_t *o);

/**
 * Rows of (4.4) for one edge and one axis point p (base frame): a[12] and
 * the right-hand side -r of (4.6).
 */
void lindy_calib_linear_row(const lindy_calib_edge_t *e, const lindy_real_t p[3], lindy_real_t a[LINDY_CALIB_NX],
                            lindy_real_t *b);

/**
 * Folds every row of pose p into q (reset to 12 unknowns by the caller):
 * lindy_calib_select() stacks poses with it.
 */
void lindy_calib_linear_fold_pose(const lindy_calib_pose_t *p, lindy_calib_points_t pts, lindy_calib_qr_t *q);

/**
 * The linear solution. Returns LINDY_OK, lindy_calib_check_set()'s refusals,
 * LINDY_CALIB_ERR_RANK when sigma_min / sigma_max < rcond (sv, cond and
 * nrows are still written), LINDY_ERR_ARG (NULL, bad options).
 */
int lindy_calib_linear(const lindy_calib_set_t *s, const lindy_calib_linear_opts_t *o, lindy_calib_linear_t *out);

/**
 * RMSE of the constraint residuals n^T R^T (p - pos) + r (4.1)-(4.2) over the
 * axis points `pts` of every edge, in metres: Table 4.1's measure.
 */
lindy_real_t lindy_calib_constraint_rmse(const lindy_calib_set_t *s, lindy_calib_points_t pts, const lindy_real_t rot[9],
                                         const lindy_real_t pos_m[3]);

#endif /* LINDY_TOOLS_CALIB_LINEAR_H */
