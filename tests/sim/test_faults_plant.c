/* Tests of the plant's fault injection on the joints and the platform
 * (sim/faults.h, faults_plant.c; the occluder's: test_faults_camera.c):
 *   - the sections of the four kinds of faults_plant.c: their keys' ranges,
 *     the keys that do not apply, the keys they cannot do without, each
 *     refusal at its file:line;
 *   - encoder_glitch: the position actual on the wire moved by the degrees
 *     asked for (in the drive's increments, wrapping as int32), only in
 *     TPDO1 of the target, only inside the window (one SYNC for duration
 *     0), the drive's own object untouched; and what the CiA 402 master
 *     (hal/canopen/co_master_rx.c) makes of it: a step beyond twice its
 *     speed bound over the time since its last accepted sample (14.4 joint
 *     degrees over one 2 ms period) refused, the node stale for that cycle;
 *     a smaller one taken as the joint's position; a long one beyond the
 *     bound refused once and then taken, since the bound grows with the
 *     time since the last accepted sample, and its end the same way;
 *   - torque_saturation: the torque clipped at limit_frac x the drive's peak
 *     (joint side), inside the window and on the target only;
 *   - tracking_divergence: the force of the window along its direction,
 *     and on the plant: the platform pushed that way, and a plant whose
 *     table has no such fault stepping bit for bit as one without faults;
 *   - payload_change: its keys; on the plant, once at at_s, a plant whose
 *     payload changed to 1 kg stepping and giving reference torques as one
 *     built with that payload, and unlike one without.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../hal/co_master_fixture.h"
#include "faults.h"
#include "fault_test_util.h"
#include "plant.h"
#include "plant_config.h"
#include "plant_config_test_util.h"

#define DEG (TWO_PI / 360.0)

//---------------------------------------------------------------- sections


static void test_sections(void **state)
{
    (void)state;
    static const char *const ok =
        "[fault.1]\nkind = encoder_glitch\nmagnitude = -12.5\ntarget = 3\nat_s = 0.5\n"
        "[fault.2]\nkind = torque_saturation\nlimit_frac = 1\nduration_s = 0.2\n"
        "[fault.3]\nkind = tracking_divergence\nforce_n = 1000\ndirection = -z\n"
        "[fault.4]\nkind = occluder\nduration_s = 0.1\n"
        "[fault.5]\nkind = tracking_divergence\nforce_n = 0.5\n";
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    if (lindy_plant_config_load_string(&c, ok, "t.ini", err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(c.nfaults, 5);
    assert_int_equal(c.faults[0].kind, LINDY_FAULT_ENCODER_GLITCH);
    assert_true(c.faults[0].magnitude_deg == -12.5 && c.faults[0].target == 3);
    assert_true(c.faults[1].limit_frac == 1.0);
    double dir[3];
    lindy_fault_direction(&c.faults[2], dir);
    assert_true(c.faults[2].force_n == 1000 && dir[0] == 0 && dir[1] == 0 && dir[2] == -1);
    lindy_fault_direction(&c.faults[4], dir); /* the default: +x */
    assert_true(dir[0] == 1 && dir[1] == 0 && dir[2] == 0);
    assert_string_equal(lindy_fault_kind_name(LINDY_FAULT_OCCLUDER), "occluder");
    assert_string_equal(lindy_fault_key_name(LINDY_FAULT_KEY_DIRECTION), "direction");
    /* values out of range, at their line */
    expect_load_error("[fault.1]\nkind = encoder_glitch\nmagnitude = 0\n", "t.ini:3", "[fault.1] magnitude = '0'", "nonzero");
    expect_load_error("[fault.1]\nkind = encoder_glitch\nmagnitude = 180.5\n", "t.ini:3", "[-180, 180]", NULL);
    expect_load_error("[fault.1]\nkind = encoder_glitch\nmagnitude = nan\n", "t.ini:3", "magnitude", NULL);
    expect_load_error("[fault.1]\nkind = torque_saturation\nlimit_frac = 0\n", "t.ini:3", "limit_frac = '0'", "(0, 1]");
    expect_load_error("[fault.1]\nkind = torque_saturation\nlimit_frac = 1.01\n", "t.ini:3", "limit_frac", NULL);
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = -5\n", "t.ini:3", "force_n = '-5'", "(0, 1000]");
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = 1001\n", "t.ini:3", "force_n", NULL);
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = 9\ndirection = x\n", "t.ini:4", "direction = 'x'",
                      "+x, -x");
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = 9\ndirection = +w\n", "t.ini:4", "direction", NULL);
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = 9\ndirection = +xx\n", "t.ini:4", "direction", NULL);
    /* keys that do not apply, at their line */
    expect_load_error("[fault.1]\nkind = can_drop\nmagnitude = 3\n", "t.ini:3", "magnitude: applies to encoder_glitch only",
                      "not to can_drop");
    expect_load_error("[fault.1]\nkind = encoder_glitch\nmagnitude = 3\nlimit_frac = 0.5\n", "t.ini:4", "limit_frac", NULL);
    expect_load_error("[fault.1]\nkind = occluder\nduration_s = 1\nforce_n = 10\n", "t.ini:4", "force_n", "not to occluder");
    expect_load_error("[fault.1]\nkind = torque_saturation\nlimit_frac = 0.5\ndirection = +y\n", "t.ini:4", "direction", NULL);
    expect_load_error("[fault.1]\nkind = encoder_glitch\nmagnitude = 3\nrate = 0.5\n", "t.ini:4", "rate",
                      "not to encoder_glitch");
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = 9\ntarget = 1\n", "t.ini:4", "target", "platform");
    expect_load_error("[fault.1]\nkind = occluder\nduration_s = 1\ntarget = 0\n", "t.ini:4", "target", "whole image");
    /* keys they cannot do without: at the kind's line */
    expect_load_error("[fault.1]\nat_s = 1\nkind = encoder_glitch\n", "t.ini:3", "encoder_glitch: magnitude missing", NULL);
    expect_load_error("[fault.2]\nkind = torque_saturation\n", "t.ini:2", "limit_frac missing", NULL);
    expect_load_error("[fault.2]\nkind = tracking_divergence\ndirection = +z\n", "t.ini:2", "force_n missing", NULL);
    /* the occluder needs a crossing time */
    expect_load_error("[fault.1]\nkind = occluder\nduration_s = 0\n", "t.ini:3", "duration_s = 0", "> 0");
    expect_load_error("[fault.1]\nkind = occluder\n", "t.ini:2", "crosses the image", NULL);
}

