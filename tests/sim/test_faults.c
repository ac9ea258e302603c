/* Tests of the plant's fault injection (sim/faults.h) on the drives and the
 * bus, each injector on its own (the camera's: test_faults_camera.c):
 *   - the draws: counter-based, seeded, uniform;
 *   - drive_fault: the drive in Fault after the injection, the EMCY it sent
 *     decoded, no second injection, Fault kept until the master's reset;
 *   - can_drop: drop rates within a binomial bound for a fixed seed, only the
 *     PDOs of the target node, only inside the window, repeatable, the
 *     frames of one period drawn apart, a repeated frame drawn apart from
 *     the first;
 *   - bus_silence: the window's boundaries, nothing crossing either way, and
 *     the drives' RPDO timeout taking the torque off;
 *   - nan_torque: left to the controller.
 * Drives are fed the way sim/drive_bus does: frames from the master through
 * the filter's RX side, the drives' frames through its TX side.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "canopen/co_defs.h"
#include "faults.h"
#include "fault_test_util.h"

#define NDRV 4
#define MBOX (2 * NDRV * LINDY_DRIVE402_MAX_TX)

//---------------------------------------------------------------- draws

static void test_draws(void **state)
{
    (void)state;
    const uint64_t h = lindy_faults_hash(1, 2, 3, 4);
    assert_true(h == lindy_faults_hash(1, 2, 3, 4));
    assert_true(h != lindy_faults_hash(2, 2, 3, 4) && h != lindy_faults_hash(1, 3, 3, 4));
    assert_true(h != lindy_faults_hash(1, 2, 4, 4) && h != lindy_faults_hash(1, 2, 3, 5));
    /* uniform in [0, 1): ten bins of 20000 draws each hold 2000 +- 5 sd */
    uint64_t bins[10] = { 0 };
    for (uint64_t i = 0; i < 20000; i++) {
        const double u = lindy_faults_uniform(lindy_faults_hash(9, 1, i / 7, i));
        assert_true(u >= 0 && u < 1);
        bins[(int)(u * 10)]++;
    }
    for (int b = 0; b < 10; b++) assert_binomial(bins[b], 20000, 0.1, 5);
    assert_true(lindy_faults_uniform(0) == 0.0);
    assert_true(lindy_faults_uniform(UINT64_MAX) < 1.0);
}

