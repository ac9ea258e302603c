/* The object dictionary of the emulated drive and the SDO server that reads
 * and writes it: the table of objects with their sizes and access, the values
 * the PDO communication and mapping objects report, the range checks on
 * writes, and the segmented download beside the expedited server of
 * hal/canopen/co_sdo. Together, so that the table, the reads and the writes
 * cannot drift apart; hal/canopen/lindy_drive.eds describes the same objects
 * for masters, and tests/sim/test_drive402_sdo.c holds the two together. */
#include "drive/drive402.h"

#include <stddef.h>
#include <string.h>

#include "canopen/co_sdo.h"
#include "drive/drive402_internal.h"

static int8_t u8_to_i8(uint8_t u) { return u <= 0x7F ? (int8_t)u : (int8_t)(-(int)(0xFFu - u) - 1); }

//---------------------------------- object dictionary --------------------------

typedef enum { OD_RO = 0, OD_RW = 1 } od_access_t;

typedef struct {
    uint16_t index;
    uint8_t sub;
    uint8_t size;   /* bytes */
    uint8_t access; /* od_access_t */
} od_entry_t;

static const od_entry_t g_od[] = {
    { LINDY_CO_OD_1000_DEVICE_TYPE, 0, 4, OD_RO },
    { LINDY_CO_OD_1001_ERROR_REGISTER, 0, 1, OD_RO },
    { LINDY_CO_OD_1014_COB_ID_EMCY, 0, 4, OD_RO },
    { LINDY_CO_OD_1016_CONSUMER_HB, 0, 1, OD_RO },
    { LINDY_CO_OD_1016_CONSUMER_HB, 1, 4, OD_RW },
    { LINDY_CO_OD_1017_HEARTBEAT_MS, 0, 2, OD_RW },
    { LINDY_CO_OD_1018_IDENTITY, 0, 1, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 1, 4, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 2, 4, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 3, 4, OD_RO },
    { LINDY_CO_OD_1018_IDENTITY, 4, 4, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 0, 1, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 1, 4, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 2, 1, OD_RO },
    { LINDY_CO_OD_1400_RPDO1_COMM, 5, 2, OD_RW },
    { LINDY_CO_OD_1600_RPDO1_MAP, 0, 1, OD_RO },
    { LINDY_CO_OD_1600_RPDO1_MAP, 1, 4, OD_RO },
    { LINDY_CO_OD_1600_RPDO1_MAP, 2, 4, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 0, 1, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 1, 4, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 2, 1, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 3, 2, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 5, 2, OD_RO },
    { LINDY_CO_OD_1800_TPDO1_COMM, 6, 1, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 0, 1, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 1, 4, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 2, 1, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 3, 2, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 5, 2, OD_RO },
    { LINDY_CO_OD_1801_TPDO2_COMM, 6, 1, OD_RO },
    { LINDY_CO_OD_1A00_TPDO1_MAP, 0, 1, OD_RO },
    { LINDY_CO_OD_1A00_TPDO1_MAP, 1, 4, OD_RO },
    { LINDY_CO_OD_1A00_TPDO1_MAP, 2, 4, OD_RO },
    { LINDY_CO_OD_1A01_TPDO2_MAP, 0, 1, OD_RO },
    { LINDY_CO_OD_1A01_TPDO2_MAP, 1, 4, OD_RO },
    { LINDY_CO_OD_1A01_TPDO2_MAP, 2, 4, OD_RO },
    { LINDY_CO_OD_6007_ABORT_CONNECTION, 0, 2, OD_RW },
    { LINDY_CO_OD_603F_ERROR_CODE, 0, 2, OD_RO },
    { LINDY_CO_OD_6040_CONTROLWORD, 0, 2, OD_RW },
    { LINDY_CO_OD_6041_STATUSWORD, 0, 2, OD_RO },
    { LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, 2, OD_RW },
    { LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, 1, OD_RW },
    { LINDY_CO_OD_6061_MODES_DISPLAY, 0, 1, OD_RO },
    { LINDY_CO_OD_6064_POSITION_ACTUAL, 0, 4, OD_RO },
    { LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0, 4, OD_RO },
    { LINDY_CO_OD_6071_TARGET_TORQUE, 0, 2, OD_RW },
    { LINDY_CO_OD_6072_MAX_TORQUE, 0, 2, OD_RW },
    { LINDY_CO_OD_6076_RATED_TORQUE, 0, 4, OD_RW },
    { LINDY_CO_OD_6077_TORQUE_ACTUAL, 0, 2, OD_RO },
    { LINDY_CO_OD_6087_TORQUE_SLOPE, 0, 4, OD_RW },
    { LINDY_CO_OD_6502_SUPPORTED_MODES, 0, 4, OD_RO },
};
#define OD_N ((int)(sizeof g_od / sizeof g_od[0]))

