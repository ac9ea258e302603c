/* Kinematic coordinates of one element (Kane's partial velocities, thesis
 * Table 2.3, Tables A.3-A.4): the blocks d S-dot / d u_c and d omega / d u_c
 * of its mass-centre and rotational velocities with respect to the
 * motion-basis components u_c it depends on. Only the IDM projects efforts
 * on them, so they are built per element when it needs them instead of
 * being kept for every element in lindy_kin_t. */
#ifndef LINDY_KE_COORDS_H
#define LINDY_KE_COORDS_H

#include "kin.h"

typedef struct {
    int n;                            /**< blocks in use, at most LINDY_MAX_KC (lindy_model_init checks it) */
    int comp[LINDY_MAX_KC];           /**< component of each block */
    lindy_real_t kv[LINDY_MAX_KC][9]; /**< d S-dot / d u, 3 x dim row-major */
    lindy_real_t kw[LINDY_MAX_KC][9]; /**< d omega / d u, 3 x dim row-major */
} lindy_ke_coords_t;

/**
 * Blocks of element i (0 <= i < m->nke) in state k (k->order >= 0): x and d
 * of the chain elements before it (all of them for a nacelle element), then
 * its own x, d and theta; E and x_e for the tool. They depend on the
 * positions only.
 */
void lindy_ke_coordinates(const lindy_model_t *m, const lindy_kin_t *k, int i, lindy_ke_coords_t *kc);

/**
 * Axis of actuator i's effort on the element it drives (m->act_ke[i]), in state k: a torque
 * about z_pi for a motorised arm (2.155), about x_4 for the screw leg (A.81); a force along the
 * slide x_pi for a prismatic leg (A.4.6, m->act_force[i]).
 */
const lindy_real_t *lindy_actuator_axis(const lindy_model_t *m, const lindy_kin_t *k, int i);

#endif /* LINDY_KE_COORDS_H */
