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
 *   encoder_glitch   every TPDO1 that drive `target` (0: every drive) sends in
 *                    the window carries a position actual (0x6064) off by
 *                    `magnitude` joint degrees (round(magnitude / 360 x gear x
 *                    counts per motor turn) increments, wrapping as int32):
 *                    the drive's own object and the plant's joint are not
 *                    touched, only the value on the wire, as an encoder or its
 *                    interface would misreport (the drive bus's TPDO editor,
 *                    drive_bus.h). duration_s = 0 is one period, so one SYNC's
 *                    TPDO1. Counted: frames altered.
 *   torque_saturation the torque drive `target` (0: every drive) applies to
 *                    its joint in the window is clipped to +-limit_frac x its
 *                    peak torque (joint side, peak x gear), as a drive in
 *                    current limit or thermal derating would: where the plant
 *                    applies the drive torque (lindy-plant's can_torque; source
 *                    can only, the other sources have no drives), after the
 *                    drive's own model, whose torque actual (0x6077, TPDO2)
 *                    is left as it is. Counted: torque evaluations clipped (one
 *                    per physics step and one per period start and drive), the
 *                    largest torque clipped away.
 *   tracking_divergence in the window an external force of force_n newtons
 *                    along `direction` (base frame) acts on the platform at the
 *                    TCP, as a collision or a caught payload would: applied to
 *                    the central bar of the nacelle (the body that carries the
 *                    TCP) through MuJoCo's xfrc_applied, with the torque of its
 *                    lever arm about the body's centre of mass (plant.h
 *                    lindy_plant_set_ee_force()). It is a force of the world on
 *                    the robot: neither the drives nor the camera report it.
 *                    Counted: physics steps pushed.
 *   occluder         an opaque rod of LINDY_FAULT_OCCLUDER_RADIUS_M (20 mm)
 *                    radius, LINDY_FAULT_OCCLUDER_DEPTH_M (0.3 m) in front of
 *                    the lens, parallel to the camera's y axis (the image's
 *                    v) and longer than the image is high, crosses the image
 *                    along +u (left to right) at constant speed: at at_s its
 *                    axis is 3 radii beyond where the rays of the image's
 *                    left border cross its depth, at at_s + duration_s as far
 *                    beyond the right border's (before and after, it waits
 *                    there, out of sight). It is one more capsule of the
 *                    camera's scene (camera_link.h bodies hook), rendered with
 *                    the robot's bodies (camera/render.h: back-lit, so it is a
 *                    silhouette like theirs, blurred and noisy as they are),
 *                    so every window it passes loses the edges it covers and
 *                    shows its border instead; it is not part of the
 *                    mechanism. For the Quattro's camera it is about 68 px
 *                    wide at the image centre and crosses at about
 *                    1300 / duration_s px/s there. Counted: image frames
 *                    whose window shows it.
 *   payload_change   at the first physics step at or after at_s the payload on
 *                    the tool becomes mass_kg (on its axis, at the plant's
 *                    payload_com_z_m) with izz_kgm2 about z_e, in place of
 *                    the one it carried ([noise] payload_kg or an earlier
 *                    payload_change): the tool body's mass and inertia in the
 *                    mjModel (lindy_plant_set_payload(), which keeps the
 *                    plant's reference torques consistent). It is a change of
 *                    the mechanism: nothing reports it to the controller.
 *                    Counted: set (1 once applied), refused (an inertia the
 *                    tool with it could not have, A + B >= C: the payload
 *                    is kept).
 * When several faults act on one frame, the first in file order that drops
 * or withholds it is the one that counts it.
 *
 * Memory: the struct is the whole state (including one frame of scratch for
 * a corrupted copy); nothing allocates. The kinds of the drives, the bus and
 * the camera's frames are in faults.c; those of the joints, the platform and
 * the camera's scene in faults_plant.c.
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
    uint64_t fired;       /**< drive_fault: drives put into Fault; payload_change: 1 once set */
    uint64_t refused;     /**< drive_fault: drives already in Fault; payload_change: refused by the plant */
    uint64_t seen;        /**< can_drop: PDOs in the window; frame_corrupt: frames in the window */
    uint64_t rx_dropped;  /**< can_drop, bus_silence */
    uint64_t tx_dropped;  /**< can_drop, bus_silence */
    uint64_t withheld;    /**< camera_blackout */
    uint64_t occluded;    /**< occlusion */
    uint64_t corrupted;   /**< frame_corrupt */
    uint64_t by_mode[LINDY_FAULT_CORRUPT_NMODES]; /**< frame_corrupt */
    uint64_t glitched;    /**< encoder_glitch: TPDO1 frames altered */
    uint64_t capped;      /**< torque_saturation: torque evaluations clipped */
    double cap_excess_nm; /**< torque_saturation: largest torque clipped away, Nm */
    uint64_t pushed;      /**< tracking_divergence: physics steps with the force on */
    uint64_t crossed;     /**< occluder: image frames whose window shows it */
} lindy_fault_counters_t;

