/* The 2 ms cycle of DESIGN §1 as one function, lindy_cycle_step(), on a
 * constant model (lindy_cycle_model_t) and a caller-owned state
 * (lindy_cycle_t), as mj_step(m, d) steps an mjModel and an mjData. Its stages,
 * in order:
 *   1. edge fit       the contours of this cycle's ROI frames, each against
 *                     the prediction kept with its request (thesis 1.88-1.92)
 *   2. observer       start from the encoders, then one update on the
 *                     cycle's frames, with the encoder rows when fused
 *                     (3.13-3.32, 5.2.2); encoder-only restarts while degraded
 *   3. reference      the state and the trajectory at t + lead (the torque
 *                     of this cycle acts over the next period)
 *   4. supervision    the safety state machine (core/ctrl/safety.h)
 *   4b. payload       with pest.on, one update of the on-line payload estimate
 *                     from the encoders and the commands sent
 *                     (cycle_payload.h), which the law then adds
 *   5. control law    computed-torque control in the configured space (3.3);
 *                     ES on the edges the frames measured (below)
 *   6. NaN guard      a non-finite torque is never output: zero torque and
 *                     a controlled stop
 *   7. ROI prediction the windows of the cycle two ahead (3.48-3.49)
 * and then the run plan (settle, run, hold). No clock, no I/O, no
 * allocation, no globals: time and every measurement come in with
 * lindy_cycle_in_t, and what goes to the drives and the camera comes out in
 * lindy_cycle_out_t. The caller does the transport: SYNC and PDOs, the ROI
 * requests and their frames, the telemetry.
 *
 * Occlusion (thesis 3.2.3.1 (i)). Within the fit's search band (edge_fit.h
 * range_px) a body in front of the rod, an occluder's border, is the other
 * contour the band can hold, and taken as the rod's edge it pulls the
 * estimate by millimetres. The gate: of a pair of sides whose width differs
 * from the predicted one by more than gate_px (lindy_roipred_width_error_px),
 * the side farther from its prediction is dropped; a lone side farther than
 * gate_px from its prediction is dropped. A prediction that lags moves both
 * sides alike and keeps them. A window left without a side (covered, or
 * gated) is asked again with regrab: the next request made (for cycle k + 2)
 * goes to the same leg's other rod, sequentially in place of the leg whose
 * turn it was; a re-grab that is lost too is not asked again.
 *
 * Acquisition. Sequential (the thesis's 3.2.1): one 48 x 48 window a cycle,
 * the legs in turn, one observer update per frame. Simultaneous (the
 * thesis's outlook, 6.2, and its Assumption 1): every cycle one window per
 * leg, all with one exposure start and length, which the camera exposes
 * together and reads out in turn; the cycle fits every frame that came,
 * pushes each, and makes one update on them (obs.rois_per_update =
 * LINDY_CYCLE_WINDOWS). A frame names the request's cycle and its window.
 *
 * ES on measured edges. The thesis's ES-CTC takes every lower leg's edges
 * and their velocities as measured, "precisely ... at high speed and
 * simultaneously" (Assumption 1, 3.3.4.1), an assumption it makes because the
 * observer is left out of those simulations. Sequentially one 48 x 48 ROI a
 * cycle sees one rod of one leg, so in a cycle one leg's edges are new and
 * the others' are 1 to 7 cycles old; simultaneously every leg's are new each
 * cycle; and no ROI measures an edge's velocity. The law's edges of leg i are its latest
 * measured ones carried to the law's instant by the model, which is how the
 * observer itself uses the edges of past ROIs (evolved with the motion model,
 * 3.18-3.24):
 *   N_i(t) = n_i(t_m) + N_i(X(t)) - N_i(X(t_m))
 * with n_i(t_m) the lines fitted in the leg's last ROI (both sides found),
 * exposed around t_m, and N_i(X) the virtual robot's edges of the same rod.
 * X(t_m) is the observer's estimate right after it took that ROI, so the
 * law's edges at t_m are exactly the fitted ones and only their motion since
 * comes from the model; the offset off_i = n_i(t_m) - N_i(X(t_m)) is what
 * the cycle keeps (edge_seen) and the law adds (ctc.h). It keeps the
 * measurement's own error (the contour noise, a leg built 100 um off its
 * model), which an estimate of the pose from all legs would average out: that
 * is the difference between ES and LCS the thesis measures. A leg's edges are
 * those of the rod its last ROI saw (the visit schedule alternates the two),
 * and leg i's reference edges are of the same rod. A leg not measured for
 * more than LINDY_CYCLE_EDGE_AGE_MAX cycles (lost contours, occlusion, a
 * degraded run) takes the virtual edges until its next ROI. N-dot is the
 * virtual robot's, J_N X-dot at the estimated velocity through the edges'
 * interaction matrix (3.3)-(3.11), as the observer's virtual robot moves: a
 * difference of two ROIs of a rod 16 ms apart would carry the fit's noise
 * times Kd / 16 ms. The other spaces ignore the edges.
 *
 * EE on a pose sensor. The end-effector sensor gives poses only, each with
 * its instant (in->ee_t_us, older than the cycle by the sensor's latency). The
 * cycle keeps the last ee_window of them and differentiates them (ee_rate.h):
 * the velocity v_c at their mean instant t_c, (ee_window - 1) T / 2 before the
 * newest sample t_s. The law's state at t_apply is then
 *   X-dot(t) = v_c + int_{t_c}^{t} a,   X(t_apply) = X(t_s) + int_{t_s}^{t_apply} X-dot
 * with a the commanded pose accelerations of the past cycles, each at the
 * instant it acts (the cycle's instant plus lead_us), linear between them:
 * over the filter's delay, the sensor's latency and the lead, some 12.5 ms with
 * the defaults, the acceleration of the thesis circle turns by 0.25 rad, and
 * holding the newest command over all of it would be 60 mm/s off. Until two
 * samples are in, and while the sensor has given no new one for
 * LINDY_CYCLE_EE_SILENT cycles, the law takes the observer's state.
 */
