/* The firmware's CiA 402 master: NMT master and SYNC producer for 1..8
 * drives in cyclic synchronous torque mode (DESIGN §3), with the boot, the
 * DS402 enable and shutdown sequences, cyclic PDOs with staleness, a
 * heartbeat producer and consumer and EMCY decoding.
 *
 * Transport-free, the CANopenNode way: the caller hands every received frame
 * to lindy_co_master_rx() and sends what lindy_co_master_tx_pop() gives, in
 * that order; time is passed in (µs, any monotonic clock, never going back);
 * all memory is the struct; nothing allocates, prints or blocks.
 *
 * The 2 ms loop, once NMT has started the drives:
 *
 *   cycle_begin(now)   queues the SYNC (COB-ID 0x080, no counter)
 *   ... send it; rx(frame, now) for every frame of the receive window;
 *       rx_complete() may end the window early ...
 *   cycle_end(now)     per drive: TPDO data fresh or stale for this cycle,
 *                      the DS402 sequencing from the statuswords, faults
 *   read lindy_co_master_node(m, i): position, velocity, torque actual
 *   set_torque(i, tau) joint torque -> per mille of the rated torque
 *   cycle_send(now)    queues one RPDO1 per drive (controlword + target),
 *                      a second one for a drive whose last is unconfirmed
 *   ... send them ...
 *
 * The same calls run the boot: before NMT start cycle_begin sends no SYNC
 * and cycle_send no RPDO, and the boot advances in every call. A caller
 * that wants the set-up as fast as the answers come calls
 * lindy_co_master_process() after each received frame instead.
 *
 * Boot (lindy_co_master_start()):
 *   1. NMT reset communication to all nodes, re-sent every reset_resend_us
 *      (a reset sent before a drive listens is lost) until a boot-up of
 *      every node has come after the same reset; boot_timeout_us after
 *      start() the missing nodes get a boot_timeout event each.
 *   2. Node after node, one expedited SDO at a time on the whole bus (so
 *      that the frame order never depends on answer timing):
 *      0x6060 = 10 (cst); read 0x6076 rated torque (mNm, kept per node; 0
 *      is refused as sdo_abort with code 0x06090032, since every set-point
 *      would be infinite); read 0x1801:02, the TPDO2 transmission type
 *      (every n-th SYNC, 1..240; any other value or an absent object: TPDO2
 *      not monitored); 0x1017 = heartbeat_ms; 0x1400:05 = rpdo_timeout_ms
 *      when > 0 (the drive's RPDO event timer: it faults when the master
 *      goes silent, SYNC included); 0x6007 = abort_option (what the drive
 *      does when it loses this master, CiA 402 "abort connection option
 *      code"); 0x1016:01 = master_id << 16 | hb_consumer_ms when both
 *      hb_consumer_ms and master_hb_ms are > 0 (the drive consumes the
 *      master's heartbeat, CiA 301 "Consumer heartbeat time"). An abort
 *      fails the boot (sdo_abort), except "object / sub-index does not
 *      exist" on the optional objects 0x1801:02, 0x1400:05, 0x6007 and
 *      0x1016:01; no answer within sdo_timeout_us sends an SDO abort
 *      0x05040000 to the node and fails it (sdo_timeout).
 *   3. NMT start to all nodes, then the master's first heartbeat (below);
 *      SYNCs and RPDO1s from the next cycle on.
 *   4. DS402 enabling from each TPDO1 statusword (co_402.h): shutdown,
 *      then, once enable_hold_syncs SYNCs have run the cyclic exchange with
 *      every power stage off (the caller's warm-up), switch on, enable
 *      operation; fault reset first for a drive in fault
 *      (counted in fault_resets; no event: clearing a fault left from
 *      earlier is what the sequence is for), disable voltage for one in
 *      quick stop. A drive that stays in one step for enable_timeout_us
 *      raises enable_timeout naming the node and the step, one that needs
 *      more than LINDY_CO_MASTER_MAX_FAULT_RESETS fault resets raises
 *      drive_fault; either way the master shuts down (mode disable) and
 *      ends in FAILED.
 *   5. RUN once every drive reports operation enabled.
 * The set-point travels only with the enable operation command: 0 in every
 * other controlword, so a drive enables on the caller's torque rather than
 * on a stale value, and never receives a torque while switching.
 * The boot is also what brings back drives a master left behind (a
 * controller that crashed and was started again): NMT reset communication
 * clears their communication objects (0x1016 included) and makes an
 * enabled drive take its abort connection reaction; step 2 writes them
 * again; step 4 clears a Fault by the fault reset and a quick stop by
 * disable voltage. An EMCY that comes before NMT start is recorded
 * (node.emcy, emcy_count) but raises no fault: it reports a fault left from
 * before, or the reset's own abort connection reaction, and the enable
 * sequence's fault reset is what clears it (a fault that will not clear
 * fails the sequence as drive_fault).
 *
 * Heartbeat producer [CiA 301 "Heartbeat"]: from NMT start on the master
 * sends its own heartbeat, COB-ID 0x700 + master_id, one byte 0x05
 * (operational), every master_hb_ms (0 = none; the 0x1017 of the master):
 * the first right after the NMT start command, so that the drives' watch
 * starts at once, then from the cycle, after the cycle's RPDOs (cycle_send)
 * in the cyclic phases and from process() once the drives are stopped, so
 * that it never moves a SYNC or an RPDO on the bus. A late call sends one
 * and re-phases rather than bursting the missed ones. Before NMT start the
 * drives are powered off and consume nothing (0x1016 is written in step 2
 * and watched from the first heartbeat). master_id defaults to 127, the
 * node id CANopen managers usually take (CODESYS's, for one), above any
 * drive's; it must be none of the drives' ids. A heartbeat on that COB-ID
 * from the bus is another device with the master's id: foreign (Frames).
 * *
 * Cycle data: a TPDO1 (statusword + position) received between
 * cycle_begin and cycle_end is this cycle's; without one the node's data
 * is stale: the last values stay, tpdo1_stale is set and counted, and
 * stale_limit consecutive stale cycles latch a stale_tpdo fault (code 1).
 * TPDO2 (velocity + torque actual) comes every tpdo2_every-th SYNC: it is
 * stale once that many cycles have passed without one,
 * and stale_limit missed ones in a row latch stale_tpdo (code 2). A frame
 * that arrives after cycle_end and before the next cycle_begin answered the
 * SYNC just handled: its values are taken and counted as late, but the
 * cycle's verdict stands. Position is unwrapped from the int32 increments
 * into pos_inc (int64); in radians (joint side) with counts_per_rev > 0:
 * q = pos_inc * 2 pi / (counts_per_rev * gear_ratio), and the same scale
 * for the velocity. Torque actual is joint side: per mille * rated * gear.
 *
 * Lost RPDOs (the drive's statusword bit 7, warning, set in the TPDO1 of a
 * SYNC at which the drive latched no RPDO: drive402.h). The master cannot
 * see an RPDO lost on the wire, but the drive tells it one SYNC later, and
 * a drive stops by its RPDO event timer after a few lost in a row (four
 * with the firmware's 8 ms at 2 ms SYNCs). So:
 *   - rpdo_missed counts, per node, the consecutive SYNCs whose TPDO1
 *     reported no RPDO (a stale TPDO1 reports nothing and leaves the count
 *     as it is); rpdo_miss_count counts them all.
 *   - rpdo_repeat (default on): the RPDO1 of a node whose last RPDO is not
 *     confirmed, because its TPDO1 of this cycle reported it missing or did
 *     not come, goes out twice (the copy after every node's first frame, so
 *     that no other node's set-point waits). With losses independent per
 *     frame, a drive then misses its set-point twice in a row with
 *     probability p x p^2 instead of p^2, and its timer stops being the
 *     limit of a lossy bus. Counted per node in rpdo_repeats. The drive
 *     takes an identical repeat as one RPDO.
 *   - rpdo_miss_limit reported misses in a row (default 3, one less than
 *     the drive's timer allows; 0 = off) raise rpdo_lost (code = the count):
 *     the bus is losing that drive's commands faster than the repeats make
 *     up for, and the supervisor stops on the master's named cause before
 *     the drive's timer fires on its own.
 *   - a cycle whose SYNC went out while the previous SYNC's RPDOs were
 *     never queued (the caller skipped cycle_send) counts rpdo_unsent.
 *
 * Faults: events (node, kind, time, code) in a ring of
 * LINDY_CO_MASTER_EVENTS (the oldest is overwritten and counted), a count
 * per kind, the last event, and a latched bit per node and kind. A runtime
 * fault (stale_tpdo, heartbeat_lost, emcy, drive_fault) is raised once and
 * stays latched until lindy_co_master_clear_faults(); the module keeps
 * running: what to do about it (hold, shut down) is the supervisor's call.
 *   - heartbeat_lost: no heartbeat (or boot-up) for hb_timeout_factor x
 *     heartbeat_ms, counted from the confirmed 0x1017 write; checked in
 *     every call that takes a time. code = ms since the last one.
 *   - emcy: an EMCY with a non-zero error code (error reset 0x0000 is
 *     recorded and counted only). code = error code.
 *   - drive_fault: in RUN or SHUTDOWN, a statusword reporting fault or
 *     fault reaction, or a drive that left operation enabled in RUN on its
 *     own; while enabling, a drive past its fault resets. code = statusword.
 *   - shutdown_timeout: latched the same way (see Shutdown).
 *   - rpdo_lost: see Lost RPDOs. code = the misses in a row.
 *   - foreign_frame: in ENABLE, RUN or SHUTDOWN, a frame only a master sends
 *     (see Frames): another device commands the drives. code = its COB-ID.
 *     Raised on the node it addresses, on every node for SYNC, NMT to all
 *     and a heartbeat with the master's id.
 *   - nmt_left: in ENABLE, RUN or SHUTDOWN, the heartbeat of a node that
 *     had reported operational (heartbeat or TPDO) reports another state
 *     (stopped, pre-operational, or a boot-up after a reset): something
 *     other than this master took it out of operational, and it sends no
 *     more PDOs. code = the NMT state. The node's state then becomes what
 *     its abort connection option makes of it (state_by_abort set), when
 *     the master wrote that option: Fault for 1, switch on disabled for 2;
 *     the power stage is off either way (the emulated drive's fault
 *     reaction removes the demand at once, its 0.2 ms torque lag below
 *     1 per mille of rated within 1.6 ms; a drive whose fault reaction
 *     brakes on a ramp would need that ramp), and a caller that reads the
 *     state sees the torque off one heartbeat after the event rather than
 *     by the silence of the RPDO timer. With 0 and 3 (the
 *     quick stop's end depends on 0x605A, which the master does not write),
 *     and when 0x6007 could not be written, the state stays the last
 *     statusword's. The next TPDO1 replaces it.
 *
 * Shutdown (lindy_co_master_shutdown()): zero torque and, mode disable,
 * the shutdown command (operation enabled -> ready to switch on, the power
 * stage off at once), or, mode quick stop, the quick stop command: the drive
 * ramps its torque to zero with its torque slope 0x6087 in quick stop active
 * and goes to switch on disabled by itself (0x605A = 2); one still in quick
 * stop active after quick_stop_hold_us gets disable voltage. SYNCs run
 * meanwhile; when every drive has reached a
 * power-off state (or has stayed enable_timeout_us in one step, which
 * raises shutdown_timeout) NMT stop to all nodes. Mode nmt_stop sends NMT
 * stop at once: the drives' abort connection reaction removes the torque.
 * Before NMT start every mode sends NMT stop at once.
 *
 * Frames: every field of every received frame is checked before any of it
 * is used; a frame that fails changes nothing but its counters: stat.rx_bad
 * per reason (lindy_co_rx_reason_name()), and rx_malformed or rx_rejected.
 * Malformed (returns LINDY_CO_MASTER_ERR_FRAME):
 *   frame        COB-ID > 0x7FF or dlc > 8;
 *   dlc          a known COB-ID of a configured node with the wrong dlc
 *                (TPDO1/2 6, EMCY 8, SDO 8, heartbeat 1);
 *   content      a heartbeat state not 0/4/5/0x7F, an SDO command undefined
 *                or not an expedited answer, a statusword no state of the
 *                CiA 402 coding matches, an EMCY with an error code but
 *                without the generic bit of its error register;
 *   implausible  with counts_per_rev and max_speed_rps > 0: a position more
 *                than twice max_speed_rps turns away from the last accepted
 *                one over the time between them (at least 1 ms), a velocity
 *                beyond max_speed_rps; the node's data then stays stale.
 * Rejected (returns 0):
 *   foreign      frames only a master sends: NMT, SYNC, the RPDOs
 *                (0x200..0x57F) and SDO requests (0x600) of a configured
 *                node, and the master's own heartbeat (0x700 + master_id).
 *                Neither transport hands a node its own frames back, so
 *                these come from another device: counted per node
 *                (rx_foreign) and raised as foreign_frame (see Faults);
 *   unknown      any other COB-ID (other nodes, TIME, LSS, unused PDOs);
 *   phase        PDOs outside the cyclic phases;
 *   unexpected   SDO responses without a transfer pending or for another
 *                object.
 * A CAN frame carries no sender: a forged TPDO or EMCY on a drive's own
 * COB-ID cannot be told from the drive's, so it must pass the checks
 * above; a second TPDO1 of one node in one cycle is counted rx_duplicate
 * and the newest kept, since a late answer followed by the current one
 * looks the same.
 */
