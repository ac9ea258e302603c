/* The two pose forms of the end effector and the map between them
 * (thesis (3.50)-(3.51), (3.79), (3.104)-(3.105)). */
#ifndef LINDY_POSE_H
#define LINDY_POSE_H

#include "../robot/model.h"

/** 6T4 of (3.79) for a given x_e: X6-dot = 6T4 X4-dot, 6 x 4 row-major. */
void lindy_pose_t64(lindy_real_t t64[LINDY_NPOSE6 * LINDY_NPOSE], const lindy_real_t ye[3]);

/** X6 = [E, x_e] from X4 = [E, theta]. */
void lindy_pose_6_from_4(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], lindy_real_t pose6[LINDY_NPOSE6]);

/**
 * X4 from X6: theta = atan2(x_e . y_e0, x_e . x_e0).
 * @retval LINDY_ERR_ARG x_e not unit or not normal to z_e (tolerance 1e-6)
 */
int lindy_pose_4_from_6(const lindy_model_t *m, const lindy_real_t pose6[LINDY_NPOSE6], lindy_real_t pose[LINDY_NPOSE]);

#endif /* LINDY_POSE_H */
