/* What the camera-robot calibration (thesis 4.1.3) is estimated from: the
 * robot's rods at known poses and the image edges measured for them.
 *
 * One pose holds, per visible rod edge, the rod as the kinematic model puts
 * it in the base frame (its axis direction, its end points A and B and its
 * radius, from core/kin at the known pose) and what the image gave for that
 * edge: the interpretation-plane normal ^c n of (1.92), unit and oriented
 * as edge_fit.h orients it (n . c < 0 on the rod side, so that ^c n^T ^c B =
 * -r as in (4.1)), in normalized coordinates of the believed intrinsics, and
 * the contour points in sensor pixels with their weights, which the
 * non-linear refinement measures its image residuals on.
 *
 * The camera is described as lindy_camera_params_t describes it: R the
 * camera-to-base rotation and pos_m the optical centre in the base frame, so
 * that the thesis's extrinsics are ^cR_o = R^T and ^ct_o = -R^T pos_m.
 *
 * Fixed capacities: a set is about 0.9 MB, so callers keep it static.
 */
#ifndef LINDY_TOOLS_CALIB_SET_H
#define LINDY_TOOLS_CALIB_SET_H

#include "kin/kin.h"
#include "robot/model.h"
#include "vision/camera.h"
#include "vision/edge_fit.h"

//---------------------------------- capacities ---------------------------------

#ifndef LINDY_CALIB_MAX_POSES
#define LINDY_CALIB_MAX_POSES 64 /**< images of known poses in one set */
#endif
#define LINDY_CALIB_MAX_EDGES (2 * 2 * LINDY_MAX_LEGS) /**< per pose: two edges of two rods per leg (16 for the Quattro, 4.6) */
#define LINDY_CALIB_MAX_POINTS LINDY_EDGE_MAX_POINTS   /**< contour points per edge, as edge_fit keeps them */
#define LINDY_CALIB_MAX_RESID (LINDY_CALIB_MAX_POSES * LINDY_CALIB_MAX_EDGES * LINDY_CALIB_MAX_POINTS)
#define LINDY_CALIB_MIN_POSES 3  /**< fewer distinct poses cannot fix the 12 unknowns of (4.4) */
#define LINDY_CALIB_NX 12        /**< unknowns of the linear system (4.4) */

//---------------------------------- status codes -------------------------------

/** The estimator's refusals, beyond the core's lindy_status_t (all < 0). */
typedef enum {
    LINDY_CALIB_ERR_FEW_POSES = -32, /**< fewer than LINDY_CALIB_MIN_POSES distinct poses */
    LINDY_CALIB_ERR_IDENTICAL = -33, /**< every pose the same: one image repeated */
    LINDY_CALIB_ERR_COPLANAR = -34,  /**< every axis point used lies in one plane (e.g. all poses at one height) */
    LINDY_CALIB_ERR_RANK = -35,      /**< the stacked system (4.5) is rank deficient for another reason */
    LINDY_CALIB_ERR_COLLINEAR = -36  /**< the trajectory points of (4.10) lie on one line */
} lindy_calib_status_t;

/** Name of a calibration status or of a core one ("few_poses", "coplanar", "ok", ...). */
const char *lindy_calib_status_name(int status);

//---------------------------------- data ---------------------------------------

/** Which points of a rod's axis give rows of (4.5). */
typedef enum {
    LINDY_CALIB_POINTS_B = 0, /**< the leg end B only, as (4.1)-(4.6): 16 rows per image */
    LINDY_CALIB_POINTS_AB = 1 /**< both ends: every axis point satisfies (4.1), so A adds a second row per edge */
} lindy_calib_points_t;

typedef struct {
    int found;                 /**< 1 when the image gave this edge (n and the points below are set) */
    int leg, rod, side;        /**< rod `rod` (0, 1) of leg `leg`, side LINDY_EDGE_LEFT / RIGHT */
    lindy_real_t x_o[3];       /**< unit axis, base frame */
    lindy_real_t a_o[3];       /**< axis point at the elbow end A, base frame */
    lindy_real_t b_o[3];       /**< axis point at the leg end B, base frame (^oB_i of 4.2) */
    lindy_real_t radius_m;     /**< r of (4.1) */
    lindy_real_t n[3];         /**< measured ^c n, unit (1.92), oriented as (4.1) */
    int npoints;               /**< contour points below, 0 .. LINDY_CALIB_MAX_POINTS */
    lindy_real_t uv[LINDY_CALIB_MAX_POINTS][2]; /**< sensor pixels */
    lindy_real_t w[LINDY_CALIB_MAX_POINTS];     /**< prior weights in [0, 1] (edge_fit's; 0 drops the point) */
} lindy_calib_edge_t;

typedef struct {
    lindy_real_t pose[LINDY_NPOSE]; /**< the known pose X4 = [E, theta] */
    int nedge;
    lindy_calib_edge_t edge[LINDY_CALIB_MAX_EDGES];
} lindy_calib_pose_t;

typedef struct {
    int npose;
    lindy_calib_pose_t pose[LINDY_CALIB_MAX_POSES];
} lindy_calib_set_t;

/**
 * Fills the geometry of every rod edge of the pose (both sides of both rods
 * of every leg, in that order: leg-major, then rod, then side) from the
 * kinematic model at the known pose, with no measurement yet (found 0).
 * LINDY_OK or lindy_kin_ikm's error.
 */
int lindy_calib_pose_geometry(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], lindy_calib_pose_t *out);

/**
 * Takes one side of lindy_edge_fit()'s result as the edge's measurement:
 * found, the normal, the points in pixels and their robust weights.
 * LINDY_ERR_ARG for NULL or a point count out of range.
 */
int lindy_calib_edge_from_fit(lindy_calib_edge_t *e, const lindy_edge_side_t *side);

/** Number of axis points per edge that give rows for `pts`. */
int lindy_calib_points_per_edge(lindy_calib_points_t pts);

/** Axis point k (0: B, 1: A) of the edge. */
const lindy_real_t *lindy_calib_axis_point(const lindy_calib_edge_t *e, int k);

/**
 * Checks that the set can fix the 12 unknowns of (4.4), cheapest test first:
 * LINDY_ERR_ARG (NULL, npose out of 0 .. LINDY_CALIB_MAX_POSES, nedge out of
 * range, a found edge's normal not unit within 1e-6), LINDY_ERR_NONFINITE,
 * LINDY_CALIB_ERR_FEW_POSES (fewer than LINDY_CALIB_MIN_POSES poses, or
 * fewer distinct ones, poses counting as the same within 1e-9),
 * LINDY_CALIB_ERR_IDENTICAL (more than one pose, all the same),
 * LINDY_CALIB_ERR_COPLANAR (the axis points used span no volume: the
 * smallest principal extent below 1e-9 of the largest); the rank test needs
 * the system and is lindy_calib_linear()'s.
 */
int lindy_calib_check_set(const lindy_calib_set_t *s, lindy_calib_points_t pts);

/** The same for the n poses idx[0..n-1] of s (the set's own npose is then only the bound of idx). */
int lindy_calib_check_subset(const lindy_calib_set_t *s, const int *idx, int n, lindy_calib_points_t pts);

#endif /* LINDY_TOOLS_CALIB_SET_H */