#ifndef LINDY_CYCLE_CYCLE_H
#define LINDY_CYCLE_CYCLE_H

#include <stdint.h>

#include "ctrl/ctc.h"
#include "ctrl/safety.h"
#include "cycle/cycle_payload.h"
#include "cycle/cycle_se3.h"
#include "cycle/ee_rate.h"
#include "kin/kin.h"
#include "lindy_scratch.h"
#include "traj/traj.h"
#include "traj/traj_se3.h"
#include "vision/edge_fit.h"
#include "vision/observer.h"
#include "vision/roi_predict.h"

#define LINDY_CYCLE_LEGS LINDY_MAX_LEGS /**< legs the ROIs visit, at most */
/** Windows of one exposure at most: one per leg (simultaneous acquisition, which takes the
 *  robot's leg count: four for the four-axis robots, six for the Gough-Stewart). */
#define LINDY_CYCLE_WINDOWS LINDY_CYCLE_LEGS
/** ES: a leg's measured edges stand in the law for at most this many cycles after their frame
 *  (two visits of each of a four-axis robot's legs: one ROI may miss, as an occluded or lost one does). */
#define LINDY_CYCLE_EDGE_AGE_MAX (2 * LINDY_CTL_NQ)
/** EE: the velocity filter's default window (ee_rate.h: 5 ms of delay, 0.24 sigma / T of noise at 500 Hz).
 *  Measured on the thesis circle (README, EE sensor): 4 samples track to 103 um with torque steps of
 *  4.2 Nm rms, 6 to 132 um with 2.5 Nm, 8 to 200 um (LCS: 1.6 Nm); 6 keeps the torque's noise near
 *  the other spaces'. */
