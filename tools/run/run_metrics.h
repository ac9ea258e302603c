/* The scenario runner's evaluator: the controller's telemetry joined with
 * the plant's ground truth, cycle by cycle, and the metrics.json blocks of
 * DESIGN §5 computed from the joined record. */
#ifndef LINDY_TOOLS_RUN_METRICS_H
#define LINDY_TOOLS_RUN_METRICS_H

#include <stdio.h>

#include "lindy_ctl_telemetry_t.h"
#include "robot/model.h"
#include "lindy_ground_truth_t.h"

/** One controller cycle beside the plant's truth at the same period. */
typedef struct {
    const lindy_ctl_telemetry_t *tel;
    const lindy_ground_truth_t *gt;   /**< NULL when the plant's message of that period is missing */
} lindy_run_joined_t;

typedef struct {
    int motors;                      /**< per-motor entries below: 4, or a free rotation's legs (6) */
    long cycles, run_cycles, deadline_misses, joined, missing_truth, saturated_cycles;
    int final_state;                 /**< lindy_sm_state_t of the last telemetry */
    int offset;                      /**< plant period minus controller cycle, as matched on the encoders */
    double q_match_rad;              /**< rms encoder mismatch at that offset */
    /* observer, over RUN cycles with an estimate */
    int obs_n;
    double obs_pos_rmse_m, obs_pos_hausdorff_m, obs_rot_rmse_rad, obs_rot_hausdorff_rad, obs_vel_rmse_mps,
        obs_angvel_rmse_radps;
    /* tracking: truth against reference over RUN cycles */
    double pos_err_mean_m, pos_err_std_m, pos_err_max_m, rot_err_mean_deg, rot_err_std_deg, rot_err_max_deg;
    /* IDM (4.18) on the truth, against the torque the plant applied */
    double idm_nrmse[6], idm_nrmse_max;
    double tau_max_abs_nm[6];
    double core_us_p50, core_us_p99, core_us_max;
    double wake_us_p50, wake_us_p99, wake_us_max;
    double edgefit_us_p50, vvs_us_p50, ctc_us_p50;
    double roi_pred_err_px_max;
    long tracking_losses, rois;
} lindy_run_metrics_t;

/**
 * Joins tel[0..ntel) (sorted by seq) with gt[0..ngt) (sorted by seq): the
 * plant period of controller cycle k is k + offset, the offset in [-50, 50]
 * that best matches the telemetry's encoder angles with the truth's (0 in
 * lockstep, where SYNC k starts period k). out has room for ntel entries.
 * Returns the offset found.
 */
int lindy_run_join(const lindy_ctl_telemetry_t *tel, long ntel, const lindy_ground_truth_t *gt, long ngt,
                   lindy_run_joined_t *out, double *q_match_rad);

/** Every metric over the joined record; the IDM NRMSE needs the model (NULL: zeros, and the
 *  messages taken as a four-axis robot's). A free rotation's rotation errors are the angles
 *  between the orientations exp(r) (hal/wire_pose.h), its angular velocity error |omega - omega_true|. */
void lindy_run_metrics(const lindy_run_joined_t *j, long n, const lindy_model_t *model, lindy_run_metrics_t *m);

/** One CSV row per joined cycle, with a header line (the input of tools/plot_run.py). */
int lindy_run_write_csv(FILE *f, const lindy_run_joined_t *j, long n);

#endif
