/* Kinematics of the kinematic elements themselves: positions, velocities
 * and accelerations (thesis 2.6, 2.11, 2.13); the kinematic coordinates are
 * in ke_coords.h.
 * Stages of lindy_kin_*; not part of the public API. */
#ifndef LINDY_ELEMENT_H
#define LINDY_ELEMENT_H

#include "kin.h"

/** Input points, frames and mass centres; needs the leg IKM. */
void lindy_ke_positions(const lindy_model_t *m, lindy_kin_t *k);
/** Element rates, mass-centre velocities and omega; needs the component velocities. */
void lindy_ke_velocities(const lindy_model_t *m, lindy_kin_t *k);
/** Second derivatives; needs the component accelerations. */
void lindy_ke_accelerations(const lindy_model_t *m, lindy_kin_t *k);

#endif