#define LINDY_CYCLE_EE_WINDOW 6
/** EE: commanded accelerations kept to carry the sensor's state (cycle.h), >= the filter's delay,
 *  the sensor's latency and the lead in periods; an older instant takes the oldest. */
#define LINDY_CYCLE_ACC_HIST 24
/** EE: after this many cycles without a new sample the law takes the observer's state. */
#define LINDY_CYCLE_EE_SILENT 5
#ifndef LINDY_CYCLE_REQ_RING
/** Cycles of ROI predictions kept for their frames, >= 2: a frame is fitted up to RING - 2 cycles late. */
#define LINDY_CYCLE_REQ_RING 4
#endif

/** How the camera is read (above): one window a cycle, or one per leg in one exposure. */
typedef enum {
    LINDY_CYCLE_SEQUENTIAL = 0,   /**< one leg a cycle, round-robin (thesis 3.2.1) */
    LINDY_CYCLE_SIMULTANEOUS = 1  /**< every leg in every cycle, one exposure (3.3.4.1, 6.2) */
} lindy_cycle_acquisition_t;

/** ES: where the law's current edges come from (above). */
typedef enum {
    LINDY_CYCLE_ES_MEASURED = 0, /**< each leg's latest fitted lines, carried by the model: the thesis's ES */
    LINDY_CYCLE_ES_ESTIMATE = 1  /**< the virtual robot's at the observer's estimate (ES before measured edges) */
} lindy_cycle_es_edges_t;

/** Optional profiling clock, us (MuJoCo's mjcb_time): stage times in the output, 0 without. */
typedef double (*lindy_cycle_timer_fn)(void *user);

/** Constant after lindy_cycle_init(): what the cycle is, not what it has seen. */
typedef struct {
    const lindy_model_t *model;
    const lindy_camera_t *cam;       /**< the camera the controller believes in */
    const lindy_traj_t *traj;        /**< planned before the drives are touched (a four-axis robot) */
#if LINDY_WITH_FREE_ROTATION
    const lindy_traj_se3_t *traj_se3; /**< the same for a free rotation (cycle_se3.h), which ignores traj */
    lindy_ctc_se3_opts_t ctc_se3;    /**< a free rotation's law; ctc.space must be LCS */
    lindy_vvs_se3_opts_t vvs_se3;    /**< a free rotation's observer step */
#endif
    lindy_edge_opts_t edge;
    lindy_roipred_opts_t roi;
    lindy_obs_opts_t obs;
    lindy_ctc_opts_t ctc;
    lindy_cycle_es_edges_t es_edges; /**< ES only (MEASURED) */
    lindy_cycle_acquisition_t acquisition; /**< (SEQUENTIAL); SIMULTANEOUS needs obs.rois_per_update =
                                          the robot's legs, SEQUENTIAL 1; a free rotation SIMULTANEOUS */
    lindy_real_t gate_px;            /**< a pair's width off, or a lone side off its prediction, by more
                                          than this: the side is not the rod's edge (an occluder's
                                          border) and is dropped; 0: no gate (above) */
    int regrab;                      /**< 1: a window that came back without a usable contour is asked
                                          again on the same leg's other rod (above) */
    int ee_window;                   /**< EE: samples in the velocity filter, 2 .. LINDY_EE_RATE_MAX;
                                          0: LINDY_CYCLE_EE_WINDOW */
    lindy_sm_opts_t sm;
    int64_t period_us;               /**< the SYNC period, > 0 */
    int64_t lead_us;                 /**< the law's instant after the cycle's, >= 0 */
    int64_t exposure_us;             /**< of each ROI, > 0 */
    int64_t duration_us;             /**< from READY to the end of the run, > 0: the least; the plan
                                          extends it to hold the whole trajectory, never cut */
    lindy_real_t settle_s, hold_s;   /**< before and after the trajectory, >= 0 */
    lindy_real_t approach_min_s;     /**< the blend to the start pose lasts at least this, > 0 */
    lindy_real_t approach_accel;     /**< ... and accelerates at most this, m/s^2, > 0 */
    lindy_cycle_pest_opts_t pest;    /**< the on-line payload estimate (cycle_payload.h); pest.on 0: none,
                                          and the cycle is as without it */
    lindy_cycle_timer_fn timer;      /**< NULL: no stage times */
    void *timer_user;
} lindy_cycle_model_t;

