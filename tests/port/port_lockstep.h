/* The lockstep run of the golden vectors: the options gen_inputs.c records
 * it with and port_cases.c replays it with, so that the two cannot differ.
 *
 * The drives are booted at t = 0 and report operation enabled from cycle
 * PORT_ENABLE_CYCLE; the observer starts at cycle 0 from the encoders, the
 * supervisor goes to READY once the drives are enabled, and RUN begins after
 * a 10 ms approach and 10 ms of settling, so that most recorded cycles run
 * every stage: edge fit, observer, reference, supervision, law, NaN guard
 * and ROI prediction. The trajectory is the thesis circle of
 * scenarios/circle-2mps.ini (port_fw_defaults). */
#ifndef LINDY_PORT_LOCKSTEP_H
#define LINDY_PORT_LOCKSTEP_H

#include "port_fw.h"

#define PORT_ENABLE_CYCLE 2 /**< first cycle with the drives enabled */

/** port_fw_defaults() with the short approach and settling of the recorded run. */
static inline void port_lockstep_opts(port_fw_opts_t *o)
{
    port_fw_defaults(o);
    o->approach_min_s = (lindy_real_t)0.01;
    o->settle_s = (lindy_real_t)0.01;
}

#endif
