/* The pose of a platform that turns freely, [E, R] with the twist
 * [E-dot, omega] (thesis (3.33)-(3.47)): the exponential map that moves it
 * along a twist, which the FKM's Newton steps and an observer's update on
 * SE(3) use in place of adding to X4. */
#ifndef LINDY_POSE_SE3_H
#define LINDY_POSE_SE3_H

#include "../lindy_types.h"

/** exp([phi]x), row-major: the rotation by |phi| about phi (Rodrigues, with its series near 0). */
void lindy_se3_rot_exp(const lindy_real_t phi[3], lindy_real_t rot[9]);

/**
 * [E, R] moved over T along the twist zeta with the constant derivative
 * zeta-dot, the update (3.42)-(3.45): E + T v + T^2/2 v-dot, and
 * exp([T omega + T^2/2 omega-dot]x) R (3.45). Unlike (3.43), which turns E
 * about the base origin with R, the rotation here is about E itself, so that
 * E moves with E-dot alone, as the twist (3.36) defines it. twist_d may be
 * NULL for the constant-velocity model (3.44). e_out and rot_out may alias
 * e and rot.
 */
void lindy_se3_advance(const lindy_real_t e[3], const lindy_real_t rot[9], const lindy_real_t twist[6],
                       const lindy_real_t *twist_d, lindy_real_t t, lindy_real_t e_out[3], lindy_real_t rot_out[9]);

/**
 * phi with exp([phi]x) = R_a R_b^T, |phi| in [0, pi]: the turn from R_b to R_a, the orientation
 * error of a control law on SO(3) (the last three of (3.75) for a free rotation).
 */
void lindy_se3_rot_log(const lindy_real_t ra[9], const lindy_real_t rb[9], lindy_real_t phi[3]);

/** The angle of the rotation R_a R_b^T, rad: how far two orientations are apart. */
lindy_real_t lindy_se3_rot_dist(const lindy_real_t ra[9], const lindy_real_t rb[9]);

#endif /* LINDY_POSE_SE3_H */