/** One cycle's inputs, all taken at or before t_us. */
typedef struct {
    int64_t t_us;                          /**< the cycle's instant: its SYNC, in sensor time */
    lindy_real_t q[LINDY_NQ_MAX];        /**< encoders, joint side, rad (TPDO1 of this SYNC) */
    lindy_real_t qd[LINDY_NQ_MAX];       /**< drives' velocity actual, rad/s (TPDO2, the last one) */
    lindy_real_t tau_nm[LINDY_NQ_MAX];   /**< drives' torque actual, joint side, Nm */
    int stale_mask;                        /**< bit i: motor i's TPDO1 missed this SYNC (q[i] is the old one) */
    int all_seen;                          /**< 1: every drive's TPDO1 has come at least once */
    int drives_enabled;                    /**< 1: every drive reports operation enabled */
    int drives_off;                        /**< 1: every drive is torque-free */
    int drive_fault, drive_node;           /**< the drive master raised a fault this cycle, and on which node */
    int64_t sync_gap_us, setpoint_age_us;  /**< safety.h: real time; one period in lockstep */
    struct {
        int present;                       /**< 1: a frame accepted by the camera driver */
        long cycle;                        /**< the cycle whose request it answers */
        int window;                        /**< which of that request's windows, 0 .. its count - 1 */
        const uint8_t *pixels;             /**< w x h, row stride w */
        int x, y, w, h;
        int64_t exposure_start_us, exposure_end_us;
    } frame[LINDY_CYCLE_WINDOWS];          /**< this cycle's frames, present ones first */
    int ee_valid;                          /**< space EE: an end-effector sensor sample (a pose, no velocity) */
    int64_t ee_t_us;                       /**< its instant, at or before t_us */
    lindy_real_t ee_pose[4];
    int nan_mask;                          /**< fault injection: bit i replaces motor i's law output by NaN
                                                before the guard (DESIGN §5 nan_torque) */
} lindy_cycle_in_t;

