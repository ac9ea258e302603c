/* lindy-run's record of the CAN bus: every frame of the run, for
 * DIR/run.lcmlog (channel LINDY_CAN_FRAME, hal/lcmtypes/canbus_frame_t.lcm) and
 * DIR/can.log (candump -L notation).
 *
 * The tap is one more node on the run's bus (hal/can.h), opened before the
 * processes start and closed after both have ended: a listener that never
 * sends. Every node of a CAN bus hears every other node's frames, on
 * SocketCAN and on the loopback bus alike, so the tap hears exactly what the
 * controller and the drives hear, with no change to either process and none
 * to the bus traffic (the processes cannot tell it is there). A thread of its
 * own takes the frames, so that the LCM recording and the supervision never
 * delay it; the socket's kernel buffer (LINDY_CAN_RCVBUF_BYTES, about 5000
 * frames) covers what a pause of the thread would queue.
 *
 * Each frame gets a time on the run's time line (the sim us of the other
 * messages): the cycle of the newest SYNC heard before it (SYNC k is cycle k,
 * k * 2 ms; before the first SYNC, the boot, 0); in real time plus the wall
 * time since that SYNC, below one period. It keeps the kernel's receive time
 * as wall clock too.
 *
 * Nothing is lost silently: the kernel's drops on the tap's socket
 * (SO_RXQ_OVFL), datagrams that are no valid frame, frames beyond the bound
 * (a flood on the group) or without memory are counted; after the run the
 * counts are compared with what the plant says its drives sent and received
 * (its summary in DIR/plant.log) and the difference is reported as lost.
 * Frames are checked by the driver (lindy_can_frame_check()) before they are
 * kept.
 *
 * On request (lindy-run --can-to-lcm) the tap also publishes each frame it
 * keeps on the run's LCM group as LINDY_CAN_FRAME, the message the log
 * holds, so that lcm-spy shows the bus live; it uses an LCM instance of its
 * own (a link is used from one thread), and a publish that fails is
 * counted. */
#ifndef LINDY_TOOLS_RUN_CANLOG_H
#define LINDY_TOOLS_RUN_CANLOG_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>

#include "can.h"
#include "lcm_link.h"
#include "lindy_canbus_frame_t.h"

/** Who sent a frame, from its COB-ID (CiA 301 pre-defined connection set): canbus_frame_t.origin. */
enum { LINDY_RUN_CAN_ORIGIN_UNKNOWN = 0, LINDY_RUN_CAN_ORIGIN_MASTER = 1, LINDY_RUN_CAN_ORIGIN_DRIVE = 2 };

/** One frame as kept (the bus's frame and the two times). */
typedef struct {
    int64_t t_us;        /**< on the run's time line */
    int64_t rx_utime;    /**< kernel receive time, us since the epoch */
    uint32_t id;         /**< with the LINDY_CAN_*_FLAG bits */
    uint8_t dlc;
    uint8_t data[8];     /**< bytes past dlc 0 */
} lindy_run_can_rec_t;

typedef struct {
    lindy_can_t *bus;
    int realtime;
    pthread_t thread;
    int started;
    atomic_int stop;
    lindy_run_can_rec_t *f;              /**< in the order heard */
    long n, cap, max;
    long syncs;                          /**< SYNCs heard */
    int64_t sync_t_us, sync_rx_us;       /**< the newest SYNC's cycle time and its monotonic receive time */
    int64_t mono_to_epoch_us;            /**< CLOCK_REALTIME - CLOCK_MONOTONIC at open */
    long beyond, no_memory, rx_errors;   /**< not kept: over max, no memory; receive failures */
    long from_master, from_drives, from_unknown;
    lindy_lcm_link_t *pub;               /**< the LCM link frames are published on, NULL: none */
    long published, publish_errors;      /**< published: -1 when not asked to */
    lindy_can_stats_t st;                /**< the tap's driver counters, read when it stops */
    /* the plant's own counts (DIR/plant.log), -1 when it gave none */
    long long plant_tx, plant_rx;
    long lost;                           /**< kernel drops + frames the plant counts that the tap did not hear */
    char ifname[LINDY_CAN_NAME_MAX], name[LINDY_CAN_NAME_MAX];
} lindy_run_canlog_t;

/** Opens the tap on bus (a resolved spec: socketcan:IF or loopback:GROUP:PORT), keeping at most
 *  max_frames; realtime: the run's mode. 0, or -1 with the reason in err. */
int lindy_run_canlog_open(lindy_run_canlog_t *c, const char *bus, long max_frames, int realtime, char *err, size_t errsz);

/** Before the start: publish each frame kept on lcm_url too (LINDY_CAN_FRAME). 0, or -1 with
 *  the reason in err. */
int lindy_run_canlog_publish(lindy_run_canlog_t *c, const char *lcm_url, char *err, size_t errsz);

/** Starts the thread that takes the frames. 0 or -1. */
int lindy_run_canlog_start(lindy_run_canlog_t *c);

/** After both processes have ended: stops the thread, takes what is still queued, reads the
 *  driver's counters and closes the bus. */
void lindy_run_canlog_stop(lindy_run_canlog_t *c);

/** Compares with the plant's own counts in plant_log (its "  CAN NAME: rx N, tx M" line) and
 *  sets plant_tx, plant_rx and lost. */
void lindy_run_canlog_compare(lindy_run_canlog_t *c, const char *plant_log);

/** The check of a recorded frame read back (lindy-replay's log reader): its seq the one expected,
 *  its time within 0..t_max_us, flags, id, dlc and origin as the recorder writes them (the data
 *  past dlc zero). A reason, or LINDY_LCM_REJ_NONE. */
lindy_lcm_reject_t lindy_run_check_can_frame(const lindy_canbus_frame_t *m, int64_t seq, int64_t t_max_us);

/** The origin of a frame by its COB-ID (LINDY_RUN_CAN_ORIGIN_*). */
int lindy_run_can_origin(uint32_t id);

/** Frame i as the LCM message (seq i, the wall time in us since the epoch). */
void lindy_run_canlog_msg(const lindy_run_canlog_t *c, long i, lindy_canbus_frame_t *m);

/** DIR/can.log: every frame in candump -L notation, "(SEC.USEC) IFACE ID#DATA", the time the
 *  frame's on the run's time line plus epoch_us. 0, or -1 with the reason on stderr. */
int lindy_run_canlog_write(const lindy_run_canlog_t *c, const char *path, int64_t epoch_us);

/** metrics.json's "can_log" object (no key, no trailing comma) into buf. */
void lindy_run_canlog_json(const lindy_run_canlog_t *c, char *buf, size_t bufsz);

void lindy_run_canlog_free(lindy_run_canlog_t *c);

#endif