static void test_payload_sections(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    if (lindy_plant_config_load_string(&c, "[fault.1]\nkind = payload_change\nat_s = 1.5\nmass_kg = 1.25\nizz_kgm2 = 0.002\n"
                                           "[fault.2]\nkind = payload_change\nat_s = 2\nmass_kg = 0\n",
                                       "t.ini", err, sizeof err))
        fail_msg("%s", err);
    assert_int_equal(c.nfaults, 2);
    assert_int_equal(c.faults[0].kind, LINDY_FAULT_PAYLOAD_CHANGE);
    assert_true(c.faults[0].at_s == 1.5 && c.faults[0].mass_kg == 1.25 && c.faults[0].izz_kgm2 == 0.002);
    assert_true(c.faults[1].mass_kg == 0 && c.faults[1].izz_kgm2 == 0);
    assert_string_equal(lindy_fault_kind_name(LINDY_FAULT_PAYLOAD_CHANGE), "payload_change");
    assert_string_equal(lindy_fault_key_name(LINDY_FAULT_KEY_MASS), "mass_kg");
    assert_string_equal(lindy_fault_key_name(LINDY_FAULT_KEY_IZZ), "izz_kgm2");
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = -0.1\n", "t.ini:3", "mass_kg = '-0.1'", "[0, 20]");
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = 20.5\n", "t.ini:3", "mass_kg", NULL);
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = nan\n", "t.ini:3", "mass_kg", NULL);
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = 1\nizz_kgm2 = 1.5\n", "t.ini:4", "izz_kgm2 = '1.5'", "[0, 1]");
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = 1\nizz_kgm2 = -1\n", "t.ini:4", "izz_kgm2", NULL);
    expect_load_error("[fault.1]\nkind = payload_change\nat_s = 1\n", "t.ini:2", "payload_change: mass_kg missing", NULL);
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = 1\nduration_s = 0.5\n", "t.ini:4", "duration_s = 0.5",
                      "a step that stays");
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = 1\ntarget = 2\n", "t.ini:4", "target", "whole tool");
    expect_load_error("[fault.1]\nkind = payload_change\nmass_kg = 1\nforce_n = 3\n", "t.ini:4", "force_n",
                      "not to payload_change");
    expect_load_error("[fault.1]\nkind = tracking_divergence\nforce_n = 3\nmass_kg = 1\n", "t.ini:4", "mass_kg",
                      "payload_change only");
    expect_load_error("[fault.1]\nkind = encoder_glitch\nmagnitude = 3\nizz_kgm2 = 0.1\n", "t.ini:4", "izz_kgm2", NULL);
}

