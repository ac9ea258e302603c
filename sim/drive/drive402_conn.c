/* The emulated drive's side of the connection to its master: the heartbeat
 * consumer of CiA 301 (0x1016) and the abort connection option code of
 * CiA 402 (0x6007), which decides what each way of losing the master does
 * to the power drive system. Apart from drive402.c's NMT slave and
 * drive402_pdo.c's RPDO timer, which detect two of the three events,
 * because the reaction is one rule for all three and must read the same
 * whichever detected it. The behaviour is documented in drive402.h
 * ("Connection loss", "Heartbeat consumer"). */
#include "drive/drive402.h"

#include "drive/drive402_internal.h"

#define HBC_ID(entry) (((entry) >> 16) & 0xFFu)
#define HBC_MS(entry) ((entry) & 0xFFFFu)

//---------------------------------- heartbeat consumer -------------------------

uint16_t lindy_d402_hbc_cob_id(const lindy_drive402_t *d)
{
    const uint32_t id = HBC_ID(d->od_1016_hb_consumer);
    /* CiA 301: time 0, node id 0 or above 127 is an unused entry */
    if (HBC_MS(d->od_1016_hb_consumer) == 0 || id < LINDY_CO_NODE_ID_MIN || id > LINDY_CO_NODE_ID_MAX) return 0;
    return (uint16_t)(LINDY_CO_COB_HEARTBEAT + id);
}

int lindy_d402_rx_heartbeat(lindy_drive402_t *d, const lindy_co_frame_t *f, int64_t now_us)
{
    if (f->dlc != 1) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_DLC);
    const uint8_t s = f->data[0];
    if (s != LINDY_CO_NMT_INITIALISING && s != LINDY_CO_NMT_STOPPED && s != LINDY_CO_NMT_OPERATIONAL &&
        s != LINDY_CO_NMT_PRE_OPERATIONAL)
        return lindy_d402_refuse(d, LINDY_DRIVE402_RX_HEARTBEAT);
    if (d->rx.hb_ready) d->stat.rx_overwritten++;
    d->rx.hb_state = s;
    d->rx.hb_us = now_us;
    d->rx.hb_ready = 1;
    return 1;
}

uint32_t lindy_d402_hbc_write(lindy_drive402_t *d, uint32_t entry)
{
    if (entry & LINDY_CO_HB_CONSUMER_RESERVED) return LINDY_CO_SDO_ABORT_VALUE_RANGE;
    /* neither transport hands a node its own frames: it would time out at once */
    if (HBC_ID(entry) == d->node_id && HBC_MS(entry) != 0) return LINDY_CO_SDO_ABORT_PARAM_INCOMP;
    d->od_1016_hb_consumer = entry;
    d->hbc_armed = 0;
    d->hbc_timed_out = 0;
    d->rx.hb_ready = 0;
    lindy_d402_conn_comm_ok(d, LINDY_CO_EMCY_HEARTBEAT); /* a new entry, a new watch: the old gap is moot */
    return 0;
}

void lindy_d402_hbc_reset(lindy_drive402_t *d)
{
    d->od_1016_hb_consumer = d->cfg.hb_consumer;
    d->hbc_armed = 0;
    d->hbc_timed_out = 0;
    d->rx.hb_ready = 0;
    lindy_d402_conn_comm_ok(d, LINDY_CO_EMCY_HEARTBEAT);
}

/* The heartbeat in the mailbox: a boot-up says the producer restarted, so
 * the watch waits for its first heartbeat again (CiA 301 starts monitoring
 * with the first heartbeat); any other state is the producer alive. */
static void hbc_take(lindy_drive402_t *d)
{
    if (!d->rx.hb_ready) return;
    d->rx.hb_ready = 0;
    d->stat.hb_consumed++;
    if (d->rx.hb_state == LINDY_CO_NMT_INITIALISING) {
        d->hbc_armed = 0;
        return;
    }
    d->hbc_armed = 1;
    d->hbc_last_us = d->rx.hb_us;
    if (!d->hbc_timed_out) return;
    d->hbc_timed_out = 0;
    lindy_d402_conn_comm_ok(d, LINDY_CO_EMCY_HEARTBEAT);
}

void lindy_d402_hbc_stage(lindy_drive402_t *d)
{
    if (!lindy_d402_hbc_cob_id(d)) return;
    hbc_take(d);
    if (!d->hbc_armed || d->hbc_timed_out) return;
    const int64_t limit_us = (int64_t)HBC_MS(d->od_1016_hb_consumer) * 1000;
    if (d->now_us - d->hbc_last_us <= limit_us) return;
    d->hbc_timed_out = 1;
    d->stat.hb_timeouts++;
    lindy_d402_conn_comm_error(d, LINDY_CO_EMCY_HEARTBEAT, d->now_us);
}

//---------------------------------- abort connection option --------------------

static int faulted(const lindy_drive402_t *d)
{
    return d->state == LINDY_CO_402_FAULT || d->state == LINDY_CO_402_FAULT_REACTION_ACTIVE;
}

static uint8_t comm_bit(uint16_t code)
{
    return code == LINDY_CO_EMCY_HEARTBEAT ? LINDY_DRIVE402_COMM_ERR_HEARTBEAT : LINDY_DRIVE402_COMM_ERR_RPDO;
}

/* Options 2 and 3 act as the command they name would, from the state the
 * drive is in (the controlword table decides); 0 does nothing. */
static void abort_command(lindy_drive402_t *d, int64_t t_us)
{
    if (d->od_6007_abort_option == LINDY_CO_ABORT_OPT_DISABLE_VOLTAGE) lindy_d402_command_disable_voltage(d, t_us);
    else if (d->od_6007_abort_option == LINDY_CO_ABORT_OPT_QUICK_STOP) lindy_d402_command_quick_stop(d, t_us);
}

void lindy_d402_conn_nmt_left(lindy_drive402_t *d, int64_t t_us)
{
    if (!lindy_d402_power_on(d)) return;
    if (d->od_6007_abort_option == LINDY_CO_ABORT_OPT_FAULT)
        lindy_d402_fault_raise(d, LINDY_CO_EMCY_COMM, LINDY_CO_ERR_REG_COMM, t_us);
    else abort_command(d, t_us);
}

void lindy_d402_conn_comm_error(lindy_drive402_t *d, uint16_t code, int64_t t_us)
{
    if (d->od_6007_abort_option == LINDY_CO_ABORT_OPT_FAULT) {
        lindy_d402_fault_raise(d, code, LINDY_CO_ERR_REG_COMM, t_us);
        return;
    }
    if (faulted(d)) return; /* a drive reports its first fault */
    d->comm_errors |= comm_bit(code);
    d->od_1001_error_register |= (uint8_t)(LINDY_CO_ERR_REG_GENERIC | LINDY_CO_ERR_REG_COMM);
    lindy_d402_emcy_queue(d, code);
    abort_command(d, t_us);
}

void lindy_d402_conn_comm_ok(lindy_drive402_t *d, uint16_t code)
{
    const uint8_t bit = comm_bit(code);
    if (!(d->comm_errors & bit)) return;
    d->comm_errors &= (uint8_t)~bit;
    if (d->comm_errors || faulted(d)) return; /* Fault keeps its error until the fault reset */
    d->od_1001_error_register = 0;
    lindy_d402_emcy_queue(d, LINDY_CO_EMCY_NO_ERROR);
}
