/* Tests of the plant's CAN side (sim/drive_bus): the drives of the quattro
 * on a loopback bus, with a test master on a second node of the same bus in
 * this process. The master plays the firmware's order (SYNC, the drives'
 * TPDOs, then its RPDOs); the plant side polls as lindy-plant does, with
 * and without a frame filter and a frame editor (fault injection). Every wait is bounded; the
 * bus is on a per-run port.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "can.h"
#include "canopen/co_defs.h"
#include "canopen/co_sdo.h"
#include "drive_bus.h"
#include "robot/robot_params.h"
#include "../harness/alloc_count.h"

#define WAIT_MS 2000
#define NDRV 4
#define TWO_PI 6.283185307179586

static char g_spec[64];

typedef struct {
    lindy_drive_bus_t db;
    lindy_can_t *m; /* the test master's node */
    double q[NDRV], qd[NDRV];
    uint16_t sw[NDRV];
    int32_t pos[NDRV];
    int64_t now_us;
} fix_t;

static fix_t g_f;

static const lindy_actuator_params_t *act(int i) { return &lindy_params_quattro.leg[i].act; }

static int64_t wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static void wait_readable(int fd, int64_t deadline)
{
    int64_t left = deadline - wall_us();
    struct pollfd pfd = { .fd = fd, .events = POLLIN };
    poll(&pfd, 1, left > 0 ? (int)(left / 1000) + 1 : 0);
}

static int setup(void **state)
{
    (void)state;
    memset(&g_f, 0, sizeof g_f);
    char err[256], info[256];
    int rc = lindy_can_open(&g_f.m, g_spec, info, sizeof info);
    if (rc) fail_msg("master node on %s: %s", g_spec, info);
    if (lindy_drive_bus_init(&g_f.db, &lindy_params_quattro, g_spec, NULL, LINDY_PERIOD_US, err, sizeof err))
        fail_msg("%s", err);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    lindy_drive_bus_close(&g_f.db);
    lindy_can_close(g_f.m);
    return 0;
}

//---------------------------------------------------------------- the two sides

static void msend(uint16_t id, uint8_t dlc, const uint8_t *data)
{
    lindy_can_frame_t f = { .id = id, .dlc = dlc };
    if (dlc) memcpy(f.data, data, dlc);
    assert_int_equal(lindy_can_send(g_f.m, &f), 0);
}

/* The master's next frame, bounded. */
static lindy_can_frame_t mrecv(const char *what)
{
    int64_t deadline = wall_us() + WAIT_MS * 1000;
    lindy_can_frame_t f;
    for (;;) {
        int rc = lindy_can_recv(g_f.m, &f);
        if (rc == 0) return f;
        assert_int_equal(rc, LINDY_CAN_EAGAIN);
        if (wall_us() >= deadline) fail_msg("%s: nothing within %d ms on %s", what, WAIT_MS, g_spec);
        wait_readable(lindy_can_fd(g_f.m), deadline);
    }
}

/* Plant side: waits for at least one frame, then takes what is there. */
static int plant_poll(void)
{
    int64_t deadline = wall_us() + WAIT_MS * 1000;
    wait_readable(lindy_drive_bus_fd(&g_f.db), deadline);
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_drive_bus_poll(&g_f.db, g_f.now_us, g_f.q, g_f.qd));
    return rc;
}

static void plant_until_sync(void)
{
    int64_t deadline = wall_us() + WAIT_MS * 1000;
    while (plant_poll() != 1)
        if (wall_us() >= deadline) fail_msg("plant: no SYNC within %d ms", WAIT_MS);
}

/* Master: every TPDO1 of this SYNC. */
static void collect_tpdo1(void)
{
    int seen = 0;
    while (seen != (1 << NDRV) - 1) {
        lindy_can_frame_t f = mrecv("TPDO1");
        int id = (int)f.id - (int)LINDY_CO_COB_TPDO1;
        if (id < 1 || id > NDRV || f.dlc != 6) continue;
        g_f.sw[id - 1] = (uint16_t)(f.data[0] | f.data[1] << 8);
        g_f.pos[id - 1] = (int32_t)((uint32_t)f.data[2] | (uint32_t)f.data[3] << 8 | (uint32_t)f.data[4] << 16 |
                                    (uint32_t)f.data[5] << 24);
        seen |= 1 << (id - 1);
    }
}

static void rpdo_all(uint16_t cw, int16_t pm)
{
    for (int i = 0; i < NDRV; i++) {
        uint8_t d[4] = { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)(uint16_t)pm, (uint8_t)((uint16_t)pm >> 8) };
        msend((uint16_t)(LINDY_CO_COB_RPDO1 + i + 1), 4, d);
    }
}