#ifndef LINDY_CO_MASTER_H
#define LINDY_CO_MASTER_H

#include <stdint.h>

#include "canopen/co_402.h"
#include "canopen/co_defs.h"
#include "canopen/co_emcy.h"
#include "canopen/co_sdo.h"

#define LINDY_CO_MASTER_MAX_NODES 8
#define LINDY_CO_MASTER_TXQ 32     /**< frames queued for the caller to send */
#define LINDY_CO_MASTER_EVENTS 16  /**< fault events kept */
/** Fault resets one enable sequence sends a drive before it gives up
 *  (drive_fault, boot failed): a drive that faults again at once would
 *  otherwise restart the per-step timeout for ever. */
#define LINDY_CO_MASTER_MAX_FAULT_RESETS 3
/** The master's own node id by default: its heartbeat is 0x77F. */
#define LINDY_CO_MASTER_ID_DEFAULT 127

/** Return codes. */
enum {
    LINDY_CO_MASTER_OK = 0,
    LINDY_CO_MASTER_CLAMPED = 1,       /**< set_torque: the set-point was clamped to the int16 range */
    LINDY_CO_MASTER_ERR_ARG = -1,      /**< NULL, index out of range, non-finite value */
    LINDY_CO_MASTER_ERR_OPTS = -2,     /**< options out of range (see lindy_co_master_opts_check) */
    LINDY_CO_MASTER_ERR_STATE = -3,    /**< not possible in this phase */
    LINDY_CO_MASTER_ERR_TIME = -4,     /**< time went backwards; the call did nothing */
    LINDY_CO_MASTER_ERR_FULL = -5,     /**< transmit queue full: a frame was dropped (tx_overflow) */
    LINDY_CO_MASTER_ERR_FRAME = -6     /**< rx: malformed frame, ignored (rx_malformed) */
};

