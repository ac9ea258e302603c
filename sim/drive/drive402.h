/* One emulated CiA 402 servo drive (CANopen slave) per motor, in cyclic
 * synchronous torque mode, as the plant presents it on the CAN bus.
 *
 * Protocol logic only: frames come in through lindy_drive402_rx() and go out
 * from lindy_drive402_process(); time is passed in; nothing allocates.
 *
 * Behaviour, as chosen for the emulator (CiA 301 / CiA 402 clause names in
 * brackets):
 *
 * NMT slave [301 "NMT state machine"]
 *   - After init, and after NMT reset node / reset communication, the first
 *     process() call sends the boot-up message (0x700 + id, one byte 0x00)
 *     and enters pre-operational.
 *   - NMT commands on COB-ID 0 (dlc 2, node byte 0 = all or this node id):
 *     start, stop, enter pre-operational, reset node (every object back to
 *     its default, 402 state switch on disabled), reset communication (the
 *     0x1000..0x1FFF objects back to their defaults).
 *   - SDO in pre-operational and operational; PDOs only in operational;
 *     EMCY in pre-operational and operational (dropped and counted when
 *     stopped); heartbeat in every state after boot-up.
 *   - Leaving operational while the power stage is on (switched on,
 *     operation enabled, quick stop active) by NMT stop, enter
 *     pre-operational or reset communication is a loss of the connection
 *     (below). Reset node resets the application too: the power stage is
 *     off at once, whatever 0x6007 says.
 *
 * Connection loss [402 "abort connection option code" 0x6007, INTEGER16]:
 * what the drive does on each of its three connection events, NMT
 * operational left with the power stage on (error code 0x8100), the
 * heartbeat consumer's timeout (0x8130) and the RPDO timeout (0x8250):
 *   0  no action: the drive goes on with its last set-point (in NMT
 *      stopped or pre-operational no SYNC applies a new one, so the torque
 *      stays where it was until a master acts);
 *   1  fault signal (default, CiA 402's default and that of servo drives'
 *      device descriptions, e.g. Faulhaber's MC 5005): error code 0x603F =
 *      the event's code, fault reaction (torque demand removed at once,
 *      below), then Fault until the master's fault reset;
 *   2  the disable voltage command: switch on disabled, power off at once;
 *   3  the quick stop command: transition 11 from operation enabled (the
 *      ramp of 0x6087, then as 0x605A says), transition 7 / 10 to switch
 *      on disabled from ready to switch on / switched on.
 * Values outside 0..3 are refused by SDO: 0x06090031 above 3, 0x06090030
 * for the negative, manufacturer-specific ones (this drive defines none).
 * The two communication errors (heartbeat, RPDO) are CiA 301 errors
 * whatever the option: EMCY [code, 0x1001 = generic | communication] goes
 * out and 0x1001 keeps the bits; with options 0, 2 and 3 (no Fault) they
 * are cleared, with EMCY 0x0000, when the cause ends (the next heartbeat,
 * the next RPDO1) or by a fault reset. With option 1 the Fault reports the
 * event, and a drive already in fault reaction or Fault reports nothing
 * new (a drive reports its first fault). An NMT command is no error: with
 * options 0, 2 and 3 leaving operational sends no EMCY.
 *
 * Heartbeat consumer [301 "Heartbeat", "Consumer heartbeat time" 0x1016]:
 * one entry, 0x1016:01 = producer node id << 16 | time ms (sub 0 = 1;
 * default 0, unused; a node id 0 or above 127 or time 0 leaves it unused,
 * reserved bits 31..24 set are refused with 0x06090030, the drive's own id
 * with 0x06040043, since no node hears its own frames). The consumer waits
 * for the producer's first heartbeat after the entry is written (or after
 * its boot-up message, which re-arms it), then a gap longer than the time
 * since the last one, judged at every process() call, is a heartbeat event:
 * EMCY 0x8130 and 0x6007. The next heartbeat re-arms it. The consumer runs
 * in every NMT state after boot-up; reset communication clears the entry.
 * A heartbeat on the consumed COB-ID must have dlc 1 (dlc) and one of the
 * states 0, 4, 5, 0x7F (heartbeat).
 *
 * Heartbeat [301 "Heartbeat"]: 0x700 + id, one byte NMT state, every
 * 0x1017 ms (0 = off) starting one period after boot-up. Writing 0x1017
 * restarts the period. A late process() call sends one heartbeat and
 * re-phases rather than bursting the missed ones. An NMT state change
 * (start, stop, pre-operational) sends one at once and restarts the period,
 * as CANopenNode's producer does: the consumer learns the new state without
 * waiting a period, and a master whose clock ran on while the plant's stood
 * still (lockstep boot) sees the period start from the NMT start.
 *
 * PDOs [301 "PDO communication", "synchronous transmission"]
 *   - RPDO1 0x200 + id, dlc exactly 4: controlword 0x6040 (u16) + target
 *     torque 0x6071 (i16). Transmission type 1 (synchronous): the data of the
 *     last RPDO received before a SYNC takes effect at that SYNC. Because the
 *     master sends its RPDOs after its SYNC, a command acts one SYNC after it
 *     was sent: the "one SYNC of transport delay". Any other dlc is ignored
 *     and counted (no EMCY: a lost command is caught by the timeout below).
 *   - Several RPDO1s before one SYNC: a repeat with the same bytes (a master
 *     that resends a set-point the drive reported missing) is counted
 *     (rx_repeated) and changes nothing. Different bytes mean two sources
 *     command this drive (a CAN frame carries no sender, so the drive cannot
 *     tell which is the master): that SYNC applies none of them, as if no
 *     RPDO had come (the previous set-point stays, the warning bit is set,
 *     the RPDO timeout runs on), and the window is counted (conflict).
 *   - TPDO1 0x180 + id, 6 bytes: statusword 0x6041 + position actual 0x6064,
 *     transmission type 1 (every SYNC).
 *   - TPDO2 0x280 + id, 6 bytes: velocity actual 0x606C + torque actual
 *     0x6077, transmission type 4 (every 4th SYNC) by default, with SYNC start
 *     value 0x1801:06 = node id so that the four drives send their TPDO2 on
 *     different SYNCs: each cycle then carries one TPDO2, which keeps the peak
 *     bus load per 2 ms cycle at about 51 % of 1 Mbit/s in the worst case
 *     (68 % if all four fell on the same SYNC; see bus_timing.h). The SYNC
 *     counter, when the SYNC frame carries one (dlc 1), decides the phase;
 *     otherwise the drive counts SYNCs from entering operational (first = 1).
 *     TPDO2 goes out when (counter - start) mod n == 0.
 *   - The TPDOs sample the state at the process() call that handles the SYNC:
 *     the plant should call process() right after delivering a SYNC.
 *   - If several SYNCs arrive between two process() calls only the last is
 *     handled; the others are counted (sync_overrun).
 *
 * DS402 state machine [402 "state machine", "command coding", "state coding"]
 *   - Standard transitions 2..16 from the controlword, evaluated whenever a
 *     controlword arrives (RPDO at SYNC, or an SDO write to 0x6040, which acts
 *     at once). "Switch on + enable operation" (0x0F) from ready to switch on
 *     goes through switched on to operation enabled (3 + 4). Fault reset acts
 *     on the 0 -> 1 edge of bit 7 in Fault only.
 *   - Statusword: the state bits of the state coding table; bit 4 voltage
 *     enabled in ready to switch on and above (not in fault); bit 5 quick stop
 *     set in ready / switched on / operation enabled; bit 7 warning while an
 *     expected RPDO was missing at the last SYNC; bit 9 remote always; bit 11
 *     internal limit active while the target torque is clipped; bit 12 (cst:
 *     drive follows the command value) in operation enabled in mode 10.
 *     Bit 10 (target reached) is not defined for cst and stays 0.
 *   - Quick stop [402 "quick stop option code" 0x605A, "torque slope"
 *     0x6087]: in cst the drive has no position or velocity loop of its own,
 *     so stopping means removing the torque: from the torque the motor has
 *     when the quick stop is latched, it ramps linearly to zero with the
 *     torque slope 0x6087 (per mille of rated torque per second, default
 *     cfg.torque_slope_pm_s: the peak torque in 1.5 ms, within one SYNC
 *     period, so that a stop through quick stop still ends torque-free
 *     within the master's 10 ms). Quick stop active lasts for the ramp, and
 *     at least until the end of the process() call that entered it, so that
 *     the TPDO1 of the SYNC that latched the command reports it even from
 *     zero torque. Option 2 (default) then goes to switch on disabled,
 *     option 6 stays in quick stop active until enable operation
 *     (transition 16, continuing from the ramp's torque) or disable voltage,
 *     option 0 disables at once.
 *   - Fault reaction: the torque demand removed at once, the torque decays
 *     through the torque lag to zero (|torque| <= 1 per mille of rated),
 *     then Fault (power off): no ramp, the drive does not trust its command.
 *
 * Faults and EMCY [301 "EMCY", 402 "error code" 0x603F]
 *   - RPDO timeout, by the RPDO event timer 0x1400:05 (ms; CiA 301's
 *     deadline monitoring) when it is set. The RPDO is synchronous, so its
 *     data counts from the SYNC that applies it, as CANopenNode's RPDO timer
 *     restarts when a SYNC processes new data, and the age is judged on the
 *     SYNC grid, to the nearest SYNC interval: at a SYNC that applies no new
 *     set-point the drive faults when the set-point's age (from the SYNC that
 *     latched it) exceeds the event time less half the last SYNC interval;
 *     between SYNCs, when it exceeds the event time plus half an interval (no
 *     SYNC came when one was due, or nothing at all: a silent bus). Whole
 *     intervals, so that where a frame falls inside its period (bus load,
 *     frames lost before it on the wire, the master's compute time) never
 *     decides: with the master's 8 ms and 2 ms SYNCs, three lost RPDOs in a
 *     row are ridden through (the set-point is 6 ms old at the last SYNC
 *     that keeps it), the fourth SYNC in a row without one faults.
 *     Without an event timer (0x1400:05 = 0, the CiA 301 default) the drive
 *     falls back on its own count: rpdo_timeout_syncs consecutive SYNCs
 *     without RPDO1 (default 3), so that a master that writes no timer still
 *     has a drive that stops. Monitoring starts with the first RPDO1 received
 *     in operational. The timeout raises EMCY 0x8250 and a fault from every
 *     state except fault / fault reaction (abort connection option 1; the
 *     other options as under Connection loss).
 *   - On a fault: 0x603F = error code, error register 0x1001 = generic |
 *     communication, EMCY [code, 0x1001, 0 x 5]. Fault reset clears both and
 *     sends EMCY 0x0000 (error reset).
 *   - Injected faults (lindy_drive402_inject_fault(), the scenario's
 *     drive_fault): an internal fault as the drive's own monitoring would
 *     detect it, e.g. LINDY_DRIVE402_ERR_OVERCURRENT. Error register =
 *     generic | the class of the code's first digit (0x2xxx current, 0x3xxx
 *     voltage, 0x4xxx temperature, 0x8xxx communication), then the same
 *     EMCY, fault reaction and Fault, until the master's fault reset.
 *
 * Drive behaviour
 *   - Target torque 0x6071 and torque actual 0x6077 are in per mille of the
 *     rated torque 0x6076 (mNm, motor side, default the actuator's rated
 *     torque). The target is clipped to +-0x6072 per mille (default
 *     peak / rated) and to the actuator's peak torque, whatever 0x6072 says.
 *   - The motor torque follows the clipped target through a first-order lag
 *     (time constant cfg.torque_tau_s, default 0.2 ms), restarted at each
 *     SYNC; torque_nm() evaluates it exactly at any time and returns it on the
 *     joint side (x gear ratio). It is 0 outside operation enabled, quick
 *     stop active and fault reaction active, and 0 in operation enabled in
 *     any mode other than cst (10). Only modes 0 and 10 are accepted.
 *   - Position actual 0x6064 = floor(q * gear * counts / 2 pi) increments,
 *     wrapping as int32; velocity actual 0x606C = the plant's velocity in
 *     increments per second, rounded (a real drive differentiates; the plant's
 *     value is the noise-free limit of that).
 *
 * SDO server [301 "SDO"]: expedited upload and download, and the segmented
 * download a master may use for any object (python-canopen does with
 * force_segment; CiA 301 leaves the choice to the client): initiate with or
 * without the size, segments with the toggle bit checked, the value written
 * when the last segment arrives; more than 4 bytes are refused with
 * 0x06070012, a toggle error with 0x05030000, a client abort ends the
 * transfer silently, and any other request ends it too. Uploads are always
 * answered expedited (every object is at most 4 bytes).
 *
 * RTR: the drive answers no remote frames, so its TPDO COB-IDs (0x1800:01,
 * 0x1801:01) carry bit 30 "no RTR allowed", as CiA 301 asks; a master that
 * reads them (python-canopen's PDO read) then does not wait for an answer.
 *
 * EMCY [301 "EMCY object"]: COB-ID 0x80 + id, object 0x1014 (read only,
 * bit 31 clear: the EMCY exists).
 *
 * Robustness: every field of every frame is checked before any of it is
 * used, and a frame that fails is counted per reason in .stat.rx_bad (names
 * by lindy_drive402_rx_reason_name()) and never acted on: a COB-ID beyond 11
 * bits or dlc > 8 (frame), a wrong dlc for NMT (2), SYNC (0 or 1), RPDO1 (4),
 * SDO (8) or the consumed heartbeat (1) (dlc), an unknown NMT command
 * (nmt_command), a SYNC counter outside 1..240 (sync_counter), a consumed
 * heartbeat with an undefined state (heartbeat), conflicting RPDO1s before
 * one SYNC (conflict, above), and a frame on one of this drive's own
 * transmit COB-IDs (TPDO1, TPDO2, EMCY, SDO response, heartbeat:
 * own_cob_id), which only a second node with the same id can send. The
 * first five also count in rx_malformed. Frames for other nodes are counted as ignored. Frames
 * that do not fit in the caller's output array are dropped and counted.
 */
