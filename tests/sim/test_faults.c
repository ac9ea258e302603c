/* Tests of the plant's fault injection (sim/faults.h), each injector on its
 * own:
 *   - the draws: counter-based, seeded, uniform;
 *   - drive_fault: the drive in Fault after the injection, the EMCY it sent
 *     decoded, no second injection, Fault kept until the master's reset;
 *   - can_drop: drop rates within a binomial bound for a fixed seed, only the
 *     PDOs of the target node, only inside the window, repeatable;
 *   - bus_silence: the window's boundaries, nothing crossing either way, and
 *     the drives' RPDO timeout taking the torque off;
 *   - camera_blackout: the frames withheld inside the window only;
 *   - frame_corrupt: every corruption rejected by the controller's camera
 *     driver (hal/camera/roi_camera.h) as LINDY_ROICAM_MALFORMED, at the rate
 *     asked for;
 *   - occlusion: on the plant's camera, a window showing the target leg's rod
 *     rendered at the silhouette level, where the core's edge fit finds no
 *     contour (and finds both on the same frame unoccluded).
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

#include "camera/camera_model.h"
#include "camera/roi_camera.h"
#include "canopen/co_defs.h"
#include "faults.h"
#include "plant.h"
#include "vision/edge_fit.h"
#include "vision/edge_kin.h"

#define PERIOD_US 2000
#define NDRV 4
#define ROI 48
#define MBOX (2 * NDRV * LINDY_DRIVE402_MAX_TX)

/* A fault spec, as a parsed section would give it. */
static lindy_fault_spec_t spec(int number, int kind, double at_s, double duration_s, int target, double rate)
{
    lindy_fault_spec_t f;
    lindy_fault_spec_init(&f, number);
    f.kind = kind;
    f.at_s = at_s;
    f.duration_s = duration_s;
    f.target = target;
    f.rate = rate;
    f.given = 1u << LINDY_FAULT_KEY_KIND;
    if (target) f.given |= 1u << LINDY_FAULT_KEY_TARGET;
    if (kind == LINDY_FAULT_CAN_DROP || kind == LINDY_FAULT_FRAME_CORRUPT) f.given |= 1u << LINDY_FAULT_KEY_RATE;
    return f;
}

static void faults_one(lindy_faults_t *f, lindy_fault_spec_t s, uint64_t seed)
{
    assert_int_equal(lindy_faults_init(f, &s, 1, seed, PERIOD_US), 0);
}