/** Where the master is. */
typedef enum {
    LINDY_CO_PHASE_IDLE = 0,  /**< after init: nothing sent */
    LINDY_CO_PHASE_RESET,     /**< NMT reset communication sent, waiting for the boot-ups */
    LINDY_CO_PHASE_CONFIG,    /**< SDO set-up */
    LINDY_CO_PHASE_ENABLE,    /**< NMT started, SYNCs run, DS402 enable sequence */
    LINDY_CO_PHASE_RUN,       /**< every drive in operation enabled */
    LINDY_CO_PHASE_SHUTDOWN,  /**< disabling, NMT stop to follow */
    LINDY_CO_PHASE_STOPPED,   /**< NMT stop sent */
    LINDY_CO_PHASE_FAILED     /**< the boot failed (see the events); what had been started is stopped */
} lindy_co_phase_t;

typedef enum {
    LINDY_CO_FAULT_STALE_TPDO = 0,
    LINDY_CO_FAULT_HEARTBEAT_LOST,
    LINDY_CO_FAULT_EMCY,
    LINDY_CO_FAULT_DRIVE_FAULT,
    LINDY_CO_FAULT_BOOT_TIMEOUT,
    LINDY_CO_FAULT_SDO_ABORT,
    LINDY_CO_FAULT_SDO_TIMEOUT,
    LINDY_CO_FAULT_ENABLE_TIMEOUT,
    LINDY_CO_FAULT_SHUTDOWN_TIMEOUT,
    LINDY_CO_FAULT_RPDO_LOST,
    LINDY_CO_FAULT_FOREIGN_FRAME,
    LINDY_CO_FAULT_NMT_LEFT,
    LINDY_CO_FAULT_KINDS
} lindy_co_fault_kind_t;