#ifndef LINDY_DRIVE402_H
#define LINDY_DRIVE402_H

#include <stdint.h>

#include "canopen/co_defs.h"
#include "robot/robot_params.h"

#define LINDY_DRIVE402_MAX_TX 8 /**< frames one process() call can produce */
/** CiA 402 error code 0x2310, continuous over current (device output side):
 *  the code lindy-plant injects for the scenario's drive_fault. */
#define LINDY_DRIVE402_ERR_OVERCURRENT 0x2310u
#define LINDY_DRIVE402_EMCY_QUEUE 4
/** lindy_drive402_t.comm_errors: the heartbeat consumer's timeout, the RPDO timeout. */
#define LINDY_DRIVE402_COMM_ERR_HEARTBEAT 0x01u
#define LINDY_DRIVE402_COMM_ERR_RPDO      0x02u

//---------------------------------- configuration ------------------------------

/** Emulator configuration; lindy_drive402_cfg_default() fills the defaults. */
typedef struct {
    uint16_t heartbeat_ms;       /**< 0x1017 default; 0 = off; default 100 */
    uint16_t rpdo_event_timer_ms;/**< 0x1400:05 default, RPDO reception timeout; 0 = off (default) */
    uint8_t rpdo_timeout_syncs;  /**< consecutive SYNCs without RPDO1 that fault; 0 = off; default 3 */
    uint8_t tpdo2_every;         /**< 0x1801:02 transmission type, every n-th SYNC, 1..240; default 4 */
    uint8_t tpdo2_stagger;       /**< 1 (default): 0x1801:06 SYNC start value = node id; 0: start value 0 */
    int8_t mode_default;         /**< 0x6060 after reset: 10 (cst, default) or 0 */
    int16_t quick_stop_option;   /**< 0x605A default: 0, 2 (default) or 6 */
    int16_t abort_option;        /**< 0x6007 default, 0..3; default 1 (fault signal) */
    uint32_t hb_consumer;        /**< 0x1016:01 default, LINDY_CO_HB_CONSUMER_ENTRY(); default 0 (unused) */
    uint32_t torque_slope_pm_s;  /**< 0x6087 default, per mille of rated per s, > 0; default 2000000 */
    double torque_tau_s;         /**< torque lag time constant, s; default 0.2e-3; 0 = no lag */
} lindy_drive402_cfg_t;

