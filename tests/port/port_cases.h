/* The golden-vector cases, one source for the host reference and the target:
 * each case runs the core on the inputs of port_inputs.h and reports every
 * result through port_emit(), which the host writes out as the expected
 * values and the target compares with them. */
#ifndef LINDY_PORT_CASES_H
#define LINDY_PORT_CASES_H

#include "lindy_types.h"
#include "port_fw.h"

typedef enum {
    PORT_CASE_IKM,
    PORT_CASE_FKM,
    PORT_CASE_DKM,
    PORT_CASE_IDM,
    PORT_CASE_EDGE,
    PORT_CASE_VVS,
    PORT_CASE_CTC,
    PORT_CASE_CYCLE,
    PORT_NCASES
} port_case_t;

/** Cases that involve only correctly rounded operations (+ - * / sqrt): bit-identical in double. */
#define PORT_CASE_EXACT(c) ((c) == PORT_CASE_EDGE)

/**
 * Reports one result vector of case c; status-like integers are passed as
 * reals. Provided by the host generator and by the target checker, which
 * judge it by its relative error in the infinity norm on the scale
 * max(max_i |r_i|, unit) of the reference r: unit is the scale of a quantity
 * that can be near zero, where rounding differences are small against the
 * quantity but not against its value (a velocity at rest, a prediction
 * error of a fraction of a pixel), and 0 elsewhere.
 */
void port_emit_scaled(int c, const lindy_real_t *v, int n, double unit);

/** A vector judged on its own scale. */
static inline void port_emit(int c, const lindy_real_t *v, int n) { port_emit_scaled(c, v, n, 0); }

/** Called just before and after each lindy_cycle_step() of the cycle case (the target counts
 *  instructions and stack between them). */
void port_cycle_begin(void);
void port_cycle_end(void);

/**
 * Runs every case on fw, set up afresh per case by port_fw_init() with the
 * options of the lockstep run (port_lockstep.h):
 *   ikm, fkm, dkm, idm  the kinematic and dynamic models on port_in_poses
 *   edge_fit            each recorded frame against its request's prediction
 *   vvs                 the observer on those frames alone (no encoder rows)
 *   ctc                 the law on the true states, off by a fixed error
 *   cycle               lindy_cycle_step over the whole lockstep run, booted
 *                       at t = 0: INIT, READY, then RUN (port_lockstep.h)
 * Returns the number of cases run, or -1 when the set-up fails.
 */
int port_run_cases(port_fw_t *fw);

#endif
