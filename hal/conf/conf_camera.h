/* The camera a controller is given (a calibration file): one [camera]
 * section with the pinhole-and-distortion model of core/robot/robot_params.h
 * lindy_camera_params_t. lindy-run writes the camera the scenario makes the
 * controller believe in (the true one with [noise] calib_rot_deg,
 * calib_pos_m), and lindy-ctl --calibration FILE reads it in place of the
 * parameter set's camera.
 *
 *   [camera]
 *   width_px = 1024        integer, 1..65536   sensor
 *   height_px = 1024
 *   fx = 512, fy = 512     (0, 1e6] px         focal lengths
 *   cx = 511.5, cy = 511.5 [-1e6, 1e6] px      principal point
 *   k1 = -0.05, k2 = 0.01  [-10, 10]           radial distortion
 *   pos_m = x y z          |.| <= 100 m        optical centre in the base frame
 *   rot_row1 = r11 r12 r13 the rows of R, the camera-to-base rotation: orthonormal
 *   rot_row2 = ...         within 1e-6, det +1 (one row per key: the INI reader
 *   rot_row3 = ...         splits lines longer than 200 characters)
 * Every key is required once; any other section or key is an error.
 */
#ifndef LINDY_HAL_CONF_CAMERA_H
#define LINDY_HAL_CONF_CAMERA_H

#include <stddef.h>
#include <stdio.h>

#include "robot/robot_params.h"

/** Reads a calibration file. 0, or -1 with "file:line: ..." in err. */
int lindy_conf_camera_load(lindy_camera_params_t *cam, const char *path, char *err, size_t errsz);

/** Writes cam as a calibration file (every number exactly: %.17g). 0, or -1 on a write error. */
int lindy_conf_camera_write(FILE *f, const lindy_camera_params_t *cam, const char *comment);

#endif /* LINDY_HAL_CONF_CAMERA_H */
