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
    lindy_real_t dref[3][LINDY_CTC_NDIR_MAX]; /**< X*, X*-dot, X*-ddot */
    lindy_real_t dcur[3][LINDY_CTC_NDIR_MAX]; /**< X, X-dot, M_X-dot X-dot */
    lindy_real_t u[LINDY_CTC_NDIR_MAX];       /**< direction accelerations of BS and ES */
    /* The edge spaces serve the ES law, which is done before the IDM starts: the two share memory. */
    union {
        struct {
            lindy_ctc_edge_ref_t ref; /**< what the law needs of the reference's edges */
            lindy_ctc_edges_t cur;    /**< the reference's edge space, then the current one */
        } edges;
        lindy_idm_t idm;
    } phase;
} lindy_ctc_work_t;

#endif /* LINDY_CTC_WORK_H */