static void test_init_refuses(void **state)
{
    (void)state;
    lindy_faults_t f;
    lindy_fault_spec_t s = spec(1, LINDY_FAULT_CAN_DROP, 1, 1, 0, 0.5);
    assert_int_equal(lindy_faults_init(&f, &s, 1, 1, 0), -1);
    assert_int_equal(lindy_faults_init(&f, NULL, 1, 1, LINDY_PERIOD_US), -1);
    assert_int_equal(lindy_faults_init(&f, &s, LINDY_FAULT_MAX + 1, 1, LINDY_PERIOD_US), -1);
    s.kind = -1; /* a section without kind */
    assert_int_equal(lindy_faults_init(&f, &s, 1, 1, LINDY_PERIOD_US), -1);
    assert_int_equal(lindy_faults_init(&f, NULL, 0, 1, LINDY_PERIOD_US), 0);
    /* nan_torque is the controller's: accepted, and nothing in the plant acts on it */
    s = spec(1, LINDY_FAULT_NAN_TORQUE, 0, 0, 2, 1);
    faults_one(&f, s, 1);
    lindy_co_frame_t fr = { 0x202, 4, { 0 } };
    assert_int_equal(lindy_faults_can_filter(&f, LINDY_DRIVE_BUS_RX, &fr, 1000), 1);
    lindy_drive402_t d;
    assert_int_equal(lindy_drive402_init(&d, 2, &lindy_params_quattro.leg[1].act, NULL), 0);
    assert_int_equal(lindy_faults_drives(&f, &d, 1, 1000), 0);
    assert_int_equal(d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
}

//---------------------------------------------------------------- drive rig

typedef struct {
    lindy_drive402_t d[NDRV];
    lindy_faults_t f;
    int64_t now_us;
    lindy_co_frame_t mbox[MBOX]; /* what the master received in the last cycle */
    int nm;
    int produced;                /* frames the drives produced in it */
} drv_rig_t;

static drv_rig_t g_dr;

static void rig_rx(drv_rig_t *r, const lindy_co_frame_t *fr)
{
    if (!lindy_faults_can_filter(&r->f, LINDY_DRIVE_BUS_RX, fr, r->now_us)) return;
    for (int i = 0; i < NDRV; i++) lindy_drive402_rx(&r->d[i], fr, r->now_us);
}

/* Every drive's process(); what they send goes through the filter into the master's box. */
static void rig_process(drv_rig_t *r)
{
    for (int i = 0; i < NDRV; i++) {
        lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
        int n = 0;
        assert_int_equal(lindy_drive402_process(&r->d[i], r->now_us, 0.1 * i, 0.0, out, LINDY_DRIVE402_MAX_TX, &n), 0);
        r->produced += n;
        for (int j = 0; j < n; j++)
            if (lindy_faults_can_filter(&r->f, LINDY_DRIVE_BUS_TX, &out[j], r->now_us)) {
                assert_true(r->nm < MBOX);
                r->mbox[r->nm++] = out[j];
            }
    }
}

static const lindy_co_frame_t *mbox_find(const drv_rig_t *r, uint16_t cob)
{
    for (int i = 0; i < r->nm; i++)
        if (r->mbox[i].cob_id == cob) return &r->mbox[i];
    return NULL;
}

/* One period as the plant runs it: drive faults, timers, the SYNC, then the
 * master's RPDOs (they act at the next SYNC). */
static void rig_cycle(drv_rig_t *r, uint16_t cw, int16_t pm)
{
    r->now_us += LINDY_PERIOD_US;
    r->nm = r->produced = 0;
    lindy_faults_drives(&r->f, r->d, NDRV, r->now_us);
    rig_process(r);
    const lindy_co_frame_t sync = { LINDY_CO_COB_SYNC, 0, { 0 } };
    rig_rx(r, &sync);
    rig_process(r);
    for (int i = 0; i < NDRV; i++) {
        const lindy_co_frame_t rp = { (uint16_t)(LINDY_CO_COB_RPDO1 + i + 1), 4,
                                      { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)(uint16_t)pm,
                                        (uint8_t)((uint16_t)pm >> 8) } };
        rig_rx(r, &rp);
    }
}

/* Boot, NMT start, enable with torque pm; the event timer of the RPDO as the master sets it (20 ms). */
static void rig_start(drv_rig_t *r, const lindy_fault_spec_t *specs, int n, int16_t pm)
{
    memset(r, 0, sizeof *r);
    assert_int_equal(lindy_faults_init(&r->f, specs, n, 3, LINDY_PERIOD_US), 0);
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    cfg.rpdo_event_timer_ms = 20;
    for (int i = 0; i < NDRV; i++)
        assert_int_equal(lindy_drive402_init(&r->d[i], (uint8_t)(i + 1), &lindy_params_quattro.leg[i].act, &cfg), 0);
    rig_process(r);
    const lindy_co_frame_t start = { LINDY_CO_COB_NMT, 2, { LINDY_CO_NMT_CMD_START, 0 } };
    rig_rx(r, &start);
    rig_process(r);
    static const uint16_t seq[] = { LINDY_CO_CW_CMD_SHUTDOWN, LINDY_CO_CW_CMD_SWITCH_ON,
                                    LINDY_CO_CW_CMD_ENABLE_OPERATION, LINDY_CO_CW_CMD_ENABLE_OPERATION };
    for (int s = 0; s < 4; s++) rig_cycle(r, seq[s], pm);
    for (int i = 0; i < NDRV; i++) assert_int_equal(r->d[i].state, LINDY_CO_402_OPERATION_ENABLED);
}

