/* The wire's pose: how a robot's pose travels in the LCM messages
 * (ground_truth_t, ctl_telemetry_t, rig_io_t: the .lcm files in hal/lcmtypes).
 *
 * Every pose on the wire has six entries, [E_x, E_y, E_z, r_x, r_y, r_z],
 * r the rotation vector (log R) of the platform's orientation, and every
 * velocity [E-dot, omega], every acceleration [E-ddot, omega-dot], omega in
 * the base frame. The four-axis robots' X4 = [E, theta_z] turns about z_0
 * only, so its r is (0, 0, theta_z) and its omega (0, 0, theta-dot),
 * exactly: the conversion copies, it does not go through log(exp()), which
 * would wrap theta_z into [-pi, pi] and round it. The same two calls serve
 * poses, velocities and accelerations.
 */
#ifndef LINDY_HAL_WIRE_POSE_H
#define LINDY_HAL_WIRE_POSE_H

/** Entries of a pose, velocity or acceleration on the wire. */
#define LINDY_WIRE_POSE_DIM 6
/** Entries of a per-motor array on the wire (the Gough-Stewart's six legs). */
#define LINDY_WIRE_NUM_MOTORS 6
/** Entries of X4 = [E, theta_z]. */
#define LINDY_WIRE_X4_DIM 4

/** X4 [E, theta_z] (or its derivative) to the wire's [E, 0, 0, theta_z]. */
void lindy_wire_from_x4(const double x4[LINDY_WIRE_X4_DIM], double wire[LINDY_WIRE_POSE_DIM]);

/**
 * The wire's [E, r] back to a four-axis robot's X4 [E, r_z]. Returns 0, or
 * -1 when r_x or r_y is not 0 (not a four-axis robot's pose: a forged or
 * foreign message, which the caller refuses and counts); x4 is then left
 * untouched.
 */
int lindy_wire_to_x4(const double wire[LINDY_WIRE_POSE_DIM], double x4[LINDY_WIRE_X4_DIM]);

/**
 * The rotation vector r of a wire pose as log R gives it: at most pi long (a free rotation's pose;
 * a longer one is not a sender's log, and the caller refuses it). 1 when so, 0 otherwise (NaN too).
 */
int lindy_wire_rot_ok(const double wire[LINDY_WIRE_POSE_DIM]);

#endif /* LINDY_HAL_WIRE_POSE_H */
