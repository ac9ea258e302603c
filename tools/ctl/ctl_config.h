/* Configuration of lindy-ctl: the scenario file of DESIGN §5 as the
 * controller reads it. The controller's loader reads only the sections it
 * owns (hal/conf/conf_text.h) and skips the plant's ([noise], [plant],
 * [camera], [fault.N]) unread, so the firmware links no parser of the plant:
 *   [scenario]   name (at most LINDY_CFG_NAME_MAX characters), robot (a parameter set of
 *                core/robot), duration_s (0, LINDY_CFG_RUN_MAX_S]; seed is the plant's
 *   [trajectory] every key, by the one reader of them (hal/conf/conf_traj.h),
 *                so that the controller plans the motion the plant's playback
 *                source and lindy-observe play. Refused before the drives are
 *                touched (lindy_ctl_config_check()), at the line of the key or
 *                the section: a spec the planner refuses, naming its reason; a
 *                motion that leaves the parameter set's workspace box or that
 *                the IKM cannot reach, naming the first instant and pose; a run
 *                plan (lindy_ctl_plan_max_s()) longer than LINDY_CFG_RUN_MAX_S
 *   [observer]   hal/conf/conf_observer.h
 * The camera the controller believes in is the parameter set's, or the one of
 * a calibration file (--calibration FILE, hal/conf/conf_camera.h); lindy-run
 * writes the one the scenario makes it believe. The end-effector sensor
 * (space = ee) and the nan_torque fault are the plant's ([noise] ee_noise_m,
 * ee_noise_deg; [fault.N]) and reach the controller as the rig's signals
 * (rig_io_t).
 *   [controller] (defaults in parentheses)
 *     space = lcs            lcs | bs | es | ee | joint (thesis 3.3)
 *     omega_radps = 60       (0, 1000]: Kp = omega^2, Kd = 2 zeta omega
 *     zeta = 1.0             (0, 10]
 *     torque_frac = 1.0      (0, 1]: torque limit as a fraction of the drives' peak
 *     settle_s = 0.2         [0, 10]: holding at the start pose before the trajectory, after
 *                            the approach from where the robot was enabled (a cosine blend of
 *                            at least 50 ms, peak acceleration at most 5 m/s^2)
 *     hold_s = 0.2           [0, 10]: holding after it, before the run ends
 *     lead_s = by space      [0, 0.01]: the instant after the cycle start at which the
 *                            law takes the state and the reference. The torque of cycle k
 *                            acts over period k + 1 (RPDOs latch at the next SYNC) after the
 *                            drive's 0.2 ms lag: lcs, bs, es take the model's 1.5 T + 0.2 ms
 *                            = 3.2 ms (lindy_ctl_model_lead_s), with the observer's prior
 *                            aligned to the acceleration that acted (ctl_cycle.c), so no
 *                            motion's tuning is in it; ee 3.5 ms and joint 2.5 ms are the
 *                            optima measured on the thesis circle (ee, on its 4 ms sensor
 *                            with the velocity from 6 samples: 240, 132, 180, 370 um at 3.2,
 *                            3.5, 3.8, 4.2 ms; joint: 125, 72, 213 um at 2, 2.5, 3 ms)
 *     track_err_max_m = 0.02 (0, 1]: tracking-error limit (safety)
 *     lateness_allow_s = 0.001  [0, 0.002]: real time: the mean extra delay of late SYNCs
 *                            tolerated for ever (half a period)
 *     lateness_budget_s = 0.025 (0, 1]: the extra delay beyond that allowance, accumulated,
 *                            that stops the robot (core/ctrl/safety.h, README "Real time")
 *     track_err_max_rad = 0.2 (0, 10]
 *     degraded_max_s = 0.2   (0, 3600]: the longest the robot runs encoder-only (no usable
 *                            frame) before a controlled stop (core/ctrl/safety.h); a run that
 *                            needs no images, as lindy-calibrate's through an uncalibrated
 *                            camera, sets it long
 *     ee_window = 6          [2, 16]: space = ee, the end-effector samples the velocity is
 *                            fitted over (core/cycle/ee_rate.h: (n - 1) / 2 periods of delay)
 *     es_edges = estimate    estimate | measured: the edges of space = es (core/cycle/cycle.h):
 *                            the virtual robot's at the observer's estimate; or each leg's
 *                            latest fitted lines carried by the model, the thesis's ES-CTC
 *                            on measured edges, which the supervisor stops in every case
 *                            measured (README, Table 3.5), hence not the default
 *     payload_est = off      off | on | observe: the on-line payload estimate
 *                            (core/cycle/cycle_payload.h, README "On-line payload estimate"):
 *                            on, the law adds it; observe, estimated and reported only. Off by
 *                            default: without a payload change on tracks as off does, costs
 *                            3.5 us of the cycle and changes the telemetry
 *     payload_lambda = 0.995 (0.9, 1]: forgetting per update (core/dyn/payload_est.h)
 *     payload_sigma_nm = 0.4 (0, 100]: a row's torque noise, Nm (the residual measured here)
 *     payload_p0 = 1         (0, 1e4]: the mass's prior variance, kg^2 (the trace bound 2 p0)
 *     payload_p0_izz = 1e-4  (0, 1]: the inertia's, (kg m^2)^2
 *     payload_gate_k = 6     [0, 1000]: innovation gate, standard deviations; 0 none
 *     payload_reset_after = 5 [1, 100000]: gated updates in a row that reset the covariance
 *     payload_delay = 1.1    [0, 4]: periods from a cycle until its torque acts
 *     payload_qd_min = 0.3   [0, 100]: rows of motors slower than this, rad/s, left out
 *     payload_columns = measured  measured | reference: the payload's regressor columns at the
 *                            encoders' state or at the reference (an instrumental variable)
 *     payload_izz = off      off | on: the law adds the estimated inertia's torque too
 * The file's syntax is hal/conf/conf_ini.h's. Any other section or key, or a
 * bad value, is an error naming file:line.
 */
