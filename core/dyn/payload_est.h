/* On-line estimate of the payload on the tool: its mass and its inertia about
 * the tool axis, theta = [M, IZZ] of the regressor's payload columns
 * (regressor.h: payload.M, payload.IZZ). Its offset along the axis (payload.MZ)
 * does no work on a robot whose tool only translates and turns about that
 * axis, as the Quattro's: its column of Y is identically zero, and no torque
 * tells it (tests/core/test_payload_est.c checks the column).
 *
 * The IDM is linear in its parameters (Gamma = Y pi, regressor.h). With the
 * robot known and only the payload unknown, what the drives deliver beyond
 * the nominal IDM at the same state is the payload's share:
 *
 *   r = Gamma_measured - Gamma_IDM(nominal) = Y_p theta + e,
 *
 * Y_p the payload's three columns of Y at the measured state. theta follows
 * by recursive least squares with exponential forgetting (lambda per
 * update: a memory of about 1 / (1 - lambda) updates, so that a payload
 * picked up or dropped is tracked), one scalar update per actuator row,
 * each weighted by the torque noise sigma_nm.
 *
 * Bounded in time and memory: 3 parameters, a 3 x 3 covariance, O(nq) per
 * update, no allocation. Guards, as a controller needs them:
 *  - the covariance is divided by lambda only while its trace, each
 *    variance relative to its initial one (p0, p0_izz), is below
 *    p_max / p0, so that it cannot wind up while the motion does not excite
 *    the payload (a hold: Y_p then spans the gravity direction only);
 *  - a row whose innovation exceeds gate_k standard deviations is not taken
 *    (a torque spike, a drive's fault, a collision) and is counted; when
 *    rows were gated in reset_after updates in a row, the residual is no
 *    spike but a change of the payload: the covariance is reset to
 *    diag(p0, p0_izz) and
 *    the estimate follows the change (a change detector, counted in resets);
 *  - non-finite inputs are refused whole and counted; the estimate is kept.
 */
#ifndef LINDY_DYN_PAYLOAD_EST_H
#define LINDY_DYN_PAYLOAD_EST_H

#include "lindy_types.h"
#include "regressor.h"

#define LINDY_PEST_NP 2 /**< M, IZZ */

#ifndef LINDY_PAYLOAD_EST
/** 1: the cycle can estimate the payload on line (cycle/cycle_payload.h) and the CTC add it.
 *  0 leaves the cycle's estimate, its state and its scratch out (12.8 KB of RAM and 9.5 KB of
 *  flash on the M7): the port images (PORT_CAPS), whose cycle never turns it on. */
#define LINDY_PAYLOAD_EST 1
#endif

typedef struct {
    lindy_real_t lambda;      /**< forgetting per update, (0.9, 1] (0.995: about 0.4 s at 500 Hz) */
    lindy_real_t sigma_nm;    /**< torque noise of one row, Nm, > 0 (0.4: the residual measured in the HIL, README) */
    lindy_real_t p0;          /**< initial variance of the mass, kg^2, > 0 (4: +-2 kg) */
    lindy_real_t p0_izz;      /**< ... of the inertia, (kg m^2)^2, > 0 (1e-4: +-0.01 kg m^2, a 1 kg disc of
                                   0.28 m diameter; a prior as wide as the mass's would let the
                                   acceleration's noise in Y_p, which r shares, pull it far negative) */
    lindy_real_t p_max;       /**< trace bound on the covariance scaled to p0 (P_MM + P_II p0 / p0_izz), >= 2 p0 (2 p0) */
    lindy_real_t gate_k;      /**< innovation gate in standard deviations, 0 for none (6) */
    int reset_after;          /**< updates in a row with gated rows that reset the covariance, >= 1 (5: 10 ms) */
} lindy_pest_opts_t;

typedef struct {
    lindy_pest_opts_t o;
    lindy_real_t theta[LINDY_PEST_NP];          /**< [M kg, IZZ kg m^2] */
    lindy_real_t p[LINDY_PEST_NP * LINDY_PEST_NP]; /**< covariance, row-major, symmetric */
    long updates;                               /**< lindy_pest_update calls that took rows */
    long rows_taken, rows_gated, rejected;      /**< rows used, rows over the gate, updates refused (non-finite) */
    long resets;                                /**< covariance resets (payload changes detected) */
    int gated_run;                              /**< updates in a row with gated rows */
} lindy_pest_t;

/** The documented defaults. */
void lindy_pest_defaults(lindy_pest_opts_t *o);

/** LINDY_OK, or LINDY_ERR_ARG (NULL, an option out of range). */
int lindy_pest_check_opts(const lindy_pest_opts_t *o);

/** Starts at theta0 (NULL: no payload) with the covariance diag(p0, p0_izz). LINDY_OK or LINDY_ERR_ARG. */
int lindy_pest_init(lindy_pest_t *e, const lindy_pest_opts_t *o, const lindy_real_t *theta0);

/**
 * The payload's columns of a regressor layout: col[k] is the index in pi of
 * payload.M, payload.IZZ. LINDY_OK, or LINDY_ERR_ARG when the layout has no
 * payload parameters.
 */
int lindy_pest_columns(const lindy_regr_layout_t *l, int col[LINDY_PEST_NP]);

/**
 * One update from the residual r (nq values, Nm) and the regressor y (nq rows
 * of np, row stride np) whose columns col are the payload's.
 * @retval LINDY_OK            (rows over the gate are counted, not taken)
 * @retval LINDY_ERR_ARG       NULL, nq outside 1 .. LINDY_NQ_MAX, a column outside 0 .. np - 1
 * @retval LINDY_ERR_NONFINITE a non-finite r or payload column; nothing taken
 */
int lindy_pest_update(lindy_pest_t *e, const lindy_real_t *y, int np, const int col[LINDY_PEST_NP], const lindy_real_t *r, int nq);

/** The payload's torques y_p theta at a state (nq rows of y, as lindy_pest_update takes them). */
void lindy_pest_torque(const lindy_pest_t *e, const lindy_real_t *y, int np, const int col[LINDY_PEST_NP], int nq, lindy_real_t *tau);

#endif /* LINDY_DYN_PAYLOAD_EST_H */