/** Why a received frame was refused (stat.rx_bad); see Frames above. */
typedef enum {
    LINDY_CO_REJ_FRAME = 0,
    LINDY_CO_REJ_DLC,
    LINDY_CO_REJ_CONTENT,
    LINDY_CO_REJ_IMPLAUSIBLE,
    LINDY_CO_REJ_FOREIGN,
    LINDY_CO_REJ_UNKNOWN,
    LINDY_CO_REJ_PHASE,
    LINDY_CO_REJ_UNEXPECTED,
    LINDY_CO_REJ_REASONS
} lindy_co_rx_reason_t;

typedef enum {
    LINDY_CO_SHUTDOWN_DISABLE = 0,  /**< shutdown command, drives end in ready to switch on */
    LINDY_CO_SHUTDOWN_QUICK_STOP,   /**< quick stop, drives end in switch on disabled */
    LINDY_CO_SHUTDOWN_NMT_STOP      /**< NMT stop at once */
} lindy_co_shutdown_t;

/** Which frames lindy_co_master_rx_complete() waits for. */
#define LINDY_CO_RX_TPDO1 1u
#define LINDY_CO_RX_TPDO2 2u /**< only the TPDO2s due this cycle, by each node's period and last arrival */

//---------------------------------- options ------------------------------------

