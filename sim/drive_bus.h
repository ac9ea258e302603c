/* The plant's CAN side: the emulated CiA 402 drives (sim/drive/drive402.h)
 * of one parameter set on a lindy_can bus (hal/can.h).
 *
 * Node ids are 1..nleg, one drive per actuated joint. Frames are adapted
 * lindy_can_frame_t <-> lindy_co_frame_t; CANopen uses base-format data
 * frames only, so extended, RTR and error frames are counted and dropped.
 *
 * Call pattern, once per control period k at plant time t_k:
 *   lindy_drive_bus_tick(t_k, q, qd)     timers (heartbeat) due at t_k
 *   lindy_drive_bus_poll(t_k, q, qd)     until it returns 1 (lockstep) or
 *                                        once (realtime)
 *   torque(i, t) for t in [t_k, t_k + period)
 * poll() hands every received frame to every drive and runs their process()
 * right away, so SDO and NMT are answered without a SYNC; it stops after a
 * SYNC, whose TPDOs therefore carry the state q, qd given to that call.
 *
 * Bus load: the bits of every frame seen or sent (actual stuffing, plus the
 * intermission) from one SYNC up to the next make one cycle; its duration
 * at the bit rate over the nominal period is the cycle's load. Counting in
 * plant time rather than wall-clock arrival keeps the figure deterministic
 * in lockstep. Frame timing: every frame occupies the bus for its
 * transmission time from when the bus is free, in the order the plant sees
 * them, and the drives act on a received frame when it has fully arrived.
 *
 * Filter (fault injection, sim/faults.h): an optional hook sees every frame
 * the plant is about to hand to its drives (after reception) and every frame
 * its drives are about to send, and may drop it, as a fault on the plant's
 * side of the wire would. A dropped frame reaches no drive (or no other node),
 * is counted in rx_filtered / tx_filtered and not in the bus load. A dropped
 * SYNC still ends poll() with 1: in lockstep the SYNC is also the
 * simulation's clock, and the plant's time goes on while its drives hear
 * nothing, as it does on a cut cable.
 *
 * Editor (fault injection): an optional hook sees every frame a drive has
 * built, before the filter, and may change its data in place (not its COB-ID
 * or dlc), as a fault inside the drive (a misreading encoder) would: the
 * drive's own objects are untouched, the changed frame is what the filter,
 * the bus load and the master see.
 *
 * Allocation happens in lindy_drive_bus_init() only (the bus handle).
 */
#ifndef LINDY_SIM_DRIVE_BUS_H
#define LINDY_SIM_DRIVE_BUS_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "can.h"
#include "drive/drive402.h"
#include "robot/robot_params.h"

#define LINDY_DRIVE_BUS_MAX LINDY_MAX_LEGS
/** Frames one poll() takes at most before returning, so that a flood cannot
 *  keep the plant from stepping. */
#define LINDY_DRIVE_BUS_POLL_MAX 256

typedef struct {
    uint64_t rx;            /**< frames received and handed to the drives */
    uint64_t rx_dropped;    /**< extended, RTR and error frames */
    uint64_t rx_errors;     /**< receive failures */
    uint64_t tx;            /**< frames sent */
    uint64_t tx_failed;     /**< sends the driver refused */
    uint64_t syncs;         /**< SYNC frames handled */
    uint64_t rx_filtered;   /**< received frames the filter dropped */
    uint64_t tx_filtered;   /**< frames to send the filter dropped */
} lindy_drive_bus_stats_t;

/** Direction of a frame given to the filter. */
typedef enum { LINDY_DRIVE_BUS_RX = 0, LINDY_DRIVE_BUS_TX = 1 } lindy_drive_bus_dir_t;

/** Decides whether frame f, received (RX) or to be sent (TX) at plant time
 *  now_us, crosses the plant's side of the bus: 1 pass, 0 drop. */
typedef int (*lindy_drive_bus_filter_fn)(void *user, lindy_drive_bus_dir_t dir, const lindy_co_frame_t *f,
                                         int64_t now_us);

/** Edits frame f that drive drv sends at plant time now_us, in place. */
typedef void (*lindy_drive_bus_edit_fn)(void *user, const lindy_drive402_t *drv, lindy_co_frame_t *f, int64_t now_us);

typedef struct {
    lindy_can_t *can;
    lindy_drive402_t drv[LINDY_DRIVE_BUS_MAX];
    int n;
    int32_t bitrate_bps;
    int64_t period_us;
    int64_t cycle_bits;     /**< bits since the last SYNC */
    int64_t bus_free_us;    /**< plant time at which the bus is idle again */
    int64_t last_sync_us;   /**< when the last SYNC had fully arrived */
    int cycles;             /**< complete cycles seen */
    double load_last, load_max;
    lindy_drive_bus_filter_fn filter; /**< NULL: every frame passes */
    void *filter_user;
    lindy_drive_bus_edit_fn edit;     /**< NULL: frames go as the drives built them */
    void *edit_user;
    lindy_drive_bus_stats_t st;
} lindy_drive_bus_t;

/** Opens the bus (spec as lindy_can_open()) and sets up one drive per leg of p
 *  with cfg (NULL: defaults). period_us is the nominal SYNC period of the
 *  load figure. Returns 0, or -1 with a message in err. */
int lindy_drive_bus_init(lindy_drive_bus_t *db, const lindy_robot_params_t *p, const char *spec,
                         const lindy_drive402_cfg_t *cfg, int64_t period_us, char *err, size_t errsz);

/** Installs the frame filter (NULL removes it). */
void lindy_drive_bus_set_filter(lindy_drive_bus_t *db, lindy_drive_bus_filter_fn fn, void *user);

/** Installs the frame editor (NULL removes it). */
void lindy_drive_bus_set_editor(lindy_drive_bus_t *db, lindy_drive_bus_edit_fn fn, void *user);

/** Closes the bus; safe on a zeroed or closed struct. */
void lindy_drive_bus_close(lindy_drive_bus_t *db);

/** Runs every drive's timers at now_us and sends what they produce.
 *  q, qd: joint state, n values. Returns 0 or -1 on a NULL argument. */
int lindy_drive_bus_tick(lindy_drive_bus_t *db, int64_t now_us, const double *q, const double *qd);

/** Takes the pending frames without blocking, up to and including the first
 *  SYNC. Returns 1 when a SYNC was handled (or dropped by the filter), 0
 *  when the bus ran dry, -1 on a NULL argument. */
int lindy_drive_bus_poll(lindy_drive_bus_t *db, int64_t now_us, const double *q, const double *qd);

/** Joint torque drive i applies at now_us, Nm (0 for a bad index). */
double lindy_drive_bus_torque(const lindy_drive_bus_t *db, int i, int64_t now_us);

/** Plant time at which the last SYNC had crossed the wire: frames reach the
 *  drives after their transmission time, counted from when the bus is free. */
int64_t lindy_drive_bus_sync_us(const lindy_drive_bus_t *db);

/** Load of the last complete cycle, 0..1 (0 before the second SYNC). */
double lindy_drive_bus_load(const lindy_drive_bus_t *db);

/** The bus descriptor, for poll(2); -1 when closed. */
int lindy_drive_bus_fd(const lindy_drive_bus_t *db);

/** The plant's record of its CAN side: one line for what the CAN layer
 *  refused (malformed datagrams, the kernel's overflow drops, error frames)
 *  and one per drive with its state and every frame it refused, by reason
 *  (drive402.h). */
void lindy_drive_bus_print(const lindy_drive_bus_t *db, FILE *out);

#endif