/** Why a received frame was refused (lindy_drive402_stat_t.rx_bad). */
typedef enum {
    LINDY_DRIVE402_RX_FRAME = 0,     /**< COB-ID beyond 11 bits, dlc > 8 */
    LINDY_DRIVE402_RX_DLC,           /**< wrong length for the object */
    LINDY_DRIVE402_RX_NMT_COMMAND,   /**< unknown NMT command */
    LINDY_DRIVE402_RX_SYNC_COUNTER,  /**< SYNC counter outside 1..240 */
    LINDY_DRIVE402_RX_HEARTBEAT,     /**< consumed heartbeat with a state CiA 301 does not define */
    LINDY_DRIVE402_RX_CONFLICT,      /**< different RPDO1s before one SYNC */
    LINDY_DRIVE402_RX_OWN_COB_ID,    /**< a frame on one of this node's transmit COB-IDs */
    LINDY_DRIVE402_RX_REASONS
} lindy_drive402_rx_reason_t;

//---------------------------------- state --------------------------------------

/** Diagnostic counters. */
typedef struct {
    uint32_t rx_frames;        /**< every frame handed to rx() */
    uint32_t rx_malformed;     /**< rx_bad frame + dlc + nmt_command + sync_counter + heartbeat */
    uint32_t rx_bad[LINDY_DRIVE402_RX_REASONS]; /**< refused frames (conflict: SYNC windows) */
    uint32_t rx_ignored;       /**< valid frames not for this node */
    uint32_t rx_overwritten;   /**< SDO / NMT mailbox overwritten before it was used */
    uint32_t rx_repeated;      /**< RPDO1 received again, same bytes, before the SYNC */
    uint32_t sync_overrun;     /**< SYNCs lost because two arrived between process() calls */
    uint32_t rx_not_allowed;   /**< PDO or SDO received in an NMT state that ignores it */
    uint32_t tx_dropped;       /**< frames that did not fit the output array, or EMCY while stopped */
    uint32_t rpdo_timeouts;
    uint32_t hb_timeouts;      /**< heartbeat consumer timeouts (0x1016) */
    uint32_t hb_consumed;      /**< heartbeats of the consumed producer taken */
    uint32_t sdo_aborts;
    uint32_t syncs;            /**< SYNCs handled in operational */
    uint32_t faults_injected;  /**< lindy_drive402_inject_fault() calls that raised a fault */
} lindy_drive402_stat_t;