//---------------------------------------------------------------- encoder_glitch: the frames

static lindy_co_frame_t tpdo1(uint16_t cob, int32_t pos)
{
    const uint32_t u = (uint32_t)pos;
    lindy_co_frame_t f = { cob, 6, { 0x37, 0x02, (uint8_t)u, (uint8_t)(u >> 8), (uint8_t)(u >> 16), (uint8_t)(u >> 24) } };
    return f;
}

static int32_t pos_of(const lindy_co_frame_t *f)
{
    const uint32_t u = (uint32_t)f->data[2] | (uint32_t)f->data[3] << 8 | (uint32_t)f->data[4] << 16 |
                       (uint32_t)f->data[5] << 24;
    return (int32_t)(u <= 0x7FFFFFFFu ? (int64_t)u : (int64_t)u - 4294967296LL);
}

/* The position actual of frame cob with pos, after the editor at t_us. */
static int32_t edited(lindy_faults_t *f, const lindy_drive402_t *d, uint16_t cob, int32_t pos, int64_t t_us)
{
    lindy_co_frame_t fr = tpdo1(cob, pos);
    lindy_faults_tpdo_edit(f, d, &fr, t_us);
    assert_int_equal(fr.cob_id, cob);
    assert_int_equal(fr.data[0] | fr.data[1] << 8, 0x0237); /* the statusword is the drive's */
    return pos_of(&fr);
}

static void test_glitch_frames(void **state)
{
    (void)state;
    lindy_drive402_t d2, d3;
    assert_int_equal(lindy_drive402_init(&d2, 2, &lindy_params_quattro.leg[1].act, NULL), 0);
    assert_int_equal(lindy_drive402_init(&d3, 3, &lindy_params_quattro.leg[2].act, NULL), 0);
    const lindy_actuator_params_t *a = &lindy_params_quattro.leg[1].act;
    const int32_t inc = (int32_t)llround(1.0 / 360.0 * a->gear_ratio * a->encoder_counts); /* one joint degree */
    assert_int_equal(inc, 58254); /* 20 x 2^20 / 360, by hand */
    lindy_faults_t f;
    /* duration 0: one period, so the TPDO1 of one SYNC */
    faults_one(&f, spec(1, LINDY_FAULT_ENCODER_GLITCH, 0.1, 0, 2, 1), 1);
    f.spec[0].magnitude_deg = 2.5;
    const int32_t step = 145636; /* 2.5 / 360 x 20 x 2^20 = 145635.6 */
    assert_int_equal(edited(&f, &d2, 0x182, 1000, 99999), 1000);
    assert_int_equal(edited(&f, &d2, 0x182, 1000, 100000), 1000 + step);
    assert_int_equal(edited(&f, &d2, 0x182, 1000, 101999), 1000 + step);
    assert_int_equal(edited(&f, &d2, 0x182, 1000, 102000), 1000);
    assert_int_equal(f.cnt[0].glitched, 2);
    /* another node, another frame of the node, a TPDO1 of the wrong size: untouched */
    assert_int_equal(edited(&f, &d3, 0x183, 1000, 100010), 1000);
    lindy_co_frame_t t2 = { 0x282, 6, { 1, 2, 3, 4, 5, 6 } }, t1s = tpdo1(0x182, 5);
    t1s.dlc = 4;
    const lindy_co_frame_t t2c = t2, t1c = t1s;
    lindy_faults_tpdo_edit(&f, &d2, &t2, 100010);
    lindy_faults_tpdo_edit(&f, &d2, &t1s, 100010);
    assert_memory_equal(&t2, &t2c, sizeof t2);
    assert_memory_equal(&t1s, &t1c, sizeof t1s);
    /* a frame of node 3 handed in as node 2's is not node 2's TPDO1 */
    assert_int_equal(edited(&f, &d2, 0x183, 1000, 100010), 1000);
    assert_int_equal(f.cnt[0].glitched, 2);
    /* a window of 10 ms on every drive, a negative step, the counter wrapping as int32 */
    faults_one(&f, spec(2, LINDY_FAULT_ENCODER_GLITCH, 0.1, 0.01, 0, 1), 1);
    f.spec[0].magnitude_deg = -180;
    assert_int_equal(edited(&f, &d3, 0x183, 0, 109999), -10 * 1048576); /* half a joint turn: 10 motor turns */
    assert_int_equal(edited(&f, &d3, 0x183, 0, 110000), 0);
    f.spec[0].magnitude_deg = 1;
    assert_int_equal(edited(&f, &d2, 0x182, INT32_MAX - 10, 100000), INT32_MIN + (inc - 11));
    /* the drive's own position actual is not the editor's */
    lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
    int n = 0;
    assert_int_equal(lindy_drive402_process(&d2, 100000, 0.3, 0, out, LINDY_DRIVE402_MAX_TX, &n), 0);
    const int32_t own = d2.od_6064_position;
    for (int k = 0; k < n; k++) lindy_faults_tpdo_edit(&f, &d2, &out[k], 100000);
    assert_int_equal(d2.od_6064_position, own);
}

