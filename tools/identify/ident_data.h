/* lindy-identify's data: what a run recorded, as samples of the state and
 * the torques, and the regressor stacked over them.
 *
 * Measured (what identification uses): per RUN cycle of the controller's
 * telemetry, the drives' position actual (0x6064: the encoder angles q) and
 * torque actual (0x6077: tau_meas, the torque the drive reports, joint side).
 * The pose is the forward kinematics of the encoders (lindy_fkm, each cycle
 * from the one before), low-passed and differentiated (ident_signal.h).
 * The drives send torque actual in TPDO2, every 4th SYNC by default
 * (sim/drive/drive402.c), and the telemetry holds the last value between: a
 * staircase whose steps lag by up to 3 cycles. So the torques are taken at
 * their refresh instants only, unfiltered (their period and phase found in
 * the data: the phase at which the values change), and the regressor at the
 * same instants; the rows between are not used. The observer's state (pose_est) is kept
 * beside it and only compared (its rms distance to the encoders' pose): in
 * the HIL runs the encoders' pose is the better measurement of the motion.
 * Exact (report only, never used to identify): the plant's ground truth of
 * the same periods, its pose, velocity and acceleration and the torque it
 * applied (tau_applied), on which the validation's NRMSE is scored.
 */
#ifndef LINDY_TOOLS_IDENT_DATA_H
#define LINDY_TOOLS_IDENT_DATA_H

#include "ident_ls.h"
#include "../replay/replay_log.h"

typedef struct {
    int n;                       /**< samples: RUN cycles with both records */
    double h;                    /**< sample period, s */
    double *x, *xd, *xdd;        /**< n x 4: measured pose, filtered, and its differences */
    double *tau;                 /**< n x 4: torque actual, filtered */
    double *tau_raw;             /**< n x 4: torque actual as reported */
    unsigned char *fresh;        /**< n x 4: 1 where the drive's torque actual was refreshed this cycle */
    int tau_period;              /**< cycles between refreshes, the longest of the drives' (1: every cycle) */
    double *obs;                 /**< n x 4: the observer's pose */
    double *gx, *gxd, *gxdd;     /**< n x 4: the plant's exact motion */
    double *gtau;                /**< n x 4: the plant's applied torque */
    double obs_rms_m, obs_rms_rad; /**< rms of observer - encoders' pose */
    double fkm_rms_m;            /**< rms of the encoders' pose - the plant's (report) */
    long dropped_after_gap;      /**< RUN cycles after the first lost one (telemetry or truth), not used */
} ident_data_t;

/** Samples of log for model m (the nominal one: the forward kinematics). 0, or -1 with err. */
int ident_data_read(const lindy_replay_log_t *log, const lindy_model_t *m, double cutoff_hz, ident_data_t *d, char *err,
                    int errsz);

void ident_data_free(ident_data_t *d);

/** The regressor at samples [skip, n - skip) of state (x, xd, xdd: n x 4) into s, with the torques
 *  of tau (n x 4) at the same samples; only the rows (sample i, motor q) where use[4 i + q] (all when
 *  use is NULL) and the motor q turns at vmin rad/s or more, the state taken shift samples later
 *  (linear interpolation, |shift| < 4). 0, or -1 with err. */
int ident_stack_build(const lindy_model_t *m, const lindy_regr_layout_t *l, int n, const double *x, const double *xd,
                      const double *xdd, const double *tau, const unsigned char *use, double shift, double vmin,
                      int skip, ident_stack_t *s, char *err, int errsz);

void ident_stack_free(ident_stack_t *s);

/** NRMSE per motor (thesis (4.18): rms of the error over the range of the reference torque) of
 *  the prediction s.y pi against s.tau. Returns the largest. */
double ident_nrmse(const ident_stack_t *s, const double *pi, double *per_motor);

#endif
