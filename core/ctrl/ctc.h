/* Versatile computed-torque control (thesis 3.3, Fig. 3.16): a reference
 * trajectory and the estimated dynamic state become joint torques through
 * the linear IDM written in the leg orientations.
 *
 * In every control space s_c the law is the same (3.59)-(3.70): the error
 * e = s_c* - s_c is driven by the second-order dynamics (3.66),
 *   omega = s_c*-ddot + Kp e + Kd e-dot,   Kp = w^2, Kd = 2 zeta w,
 * omega is turned into the accelerations u the IDM consumes through the
 * differential model of the space (3.64), and Gamma = IDM(u, x-dot, x)
 * (3.71) at the estimated state. The spaces (one per controller, chosen at
 * init):
 *   LCS   (Proposition II, the default) s_c = X4 = [E, theta]: e = X4* - X4
 *         (3.75), omega (3.76) is the pose acceleration, and u = M-dot X-dot
 *         + M omega (3.77)-(3.79) is exactly the second-order kinematics
 *         (lindy_kin_dkm2) at the estimated (X4, X4-dot) with X4-ddot = omega.
 *   BS    (Proposition I) s_c = X, the 27 element directions of ctc_dirs.h:
 *         e = X* - X (3.72), u = omega (3.73), with X*, X*-dot, X*-ddot from
 *         the kinematics of the reference pose and X, X-dot from the estimated
 *         state; u is fed to the IDM as it is (ctc_dirs.h says how and why).
 *   ES    (Proposition III) s_c = N, the 24 lower-leg edges in pixel units of
 *         ctc_edge.h: e = N* - N (3.80)-(3.81), omega (3.91), u = L_n-dot
 *         N-dot + L_n omega (3.90) in direction accelerations, then as BS. The
 *         reference edges are those of the reference pose seen by the same
 *         virtual robot, of the same rods as the current ones. The current
 *         edges N, per leg, are one of:
 *           - measured lines for every leg (have_edges, edges, edges_d): the
 *             thesis's Assumption 1 (3.3.4.1), all edges and their velocities
 *             measured at once;
 *           - measured by sequential acquisition (edge_legs, edge_off): leg i's
 *             N_i = N_i(X) + off_i, the virtual edges of the estimated pose X
 *             plus the offset the caller measured, held (core/cycle/cycle.h
 *             says which offset and why), and N_i-dot = N_i-dot(X, X-dot)
 *             through the edges' interaction matrix (3.3)-(3.11) at the
 *             estimated velocity, as the observer's virtual robot has it;
 *           - for the other legs, the virtual edges of the estimated pose.
 *         The models L_n, L_n-dot are always those of the estimated state.
 *   EE    (3.3.4.4) the law of LCS fed by a directly measured end-effector
 *         pose instead of the observer's: the same computation, with the
 *         space recording where the pose came from (its noise is the caller's).
 *   JOINT baseline in joint space, a computed-torque law and not a PD:
 *         omega_q = q*-ddot + Kp (q* - q) + Kd (q*-dot - q-dot) with q, q-dot
 *         the measured encoders and q* the IKM of the reference, mapped to the
 *         pose acceleration through the inverse differential model,
 *         X4-ddot = M_q^-1 (omega_q - M_q-dot X4-dot) (3.115)-(3.116), and the
 *         IDM at the estimated state. With a good model the joint errors then
 *         follow (3.66) exactly, so the baseline differs from LCS only by the
 *         space in which the error is regulated, and uses the same gains.
 *
 * Torque limits and saturation. Each motor i has a joint-side limit
 * tau_max_i = scale * peak_torque * gear_ratio of the parameter set, or an
 * explicit limit (never above that). After the IDM every torque is clamped to
 * its own limit, independently, and flagged. Independent clamping was chosen
 * over scaling the whole vector because (1) the CiA 402 drive limits each
 * motor on its own anyway (0x6072), so the torques reported here are the ones
 * applied; (2) scaling would also cut the gravity and feed-forward share of
 * the motors that are within their limits, letting one saturated motor drop
 * the whole robot. The price is that the direction of the generalized force
 * changes while a motor saturates, so the path deviates until it recovers.
 *
 * Near singularities. The step refuses a state or reference where a leg is
 * close to a serial singularity (|x_a^T y_p| of (2.146) below min_joint_cond)
 * with LINDY_ERR_SINGULAR, as well as the singular cases the kinematics, the
 * edge model and the IDM detect themselves. Every error zeroes the torques.
 *
 * Nothing here allocates. lindy_ctc_t holds only what lasts from step to
 * step; a step works in the caller's lindy_scratch_t (one kinematic state
 * for the reference, then the current state, the LA work, and stage.ctc,
 * ctc_work.h).
 */
