/* Coarse-to-fine calibration (thesis 4.1.3.2, 4.9-4.11).
 *
 * A camera calibrated only coarsely, [R^, t^] = [dR R, t + dt] (4.9),
 * makes the observer's estimated trajectory differ from the one the robot
 * performed by a constant rigid offset, so the offset can be measured on
 * corresponding points of the two trajectories, P_i estimated and P*_i
 * performed (from the encoders' forward kinematics, say), by the absolute
 * orientation problem min sum |P*_i - dR P_i - dt|^2, m >= 3 non-collinear
 * points (4.10), solved in closed form (centroids, then the rotation
 * nearest the cross-covariance, as 4.7-4.8), and the camera corrected (4.11).
 *
 * Frames: the points are in the base frame, so (4.10) gives the offset as a
 * base-frame motion; the observer, which matches the camera-frame image of
 * the rods, puts the robot at X^ = R^ R^T (X - pos) + pos^ for a camera of
 * true pose (R, pos) believed at (R^, pos^) (camera.h's convention, R
 * camera-to-base), so X = dR X^ + dt with dR = R R^^T and the correction of
 * (4.11) reads R = dR R^, pos = dR pos^ + dt. In the thesis's extrinsics
 * ^cR_o = R^T, ^ct_o = -R^T pos this is ^cR_o = ^cR^_o dR^T and
 * ^ct_o = ^ct^_o - ^cR^_o dR^T dt, which is (4.11) with the offset expressed
 * in the camera frame.
 */
#ifndef LINDY_TOOLS_CALIB_C2F_H
#define LINDY_TOOLS_CALIB_C2F_H

#include "calib_set.h"

typedef struct {
    lindy_real_t drot[9];  /**< dR of (4.10), base frame, row-major */
    lindy_real_t dt_m[3];  /**< dt of (4.10), m */
    lindy_real_t angle_rad;/**< |dR| as an angle */
    lindy_real_t rms_m;    /**< rms of P*_i - dR P_i - dt at the solution */
    int npoints;
} lindy_calib_c2f_t;

/**
 * Solves (4.10) for m point pairs est[3 i .. 3 i + 2], done[3 i .. 3 i + 2].
 * Returns LINDY_OK, LINDY_ERR_ARG (NULL, m > 1e6), LINDY_ERR_NONFINITE,
 * LINDY_CALIB_ERR_FEW_POSES (m < 3), LINDY_CALIB_ERR_COLLINEAR (the
 * estimated points span no plane: second principal extent below 1e-9 of
 * the first).
 */
int lindy_calib_c2f_offset(const lindy_real_t *est, const lindy_real_t *done, int m, lindy_calib_c2f_t *out);

/** The corrected camera of (4.11) (see above for the frames); fine may alias coarse. */
void lindy_calib_c2f_update(const lindy_camera_params_t *coarse, const lindy_calib_c2f_t *off, lindy_camera_params_t *fine);

#endif /* LINDY_TOOLS_CALIB_C2F_H */
