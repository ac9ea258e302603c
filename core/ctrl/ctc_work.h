/* The CTC's working arrays of one step (ctc.h). They live in the caller's
 * lindy_scratch_t, not in lindy_ctc_t: every step writes each of them from its
 * own inputs before reading it, and nothing reads them once the step has
 * returned (its results go to lindy_ctc_out_t). */
#ifndef LINDY_CTC_WORK_H
#define LINDY_CTC_WORK_H

#include "../dyn/idm.h"
#include "ctc_dirs.h"
#include "ctc_edge.h"

typedef struct {
    lindy_real_t xdd0[LINDY_CTC_NDIR_MAX]; /**< BS, ES: M_X-dot X-dot, the current directions at zero pose acceleration */
    lindy_real_t u[LINDY_CTC_NDIR_MAX];    /**< BS, ES: the direction accelerations commanded */
    /* Each law's own arrays, all done with before the IDM starts: they share memory. */
    union {
        struct {
            lindy_real_t ref[3][LINDY_CTC_NDIR_MAX]; /**< X*, X*-dot, X*-ddot */
            lindy_real_t cur[2][LINDY_CTC_NDIR_MAX]; /**< X, X-dot */
        } dirs;                                      /**< BS */
        struct {
            lindy_ctc_edge_ref_t ref; /**< what the law needs of the reference's edges */
            lindy_ctc_edges_t cur;    /**< the reference's edge space, then the current one */
        } edges;                      /**< ES */
        lindy_idm_t idm;
    } phase;
} lindy_ctc_work_t;

#endif /* LINDY_CTC_WORK_H */