//---------------------------------------------------------------- encoder_glitch: the master

/* The drives' frames of this exchange, through the editor, to the master. */
static void glitch_run(fix_t *x, lindy_faults_t *f, int64_t t)
{
    for (int j = 0; j < x->ndrv; j++) {
        lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
        int n = 0;
        assert_int_equal(lindy_drive402_process(&x->d[j], t, x->q[j], x->qd[j], out, LINDY_DRIVE402_MAX_TX, &n), 0);
        for (int k = 0; k < n; k++) {
            lindy_faults_tpdo_edit(f, &x->d[j], &out[k], t);
            LINDY_ASSERT_NO_ALLOC(lindy_co_master_rx(&x->m, &out[k], t + 50));
        }
    }
}

/* The fixture's cycle (co_master_fixture.h) with the editor between the drives and the master. */
static void glitch_cycle(fix_t *x, lindy_faults_t *f)
{
    const int64_t t = x->now;
    assert_true(lindy_co_master_cycle_begin(&x->m, t) >= 0);
    to_drives(x, t + 10);
    glitch_run(x, f, t + 10);
    assert_int_equal(lindy_co_master_cycle_end(&x->m, t + 500), 0);
    assert_true(lindy_co_master_cycle_send(&x->m, t + 600) >= 0);
    to_drives(x, t + 600);
    glitch_run(x, f, t + 600);
    assert_int_equal(lindy_co_master_process(&x->m, t + 800), 0);
    to_drives(x, t + 800);
    glitch_run(x, f, t + 800);
    x->now += LINDY_PERIOD_US;
}

/* Runs a glitch of node 2 from the next cycle on; off[k] gets the master's q of node 2 minus the
 * joint's, in degrees, and stale[k] its staleness, for n cycles. */