#define LINDY_FAULT_OCCLUDER_DEPTH_M 0.3   /**< between the lens and the arms' elbows */
#define LINDY_FAULT_OCCLUDER_RADIUS_M 0.02 /**< about one 48 px window wide at that depth */

/** The occluder's path in the base frame: its axis p0-p1 at the start of the
 *  crossing, and how far it has moved at the end. */
typedef struct {
    double p0[3], p1[3], travel[3];
} lindy_fault_occluder_path_t;

typedef struct {
    int n;
    lindy_fault_spec_t spec[LINDY_FAULT_MAX];
    int64_t at_us[LINDY_FAULT_MAX], end_us[LINDY_FAULT_MAX]; /**< window; end INT64_MAX when open */
    int done[LINDY_FAULT_MAX];                                /**< drive_fault, payload_change: applied */
    int64_t fired_us[LINDY_FAULT_MAX];                        /**< drive_fault, payload_change: when, -1 before */
    lindy_fault_counters_t cnt[LINDY_FAULT_MAX];
    uint64_t seed;
    int64_t period_us;
    int64_t rank_period;       /**< can_drop: the period rank[] counts in */
    uint8_t rank[2][LINDY_CO_COB_ID_MAX + 1]; /**< can_drop: frames seen per direction and COB-ID */
    lindy_roi_frame_t scratch; /**< the corrupted copy of a frame */
    lindy_fault_occluder_path_t occ[LINDY_FAULT_MAX]; /**< occluder: set by lindy_faults_attach() */
    int nocc;                  /**< occluder bodies given to the camera */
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

/** The TPDO editor (lindy_drive_bus_edit_fn; user = the lindy_faults_t): encoder_glitch. */
void lindy_faults_tpdo_edit(void *user, const lindy_drive402_t *drv, lindy_co_frame_t *frame, int64_t now_us);

/** Window of fault i for the kinds whose duration 0 is one period (nan_torque,
 *  encoder_glitch): whether it holds t_us. */
int lindy_faults_active_period(const lindy_faults_t *f, int i, int64_t t_us);

/** The joint torque tau_nm of drive drv at t_us as it reaches the joint:
 *  clipped by the torque_saturation faults that hold it (tau_nm itself
 *  when none does). */
double lindy_faults_torque(lindy_faults_t *f, const lindy_drive402_t *drv, double tau_nm, int64_t t_us);

//---------------------------------------------------------------- platform

/** The external force on the platform at t_us (tracking_divergence faults
 *  that hold t_us, summed), N, base frame. Returns 1 when one acts. */
int lindy_faults_ee_force(lindy_faults_t *f, int64_t t_us, double force[3]);

/** Sets that force on the plant for the physics step starting at t_us
 *  (lindy_plant_set_ee_force()); nothing when no tracking_divergence is
 *  in the table, so that a run without one steps as it always did. Sets
 *  the payload of the payload_changes due (lindy_plant_set_payload()). */
void lindy_faults_plant(lindy_faults_t *f, lindy_plant_t *pl, int64_t t_us);

//---------------------------------------------------------------- camera

/** The occluder (lindy_camlink_occlude_fn; user = the lindy_faults_t):
 *  occlusion covers, occluder counts the frames that show its rod. */
int lindy_faults_occluder(void *user, const lindy_camlink_view_t *v);

/** The occluder kind's path across the camera's image (see above), from
 *  the camera it is seen by. Returns 0, or -1 when the camera has no
 *  inverse over its sensor. */
int lindy_faults_occluder_path(const lindy_camera_params_t *cam, lindy_fault_occluder_path_t *path);

/** The occluders' rods at t_us (lindy_camlink_bodies_fn; user = the
 *  lindy_faults_t): one capsule per occluder fault, f->nocc of them. */
int lindy_faults_occluder_bodies(void *user, int64_t t_us, lindy_cam_body_t *out, int cap);

/** The frame to publish for fr, published at fr->timestamp_us: fr itself,
 *  a corrupted copy in f->scratch, or NULL when it is withheld. */
const lindy_roi_frame_t *lindy_faults_camera_out(lindy_faults_t *f, const lindy_roi_frame_t *fr);

/** Corrupts a frame in place by the given mode (lindy_fault_corrupt_t). */
void lindy_faults_corrupt(lindy_roi_frame_t *fr, int mode);

//---------------------------------------------------------------- set-up and report

/** Installs the bus filter, the TPDO editor, the occluder and the occluder
 *  bodies on the plant's bus and camera (either may be NULL) when a fault
 *  needs them. Returns 0, or -1 when an occluder's path cannot be set up. */
int lindy_faults_attach(lindy_faults_t *f, lindy_drive_bus_t *bus, lindy_camlink_t *cam);

/** One line per fault with its counters, for the plant's run summary. */
void lindy_faults_print(const lindy_faults_t *f, FILE *out);

#endif