typedef struct {
    uint8_t id;              /**< CANopen node id 1..127 */
    double gear_ratio;       /**< motor turns per joint turn, > 0; default 1 (torques then motor side) */
    double counts_per_rev;   /**< encoder increments per motor revolution; 0 (default): no radians */
} lindy_co_node_opts_t;

typedef struct {
    int n_nodes;                                      /**< 1..8; default 4 */
    lindy_co_node_opts_t node[LINDY_CO_MASTER_MAX_NODES]; /**< default ids 1..8, distinct */
    uint16_t heartbeat_ms;        /**< 0x1017 written to every drive; 0 = none; default 100 */
    double hb_timeout_factor;     /**< consumer timeout = factor x heartbeat_ms, >= 1; 0 = no consumer; default 1.5 */
    uint8_t master_id;            /**< the master's node id 1..127, none of the drives'; default 127 */
    uint16_t master_hb_ms;        /**< the master's heartbeat period, ms; 0 = none; default 100 */
    uint16_t hb_consumer_ms;      /**< 0x1016:01 time written to every drive, > master_hb_ms; 0 = not written; default 150 */
    int16_t abort_option;         /**< 0x6007 written to every drive, 0..3; default 1 (fault) */
    uint16_t rpdo_timeout_ms;     /**< 0x1400:05 written to every drive; 0 = not written; default 20 */
    int64_t sdo_timeout_us;       /**< per transfer; default 200 ms */
    int64_t boot_timeout_us;      /**< start() to the last boot-up; default 5 s */
    int64_t reset_resend_us;      /**< NMT reset communication repeat; default 500 ms */
    int64_t enable_timeout_us;    /**< per DS402 step, enabling and shutdown; default 500 ms */
    int64_t quick_stop_hold_us;   /**< quick stop active kept before disable voltage; default 50 ms */
    int stale_limit;              /**< consecutive missing TPDOs that latch stale_tpdo, 1..1000; default 3 */
    int enable_hold_syncs;        /**< SYNCs of the cyclic exchange before switch on, 0..100000; default 0 */
    int rpdo_repeat;              /**< 1 (default): an unconfirmed RPDO1 goes out twice; 0: never */
    int rpdo_miss_limit;          /**< reported RPDO misses in a row that raise rpdo_lost, 0..1000 (0 off); default 3 */
    double max_speed_rps;         /**< motor turns/s bounding position steps and velocities, >= 0 (0 off); default 200 */
} lindy_co_master_opts_t;