static void glitch_seen(double magnitude_deg, double duration_s, int n, double *off, int *stale, uint32_t *refused)
{
    boot4();
    for (int j = 0; j < 4; j++) g_x.q[j] = 0.1 * (j + 1);
    lindy_faults_t f;
    faults_one(&f, spec(1, LINDY_FAULT_ENCODER_GLITCH, 1e-6 * (double)(g_x.now + 3 * LINDY_PERIOD_US), duration_s, 2, 1), 1);
    f.spec[0].magnitude_deg = magnitude_deg;
    for (int k = 0; k < 3; k++) glitch_cycle(&g_x, &f);
    assert_int_equal(f.cnt[0].glitched, 0);
    const uint32_t bad0 = g_x.m.stat.rx_bad[LINDY_CO_REJ_IMPLAUSIBLE];
    for (int k = 0; k < n; k++) {
        glitch_cycle(&g_x, &f);
        off[k] = (g_x.m.node[1].q_rad - g_x.q[1]) / DEG;
        stale[k] = g_x.m.node[1].tpdo1_stale;
        for (int j = 0; j < 4; j++)
            if (j != 1) assert_true(g_x.m.node[j].tpdo1_fresh && fabs(g_x.m.node[j].q_rad - g_x.q[j]) < 1e-5);
    }
    *refused = g_x.m.stat.rx_bad[LINDY_CO_REJ_IMPLAUSIBLE] - bad0;
    assert_int_equal(f.cnt[0].glitched, duration_s > 0 ? (uint64_t)llround(duration_s / 0.002) : 1);
}

static void expect_offsets(const double *off, const int *stale, const double *want, const int *want_stale, int n)
{
    for (int k = 0; k < n; k++) {
        if (fabs(off[k] - want[k]) > 1e-4 || stale[k] != want_stale[k])
            fail_msg("cycle %d: master's q off by %.5f deg (stale %d), expected %g (stale %d)", k, off[k], stale[k],
                     want[k], want_stale[k]);
    }
}

static void test_glitch_at_the_master(void **state)
{
    (void)state;
    double off[8];
    int stale[8];
    uint32_t refused;
    /* 20 degrees for one SYNC: beyond 14.4, refused; the node is stale for that cycle only */
    glitch_seen(20, 0, 3, off, stale, &refused);
    expect_offsets(off, stale, (const double[]){ 0, 0, 0 }, (const int[]){ 1, 0, 0 }, 3);
    assert_int_equal(refused, 1);
    /* 14 degrees: within the bound, taken for the joint's position, and so is the step back */
    glitch_seen(14, 0, 3, off, stale, &refused);
    expect_offsets(off, stale, (const double[]){ 14, 0, 0 }, (const int[]){ 0, 0, 0 }, 3);
    assert_int_equal(refused, 0);
    /* 20 degrees for 5 SYNCs: refused once, then within twice the bound over 4 ms and taken;
     * its end is a step of -20 degrees, refused once and taken the same way */
    glitch_seen(20, 0.01, 8, off, stale, &refused);
    expect_offsets(off, stale, (const double[]){ 0, 20, 20, 20, 20, 20, 0, 0 }, (const int[]){ 1, 0, 0, 0, 0, 1, 0, 0 }, 8);
    assert_int_equal(refused, 2);
    /* 40 degrees for 5 SYNCs: taken once 2 x 7200 deg/s x dt reaches it, at the third sample */
    glitch_seen(40, 0.01, 8, off, stale, &refused);
    expect_offsets(off, stale, (const double[]){ 0, 0, 40, 40, 40, 40, 40, 0 }, (const int[]){ 1, 1, 0, 0, 0, 1, 1, 0 },
                   8);
    assert_int_equal(refused, 4);
}

//---------------------------------------------------------------- torque_saturation

