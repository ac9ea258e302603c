/* The pose of a platform that turns freely (the Gough-Stewart) from the
 * edges of its legs: one step of the virtual visual servoing (thesis
 * 3.2.2.5-3.2.2.8) whose unknown is the twist [E-dot, omega] (3.36) and
 * whose pose moves on SE(3) by the exponential map (3.42)-(3.44), where the
 * four-axis observer adds a step to X4 (3.53).
 *
 * Every leg's piston is a cylinder of radius rod_radius_m on the line
 * A_i + s x_a through B_i; its edges' normals depend on the pose through
 * x_a-dot = M_a zeta (A.22) and B_i-dot = L_B zeta (A.18), (3.8)-(3.11) in
 * six columns (lindy_edge_kin_cols). The contour points of a side are
 * compressed to the 3 x 3 triangle U of their weighted matrix, as the
 * observer does (observer.h): the side adds the rows U M_s and the errors
 * U n_s of (3.12)-(3.13). One step solves [A; mu s I] zeta = -[e; 0]
 * (3.31)-(3.32) and moves the pose by gain zeta. The fits are of one image:
 * iterated, the steps converge on the pose that image shows.
 */
#ifndef LINDY_VVS_SE3_H
#define LINDY_VVS_SE3_H

#include "kin/kin.h"
#include "la/la.h"
#include "vision/camera.h"
#include "vision/edge_fit.h"

typedef struct {
    lindy_real_t gain;    /**< lambda of (3.28), (0, 1] */
    lindy_real_t damping; /**< mu of (3.32), relative to the largest column norm, >= 0 */
} lindy_vvs_se3_opts_t;

typedef struct {
    int nrows;               /**< rows stacked: 3 per side found */
    lindy_real_t resid;      /**< rms of the errors before the step (normalized image units) */
    lindy_real_t step_m;     /**< |gain zeta_v|, m */
    lindy_real_t step_rad;   /**< |gain zeta_omega|, rad */
} lindy_vvs_se3_info_t;

/** Rows one step may stack: two sides of every leg, three rows each. */
#define LINDY_VVS_SE3_MAX_ROWS (2 * 3 * LINDY_MAX_LEGS)

typedef struct {
    lindy_real_t a[LINDY_VVS_SE3_MAX_ROWS * LINDY_NPOSE6];
    lindy_real_t b[LINDY_VVS_SE3_MAX_ROWS];
    lindy_la_work_t la;
} lindy_vvs_se3_work_t;

/**
 * One step from the pose [e, rot] (rot row-major, its columns x_e, y_e, z_e) with fits[i] the
 * edges seen of leg i (a side not found adds nothing); writes the moved pose to e and rot, and
 * leaves k at the IKM of the pose it started from.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL, a model without a free rotation, bad options, or rot not a rotation
 * @retval LINDY_ERR_RANK      fewer rows than the six unknowns
 * @retval LINDY_ERR_UNREACHABLE, LINDY_ERR_SINGULAR, LINDY_ERR_NONFINITE  from the kinematics, the
 *                             edges (an axis through the optical centre) or the solve; pose untouched
 */
int lindy_vvs_se3_step(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_result_t *fits,
                       const lindy_vvs_se3_opts_t *o, lindy_kin_t *k, lindy_vvs_se3_work_t *w, lindy_real_t e[3],
                       lindy_real_t rot[9], lindy_vvs_se3_info_t *info);

#endif /* LINDY_VVS_SE3_H */
