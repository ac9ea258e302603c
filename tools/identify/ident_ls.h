/* The estimate of lindy-identify: weighted least squares on the base
 * parameters of the stacked regressor (thesis (1.75): the observation matrix
 * W with Gamma = W beta), then the physically feasible parameter vector pi
 * that reproduces them.
 *
 * 1. Base parameters beta = pi_b + K pi_d (core/dyn/regressor.h): the base set
 *    and K are structural, from the regressor stacked over random states of
 *    the workspace (ident_base_structural), so that an excitation cannot make
 *    a parameter look dependent; an excitation whose own base columns have a
 *    lower numerical rank is degenerate and refused.
 * 2. Ordinary least squares on the base columns (column-pivoted Householder
 *    QR, the columns scaled to unit norm), the residual's standard deviation
 *    per motor sigma_i, then weighted least squares with rows weighted by
 *    1 / sigma_i (Gautier's WLS): cov(beta) = (W^T Sigma^-1 W)^-1, whose
 *    diagonal gives each base parameter's standard deviation.
 * 3. Feasibility, two ways. ident_map (lindy-identify's default): the bounded
 *    MAP estimate on pi itself, documented at the function. ident_feasible
 *    (method = project): pi nearest the nominal set in relative units (each value's
 *    change over max(|nominal|, a floor of its kind)), subject to
 *    P pi = beta (P = [I K] in pivot order) and the bounds: masses at least
 *    1 % of their nominal, payload mass, moments of inertia, rotor inertias
 *    and friction coefficients >= 0. Solved as a minimum-norm problem with a
 *    greedy active set (a violated bound is fixed and the rest solved again);
 *    the torques it predicts are the WLS's exactly as long as the fixed
 *    parameters leave every base parameter a free contributor (feasible_exact),
 *    otherwise beta is met in least squares. The central moments' positivity
 *    (positive-definite inertias, with the first moments' parallel-axis terms)
 *    is checked after (lindy_regr_unpack), not imposed: the minimum relative
 *    change leaves the non-identifiable parts at their nominal values.
 */
#ifndef LINDY_TOOLS_IDENT_LS_H
#define LINDY_TOOLS_IDENT_LS_H

#include <stdint.h>

#include "dyn/regressor.h"

_Static_assert(sizeof(lindy_real_t) == sizeof(double), "lindy-identify works in double precision");

/** Relative pivot of the numerical rank, on column-scaled regressors. */
#define IDENT_RCOND 1e-9

/** The structural base set of model m's layout l: the regressor stacked over nstates random
 *  states of the workspace (seeded). LINDY_OK or a core status. */
int ident_base_structural(const lindy_model_t *m, const lindy_regr_layout_t *l, int nstates, uint64_t seed,
                          lindy_regr_base_t *out);

/** The stacked data: rows = samples x nq, Y row-major (rows x np), tau and each row's motor. */
typedef struct {
    int rows, np, nq;
    double *y, *tau;
    int *motor;
} ident_stack_t;

typedef struct {
    int rank;                        /**< base parameters (the structural set's) */
    int rank_data;                   /**< numerical rank of the data's base columns */
    double cond;                     /**< 2-norm condition number of the weighted, column-scaled base regressor */
    double beta[LINDY_REGR_MAX_NP];  /**< base parameters in pivot order */
    double beta_sd[LINDY_REGR_MAX_NP];
    double cov[LINDY_REGR_MAX_NP * LINDY_REGR_MAX_NP]; /**< cov(beta), rank x rank, row stride LINDY_REGR_MAX_NP */
    double sigma[LINDY_NQ_MAX];      /**< OLS residual standard deviation per motor, Nm */
    double rms_resid[LINDY_NQ_MAX];  /**< WLS residual rms per motor, Nm */
} ident_fit_t;

/**
 * Steps 1-2. 0; -1 with err (errsz bytes) for a degenerate excitation (rank_data < rank;
 * fit->rank_data and fit->cond say how degenerate), too few rows or a non-finite entry.
 * cond is computed from the singular values of R (one-sided Jacobi).
 */
int ident_wls(const ident_stack_t *s, const lindy_regr_base_t *bs, ident_fit_t *fit, char *err, int errsz);

/** The numerical rank and the 2-norm condition number of s's base columns scaled to unit norm,
 *  unweighted (the torques are not used). 0, or -1 (no memory, a failed factorisation). */
int ident_condition(const ident_stack_t *s, const lindy_regr_base_t *bs, int *rank, double *cond);

typedef struct {
    double pi[LINDY_REGR_MAX_NP], pi_sd[LINDY_REGR_MAX_NP];
    double lb[LINDY_REGR_MAX_NP];   /**< lower bounds, -HUGE_VAL for none */
    int at_bound[LINDY_REGR_MAX_NP];
    int nbound;                     /**< parameters fixed at a bound */
    int exact;                      /**< 1: P pi = beta to rounding */
    double beta_err;                /**< max |P pi - beta| / max(|beta|, 1e-12) */
    int physical;                   /**< 1: lindy_regr_unpack accepts pi */
} ident_feasible_t;

/** Step 3 for model m (nominal pi_nom). 0, or -1 with err (arguments, a singular system). */
int ident_feasible(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
                   const ident_fit_t *fit, const double *pi_nom, ident_feasible_t *out, char *err, int errsz);

/**
 * Step 3 as a bounded maximum a posteriori estimate on pi itself: the rows of s weighted by
 * 1 / fit->sigma (step 2's), a Gaussian prior on each parameter about its nominal value with
 * standard deviation prior_frac[kind-group] of its scale (ident_par_scale), the bounds of step 3
 * by the same greedy active set, now in the data's own metric. The prior decides only what the
 * data leave undecided (the non-identifiable directions, and how far a weakly excited
 * combination moves); pi_sd is the posterior's. out->exact reports whether P pi = beta still
 * holds (it does not in general: the prior and the bounds both pull). 0, or -1 with err.
 */
int ident_map(const ident_stack_t *s, const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
              const ident_fit_t *fit, const double *pi_nom, double body_frac, double friction_frac, ident_feasible_t *out,
              char *err, int errsz);

/** Scale of parameter j in the relative norm of step 3. */
double ident_par_scale(const lindy_regr_layout_t *l, int j, double nominal);

#endif /* LINDY_TOOLS_IDENT_LS_H */