static void test_torque_saturation(void **state)
{
    (void)state;
    lindy_drive402_t d[4];
    for (int i = 0; i < 4; i++)
        assert_int_equal(lindy_drive402_init(&d[i], (uint8_t)(i + 1), &lindy_params_quattro.leg[i].act, NULL), 0);
    const double peak = lindy_params_quattro.leg[1].act.peak_torque_nm * lindy_params_quattro.leg[1].act.gear_ratio;
    assert_true(fabs(peak - 78.0) < 1e-9); /* 3.9 Nm x 20 */
    lindy_faults_t f;
    faults_one(&f, spec(1, LINDY_FAULT_TORQUE_SATURATION, 0.2, 0.1, 2, 1), 1);
    f.spec[0].limit_frac = 0.25;
    assert_true(lindy_faults_torque(&f, &d[1], 30.0, 199999) == 30.0);
    assert_true(lindy_faults_torque(&f, &d[1], 30.0, 200000) == 19.5);
    assert_true(lindy_faults_torque(&f, &d[1], -70.0, 250000) == -19.5);
    assert_true(lindy_faults_torque(&f, &d[1], 19.4, 250000) == 19.4);
    assert_true(lindy_faults_torque(&f, &d[1], -19.5, 250000) == -19.5);
    assert_true(lindy_faults_torque(&f, &d[1], 30.0, 300000) == 30.0);
    for (int i = 0; i < 4; i++)
        if (i != 1) assert_true(lindy_faults_torque(&f, &d[i], 30.0, 250000) == 30.0);
    assert_int_equal(f.cnt[0].capped, 2);
    assert_true(fabs(f.cnt[0].cap_excess_nm - 50.5) < 1e-12);
    /* every drive, to the end of the run; with two faults the tighter cap holds */
    lindy_fault_spec_t s[2] = { spec(1, LINDY_FAULT_TORQUE_SATURATION, 0, 0, 0, 1),
                                spec(2, LINDY_FAULT_TORQUE_SATURATION, 1.0, 0, 3, 1) };
    s[0].limit_frac = 0.5;
    s[1].limit_frac = 0.1;
    assert_int_equal(lindy_faults_init(&f, s, 2, 1, LINDY_PERIOD_US), 0);
    for (int i = 0; i < 4; i++) {
        assert_true(lindy_faults_torque(&f, &d[i], 60.0, 500000) == 39.0);
        assert_true(fabs(lindy_faults_torque(&f, &d[i], -60.0, 3600000000LL) - (i == 2 ? -7.8 : -39.0)) < 1e-12);
    }
    /* nothing changes without a torque_saturation in the table */
    faults_one(&f, spec(1, LINDY_FAULT_CAN_DROP, 0, 0, 0, 1.0), 1);
    assert_true(lindy_faults_torque(&f, &d[0], 1e3, 0) == 1e3);
}

//---------------------------------------------------------------- tracking_divergence

static void test_force_window(void **state)
{
    (void)state;
    lindy_fault_spec_t s[2] = { spec(1, LINDY_FAULT_TRACKING_DIVERGENCE, 0.1, 0.05, 0, 1),
                                spec(2, LINDY_FAULT_TRACKING_DIVERGENCE, 0.12, 0, 0, 1) };
    s[0].force_n = 150;
    s[0].axis = 2;
    s[0].sign = -1;
    s[1].force_n = 40;
    lindy_faults_t f;
    assert_int_equal(lindy_faults_init(&f, s, 2, 1, LINDY_PERIOD_US), 0);
    double F[3];
    assert_int_equal(lindy_faults_ee_force(&f, 99999, F), 0);
    assert_true(F[0] == 0 && F[1] == 0 && F[2] == 0);
    assert_int_equal(lindy_faults_ee_force(&f, 100000, F), 1);
    assert_true(F[0] == 0 && F[1] == 0 && F[2] == -150);
    assert_int_equal(lindy_faults_ee_force(&f, 149999, F), 1);
    assert_true(F[0] == 40 && F[1] == 0 && F[2] == -150);
    assert_int_equal(lindy_faults_ee_force(&f, 150000, F), 1);
    assert_true(F[0] == 40 && F[2] == 0);
    assert_int_equal(f.cnt[0].pushed, 2);
    assert_int_equal(f.cnt[1].pushed, 2);
}

/* Steps a plant n steps with zero torque, the faults of f (may be NULL) applied as lindy-plant does. */
static void push_steps(lindy_plant_t *pl, lindy_faults_t *f, int n)
{
    static const double tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    char err[256] = "";
    for (int k = 0; k < n; k++) {
        if (f) lindy_faults_plant(f, pl, (int64_t)llround(lindy_plant_time(pl) * 1e6));
        if (lindy_plant_step(pl, tau, err, sizeof err)) fail_msg("%s", err);
    }
}