/* The PDO layout (CiA 301 "PDO mapping"), fixed in this emulator. */
static const uint32_t g_map_1600[2] = { LINDY_CO_PDO_MAP_ENTRY(0x6040, 0, 16), LINDY_CO_PDO_MAP_ENTRY(0x6071, 0, 16) };
static const uint32_t g_map_1A00[2] = { LINDY_CO_PDO_MAP_ENTRY(0x6041, 0, 16), LINDY_CO_PDO_MAP_ENTRY(0x6064, 0, 32) };
static const uint32_t g_map_1A01[2] = { LINDY_CO_PDO_MAP_ENTRY(0x606C, 0, 32), LINDY_CO_PDO_MAP_ENTRY(0x6077, 0, 16) };

static uint32_t od_find(uint16_t index, uint8_t sub, const od_entry_t **e)
{
    int index_seen = 0;
    for (int i = 0; i < OD_N; i++) {
        if (g_od[i].index != index) continue;
        index_seen = 1;
        if (g_od[i].sub == sub) {
            *e = &g_od[i];
            return 0;
        }
    }
    return index_seen ? LINDY_CO_SDO_ABORT_NO_SUB : LINDY_CO_SDO_ABORT_NO_OBJECT;
}

#define PDO_COB_NO_RTR 0x40000000u /* CiA 301 PDO COB-ID bit 30 */

static uint32_t pdo_comm_value(const lindy_drive402_t *d, uint16_t index, uint8_t sub)
{
    uint16_t base = index == LINDY_CO_OD_1400_RPDO1_COMM ? LINDY_CO_COB_RPDO1
                  : index == LINDY_CO_OD_1800_TPDO1_COMM ? LINDY_CO_COB_TPDO1 : LINDY_CO_COB_TPDO2;
    switch (sub) {
    case 0: return index == LINDY_CO_OD_1400_RPDO1_COMM ? 5u : 6u;
    case LINDY_CO_PDO_COMM_SUB_COB_ID:
        /* bit 30 on a TPDO: no RTR allowed, since remote frames get no answer */
        return (uint32_t)base + d->node_id + (index == LINDY_CO_OD_1400_RPDO1_COMM ? 0u : PDO_COB_NO_RTR);
    case LINDY_CO_PDO_COMM_SUB_TRANS_TYPE: return index == LINDY_CO_OD_1801_TPDO2_COMM ? d->cfg.tpdo2_every : 1u;
    case LINDY_CO_PDO_COMM_SUB_EVENT_TIMER: return index == LINDY_CO_OD_1400_RPDO1_COMM ? d->od_1400_event_timer_ms : 0u;
    case LINDY_CO_PDO_COMM_SUB_SYNC_START:
        return index == LINDY_CO_OD_1801_TPDO2_COMM ? lindy_d402_tpdo2_sync_start(d) : 0u;
    default: return 0; /* inhibit time: none */
    }
}

static uint32_t pdo_map_value(uint16_t index, uint8_t sub)
{
    const uint32_t *m = index == LINDY_CO_OD_1600_RPDO1_MAP ? g_map_1600
                      : index == LINDY_CO_OD_1A00_TPDO1_MAP ? g_map_1A00 : g_map_1A01;
    return sub == 0 ? 2u : m[sub - 1];
}

