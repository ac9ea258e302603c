/* CANopen constants shared by the drive emulator (sim/drive) and the
 * firmware's CiA 402 master: CiA 301 (communication profile) identifiers,
 * NMT, SDO and EMCY codes, and the CiA 402 (drives and motion control)
 * controlword, statusword and object indices. Values only: no code, no
 * dependencies beyond <stdint.h>, so the header fits any target.
 */
#ifndef LINDY_CO_DEFS_H
#define LINDY_CO_DEFS_H

#include <stdint.h>

//---------------------------------- frame --------------------------------------

/** A CAN 2.0A data frame as the CANopen code sees it. Deliberately independent
 *  of any driver's frame type: an adapter copies id, dlc and data. */
typedef struct {
    uint16_t cob_id;  /**< 11-bit identifier, 0..0x7FF */
    uint8_t dlc;      /**< 0..8 */
    uint8_t data[8];
} lindy_co_frame_t;

#define LINDY_CO_COB_ID_MAX 0x7FFu /**< largest 11-bit identifier */
#define LINDY_CO_NODE_ID_MIN 1u
#define LINDY_CO_NODE_ID_MAX 127u

//---------------------------------- CiA 301 pre-defined connection set ---------

/* COB-ID = function code base + node id (CiA 301, pre-defined connection set). */
#define LINDY_CO_COB_NMT       0x000u /**< NMT module control, master -> all */
#define LINDY_CO_COB_SYNC      0x080u /**< SYNC, no node id */
#define LINDY_CO_COB_EMCY      0x080u /**< + node id, 0x081..0x0FF */
#define LINDY_CO_COB_TPDO1     0x180u
#define LINDY_CO_COB_RPDO1     0x200u
#define LINDY_CO_COB_TPDO2     0x280u
#define LINDY_CO_COB_RPDO2     0x300u
#define LINDY_CO_COB_TPDO3     0x380u
#define LINDY_CO_COB_RPDO3     0x400u
#define LINDY_CO_COB_TPDO4     0x480u
#define LINDY_CO_COB_RPDO4     0x500u
#define LINDY_CO_COB_SDO_TX    0x580u /**< + node id: server -> client (responses) */
#define LINDY_CO_COB_SDO_RX    0x600u /**< + node id: client -> server (requests) */
#define LINDY_CO_COB_HEARTBEAT 0x700u /**< + node id: NMT error control (boot-up, heartbeat) */

/** Bit 31 of a PDO COB-ID entry (sub-index 1 of 0x14xx/0x18xx): PDO not valid. */
#define LINDY_CO_PDO_COB_INVALID 0x80000000u

//---------------------------------- NMT ----------------------------------------

/* NMT command specifiers (byte 0 of COB-ID 0; byte 1 is the node id, 0 = all). */
#define LINDY_CO_NMT_CMD_START       0x01u /**< enter operational */
#define LINDY_CO_NMT_CMD_STOP        0x02u /**< enter stopped */
#define LINDY_CO_NMT_CMD_PREOP       0x80u /**< enter pre-operational */
#define LINDY_CO_NMT_CMD_RESET_NODE  0x81u /**< reset application (and communication) */
#define LINDY_CO_NMT_CMD_RESET_COMM  0x82u /**< reset communication */

/** NMT states as carried in heartbeat and boot-up messages. */
typedef enum {
    LINDY_CO_NMT_INITIALISING = 0x00, /**< the boot-up message carries this value */
    LINDY_CO_NMT_STOPPED = 0x04,
    LINDY_CO_NMT_OPERATIONAL = 0x05,
    LINDY_CO_NMT_PRE_OPERATIONAL = 0x7F
} lindy_co_nmt_state_t;

//---------------------------------- SDO (expedited) ----------------------------

/* Byte 0 of an SDO frame: command specifier in bits 7..5, then n (bits 3..2,
 * number of unused data bytes), e (bit 1, expedited) and s (bit 0, size
 * indicated). ccs = client command specifier, scs = server command specifier. */