/* |k - n p| within z standard deviations of the binomial(n, p). */
static void assert_binomial(uint64_t k, uint64_t n, double p, double z)
{
    const double mean = (double)n * p, sd = sqrt((double)n * p * (1 - p));
    if (fabs((double)k - mean) > z * sd)
        fail_msg("%llu of %llu: expected %.1f +- %.1f (%.0f sd)", (unsigned long long)k, (unsigned long long)n, mean,
                 z * sd, z);
}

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
    assert_int_equal(lindy_faults_init(&f, NULL, 1, 1, PERIOD_US), -1);
    assert_int_equal(lindy_faults_init(&f, &s, LINDY_FAULT_MAX + 1, 1, PERIOD_US), -1);
    s.kind = -1; /* a section without kind */
    assert_int_equal(lindy_faults_init(&f, &s, 1, 1, PERIOD_US), -1);
    assert_int_equal(lindy_faults_init(&f, NULL, 0, 1, PERIOD_US), 0);
    assert_int_equal(lindy_faults_any(&f), 0);
    s = spec(1, LINDY_FAULT_NAN_TORQUE, 1, 0, 2, 1);
    faults_one(&f, s, 1);
    assert_int_equal(lindy_faults_any(&f), 0); /* the controller's fault */
    s = spec(1, LINDY_FAULT_BUS_SILENCE, 1, 0, 0, 1);
    faults_one(&f, s, 1);
    assert_int_equal(lindy_faults_any(&f), 1);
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
    r->now_us += PERIOD_US;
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
    assert_int_equal(lindy_faults_init(&r->f, specs, n, 3, PERIOD_US), 0);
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
    while (r->now_us + PERIOD_US < 100000) rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 300);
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
    while (r->now_us + PERIOD_US < 100000) rig_cycle(r, LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    const double held = lindy_drive402_torque_nm(&r->d[0], r->now_us);
    assert_true(held > 0.5);
    int produced = 0, cycles = 0;
    while (r->now_us + PERIOD_US < 150000) {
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
        assert_int_equal(r->d[i].stat.syncs, 4 + (100000 - 10000) / PERIOD_US); /* none during the window */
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
        const int64_t t = k * PERIOD_US + 150;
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
    /* the same frame asked again gets the same answer: nothing depends on the order of the draws */
    const int first = pass(&f, LINDY_DRIVE_BUS_TX, 0x181, 5000150);
    for (int i = 0; i < 10; i++) assert_int_equal(pass(&f, LINDY_DRIVE_BUS_TX, 0x181, 5000150), first);
}

static void test_can_drop_target_and_extremes(void **state)
{
    (void)state;
    lindy_faults_t f;
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0, 0, 3, 0.3), 11);
    uint64_t drops[NDRV + 1] = { 0 };
    for (int64_t k = 0; k < 4000; k++)
        for (int node = 1; node <= NDRV; node++) {
            drops[node] += !pass(&f, LINDY_DRIVE_BUS_RX, (uint16_t)(0x200 + node), k * PERIOD_US);
            drops[node] += !pass(&f, LINDY_DRIVE_BUS_TX, (uint16_t)(0x180 + node), k * PERIOD_US);
        }
    assert_int_equal(drops[1] + drops[2] + drops[4], 0);
    assert_binomial(drops[3], 8000, 0.3, 5);
    assert_int_equal(f.cnt[0].seen, 8000);
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0, 0, 0, 0.0), 11);
    for (int64_t k = 0; k < 1000; k++) assert_int_equal(pass(&f, LINDY_DRIVE_BUS_TX, 0x182, k * PERIOD_US), 1);
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0.01, 0.01, 0, 1.0), 11);
    for (int64_t k = 0; k < 20; k++)
        assert_int_equal(pass(&f, LINDY_DRIVE_BUS_RX, 0x201, k * PERIOD_US), !(k >= 5 && k < 10));
}

//---------------------------------------------------------------- camera frames

static lindy_roi_frame_t g_fr;

static void frame_at(lindy_roi_frame_t *fr, int64_t seq, int64_t t_us, int status)
{
    memset(fr, 0, sizeof *fr);
    fr->timestamp_us = t_us;
    fr->seq = seq;
    fr->x = 100;
    fr->y = 200;
    fr->w = ROI;
    fr->h = ROI;
    fr->status = status;
    if (status == 0) {
        fr->exposure_start_us = t_us - 600;
        fr->exposure_end_us = t_us - 100;
        memset(fr->pixels, 200, ROI * ROI);
    }
}

static void test_camera_blackout(void **state)
{
    (void)state;
    lindy_faults_t f;
    faults_one(&f, spec(3, LINDY_FAULT_CAMERA_BLACKOUT, 0.2, 0.5, 0, 1), 1);
    const int64_t t[] = { 199999, 200000, 450000, 699999, 700000 };
    const int withheld[] = { 0, 1, 1, 1, 0 };
    for (int i = 0; i < 5; i++) {
        frame_at(&g_fr, i + 1, t[i], i == 2 ? LINDY_CAMLINK_LATE : 0);
        const lindy_roi_frame_t *out = lindy_faults_camera_out(&f, &g_fr);
        if (withheld[i]) assert_null(out);
        else assert_ptr_equal(out, &g_fr);
    }
    assert_int_equal(f.cnt[0].withheld, 3);
}

static lindy_roicam_t g_cam_drv;
static lindy_roicam_frame_t g_not_set;

static void test_corruption_malformed(void **state)
{
    (void)state;
    assert_int_equal(lindy_roicam_init(&g_cam_drv, 1024, 1024, 20000), 0);
    for (int m = 0; m < LINDY_FAULT_CORRUPT_NMODES; m++) {
        lindy_roi_request_t q;
        const int64_t seq = lindy_roicam_request(&g_cam_drv, 1000, 100, 200, ROI, ROI, 0, 500, &q);
        assert_true(seq > 0);
        frame_at(&g_fr, seq, 1700, 0);
        lindy_roi_frame_t good = g_fr;
        lindy_faults_corrupt(&g_fr, m);
        const lindy_roicam_frame_t *out = &g_not_set;
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, 1800, &g_fr, &out), LINDY_ROICAM_MALFORMED);
        assert_null(out);
        /* the same frame uncorrupted is accepted: the corruption is what the driver rejects */
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, 1800, &good, &out), LINDY_ROICAM_ACCEPTED);
        /* an error frame corrupted the same way is malformed too */
        frame_at(&g_fr, seq, 1700, LINDY_CAMLINK_BUSY);
        lindy_faults_corrupt(&g_fr, m);
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, 1800, &g_fr, &out), LINDY_ROICAM_MALFORMED);
    }
    assert_int_equal(g_cam_drv.stats.malformed, 2 * LINDY_FAULT_CORRUPT_NMODES);
}

