/* The element-direction vector of a robot with R-(S-S)2 legs and what the
 * IDM makes of accelerations given in it (thesis (3.71)-(3.73), (3.112)-(3.114)).
 *
 * The vector is X = [x_p1 .. x_pn, x_a1 .. x_an, x_e] of (3.113): the unit
 * directions of the upper arms, of the lower legs and of the nacelle (27
 * values for the Quattro). BS-CTC regulates it directly and ES-CTC maps its
 * edge-space law into it, so both end with a control law u = X-ddot that
 * need not be the acceleration of any robot motion: 27 numbers for 4 degrees
 * of freedom.
 *
 * lindy_ctc_dirs_set_accel() feeds u to the IDM as it is, Gamma = IDM(u,
 * X-dot, X) of (3.71): every element's direction acceleration is taken from
 * u and the mass-centre and rotational accelerations follow from it. The
 * IDM projects the resulting inertia forces on the motion basis by virtual
 * power (A Gamma + b = 0 in the minimal pose), which is linear in u; for a
 * consistent u it gives the exact torques, for any other it gives the torques
 * of the pose acceleration that makes the residual u - X-ddot(pose) do no
 * virtual work, i.e. the fit of u weighted by the robot's own inertia. This
 * is the thesis' law; the alternative, a Euclidean least-squares pose
 * acceleration fitted to u, would weight a unit of error on the light nacelle
 * like one on the heavy arms.
 *
 * The IDM needs four quantities that are not directions; they follow from u
 * by the exact kinematic relations of a consistent motion (where the thesis
 * leaves them implicit):
 *   q-ddot_i = y_pi^T x_pi-ddot        (x_p = cos q u + sin q w, so x_p-ddot = q-ddot y_p - q-dot^2 x_p)
 *   theta-ddot = y_e^T x_e-ddot        (x_e-dot = theta-dot y_e, (3.79))
 *   B_i-ddot = l_p x_pi-ddot + l_a x_ai-ddot
 *   E-ddot = mean over the legs of B_i-ddot - r_x x_e-ddot - r_y z_e x x_e-ddot (2.135)
 * The central bars of the nacelle turn with x_b = +-x_e (2.150). The mass-centre
 * and rotational accelerations are then computed by the element stage of
 * core/kin (element.h), so they are exactly what lindy_kin_dkm2 gives for a
 * consistent u.
 */
#ifndef LINDY_CTC_DIRS_H
#define LINDY_CTC_DIRS_H

#include "../kin/kin.h"

#define LINDY_CTC_NDIR_MAX (3 * (2 * LINDY_MAX_LEGS + 1)) /**< length of X (3.113), 27 for four legs */

/**
 * 1 when the robot has the direction vector above: every leg R-(S-S)2 (two
 * bar elements) and no length or self-rotation in the motion basis; else 0.
 */
int lindy_ctc_dirs_supported(const lindy_model_t *m);

/** Length of X for the model: 3 (2 nleg + 1). */
int lindy_ctc_ndirs(const lindy_model_t *m);

/** Motion-basis component of direction block j (0 .. 2 nleg), whose M (comp[].m4) maps X4-dot to it. */
int lindy_ctc_dir_comp(const lindy_model_t *m, int j);

/**
 * Copies X, X-dot and X-ddot out of k (each may be NULL; X-dot needs order
 * >= 1, X-ddot order 2). LINDY_ERR_ARG for a NULL model or state, an
 * unsupported robot, or an order below what is asked for.
 */
int lindy_ctc_dirs_get(const lindy_model_t *m, const lindy_kin_t *k, lindy_real_t *x, lindy_real_t *xd,
                       lindy_real_t *xdd);

/**
 * Replaces the accelerations of k (order >= 1: positions and velocities
 * are kept) by those of the direction accelerations u (ndirs values), as
 * described above, and marks k at order 2 so that lindy_idm() can use it.
 * The second-order M-dot models of k are left as they were.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG        NULL, unsupported robot, or k below order 1
 * @retval LINDY_ERR_NONFINITE  u not finite (k unchanged)
 */
int lindy_ctc_dirs_set_accel(const lindy_model_t *m, lindy_kin_t *k, const lindy_real_t *u);

#endif /* LINDY_CTC_DIRS_H */