/** One cycle's outputs. */
typedef struct {
    lindy_sm_action_t act;                 /**< what the drives get */
    lindy_sm_state_t state_before;         /**< the supervisor's state before its step */
    lindy_sm_state_t state_supervised;     /**< ... after it (stage 4) */
    lindy_sm_state_t state;                /**< ... at the end of the cycle (NaN guard, run plan) */
    int nan_guarded;                       /**< 1: a non-finite torque was replaced by zero */
    int nan_first;                         /**< 1: ... and that is the first latched cause */
    lindy_real_t tau[LINDY_NQ_MAX];      /**< joint-side set-points, Nm (0 with act = TORQUE_OFF) */
    lindy_ctc_out_t law;                   /**< the control law's own output (saturation, errors) */
    int law_rc, obs_rc;                    /**< LINDY_OK or the stage's error (counted by the caller) */
    lindy_ctc_meas_t meas;                 /**< the state the law took (at t + lead) */
    lindy_real_t q[LINDY_NQ_MAX];        /**< the encoders used (a stale one carried forward) */
    /* the ROI request for cycle k + 2: roi_request windows of one exposure */
    int roi_request;                       /**< windows to send (each placed, or a placeholder at the
                                                sensor's centre): 1 sequential, one per leg
                                                simultaneous, 0 before the observer starts */
    int roi_placed[LINDY_CYCLE_WINDOWS];   /**< 1: a window on a rod; 0: the placeholder (its frame is not fitted) */
    lindy_roipred_t roi[LINDY_CYCLE_WINDOWS];
    int64_t roi_start_us;                  /**< exposure start asked for */
    /* this cycle's frames */
    int frame_fitted;                      /**< frames fitted this cycle */
    int frame_fit_rc;                      /**< the last fit's return code */
    int frame_leg;                         /**< the leg of the first fitted frame */
    int frame_sides;                       /**< sides found over the fitted frames */
    int frame_partial;                     /**< fitted frames with one side only */
    int frame_lost;                        /**< ... with no side (the contour lost) */
    int frame_gated;                       /**< sides dropped by the gate (gate_px) */
    int roi_regrab[LINDY_CYCLE_WINDOWS];   /**< 1: the window asks again for a leg whose last window was lost */
    int frame_nlines;                      /**< fitted frames with both sides, whose lines follow */
    int frame_line_leg[LINDY_CYCLE_WINDOWS], frame_line_rod[LINDY_CYCLE_WINDOWS];
    lindy_real_t frame_lines[LINDY_CYCLE_WINDOWS][2][3]; /**< their left and right normals, camera frame
                                                (for the linear edge observer, vision/edge_linear.h) */
    lindy_real_t frame_pred_err_px;        /**< the largest prediction error of the fitted frames, -1 without a contour */
    lindy_real_t stage_us[3];              /**< edge fit, observer, law (0 without a timer) */
    int pest_updated;                      /**< 1: the payload estimate took an update this cycle */
} lindy_cycle_out_t;

/** The state: everything the cycle remembers. */
typedef struct {
    lindy_scratch_t scratch;               /**< shared by the observer, the law and the ROI prediction,
                                                which run in turn and keep nothing in it */
    lindy_obs_t obs;
    lindy_ctc_t ctc;
    lindy_sm_t sm;
    long k;                                /**< cycles stepped */
    int started;                           /**< the observer has a state */
    lindy_real_t q_prev[LINDY_NQ_MAX], q_prev2[LINDY_NQ_MAX]; /**< the last two cycles' encoders */
    int have_q_prev;                       /**< how many of them are set (0..2) */
    int stale_prev;                        /**< the last cycle's stale_mask */
    lindy_real_t pose_acc[4];              /**< the last command's pose acceleration */
    lindy_real_t pose_acc_acting[4];       /**< the one before: the command acting over the observer's update */
    struct {
        int64_t t_us;                      /**< the instant the command acts at: its cycle's plus lead_us */
        lindy_real_t a[4];                 /**< pose_acc as the observer took it */
    } acc_hist[LINDY_CYCLE_ACC_HIST];      /**< EE: the commands, a ring, newest at acc_next - 1 */
    int acc_count, acc_next;
    lindy_ee_rate_t ee;                    /**< EE: the sensor's samples and their velocity */
    long ee_k;                             /**< EE: the cycle that took the newest sample */
    struct {
        long cycle;                        /**< the cycle the ROIs are for, -1 none */
        int nwin;
        int placed[LINDY_CYCLE_WINDOWS];
        int regrab[LINDY_CYCLE_WINDOWS];   /**< the window is a re-grab (its loss is not re-grabbed again) */
        lindy_roipred_t pred[LINDY_CYCLE_WINDOWS];
    } req[LINDY_CYCLE_REQ_RING];           /**< the predictions of the ROIs of cycle c at c % ring */
    struct {
        long cycle;                        /**< the cycle that fitted the leg's last ROI with both sides, -1 none */
        int rod;
        lindy_real_t off[6];               /**< its lines minus the virtual robot's then (lindy_ctc_edge_offset) */
    } edge_seen[LINDY_CYCLE_LEGS];         /**< ES only: the measured edges of each leg (above) */
    int seen_leg[LINDY_CYCLE_LEGS];        /**< the legs with rods (vision/rod.h), visited in turn */
    int nseen;
    int last_rod[LINDY_CYCLE_LEGS];
    long visits[LINDY_CYCLE_LEGS];
    unsigned regrab_mask;                  /**< bit i: leg i's last window was lost, to be asked again */
    int regrab_rod[LINDY_CYCLE_LEGS];      /**< ... on this rod */
    long frames, losses, fit_errors, unplaced, gated, regrabs;
    lindy_cycle_pest_t pest;               /**< the payload estimate (m->pest.on) */
    /* run plan */
    int64_t t_ready_us, t_run_us, t_end_us;
    int finished;
    lindy_real_t start_pose[4], end_pose[4], ready_pose[4];
    lindy_real_t approach_s;
#if LINDY_WITH_FREE_ROTATION
    lindy_cycle_se3_t se3;                 /**< a free rotation's observer and poses (cycle_se3.h); obs and
                                                ctc are then unused */
#endif
} lindy_cycle_t;