#ifndef LINDY_CTC_H
#define LINDY_CTC_H

#include "../dyn/payload_est.h"
#include "../la/la.h"
#include "../lindy_scratch.h"
#include "../vision/camera.h"
#include "ctc_dirs.h"
#include "ctc_edge.h"

/** Control spaces of the versatile CTC. */
typedef enum {
    LINDY_CTC_LCS = 0, /**< leg-based Cartesian space, X4 (Proposition II) */
    LINDY_CTC_BS = 1,  /**< body orientation space, element directions (Proposition I) */
    LINDY_CTC_ES = 2,  /**< edge space, lower-leg image edges (Proposition III) */
    LINDY_CTC_EE = 3,  /**< LCS fed by a measured end-effector pose (3.3.4.4) */
    LINDY_CTC_JOINT = 4 /**< joint-space computed torque, baseline */
} lindy_ctc_space_t;
#define LINDY_CTC_NSPACES 5

/** Largest control-space dimension (the directions). */
#define LINDY_CTC_MAX_CV LINDY_CTC_NDIR_MAX

typedef struct {
    lindy_ctc_space_t space;          /**< (LINDY_CTC_LCS) */
    lindy_real_t omega_radps;         /**< natural frequency w of (3.66), > 0 (60) */
    lindy_real_t zeta;                /**< damping ratio, > 0 (1) */
    lindy_real_t torque_scale;        /**< fraction of the parameter set's peak joint torque, (0, 1] (1) */
    lindy_real_t torque_limit_nm[LINDY_NQ_MAX]; /**< explicit joint-side limits, >= 0; 0 = from torque_scale (0) */
    lindy_real_t min_joint_cond;      /**< smallest |x_a^T y_p| accepted, [0, 1) (0.1: about 6 deg from a stretched leg) */
} lindy_ctc_opts_t;

/** Reference of one cycle: the pose trajectory at the cycle time. */
typedef struct {
    lindy_real_t x[LINDY_NPOSE];   /**< X4*, m and rad */
    lindy_real_t xd[LINDY_NPOSE];  /**< X4*-dot */
    lindy_real_t xdd[LINDY_NPOSE]; /**< X4*-ddot */
} lindy_ctc_ref_t;

/** Estimated or measured state of one cycle. */
typedef struct {
    lindy_real_t x[LINDY_NPOSE];    /**< X4: observer (LCS, BS, ES, JOINT) or measured end effector (EE) */
    lindy_real_t xd[LINDY_NPOSE];   /**< X4-dot */
    lindy_real_t q[LINDY_NQ_MAX];   /**< encoders, rad (JOINT only) */
    lindy_real_t qd[LINDY_NQ_MAX];  /**< rad/s (JOINT only) */
    int have_edges;                 /**< ES: 1 when edges/edges_d hold measured lines of every leg */
    lindy_real_t edges[LINDY_CTC_NN];   /**< N: n_L1, n_R1, ... pixel lines of the edge_rod rods, any scale and sign */
    lindy_real_t edges_d[LINDY_CTC_NN]; /**< N-dot, same scale as edges */
    int edge_legs;                  /**< ES, have_edges = 0: bit i, leg i's edges are the virtual ones plus edge_off */
    int edge_rod[LINDY_MAX_LEGS];   /**< ES: the rod (0, 1) whose edges stand for leg i in N and N* (0: the thesis's) */
    lindy_real_t edge_off[LINDY_CTC_NN]; /**< ES: measured minus virtual edges of the legs in edge_legs, in the
                                              units of N (lindy_ctc_edge_offset) */
} lindy_ctc_meas_t;