#define LINDY_CO_SDO_CS_MASK            0xE0u
#define LINDY_CO_SDO_CCS_DOWNLOAD_SEG   0x00u /**< ccs 0: download segment */
#define LINDY_CO_SDO_CCS_DOWNLOAD_INIT  0x20u /**< ccs 1: initiate download (write) */
#define LINDY_CO_SDO_CCS_UPLOAD_INIT    0x40u /**< ccs 2: initiate upload (read) */
#define LINDY_CO_SDO_CCS_UPLOAD_SEG     0x60u /**< ccs 3: upload segment */
#define LINDY_CO_SDO_CS_ABORT           0x80u /**< cs 4: abort transfer (both directions) */
#define LINDY_CO_SDO_CCS_BLOCK_UPLOAD   0xA0u /**< ccs 5: block upload */
#define LINDY_CO_SDO_CCS_BLOCK_DOWNLOAD 0xC0u /**< ccs 6: block download */
#define LINDY_CO_SDO_SCS_UPLOAD_INIT    0x40u /**< scs 2: initiate upload response */
#define LINDY_CO_SDO_SCS_DOWNLOAD_INIT  0x60u /**< scs 3: initiate download response */
#define LINDY_CO_SDO_BIT_EXPEDITED      0x02u /**< e */
#define LINDY_CO_SDO_BIT_SIZE           0x01u /**< s */
#define LINDY_CO_SDO_N_SHIFT            2u
#define LINDY_CO_SDO_N_MASK             0x0Cu

/* SDO abort codes (CiA 301, table "SDO abort codes"). */
#define LINDY_CO_SDO_ABORT_TOGGLE        0x05030000u /**< toggle bit not alternated */
#define LINDY_CO_SDO_ABORT_TIMEOUT       0x05040000u /**< SDO protocol timed out */
#define LINDY_CO_SDO_ABORT_CMD           0x05040001u /**< command specifier not valid or unknown */
#define LINDY_CO_SDO_ABORT_UNSUPPORTED   0x06010000u /**< unsupported access to an object */
#define LINDY_CO_SDO_ABORT_WRITE_ONLY    0x06010001u /**< attempt to read a write only object */
#define LINDY_CO_SDO_ABORT_READ_ONLY     0x06010002u /**< attempt to write a read only object */
#define LINDY_CO_SDO_ABORT_NO_OBJECT     0x06020000u /**< object does not exist in the object dictionary */
#define LINDY_CO_SDO_ABORT_NO_MAP        0x06040041u /**< object cannot be mapped to the PDO */
#define LINDY_CO_SDO_ABORT_PARAM_INCOMP  0x06040043u /**< general parameter incompatibility */
#define LINDY_CO_SDO_ABORT_HW            0x06060000u /**< access failed due to a hardware error */
#define LINDY_CO_SDO_ABORT_TYPE_LEN      0x06070010u /**< data type does not match, length of service parameter does not match */
#define LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH 0x06070012u /**< length of service parameter too high */
#define LINDY_CO_SDO_ABORT_TYPE_LEN_LOW  0x06070013u /**< length of service parameter too low */
#define LINDY_CO_SDO_ABORT_NO_SUB        0x06090011u /**< sub-index does not exist */
#define LINDY_CO_SDO_ABORT_VALUE_RANGE   0x06090030u /**< invalid value for parameter (download only) */
#define LINDY_CO_SDO_ABORT_VALUE_HIGH    0x06090031u /**< value of parameter written too high */
#define LINDY_CO_SDO_ABORT_VALUE_LOW     0x06090032u /**< value of parameter written too low */
#define LINDY_CO_SDO_ABORT_GENERAL       0x08000000u /**< general error */
#define LINDY_CO_SDO_ABORT_DEVICE_STATE  0x08000022u /**< data cannot be transferred because of the present device state */

//---------------------------------- EMCY ---------------------------------------

/* Emergency error codes (CiA 301 table "Emergency error codes", CiA 402 additions). */
#define LINDY_CO_EMCY_NO_ERROR        0x0000u /**< error reset or no error */
#define LINDY_CO_EMCY_GENERIC         0x1000u
#define LINDY_CO_EMCY_COMM            0x8100u /**< communication, generic */
#define LINDY_CO_EMCY_HEARTBEAT       0x8130u /**< life guard error or heartbeat error */
#define LINDY_CO_EMCY_PDO_LENGTH      0x8210u /**< PDO not processed due to length error */
#define LINDY_CO_EMCY_PDO_LENGTH_EXC  0x8220u /**< PDO length exceeded */
#define LINDY_CO_EMCY_RPDO_TIMEOUT    0x8250u /**< RPDO timeout */

