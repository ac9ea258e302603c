/* Iterative forward kinematic model (thesis Table 4.2, (4.12)). */
#ifndef LINDY_FKM_H
#define LINDY_FKM_H

#include "../la/la.h"
#include "kin.h"

typedef struct {
    int max_iter;          /**< iteration bound (default 50) */
    lindy_real_t tol_q;    /**< stop when max |q_m - IKM(X)| < tol_q, rad (default 1e-12) */
    lindy_real_t max_step; /**< largest position step per iteration, m (default 0.05) */
} lindy_fkm_opts_t;

typedef struct {
    int iterations;         /**< Newton steps taken */
    int backtracks;         /**< step halvings needed to stay reachable */
    lindy_real_t resid_q;   /**< final max |q_m - IKM(X)|, rad */
} lindy_fkm_info_t;

/** Default options. */
lindy_fkm_opts_t lindy_fkm_defaults(void);

/**
 * Pose X with IKM(X) = q_m, by Newton steps X += Mq^-1 (q_m - IKM(X)) from guess.
 * On success k holds the IKM of the returned pose (order 0).
 * @param opts NULL for the defaults
 * @retval LINDY_OK
 * @retval LINDY_ERR_NONFINITE  q_m or guess not finite
 * @retval LINDY_ERR_ARG        NULL argument or bad options
 * @retval LINDY_ERR_UNREACHABLE the guess, or every backtracked step, leaves the reachable set
 * @retval LINDY_ERR_SINGULAR    Mq is singular at an iterate (or the guess is singular)
 * @retval LINDY_ERR_NOT_CONVERGED max_iter reached; pose holds the last iterate
 */
int lindy_fkm(const lindy_model_t *m, const lindy_real_t q_m[LINDY_NQ_MAX], const lindy_real_t guess[LINDY_NPOSE],
              const lindy_fkm_opts_t *opts, lindy_kin_t *k, lindy_la_work_t *w, lindy_real_t pose[LINDY_NPOSE],
              lindy_fkm_info_t *info);

/**
 * The same for a platform that turns freely (the Gough-Stewart): the pose [E, R] (R row-major,
 * its columns x_e, y_e, z_e) with IKM = q_m, by Newton steps on the twist, zeta = Mq^-1 (q_m -
 * IKM), each applied through the exponential map (lindy_se3_advance, (3.44)); max_step bounds
 * the position step (m) and, in radians, the rotation step. Returns as lindy_fkm; LINDY_ERR_ARG
 * also for a model without a free rotation or a guess R that is not a rotation.
 */
int lindy_fkm_se3(const lindy_model_t *m, const lindy_real_t q_m[LINDY_NQ_MAX], const lindy_real_t guess_e[3],
                  const lindy_real_t guess_rot[9], const lindy_fkm_opts_t *opts, lindy_kin_t *k, lindy_la_work_t *w,
                  lindy_real_t e[3], lindy_real_t rot[9], lindy_fkm_info_t *info);

#endif
