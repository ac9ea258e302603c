/* The firmware's view of the ROI camera: the pinhole with radial distortion
 * of robot_params.h, with a direct (non-iterative) undistortion.
 *
 * Projection goes through the parameter set's own model (c = R^T (p - pos),
 * (x, y) = (c_x, c_y) / c_z, distorted by 1 + k1 r^2 + k2 r^4, then K).
 * The way back, pixels to undistorted normalized coordinates, must run per
 * contour point inside the 2 ms cycle, so instead of a Newton inverse it is a
 * polynomial in the distorted radius, r = r_d (1 + p1 r_d^2 + ... + p6 r_d^12),
 * fitted by least squares at init over the whole sensor. lindy_camera_init()
 * reports the fit's worst error in pixels and refuses a lens whose radial map
 * is not monotonic over the sensor or whose fit is worse than
 * LINDY_CAMERA_UNDIST_TOL_PX.
 */
#ifndef LINDY_CAMERA_H
#define LINDY_CAMERA_H

#include "lindy_types.h"
#include "robot/robot_params.h"

#ifndef LINDY_CAMERA_UNDIST_TOL_PX
#define LINDY_CAMERA_UNDIST_TOL_PX LINDY_R(0.01) /**< worst undistortion error accepted at init */
#endif
#define LINDY_CAMERA_UNDIST_TERMS 6   /**< p1 .. p6 */
#define LINDY_CAMERA_FIT_SAMPLES 96   /**< radii sampled for the fit */

typedef struct {
    lindy_camera_params_t p;                  /**< copy of the parameter set's camera */
    lindy_real_t undist[LINDY_CAMERA_UNDIST_TERMS];
    lindy_real_t inv_fx, inv_fy;              /**< 1 / fx, 1 / fy: the per-point path multiplies */
    lindy_real_t rd_max;                      /**< distorted radius of the sensor corner farthest from (cx, cy) */
    lindy_real_t undist_err_px;               /**< worst fit error over [0, rd_max], px */
} lindy_camera_t;

/**
 * Copies the camera and fits the direct undistortion. Returns LINDY_OK,
 * LINDY_ERR_ARG (NULL, sensor or focal length not positive),
 * LINDY_ERR_NONFINITE, LINDY_ERR_SINGULAR (radial map not monotonic over the
 * sensor) or LINDY_ERR_NOT_CONVERGED (fit error above the tolerance; the
 * error is still stored).
 */
int lindy_camera_init(lindy_camera_t *cam, const lindy_camera_params_t *p);

/** Base-frame point to camera coordinates c = R^T (p - pos). */
void lindy_camera_to_camera(const lindy_camera_t *cam, const lindy_real_t p[3], lindy_real_t c[3]);

/** Base-frame direction to camera axes R^T v. */
void lindy_camera_dir_to_camera(const lindy_camera_t *cam, const lindy_real_t v[3], lindy_real_t c[3]);

/** Normalized undistorted (x, y) to pixels, through the distortion. */
void lindy_camera_norm_to_pixel(const lindy_camera_t *cam, lindy_real_t x, lindy_real_t y, lindy_real_t uv[2]);

/** Pixels to normalized undistorted (x, y) by the fitted polynomial (non-iterative). */
void lindy_camera_pixel_to_norm(const lindy_camera_t *cam, lindy_real_t u, lindy_real_t v, lindy_real_t xy[2]);

/** Base-frame point to pixels; LINDY_ERR_SINGULAR when the point is not in front (c_z <= 0). */
int lindy_camera_project(const lindy_camera_t *cam, const lindy_real_t p[3], lindy_real_t uv[2]);

/**
 * The image of an interpretation plane n . c = 0 (camera frame, thesis 1.91)
 * as a straight pixel line a u + b v + c = 0 near the pixel (u0, v0). The
 * distorted image of the plane is curved, so the line is its tangent: through
 * the image of the plane's normalized-line point nearest (u0, v0), along the
 * chord between the images of the points +-chord_px away. (a, b) is unit and
 * points to the side where n . c > 0 (outside a rod for the normals of
 * edge_kin.h). LINDY_ERR_SINGULAR when n_x = n_y = 0 (the plane has no image
 * line) or the chord collapses.
 */
int lindy_camera_plane_to_pixel_line(const lindy_camera_t *cam, const lindy_real_t n[3], lindy_real_t u0,
                                     lindy_real_t v0, lindy_real_t chord_px, lindy_real_t line[3]);

#endif /* LINDY_CAMERA_H */