/* Error register 0x1001 bits (CiA 301). Bit 0 is set while any error is present. */
#define LINDY_CO_ERR_REG_GENERIC     0x01u
#define LINDY_CO_ERR_REG_CURRENT     0x02u
#define LINDY_CO_ERR_REG_VOLTAGE     0x04u
#define LINDY_CO_ERR_REG_TEMPERATURE 0x08u
#define LINDY_CO_ERR_REG_COMM        0x10u
#define LINDY_CO_ERR_REG_PROFILE     0x20u
#define LINDY_CO_ERR_REG_MANUFACTURER 0x80u

//---------------------------------- object indices -----------------------------

/* CiA 301 communication profile area. */
#define LINDY_CO_OD_1000_DEVICE_TYPE     0x1000u
#define LINDY_CO_OD_1001_ERROR_REGISTER  0x1001u
#define LINDY_CO_OD_1014_COB_ID_EMCY     0x1014u /**< COB-ID EMCY, bit 31 set: no EMCY */
#define LINDY_CO_OD_1016_CONSUMER_HB     0x1016u /**< consumer heartbeat time, sub 1..: node id << 16 | ms */
#define LINDY_CO_OD_1017_HEARTBEAT_MS    0x1017u /**< producer heartbeat time, ms, 0 = off */
#define LINDY_CO_OD_1018_IDENTITY        0x1018u
#define LINDY_CO_OD_1400_RPDO1_COMM      0x1400u
#define LINDY_CO_OD_1600_RPDO1_MAP       0x1600u
#define LINDY_CO_OD_1800_TPDO1_COMM      0x1800u
#define LINDY_CO_OD_1801_TPDO2_COMM      0x1801u
#define LINDY_CO_OD_1A00_TPDO1_MAP       0x1A00u
#define LINDY_CO_OD_1A01_TPDO2_MAP       0x1A01u

/* Sub-indices of the PDO communication parameter records (0x14xx, 0x18xx). */
#define LINDY_CO_PDO_COMM_SUB_COB_ID      1u
#define LINDY_CO_PDO_COMM_SUB_TRANS_TYPE  2u
#define LINDY_CO_PDO_COMM_SUB_INHIBIT     3u /**< TPDO only, 100 us */
#define LINDY_CO_PDO_COMM_SUB_EVENT_TIMER 5u /**< ms; for an RPDO, the reception timeout */
#define LINDY_CO_PDO_COMM_SUB_SYNC_START  6u /**< TPDO only */

/** A PDO mapping entry: index << 16 | sub-index << 8 | length in bits. */
/** A 0x1016 entry [301 "Consumer heartbeat time"]: bits 31..24 reserved (0),
 *  23..16 the producer's node id, 15..0 the time in ms; time 0 or a node id
 *  0 or above 127 leaves the entry unused. */
#define LINDY_CO_HB_CONSUMER_ENTRY(node_id, ms) (((uint32_t)(node_id) << 16) | (uint32_t)(uint16_t)(ms))
#define LINDY_CO_HB_CONSUMER_RESERVED 0xFF000000u

#define LINDY_CO_PDO_MAP_ENTRY(index, sub, bits) \
    (((uint32_t)(index) << 16) | ((uint32_t)(sub) << 8) | (uint32_t)(bits))

