/* The emulated ROI camera's geometry: the parameter set's pinhole with radial
 * distortion (robot_params.h), its inverse, the mounting pose the firmware
 * believes, and the analytic image edges of a cylinder (thesis 1.97-1.99).
 *
 * Frames: a base point p has camera coordinates c = R^T (p - pos) (z along the
 * optical axis, image u right, v down); normalized undistorted coordinates
 * (x, y) = (c_x / c_z, c_y / c_z); distorted (x_d, y_d) = (x, y)(1 + k1 r^2 +
 * k2 r^4); pixels u = fx x_d + cx, v = fy y_d + cy with pixel centres at
 * integer coordinates.
 */
#ifndef LINDY_SIM_CAMERA_MODEL_H
#define LINDY_SIM_CAMERA_MODEL_H

#include <stddef.h>
#include <stdint.h>

#include "robot/robot_params.h"

/** Base-frame point to camera coordinates c = R^T (p - pos). */
void lindy_cam_to_camera(const lindy_camera_params_t *cam, const double p[3], double c[3]);

/** Base-frame direction to camera axes R^T v. */
void lindy_cam_dir_to_camera(const lindy_camera_params_t *cam, const double v[3], double c[3]);

/** Radial factor 1 + k1 r^2 + k2 r^4 at r^2 = r2 (the direct model). */
double lindy_cam_distortion_factor(const lindy_camera_params_t *cam, double r2);

/** Normalized undistorted (x, y) to pixels (u, v), through the distortion. */
void lindy_cam_norm_to_pixel(const lindy_camera_params_t *cam, double x, double y, double uv[2]);

/**
 * Base-frame point to pixels. Returns 0, or -1 when the point is not in front
 * of the camera (c_z <= 0; uv untouched).
 */
int lindy_cam_project(const lindy_camera_params_t *cam, const double p[3], double uv[2]);

/**
 * Inverse distortion: distorted normalized (xd, yd) to undistorted (x, y),
 * solving r_d = r (1 + k1 r^2 + k2 r^4) for r by a fixed number of Newton
 * steps (enough for 1e-12 within the sensor of the Quattro lens). Returns 0,
 * or -1 when the radial map is not monotonic there (no unique inverse).
 */
int lindy_cam_undistort(const lindy_camera_params_t *cam, double xd, double yd, double xy[2]);

/** Pixels (u, v) to normalized undistorted (x, y). Same returns as lindy_cam_undistort(). */
int lindy_cam_pixel_to_norm(const lindy_camera_params_t *cam, double u, double v, double xy[2]);

/**
 * A line of normalized coordinates, l . (x, y, 1) = 0 with (l0, l1) unit and
 * negative on the rod, as the pixel line a u + b v + c = 0 (unit (a, b)
 * pointing away from the rod) that the distortion bends it into near
 * (cu, cv): the chord through the images of two points 0.02 either side of
 * the foot of (cu, cv), moved outward by shift px. The predicted and true
 * contours of a window, as lindy_edge_fit() takes them.
 */
void lindy_cam_pixel_line(const lindy_camera_params_t *cam, const double l[3], double cu, double cv, double shift,
                          double out[3]);

/** The error of the camera the firmware is handed against the true one
 *  ([noise] calib_* of a scenario): amplitudes, their signs and directions
 *  drawn from the seed. */
typedef struct {
    double rot_deg;    /**< mounting rotation, about a random axis through the optical centre */
    double pos_m;      /**< optical centre, along a random direction */
    double focal_frac; /**< fx and fy both scaled by 1 + s focal_frac, s = +-1 */
    double center_px;  /**< principal point moved by this many px along a random image direction */
    double k1;         /**< first radial coefficient offset by s k1, s = +-1 */
} lindy_cam_calib_err_t;

/**
 * The camera the firmware believes: the true parameters with the mounting
 * rotated by rot_deg about a seeded uniformly random axis through the optical
 * centre (R' = dR R, dR in base axes), the optical centre moved by pos_m along
 * a seeded uniformly random direction, then the intrinsics off as err says
 * (focal scale, principal point, k1; k2 and the sensor size are kept). The
 * extrinsic draws come first, so a zero intrinsic error gives the same pose
 * for a seed as the extrinsics-only error did. A zero error gives the true
 * parameters; the same seed, the same error.
 */
void lindy_cam_believed(const lindy_camera_params_t *truth, const lindy_cam_calib_err_t *err, uint64_t seed,
                        lindy_camera_params_t *believed);

/** What a scenario's seed is mixed with for lindy_cam_believed (the same error in every tool for one scenario). */
#define LINDY_CAM_BELIEVED_SALT 0x5eedca1bULL

/** The error as its scenario keys ("calib_rot_deg = 1, calib_pos_m = 0.005, ..."), for a file's header. */
void lindy_cam_calib_err_describe(const lindy_cam_calib_err_t *err, char *buf, size_t n);

/**
 * The two image edges of a cylinder (thesis 1.97-1.99). Everything is in
 * camera coordinates.
 *
 *   n_left, n_right  unit normals of the interpretation planes (1.97), (1.98);
 *                    P^T n = -r for every axis point P (1.99), so n . c < 0
 *                    for the points c between the two contour lines and > 0
 *                    outside them
 *   line_left/right  the same edges as lines a x + b y + c = 0 in normalized
 *                    undistorted coordinates, scaled so that a^2 + b^2 = 1:
 *                    a x + b y + c is the signed distance (normalized units;
 *                    times fx for undistorted pixels), negative on the rod
 *   x                unit axis direction, A to B
 *
 * "Left" is as in the thesis: walking along the image of the axis from A
 * towards B in the displayed image (u right, v down), the left edge is on the
 * left hand. For an axis along +v, the left edge is the one at larger u.
 */
typedef struct {
    double x[3];
    double n_left[3], n_right[3];
    double line_left[3], line_right[3];
    double dist_m; /**< d_x, distance of the axis from the optical centre */
} lindy_cam_edges_t;

/**
 * Edges of the cylinder of radius r whose axis passes through the base-frame
 * points a and b. Returns 0, or -1 when the axis passes within r of the
 * optical centre (no contour) or a == b.
 */
int lindy_cam_cylinder_edges(const lindy_camera_params_t *cam, const double a[3], const double b[3], double r,
                             lindy_cam_edges_t *e);

#endif
