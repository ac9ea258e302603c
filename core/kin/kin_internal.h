/* Internal stages of lindy_kin_*: one function per leg architecture and per
 * modelling step. Not part of the public API. */
#ifndef LINDY_KIN_INTERNAL_H
#define LINDY_KIN_INTERNAL_H

#include "kin.h"

/* leg_rss.c: R-(S-S)2 leg, thesis (2.142)-(2.148), (2.91), (A.55)-(A.62), (A.72)-(A.74) */
int lindy_leg_rss_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k);
void lindy_leg_rss_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k);
void lindy_leg_rss_dkm2(const lindy_model_t *m, int leg, lindy_kin_t *k);

/* leg_screw.c: screw leg [P4 E], thesis (A.63)-(A.71) */
int lindy_leg_screw_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k);
void lindy_leg_screw_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k);
void lindy_leg_screw_dkm2(const lindy_model_t *m, int leg, lindy_kin_t *k);

/* element.c: element positions, kinematic coordinates, velocities, accelerations */
void lindy_ke_positions(const lindy_model_t *m, lindy_kin_t *k);
void lindy_ke_coordinates(const lindy_model_t *m, lindy_kin_t *k);
void lindy_ke_velocities(const lindy_model_t *m, lindy_kin_t *k);
void lindy_ke_accelerations(const lindy_model_t *m, lindy_kin_t *k);

/* 3 x 6 helpers on row-major blocks */
static inline void lindy_m36_zero(lindy_real_t r[18]) { for (int i = 0; i < 18; i++) r[i] = 0; }
/** r (1 x 6) = v^T M (3 x 6) */
static inline void lindy_v3t_m36(lindy_real_t r[6], const lindy_real_t v[3], const lindy_real_t mm[18])
{
    for (int j = 0; j < 6; j++) r[j] = v[0] * mm[j] + v[1] * mm[6 + j] + v[2] * mm[12 + j];
}

#endif