/* One period: SYNC at now, the plant answers, the master reads the TPDO1s. */
static void sync_cycle(void)
{
    g_f.now_us += LINDY_PERIOD_US;
    msend(LINDY_CO_COB_SYNC, 0, NULL);
    plant_until_sync();
    collect_tpdo1();
}

static void boot_and_start(void)
{
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_drive_bus_tick(&g_f.db, 0, g_f.q, g_f.qd), 0));
    int seen = 0;
    while (seen != (1 << NDRV) - 1) {
        lindy_can_frame_t f = mrecv("boot-up");
        int id = (int)f.id - (int)LINDY_CO_COB_HEARTBEAT;
        assert_true(id >= 1 && id <= NDRV);
        assert_int_equal(f.dlc, 1);
        assert_int_equal(f.data[0], LINDY_CO_NMT_INITIALISING);
        seen |= 1 << (id - 1);
    }
    uint8_t start[2] = { LINDY_CO_NMT_CMD_START, 0 };
    msend(LINDY_CO_COB_NMT, 2, start);
    assert_int_equal(plant_poll(), 0);
    for (int i = 0; i < NDRV; i++) assert_int_equal(g_f.db.drv[i].nmt, LINDY_CO_NMT_OPERATIONAL);
    /* each drive announces its new NMT state at once (drive402.h, heartbeat) */
    seen = 0;
    while (seen != (1 << NDRV) - 1) {
        lindy_can_frame_t f = mrecv("heartbeat after NMT start");
        int id = (int)f.id - (int)LINDY_CO_COB_HEARTBEAT;
        assert_true(id >= 1 && id <= NDRV);
        assert_int_equal(f.dlc, 1);
        assert_int_equal(f.data[0], LINDY_CO_NMT_OPERATIONAL);
        seen |= 1 << (id - 1);
    }
}

static void enable_all(void)
{
    static const uint16_t seq[] = { LINDY_CO_CW_CMD_SHUTDOWN, LINDY_CO_CW_CMD_SWITCH_ON,
                                    LINDY_CO_CW_CMD_ENABLE_OPERATION };
    for (int s = 0; s < 3; s++) {
        sync_cycle();
        rpdo_all(seq[s], 0);
    }
    sync_cycle();
    for (int i = 0; i < NDRV; i++)
        assert_int_equal(g_f.sw[i] & LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_OPERATION_ENABLED);
}

//---------------------------------------------------------------- tests

static void test_boot_sdo_and_enable(void **state)
{
    (void)state;
    boot_and_start();
    /* SDO is answered without a SYNC: the plant serves the set-up at a standing plant */
    lindy_co_frame_t req;
    assert_int_equal(lindy_co_sdo_upload_req(&req, 3, LINDY_CO_OD_6076_RATED_TORQUE, 0), 0);
    msend(req.cob_id, req.dlc, req.data);
    assert_int_equal(plant_poll(), 0);
    lindy_can_frame_t f = mrecv("SDO response");
    lindy_co_frame_t cf = { (uint16_t)f.id, f.dlc, { 0 } };
    memcpy(cf.data, f.data, 8);
    lindy_co_sdo_msg_t r;
    assert_int_equal(lindy_co_sdo_parse_response(&cf, 3, &r), LINDY_CO_SDO_UPLOAD);
    assert_int_equal(r.value, (uint32_t)llround(1000.0 * act(2)->rated_torque_nm));
    enable_all();
    assert_int_equal(g_f.db.st.syncs, 4);
    assert_int_equal(g_f.db.st.tx_failed, 0);
}

static void test_tpdo_carries_plant_state(void **state)
{
    (void)state;
    boot_and_start();
    static const double q[NDRV] = { 0.1, -0.2, 0.3, 0.05 };
    memcpy(g_f.q, q, sizeof q);
    sync_cycle();
    for (int i = 0; i < NDRV; i++) {
        double counts = q[i] * act(i)->gear_ratio * act(i)->encoder_counts / TWO_PI;
        assert_int_equal(g_f.pos[i], (int32_t)floor(counts));
    }
}

static void test_torque_after_one_sync(void **state)
{
    (void)state;
    boot_and_start();
    enable_all();
    const int16_t pm = 500;
    rpdo_all(LINDY_CO_CW_CMD_ENABLE_OPERATION, pm);
    /* sent, but not latched before the next SYNC */
    assert_true(fabs(lindy_drive_bus_torque(&g_f.db, 0, g_f.now_us + 1500)) < 1e-9);
    sync_cycle();
    /* the SYNC acts once it has crossed the wire, after the frames before it */
    int64_t t = lindy_drive_bus_sync_us(&g_f.db);
    assert_true(t - g_f.now_us >= 50 && t - g_f.now_us < 1000);
    for (int i = 0; i < NDRV; i++) {
        double want = 1e-3 * pm * act(i)->rated_torque_nm * act(i)->gear_ratio;
        assert_true(fabs(lindy_drive_bus_torque(&g_f.db, i, g_f.now_us)) < 1e-9);
        assert_true(fabs(lindy_drive_bus_torque(&g_f.db, i, t)) < 1e-9);
        assert_float_equal(lindy_drive_bus_torque(&g_f.db, i, t + 200), want * (1.0 - exp(-1.0)), 1e-6 * want);
        assert_float_equal(lindy_drive_bus_torque(&g_f.db, i, t + LINDY_PERIOD_US - 1), want, 1e-3 * want);
    }
    assert_true(fabs(lindy_drive_bus_torque(&g_f.db, NDRV, t + 1000)) == 0.0);
}

