/* R-(S-S)2 leg: motorised revolute upper arm + parallelogram lower leg
 * (thesis (2.142)-(2.148), (2.91), (A.55)-(A.62), (A.72)-(A.74)).
 * Stages of lindy_kin_*; not part of the public API. */
#ifndef LINDY_LEG_RSS_H
#define LINDY_LEG_RSS_H

#include "kin.h"

/** Joint angle, arm and lower-leg directions for the leg end k->b[leg]. */
int lindy_leg_rss_ikm(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** M_p, M_a and M_q of the leg from L_B. */
void lindy_leg_rss_dkm1(const lindy_model_t *m, int leg, lindy_kin_t *k);
/** Their time derivatives from L_B-dot of the leg, lbd (3 x 6). */
void lindy_leg_rss_dkm2(const lindy_model_t *m, int leg, const lindy_real_t lbd[18], lindy_kin_t *k);

#endif
