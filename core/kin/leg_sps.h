/* Telescopic S-P-S leg of the Gough-Stewart (thesis (A.19)-(A.22)): a
 * cylinder on a ball joint at A_i and a piston to B_i, one direction x_a and
 * the length d_a = |B_i - A_i| driven by the actuator.
 * Stages of lindy_kin_*; not part of the public API. */
#ifndef LINDY_LEG_SPS_H
#define LINDY_LEG_SPS_H

#include "kin.h"

/** Length q = d_a and direction x_a for the leg end k->b[leg]. */
int lindy_leg_sps_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** M_d (A.20), M_a (A.22) and M_q of the leg from L_B. */
void lindy_leg_sps_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** Their time derivatives from L_B-dot of the leg, lbd (3 x 6). */
void lindy_leg_sps_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k);

#endif