static void test_bus_load_default_layout(void **state)
{
    (void)state;
    boot_and_start();
    assert_true(lindy_drive_bus_load(&g_f.db) == 0.0);
    enable_all();
    double lo = 1, hi = 0;
    for (int c = 0; c < 12; c++) {
        rpdo_all(LINDY_CO_CW_CMD_ENABLE_OPERATION, (int16_t)(c * 37 - 200));
        sync_cycle();
        double l = lindy_drive_bus_load(&g_f.db);
        if (l < lo) lo = l;
        if (l > hi) hi = l;
    }
    print_message("drive bus load per 2 ms cycle at 1 Mbit/s: %.1f .. %.1f %%\n", 100 * lo, 100 * hi);
    assert_true(lo > 0.3);
    assert_true(hi <= 0.6);
    assert_true(g_f.db.cycles >= 12);
}

static void test_non_canopen_frames_dropped(void **state)
{
    (void)state;
    boot_and_start();
    uint8_t d[2] = { LINDY_CO_NMT_CMD_STOP, 0 };
    msend((uint16_t)0, 0, NULL); /* NMT with dlc 0: malformed, counted by the drives */
    lindy_can_frame_t eff = { .id = LINDY_CAN_EFF_FLAG | 0x000u, .dlc = 2 };
    memcpy(eff.data, d, 2);
    assert_int_equal(lindy_can_send(g_f.m, &eff), 0);
    lindy_can_frame_t rtr = { .id = LINDY_CAN_RTR_FLAG | LINDY_CO_COB_SYNC, .dlc = 0 };
    assert_int_equal(lindy_can_send(g_f.m, &rtr), 0);
    int64_t deadline = wall_us() + WAIT_MS * 1000;
    while (g_f.db.st.rx_dropped + g_f.db.st.rx < 3 && wall_us() < deadline) assert_int_equal(plant_poll(), 0);
    assert_int_equal(g_f.db.st.rx_dropped, 2);
    assert_int_equal(g_f.db.st.syncs, 0);
    for (int i = 0; i < NDRV; i++) assert_int_equal(g_f.db.drv[i].nmt, LINDY_CO_NMT_OPERATIONAL);
}

/* The filter's record and rule: drop everything, or one COB-ID. */
typedef struct {
    int all;
    uint16_t cob;
    int seen[2];
} drop_rule_t;

static int drop_filter(void *user, lindy_drive_bus_dir_t dir, const lindy_co_frame_t *f, int64_t now_us)
{
    drop_rule_t *r = user;
    (void)now_us;
    r->seen[dir]++;
    return !(r->all || f->cob_id == r->cob);
}

/* What the master receives within ms: a bitmap of the TPDO1 nodes and the frame count. */
static int drain_master(int ms, int *tpdo1_nodes)
{
    int n = 0;
    *tpdo1_nodes = 0;
    const int64_t deadline = wall_us() + ms * 1000;
    while (wall_us() < deadline) {
        lindy_can_frame_t f;
        int rc = lindy_can_recv(g_f.m, &f);
        if (rc == LINDY_CAN_EAGAIN) {
            wait_readable(lindy_can_fd(g_f.m), deadline);
            continue;
        }
        assert_int_equal(rc, 0);
        n++;
        int id = (int)f.id - (int)LINDY_CO_COB_TPDO1;
        if (id >= 1 && id <= NDRV) *tpdo1_nodes |= 1 << (id - 1);
    }
    return n;
}