static uint16_t tpdo1_sw(const drv_rig_t *r, int node)
{
    const lindy_co_frame_t *t = mbox_find(r, (uint16_t)(LINDY_CO_COB_TPDO1 + node));
    assert_non_null(t);
    return (uint16_t)(t->data[0] | t->data[1] << 8);
}

//---------------------------------------------------------------- drive_fault

static void test_drive_fault(void **state)
{
    (void)state;
    drv_rig_t *r = &g_dr;
    const lindy_fault_spec_t s = spec(1, LINDY_FAULT_DRIVE_FAULT, 0.1, 0, 2, 1);
    rig_start(r, &s, 1, 300);
    while (r->now_us + LINDY_PERIOD_US < 100000) rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
    assert_true(lindy_drive402_torque_nm(&r->d[1], r->now_us) > 0.1);
    assert_int_equal(r->f.cnt[0].fired, 0);
    rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 300); /* t = 0.100 s */
    assert_int_equal(r->now_us, 100000);
    assert_int_equal(r->f.cnt[0].fired, 1);
    assert_int_equal(r->f.fired_us[0], 100000);
    /* the EMCY: 0x080 + node, [code LE, error register, 5 x 0] */
    const lindy_co_frame_t *e = mbox_find(r, LINDY_CO_COB_EMCY + 2);
    assert_non_null(e);
    assert_int_equal(e->dlc, 8);
    assert_int_equal(e->data[0] | e->data[1] << 8, 0x2310);
    assert_int_equal(e->data[2], LINDY_CO_ERR_REG_GENERIC | LINDY_CO_ERR_REG_CURRENT);
    for (int b = 3; b < 8; b++) assert_int_equal(e->data[b], 0);
    for (int node = 1; node <= NDRV; node++)
        if (node != 2) assert_null(mbox_find(r, (uint16_t)(LINDY_CO_COB_EMCY + node)));
    /* the fault reaction removes the torque; the master's enable does not bring it back */
    for (int k = 0; k < 100; k++) rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
    assert_int_equal(r->d[1].state, LINDY_CO_402_FAULT);
    assert_int_equal(r->d[1].od_603F_error_code, 0x2310);
    assert_true(tpdo1_sw(r, 2) & LINDY_CO_SW_FAULT);
    assert_true(lindy_drive402_torque_nm(&r->d[1], r->now_us) == 0.0);
    assert_null(mbox_find(r, LINDY_CO_COB_EMCY + 2)); /* one EMCY, one injection */
    assert_int_equal(r->d[1].stat.faults_injected, 1);
    assert_int_equal(r->f.cnt[0].fired, 1);
    for (int i = 0; i < NDRV; i++)
        if (i != 1) assert_int_equal(r->d[i].state, LINDY_CO_402_OPERATION_ENABLED);
    /* the master's fault reset (bit 7 edge) clears it, with EMCY 0x0000 */
    rig_cycle(r, LINDY_CO_CW_FAULT_RESET, 0);
    rig_cycle(r, LINDY_CO_CW_FAULT_RESET, 0);
    assert_int_equal(r->d[1].state, LINDY_CO_402_SWITCH_ON_DISABLED);
    e = mbox_find(r, LINDY_CO_COB_EMCY + 2);
    assert_non_null(e);
    assert_int_equal(e->data[0] | e->data[1] << 8, 0);
}

static void test_drive_fault_all_and_refused(void **state)
{
    (void)state;
    drv_rig_t *r = &g_dr;
    const lindy_fault_spec_t s[2] = { spec(1, LINDY_FAULT_DRIVE_FAULT, 0.02, 0, 0, 1),
                                      spec(2, LINDY_FAULT_DRIVE_FAULT, 0.03, 0, 3, 1) };
    rig_start(r, s, 2, 100);
    for (int k = 0; k < 20; k++) rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 100);
    assert_int_equal(r->f.cnt[0].fired, NDRV);
    assert_int_equal(r->f.cnt[1].fired, 0);
    assert_int_equal(r->f.cnt[1].refused, 1); /* drive 3 was in Fault already */
    for (int i = 0; i < NDRV; i++) assert_int_equal(r->d[i].state, LINDY_CO_402_FAULT);
    assert_int_equal(lindy_drive402_inject_fault(NULL, 0x2310, 0), -1);
    assert_int_equal(lindy_drive402_inject_fault(&r->d[0], 0, 0), -1);
    assert_int_equal(lindy_drive402_inject_fault(&r->d[0], 0x2310, r->now_us), 1);
}