typedef struct {
    int status;                         /**< the step's return code */
    lindy_ctc_space_t space;
    lindy_real_t tau[LINDY_NQ_MAX];     /**< joint-side torques after saturation, Nm (0 on error) */
    lindy_real_t tau_idm[LINDY_NQ_MAX]; /**< the IDM's torques before saturation (0 on error) */
    int saturated[LINDY_NQ_MAX];        /**< 1 where the limit clamped the torque */
    int nsaturated;
    lindy_real_t pose_acc[LINDY_NPOSE]; /**< pose acceleration commanded: omega (LCS, EE),
                                             M_q^-1 (omega_q - M_q-dot X-dot) (JOINT), or the least-squares
                                             fit M_X^+ (u - M_X-dot X-dot) of the direction accelerations
                                             (BS, ES: a diagnostic, the IDM takes u itself) */
    int ncv;                            /**< control-space dimension: 4, 27, 24, 4, 4 */
    lindy_real_t omega[LINDY_CTC_MAX_CV]; /**< pseudo-control omega in the control space */
    lindy_real_t err_norm;              /**< |e| in the control space */
    lindy_real_t pos_err_m;             /**< |E* - E| */
    lindy_real_t theta_err_rad;         /**< |theta* - theta| */
} lindy_ctc_out_t;

typedef struct {
    const lindy_model_t *model;
    const lindy_camera_t *cam;
    lindy_ctc_opts_t o;
    lindy_real_t kp, kd;
    lindy_real_t tau_max[LINDY_NQ_MAX]; /**< joint-side limits in use, Nm */
    long steps;                         /**< successful steps */
    long errors;                        /**< refused steps */
    long saturated_steps;               /**< steps with at least one motor clamped */
    lindy_scratch_t *scratch;           /**< kin (reference, then current state), LA work, stage.ctc;
                                             set by lindy_ctc_init() */
    /* the on-line payload estimate, NULL without (lindy_ctc_set_payload) */
    const lindy_pest_t *pest;
    const lindy_regr_layout_t *pest_layout;
    int pest_col[LINDY_PEST_NP];
    int pest_izz;                       /**< 1: the inertia's torque too, 0: the mass's only */
} lindy_ctc_t;

/** The documented defaults. */
void lindy_ctc_defaults(lindy_ctc_opts_t *o);

/** LINDY_OK, or LINDY_ERR_ARG when an option is out of its documented range (NULL included). */
int lindy_ctc_check_opts(const lindy_ctc_opts_t *o);

/**
 * Binds the model, camera and scratch (kept by pointer, must outlive the
 * controller) and the options (NULL for the defaults). The scratch holds
 * nothing between steps, so the observer may use the same one
 * (lindy_scratch.h). cam may be NULL unless the space is ES. LINDY_ERR_ARG
 * for NULL (scratch included), bad options, an explicit torque limit above
 * the parameter set's peak, BS or ES on a robot without the direction
 * vector (ctc_dirs.h), ES without a camera, or a robot that does not move
 * in all four coordinates of X4 (robot_params.h, pose_mask).
 */
int lindy_ctc_init(lindy_ctc_t *c, const lindy_model_t *m, const lindy_camera_t *cam, const lindy_ctc_opts_t *o,
                   lindy_scratch_t *scratch);

/**
 * The payload estimate the law adds: after the IDM's torques at the commanded state, the
 * payload's, Y_p theta_hat, with Y_p the payload's columns of the regressor (regressor.h) at
 * the same state and theta_hat est's current estimate (read at every step; est and layout
 * kept by pointer); with izz 0 the mass's column only. NULL est: none. LINDY_ERR_ARG for a
 * layout without the payload's columns or izz not 0 or 1.
 */
int lindy_ctc_set_payload(lindy_ctc_t *c, const lindy_pest_t *est, const lindy_regr_layout_t *layout, int izz);

/**
 * One control cycle. out is always written when not NULL: on error with
 * status set and tau, tau_idm zeroed.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG         NULL, controller not initialised, a joint angle outside its range (JOINT)
 * @retval LINDY_ERR_NONFINITE   NaN or Inf in the reference or in the used part of the state
 * @retval LINDY_ERR_UNREACHABLE reference or state outside the reachable set
 * @retval LINDY_ERR_SINGULAR    near or at a singularity (see above)
 */
int lindy_ctc_step(lindy_ctc_t *c, const lindy_ctc_ref_t *ref, const lindy_ctc_meas_t *meas, lindy_ctc_out_t *out);

/** "lcs", "bs", "es", "ee", "joint" (the [controller] space key), or "unknown". */
const char *lindy_ctc_space_name(int space);

/** The space of a [controller] space key; LINDY_ERR_ARG for an unknown name. */
int lindy_ctc_space_parse(const char *name, lindy_ctc_space_t *space);

#endif /* LINDY_CTC_H */