static void test_force_on_the_plant(void **state)
{
    (void)state;
    static const double tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    char err[256] = "";
    lindy_plant_t *p[4];
    for (int i = 0; i < 4; i++) {
        p[i] = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
        if (!p[i]) fail_msg("%s", err);
    }
    lindy_faults_t none, push, up;
    faults_one(&none, spec(1, LINDY_FAULT_TORQUE_SATURATION, 0, 0, 0, 1), 1);
    lindy_fault_spec_t s = spec(1, LINDY_FAULT_TRACKING_DIVERGENCE, 0.0, 0.01, 0, 1);
    s.force_n = 200;
    faults_one(&push, s, 1);
    s.axis = 2;
    faults_one(&up, s, 1);
    push_steps(p[0], NULL, 80);  /* 20 ms, no fault table */
    push_steps(p[1], &none, 80); /* a table without the kind */
    push_steps(p[2], &push, 80); /* 200 N along +x for 10 ms */
    push_steps(p[3], &up, 80);   /* 200 N along +z for 10 ms */
    assert_int_equal(push.cnt[0].pushed, 40);
    lindy_plant_state_t st[4];
    for (int i = 0; i < 4; i++) assert_int_equal(lindy_plant_sample(p[i], tau, &st[i]), 0);
    assert_memory_equal(st[0].pose, st[1].pose, sizeof st[0].pose);
    assert_memory_equal(st[0].q, st[1].q, sizeof st[0].q);
    double dx[3], dz[3];
    for (int k = 0; k < 3; k++) {
        dx[k] = st[2].pose[k] - st[0].pose[k];
        dz[k] = st[3].pose[k] - st[0].pose[k];
    }
    print_message("200 N for 10 ms, after 20 ms: along +x (%.2f, %.2f, %.2f) mm, along +z (%.2f, %.2f, %.2f) mm\n",
                  1e3 * dx[0], 1e3 * dx[1], 1e3 * dx[2], 1e3 * dz[0], 1e3 * dz[1], 1e3 * dz[2]);
    assert_true(dx[0] > 1e-3 && fabs(dx[1]) < 0.2 * dx[0] && fabs(dx[2]) < 0.2 * dx[0]);
    assert_true(dz[2] > 1e-3 && fabs(dz[0]) < 0.2 * dz[2] && fabs(dz[1]) < 0.2 * dz[2]);
    for (int i = 0; i < 4; i++) lindy_plant_destroy(p[i]);
}

//---------------------------------------------------------------- payload_change

/* Steps pl n steps with the torques tau, the faults of f (may be NULL) applied as lindy-plant does. */
static void torque_steps(lindy_plant_t *pl, lindy_faults_t *f, const double tau[LINDY_MAX_LEGS], int n)
{
    char err[256] = "";
    for (int k = 0; k < n; k++) {
        if (f) lindy_faults_plant(f, pl, (int64_t)llround(lindy_plant_time(pl) * 1e6));
        if (lindy_plant_step(pl, tau, err, sizeof err)) fail_msg("%s", err);
    }
}

