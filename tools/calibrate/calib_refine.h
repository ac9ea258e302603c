/* Non-linear refinement of the camera-robot calibration (thesis 4.1.3.1,
 * after the linear solution of calib_linear.h).
 *
 * The thesis refines its linear solution by minimising the constraint
 * residuals of (4.2) (trust-region-reflective, Table 4.1's "non-linear
 * solution"); that residual is a distance in metres of B behind the
 * measured interpretation plane, so image noise weighs in it by the rods'
 * depth. The default residual here is the one the image noise is actually
 * in: per measured contour point, its distance in pixels to the rod's
 * contour predicted through the camera being estimated (the rod's
 * interpretation-plane normal (1.97)-(1.98) from lindy_edge_normals, the
 * point undistorted by the intrinsics being estimated, its foot on that
 * line distorted back, the pixel distance signed positive outside the rod).
 * The thesis's residual (4.2) is kept as LINDY_CALIB_RES_CONSTRAINT.
 *
 * Parameters: the extrinsics always (a rotation increment about the camera
 * axes, R <- R exp([w]x), and the optical centre in the base frame), and on
 * request the intrinsics the camera model has (camera.h: fx, fy, cx, cy,
 * k1, k2), chosen by LINDY_CALIB_FREE_* bits; the full vector is laid out
 * LINDY_CALIB_P_* below whatever is enabled. Levenberg-Marquardt on the
 * normal equations (Marquardt's diagonal scaling), the Jacobian by central
 * differences edge by edge (so no residual-sized Jacobian is stored, and the
 * intrinsics need no hand-written derivatives).
 *
 * Robustness: iteratively reweighted, Huber weights at huber_k robust scales
 * (1.4826 MAD of the residuals of the kept points, at least min_scale); once
 * converged, points beyond trim_k scales are dropped (weight 0, counted as
 * outliers) and the minimisation is repeated, until the set of kept points
 * no longer changes or trim_passes have run.
 */
#ifndef LINDY_TOOLS_CALIB_REFINE_H
#define LINDY_TOOLS_CALIB_REFINE_H

#include "calib_set.h"

//---------------------------------- parameters ---------------------------------

enum {
    LINDY_CALIB_P_ROT = 0, /**< 3: rotation increment about the camera axes, rad */
    LINDY_CALIB_P_POS = 3, /**< 3: optical centre, base frame, m */
    LINDY_CALIB_P_FX = 6,
    LINDY_CALIB_P_FY = 7,
    LINDY_CALIB_P_CX = 8,
    LINDY_CALIB_P_CY = 9,
    LINDY_CALIB_P_K1 = 10,
    LINDY_CALIB_P_K2 = 11,
    LINDY_CALIB_NPARAM = 12
};

#define LINDY_CALIB_FREE_FOCAL 0x1u /**< fx and fy */
#define LINDY_CALIB_FREE_PP 0x2u    /**< cx and cy */
#define LINDY_CALIB_FREE_K1 0x4u
#define LINDY_CALIB_FREE_K2 0x8u

typedef enum {
    LINDY_CALIB_RES_IMAGE = 0,     /**< contour points to the predicted contour, px */
    LINDY_CALIB_RES_CONSTRAINT = 1 /**< the thesis's (4.2) at the axis points, m (extrinsics only) */
} lindy_calib_resid_t;

typedef struct {
    lindy_calib_resid_t resid;   /**< (LINDY_CALIB_RES_IMAGE) */
    unsigned free_intr;          /**< LINDY_CALIB_FREE_* bits (0: extrinsics only) */
    lindy_calib_points_t points; /**< axis points of the constraint residual (LINDY_CALIB_POINTS_B) */
    int max_iter;                /**< LM iterations per pass, 1 .. 500 (100) */
    lindy_real_t huber_k;        /**< Huber threshold in robust scales, 0 for plain least squares (1.345) */
    lindy_real_t trim_k;         /**< drop beyond this many robust scales, 0 for no trimming (3) */
    int trim_passes;             /**< 0 .. 10 (3) */
    lindy_real_t min_scale;      /**< floor of the robust scale in the residual's unit (0.02 px; set ~1e-5 m for RES_CONSTRAINT) */
    lindy_real_t rel_tol;        /**< converged when the predicted decrease is below rel_tol times the cost (1e-14) */
} lindy_calib_refine_opts_t;

/** Residuals of one pose at the result. */
typedef struct {
    int nresid;          /**< residuals of the pose (points with prior weight > 0) */
    int ninliers;        /**< of them kept by the trimming */
    lindy_real_t rms;    /**< rms of the kept ones, px (m for RES_CONSTRAINT) */
    lindy_real_t max_abs;/**< largest |residual| of the kept ones */
} lindy_calib_pose_resid_t;

typedef struct {
    lindy_camera_params_t cam;         /**< the refined camera (sensor size copied from the start) */
    lindy_real_t p[LINDY_CALIB_NPARAM];/**< the result as the vector: w with R = R_start exp([w]x), then pos, fx .. k2 */
    lindy_real_t sigma[LINDY_CALIB_NPARAM]; /**< 1-sigma of each free parameter from s^2 (J^T W J)^-1, 0 when fixed */
    int nfree;                         /**< free parameters */
    int iterations;                    /**< LM iterations, all passes */
    int passes;                        /**< minimisations run (1 + trimming passes that changed the kept set) */
    int nresid, ninliers;              /**< over the set */
    lindy_real_t rms_start;            /**< rms of all residuals at the start */
    lindy_real_t rms;                  /**< rms of the kept residuals at the result */
    lindy_real_t scale;                /**< final robust scale */
    lindy_real_t constraint_rmse_m;    /**< (4.1) at the result over the B points: Table 4.1's measure */
    lindy_calib_pose_resid_t pose[LINDY_CALIB_MAX_POSES];
} lindy_calib_refine_t;

/** Scratch of one refinement, 0.8 MB: keep it static. */
typedef struct {
    lindy_real_t res[LINDY_CALIB_MAX_RESID];
    lindy_real_t trial[LINDY_CALIB_MAX_RESID];
    lindy_real_t wt[LINDY_CALIB_MAX_RESID];   /**< final weights: prior x robust, 0 for an outlier */
    unsigned char keep[LINDY_CALIB_MAX_RESID];/**< 0: trimmed (or prior weight 0) */
} lindy_calib_work_t;

/** The documented defaults. */
void lindy_calib_refine_defaults(lindy_calib_refine_opts_t *o);

/**
 * Refines the camera from `start`. Returns LINDY_OK, lindy_calib_check_set()'s
 * refusals, LINDY_ERR_ARG (NULL, options out of range, intrinsics with the
 * constraint residual), LINDY_ERR_NONFINITE (start), LINDY_ERR_SINGULAR (a
 * rod's axis through the optical centre at the start, or the normal
 * equations not positive definite: a parameter the set does not fix),
 * LINDY_ERR_NOT_CONVERGED (max_iter reached in a pass; the result is still
 * written). out->pose[p] and w->wt tell which residuals were kept; the
 * residual of edge j's point i of pose p is at the offset
 * lindy_calib_resid_offset() gives.
 */
int lindy_calib_refine(const lindy_calib_set_t *s, const lindy_camera_params_t *start, const lindy_calib_refine_opts_t *o,
                       lindy_calib_work_t *w, lindy_calib_refine_t *out);

/** Offset of the first residual of edge j of pose p in w->res, for the residual kind and points of o. */
int lindy_calib_resid_offset(const lindy_calib_set_t *s, const lindy_calib_refine_opts_t *o, int p, int j);

#endif /* LINDY_TOOLS_CALIB_REFINE_H */
