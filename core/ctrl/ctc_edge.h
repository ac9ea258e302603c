/* The edge space of ES-CTC (thesis (3.80)-(3.91)): the image edges of the
 * lower legs as control variable, and the differential model L_n that maps
 * their velocities to the element-direction velocities of ctc_dirs.h.
 *
 * Control variable. N = [n_L1, n_R1, ..., n_Ln, n_Rn] (3.81), (3.87): the
 * left and right edges of one rod of every lower leg (the thesis's first
 * rod, rod 0 of vision/rod.h, unless the caller names the other one: both
 * rods of a parallelogram have the leg's direction x_a, so (3.82)-(3.89)
 * hold for either), each as a pixel line n with n^T [u, v, 1] = 0 for the
 * pixels (u, v) of the edge in the undistorted image. The line is the image
 * of the interpretation plane of unit camera normal c_n (edge_kin.h) through
 * the pinhole K of the camera: c_n = K^T n / |K^T n| (3.82), and the free
 * scale of n is fixed by |K^T n| = 1, so n = K^-T c_n and n^T [u, v, 1] is
 * c_n^T [x, y, 1] in normalized coordinates. The lens distortion is not part
 * of this space: measured lines come from undistorted contour points, as
 * edge_fit.h reports them.
 *
 * Differential model (3.83)-(3.89), in camera axes. Per leg, the direction
 * of the lower leg is x_a = c_nL x c_nR / |c_nL x c_nR| (3.82) and
 *   x_a-dot = M_n [n_L-dot; n_R-dot]
 *   M_n = pi(x_a) / |x| [ -[c_nR]x pi(c_nL) K^T ,  [c_nL]x pi(c_nR) K^T ]   (3.84)-(3.86)
 * with x = c_nL x c_nR (pi(v) = I - v v^T for a unit v, and |K^T n| = 1). The
 * other directions follow through the pose: x_pe-dot = [M_p; M_e] M_a^+ x_a-dot
 * (3.88), M_a^+ by the 4 x 4 normal equations. L_n = [M_na; M_ape M_na] of
 * (3.89) is stored with its rows in the order of X (3.113), x_p first, so
 * that it maps N-dot to X-dot directly; it has one null direction per edge
 * (the scale of each line).
 *
 * Second order. (3.90) needs L_n-dot N-dot. It is computed analytically,
 * from the identity L_n J_N = M_X, where N-dot = J_N X4-dot and X-dot =
 * M_X X4-dot: it holds at every pose, so along the motion
 *   L_n-dot N-dot = M_X-dot X4-dot - L_n J_N-dot X4-dot
 * and both terms are accelerations at zero pose acceleration: the direction
 * accelerations of lindy_kin_dkm2 (3.114) and the edge accelerations N-ddot
 * below. This is exact and costs one evaluation of the state; a central
 * difference of L_n would cost two more and carry its step error (the test
 * checks the identity against one). N-ddot differentiates the edge velocity
 * n-dot = alpha x + beta x x n of (3.3)-(3.7) once more, with the rod's
 * x-ddot and B-ddot from the second-order kinematics.
 */
#ifndef LINDY_CTC_EDGE_H
#define LINDY_CTC_EDGE_H

#include "../la/la.h"
#include "../vision/camera.h"
#include "ctc_dirs.h"

#define LINDY_CTC_NEDGE (2 * LINDY_MAX_LEGS) /**< edges: left and right of one rod per leg */
#define LINDY_CTC_NN (3 * LINDY_CTC_NEDGE)   /**< length of N, 24 for four legs */

typedef struct {
    int nleg;
    int order;                                     /**< 1: N, N-dot and the models; 2: also N-ddot */
    int rod[LINDY_MAX_LEGS];                       /**< the rod (0, 1) whose edges stand for each leg */
    lindy_real_t n[LINDY_CTC_NN];                  /**< N, pixel lines with |K^T n| = 1 */
    lindy_real_t nd[LINDY_CTC_NN];                 /**< N-dot */
    lindy_real_t ndd[LINDY_CTC_NN];                /**< N-ddot (order 2, else 0) */
    lindy_real_t nc[LINDY_CTC_NEDGE][3];           /**< unit camera normals c_n = K^T n */
    lindy_real_t mx[LINDY_CTC_NDIR_MAX * LINDY_NPOSE]; /**< M_X in camera axes (3.112): X-dot = M_X X4-dot */
    /* L_n (3.89), X-dot = L_n N-dot with rows in X order, in factors (lindy_ctc_edges_ln_mulv):
     * its x_a rows are the block-diagonal M_na (3.87), its x_p and x_e rows M_X P. */
    lindy_real_t mna[LINDY_MAX_LEGS][18];          /**< leg i's 3 x 6 block of M_na, row-major */
    lindy_real_t pn[LINDY_NPOSE * LINDY_CTC_NN];   /**< P = M_a^+ M_na (3.88), 4 x nn row-major */
} lindy_ctc_edges_t;

