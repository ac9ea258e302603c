/* lindy-identify's excitation: the motion run for identification, chosen
 * among seeded candidates for the condition number of the base regressor.
 *
 * A candidate is a waypoints path (core/traj/waypoints.h: straight segments,
 * each a jerk-limited rest-to-rest motion, the tool turning with it) through
 * `points` points drawn uniformly in the central box_frac of the parameter
 * set's workspace box (theta within +-theta_frac of its range). Rest-to-rest
 * segments in every direction excite the inertia (accelerations of both
 * signs), the gravity (the z spread) and the friction (velocity reversals
 * at every point, and plateaus for the viscous part).
 * A candidate is kept when the planner takes it, it stays inside the
 * workspace and reachable (lindy_traj_config_check_motion, the controller's
 * own check) and the nominal IDM's torques along it stay within torque_frac
 * of the drives' peak (joint side): the margin is the feedback's and the
 * plant's parameter errors'. Of those kept, the one whose base regressor
 * (sampled every 10 ms with the nominal model, columns scaled to unit norm)
 * has the smallest 2-norm condition number is chosen.
 */
#ifndef LINDY_TOOLS_IDENT_EXCITE_H
#define LINDY_TOOLS_IDENT_EXCITE_H

#include <stddef.h>
#include <stdint.h>

#include "ident_ls.h"

#define IDENT_EXCITE_MAX_CAND 64
#define IDENT_TRAJ_TEXT_MAX 4096

typedef struct {
    int candidates, points;
    double box_frac, theta_frac;
    double speed_mps, accel_mps2, jerk_mps3;
    double theta_speed_radps, theta_accel_radps2, theta_jerk_radps3;
    double torque_frac;
} ident_excite_opts_t;

typedef struct {
    double cond;            /**< HUGE_VAL when refused */
    double torque_frac;     /**< largest |tau| / peak of the nominal IDM along it */
    double duration_s;
    char why[160];          /**< why refused, "" when kept */
} ident_cand_t;

typedef struct {
    int ncand, chosen;      /**< chosen: index, -1 when none is kept */
    ident_cand_t cand[IDENT_EXCITE_MAX_CAND];
    char traj[IDENT_TRAJ_TEXT_MAX]; /**< the chosen one's [trajectory] keys, "key = value" lines */
} ident_excite_t;

void ident_excite_defaults(ident_excite_opts_t *o);

/** [identification] keys of the excitation (candidates, points, box_frac, theta_frac, speed_mps,
 *  accel_mps2, jerk_mps3, theta_speed_radps, theta_accel_radps2, theta_jerk_radps3,
 *  torque_frac): 0 when set, 1 when key is not one of them, -1 with err for a bad value. */
int ident_excite_set(ident_excite_opts_t *o, const char *key, const char *value, char *err, size_t errsz);

/** The candidates of seed and the choice. 0, or -1 with err (none kept: each one's reason in e). */
int ident_excite_choose(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
                        const ident_excite_opts_t *o, uint64_t seed, ident_excite_t *e, char *err, size_t errsz);

/** The condition number and the torque check of a [trajectory] text (key = value lines) as
 *  candidates get them: 0, or -1 with c->why. */
int ident_excite_score(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
                       const char *traj, double torque_frac, ident_cand_t *c);

#endif