//---------------------------------- state --------------------------------------

/** A fault event. */
typedef struct {
    lindy_co_fault_kind_t kind;
    uint8_t node;        /**< index 0..n-1 into opts.node */
    uint8_t node_id;     /**< its CANopen id */
    uint8_t od_sub;      /**< sdo_*: the object's sub-index */
    uint8_t step;        /**< enable_timeout, shutdown_timeout: the lindy_co_step_t */
    uint16_t od_index;   /**< sdo_*: the object */
    uint32_t code;       /**< see the header comment per kind; sdo_abort: abort code */
    int64_t t_us;
} lindy_co_event_t;

/** One drive as the master sees it. Read-only for the caller. */
typedef struct {
    uint8_t id;
    double gear_ratio, counts_per_rev;

    // set-up (boot step 2)
    uint32_t rated_mnm;            /**< 0x6076, motor side, mNm; 0 until read */
    uint8_t tpdo2_every;           /**< 0x1801:02 if 1..240; 0: TPDO2 not monitored */
    uint8_t rpdo_timer_set;        /**< 0x1400:05 was written */
    uint8_t abort_set;             /**< 0x6007 was written (opts.abort_option) */
    uint8_t hb_consumer_set;       /**< 0x1016:01 was written: the drive watches the master's heartbeat */
    uint8_t booted;                /**< boot-up seen since the last reset sent */
    uint8_t sdo_step, sdo_busy, sdo_answered, configured;
    uint16_t sdo_index;            /**< object of the transfer in flight */
    uint8_t sdo_sub;
    int64_t sdo_deadline_us;
    lindy_co_sdo_msg_t sdo_resp;

    // NMT error control
    uint8_t nmt_state;             /**< from the last heartbeat, lindy_co_nmt_state_t */
    uint8_t hb_monitored;
    int64_t hb_last_us;
    uint32_t heartbeats, bootups;
    uint8_t op_seen;               /**< reported operational (heartbeat or TPDO) since NMT start */
    uint8_t state_by_abort;        /**< state is what 0x6007 makes of nmt_left, not a statusword */

    // TPDO1: statusword 0x6041 + position actual 0x6064
    uint16_t statusword;
    lindy_co_402_state_t state;
    int32_t pos_raw;
    int64_t pos_inc;               /**< unwrapped increments */
    double q_rad;                  /**< joint side; 0 without counts_per_rev */
    uint8_t tpdo1_seen, tpdo1_rx, tpdo1_fresh, tpdo1_stale;
    int tpdo1_missed;              /**< consecutive stale cycles */
    uint32_t tpdo1_stale_count;
    int64_t tpdo1_t_us;            /**< when the last accepted TPDO1 came */

    // TPDO2: velocity actual 0x606C + torque actual 0x6077
    int32_t vel_inc_s;
    int16_t torque_pm;
    double qd_radps;               /**< joint side; 0 without counts_per_rev */
    double tau_nm;                 /**< joint side */
    uint8_t tpdo2_seen, tpdo2_rx, tpdo2_fresh, tpdo2_stale;
    int tpdo2_age;                 /**< cycles since the last TPDO2 */
    uint32_t tpdo2_stale_count;

    // RPDO1: controlword 0x6040 + target torque 0x6071
    uint16_t controlword;          /**< the last one sent */
    int16_t target_pm;             /**< the caller's set-point */
    uint32_t clamped;              /**< set-points clamped */
    int rpdo_missed;               /**< consecutive SYNCs the drive reported without RPDO (statusword bit 7) */
    uint32_t rpdo_miss_count;      /**< ... in total */
    uint32_t rpdo_repeats;         /**< RPDO1s sent a second time in their cycle */

    // DS402 sequencing
    lindy_co_step_t step;
    lindy_co_402_state_t step_state;
    int64_t step_since_us;
    int64_t qs_since_us;           /**< shutdown: when quick stop active was first seen; -1 not yet */
    uint32_t fault_resets;         /**< fault reset commands sent, in total */
    uint8_t enable_resets;         /**< ... in the current enable sequence */

    // EMCY
    lindy_co_emcy_t emcy;          /**< the last one */
    uint32_t emcy_count;

    uint32_t faults;               /**< latched kinds, bit (1u << kind) */
    uint32_t rx_late, rx_duplicate;
    uint32_t rx_foreign;           /**< master-only frames addressed to this node (RPDO, SDO request, NMT) */
} lindy_co_node_t;