/** What the law takes from the reference's edge space: N and its derivatives without the
 * models, which are the bulk of lindy_ctc_edges_t. Keeping only this of the reference lets
 * the reference and the current state pass through one full edge space in turn. */
typedef struct {
    int nleg;
    int order;
    lindy_real_t n[LINDY_CTC_NN];   /**< N* */
    lindy_real_t nd[LINDY_CTC_NN];  /**< N*-dot */
    lindy_real_t ndd[LINDY_CTC_NN]; /**< N*-ddot */
} lindy_ctc_edge_ref_t;

/**
 * The edge space of the state k (order >= 1; N-ddot also when order is 2).
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL, a robot without the direction vector, k below order 1
 * @retval LINDY_ERR_SINGULAR  a rod axis passes within its radius of the camera centre, its
 *                             edges are degenerate (3.7), or M_a^T M_a is singular
 * @retval LINDY_ERR_NONFINITE a non-finite model value
 */
int lindy_ctc_edges(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, lindy_ctc_edges_t *out,
                    lindy_la_work_t *w);

/** The same with leg i's edges those of rod rod[i] (0 or 1; NULL: rod 0 for every leg, as
 *  lindy_ctc_edges). LINDY_ERR_ARG also for a rod other than 0 or 1. */
int lindy_ctc_edges_of(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, const int *rod,
                       lindy_ctc_edges_t *out, lindy_la_work_t *w);

/**
 * The offset of one leg's measured edges from the virtual ones, in the units of N:
 * off = K^-T (+-n_meas - n_virt) for each side (3 values each, left then right), with
 * n_virt and n_meas the unit interpretation-plane normals (edge_kin.h, edge_fit.h) and the
 * sign that agrees with n_virt. K^-T of a unit normal is a pixel line with |K^T n| = 1, so
 * the virtual edge plus the offset is the measured edge in the scale and sign of N.
 * LINDY_ERR_SINGULAR when a measured normal is not unit within 1e-3 (not a fitted line),
 * LINDY_ERR_NONFINITE for non-finite input, LINDY_ERR_ARG for NULL.
 */
int lindy_ctc_edge_offset(const lindy_camera_t *cam, const lindy_real_t virt[2][3], const lindy_real_t meas[2][3],
                          lindy_real_t off[6]);

/**
 * Brings measured lines to the scale and sign of the space: n <- +-n / |K^T n|
 * with the sign that agrees with the virtual edge virt->nc, and n-dot
 * differentiated accordingly. n and nd have 3 nedge values and may alias the
 * outputs. LINDY_ERR_SINGULAR when K^T n vanishes, LINDY_ERR_NONFINITE for
 * non-finite input.
 */
int lindy_ctc_edges_normalize(const lindy_camera_t *cam, const lindy_ctc_edges_t *virt, const lindy_real_t *n,
                              const lindy_real_t *nd, lindy_real_t *n_out, lindy_real_t *nd_out);

/** out (3 (2 nleg + 1) values) = L_n v (6 nleg values). LINDY_ERR_ARG for NULL or an empty e. */
int lindy_ctc_edges_ln_mulv(const lindy_ctc_edges_t *e, const lindy_real_t *v, lindy_real_t *out);

/** Takes the reference's part of e into ref (LINDY_ERR_ARG for NULL). */
int lindy_ctc_edge_ref_of(const lindy_ctc_edges_t *e, lindy_ctc_edge_ref_t *ref);

/**
 * ES-CTC (3.90)-(3.91): omega = kp (N* - N) + kd (N*-dot - N-dot) + N*-ddot
 * (nn values), and the direction accelerations, base frame (ndirs values),
 *   u = M_X-dot X4-dot + L_n (omega - J_N-dot X4-dot)
 * from ref (order 2, by lindy_ctc_edge_ref_of) and cur, the current state at
 * zero pose acceleration (order 2), whose direction accelerations xdd0 =
 * M_X-dot X4-dot (base frame) the caller passes. n_meas and nd_meas
 * (normalized) replace cur's N and N-dot in the error when not NULL; the
 * models stay those of cur.
 */
int lindy_ctc_edge_law(const lindy_camera_t *cam, const lindy_ctc_edge_ref_t *ref, const lindy_ctc_edges_t *cur,
                       const lindy_real_t *n_meas, const lindy_real_t *nd_meas, const lindy_real_t *xdd0,
                       lindy_real_t kp, lindy_real_t kd, lindy_real_t *omega, lindy_real_t *u);

#endif /* LINDY_CTC_EDGE_H */
