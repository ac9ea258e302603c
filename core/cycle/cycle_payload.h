/* The cycle's on-line payload estimate (cycle.h stage 4b; the estimator is
 * dyn/payload_est.h): what it takes from the cycle, and its state.
 *
 * The relation it fits is the IDM's residual at a measured state,
 *   r = Gamma - Gamma_IDM(nominal) = Y_p theta   (Gamma = Y pi, regressor.h, (2.175)),
 * and on line it must be causal. Its two sides, both from what the cycle
 * itself has:
 *  - the state: the encoders' forward kinematics (fkm.h) at the last three
 *    SYNCs, x_k, x_k-1, x_k-2; at t_k-1 the pose x_k-1, its velocity
 *    (x_k - x_k-2) / 2T and acceleration (x_k - 2 x_k-1 + x_k-2) / T^2. The
 *    second difference is exactly the acceleration averaged over
 *    [t_k-2, t_k] with the tent weight 1 - |t - t_k-1| / T.
 *  - the torque: the commanded torques the cycle sent, averaged with the
 *    same tent, so that both sides are the same average of the motion (the
 *    dynamics are linear in the acceleration; the tent spans 4 ms, over
 *    which the state-dependent terms barely change). Cycle j's torque acts
 *    from t_j + D T to t_j+1 + D T: its RPDO latches at SYNC j + 1 and the
 *    drive's current loop lags it by its time constant (sim/drive/, 0.2 ms),
 *    so D = 1.1 (delay_periods). The drives' torque actual (0x6077) is not
 *    used: it refreshes only every 4th SYNC per drive (staggered), and the
 *    command is known every cycle.
 * The payload's columns Y_p are taken at that measured state. Its
 * acceleration's noise (the encoders' quantization over T^2) is then in both
 * Y_p and r (r holds it times the robot's own inertia), and least squares is
 * biased (errors in variables), which matters for IZZ only, whose column is
 * all noise while the tool does not turn: on the thesis circle IZZ comes out
 * at -2.7e-4 kg m^2 (the tool's own is 1.5e-4), and a law adding it tracks
 * the rotation 4 times worse. Two remedies, both measured (README):
 *  - use_izz 0 (the default): the law adds the mass's torque only; IZZ is
 *    estimated and reported. The plant's payloads carry little inertia about
 *    the axis (a tool body must keep A + B >= C: 5e-5 kg m^2 at most here).
 *  - instrument 1: Y_p at the reference state of t_k-1 (the instrumental
 *    variable of IDIM-IV identification: noise-free, and near the motion
 *    while it tracks), r at the measured state; IZZ's error on the circle
 *    halves (+1.2e-4), but the mass settles 2-4 times slower (34-54 ms) and,
 *    with use_izz 0, tracks no better.
 * Rows of a motor turning slower than qd_min are left out, as lindy-identify
 * leaves them out (README): about rest the plant's dry friction and the IDM's
 * smoothed Coulomb law differ by up to the whole Coulomb torque. So the
 * estimate does not move at a hold; a payload picked up at rest is found
 * when the motion starts.
 * An update needs three fresh encoder samples in a row (a stale TPDO1 breaks
 * the differences) and every command the tent covers to have acted as sent:
 * a law output, not clamped by the law's saturation, not replaced by the NaN
 * guard, the drives enabled; it runs in READY and RUN only.
 *
 * Fixed memory: the layout, six commands, three poses. Per update: one FKM
 * (from the last pose, a Newton step or two), one IDM and the payload's two
 * columns of the regressor (lindy_regressor_columns); the law adds one
 * column (two with use_izz).
 */
#ifndef LINDY_CYCLE_PAYLOAD_H
#define LINDY_CYCLE_PAYLOAD_H

#include "ctrl/ctc.h"
#include "dyn/payload_est.h"
#include "lindy_scratch.h"

/** Commands kept: the tent of [t_k-2, t_k] reaches cycle k - 1 - m's for D < m + 1. */
#define LINDY_CYCLE_PEST_CMDS 6
/** The command's delay in periods is taken in [0, LINDY_CYCLE_PEST_CMDS - 2]. */
#define LINDY_CYCLE_PEST_DELAY_MAX (LINDY_CYCLE_PEST_CMDS - 2)
/** qd_min is taken in [0, LINDY_CYCLE_PEST_QD_MAX] rad/s. */
#define LINDY_CYCLE_PEST_QD_MAX 100.0