/** Checks the model and sets the state up for it (the observer and the law keep the model's
 *  robot and camera by pointer); the state starts in BOOT. LINDY_ERR_ARG. Every later call
 *  takes the same model. */
int lindy_cycle_init(const lindy_cycle_model_t *m, lindy_cycle_t *c);

/**
 * The legs the windows visit in turn, in leg order: those with rods to see
 * (vision/rod.h; the Delta's screw leg has none). Returns how many (0 for a
 * NULL model); lindy_cycle_init keeps them in seen_leg and nseen.
 */
int lindy_cycle_seen_legs(const lindy_model_t *m, int seen[LINDY_CYCLE_LEGS]);

/** BOOT -> INIT when the drives are booted and configured (lindy_sm_booted()). */
int lindy_cycle_booted(lindy_cycle_t *c, int64_t t_us);

/** One cycle: the seven stages and the run plan. LINDY_OK, or LINDY_ERR_ARG on NULL. */
int lindy_cycle_step(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in, lindy_cycle_out_t *out);

/* The vision stages lindy_cycle_step() runs, also run alone by the off-line replay
 * (tools/lindy_replay.c) on a recorded run, with the state the rest of the cycle leaves in c
 * (sm.degraded, pose_acc_acting, pose_acc, stale_prev) set from the record. */

/** Stages 1 and 2: each frame's contours against the prediction its request was made with
 *  (1.88-1.92), pushed to the observer; the observer started from the encoders, then one update
 *  on this cycle's frames (3.13-3.32), the prior the command that acted. */
void lindy_cycle_vision(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                        const lindy_real_t q[LINDY_NQ_MAX], lindy_cycle_out_t *out);

/** Stage 7: the windows of cycle k + 2 (3.48-3.49), their predictions kept in c->req. */
void lindy_cycle_roi_prediction(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in, lindy_cycle_out_t *out);

/** The reference for action act at t_us (the telemetry's, at the cycle instant). */
void lindy_cycle_reference(const lindy_cycle_model_t *m, const lindy_cycle_t *c, lindy_sm_action_t act, int64_t t_us,
                           lindy_ctc_ref_t *ref);

#if LINDY_WITH_FREE_ROTATION
/** A free rotation's reference for action act at t_us (as lindy_cycle_reference). */
void lindy_cycle_se3_reference(const lindy_cycle_model_t *m, const lindy_cycle_t *c, lindy_sm_action_t act, int64_t t_us,
                               lindy_se3_motion_t *ref);

/** A free rotation's estimate predicted to t_us with the last command (the telemetry's). */
void lindy_cycle_se3_estimate(const lindy_cycle_t *c, int64_t t_us, lindy_se3_motion_t *est);
#endif

/** 1 when the run is over: READY at the plan's end (duration_us from READY, longer when the
 *  approach, the settle, the whole trajectory and the hold need longer). */
int lindy_cycle_done(const lindy_cycle_t *c, int64_t t_us);

#endif