static void test_payload_on_the_plant(void **state)
{
    (void)state;
    static const double tau[LINDY_MAX_LEGS] = { 3.0, -1.0, 2.0, 0.5 };
    char err[256] = "";
    lindy_plant_noise_t n1 = { 0 };
    n1.payload_kg = 1.0;
    n1.payload_izz = 1e-5;
    n1.payload_com_z = 0.03;
    lindy_plant_noise_t n0 = n1;
    n0.payload_kg = 0;
    n0.payload_izz = 0;
    lindy_plant_t *changed = lindy_plant_create(&lindy_params_quattro, &n0, NULL, err, sizeof err);
    lindy_plant_t *none = lindy_plant_create(&lindy_params_quattro, &n0, NULL, err, sizeof err);
    if (!changed || !none) fail_msg("%s", err);
    lindy_fault_spec_t s = spec(1, LINDY_FAULT_PAYLOAD_CHANGE, 0.005, 0, 0, 1);
    s.mass_kg = 1.0;
    s.izz_kgm2 = 1e-5;
    lindy_faults_t f;
    faults_one(&f, s, 1);
    /* before at_s the changed plant is the one without payload, bit for bit */
    torque_steps(changed, &f, tau, 20);
    torque_steps(none, NULL, tau, 20);
    lindy_plant_state_t a, c;
    assert_int_equal(lindy_plant_sample(changed, tau, &a), 0);
    assert_int_equal(lindy_plant_sample(none, tau, &c), 0);
    assert_memory_equal(a.q, c.q, sizeof a.q);
    assert_int_equal(f.cnt[0].fired, 0);
    double mk, izz;
    lindy_plant_payload(changed, &mk, &izz);
    assert_true(mk == 0 && izz == 0);
    /* from at_s (the 21st step) on it carries 1 kg: from one state, it moves as the plant built with it */
    torque_steps(changed, &f, tau, 1);
    assert_int_equal(f.cnt[0].fired, 1);
    assert_true(f.done[0] && f.fired_us[0] == 5000);
    lindy_plant_payload(changed, &mk, &izz);
    assert_true(mk == 1.0 && izz == 1e-5);
    /* set at run time on a plant built without it, it steps and gives reference torques as the
     * plant built with it: the mass, mass centre and inertia folded as plant_geom.c does */
    lindy_plant_t *twin = lindy_plant_create(&lindy_params_quattro, &n0, NULL, err, sizeof err);
    if (!twin) fail_msg("%s", err);
    assert_int_equal(lindy_plant_set_payload(twin, 1.0, 1e-5, err, sizeof err), 0);
    lindy_plant_t *twin_built = lindy_plant_create(&lindy_params_quattro, &n1, NULL, err, sizeof err);
    if (!twin_built) fail_msg("%s", err);
    double dq = 0, dt = 0, resid;
    torque_steps(twin, NULL, tau, 200);
    torque_steps(twin_built, NULL, tau, 200);
    lindy_plant_state_t ta, tb;
    assert_int_equal(lindy_plant_sample(twin, tau, &ta), 0);
    assert_int_equal(lindy_plant_sample(twin_built, tau, &tb), 0);
    double ra[LINDY_MAX_LEGS], rb[LINDY_MAX_LEGS];
    assert_int_equal(lindy_plant_reference_torque(twin, ra, &resid), 0);
    assert_int_equal(lindy_plant_reference_torque(twin_built, rb, &resid), 0);
    for (int i = 0; i < LINDY_MAX_LEGS; i++) {
        dq = fmax(dq, fabs(ta.q[i] - tb.q[i]));
        dt = fmax(dt, fabs(ra[i] - rb[i]));
    }
    /* and one without payload, the same 50 ms: far from both */
    lindy_plant_t *bare = lindy_plant_create(&lindy_params_quattro, &n0, NULL, err, sizeof err);
    if (!bare) fail_msg("%s", err);
    torque_steps(bare, NULL, tau, 200);
    lindy_plant_state_t tc;
    assert_int_equal(lindy_plant_sample(bare, tau, &tc), 0);
    double dbare = 0;
    for (int i = 0; i < LINDY_MAX_LEGS; i++) dbare = fmax(dbare, fabs(tc.q[i] - tb.q[i]));
    print_message("payload set at run time vs built with it, 50 ms: joints %.3g rad apart, reference torques %.3g Nm; "
                  "without payload %.3g rad\n", dq, dt, dbare);
    assert_true(dq < 1e-9 && dt < 1e-6);
    assert_true(dbare > 1e-4);
    /* refused: negative or non-finite values, an inertia about the axis beyond the tool's
     * transverse moments (1e-4 kg m^2 each); the payload kept */
    assert_int_equal(lindy_plant_set_payload(twin, -1.0, 0, err, sizeof err), -1);
    assert_int_equal(lindy_plant_set_payload(twin, NAN, 0, err, sizeof err), -1);
    assert_int_equal(lindy_plant_set_payload(twin, 1.0, 0.002, err, sizeof err), -1);
    assert_non_null(strstr(err, "A + B >= C"));
    lindy_plant_payload(twin, &mk, &izz);
    assert_true(mk == 1.0 && izz == 1e-5);
    lindy_plant_destroy(twin_built);
    lindy_plant_destroy(changed);
    lindy_plant_destroy(none);
    lindy_plant_destroy(twin);
    lindy_plant_destroy(bare);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sections),
        cmocka_unit_test(test_glitch_frames),
        cmocka_unit_test(test_glitch_at_the_master),
        cmocka_unit_test(test_torque_saturation),
        cmocka_unit_test(test_force_window),
        cmocka_unit_test(test_force_on_the_plant),
        cmocka_unit_test(test_payload_sections),
        cmocka_unit_test(test_payload_on_the_plant),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