/** Receive mailboxes: rx() copies into them and sets the flags, process() consumes. */
typedef struct {
    uint8_t nmt_ready, nmt_cmd;
    uint8_t rpdo_ready;
    uint8_t rpdo_conflict;      /**< another, different RPDO1 came in the same SYNC window */
    uint8_t rpdo[4];
    uint32_t rpdo_count;        /**< RPDO1 frames received in total */
    int64_t rpdo_last_us;       /**< time of the last RPDO1 */
    uint8_t sync_ready;
    uint8_t sync_has_counter, sync_counter;
    uint8_t sync_has_rpdo;      /**< one RPDO1 (or identical copies) arrived before this SYNC: its data is in sync_rpdo */
    uint8_t sync_rpdo[4];
    int64_t sync_us;            /**< arrival time of the SYNC */
    uint8_t sdo_ready;
    lindy_co_frame_t sdo;
    uint8_t hb_ready;           /**< a heartbeat of the consumed producer */
    uint8_t hb_state;           /**< its NMT state byte */
    int64_t hb_us;              /**< its arrival */
} lindy_drive402_rx_t;

/** A segmented SDO download in progress. */
typedef struct {
    uint8_t active;
    uint8_t toggle;             /**< toggle bit the next segment must carry */
    uint16_t index;
    uint8_t sub;
    uint8_t size_known;         /**< the initiate request gave the size */
    uint32_t size;              /**< bytes announced */
    uint8_t len;                /**< bytes received so far */
    uint8_t buf[4];
} lindy_drive402_sdo_seg_t;