//---------------------------------------------------------------- bus_silence

static int pass(lindy_faults_t *f, lindy_drive_bus_dir_t dir, uint16_t cob, int64_t t_us)
{
    const lindy_co_frame_t fr = { cob, 0, { 0 } };
    return lindy_faults_can_filter(f, dir, &fr, t_us);
}

static void test_silence_window(void **state)
{
    (void)state;
    lindy_faults_t f;
    faults_one(&f, spec(4, LINDY_FAULT_BUS_SILENCE, 0.5, 0.1, 0, 1), 1);
    static const uint16_t cobs[] = { 0x000, 0x080, 0x082, 0x182, 0x202, 0x282, 0x582, 0x602, 0x702 };
    const int n = (int)(sizeof cobs / sizeof cobs[0]);
    for (int d = 0; d < 2; d++)
        for (int i = 0; i < n; i++) {
            const lindy_drive_bus_dir_t dir = (lindy_drive_bus_dir_t)d;
            assert_int_equal(pass(&f, dir, cobs[i], 499999), 1);
            assert_int_equal(pass(&f, dir, cobs[i], 500000), 0);
            assert_int_equal(pass(&f, dir, cobs[i], 599999), 0);
            assert_int_equal(pass(&f, dir, cobs[i], 600000), 1);
        }
    assert_int_equal(f.cnt[0].rx_dropped, 2 * n);
    assert_int_equal(f.cnt[0].tx_dropped, 2 * n);
    /* duration 0: to the end of the run */
    faults_one(&f, spec(4, LINDY_FAULT_BUS_SILENCE, 0.5, 0, 0, 1), 1);
    assert_int_equal(pass(&f, LINDY_DRIVE_BUS_RX, 0x080, 499999), 1);
    assert_int_equal(pass(&f, LINDY_DRIVE_BUS_RX, 0x080, 3600000000LL), 0);
}

static void test_silence_removes_torque(void **state)
{
    (void)state;
    drv_rig_t *r = &g_dr;
    const lindy_fault_spec_t s = spec(1, LINDY_FAULT_BUS_SILENCE, 0.1, 0.05, 0, 1);
    rig_start(r, &s, 1, 500);
    while (r->now_us + LINDY_PERIOD_US < 100000) rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    const double held = lindy_drive402_torque_nm(&r->d[0], r->now_us);
    assert_true(held > 0.5);
    int produced = 0, cycles = 0;
    while (r->now_us + LINDY_PERIOD_US < 150000) {
        rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
        assert_int_equal(r->nm, 0); /* nothing leaves the plant */
        produced += r->produced;
        cycles++;
        if (r->now_us == 110000) {
            /* no SYNC, no RPDO for 10 ms: the last set-point still acts */
            assert_int_equal(r->d[0].state, LINDY_CO_402_OPERATION_ENABLED);
            assert_true(fabs(lindy_drive402_torque_nm(&r->d[0], r->now_us) - held) < 1e-9);
        }
    }
    assert_int_equal(cycles, 25);
    /* the RPDO timeout (20 ms event timer) took the torque off, as on a cut cable */
    for (int i = 0; i < NDRV; i++) {
        assert_int_equal(r->d[i].state, LINDY_CO_402_FAULT);
        assert_int_equal(r->d[i].od_603F_error_code, LINDY_CO_EMCY_RPDO_TIMEOUT);
        assert_int_equal(r->d[i].stat.rpdo_timeouts, 1);
        assert_int_equal(r->d[i].stat.syncs, 4 + (100000 - 10000) / LINDY_PERIOD_US); /* none during the window */
        assert_true(lindy_drive402_torque_nm(&r->d[i], r->now_us) == 0.0);
    }
    /* counted: every SYNC and RPDO of the 25 periods, every frame the drives made */
    assert_int_equal(r->f.cnt[0].rx_dropped, 25 * (1 + NDRV));
    assert_int_equal(r->f.cnt[0].tx_dropped, produced);
    assert_true(produced >= NDRV); /* their EMCYs at least */
    /* after the window the drives are heard again, in Fault */
    rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_int_equal(r->now_us, 150000);
    for (int node = 1; node <= NDRV; node++) assert_true(tpdo1_sw(r, node) & LINDY_CO_SW_FAULT);
}

