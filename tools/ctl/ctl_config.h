/* Configuration of lindy-ctl: the scenario file of DESIGN §5 as the
 * controller reads it.
 *
 * The plant's sections ([scenario], [trajectory] type, [noise], [plant],
 * [camera]) are validated by the plant's own loader (sim/plant_config.h) and
 * the [observer] keys by lindy-observe's (tools/observe/observe_config.h), so
 * that both processes accept and refuse exactly the same files. The keys
 * only the controller reads:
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
 *                            optima measured on the thesis circle (ee: 148, 109, 180 um at 3,
 *                            3.5, 4 ms; joint: 125, 72, 213 um at 2, 2.5, 3 ms), better there
 *                            than the model's 3.2 ms (121 and 273 um)
 *     track_err_max_m = 0.02 (0, 1]: tracking-error limit (safety)
 *     lateness_allow_s = 0.001  [0, 0.002]: real time: the mean extra delay of late SYNCs
 *                            tolerated for ever (half a period)
 *     lateness_budget_s = 0.025 (0, 1]: the extra delay beyond that allowance, accumulated,
 *                            that stops the robot (core/ctrl/safety.h, README "Real time")
 *     track_err_max_rad = 0.2 (0, 10]
 *     ee_noise_m = 1e-4      [0, 0.01]: end-effector sensor noise of space = ee (3.3.4.4)
 *     ee_noise_deg = 0.01    [0, 10]
 * Any other [controller] key, or a bad value, is an error naming file:line.
 * [fault.N] sections are the plant's: base.plant.faults holds them as the
 * plant's parser validated them. The controller injects those of kind =
 * nan_torque into its own torque output: at_s, duration_s (0: one cycle),
 * target (motor 1..4, 0 = all).
 * [trajectory]: read by the plant's loader (sim/traj_config.h) into
 *   base.plant.traj, so that the controller plans the motion the plant's
 *   playback source and lindy-observe play; a spec the planner refuses is
 *   refused there, naming file:line, before the drives are touched.
 */
#ifndef LINDY_TOOLS_CTL_CONFIG_H
#define LINDY_TOOLS_CTL_CONFIG_H

#include <stddef.h>

#include "../observe/observe_config.h"
#include "traj/traj.h"

typedef enum { LINDY_SPACE_LCS = 0, LINDY_SPACE_BS, LINDY_SPACE_ES, LINDY_SPACE_EE, LINDY_SPACE_JOINT } lindy_space_t;

typedef struct {
    lindy_observe_config_t base;   /**< plant sections, [observer], edge fit, ROI prediction */
    lindy_space_t space;
    double omega_radps, zeta, torque_frac, settle_s, hold_s, lead_s;
    double track_err_max_m, track_err_max_rad;
    double ee_noise_m, ee_noise_deg;
    double lateness_allow_s, lateness_budget_s;
    char path[512];
} lindy_ctl_config_t;

void lindy_ctl_config_defaults(lindy_ctl_config_t *c);

/** Reads the scenario file. Returns 0, or -1 with "file:line: ..." in err. */
int lindy_ctl_config_load(lindy_ctl_config_t *c, const char *path, char *err, size_t errsz);

/** Cross-checks the configuration. 0 or -1 with err. */
int lindy_ctl_config_check(const lindy_ctl_config_t *c, char *err, size_t errsz);

const char *lindy_space_name(lindy_space_t s);

/** The drives' torque-lag time constant, their data sheet's figure (sim/drive/drive402.h). */
#define LINDY_CTL_DRIVE_LAG_S 0.0002

/** The latency model's lead: RPDO latch one period after the cycle, the held torque's middle,
 *  the drive's lag: 1.5 period_s + LINDY_CTL_DRIVE_LAG_S (3.2 ms at 2 ms). */
double lindy_ctl_model_lead_s(double period_s);

/** [controller] lead_s, or the space's default when the file does not set it: the model's lead
 *  for LCS, BS and ES, the measured optima for EE and JOINT (ctl_config.c says why). */
double lindy_ctl_lead_s(const lindy_ctl_config_t *c);

#endif