/** One emulated drive. Caller-owned; lindy_drive402_init() sets every field. */
typedef struct {
    // constant after init
    uint8_t node_id;
    double gear_ratio;           /**< motor turns per joint turn */
    double peak_nm;              /**< motor side */
    double counts_per_rev;       /**< increments per motor revolution */
    double rated_default_mnm;    /**< 0x6076 default */
    lindy_drive402_cfg_t cfg;

    lindy_drive402_rx_t rx;
    lindy_drive402_sdo_seg_t sdo_seg;

    // NMT and communication objects
    uint8_t nmt;                 /**< lindy_co_nmt_state_t */
    uint8_t boot_pending;
    uint16_t od_1017_heartbeat_ms;
    uint16_t od_1400_event_timer_ms;
    int64_t hb_next_us;
    uint8_t od_1001_error_register;
    uint32_t od_1016_hb_consumer;   /**< 0x1016:01: producer node id << 16 | time ms */
    uint8_t hbc_armed;              /**< the producer's first heartbeat since the entry was written has come */
    uint8_t hbc_timed_out;          /**< the gap is over: reported, until the next heartbeat */
    int64_t hbc_last_us;            /**< the last heartbeat taken */
    uint8_t comm_errors;            /**< communication errors signalled without Fault (0x6007 = 0, 2, 3):
                                         LINDY_DRIVE402_COMM_ERR_* bits */
    uint32_t sync_count;         /**< SYNCs since entering operational */
    uint8_t rpdo_monitoring;
    uint8_t rpdo_timeout_latched;
    uint8_t rpdo_missed;         /**< consecutive SYNCs without RPDO1 */
    uint32_t rpdo_seen_count;
    int64_t latch_us;            /**< the SYNC that applied the set-point (first RPDO's arrival before one) */
    int64_t sync_prev_us;        /**< the previous SYNC handled in operational, -1 none */
    int64_t sync_gap_us;         /**< interval between the last two SYNCs, 0 until known */

    // CiA 402 objects
    lindy_co_402_state_t state;
    uint16_t od_603F_error_code;
    uint16_t od_6040_controlword;
    int16_t od_6007_abort_option;
    int16_t od_605A_quick_stop_option;
    uint32_t od_6087_torque_slope;  /**< per mille of rated torque per second */
    int8_t od_6060_mode;
    int8_t od_6061_mode_display;
    int32_t od_6064_position;
    int32_t od_606C_velocity;
    int16_t od_6071_target_torque;
    uint16_t od_6072_max_torque;
    uint32_t od_6076_rated_torque_mnm;
    int16_t od_6077_torque_actual;
    uint8_t limit_active;

    // torque lag: tau(t) = target + (tau0 - target) exp(-(t - t0) / T), motor side
    int64_t seg_t0_us;
    double seg_tau0_nm;
    double seg_target_nm;
    // quick stop ramp: |tau| falls from |qs_tau0| at qs_t0 with the slope 0x6087, motor side
    int64_t qs_t0_us;
    double qs_tau0_nm;

    // per-process context
    int64_t now_us;
    double q_rad, qd_radps;      /**< joint side, as last passed to process() */
    lindy_co_frame_t emcy_q[LINDY_DRIVE402_EMCY_QUEUE];
    int emcy_n;

    lindy_drive402_stat_t stat;
} lindy_drive402_t;