/* CiA 402 device profile area. */
#define LINDY_CO_OD_6007_ABORT_CONNECTION  0x6007u /**< abort connection option code, INTEGER16 */
#define LINDY_CO_OD_603F_ERROR_CODE        0x603Fu
#define LINDY_CO_OD_6040_CONTROLWORD       0x6040u
#define LINDY_CO_OD_6041_STATUSWORD        0x6041u
#define LINDY_CO_OD_605A_QUICK_STOP_OPTION 0x605Au
#define LINDY_CO_OD_6060_MODES_OF_OPERATION 0x6060u
#define LINDY_CO_OD_6061_MODES_DISPLAY     0x6061u
#define LINDY_CO_OD_6064_POSITION_ACTUAL   0x6064u /**< increments */
#define LINDY_CO_OD_606C_VELOCITY_ACTUAL   0x606Cu /**< increments per second */
#define LINDY_CO_OD_6071_TARGET_TORQUE     0x6071u /**< per mille of rated torque */
#define LINDY_CO_OD_6072_MAX_TORQUE        0x6072u /**< per mille of rated torque */
#define LINDY_CO_OD_6076_RATED_TORQUE      0x6076u /**< mNm */
#define LINDY_CO_OD_6077_TORQUE_ACTUAL     0x6077u /**< per mille of rated torque */
#define LINDY_CO_OD_6087_TORQUE_SLOPE      0x6087u /**< per mille of rated torque per second */
#define LINDY_CO_OD_6502_SUPPORTED_MODES   0x6502u

/** Device type 0x1000 of a CiA 402 servo drive: profile 402 in the low word,
 *  additional information 0x0002 (servo drive) in the high word. */
#define LINDY_CO_DEVICE_TYPE_402_SERVO 0x00020192u

//---------------------------------- CiA 402 controlword ------------------------

#define LINDY_CO_CW_SWITCH_ON        0x0001u /**< bit 0 */
#define LINDY_CO_CW_ENABLE_VOLTAGE   0x0002u /**< bit 1 */
#define LINDY_CO_CW_QUICK_STOP       0x0004u /**< bit 2, active low: 0 requests quick stop */
#define LINDY_CO_CW_ENABLE_OPERATION 0x0008u /**< bit 3 */
#define LINDY_CO_CW_FAULT_RESET      0x0080u /**< bit 7, acts on the rising edge */
#define LINDY_CO_CW_HALT             0x0100u /**< bit 8 */

/* Device control commands (CiA 402 "command coding"): a command matches when
 * (controlword & mask) == value. */
#define LINDY_CO_CW_CMD_SHUTDOWN             0x0006u
#define LINDY_CO_CW_CMD_SHUTDOWN_MASK        0x0087u
#define LINDY_CO_CW_CMD_SWITCH_ON            0x0007u
#define LINDY_CO_CW_CMD_SWITCH_ON_MASK       0x008Fu
#define LINDY_CO_CW_CMD_DISABLE_VOLTAGE      0x0000u
#define LINDY_CO_CW_CMD_DISABLE_VOLTAGE_MASK 0x0082u
#define LINDY_CO_CW_CMD_QUICK_STOP           0x0002u
#define LINDY_CO_CW_CMD_QUICK_STOP_MASK      0x0086u
#define LINDY_CO_CW_CMD_DISABLE_OPERATION    0x0007u
#define LINDY_CO_CW_CMD_DISABLE_OPERATION_MASK 0x008Fu
#define LINDY_CO_CW_CMD_ENABLE_OPERATION     0x000Fu
#define LINDY_CO_CW_CMD_ENABLE_OPERATION_MASK 0x008Fu
#define LINDY_CO_CW_CMD_FAULT_RESET          0x0080u /**< the 0 -> 1 transition of bit 7 */

//---------------------------------- CiA 402 statusword -------------------------

#define LINDY_CO_SW_READY_TO_SWITCH_ON 0x0001u /**< bit 0 */
#define LINDY_CO_SW_SWITCHED_ON        0x0002u /**< bit 1 */
#define LINDY_CO_SW_OPERATION_ENABLED  0x0004u /**< bit 2 */
#define LINDY_CO_SW_FAULT              0x0008u /**< bit 3 */
#define LINDY_CO_SW_VOLTAGE_ENABLED    0x0010u /**< bit 4 */
#define LINDY_CO_SW_QUICK_STOP         0x0020u /**< bit 5, active low: 0 while quick stopping */
#define LINDY_CO_SW_SWITCH_ON_DISABLED 0x0040u /**< bit 6 */
#define LINDY_CO_SW_WARNING            0x0080u /**< bit 7 */
#define LINDY_CO_SW_REMOTE             0x0200u /**< bit 9: controlword is processed */
#define LINDY_CO_SW_TARGET_REACHED     0x0400u /**< bit 10 */
#define LINDY_CO_SW_INTERNAL_LIMIT     0x0800u /**< bit 11: internal limit active */
#define LINDY_CO_SW_CST_FOLLOWING      0x1000u /**< bit 12 in cst: drive follows the command value */