typedef struct {
    uint32_t rx_frames, rx_malformed, rx_rejected, rx_late;
    uint32_t rx_bad[LINDY_CO_REJ_REASONS]; /**< refused frames per reason */
    uint32_t rpdo_repeats;         /**< every node's rpdo_repeats */
    uint32_t rpdo_unsent;          /**< SYNCs sent without the previous SYNC's RPDOs */
    uint32_t tx_frames, tx_overflow;
    uint32_t syncs, cycles;
    uint32_t resets_sent;          /**< NMT reset communication frames */
    uint32_t heartbeats_sent;      /**< the master's own heartbeats */
    uint32_t emcy_before_start;    /**< EMCYs recorded before NMT start, raised as no fault */
    uint32_t events, events_overwritten;
    uint32_t time_errors;
} lindy_co_master_stats_t;

/** The master. Caller-owned; lindy_co_master_init() sets every field. */
typedef struct {
    lindy_co_master_opts_t opts;
    int n;
    lindy_co_node_t node[LINDY_CO_MASTER_MAX_NODES];

    lindy_co_phase_t phase;
    lindy_co_shutdown_t shutdown_mode;
    uint8_t boot_failed;
    uint8_t cycle_open;            /**< between cycle_begin with a SYNC and cycle_end */
    uint8_t nmt_started;
    uint8_t rpdo_due;              /**< a SYNC went out that this cycle's RPDOs answer */
    int enable_held;               /**< enable cycles held at shutdown so far (enable_hold_syncs) */
    int64_t now_us;                /**< latest time passed in */
    int64_t boot_start_us, reset_sent_us;
    uint8_t hb_producing;          /**< the master's heartbeat runs (from NMT start) */
    int64_t hb_next_us;            /**< when it is due */

    lindy_co_frame_t txq[LINDY_CO_MASTER_TXQ];
    int tx_head, tx_n;

    lindy_co_event_t ev[LINDY_CO_MASTER_EVENTS];
    int ev_head, ev_n;
    lindy_co_event_t last_event;
    uint32_t event_count[LINDY_CO_FAULT_KINDS];

    lindy_co_master_stats_t stat;
} lindy_co_master_t;

//---------------------------------- set-up -------------------------------------

/** Fills the defaults documented at lindy_co_master_opts_t. */
void lindy_co_master_opts_default(lindy_co_master_opts_t *o);

/** Checks every option. Returns 0, or LINDY_CO_MASTER_ERR_OPTS with the
 *  offending field's name in *what (may be NULL). */
int lindy_co_master_opts_check(const lindy_co_master_opts_t *o, const char **what);

/** Empty master in phase IDLE. Returns 0, ERR_ARG or ERR_OPTS. */
int lindy_co_master_init(lindy_co_master_t *m, const lindy_co_master_opts_t *o);

/** Starts (or restarts, from any phase) the boot at now_us: node data,
 *  set-points and latched faults cleared, the first NMT reset queued. The
 *  event ring and the statistics are kept. Returns 0 or a negative code. */
int lindy_co_master_start(lindy_co_master_t *m, int64_t now_us);

//---------------------------------- frames -------------------------------------