static uint32_t od_value(const lindy_drive402_t *d, uint16_t index, uint8_t sub)
{
    switch (index) {
    case LINDY_CO_OD_1000_DEVICE_TYPE: return LINDY_CO_DEVICE_TYPE_402_SERVO;
    case LINDY_CO_OD_1001_ERROR_REGISTER: return d->od_1001_error_register;
    case LINDY_CO_OD_1014_COB_ID_EMCY: return (uint32_t)LINDY_CO_COB_EMCY + d->node_id; /* bit 31 clear: valid */
    case LINDY_CO_OD_1016_CONSUMER_HB: return sub == 0 ? 1u : d->od_1016_hb_consumer; /* one entry */
    case LINDY_CO_OD_1017_HEARTBEAT_MS: return d->od_1017_heartbeat_ms;
    case LINDY_CO_OD_1018_IDENTITY: /* sub 0 count, vendor 0 (none), product "LD", revision 1, serial = node id */
        return sub == 0 ? 4u : sub == 2 ? 0x4C44u : sub == 3 ? 1u : sub == 4 ? d->node_id : 0u;
    case LINDY_CO_OD_1400_RPDO1_COMM:
    case LINDY_CO_OD_1800_TPDO1_COMM:
    case LINDY_CO_OD_1801_TPDO2_COMM: return pdo_comm_value(d, index, sub);
    case LINDY_CO_OD_1600_RPDO1_MAP:
    case LINDY_CO_OD_1A00_TPDO1_MAP:
    case LINDY_CO_OD_1A01_TPDO2_MAP: return pdo_map_value(index, sub);
    case LINDY_CO_OD_6007_ABORT_CONNECTION: return (uint16_t)d->od_6007_abort_option;
    case LINDY_CO_OD_603F_ERROR_CODE: return d->od_603F_error_code;
    case LINDY_CO_OD_6040_CONTROLWORD: return d->od_6040_controlword;
    case LINDY_CO_OD_6041_STATUSWORD: return lindy_drive402_statusword(d);
    case LINDY_CO_OD_605A_QUICK_STOP_OPTION: return (uint16_t)d->od_605A_quick_stop_option;
    case LINDY_CO_OD_6060_MODES_OF_OPERATION: return (uint8_t)d->od_6060_mode;
    case LINDY_CO_OD_6061_MODES_DISPLAY: return (uint8_t)d->od_6061_mode_display;
    case LINDY_CO_OD_6064_POSITION_ACTUAL: return (uint32_t)d->od_6064_position;
    case LINDY_CO_OD_606C_VELOCITY_ACTUAL: return (uint32_t)d->od_606C_velocity;
    case LINDY_CO_OD_6071_TARGET_TORQUE: return (uint16_t)d->od_6071_target_torque;
    case LINDY_CO_OD_6072_MAX_TORQUE: return d->od_6072_max_torque;
    case LINDY_CO_OD_6076_RATED_TORQUE: return d->od_6076_rated_torque_mnm;
    case LINDY_CO_OD_6077_TORQUE_ACTUAL: return (uint16_t)d->od_6077_torque_actual;
    case LINDY_CO_OD_6087_TORQUE_SLOPE: return d->od_6087_torque_slope;
    case LINDY_CO_OD_6502_SUPPORTED_MODES: return LINDY_CO_SUPPORTED_MODE_CST;
    default: return 0;
    }
}

static uint32_t od_read(void *ctx, uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size)
{
    lindy_drive402_t *d = ctx;
    const od_entry_t *e = NULL;
    uint32_t code = od_find(index, sub, &e);
    if (code) return code;
    *value = od_value(d, index, sub);
    *size = e->size;
    return 0;
}

static uint32_t od_write_value(lindy_drive402_t *d, uint16_t index, uint32_t v)
{
    switch (index) {
    case LINDY_CO_OD_1016_CONSUMER_HB: return lindy_d402_hbc_write(d, v);
    case LINDY_CO_OD_1017_HEARTBEAT_MS:
        d->od_1017_heartbeat_ms = (uint16_t)v;
        d->hb_next_us = d->now_us + (int64_t)d->od_1017_heartbeat_ms * 1000;
        return 0;
    case LINDY_CO_OD_1400_RPDO1_COMM: d->od_1400_event_timer_ms = (uint16_t)v; return 0;
    case LINDY_CO_OD_6007_ABORT_CONNECTION: {
        /* 0..3 are CiA 402's; the negative, manufacturer-specific ones this drive has none of */
        int16_t o = u16_to_i16((uint16_t)v);
        if (o > LINDY_CO_ABORT_OPT_QUICK_STOP) return LINDY_CO_SDO_ABORT_VALUE_HIGH;
        if (o < LINDY_CO_ABORT_OPT_NONE) return LINDY_CO_SDO_ABORT_VALUE_RANGE;
        d->od_6007_abort_option = o;
        return 0;
    }
    case LINDY_CO_OD_6040_CONTROLWORD: lindy_d402_controlword_apply(d, (uint16_t)v, d->now_us); return 0;
    case LINDY_CO_OD_605A_QUICK_STOP_OPTION: {
        int16_t o = u16_to_i16((uint16_t)v);
        if (o != LINDY_CO_QS_OPT_DISABLE && o != LINDY_CO_QS_OPT_RAMP && o != LINDY_CO_QS_OPT_RAMP_STAY)
            return LINDY_CO_SDO_ABORT_VALUE_RANGE;
        d->od_605A_quick_stop_option = o;
        return 0;
    }
    case LINDY_CO_OD_6060_MODES_OF_OPERATION: {
        int8_t m = u8_to_i8((uint8_t)v);
        if (m != LINDY_CO_MODE_NONE && m != LINDY_CO_MODE_CST) return LINDY_CO_SDO_ABORT_VALUE_RANGE;
        d->od_6060_mode = m;
        d->od_6061_mode_display = m; /* mode changes are immediate in this drive */
        return 0;
    }
    case LINDY_CO_OD_6071_TARGET_TORQUE: d->od_6071_target_torque = u16_to_i16((uint16_t)v); return 0;
    case LINDY_CO_OD_6072_MAX_TORQUE: d->od_6072_max_torque = (uint16_t)v; return 0;
    case LINDY_CO_OD_6076_RATED_TORQUE:
        if (v == 0) return LINDY_CO_SDO_ABORT_VALUE_LOW;
        d->od_6076_rated_torque_mnm = v;
        return 0;
    case LINDY_CO_OD_6087_TORQUE_SLOPE: /* 0 would make a quick stop that never ends */
        if (v == 0) return LINDY_CO_SDO_ABORT_VALUE_LOW;
        d->od_6087_torque_slope = v;
        return 0;
    default: return LINDY_CO_SDO_ABORT_READ_ONLY;
    }
}