/* State decoding (CiA 402 "state coding"): a state matches when
 * (statusword & mask) == value. */
#define LINDY_CO_SW_STATE_MASK_SHORT        0x004Fu
#define LINDY_CO_SW_STATE_MASK_LONG         0x006Fu
#define LINDY_CO_SW_STATE_NOT_READY         0x0000u /**< short mask */
#define LINDY_CO_SW_STATE_SWITCH_ON_DISABLED 0x0040u /**< short mask */
#define LINDY_CO_SW_STATE_READY_TO_SWITCH_ON 0x0021u /**< long mask */
#define LINDY_CO_SW_STATE_SWITCHED_ON       0x0023u /**< long mask */
#define LINDY_CO_SW_STATE_OPERATION_ENABLED 0x0027u /**< long mask */
#define LINDY_CO_SW_STATE_QUICK_STOP_ACTIVE 0x0007u /**< long mask */
#define LINDY_CO_SW_STATE_FAULT_REACTION    0x000Fu /**< short mask */
#define LINDY_CO_SW_STATE_FAULT             0x0008u /**< short mask */

/** The power drive system states of CiA 402. */
typedef enum {
    LINDY_CO_402_NOT_READY = 0,
    LINDY_CO_402_SWITCH_ON_DISABLED,
    LINDY_CO_402_READY_TO_SWITCH_ON,
    LINDY_CO_402_SWITCHED_ON,
    LINDY_CO_402_OPERATION_ENABLED,
    LINDY_CO_402_QUICK_STOP_ACTIVE,
    LINDY_CO_402_FAULT_REACTION_ACTIVE,
    LINDY_CO_402_FAULT
} lindy_co_402_state_t;

//---------------------------------- CiA 402 modes ------------------------------

/* Modes of operation 0x6060 / 0x6061. */
#define LINDY_CO_MODE_NONE 0
#define LINDY_CO_MODE_PP   1  /**< profile position */
#define LINDY_CO_MODE_PV   3  /**< profile velocity */
#define LINDY_CO_MODE_TQ   4  /**< profile torque */
#define LINDY_CO_MODE_HM   6  /**< homing */
#define LINDY_CO_MODE_CSP  8  /**< cyclic synchronous position */
#define LINDY_CO_MODE_CSV  9  /**< cyclic synchronous velocity */
#define LINDY_CO_MODE_CST  10 /**< cyclic synchronous torque */

/** 0x6502 supported drive modes: bit 9 = cyclic synchronous torque. */
#define LINDY_CO_SUPPORTED_MODE_CST 0x00000200u

/* Quick stop option code 0x605A values the emulated drive supports. */
#define LINDY_CO_QS_OPT_DISABLE     0 /**< disable drive function at once */
#define LINDY_CO_QS_OPT_RAMP        2 /**< ramp the torque to zero (0x6087), then switch on disabled */
#define LINDY_CO_QS_OPT_RAMP_STAY   6 /**< ramp, then stay in quick stop active */

/* Abort connection option code 0x6007 [402 "abort connection option code"]:
 * what the drive does when it loses the connection to its master (NMT state
 * operational left with the power stage on, heartbeat consumer timeout, RPDO
 * timeout). Negative values are manufacturer-specific; none is defined here. */
#define LINDY_CO_ABORT_OPT_NONE            0 /**< no action */
#define LINDY_CO_ABORT_OPT_FAULT           1 /**< fault signal: fault reaction, then Fault */
#define LINDY_CO_ABORT_OPT_DISABLE_VOLTAGE 2 /**< the disable voltage command */
#define LINDY_CO_ABORT_OPT_QUICK_STOP      3 /**< the quick stop command */

#endif /* LINDY_CO_DEFS_H */
