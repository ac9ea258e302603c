/* Sequential dynamic-state observer of the Quattro from leg edges: one ROI
 * per cycle, one damped least-squares step per ROI (thesis 3.2.2.5-3.2.2.8,
 * 3.2.3; the single-iteration virtual visual servoing).
 *
 * Each ROI's contour points are compressed when they arrive: the weighted
 * point matrix sqrt(w) P*^T of a side (m x 3, 3.15-3.16) is reduced by QR to
 * its 3 x 3 triangle U, and ||sqrt(w) P*^T n||^2 = ||U n||^2 for every n. A
 * side then adds 3 rows to the stacked system (3.17) instead of m, with the
 * same solution, and the history of the last K ROIs costs a few hundred bytes.
 *
 * One update at the newest ROI's instant t:
 *   thesis   (velocity = thesis): the virtual robot is not moved ahead: the
 *            latest estimate stands for the newest ROI's instant and the
 *            past edges are evolved back from it with its velocity (3.18).
 *            The unknown is the pose step T Xdot_u (const_vel), or
 *            [T Xdot_u, T Xddot_u] with the rows of L_e = C* H (3.24, 3.27),
 *            [M_n, tau/2 M_n] for a ROI tau before the newest (const_accel);
 *            the law is gain = lambda T times the least-squares solution
 *            (3.28-3.32), X += T Xdot_u (3.53) and Xdot = Xdot_u, the pose
 *            step over the interval T between estimates (3.2.3.3).
 *            With const_vel and gain 1 this is unstable under sequential
 *            acquisition (README, "The thesis variant"): a velocity error
 *            moves the older ROIs' edges, the pose step absorbs it, and
 *            that step over T is the next velocity (1.32 x a cycle). The
 *            L_e of const_accel gives the part of the residual that grows
 *            with the ROI's age its own unknown, and is stable.
 *   filter   (velocity = filter, the default): a Kalman filter in
 *            information form on s = [X, Xdot] (8 states; the commanded
 *            acceleration, improvement b, drives it when accel_prior is on)
 *            or s = [X, Xdot, Xddot] (12 states, evolution = const_accel
 *            without the prior; const_vel: 8 states, no acceleration). The
 *            state and its covariance are predicted to t (white acceleration
 *            or white jerk noise); the past edges are evolved back from the
 *            prediction (3.18, 3.21); a ROI at tau = t_i - t sees
 *            dX + tau dXdot (+ tau^2/2 dXddot); and the correction solves
 *            (A^T A + P^-1) ds = A^T b by Cholesky. Each ROI serves in
 *            K / rois_per_update updates, so its rows carry weight
 *            rois_per_update / K. The velocity is thus
 *            integrated from the residuals instead of differentiated from
 *            pose steps.
 * The thesis variant solves [A; mu s I] u = [b; 0] by QR (3.31-3.32), with
 * the rows whitened by the image noise (and the encoder noise, below), the
 * second block of unknowns scaled by the window length so the columns
 * compare, and the damping mu relative to the largest column norm s.
 *
 * Encoder fusion (fusion = encoders, thesis 5.2.2): the joint residuals
 * q_meas - IKM(X) ~ M_q (dX + tau_q dXdot), whitened by
 * sqrt(sigma_enc^2 + sigma_model^2), are stacked into the same system.
 *
 * Divergence monitor: the whitened rms of the pre-update residuals in px, and
 * the ROIs with no contour. More than div_count updates in a row above
 * div_resid_px, or div_count ROIs in a row without edges, raise `diverged`.
 *
 * Times are integer microseconds, so the float build keeps its precision over
 * long runs. Nothing here allocates; the caller owns every struct.
 */
#ifndef LINDY_OBSERVER_H
#define LINDY_OBSERVER_H

#include <stdint.h>

#include "kin/kin.h"
#include "la/la.h"
#include "lindy_scratch.h"
#include "lindy_types.h"
#include "vision/camera.h"
#include "vision/edge_fit.h"
#include "vision/observer_work.h"

typedef enum { LINDY_OBS_CONST_VEL = 0, LINDY_OBS_CONST_ACCEL = 1 } lindy_obs_evolution_t;
typedef enum { LINDY_OBS_VEL_FILTER = 0, LINDY_OBS_VEL_THESIS = 1 } lindy_obs_velocity_t;

typedef struct {
    int window;                       /**< K, 1 .. LINDY_OBS_MAX_WINDOW (4) */
    int rois_per_update;              /**< ROIs pushed between two updates, 1 .. window: 1 sequential,
                                           the windows of one exposure simultaneous (1) */
    lindy_obs_evolution_t evolution;  /**< (CONST_ACCEL) */
    lindy_obs_velocity_t velocity;    /**< (FILTER) */
    lindy_real_t damping;             /**< thesis variant: mu of (3.32), relative to the largest column norm, >= 0 (1e-3) */
    lindy_real_t gain;                /**< thesis variant: lambda T_c of (3.28)-(3.30), (0, 1] (1) */
    lindy_real_t period_s;            /**< nominal ROI period T_c, > 0 (0.002) */
    int exposure_time;                /**< (a) 1: ROI instants are the exposure mid-times given; 0: the nominal grid (1) */
    int accel_prior;                  /**< (b) 1: the commanded acceleration drives the prediction when given (1) */
    int fusion;                       /**< (c) 1: encoder rows (0) */
    lindy_real_t image_sigma_px;      /**< contour point noise used to whiten the image rows, > 0 (0.3) */
    lindy_real_t accel_noise[2];      /**< filter, 8 states: white acceleration, m/s^2 and rad/s^2, > 0 (5, 50) */
    lindy_real_t jerk_noise[2];       /**< filter, 12 states: white jerk, m/s^3 and rad/s^3, > 0 (4000, 40000) */
    lindy_real_t encoder_sigma_rad;   /**< encoder quantisation noise, > 0 (2.5e-5) */
    lindy_real_t model_sigma_rad;     /**< IKM model uncertainty in joint space, >= 0 (2e-4) */
    lindy_real_t div_resid_px;        /**< divergence: residual rms above this (3) */
    int div_count;                    /**< ... for this many updates in a row, >= 1 (10) */
} lindy_obs_opts_t;

