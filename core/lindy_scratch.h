/* Per-call scratch of the cycle's big stages, owned by the caller and shared.
 *
 * The observer and the CTC each need a full kinematic state, an LA work area
 * and working arrays of their own inside one call, and keep nothing in them
 * between calls: every call rewrites what it reads from its own inputs
 * (lindy_kin_ikm, lindy_kin_state and lindy_fkm start from the pose alone,
 * core/la reloads its work area on each call, and the stages' own arrays are
 * filled before use, observer_work.h and ctc_work.h). So one lindy_scratch_t
 * can serve both, and any number of other stages, as long as no two of them
 * run at the same time (the cycle runs them one after the other; two threads
 * need two scratches). Nothing here allocates.
 */
#ifndef LINDY_SCRATCH_H
#define LINDY_SCRATCH_H

#include "ctrl/ctc_work.h"
#include "dyn/idm.h"
#include "dyn/payload_est.h"
#include "kin/kin.h"
#include "la/la.h"
#include "vision/edge_fit.h"
#include "vision/observer_work.h"
#include "vision/vvs_se3.h"

typedef struct {
    lindy_kin_t kin;       /**< kinematic state of the running call; undefined between calls */
    lindy_la_work_t work;  /**< LA work area of the running call; undefined between calls */
    /** Working arrays of the running stage; undefined between calls. The stages may overlay
     * each other because they run one after the other and every call writes its part before
     * reading it, so none of them needs what another left here. */
    union {
        lindy_edge_result_t fit; /**< the cycle's edge fit, read by the observer's push before its update */
        lindy_obs_work_t obs;
        lindy_ctc_work_t ctc;
#if LINDY_WITH_FREE_ROTATION
        struct {
            lindy_edge_result_t fit;                    /**< the frame being fitted */
            lindy_edge_result_t fits[LINDY_MAX_LEGS];   /**< the cycle's fits by leg, for the VVS step */
            lindy_vvs_se3_work_t vvs;
        } se3;                                          /**< a free rotation's observer (cycle_se3.h) */
        lindy_idm_t se3_idm;                            /**< a free rotation's law, after the observer */
#endif
#if LINDY_PAYLOAD_EST
        lindy_regr_t regr; /**< the CTC's payload torque, once its IDM's torques are out */
        struct {
            lindy_idm_t idm;   /**< the nominal IDM at the measured state */
            lindy_regr_t regr; /**< the payload's columns there */
        } pest;                /**< the cycle's payload estimate stage (cycle/cycle_payload.h) */
#endif
    } stage;
} lindy_scratch_t;

#endif /* LINDY_SCRATCH_H */