static void test_filter_drops_frames(void **state)
{
    (void)state;
    boot_and_start();
    enable_all();
    drop_rule_t rule = { 0, (uint16_t)(LINDY_CO_COB_TPDO1 + 3), { 0, 0 } };
    lindy_drive_bus_set_filter(&g_f.db, drop_filter, &rule);
    /* one frame dropped on its way out: node 3's TPDO1 */
    rpdo_all(LINDY_CO_CW_CMD_ENABLE_OPERATION, 100);
    g_f.now_us += LINDY_PERIOD_US;
    msend(LINDY_CO_COB_SYNC, 0, NULL);
    plant_until_sync();
    int nodes = 0;
    drain_master(100, &nodes);
    assert_int_equal(nodes, 0xF & ~(1 << 2));
    assert_int_equal(g_f.db.st.tx_filtered, 1);
    assert_int_equal(g_f.db.st.rx_filtered, 0);
    assert_true(rule.seen[LINDY_DRIVE_BUS_RX] >= 1 + NDRV && rule.seen[LINDY_DRIVE_BUS_TX] >= NDRV);
    /* silence: the SYNC reaches no drive, yet it still ends the lockstep wait */
    rule.all = 1;
    const uint64_t syncs = g_f.db.st.syncs, rx = g_f.db.st.rx;
    const uint32_t drive_syncs = g_f.db.drv[0].stat.syncs;
    g_f.now_us += LINDY_PERIOD_US;
    msend(LINDY_CO_COB_SYNC, 0, NULL);
    plant_until_sync();
    assert_int_equal(g_f.db.st.syncs, syncs);
    assert_int_equal(g_f.db.st.rx, rx);
    assert_int_equal(g_f.db.drv[0].stat.syncs, drive_syncs);
    assert_int_equal(g_f.db.st.rx_filtered, 1);
    assert_int_equal(drain_master(100, &nodes), 0);
    /* the filter removed, the drives answer again */
    lindy_drive_bus_set_filter(&g_f.db, NULL, NULL);
    sync_cycle();
    assert_int_equal(g_f.db.drv[0].stat.syncs, drive_syncs + 1);
}

/* Adds 1000 to node 2's TPDO1 position and tries to rename every frame it sees. */
static void edit_pos(void *user, const lindy_drive402_t *drv, lindy_co_frame_t *f, int64_t now_us)
{
    int *seen = user;
    (void)now_us;
    (*seen)++;
    if (drv->node_id == 2 && f->cob_id == LINDY_CO_COB_TPDO1 + 2) {
        const uint32_t p = ((uint32_t)f->data[2] | (uint32_t)f->data[3] << 8 | (uint32_t)f->data[4] << 16 |
                            (uint32_t)f->data[5] << 24) + 1000u;
        for (int b = 0; b < 4; b++) f->data[2 + b] = (uint8_t)(p >> (8 * b));
    }
    f->cob_id = 0x7FF;
    f->dlc = 1;
}

static void test_editor_changes_what_goes_out(void **state)
{
    (void)state;
    boot_and_start();
    static const double q[NDRV] = { 0.1, -0.2, 0.3, 0.05 };
    memcpy(g_f.q, q, sizeof q);
    sync_cycle();
    int32_t before[NDRV];
    memcpy(before, g_f.pos, sizeof before);
    int seen = 0;
    lindy_drive_bus_set_editor(&g_f.db, edit_pos, &seen);
    sync_cycle(); /* collect_tpdo1 takes only 0x181..0x184 of dlc 6: the editor renamed none */
    assert_true(seen >= NDRV);
    for (int i = 0; i < NDRV; i++) assert_int_equal(g_f.pos[i], before[i] + (i == 1 ? 1000 : 0));
    assert_int_equal(g_f.db.drv[1].od_6064_position, before[1]); /* the drive's own object */
    lindy_drive_bus_set_editor(&g_f.db, NULL, NULL);
    sync_cycle();
    assert_int_equal(g_f.pos[1], before[1]);
}

static void test_init_args(void **state)
{
    (void)state;
    lindy_drive_bus_t db;
    char err[128];
    assert_int_equal(lindy_drive_bus_init(&db, NULL, g_spec, NULL, LINDY_PERIOD_US, err, sizeof err), -1);
    assert_int_equal(lindy_drive_bus_init(&db, &lindy_params_quattro, "nonsense", NULL, LINDY_PERIOD_US, err, sizeof err), -1);
    assert_non_null(strstr(err, "nonsense"));
    assert_int_equal(lindy_drive_bus_poll(&db, 0, g_f.q, g_f.qd), -1);
    lindy_drive_bus_close(&db);
    assert_int_equal(lindy_drive_bus_fd(&db), -1);
}

int main(void)
{
    snprintf(g_spec, sizeof g_spec, "loopback:%s:%u", LINDY_CAN_LOOPBACK_GROUP, 20000 + (unsigned)getpid() % 30000);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_boot_sdo_and_enable, setup, teardown),
        cmocka_unit_test_setup_teardown(test_tpdo_carries_plant_state, setup, teardown),
        cmocka_unit_test_setup_teardown(test_torque_after_one_sync, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bus_load_default_layout, setup, teardown),
        cmocka_unit_test_setup_teardown(test_non_canopen_frames_dropped, setup, teardown),
        cmocka_unit_test_setup_teardown(test_filter_drops_frames, setup, teardown),
        cmocka_unit_test_setup_teardown(test_editor_changes_what_goes_out, setup, teardown),
        cmocka_unit_test(test_init_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
