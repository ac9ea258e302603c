/* Accuracy figures of a state estimate against the plant's ground truth
 * (thesis 3.55-3.57), the ring of truth they are read from, the per-ROI
 * record lindy-observe writes, and the observer block of its metrics.json
 * (DESIGN §5). */
#ifndef LINDY_TOOLS_OBSERVE_METRICS_H
#define LINDY_TOOLS_OBSERVE_METRICS_H

#include <stdio.h>

#include "plant.h"
#include "vision/edge_fit.h"
#include "vision/observer.h"
#include "vision/roi_predict.h"

typedef struct {
    double t_s;                  /**< the estimate's instant (the ROI's) */
    int leg, rod;
    double est[4], est_d[4];     /**< [E, theta] and its rate, estimated */
    double tru[4], tru_d[4];     /**< the same, plant truth at t_s */
    double pred_err_px;          /**< ROI prediction error, -1 when no contour to compare */
    int sides;                   /**< contours found (0, 1, 2) */
    double resid_px;             /**< observer residual rms */
    double d_m;                  /**< sliding distance d_j (3.49) */
} lindy_observe_sample_t;

typedef struct {
    int n;
    double pos_rmse_m, pos_hausdorff_m, pos_err_max_m;
    double rot_rmse_rad, rot_hausdorff_rad;
    double vel_rmse_mps, angvel_rmse_radps;
} lindy_observe_metrics_t;

/**
 * RMSE (3.55) of the position |E - E_true|, of theta, of the velocity and of
 * the rotation rate over the samples at t_s >= from_s; the Hausdorff distance
 * (3.56-3.57) between the estimated and the true 3-D paths; and for theta the
 * same matching: the theta error at the spatially nearest sample of the other
 * path, maximised both ways, which, like the path distance, ignores latency.
 */
void lindy_observe_metrics(const lindy_observe_sample_t *s, int n, double from_s, lindy_observe_metrics_t *m);

/** One CSV row per sample, with a header line. Returns 0 or -1. */
int lindy_observe_write_csv(FILE *f, const lindy_observe_sample_t *s, int n);

/** The plant's ground truth at its last physics steps, to be read at an estimate's instant. */
typedef struct {
    lindy_plant_state_t *s;
    int cap, n, next;
} lindy_observe_truth_t;

/** Room for cap >= 2 steps (allocated). 0, or -1 on a bad cap or no memory. */
int lindy_observe_truth_init(lindy_observe_truth_t *t, int cap);
void lindy_observe_truth_free(lindy_observe_truth_t *t);
/** Keeps s, the oldest step leaving a full ring. */
void lindy_observe_truth_push(lindy_observe_truth_t *t, const lindy_plant_state_t *s);
/** The newest step kept; NULL before the first. */
const lindy_plant_state_t *lindy_observe_truth_newest(const lindy_observe_truth_t *t);
/** Pose and rate at t_s, interpolated linearly between the kept steps around it. 0, or -1 when
 *  t_s is not within them. */
int lindy_observe_truth_at(const lindy_observe_truth_t *t, double t_s, double x[4], double xd[4]);

/** The q-quantile (0..1, nearest rank) of v[0..n), sorted in place; 0 when n <= 0. */
double lindy_observe_percentile(double *v, int n, double q);

/**
 * The metrics.json line `"observer": {...},`: the figures m, and the
 * configuration they were measured with (obs's options, the edge fit's
 * robust weights, the ROI schedule), update_errors and obs's divergence
 * flag. Returns 0 or -1 on a write error.
 */
int lindy_observe_write_observer(FILE *f, const lindy_observe_metrics_t *m, const lindy_obs_t *obs,
                                 const lindy_edge_opts_t *edge, const lindy_roipred_opts_t *roi, long update_errors);

#endif
