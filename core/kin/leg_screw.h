/* Screw-type leg [P4 E] of the Delta (thesis (A.63)-(A.71)).
 * Stages of lindy_kin_*; not part of the public API. */
#ifndef LINDY_LEG_SCREW_H
#define LINDY_LEG_SCREW_H

#include "kin.h"

/** Length, direction and spin of the screw element for the leg end k->b[leg]. */
int lindy_leg_screw_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** M_4, M_d4, M_theta4 and M_q of the leg from L_B. */
void lindy_leg_screw_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** Their time derivatives from L_B-dot of the leg, lbd (3 x 6). */
void lindy_leg_screw_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k);

#endif
