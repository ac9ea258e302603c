/* What the stages of cycle.c share with those of a free rotation
 * (cycle_se3.c): the frame fit with its gate, the supervisor's step, the
 * placeholder window and the run plan (cycle_plan.c), so that both kinds of
 * robot see the same camera, the same supervision and the same plan. */
#ifndef LINDY_CYCLE_INT_H
#define LINDY_CYCLE_INT_H

#include <math.h>

#include "cycle.h"

/** 1 when any of v[0..n) is not finite. */
static inline int lindy_cycle_nonfinite(const lindy_real_t *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 1;
    return 0;
}

/** Stage 1 for frame f: its contours against the prediction its request was made with, gated
 *  (cycle.h), counted in c and out; the prediction, or NULL when there is nothing to fit. */
const lindy_roipred_t *lindy_cycle_fit_frame(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                                             int f, lindy_cycle_out_t *out, lindy_edge_result_t *fit);

/** Stage 4: the supervisor's step on the state the law takes (pose [E, angle]), whether any of it
 *  is not finite, and, while tracking, its errors. */
lindy_sm_action_t lindy_cycle_supervise(lindy_cycle_t *c, const lindy_cycle_in_t *in, int camera_ok,
                                        const lindy_real_t pose[4], int nonfinite, int tracking, lindy_real_t err_m,
                                        lindy_real_t err_rad);

/** The run plan after the supervisor's step (cycle_plan.c): READY starts the approach, whose length
 *  follows from the distance to the start pose; the settle, the trajectory (never cut) and the hold
 *  follow. */
void lindy_cycle_plan(const lindy_cycle_model_t *m, lindy_cycle_t *c, int64_t t);

/** The approach's cosine blend at t_us of READY (cycle.c): its fraction cb from the READY pose to
 *  the start, and cb's first and second time derivatives. */
void lindy_cycle_blend(const lindy_cycle_t *c, int64_t t_us, double *cb, double *cd, double *cdd);

/** The window sent when none is inside the sensor and free: at the sensor's centre, not fitted. */
void lindy_cycle_placeholder(const lindy_cycle_model_t *m, lindy_roipred_t *pr);

#if LINDY_WITH_FREE_ROTATION
/** lindy_cycle_init for a free rotation; LINDY_ERR_ARG for what cycle_se3.h leaves out. */
int lindy_cycle_se3_init(const lindy_cycle_model_t *m, lindy_cycle_t *c);
/** Stages 1 to 5 (cycle_se3.h); out->tau the law's, before the NaN guard. */
void lindy_cycle_se3_stages(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                            lindy_cycle_out_t *out);
/** Stage 7: the pistons' windows of cycle k + 2. */
void lindy_cycle_se3_roi(const lindy_cycle_model_t *m, lindy_cycle_t *c, const lindy_cycle_in_t *in,
                         lindy_cycle_out_t *out);
/** After the run plan: the approach's start once READY has begun. */
void lindy_cycle_se3_planned(lindy_cycle_t *c, int64_t t_us);
#endif

#endif /* LINDY_CYCLE_INT_H */