/** Takes one received frame at now_us. Returns 1 used, 0 rejected,
 *  ERR_FRAME malformed, ERR_ARG, ERR_TIME. */
int lindy_co_master_rx(lindy_co_master_t *m, const lindy_co_frame_t *f, int64_t now_us);

/** Counts a frame the caller's transport refused before it could be a
 *  lindy_co_frame_t (extended, RTR and error frames, which CANopen's
 *  pre-defined set does not use: reason frame), so that it shows with the
 *  master's other refusals. Returns 0, or ERR_ARG for a NULL master or a
 *  reason out of range. */
int lindy_co_master_rx_refused(lindy_co_master_t *m, lindy_co_rx_reason_t why);

/** Next frame to send, in order. Returns 1 with *f set, 0 when none, ERR_ARG. */
int lindy_co_master_tx_pop(lindy_co_master_t *m, lindy_co_frame_t *f);

//---------------------------------- cycle --------------------------------------

/** Advances the boot and shutdown and runs the heartbeat consumer; the
 *  cycle calls do this themselves. Returns 0 or a negative code. */
int lindy_co_master_process(lindy_co_master_t *m, int64_t now_us);

/** Opens a cycle: process(), then the SYNC once NMT has started.
 *  Returns 1 when a SYNC was queued, 0 when not (boot, stopped), < 0 on error. */
int lindy_co_master_cycle_begin(lindy_co_master_t *m, int64_t now_us);

/** 1 when every frame of `what` (LINDY_CO_RX_* flags) has come for the open
 *  cycle, 0 otherwise (and when no cycle is open). */
int lindy_co_master_rx_complete(const lindy_co_master_t *m, unsigned what);

/** Closes the cycle: freshness, staleness, DS402 sequencing, faults, then
 *  process(). Returns 0 or a negative code. */
int lindy_co_master_cycle_end(lindy_co_master_t *m, int64_t now_us);

/** Joint-side torque set-point of node i (index), Nm, kept until changed:
 *  round(1000 tau / gear / rated) per mille. Needs the rated torque (boot
 *  step 2 done). Returns 0, CLAMPED (set to the int16 limit), ERR_ARG (bad
 *  index; a non-finite tau sets 0), ERR_STATE (rated torque not read). */
int lindy_co_master_set_torque(lindy_co_master_t *m, int i, double tau_joint_nm);

/** Queues one RPDO1 per node once NMT has started (nothing otherwise), then
 *  a copy for each node whose last RPDO is unconfirmed (see Lost RPDOs).
 *  Returns the number queued or a negative code. */
int lindy_co_master_cycle_send(lindy_co_master_t *m, int64_t now_us);

//---------------------------------- shutdown -----------------------------------

/** Starts the shutdown sequence (see the header comment). A second call
 *  during a shutdown may only make it more abrupt. Returns 0 or < 0. */
int lindy_co_master_shutdown(lindy_co_master_t *m, int64_t now_us, lindy_co_shutdown_t mode);

/** 1 when NMT stop has been queued (phase STOPPED, or FAILED), else 0. */
int lindy_co_master_shutdown_done(const lindy_co_master_t *m);

//---------------------------------- queries ------------------------------------

/** Node i (index 0..n-1), NULL out of range. */
const lindy_co_node_t *lindy_co_master_node(const lindy_co_master_t *m, int i);

/** 1 when every node's latest statusword reports operation enabled. */
int lindy_co_master_all_enabled(const lindy_co_master_t *m);

/** Oldest event not yet taken. Returns 1 with *ev set, 0 when none. */
int lindy_co_master_event_pop(lindy_co_master_t *m, lindy_co_event_t *ev);

/** Clears every node's latched faults (a fault still present is raised again). */
void lindy_co_master_clear_faults(lindy_co_master_t *m);

/** Short names: "stale_tpdo", ...; "run", ...; "dlc", ...; "?" when out of range. */
const char *lindy_co_fault_name(lindy_co_fault_kind_t kind);
const char *lindy_co_rx_reason_name(lindy_co_rx_reason_t r);
const char *lindy_co_phase_name(lindy_co_phase_t phase);

#endif /* LINDY_CO_MASTER_H */
