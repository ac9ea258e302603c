/* The plant's fault injection: the [fault.N] sections of the scenario
 * (sim/fault_spec.h, DESIGN §5), applied where each fault lives: on the
 * emulated drives, on the plant's side of the CAN bus, and on the emulated
 * camera's link.
 *
 * Time. Every fault is timed in plant (simulated) time from the plant's
 * start. A window is [at_s, at_s + duration_s), half-open so that a window of
 * d seconds holds exactly d / 2 ms control periods; duration_s = 0 leaves it
 * open to the end of the run.
 *
 * Randomness is counter-based and seeded ([scenario] seed): every draw is
 * lindy_faults_hash(seed, N, period, index) with N the section number, so a
 * frame's fate depends on what the frame is, not on how many draws came
 * before it, and a lockstep run is repeated bit for bit. rand() is never used.
 *
 * Kinds:
 *   drive_fault      at the first period start at or after at_s, drive
 *                    `target` (0: every drive) gets the internal fault
 *                    LINDY_DRIVE402_ERR_OVERCURRENT (0x2310):
 *                    lindy_drive402_inject_fault(), which sends the EMCY and
 *                    runs the DS402 fault reaction; the drive stays in Fault
 *                    until the master's fault reset. Counted: drives faulted,
 *                    and refused (already in Fault).
 *   can_drop         in the window, each PDO frame of node `target` (0: every
 *                    node) that the plant receives (RPDOs) or sends (TPDOs)
 *                    is dropped with probability `rate`, independently of
 *                    every other frame; the draw's index is the frame's
 *                    COB-ID plus its direction plus its rank among the
 *                    frames of that COB-ID and direction in the period
 *                    (0 for the first, which keeps the index it had before
 *                    ranks were counted), and its period the 2 ms period it
 *                    crosses in. The rank makes a repeated frame (the
 *                    master's second RPDO after a reported loss) a frame of
 *                    its own, as it is on the wire, rather than the first
 *                    one's twin. Counted: PDOs seen in the window, dropped
 *                    received, dropped sent.
 *   bus_silence      in the window, every frame both ways is dropped: the
 *                    drives see no SYNC, no RPDO, no NMT or SDO, and nothing
 *                    of theirs leaves the plant; their RPDO timeout
 *                    (drive402.h) takes the torque off as on a cut cable.
 *                    The SYNC still paces a lockstep plant (drive_bus.h).
 *                    Counted: dropped received, dropped sent.
 *   camera_blackout  frames whose publish time falls in the window are not
 *                    sent: their requests were taken and exposed, nothing
 *                    comes back. Counted: frames withheld.
 *   occlusion        image frames whose exposure overlaps the window and
 *                    whose window shows a rod of leg `target` (0: every
 *                    frame) are rendered as if an opaque body covered the
 *                    window: every pixel at the silhouette level, so no edge
 *                    is found (camera_link.h occluder). Counted: frames
 *                    covered.
 *   frame_corrupt    each frame published in the window is, with probability
 *                    `rate` (draw index: the frame's seq), corrupted on the
 *                    wire so that the controller's camera driver rejects it
 *                    as malformed (hal/camera/roi_camera.h); the corruption
 *                    rotates between three by a second draw:
 *                      LINDY_FAULT_CORRUPT_WIDTH     w = 0 (a lost length field)
 *                      LINDY_FAULT_CORRUPT_EXPOSURE  exposure end 1 us before its start
 *                      LINDY_FAULT_CORRUPT_HEIGHT    h with bit 8 flipped (> 128)
 *                    Counted: frames seen in the window, frames corrupted.
 *   nan_torque       the fault-injection line to the controller (rig_io_t
 *                    nan_mask, lindy_faults_nan_mask()): the controller's law
 *                    output of the target motor (0: all) becomes NaN before its
 *                    NaN guard; duration_s = 0 is one period.
 * When several faults act on one frame, the first in file order that drops
 * or withholds it is the one that counts it.
 *
 * Memory: the struct is the whole state (including one frame of scratch for
 * a corrupted copy); nothing allocates.
 */
#ifndef LINDY_SIM_FAULTS_H
#define LINDY_SIM_FAULTS_H

#include <stdint.h>
#include <stdio.h>

#include "camera_link.h"
#include "drive/drive402.h"
#include "drive_bus.h"
#include "fault_spec.h"
#include "lindy_roi_frame_t.h"

typedef enum {
    LINDY_FAULT_CORRUPT_WIDTH = 0,
    LINDY_FAULT_CORRUPT_EXPOSURE,
    LINDY_FAULT_CORRUPT_HEIGHT,
    LINDY_FAULT_CORRUPT_NMODES
} lindy_fault_corrupt_t;