static void test_frame_corrupt_rate_and_window(void **state)
{
    (void)state;
    lindy_faults_t f;
    assert_int_equal(lindy_roicam_init(&g_cam_drv, 1024, 1024, 20000), 0); /* every seq unknown to it */
    faults_one(&f, spec(5, LINDY_FAULT_FRAME_CORRUPT, 0.01, 0.02, 0, 1.0), 1);
    const int64_t t[] = { 9999, 10000, 29999, 30000 };
    for (int i = 0; i < 4; i++) {
        frame_at(&g_fr, i + 1, t[i], 0);
        const lindy_roi_frame_t *out = lindy_faults_camera_out(&f, &g_fr);
        const int inside = i == 1 || i == 2;
        assert_ptr_equal(out, inside ? &f.scratch : &g_fr);
        assert_int_equal(g_fr.w, ROI); /* the original is untouched */
        const lindy_roicam_frame_t *acc;
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, t[i], out, &acc),
                         inside ? LINDY_ROICAM_MALFORMED : LINDY_ROICAM_UNKNOWN);
    }
    assert_int_equal(f.cnt[0].corrupted, 2);

    const double rate = 0.25;
    faults_one(&f, spec(5, LINDY_FAULT_FRAME_CORRUPT, 0, 0, 0, rate), 21);
    assert_int_equal(lindy_roicam_init(&g_cam_drv, 1024, 1024, 20000), 0);
    uint64_t corrupted = 0;
    for (int64_t s = 1; s <= 4000; s++) {
        frame_at(&g_fr, s, 1000 + 2000 * s, 0);
        const lindy_roi_frame_t *out = lindy_faults_camera_out(&f, &g_fr);
        const lindy_roicam_frame_t *acc;
        /* unknown seq to the driver: malformed is checked first, so a corrupted frame says so */
        const int st = lindy_roicam_accept(&g_cam_drv, 1000 + 2000 * s, out, &acc);
        if (out != &g_fr) {
            corrupted++;
            assert_int_equal(st, LINDY_ROICAM_MALFORMED);
        } else {
            assert_int_equal(st, LINDY_ROICAM_UNKNOWN);
        }
    }
    print_message("frame_corrupt %.2f: %llu of 4000 (width %llu, exposure %llu, height %llu)\n", rate,
                  (unsigned long long)corrupted, (unsigned long long)f.cnt[0].by_mode[0],
                  (unsigned long long)f.cnt[0].by_mode[1], (unsigned long long)f.cnt[0].by_mode[2]);
    assert_int_equal(f.cnt[0].seen, 4000);
    assert_int_equal(f.cnt[0].corrupted, corrupted);
    assert_binomial(corrupted, 4000, rate, 5);
    for (int m = 0; m < LINDY_FAULT_CORRUPT_NMODES; m++) assert_binomial(f.cnt[0].by_mode[m], corrupted, 1.0 / 3, 5);
}

//---------------------------------------------------------------- occlusion on the plant's camera

typedef struct {
    lindy_plant_t *pl;
    lindy_camlink_t *cl;
    lindy_faults_t f;
    int nframe;
    lindy_roi_frame_t frame[4];
    int shows[4];  /* lindy_camlink_view_shows() answers of the probing occluder */
} cam_rig_t;

static cam_rig_t g_cr;

static int on_frame(const lindy_roi_frame_t *fr, void *user)
{
    cam_rig_t *r = user;
    assert_true(r->nframe < 4);
    r->frame[r->nframe++] = *fr;
    return 0;
}