/** What the cycle model says of the estimate (lindy_cycle_model_t.pest). */
typedef struct {
    int on;                      /**< 1: estimate */
    int use;                     /**< 1: ... and the law adds it (0: estimated only, as a diagnostic) */
    int use_izz;                 /**< 1: the law adds the inertia's torque too; 0: the mass's only (0) */
    lindy_pest_opts_t est;       /**< the estimator's (lindy_pest_defaults) */
    lindy_real_t delay_periods;  /**< D above, [0, LINDY_CYCLE_PEST_DELAY_MAX] (1.1) */
    int instrument;              /**< Y_p at the reference (1) or at the measured state (0) (0) */
    lindy_real_t qd_min;         /**< rows of motors slower than this, rad/s, are left out (0.3) */
} lindy_cycle_pest_opts_t;

/** The estimate's state in lindy_cycle_t (with LINDY_PAYLOAD_EST 0 a placeholder). */
typedef struct {
#if LINDY_PAYLOAD_EST
    lindy_pest_t est;
    lindy_regr_layout_t layout;
    int col[LINDY_PEST_NP];
    lindy_real_t w[LINDY_CYCLE_PEST_CMDS];            /**< tent weight of command k - 1 - m (from D) */
    lindy_real_t cmd[LINDY_CYCLE_PEST_CMDS][LINDY_NQ_MAX]; /**< commands sent, newest (k - 1) first */
    int cmd_ok[LINDY_CYCLE_PEST_CMDS];                /**< 1: ... and acted as sent */
    lindy_real_t x[3][4];                             /**< FKM of the encoders at k, k - 1, k - 2 */
    int nx;                                           /**< how many of them are set (0..3) */
    lindy_real_t r[LINDY_NQ_MAX];                     /**< the last update's residual, Nm */
    lindy_real_t yp[LINDY_NQ_MAX][LINDY_PEST_NP];     /**< ... and its payload columns */
#endif
    long fkm_errors, skipped;                         /**< FKM failures; cycles that could not update */
    long slow;                                        /**< cycles with every motor under qd_min */
} lindy_cycle_pest_t;

/** The defaults: off (use 1, use_izz 0), lindy_pest_defaults() but p0 = 1 kg^2 (p_max 2), D = 1.1,
 *  Y_p at the measured state, qd_min 0.3 rad/s. */
void lindy_cycle_pest_defaults(lindy_cycle_pest_opts_t *o);

/** LINDY_OK, or LINDY_ERR_ARG for options out of range (checked when on only), or on with
 *  LINDY_PAYLOAD_EST 0. */
int lindy_cycle_pest_check(const lindy_cycle_pest_opts_t *o);

/** Sets the state up for model m (the layout, the payload's columns, the weights). LINDY_ERR_ARG. */
int lindy_cycle_pest_init(lindy_cycle_pest_t *p, const lindy_cycle_pest_opts_t *o, const lindy_model_t *m);

/**
 * One cycle's update from this cycle's encoders q (fresh: stale 0) with the
 * observer's pose as the FKM's first guess and ref the reference at t_k-1
 * (used with o->instrument); update 0 takes nothing (not READY or RUN,
 * drives not enabled) but keeps the history going. The scratch's kin, work
 * and stage.regr are used. Returns 1 when the estimator took an update.
 */
int lindy_cycle_pest_step(lindy_cycle_pest_t *p, const lindy_cycle_pest_opts_t *o, const lindy_model_t *m, lindy_scratch_t *s,
                          const lindy_real_t q[LINDY_NQ_MAX], int stale, const lindy_real_t guess[4], const lindy_ctc_ref_t *ref,
                          lindy_real_t period_s, int update);

/** After the cycle's output: the command sent (ok 0: it does not act as sent). */
void lindy_cycle_pest_command(lindy_cycle_pest_t *p, const lindy_real_t tau[LINDY_NQ_MAX], int ok);

#endif