//---------------------------------------------------------------- can_drop

static void test_can_drop_rate(void **state)
{
    (void)state;
    lindy_faults_t f, g, h;
    const double rate = 0.05;
    faults_one(&f, spec(2, LINDY_FAULT_CAN_DROP, 1.0, 10.0, 0, rate), 7);
    faults_one(&g, spec(2, LINDY_FAULT_CAN_DROP, 1.0, 10.0, 0, rate), 7);
    faults_one(&h, spec(2, LINDY_FAULT_CAN_DROP, 1.0, 10.0, 0, rate), 8);
    uint64_t in_rx = 0, in_tx = 0, drop_rx = 0, drop_tx = 0, out_drops = 0, differ = 0, both = 0;
    for (int64_t k = 0; k < 6000; k++) {
        const int64_t t = k * LINDY_PERIOD_US + 150;
        const int inside = t >= 1000000 && t < 11000000;
        for (int node = 1; node <= NDRV; node++) {
            const uint16_t rx = (uint16_t)(0x200 + node), tx[2] = { (uint16_t)(0x180 + node), (uint16_t)(0x280 + node) };
            const int a = !pass(&f, LINDY_DRIVE_BUS_RX, rx, t);
            differ += a != !pass(&h, LINDY_DRIVE_BUS_RX, rx, t);
            assert_int_equal(a, !pass(&g, LINDY_DRIVE_BUS_RX, rx, t));
            in_rx += inside;
            drop_rx += a;
            for (int j = 0; j < 2; j++) {
                const int b = !pass(&f, LINDY_DRIVE_BUS_TX, tx[j], t);
                assert_int_equal(b, !pass(&g, LINDY_DRIVE_BUS_TX, tx[j], t));
                both += j == 0 && a && b;
                in_tx += inside;
                drop_tx += b;
                out_drops += b && !inside;
            }
            out_drops += a && !inside;
            /* frames that are not PDOs cross untouched */
            static const uint16_t other[] = { 0x000, 0x080 };
            for (int o = 0; o < 2; o++) assert_int_equal(pass(&f, LINDY_DRIVE_BUS_RX, other[o], t), 1);
            assert_int_equal(pass(&f, LINDY_DRIVE_BUS_TX, (uint16_t)(0x080 + node), t), 1);
            assert_int_equal(pass(&f, LINDY_DRIVE_BUS_TX, (uint16_t)(0x580 + node), t), 1);
            assert_int_equal(pass(&f, LINDY_DRIVE_BUS_RX, (uint16_t)(0x600 + node), t), 1);
            assert_int_equal(pass(&f, LINDY_DRIVE_BUS_TX, (uint16_t)(0x700 + node), t), 1);
        }
    }
    print_message("can_drop %.2f: received %llu of %llu dropped, sent %llu of %llu; seed 8 differs on %llu\n", rate,
                  (unsigned long long)drop_rx, (unsigned long long)in_rx, (unsigned long long)drop_tx,
                  (unsigned long long)in_tx, (unsigned long long)differ);
    assert_int_equal(out_drops, 0);
    assert_int_equal(in_rx, 5000 * NDRV);
    assert_binomial(drop_rx, in_rx, rate, 5);
    assert_binomial(drop_tx, in_tx, rate, 5);
    /* a node's RPDO and TPDO1 of one period are drawn apart: both lost as often as p^2 says */
    assert_binomial(both, in_rx, rate * rate, 5);
    assert_int_equal(f.cnt[0].seen, in_rx + in_tx);
    assert_int_equal(f.cnt[0].rx_dropped, drop_rx);
    assert_int_equal(f.cnt[0].tx_dropped, drop_tx);
    assert_true(differ > 100); /* another seed, another pattern */
    /* a frame's fate is its own: the first of its COB-ID in a period gets the
     * same answer whatever else was drawn before it (h has seen none of the
     * frames f and g have) */
    faults_one(&h, spec(2, LINDY_FAULT_CAN_DROP, 1.0, 10.0, 0, rate), 7);
    const int fresh = pass(&h, LINDY_DRIVE_BUS_TX, 0x181, 5000150);
    faults_one(&h, spec(2, LINDY_FAULT_CAN_DROP, 1.0, 10.0, 0, rate), 7);
    for (int node = 2; node <= NDRV; node++) {
        (void)pass(&h, LINDY_DRIVE_BUS_TX, (uint16_t)(0x180 + node), 5000100);
        (void)pass(&h, LINDY_DRIVE_BUS_RX, (uint16_t)(0x200 + node), 5000120);
    }
    (void)pass(&h, LINDY_DRIVE_BUS_RX, 0x201, 5000140);
    assert_int_equal(pass(&h, LINDY_DRIVE_BUS_TX, 0x181, 5000150), fresh);
    assert_int_equal(pass(&g, LINDY_DRIVE_BUS_TX, 0x181, 5000150), fresh);
    /* and a repeat of a frame in the same period is drawn apart from it (the
     * master's second RPDO after a reported loss): both lost as often as p^2 */
    uint64_t first_lost = 0, both_lost = 0;
    for (int64_t k = 0; k < 5000; k++) {
        const int64_t t = 1000000 + k * LINDY_PERIOD_US + 300;
        for (int node = 1; node <= NDRV; node++) {
            const uint16_t rx = (uint16_t)(0x200 + node);
            const int a = !pass(&h, LINDY_DRIVE_BUS_RX, rx, t), b = !pass(&h, LINDY_DRIVE_BUS_RX, rx, t + 50);
            first_lost += a;
            both_lost += a && b;
        }
    }
    assert_binomial(first_lost, 5000 * NDRV, rate, 5);
    assert_binomial(both_lost, 5000 * NDRV, rate * rate, 5);
}

