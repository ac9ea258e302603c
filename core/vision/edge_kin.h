/* Image edges of a cylindrical element and their differential kinematics
 * (thesis 1.97-1.99 and 3.1-3.11).
 *
 * All vectors are in the camera frame: x the unit axis, B a point on the
 * axis relative to the optical centre, n_L and n_R the unit normals of the
 * two interpretation planes tangent to the cylinder, with B^T n = -r (1.99),
 * so n . c < 0 for the points c between the contours (as edge_fit.h orients
 * its fitted normals). Left is the thesis's side: walking along the image of
 * the axis in the direction of x, the left contour is on the left hand.
 *
 * The pose-velocity maps are for the minimal velocity: X4-dot = [E-dot,
 * theta-dot], or the twist [E-dot, omega] of a platform that turns freely
 * (lindy_edge_kin_cols with 6 columns). M_x and L_B (2.148), (2.141) come
 * from lindy_kin (base frame) and are turned into camera axes here, the
 * camera being fixed to the base.
 */
#ifndef LINDY_EDGE_KIN_H
#define LINDY_EDGE_KIN_H

#include "kin/pose.h"
#include "robot/robot_params.h"
#include "lindy_types.h"
#include "vision/camera.h"

typedef struct {
    lindy_real_t x[3];                        /**< axis, camera frame */
    lindy_real_t b[3];                        /**< axis point, camera frame */
    lindy_real_t n[2][3];                     /**< n_L, n_R (1.97), (1.98) */
    lindy_real_t dist_m;                      /**< d_x: distance of the axis from the optical centre */
    lindy_real_t mn[2][3 * LINDY_NDOF_MAX];   /**< M_L, M_R: n_s-dot = M_s X4-dot (3.8)-(3.11), 3 x ncol row-major
                                                   (lindy_edge_kin: 3 x 4) */
} lindy_edge_kin_t;

/**
 * Edge normals (1.97), (1.98) of the cylinder of radius r with unit axis x
 * through b (camera frame). LINDY_ERR_SINGULAR when the axis passes within r
 * of the optical centre, LINDY_ERR_ARG when x is not unit within 1e-6 or
 * r <= 0, LINDY_ERR_NONFINITE for NaN or Inf.
 */
int lindy_edge_normals(const lindy_real_t x[3], const lindy_real_t b[3], lindy_real_t r, lindy_real_t n[2][3]);

/**
 * Normals and their pose-velocity maps for an element with base-frame axis
 * x_o through b_o, radius r, and x_o-dot = M_x X4-dot, b_o-dot = L_B X4-dot
 * (3 x 4 row-major, base frame). Same returns as lindy_edge_normals(), and
 * LINDY_ERR_SINGULAR when B^T (x x n_s) of (3.7) vanishes.
 */
int lindy_edge_kin(const lindy_camera_t *cam, const lindy_real_t x_o[3], const lindy_real_t b_o[3], lindy_real_t r,
                   const lindy_real_t mx[3 * LINDY_NPOSE], const lindy_real_t lb[3 * LINDY_NPOSE], lindy_edge_kin_t *out);

/**
 * The same for maps of ncol columns (3 x ncol row-major, 1 .. LINDY_NDOF_MAX): the twist's six
 * for a free rotation. LINDY_ERR_ARG for ncol out of range.
 */
int lindy_edge_kin_cols(const lindy_camera_t *cam, const lindy_real_t x_o[3], const lindy_real_t b_o[3], lindy_real_t r,
                        const lindy_real_t *mx, const lindy_real_t *lb, int ncol, lindy_edge_kin_t *out);

#endif /* LINDY_EDGE_KIN_H */
