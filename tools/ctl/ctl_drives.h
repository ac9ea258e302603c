/* The controller's drives: the CAN transport (hal/can.h) under the CiA 402
 * master (hal/canopen/co_master.h). This file only moves frames between the
 * two and waits on the bus; the protocol is the master's.
 *
 * Time. The master is given the controller's cycle time. In lockstep that is
 * the plant's simulated time after NMT start (2 ms per SYNC, the period the
 * SYNC starts), and wall time before it, when the plant stands still and
 * only the set-up timeouts need a clock; the heartbeats the drives produce
 * in simulated time then meet a consumer that counts in the same time.
 */
#ifndef LINDY_TOOLS_CTL_DRIVES_H
#define LINDY_TOOLS_CTL_DRIVES_H

#include <stddef.h>

#include "can.h"
#include "canopen/co_master.h"
#include "robot/robot_params.h"

/* The RPDO event timer (0x1400:05) written into every drive: four cycles without a command and
 * a drive stops itself, so a dead master or bus ends torque-free within about 10 ms. */
#define LINDY_CTL_RPDO_TIMEOUT_MS 8
/* TPDO1 missed on this many SYNCs in a row is a dead drive or bus (the master's stale_limit):
 * 8 ms, the silence after which the drives take the master for dead. Meanwhile the encoders
 * are carried forward with their last rate (tools/ctl/ctl_cycle.c), about 80 um of pose per
 * period at 4 G, and the observer runs on the images alone. */
#define LINDY_CTL_STALE_LIMIT 4
/* SYNCs of the whole cycle (TPDOs, frames, observer, telemetry) with every power stage off
 * before the drives are switched on: 0.2 s in which first touches, socket buffers and the
 * observer's convergence happen while nothing produces torque. */
#define LINDY_CTL_WARMUP_SYNCS 100

typedef struct {
    lindy_can_t *can;
    lindy_co_master_t m;
    long tx_failed, rx_failed;
    char info[256];
} lindy_ctl_drives_t;

/** Opens the bus and sets up the master for the robot's motors (node ids 1..n). 0 or -1 with err. */
/** The master's options lindy-ctl runs with for robot p: one node a leg, ids 1.., the drives'
 *  gear and encoder, the RPDO timer, the stale limit and the warm-up (LINDY_CTL_*). The rest
 *  are the module's defaults, among them its heartbeat (master_id 127, master_hb_ms 100, the
 *  drives' watch hb_consumer_ms 150) and the abort connection option it writes (abort_option
 *  1, fault): a controller killed mid-run leaves drives that stop on the RPDO timer (9 ms) or,
 *  without SYNCs and RPDOs in a state that has no timer, on the heartbeat (150 ms), and a
 *  controller started again brings them back through its boot. */
void lindy_ctl_drives_master_opts(const lindy_robot_params_t *p, lindy_co_master_opts_t *o);

int lindy_ctl_drives_open(lindy_ctl_drives_t *d, const char *bus, const lindy_robot_params_t *p, char *err,
                          size_t errsz);

/** Sends every frame the master has queued. Returns the number sent. */
int lindy_ctl_drives_flush(lindy_ctl_drives_t *d);

/**
 * Receives frames into the master at master time now_us until the open
 * cycle has every frame of `what` (LINDY_CO_RX_*; 0: until the timeout only)
 * or timeout_ms of wall time passed. Returns 1 complete, 0 timed out.
 */
int lindy_ctl_drives_receive(lindy_ctl_drives_t *d, int64_t now_us, unsigned what, double timeout_ms);

void lindy_ctl_drives_close(lindy_ctl_drives_t *d);

#endif