static uint32_t od_write(void *ctx, uint16_t index, uint8_t sub, uint32_t value, uint8_t size)
{
    lindy_drive402_t *d = ctx;
    const od_entry_t *e = NULL;
    uint32_t code = od_find(index, sub, &e);
    if (code) return code;
    if (e->access != OD_RW) return LINDY_CO_SDO_ABORT_READ_ONLY;
    if (size != 0 && size != e->size) return LINDY_CO_SDO_ABORT_TYPE_LEN;
    if (e->size < 4) value &= (1u << (8u * e->size)) - 1u;
    return od_write_value(d, index, value);
}

//---------------------------------- receive ------------------------------------

int lindy_d402_rx_sdo(lindy_drive402_t *d, const lindy_co_frame_t *f)
{
    if (f->dlc != 8) return lindy_d402_refuse(d, LINDY_DRIVE402_RX_DLC);
    if (d->rx.sdo_ready) d->stat.rx_overwritten++;
    d->rx.sdo = *f;
    d->rx.sdo_ready = 1;
    return 1;
}

//---------------------------------- segmented SDO download ---------------------

#define SDO_SEG_LAST 0x01u   /* c: last segment */
#define SDO_SEG_TOGGLE 0x10u /* t */
#define SDO_SCS_DOWNLOAD_SEG 0x20u /* scs 1: download segment response */

static void sdo_frame(lindy_drive402_t *d, lindy_co_frame_t *f, uint8_t cmd, uint16_t index, uint8_t sub)
{
    memset(f, 0, sizeof *f);
    f->cob_id = (uint16_t)(LINDY_CO_COB_SDO_TX + d->node_id);
    f->dlc = 8;
    f->data[0] = cmd;
    put_u16(&f->data[1], index);
    f->data[3] = sub;
}

static void sdo_seg_abort(lindy_drive402_t *d, lindy_co_frame_t *f, uint32_t code)
{
    lindy_drive402_sdo_seg_t *sg = &d->sdo_seg;
    sdo_frame(d, f, LINDY_CO_SDO_CS_ABORT, sg->index, sg->sub);
    for (int i = 0; i < 4; i++) f->data[4 + i] = (uint8_t)(code >> (8 * i));
    d->stat.sdo_aborts++;
    sg->active = 0;
}

/* Initiate download without the e bit: checks the object now, so that a
 * missing or read-only object is refused before any segment is sent. */
static void sdo_seg_start(lindy_drive402_t *d, const lindy_co_frame_t *req, lindy_co_frame_t *f)
{
    lindy_drive402_sdo_seg_t *sg = &d->sdo_seg;
    memset(sg, 0, sizeof *sg);
    sg->index = get_u16(&req->data[1]);
    sg->sub = req->data[3];
    sg->size_known = (req->data[0] & LINDY_CO_SDO_BIT_SIZE) != 0;
    sg->size = (uint32_t)req->data[4] | (uint32_t)req->data[5] << 8 | (uint32_t)req->data[6] << 16 |
               (uint32_t)req->data[7] << 24;
    const od_entry_t *e = NULL;
    uint32_t code = od_find(sg->index, sg->sub, &e);
    if (!code && e->access != OD_RW) code = LINDY_CO_SDO_ABORT_READ_ONLY;
    if (!code && sg->size_known && sg->size != e->size)
        code = sg->size > e->size ? LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH : LINDY_CO_SDO_ABORT_TYPE_LEN_LOW;
    if (code) {
        sdo_seg_abort(d, f, code);
        return;
    }
    sg->active = 1;
    sdo_frame(d, f, LINDY_CO_SDO_SCS_DOWNLOAD_INIT, sg->index, sg->sub);
}