static void cam_open(cam_rig_t *r, const lindy_fault_spec_t *s)
{
    char err[256] = "";
    memset(r, 0, sizeof *r);
    r->pl = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
    assert_non_null(r->pl);
    r->cl = lindy_camlink_create(r->pl, &lindy_params_quattro.camera, NULL, on_frame, r, err, sizeof err);
    if (!r->cl) fail_msg("%s", err);
    if (s) {
        assert_int_equal(lindy_faults_init(&r->f, s, 1, 1, PERIOD_US), 0);
        lindy_faults_attach(&r->f, NULL, r->cl);
    }
    assert_int_equal(lindy_camlink_tick(r->cl), 0);
}

static void cam_close(cam_rig_t *r)
{
    lindy_camlink_destroy(r->cl);
    lindy_plant_destroy(r->pl);
}

static void cam_steps(cam_rig_t *r, int n)
{
    static const double tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    char err[256] = "";
    for (int i = 0; i < n; i++) {
        assert_int_equal(lindy_plant_step(r->pl, tau, err, sizeof err), 0);
        assert_true(lindy_camlink_tick(r->cl) >= 0);
    }
}

/* At t = 250 us, a 48 x 48 window on the middle of rod 0 of leg 1, exposed
 * [300, 800] us and published at 1000 us. */
static void shoot_rod0(cam_rig_t *r, int64_t seq)
{
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), LINDY_PLANT_MAX_CAPSULES);
    double mid[3], uv[2];
    for (int k = 0; k < 3; k++) mid[k] = 0.5 * (caps[0].p0[k] + caps[0].p1[k]);
    assert_int_equal(lindy_cam_project(&lindy_params_quattro.camera, mid, uv), 0);
    lindy_roi_request_t q;
    memset(&q, 0, sizeof q);
    q.seq = seq;
    q.x = (int16_t)(lround(uv[0]) - ROI / 2);
    q.y = (int16_t)(lround(uv[1]) - ROI / 2);
    q.w = q.h = ROI;
    q.exposure_us = 500;
    cam_steps(r, 1);
    int st = 99;
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    assert_int_equal(st, LINDY_CAMLINK_OK);
    cam_steps(r, 3);
    assert_int_equal(r->nframe, 1);
    assert_int_equal(r->frame[0].status, 0);
    assert_int_equal(r->frame[0].exposure_start_us, 300);
    assert_int_equal(r->frame[0].exposure_end_us, 800);
}

static int count_below(const lindy_roi_frame_t *fr, int level)
{
    int n = 0;
    for (int i = 0; i < fr->w * fr->h; i++) n += fr->pixels[i] < level;
    return n;
}

/* The core's edge fit of rod 0 of leg 1 in the frame, from its true contours: sides found. */
static int fit_sides(cam_rig_t *r, const lindy_roi_frame_t *fr)
{
    static lindy_camera_t cam;
    assert_int_equal(lindy_camera_init(&cam, &lindy_params_quattro.camera), LINDY_OK);
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), LINDY_PLANT_MAX_CAPSULES);
    lindy_real_t a[3], x[3];
    double len = 0;
    for (int c = 0; c < 3; c++) {
        a[c] = (lindy_real_t)caps[0].p0[c];
        x[c] = (lindy_real_t)(caps[0].p1[c] - caps[0].p0[c]);
        len += (double)(x[c] * x[c]);
    }
    for (int c = 0; c < 3; c++) x[c] /= (lindy_real_t)sqrt(len);
    lindy_edge_kin_t ek;
    const lindy_real_t m0[12] = { 0 };
    assert_int_equal(lindy_edge_kin(&cam, x, a, (lindy_real_t)caps[0].radius, m0, m0, &ek), LINDY_OK);
    const lindy_real_t cu = (lindy_real_t)(fr->x + 0.5 * (ROI - 1)), cv = (lindy_real_t)(fr->y + 0.5 * (ROI - 1));
    lindy_real_t pred[2][3];
    for (int s = 0; s < 2; s++) assert_int_equal(lindy_camera_plane_to_pixel_line(&cam, ek.n[s], cu, cv, 20, pred[s]), LINDY_OK);
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    const lindy_roi_t roi = { fr->pixels, fr->x, fr->y, fr->w, fr->h };
    lindy_edge_result_t res;
    assert_int_equal(lindy_edge_fit(&cam, &roi, (const lindy_real_t(*)[3])pred, &eo, &res), LINDY_OK);
    return res.side[0].found + res.side[1].found;
}