//---------------------------------- API ----------------------------------------

/** Fills the defaults documented at lindy_drive402_cfg_t. */
void lindy_drive402_cfg_default(lindy_drive402_cfg_t *cfg);

/** Sets up a drive for node_id 1..127 with the actuator's parameters; cfg may
 *  be NULL for the defaults. The drive is in NMT initialising; the first
 *  process() sends the boot-up message.
 *  @retval 0 ok   @retval -1 NULL pointer, bad node id or actuator parameters
 *  @retval -2 a configuration value out of range */
int lindy_drive402_init(lindy_drive402_t *d, uint8_t node_id, const lindy_actuator_params_t *act,
                        const lindy_drive402_cfg_t *cfg);

/** Receives one frame at time now_us: validates, copies into a mailbox and
 *  flags it. Returns 1 when taken, 0 when not for this node, -1 malformed. */
int lindy_drive402_rx(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us);

/** Handles everything received since the last call and runs the timers.
 *  q_joint_rad, qd_joint_radps: the joint's position and velocity now.
 *  Writes up to out_cap frames to out (transmit order) and their count to *n_out.
 *  Returns 0, or -1 on a NULL argument. */
int lindy_drive402_process(lindy_drive402_t *d, int64_t now_us, double q_joint_rad, double qd_joint_radps,
                           lindy_co_frame_t *out, int out_cap, int *n_out);

/** Joint-side torque the plant applies at now_us (lagged, limited; 0 when the
 *  drive produces none), Nm. Pure: does not change the drive. */
double lindy_drive402_torque_nm(const lindy_drive402_t *d, int64_t now_us);

/** Raises an internal fault with CiA 402 error code `code` at now_us (see
 *  "Injected faults" above); the EMCY goes out with the next process().
 *  @retval 0 raised  @retval 1 already in fault reaction or Fault: nothing
 *  changes (a drive reports its first fault)  @retval -1 NULL drive, or
 *  code 0 (0x0000 means "no error") */
int lindy_drive402_inject_fault(lindy_drive402_t *d, uint16_t code, int64_t now_us);

/** The statusword 0x6041 as it reads now. */
uint16_t lindy_drive402_statusword(const lindy_drive402_t *d);

/** Short name of a refusal reason ("dlc", "conflict", ...); "?" out of range. */
const char *lindy_drive402_rx_reason_name(lindy_drive402_rx_reason_t r);

/** Short name of a CiA 402 state ("operation enabled", ...). */
const char *lindy_drive402_state_name(lindy_co_402_state_t s);

#endif /* LINDY_DRIVE402_H */
