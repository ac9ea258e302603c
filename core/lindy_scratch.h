/* Per-call scratch of the cycle's big stages, owned by the caller and shared.
 *
 * The observer and the CTC each need a full kinematic state and an LA work
 * area inside one call, and keep nothing in them between calls: every call
 * rewrites the state from its own inputs (lindy_kin_ikm, lindy_kin_state and
 * lindy_fkm start from the pose alone, and core/la reloads its work area on
 * each call). So one lindy_scratch_t can serve both, and any number of other
 * stages, as long as no two of them run at the same time (the cycle runs them
 * one after the other; two threads need two scratches). Nothing here
 * allocates.
 */
#ifndef LINDY_SCRATCH_H
#define LINDY_SCRATCH_H

#include "kin/kin.h"
#include "la/la.h"

typedef struct {
    lindy_kin_t kin;       /**< kinematic state of the running call; undefined between calls */
    lindy_la_work_t work;  /**< LA work area of the running call; undefined between calls */
} lindy_scratch_t;

#endif /* LINDY_SCRATCH_H */
