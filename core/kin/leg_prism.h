/* Prismatic-actuated parallelogram leg of the Orthoglide, P-R-Pa-R
 * (thesis (A.129)-(A.134)).
 * Stages of lindy_kin_*; not part of the public API. */
#ifndef LINDY_LEG_PRISM_H
#define LINDY_LEG_PRISM_H

#include "kin.h"

/** Slide q and bar direction for the leg end k->b[leg]. */
int lindy_leg_prism_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** M_d (A.132), M_b (A.134) and M_q of the leg from L_B. */
void lindy_leg_prism_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** Their time derivatives from L_B-dot of the leg, lbd (3 x 6). */
void lindy_leg_prism_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k);

#endif