static void sdo_seg_data(lindy_drive402_t *d, const lindy_co_frame_t *req, lindy_co_frame_t *f)
{
    lindy_drive402_sdo_seg_t *sg = &d->sdo_seg;
    uint8_t cmd = req->data[0];
    uint8_t t = cmd & SDO_SEG_TOGGLE;
    if (t != sg->toggle) {
        sdo_seg_abort(d, f, LINDY_CO_SDO_ABORT_TOGGLE);
        return;
    }
    unsigned n = 7u - ((cmd >> 1) & 7u);
    if (sg->len + n > sizeof sg->buf) {
        sdo_seg_abort(d, f, LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH);
        return;
    }
    memcpy(&sg->buf[sg->len], &req->data[1], n);
    sg->len = (uint8_t)(sg->len + n);
    sg->toggle ^= SDO_SEG_TOGGLE;
    if (!(cmd & SDO_SEG_LAST)) {
        sdo_frame(d, f, (uint8_t)(SDO_SCS_DOWNLOAD_SEG | t), 0, 0);
        f->data[1] = f->data[2] = f->data[3] = 0; /* segment responses carry no multiplexer */
        return;
    }
    if (sg->size_known && sg->len != sg->size) {
        sdo_seg_abort(d, f, sg->len > sg->size ? LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH : LINDY_CO_SDO_ABORT_TYPE_LEN_LOW);
        return;
    }
    uint32_t v = 0;
    for (unsigned i = 0; i < sg->len; i++) v |= (uint32_t)sg->buf[i] << (8 * i);
    uint32_t code = od_write(d, sg->index, sg->sub, v, sg->len);
    if (code) {
        sdo_seg_abort(d, f, code);
        return;
    }
    sg->active = 0;
    sdo_frame(d, f, (uint8_t)(SDO_SCS_DOWNLOAD_SEG | t), 0, 0);
    f->data[1] = f->data[2] = f->data[3] = 0;
}

/* Handles the segmented-download requests; returns 0 for any other request,
 * which the expedited server then answers (and which ends a transfer). */
static int sdo_seg_handle(lindy_drive402_t *d, const lindy_co_frame_t *req, tx_t *tx)
{
    uint8_t cs = req->data[0] & LINDY_CO_SDO_CS_MASK;
    int initiate_seg = cs == LINDY_CO_SDO_CCS_DOWNLOAD_INIT && !(req->data[0] & LINDY_CO_SDO_BIT_EXPEDITED);
    int segment = cs == LINDY_CO_SDO_CCS_DOWNLOAD_SEG && d->sdo_seg.active;
    if (cs == LINDY_CO_SDO_CS_ABORT) d->sdo_seg.active = 0;
    if (!initiate_seg && !segment) {
        d->sdo_seg.active = 0;
        return 0;
    }
    lindy_co_frame_t *f = tx_next(tx);
    lindy_co_frame_t scratch;
    if (!f) f = &scratch; /* the transfer state still advances; the master times out */
    if (initiate_seg) sdo_seg_start(d, req, f);
    else sdo_seg_data(d, req, f);
    return 1;
}

void lindy_d402_stage_sdo(lindy_drive402_t *d, tx_t *tx)
{
    if (!d->rx.sdo_ready) return;
    d->rx.sdo_ready = 0;
    if (d->nmt != LINDY_CO_NMT_PRE_OPERATIONAL && d->nmt != LINDY_CO_NMT_OPERATIONAL) {
        d->stat.rx_not_allowed++;
        return;
    }
    lindy_d402_actuals_update(d, d->now_us);
    if (sdo_seg_handle(d, &d->rx.sdo, tx)) return;
    const lindy_co_sdo_od_t od = { od_read, od_write, d };
    lindy_co_frame_t resp;
    uint32_t abort_code = 0;
    int r = lindy_co_sdo_server_handle(&d->rx.sdo, d->node_id, &od, &resp, &abort_code);
    if (abort_code) d->stat.sdo_aborts++;
    if (r != 1) return;
    lindy_co_frame_t *f = tx_next(tx);
    if (f) *f = resp;
}
