/* Internal interface between the parts of the CiA 402 master: co_master.c
 * (options, frames out, cycle data, events), co_master_rx.c (the receive
 * path) and co_master_seq.c (the boot, DS402 and shutdown sequencing, the
 * heartbeat consumer). Not for callers of the master: use co_master.h.
 */
#ifndef LINDY_CO_MASTER_SEQ_H
#define LINDY_CO_MASTER_SEQ_H

#include "canopen/co_master.h"

//---------------------------------- provided by co_master.c --------------------

/** 1 in the phases that run SYNCs and PDOs (enable, run, shutdown). */
int lindy_co_master_cyclic(const lindy_co_master_t *m);

/** Takes now_us as the master's time, or counts time_errors and returns
 *  ERR_TIME when it is earlier than the last one. */
int lindy_co_master_take_time(lindy_co_master_t *m, int64_t now_us);

/** Queues one frame; counts it, or counts tx_overflow and returns ERR_FULL. */
int lindy_co_master_push(lindy_co_master_t *m, const lindy_co_frame_t *f);

/** Queues an NMT command to all nodes. */
int lindy_co_master_push_nmt(lindy_co_master_t *m, uint8_t cmd);

/** Starts the master's heartbeat (at NMT start): the first one now. */
void lindy_co_master_heartbeat_start(lindy_co_master_t *m);

/** Queues the master's heartbeat when it is due at m->now_us. */
void lindy_co_master_heartbeat_due(lindy_co_master_t *m);

/** Raises a fault of node i at m->now_us: latches it and records the event.
 *  A runtime kind already latched for the node is not raised again. */
void lindy_co_master_raise(lindy_co_master_t *m, int i, lindy_co_fault_kind_t kind, uint32_t code, uint16_t od_index,
                           uint8_t od_sub, lindy_co_step_t step);

//---------------------------------- provided by co_master_seq.c ----------------

/** Queues the first NMT reset of a boot (the node data is already cleared). */
void lindy_co_master_seq_start(lindy_co_master_t *m);

/** Boot steps due at m->now_us and the heartbeat consumer. */
void lindy_co_master_seq_process(lindy_co_master_t *m);

/** The DS402 sequencing of one closed cycle (enable, run, shutdown). */
void lindy_co_master_seq_cycle(lindy_co_master_t *m);

/** Enters the shutdown (or makes a running one more abrupt). */
void lindy_co_master_seq_shutdown(lindy_co_master_t *m, lindy_co_shutdown_t mode);

#endif /* LINDY_CO_MASTER_SEQ_H */
