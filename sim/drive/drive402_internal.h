/* What the five files of the emulated CiA 402 drive share and nothing outside
 * sim/drive/ may use: the transmit cursor, the byte and unit helpers, and the
 * functions one concern calls in another (prefixed lindy_d402_, to keep them
 * apart from the public lindy_drive402_ API). A private header rather than
 * drive402.h, so that splitting the drive by concern added no public surface;
 * the behaviour itself is documented in drive402.h. */
#ifndef LINDY_DRIVE402_INTERNAL_H
#define LINDY_DRIVE402_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "drive/drive402.h"

//---------------------------------- small helpers ------------------------------

typedef struct {
    lindy_co_frame_t *buf;
    int cap, n;
    lindy_drive402_stat_t *stat;
} tx_t;

static inline lindy_co_frame_t *tx_next(tx_t *tx)
{
    if (tx->n >= tx->cap) {
        tx->stat->tx_dropped++;
        return NULL;
    }
    lindy_co_frame_t *f = &tx->buf[tx->n++];
    memset(f, 0, sizeof *f);
    return f;
}

static inline void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static inline uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }

static inline int16_t u16_to_i16(uint16_t u)
{
    return u <= 0x7FFF ? (int16_t)u : (int16_t)(-(int32_t)(0xFFFFu - u) - 1);
}

static inline double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

static inline double rated_nm(const lindy_drive402_t *d) { return (double)d->od_6076_rated_torque_mnm * 1e-3; }

/* Counts a refused frame by its reason (the malformed ones also in
 * rx_malformed) and returns -1, lindy_drive402_rx()'s "malformed". */
static inline int lindy_d402_refuse(lindy_drive402_t *d, lindy_drive402_rx_reason_t r)
{
    d->stat.rx_bad[r]++;
    if (r <= LINDY_DRIVE402_RX_HEARTBEAT) d->stat.rx_malformed++;
    return -1;
}

//---------------------------------- drive402_state.c ---------------------------

/* Starts a new lag segment at t from the torque the motor has then. */
void lindy_d402_seg_restart(lindy_drive402_t *d, int64_t t_us, double target_nm);
/* The clipped set-point of 0x6071, motor side; sets the internal-limit flag. */
double lindy_d402_target_nm(lindy_drive402_t *d);
/* Raises a fault (error code, error register bits, EMCY, fault reaction)
 * unless the drive is already in fault reaction or Fault. */
void lindy_d402_fault_raise(lindy_drive402_t *d, uint16_t code, uint8_t err_reg_bits, int64_t t_us);
/* A new controlword, from an RPDO at SYNC or from an SDO write. */
void lindy_d402_controlword_apply(lindy_drive402_t *d, uint16_t cw, int64_t t_us);
/* Automatic transitions: the end of a quick stop or of a fault reaction. */
void lindy_d402_state_auto(lindy_drive402_t *d, int64_t t_us);
/* Samples the actual-value objects 0x6064, 0x606C, 0x6077 at time t. */
void lindy_d402_actuals_update(lindy_drive402_t *d, int64_t t_us);
/* Sends the queued EMCYs where the NMT state allows, drops and counts them elsewhere. */
void lindy_d402_stage_emcy(lindy_drive402_t *d, tx_t *tx);
/* Queues an EMCY with the error register as it is now. */
void lindy_d402_emcy_queue(lindy_drive402_t *d, uint16_t code);
/* The power stage is on: switched on, operation enabled, quick stop active. */
int lindy_d402_power_on(const lindy_drive402_t *d);
/* A command of the controlword table applied as if received (0x6007 options 2 and 3). */
void lindy_d402_command_disable_voltage(lindy_drive402_t *d, int64_t t_us);
void lindy_d402_command_quick_stop(lindy_drive402_t *d, int64_t t_us);

//---------------------------------- drive402_pdo.c -----------------------------

/* Receive: SYNC latches the RPDO1 received before it; RPDO1 fills the mailbox. */
int lindy_d402_rx_sync(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us);
int lindy_d402_rx_rpdo(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us);
/* 0x1801:06, the SYNC start value of TPDO2. */
uint8_t lindy_d402_tpdo2_sync_start(const lindy_drive402_t *d);
/* The RPDO timeout fault, once until the monitoring is re-armed. */
void lindy_d402_rpdo_timeout(lindy_drive402_t *d, int64_t t_us);
/* Monitoring starts with the first RPDO in operational; a new RPDO re-arms it. */
void lindy_d402_rpdo_watch(lindy_drive402_t *d);
/* The RPDO event timer judged at t: at a SYNC that applied no set-point (at_sync 1) or between SYNCs. */
void lindy_d402_rpdo_deadline(lindy_drive402_t *d, int64_t t_us, int at_sync);
/* Handles the last SYNC received: latched RPDO, automatic transitions, TPDOs. */
void lindy_d402_stage_sync(lindy_drive402_t *d, tx_t *tx);

//---------------------------------- drive402_sdo.c -----------------------------

int lindy_d402_rx_sdo(lindy_drive402_t *d, const lindy_co_frame_t *f);
/* Answers the last SDO request received (segmented download or expedited). */
void lindy_d402_stage_sdo(lindy_drive402_t *d, tx_t *tx);

//---------------------------------- drive402_conn.c ----------------------------

/* The COB-ID of the consumed heartbeat (0x700 + producer id), 0 when the entry is unused. */
uint16_t lindy_d402_hbc_cob_id(const lindy_drive402_t *d);
/* Receive: a heartbeat on that COB-ID, checked and put in its mailbox. */
int lindy_d402_rx_heartbeat(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us);
/* The write of 0x1016:01: checked, then the consumer waits for a first heartbeat. Returns 0 or the abort code. */
uint32_t lindy_d402_hbc_write(lindy_drive402_t *d, uint32_t entry);
/* Communication reset: the consumer entry back to its default, its error gone with it. */
void lindy_d402_hbc_reset(lindy_drive402_t *d);
/* The consumer at d->now_us: the heartbeat received, then the timeout. */
void lindy_d402_hbc_stage(lindy_drive402_t *d);
/* The three connection events of 0x6007 (see drive402.h "Connection loss"). */
void lindy_d402_conn_nmt_left(lindy_drive402_t *d, int64_t t_us);
void lindy_d402_conn_comm_error(lindy_drive402_t *d, uint16_t code, int64_t t_us);
/* The cause of a communication error signalled without Fault has ended. */
void lindy_d402_conn_comm_ok(lindy_drive402_t *d, uint16_t code);

#endif /* LINDY_DRIVE402_INTERNAL_H */