static void test_occlusion_covers_target_leg(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    /* no fault: the rod's silhouette, both contours found */
    cam_open(r, NULL);
    shoot_rod0(r, 1);
    assert_true(count_below(&r->frame[0], 60) > 2 * ROI);
    assert_true(count_below(&r->frame[0], 200) < ROI * ROI * 3 / 4);
    assert_int_equal(fit_sides(r, &r->frame[0]), 2);
    cam_close(r);

    /* leg 1 occluded: every pixel at the silhouette level, no contour */
    lindy_fault_spec_t s = spec(1, LINDY_FAULT_OCCLUSION, 0, 0.5, 1, 1);
    cam_open(r, &s);
    shoot_rod0(r, 2);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    for (int i = 0; i < ROI * ROI; i++) assert_int_equal(r->frame[0].pixels[i], (int)lround(ro.level_dark));
    assert_int_equal(fit_sides(r, &r->frame[0]), 0);
    assert_int_equal(r->f.cnt[0].occluded, 1);
    assert_int_equal(lindy_camlink_stats(r->cl)->occluded, 1);
    cam_close(r);

    /* leg 3 occluded: this window does not show it, the frame is as without fault */
    s = spec(1, LINDY_FAULT_OCCLUSION, 0, 0.5, 3, 1);
    cam_open(r, &s);
    shoot_rod0(r, 3);
    assert_true(count_below(&r->frame[0], 60) > 2 * ROI);
    assert_int_equal(fit_sides(r, &r->frame[0]), 2);
    assert_int_equal(r->f.cnt[0].occluded, 0);
    cam_close(r);

    /* target 0: every frame */
    s = spec(1, LINDY_FAULT_OCCLUSION, 0, 0, 0, 1);
    cam_open(r, &s);
    shoot_rod0(r, 4);
    assert_int_equal(count_below(&r->frame[0], 60), ROI * ROI);
    cam_close(r);
}

/* The exposure [300, 800] us against the window [at, at + duration). */
static void test_occlusion_window(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    const struct {
        double at_s, duration_s;
        int covered;
    } cases[] = {
        { 800e-6, 0, 1 },    /* the window opens at the exposure's last instant */
        { 801e-6, 0, 0 },    /* after it */
        { 0, 300e-6, 0 },    /* closes at its first instant: [0, 300) */
        { 0, 301e-6, 1 },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const lindy_fault_spec_t s = spec(1, LINDY_FAULT_OCCLUSION, cases[i].at_s, cases[i].duration_s, 0, 1);
        cam_open(r, &s);
        shoot_rod0(r, 1);
        assert_int_equal(count_below(&r->frame[0], 60) == ROI * ROI, cases[i].covered);
        cam_close(r);
    }
}

/* An occluder that asks the camera what the window shows. */
static int probing_occluder(void *user, const lindy_camlink_view_t *v)
{
    cam_rig_t *r = user;
    r->shows[0] = lindy_camlink_view_shows(v, 1u << 0);           /* rod 0 of leg 1 */
    r->shows[1] = lindy_camlink_view_shows(v, 3u << 4);           /* rods of leg 3 */
    r->shows[2] = lindy_camlink_view_shows(v, 0);
    r->shows[3] = lindy_camlink_view_shows(v, 0xFFFFu);
    assert_int_equal(v->t0_us, 300);
    assert_int_equal(v->t1_us, 800);
    assert_int_equal(v->req->seq, 9);
    return 0;
}

static void test_view_shows(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    cam_open(r, NULL);
    lindy_camlink_set_occluder(r->cl, probing_occluder, r);
    shoot_rod0(r, 9);
    assert_int_equal(r->shows[0], 1);
    assert_int_equal(r->shows[1], 0);
    assert_int_equal(r->shows[2], 0);
    assert_int_equal(r->shows[3], 1);
    assert_true(count_below(&r->frame[0], 60) > 2 * ROI); /* the probe left the frame as it was */
    assert_int_equal(lindy_camlink_view_shows(NULL, 1), -1);
    cam_close(r);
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
        cmocka_unit_test(test_camera_blackout),
        cmocka_unit_test(test_corruption_malformed),
        cmocka_unit_test(test_frame_corrupt_rate_and_window),
        cmocka_unit_test(test_occlusion_covers_target_leg),
        cmocka_unit_test(test_occlusion_window),
        cmocka_unit_test(test_view_shows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
