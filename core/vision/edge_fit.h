/* Sub-pixel contour fit of one rod in a ROI (thesis 1.88-1.92, 3.2.1).
 *
 * Input: the window's 8-bit pixels (a back-lit scene: the rod dark on a
 * bright background) and, per side, the predicted contour as a pixel line
 * a u + b v + c = 0 with (a, b) the unit normal pointing away from the rod.
 *
 * Per side, moving-edge style:
 *   samples   up to LINDY_EDGE_MAX_POINTS pixel rows (for a contour nearer
 *             vertical) or columns (nearer horizontal) spread evenly over
 *             those the predicted line crosses inside the window;
 *   search    along that row or column, outward, over -range .. +range px
 *             about the predicted crossing: the profile is the pixels
 *             themselves, with no interpolation to smooth or bias it; the
 *             contour is the largest rise dark -> bright (the polarity
 *             excludes the opposite contour and the other bodies' far edges)
 *             of at least min_gradient levels/px (central difference); the
 *             range is along the row or column, so a contour at 45 degrees is
 *             searched over range / sqrt 2 along its normal;
 *   sub-pixel parabola through the three gradient values around the peak;
 *   normalize every point to undistorted normalized coordinates by the
 *             camera's direct undistortion (camera.h);
 *   line      the null space of the stacked homogeneous points (1.89), by
 *             Householder QR of the centred and scaled points; in normalized
 *             coordinates this is directly the interpretation-plane normal
 *             ^c n of (1.92) (K is already undone), oriented so that n . c < 0
 *             on the rod side as in (1.99);
 *   robust    optionally Tukey biweights on the point-to-line distances,
 *             scale 1.4826 MAD (at least min_scale_px), at most irls_passes
 *             reweighting passes (fewer once no weight moves by 1e-3; the
 *             passes between use the closed-form 2 x 2 scatter fit, the
 *             last one the QR); points of weight 0 are outliers.
 *
 * Nothing is allocated; the result holds every point with its weight.
 */
#ifndef LINDY_EDGE_FIT_H
#define LINDY_EDGE_FIT_H

#include <stdint.h>

#include "lindy_types.h"
#include "vision/camera.h"

#ifndef LINDY_EDGE_MAX_POINTS
#define LINDY_EDGE_MAX_POINTS 32 /**< contour points kept per side */
#endif
#define LINDY_EDGE_MAX_RANGE_PX 16  /**< largest search half-range */
#define LINDY_EDGE_MAX_IRLS 8       /**< largest number of reweighting passes */
#define LINDY_EDGE_LEFT 0
#define LINDY_EDGE_RIGHT 1

typedef enum { LINDY_EDGE_ROBUST_NONE = 0, LINDY_EDGE_ROBUST_TUKEY = 1 } lindy_edge_robust_t;

typedef struct {
    int max_points;           /**< 1 .. LINDY_EDGE_MAX_POINTS (32) */
    int range_px;             /**< search half-range along the row or column, 1 .. LINDY_EDGE_MAX_RANGE_PX (5) */
    lindy_real_t min_gradient;/**< levels per px for a contour point (20) */
    int min_points;           /**< fewer inliers than this: the side is not found (4) */
    lindy_edge_robust_t robust; /**< (TUKEY) */
    lindy_real_t tukey_c;     /**< Tukey constant in units of scale (4.685) */
    lindy_real_t min_scale_px;/**< floor of the robust scale (0.1) */
    int irls_passes;          /**< 0 .. LINDY_EDGE_MAX_IRLS (3) */
} lindy_edge_opts_t;

/** A window of the sensor: columns x .. x+w-1, rows y .. y+h-1, row stride w. */
typedef struct {
    const uint8_t *pixels;
    int x, y, w, h;
} lindy_roi_t;

typedef struct {
    int found;                                 /**< 1 when the line below is valid */
    int npoints;                               /**< contour points located */
    int ninliers;                              /**< points of non-zero weight */
    lindy_real_t uv[LINDY_EDGE_MAX_POINTS][2]; /**< sensor pixels, sub-pixel */
    lindy_real_t xy[LINDY_EDGE_MAX_POINTS][2]; /**< undistorted normalized */
    lindy_real_t weight[LINDY_EDGE_MAX_POINTS];/**< final robust weight in [0, 1] */
    lindy_real_t n[3];                         /**< ^c n, unit (1.92) */
    lindy_real_t rms_px;                       /**< weighted rms distance of the inliers to the line, px */
} lindy_edge_side_t;

typedef struct {
    lindy_edge_side_t side[2]; /**< LINDY_EDGE_LEFT, LINDY_EDGE_RIGHT */
} lindy_edge_result_t;

/** The documented defaults above. */
void lindy_edge_defaults(lindy_edge_opts_t *o);

/** LINDY_OK or LINDY_ERR_ARG for options out of range. */
int lindy_edge_check_opts(const lindy_edge_opts_t *o);

/**
 * Fits both contours. pred[s] = (a, b, c) in sensor pixels, (a, b) unit and
 * outward. Returns LINDY_OK (a side may still be not found: see found),
 * LINDY_ERR_ARG (NULL, empty window, bad options, (a, b) not unit within
 * 1e-3) or LINDY_ERR_NONFINITE (a predicted line).
 */
int lindy_edge_fit(const lindy_camera_t *cam, const lindy_roi_t *roi, const lindy_real_t pred[2][3],
                   const lindy_edge_opts_t *o, lindy_edge_result_t *out);

#endif /* LINDY_EDGE_FIT_H */
