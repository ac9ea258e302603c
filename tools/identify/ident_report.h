/* lindy-identify's outputs: DIR/identify.json (the excitation, the filter,
 * the fit, every parameter's estimate, standard deviation and the plant's
 * truth, the validation's NRMSE and the closed-loop tracking) and
 * DIR/validation.csv, the validation motion's measured and predicted torques
 * that tools/plot_identify.py draws. */
#ifndef LINDY_TOOLS_IDENT_REPORT_H
#define LINDY_TOOLS_IDENT_REPORT_H

#include "ident_data.h"
#include "ident_excite.h"
#include "ident_ls.h"

/** Closed-loop tracking of one validation run (its metrics.json), NAN when the run failed. */
typedef struct {
    int ok;
    double pos_mean_m, pos_max_m, rot_mean_deg;
    char verdict[128];
} ident_track_t;

typedef struct {
    const char *scenario, *robot;
    unsigned long long seed;
    const lindy_regr_layout_t *lay;
    const lindy_regr_base_t *base;
    const ident_excite_t *ex;
    const ident_fit_t *fit;
    const ident_feasible_t *fe;
    const double *pi_nom, *pi_truth;   /**< pi_truth NULL when unknown */
    double cutoff_hz, prior_body, prior_friction;
    const char *method;
    double shift, vmin;
    int tau_period, skip, samples;
    long dropped_after_gap;
    double obs_rms_m, obs_rms_rad, fkm_rms_m;
    /* validation against the plant's exact torques, and against the measured ones */
    double nrmse_nom[4], nrmse_id[4], nrmse_truth[4], nrmse_nom_max, nrmse_id_max, nrmse_truth_max;
    double meas_nom[4], meas_id[4], meas_nom_max, meas_id_max;
    /* the same on the excitation (the fit's own data, against the exact torques) */
    double fit_nom_max, fit_id_max;
    ident_track_t track_nom, track_id, track_exact;
    double wall_s;
} ident_report_t;

/** DIR/identify.json. 0 or -1. */
int ident_report_json(const char *path, const ident_report_t *r);

/** DIR/validation.csv: t, the exact torques, the nominal and identified predictions on the exact
 *  motion (meas, the measured rows, is not written: they are every 4th cycle's). 0 or -1. */
int ident_report_csv(const char *path, const ident_stack_t *exact, const ident_stack_t *meas, const double *pi_nom,
                     const double *pi_id, double h);

/** The tracking block of a lindy-run metrics.json. */
void ident_track_read(const char *metrics_path, int exit_status, ident_track_t *t);

#endif