static void test_can_drop_target_and_extremes(void **state)
{
    (void)state;
    lindy_faults_t f;
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0, 0, 3, 0.3), 11);
    uint64_t drops[NDRV + 1] = { 0 };
    for (int64_t k = 0; k < 4000; k++)
        for (int node = 1; node <= NDRV; node++) {
            drops[node] += !pass(&f, LINDY_DRIVE_BUS_RX, (uint16_t)(0x200 + node), k * LINDY_PERIOD_US);
            drops[node] += !pass(&f, LINDY_DRIVE_BUS_TX, (uint16_t)(0x180 + node), k * LINDY_PERIOD_US);
        }
    assert_int_equal(drops[1] + drops[2] + drops[4], 0);
    assert_binomial(drops[3], 8000, 0.3, 5);
    assert_int_equal(f.cnt[0].seen, 8000);
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0, 0, 0, 0.0), 11);
    for (int64_t k = 0; k < 1000; k++) assert_int_equal(pass(&f, LINDY_DRIVE_BUS_TX, 0x182, k * LINDY_PERIOD_US), 1);
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0.01, 0.01, 0, 1.0), 11);
    for (int64_t k = 0; k < 20; k++)
        assert_int_equal(pass(&f, LINDY_DRIVE_BUS_RX, 0x201, k * LINDY_PERIOD_US), !(k >= 5 && k < 10));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_draws),
        cmocka_unit_test(test_init_refuses),
        cmocka_unit_test(test_drive_fault),
        cmocka_unit_test(test_drive_fault_all_and_refused),
        cmocka_unit_test(test_silence_window),
        cmocka_unit_test(test_silence_removes_torque),
        cmocka_unit_test(test_can_drop_rate),
        cmocka_unit_test(test_can_drop_target_and_extremes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
