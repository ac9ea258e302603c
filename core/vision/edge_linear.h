/* The linear edge observer of Lemma 2 (thesis 3.3.4.1, 3.92-3.111): the
 * end-effector pose from the edges of every leg seen in one image, and its
 * velocity from their rates, by linear least squares and no iteration over
 * images.
 *
 * A rod of radius r whose axis passes through B (camera frame) has edges
 * with B^T n = -r (3.92) for both sides. The thesis takes the first rods,
 * writes B_11 = B_21 + B21B11 with a constant vector on the nacelle's rigid
 * part (3.95-3.96) and solves two 4 x 3 systems for B_21 and B_31 (3.97-3.98),
 * then the pose from C_2 and C_3 (3.104-3.110). lindy's nacelle carries every
 * leg end on the one pose X4 = [E, theta] (robot_params.h):
 *   B_i = E + r_x,i x_e + r_y,i y_e + c_i,   x_e = cos(theta) x_e0 + sin(theta) y_e0,
 * and a rod's axis point is B_ij = B_i + s_j z_pi (rod.h). In camera axes,
 * with p_c = R (p_o - o) and m = R^T n:
 *   m^T E + cos(theta) m^T a_i + sin(theta) m^T b_i = -r - m^T (c_i + s_j z_pi - o)   (3.94)
 * with a_i = r_x,i x_e0 + r_y,i y_e0 and b_i = r_x,i y_e0 - r_y,i x_e0: one row
 * per edge, linear in u = [E, cos(theta), sin(theta)] (the thesis's (3.97)
 * with the nacelle of lindy's model). Its least-squares solution (3.98) gives
 * theta = atan2(u_5, u_4); the rows are then solved again for [E, theta]
 * linearised about it, which puts the estimate on cos^2 + sin^2 = 1 (two
 * Gauss-Newton steps, exact on exact edges).
 *
 * Velocity (3.99)-(3.101): d/dt (B^T n) = 0 gives, per edge,
 *   m^T (E-dot + theta-dot dB_i/dtheta) = -n-dot^T B_c
 * with B_c the rod's axis point in camera axes at the pose just found,
 * a 4-unknown system with the same rows (3.108-3.111 for this nacelle).
 *
 * Which rod of a leg an edge pair belongs to is given (the ROI's), so any rod
 * serves, not only the first. At least three legs with both sides (six rows
 * for five unknowns, not all from one leg) are needed; fewer is
 * LINDY_ERR_RANK. Nothing here allocates.
 */
#ifndef LINDY_VISION_EDGE_LINEAR_H
#define LINDY_VISION_EDGE_LINEAR_H

#include "la/la.h"
#include "robot/model.h"
#include "vision/camera.h"

#define LINDY_EDGE_LINEAR_MAX (2 * LINDY_MAX_LEGS) /**< edge pairs one solve takes */

/** Both fitted edges of one rod in one image (edge_fit.h orientation: n . c < 0 inside). */
typedef struct {
    int leg, rod;
    lindy_real_t n[2][3];   /**< left and right normals, camera frame, unit */
    lindy_real_t nd[2][3];  /**< their rates, 1/s (velocity only) */
} lindy_edge_pair_t;

typedef struct {
    int rows;               /**< edges used */
    lindy_real_t cond;      /**< |R_00| / |R_nn| of the linear system (3.97) */
    lindy_real_t resid_m;   /**< rms of the rows' residuals after the solve: m for the pose, m/s for the rate */
} lindy_edge_linear_info_t;

/**
 * Pose X4 from the edge pairs e[0..n) of one image (3.92-3.98, 3.110).
 * LINDY_OK; LINDY_ERR_ARG (NULL, n outside 1..LINDY_EDGE_LINEAR_MAX, a bad
 * leg or rod); LINDY_ERR_NONFINITE; LINDY_ERR_RANK when the rows do not fix
 * the pose (fewer than three legs). info may be NULL.
 */
int lindy_edge_linear_pose(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_pair_t *e, int n,
                           lindy_la_work_t *w, lindy_real_t x[LINDY_NPOSE], lindy_edge_linear_info_t *info);

/**
 * Velocity X4-dot at pose x from the pairs' normals and their rates
 * (3.99-3.101, 3.111). Same returns as lindy_edge_linear_pose().
 */
int lindy_edge_linear_rate(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_pair_t *e, int n,
                           const lindy_real_t x[LINDY_NPOSE], lindy_la_work_t *w, lindy_real_t xd[LINDY_NPOSE],
                           lindy_edge_linear_info_t *info);

#endif /* LINDY_VISION_EDGE_LINEAR_H */