/** One ROI's contribution, compressed (see above). */
typedef struct {
    int leg, rod;                 /**< observed element: lower-leg rod rod (0, 1) of leg */
    int64_t t_us;                 /**< its instant */
    int nsides;                   /**< sides with a contour */
    int found[2];
    int npoints[2];
    lindy_real_t u[2][3][3];      /**< U of each side (upper triangular) */
} lindy_obs_roi_t;

/** Optional inputs of one update. */
typedef struct {
    const lindy_real_t *q;        /**< measured joints (fusion), or NULL */
    int64_t q_t_us;               /**< their sampling instant */
    const lindy_real_t *accel;    /**< commanded pose acceleration X4-ddot, or NULL */
} lindy_obs_input_t;

typedef struct {
    long updates;            /**< successful updates */
    long rois;               /**< ROIs pushed */
    long rois_no_edges;      /**< ROIs with neither contour */
    long solve_errors;       /**< updates refused by the solver or the kinematics */
    int bad_in_row;          /**< current run of updates above div_resid_px */
    int empty_in_row;        /**< current run of ROIs without edges */
    lindy_real_t resid_px;   /**< rms of the last update's pre-update residuals, px */
    int rows;                /**< rows of the last system */
} lindy_obs_stats_t;

typedef struct {
    const lindy_model_t *model;
    const lindy_camera_t *cam;
    lindy_obs_opts_t o;
    int started;
    int diverged;                             /**< latched until lindy_obs_start() */
    int64_t t_us;                             /**< instant of the state */
    lindy_real_t x[LINDY_NPOSE], xd[LINDY_NPOSE], xdd[LINDY_NPOSE];
    int nstates;                              /**< filter: 8 or 12 */
    lindy_real_t cov[LINDY_OBS_MAX_STATES * LINDY_OBS_MAX_STATES]; /**< filter: covariance of [X, Xdot(, Xddot)], SI */
    lindy_obs_roi_t hist[LINDY_OBS_MAX_WINDOW]; /**< ring, newest at hist_next - 1 */
    int hist_next, hist_count;
    int64_t grid_t0_us;                       /**< nominal grid origin (exposure_time = 0) */
    lindy_obs_stats_t stats;
    lindy_scratch_t *scratch;                 /**< kin, LA work and stage.obs, shared with other stages;
                                                   set by lindy_obs_init() */
} lindy_obs_t;

/** The documented defaults. */
void lindy_obs_defaults(lindy_obs_opts_t *o);

/** LINDY_OK, or LINDY_ERR_ARG when an option is out of its documented range. */
int lindy_obs_check_opts(const lindy_obs_opts_t *o);

/**
 * Binds model, camera and scratch (kept by pointer, must outlive the observer)
 * and options; not started. The scratch holds nothing between calls, so the
 * CTC may use the same one (lindy_scratch.h). LINDY_ERR_ARG for NULL, bad options, or a
 * robot that does not move in all four coordinates of X4 (robot_params.h, pose_mask).
 */
int lindy_obs_init(lindy_obs_t *ob, const lindy_model_t *m, const lindy_camera_t *cam, const lindy_obs_opts_t *o,
                   lindy_scratch_t *scratch);

/**
 * Starts (or restarts) from the encoders: X by the FKM from guess (the home
 * pose when NULL), Xdot = M_q^-1 qd (zero when qd is NULL), Xddot = 0, the
 * history and the divergence flag cleared. FKM error codes pass through.
 */
int lindy_obs_start(lindy_obs_t *ob, int64_t t_us, const lindy_real_t q[LINDY_NQ_MAX], const lindy_real_t *qd,
                    const lindy_real_t *guess);

/**
 * Adds the contour of one ROI of rod `rod` of leg `leg`, exposed around
 * t_us (the mid-time; with exposure_time = 0 the observer replaces it with
 * the next nominal instant). LINDY_ERR_ARG for a bad leg or rod (a leg
 * without rods, vision/rod.h, among them), LINDY_ERR_NONFINITE for
 * non-finite points.
 */
int lindy_obs_push(lindy_obs_t *ob, int leg, int rod, int64_t t_us, const lindy_edge_result_t *fit);

/**
 * One single-iteration VVS step at the newest ROI's instant. in may be NULL.
 * The thesis variant waits (LINDY_OK, state held) until K ROIs are held.
 * LINDY_ERR_ARG when not started or no ROI is held; kinematics and solver
 * codes pass through with the state unchanged (counted in solve_errors).
 */
int lindy_obs_update(lindy_obs_t *ob, const lindy_obs_input_t *in);

/** State predicted to t_us with the observer's evolution model (3.48). */
void lindy_obs_predict(const lindy_obs_t *ob, int64_t t_us, const lindy_real_t *accel, lindy_real_t x[LINDY_NPOSE],
                       lindy_real_t xd[LINDY_NPOSE]);

#endif /* LINDY_OBSERVER_H */
