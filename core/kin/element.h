/* Kinematics of the kinematic elements themselves: positions, kinematic
 * coordinates, velocities and accelerations (thesis 2.6, 2.11, 2.13).
 * Stages of lindy_kin_*; not part of the public API. */
#ifndef LINDY_ELEMENT_H
#define LINDY_ELEMENT_H

#include "kin.h"

/** Input points, frames and mass centres; needs the leg IKM. */
void lindy_ke_positions(const lindy_model_t *m, lindy_kin_t *k);
/** Kinematic-coordinate blocks (Tables 2.3, A.3, A.4); needs the positions. */
void lindy_ke_coordinates(const lindy_model_t *m, lindy_kin_t *k);
/** Element rates, mass-centre velocities and omega; needs the component velocities. */
void lindy_ke_velocities(const lindy_model_t *m, lindy_kin_t *k);
/** Second derivatives; needs the component accelerations. */
void lindy_ke_accelerations(const lindy_model_t *m, lindy_kin_t *k);

#endif