#ifndef LINDY_TOOLS_CTL_CONFIG_H
#define LINDY_TOOLS_CTL_CONFIG_H

#include <stddef.h>

#include "conf/conf_observer.h"
#include "conf/conf_text.h"
#include "conf/conf_traj.h"
#include "robot/model.h"
#include "robot/robot_params.h"
#include "traj/traj.h"

typedef enum { LINDY_SPACE_LCS = 0, LINDY_SPACE_BS, LINDY_SPACE_ES, LINDY_SPACE_EE, LINDY_SPACE_JOINT } lindy_space_t;

typedef struct {
    char name[LINDY_CFG_NAME_MAX + 1]; /**< [scenario] name */
    char robot[32];                /**< [scenario] robot */
    double duration_s;             /**< [scenario] duration_s: from READY to the end of the run */
    lindy_traj_spec_t traj;        /**< [trajectory] */
    lindy_traj_lines_t traj_lines; /**< where [trajectory] and its keys are in the file, for messages */
    lindy_conf_observer_t ob;      /**< [observer] */
    lindy_space_t space;
    int es_edges;                  /**< lindy_cycle_es_edges_t: measured (0) or estimate (1) */
    int ee_window;                 /**< EE velocity filter's samples */
    double omega_radps, zeta, torque_frac, settle_s, hold_s, lead_s;
    double track_err_max_m, track_err_max_rad;
    double degraded_max_s;         /**< safety: encoder-only limit, s */
    double lateness_allow_s, lateness_budget_s;
    int payload_est, payload_instrument, payload_izz;               /**< [controller] payload_est: off (0), on (1), observe (2: not used by the law) */
    double payload_lambda, payload_sigma_nm, payload_p0, payload_p0_izz, payload_gate_k, payload_reset_after, payload_delay, payload_qd_min;
    int have_camera;               /**< 1: camera holds a calibration file's camera */
    lindy_camera_params_t camera;
    char path[512];
} lindy_ctl_config_t;

void lindy_ctl_config_defaults(lindy_ctl_config_t *c);

/** Applies a scenario text (its controller sections); name labels messages. 0, or -1 with
 *  "name:line: ..." in err. */
int lindy_ctl_config_load_string(lindy_ctl_config_t *c, const char *text, const char *name, char *err, size_t errsz);

/** Reads the scenario file. Returns 0, or -1 with "file:line: ..." in err. */
int lindy_ctl_config_load(lindy_ctl_config_t *c, const char *path, char *err, size_t errsz);

/** Reads a calibration file (--calibration): the camera believed in place of the parameter set's.
 *  0 or -1 with err. */
int lindy_ctl_config_load_camera(lindy_ctl_config_t *c, const char *path, char *err, size_t errsz);

/** The controller's model of the robot p: its nominal dynamic parameters, or with params_path (--params
 *  FILE, hal/conf/conf_params.h) the file's, payload included. 0, or -1 with "file[:line]: ..." in err. */
int lindy_ctl_model_init(lindy_model_t *m, const lindy_robot_params_t *p, const char *params_path, char *err, size_t errsz);

/** Cross-checks the configuration (robot known; trajectory plannable, inside the workspace and
 *  reachable, its run plan at most LINDY_CFG_RUN_MAX_S; observer options). 0 or -1 with
 *  "file:line: ..." in err. */
int lindy_ctl_config_check(const lindy_ctl_config_t *c, char *err, size_t errsz);

const char *lindy_space_name(lindy_space_t s);

/** The approach from where the robot was enabled to the trajectory's start: a cosine blend
 *  lasting at least this long ... */
#define LINDY_CTL_APPROACH_MIN_S 0.05
/** ... and accelerating at most this much, m/s^2. */
#define LINDY_CTL_APPROACH_ACCEL 5.0

/** The longest the run plan can take from READY, s: duration_s, or what the approach (across the
 *  robot's workspace box, the farthest it can start from), the settle, the whole trajectory of
 *  traj_s and the hold need, since the cycle never cuts the path (core/cycle/cycle.h). */
double lindy_ctl_plan_max_s(double duration_s, double settle_s, double hold_s, double traj_s, const lindy_robot_params_t *p);

/** The shortest the run can take from READY, s: duration_s, or the shortest approach, the
 *  settle, the whole trajectory and the hold. A plant-time instant before it falls within every
 *  run of the plan, since READY comes at or after the plant's start. */
double lindy_ctl_plan_min_s(double duration_s, double settle_s, double hold_s, double traj_s);

/** The drives' torque-lag time constant, their data sheet's figure (the emulated drives': sim/drive/drive402.h). */
#define LINDY_CTL_DRIVE_LAG_S 0.0002

/** The latency model's lead: RPDO latch one period after the cycle, the held torque's middle,
 *  the drive's lag: 1.5 period + LINDY_CTL_DRIVE_LAG_S (3.2 ms at 2 ms). */
double lindy_ctl_model_lead_s(void);

/** [controller] lead_s, or the space's default when the file does not set it: the model's lead
 *  for LCS, BS and ES, the measured optima for EE and JOINT (ctl_config.c says why). */
double lindy_ctl_lead_s(const lindy_ctl_config_t *c);

#endif