/** Counters of one fault; which ones a kind uses is listed above. */
typedef struct {
    uint64_t fired;       /**< drive_fault: drives put into Fault */
    uint64_t refused;     /**< drive_fault: drives already in Fault */
    uint64_t seen;        /**< can_drop: PDOs in the window; frame_corrupt: frames in the window */
    uint64_t rx_dropped;  /**< can_drop, bus_silence */
    uint64_t tx_dropped;  /**< can_drop, bus_silence */
    uint64_t withheld;    /**< camera_blackout */
    uint64_t occluded;    /**< occlusion */
    uint64_t corrupted;   /**< frame_corrupt */
    uint64_t by_mode[LINDY_FAULT_CORRUPT_NMODES]; /**< frame_corrupt */
} lindy_fault_counters_t;

typedef struct {
    int n;
    lindy_fault_spec_t spec[LINDY_FAULT_MAX];
    int64_t at_us[LINDY_FAULT_MAX], end_us[LINDY_FAULT_MAX]; /**< window; end INT64_MAX when open */
    int done[LINDY_FAULT_MAX];                                /**< drive_fault: applied */
    int64_t fired_us[LINDY_FAULT_MAX];                        /**< drive_fault: when, -1 before */
    lindy_fault_counters_t cnt[LINDY_FAULT_MAX];
    uint64_t seed;
    int64_t period_us;
    int64_t rank_period;       /**< can_drop: the period rank[] counts in */
    uint8_t rank[2][LINDY_CO_COB_ID_MAX + 1]; /**< can_drop: frames seen per direction and COB-ID */
    lindy_roi_frame_t scratch; /**< the corrupted copy of a frame */
} lindy_faults_t;

/**
 * Takes the n faults of spec (each valid by lindy_fault_check()), the seed
 * of the draws and the control period (> 0) that numbers the draws' periods.
 * Returns 0, or -1 on a NULL table with n > 0, n outside 0..LINDY_FAULT_MAX,
 * period_us <= 0 or a spec that fails lindy_fault_check().
 */
int lindy_faults_init(lindy_faults_t *f, const lindy_fault_spec_t *spec, int n, uint64_t seed, int64_t period_us);

/** Whether fault i's window holds t_us (drive_fault: t_us >= at). */
int lindy_faults_active(const lindy_faults_t *f, int i, int64_t t_us);

/** The nan_torque faults of the period starting at t_us: bit i for motor i (of nmotor). */
int lindy_faults_nan_mask(const lindy_faults_t *f, int64_t t_us, int nmotor);

/** splitmix64 over (seed, fault, period, index): the one draw of the module. */
uint64_t lindy_faults_hash(uint64_t seed, uint64_t fault, uint64_t period, uint64_t index);

/** The draw as a uniform number in [0, 1). */
double lindy_faults_uniform(uint64_t h);

//---------------------------------------------------------------- drives and bus

/** Applies the drive_faults due at now_us to drv[0..n) (node i + 1 = drv[i]).
 *  Call at every period start, before the drives' process(). Returns the
 *  number of drives faulted now. */
int lindy_faults_drives(lindy_faults_t *f, lindy_drive402_t *drv, int n, int64_t now_us);

/** The bus filter (lindy_drive_bus_filter_fn; user = the lindy_faults_t):
 *  can_drop and bus_silence. */
int lindy_faults_can_filter(void *user, lindy_drive_bus_dir_t dir, const lindy_co_frame_t *frame, int64_t now_us);

//---------------------------------------------------------------- camera

/** The occluder (lindy_camlink_occlude_fn; user = the lindy_faults_t). */
int lindy_faults_occluder(void *user, const lindy_camlink_view_t *v);

/** The frame to publish for fr, published at fr->timestamp_us: fr itself,
 *  a corrupted copy in f->scratch, or NULL when it is withheld. */
const lindy_roi_frame_t *lindy_faults_camera_out(lindy_faults_t *f, const lindy_roi_frame_t *fr);

/** Corrupts a frame in place by the given mode (lindy_fault_corrupt_t). */
void lindy_faults_corrupt(lindy_roi_frame_t *fr, int mode);

//---------------------------------------------------------------- set-up and report

/** Installs the bus filter and the occluder on the plant's bus and camera
 *  (either may be NULL) when a fault needs them. */
void lindy_faults_attach(lindy_faults_t *f, lindy_drive_bus_t *bus, lindy_camlink_t *cam);

/** One line per fault with its counters, for the plant's run summary. */
void lindy_faults_print(const lindy_faults_t *f, FILE *out);

#endif
