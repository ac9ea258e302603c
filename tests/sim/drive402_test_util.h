/* The test master of the emulated CiA 402 drive's tests (test_drive402*.c),
 * shared so that every file talks to the drive the same way: it plays the
 * controller, sends NMT, SYNC, RPDO1 and SDO frames in the order the firmware
 * does (SYNC first, then the RPDOs of the cycle) and reads what the drive
 * transmits. The actuator is the quattro's: gear 20, rated 1.3 Nm, peak
 * 3.9 Nm, 2^20 counts per motor turn, unless a test sets g_act (the
 * Gough-Stewart's ball-screw slide). One drive per test program (g_m);
 * included after cmocka.h, whose assertions it uses. */
#ifndef LINDY_TEST_DRIVE402_UTIL_H
#define LINDY_TEST_DRIVE402_UTIL_H

#include <stdint.h>
#include <string.h>

#include "canopen/co_defs.h"
#include "canopen/co_sdo.h"
#include "drive/drive402.h"
#include "robot/robot_params.h"
#include "../harness/alloc_count.h"

#define RPDO_DELAY_US 100 /* master's RPDOs follow its SYNC on the bus */
#define NODE 2

//---------------------------------------------------------------- test master

typedef struct {
    lindy_drive402_t d;
    int64_t now_us;
    lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
    int nout;
    int64_t last_sync_us;
    double q, qd;
} master_t;

static master_t g_m;

static const lindy_actuator_params_t *g_act;

static inline const lindy_actuator_params_t *act(void) { return g_act ? g_act : &lindy_params_quattro.leg[0].act; }

static inline void run(void)
{
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(
        lindy_drive402_process(&g_m.d, g_m.now_us, g_m.q, g_m.qd, g_m.out, LINDY_DRIVE402_MAX_TX, &g_m.nout), 0));
}

static inline void send(const lindy_co_frame_t *f) { lindy_drive402_rx(&g_m.d, f, g_m.now_us); }

static inline const lindy_co_frame_t *find(uint16_t cob_id)
{
    for (int i = 0; i < g_m.nout; i++)
        if (g_m.out[i].cob_id == cob_id) return &g_m.out[i];
    return NULL;
}

static inline void nmt(uint8_t cmd, uint8_t node)
{
    lindy_co_frame_t f = { LINDY_CO_COB_NMT, 2, { cmd, node } };
    send(&f);
    run();
}

static inline void sync_only(void)
{
    lindy_co_frame_t f = { LINDY_CO_COB_SYNC, 0, { 0 } };
    g_m.last_sync_us = g_m.now_us;
    send(&f);
    run();
}

static inline void rpdo(uint16_t cw, int16_t torque_pm)
{
    lindy_co_frame_t f = { (uint16_t)(LINDY_CO_COB_RPDO1 + NODE), 4,
                           { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)(uint16_t)torque_pm,
                             (uint8_t)((uint16_t)torque_pm >> 8) } };
    send(&f);
}

/* One controller cycle: advance to the next SYNC, send it, let the drive
 * answer (g_m.out keeps that answer), then send this cycle's RPDO. */
static inline void cycle(uint16_t cw, int16_t torque_pm)
{
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    g_m.now_us += RPDO_DELAY_US;
    rpdo(cw, torque_pm);
}

/* The statusword the drive reported in its TPDO1 of the last SYNC. */
static inline uint16_t tpdo1_sw(void)
{
    const lindy_co_frame_t *f = find(LINDY_CO_COB_TPDO1 + NODE);
    assert_non_null(f);
    return (uint16_t)(f->data[0] | (f->data[1] << 8));
}


/* Sends an SDO request and returns the response's kind. */
static inline lindy_co_sdo_kind_t sdo_xfer(const lindy_co_frame_t *req, lindy_co_sdo_msg_t *resp)
{
    send(req);
    run();
    const lindy_co_frame_t *f = find(LINDY_CO_COB_SDO_TX + NODE);
    if (!f) return LINDY_CO_SDO_INVALID;
    return lindy_co_sdo_parse_response(f, NODE, resp);
}

/* Reads an object; returns 0 or the abort code. */
static inline uint32_t sdo_read(uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size)
{
    lindy_co_frame_t req;
    lindy_co_sdo_msg_t r;
    assert_int_equal(lindy_co_sdo_upload_req(&req, NODE, index, sub), 0);
    lindy_co_sdo_kind_t k = sdo_xfer(&req, &r);
    if (k == LINDY_CO_SDO_ABORT) return r.abort_code;
    assert_int_equal(k, LINDY_CO_SDO_UPLOAD);
    assert_int_equal(r.index, index);
    assert_int_equal(r.sub, sub);
    if (value) *value = r.value;
    if (size) *size = r.size;
    return 0;
}

static inline uint32_t sdo_read_v(uint16_t index, uint8_t sub)
{
    uint32_t v = 0;
    assert_int_equal(sdo_read(index, sub, &v, NULL), 0);
    return v;
}

static inline uint32_t sdo_write(uint16_t index, uint8_t sub, uint32_t value, uint8_t size)
{
    lindy_co_frame_t req;
    lindy_co_sdo_msg_t r;
    assert_int_equal(lindy_co_sdo_download_req(&req, NODE, index, sub, value, size), 0);
    lindy_co_sdo_kind_t k = sdo_xfer(&req, &r);
    if (k == LINDY_CO_SDO_ABORT) return r.abort_code;
    assert_int_equal(k, LINDY_CO_SDO_DOWNLOAD);
    return 0;
}

static inline void master_setup(const lindy_drive402_cfg_t *cfg)
{
    memset(&g_m, 0, sizeof g_m);
    g_m.now_us = 1000000;
    assert_int_equal(lindy_drive402_init(&g_m.d, NODE, act(), cfg), 0);
}

/* Boot, NMT start, and (with enable) shutdown -> switch on -> enable operation. */
static inline void master_start(const lindy_drive402_cfg_t *cfg, int enable)
{
    master_setup(cfg);
    run();
    assert_non_null(find(LINDY_CO_COB_HEARTBEAT + NODE));
    nmt(LINDY_CO_NMT_CMD_START, NODE);
    if (!enable) return;
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_SWITCH_ON, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
}

static inline int sw_is(uint16_t sw, uint16_t mask, uint16_t value) { return (sw & mask) == value; }

static inline double rated_nm(void) { return act()->rated_torque_nm; }
static inline double gear(void) { return act()->gear_ratio; }

static inline void hold_torque(int16_t pm)
{
    for (int i = 0; i < 6; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, pm);
}

#endif
