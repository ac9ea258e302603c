/* The cycle's state for a platform that turns freely (the Gough-Stewart,
 * thesis A.1), beside the four-axis robots' observer and law in
 * lindy_cycle_t (cycle.h). The stages are those of cycle.h, on the pose
 * [E, R] and the twist [E-dot, omega] (3.36):
 *   1. edge fit    every piston's window of this cycle's exposure, one per
 *                  leg (simultaneous acquisition, the thesis's 6.2 and its
 *                  Assumption 1), against its prediction (1.88-1.92)
 *   2. observer    the estimate carried by the exponential map (3.44)-(3.45)
 *                  to the exposure's middle, one VVS step on SE(3) there with
 *                  every side found (vision/vvs_se3.h, (3.28)-(3.32)), carried
 *                  to the cycle's instant, and the twist from the encoders'
 *                  rates, q-dot = M_q zeta (3.115); started, and restarted
 *                  while degraded, by the FKM of the encoders (kin/fkm.h)
 *   3. reference   the SE(3) circle (traj/traj_se3.h) at t + lead, the state
 *                  predicted to the same instant with the last command
 *   4. supervision the safety state machine on [E, |log R|]
 *   5. control law LCS-CTC on SE(3) (ctrl/ctc_se3.h, (3.74)-(3.77))
 *   6, 7           the NaN guard, and the pistons' windows of cycle k + 2
 *                  where the estimate predicted for the middle of their
 *                  exposure puts them (3.48-3.49, lindy_roi_predict_piston)
 * What the four-axis cycle has and this one leaves out: the thesis's
 * sequential windows, whose one-leg-a-cycle update on SE(3) needs the
 * filter of (3.46)-(3.47); the spaces other than LCS; the payload estimate;
 * the EE sensor. lindy_cycle_init refuses them for such a robot.
 */
#ifndef LINDY_CYCLE_SE3_H
#define LINDY_CYCLE_SE3_H

#include <stdint.h>

#include "ctrl/ctc_se3.h"
#include "vision/vvs_se3.h"

typedef struct {
    lindy_se3_motion_t est;         /**< the estimate at est_t_us (twist_d unused) */
    int64_t est_t_us;
    lindy_real_t acc[6];            /**< the last command's twist derivative: the prediction's model */
    lindy_real_t acc_acting[6];     /**< the one before: the command acting over the observer's update */
    lindy_real_t frozen_e[3], frozen_rot[9]; /**< STOPPING reference: the last state READY or RUN took */
    lindy_real_t start_e[3], start_rot[9], end_e[3], end_rot[9]; /**< the trajectory's first and last poses */
    lindy_real_t ready_e[3], ready_rot[9];   /**< the state the approach starts from */
    lindy_vvs_se3_info_t vvs;       /**< the last VVS step's figures */
    long vvs_steps, vvs_errors;     /**< steps taken, steps the solve or the kinematics refused */
    long twist_errors;              /**< cycles whose encoder twist could not be solved (the last one kept) */
} lindy_cycle_se3_t;

#endif /* LINDY_CYCLE_SE3_H */
