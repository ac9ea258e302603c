/* Tests of the plant process's ground truth in the wire's layout (sim/plant_truth.h,
 * hal/wire_pose.h):
 *   - the Gough-Stewart turned along its SE(3) circle: the truth's r is the rotation vector of
 *     the plant's R (exp(r) = R), its velocity and acceleration the plant's twist and its
 *     derivative, six motors and six legs' directions, the piston on the cylinder's axis;
 *   - the Quattro: X4 carried as [E, 0, 0, theta_z] exactly, its rates the same way, the
 *     entries past its four motors and legs zero;
 *   - the Gough-Stewart's rig signals as published (memq://): the end-effector sample is the
 *     truth of its instant (the latency before) with the SE(3) noise's bounds, and a nan_torque
 *     fault on motor 6 sets bit 5 of nan_mask over its window only. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "kin/pose_se3.h"
#include "plant_truth.h"
#include "playback.h"
#include "traj/traj_se3.h"
#include "../harness/plant_test_util.h"

static lindy_plant_run_t g_run;
static lindy_playback_t g_pb;

static void test_gough_truth(void **state)
{
    (void)state;
    const lindy_robot_params_t *p = &lindy_params_gough_stewart;
    lindy_plant_t *pl = test_plant_make(p, NULL);
    assert_int_equal(lindy_playback_init(&g_pb, p, 0, 0), LINDY_OK);
    lindy_traj_se3_t tr;
    const double home[3] = { p->home[0], p->home[1], p->home[2] }, amp[3] = { 0.1, 0.1, 0.1 };
    assert_int_equal(lindy_traj_se3_circle(&tr, home, 0.1, 1.0, 1, amp), 0);
    memset(&g_run, 0, sizeof g_run);
    g_run.pl = pl;
    g_run.nleg = p->nleg;
    g_run.free_rot = 1;
    double tau[LINDY_MAX_LEGS] = { 0 }, worst_r = 0, r_max = 0;
    char err[256];
    lindy_plant_state_t s;
    lindy_ground_truth_t m;
    /* 0.3 s of the circle, past its first turns of up to 0.15 rad, the truth checked every period */
    for (int k = 0; k < 150; k++) {
        double e[3], rot[9], tw[6], twd[6];
        lindy_traj_se3_eval(&tr, 0.002 * k, e, rot, tw, twd);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        assert_int_equal(lindy_playback_torque_se3(&g_pb, e, rot, tw, twd, s.q, s.qd, tau), LINDY_OK);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_plant_fill_truth(&g_run, &s, k, &m);
        assert_int_equal(m.n_legs, 6);
        lindy_real_t r[3] = { m.pose[3], m.pose[4], m.pose[5] }, R[9];
        lindy_se3_rot_exp(r, R);
        for (int j = 0; j < 9; j++) worst_r = fmax(worst_r, fabs((double)R[j] - s.rot[j]));
        r_max = fmax(r_max, sqrt(m.pose[3] * m.pose[3] + m.pose[4] * m.pose[4] + m.pose[5] * m.pose[5]));
        for (int j = 0; j < 3; j++) assert_true(m.pose[j] == s.pose[j]);
        assert_memory_equal(m.pose_vel, s.twist, sizeof m.pose_vel);
        assert_memory_equal(m.pose_acc, s.twist_d, sizeof m.pose_acc);
        for (int i = 0; i < 6; i++) {
            assert_true(m.q[i] == s.q[i] && m.qd[i] == s.qd[i] && m.tau_applied[i] == s.tau_applied[i]);
            assert_true(m.q[i] > 0.42 && m.q[i] < 0.68); /* the legs' stroke, m */
            double dot = 0;
            for (int c = 0; c < 3; c++) dot += m.x_p[3 * i + c] * m.x_a[3 * i + c];
            assert_true(dot > 1 - 1e-9); /* piston and cylinder share the leg's axis */
        }
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(pl, tau, err, (int)sizeof err), 0);
    }
    /* measured: exp(r) = R within 5.6e-16 per entry; |r| up to 0.149 rad by 0.3 s */
    print_message("gough truth: |exp(r) - R| max %.2e, |r| max %.3f rad\n", worst_r, r_max);
    assert_true(worst_r < 1e-13);
    assert_true(r_max > 0.05);
    lindy_plant_destroy(pl);
}

static void test_quattro_truth(void **state)
{
    (void)state;
    const lindy_robot_params_t *p = &lindy_params_quattro;
    lindy_plant_t *pl = test_plant_make(p, NULL);
    memset(&g_run, 0, sizeof g_run);
    g_run.pl = pl;
    g_run.nleg = p->nleg;
    double tau[LINDY_MAX_LEGS] = { 0.5, -0.3, 0.2, 0.4 };
    char err[256];
    lindy_plant_state_t s;
    lindy_ground_truth_t m;
    /* a few steps with uneven torques, so that theta and its rates are not zero */
    for (int j = 0; j < 200; j++) assert_int_equal(lindy_plant_step(pl, tau, err, (int)sizeof err), 0);
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    lindy_plant_fill_truth(&g_run, &s, 3, &m);
    assert_true(s.pose[3] != 0 && s.pose_d[3] != 0);
    const double *w[3] = { m.pose, m.pose_vel, m.pose_acc }, *x[3] = { s.pose, s.pose_d, s.pose_dd };
    for (int v = 0; v < 3; v++) {
        for (int j = 0; j < 3; j++) assert_true(w[v][j] == x[v][j]);
        assert_true(w[v][3] == 0 && w[v][4] == 0 && w[v][5] == x[v][3]);
    }
    for (int i = 4; i < 6; i++) {
        assert_true(m.q[i] == 0 && m.qd[i] == 0 && m.tau_applied[i] == 0);
        for (int c = 0; c < 3; c++) assert_true(m.x_p[3 * i + c] == 0 && m.x_a[3 * i + c] == 0);
    }
    assert_int_equal(m.seq, 3);
    assert_int_equal(m.timestamp_us, 3 * LINDY_PERIOD_US);
    lindy_plant_destroy(pl);
}

static lindy_faults_t g_faults;
static lindy_lcm_sub_t g_rig_sub, g_gt_sub;
static lindy_rig_io_t g_rig;
static lindy_ground_truth_t g_gt, g_hist[200];
static int g_nrig;

static void on_rig(const lindy_lcm_sub_t *sub, void *user)
{
    (void)sub;
    (void)user;
    g_nrig++;
}

static void test_gough_rig_io(void **state)
{
    (void)state;
    const lindy_robot_params_t *p = &lindy_params_gough_stewart;
    memset(&g_run, 0, sizeof g_run);
    lindy_plant_config_defaults(&g_run.cfg); /* the sensor's defaults: 100 um, 0.01 deg, 4 ms */
    g_run.pl = test_plant_make(p, NULL);
    g_run.nleg = p->nleg;
    g_run.free_rot = 1;
    assert_int_equal(lindy_playback_init(&g_pb, p, 0, 0), LINDY_OK);
    lindy_traj_se3_t tr;
    const double home[3] = { p->home[0], p->home[1], p->home[2] }, amp[3] = { 0.1, 0.1, 0.1 };
    assert_int_equal(lindy_traj_se3_circle(&tr, home, 0.1, 1.0, 1, amp), 0);
    static lindy_fault_spec_t f[LINDY_FAULT_MAX];
    int nf = 0;
    char err[256];
    const char *kv[4][2] = { { "kind", "nan_torque" }, { "at_s", "0.1" }, { "duration_s", "0.05" }, { "target", "6" } };
    for (int i = 0; i < 4; i++) assert_int_equal(lindy_fault_set(f, &nf, 1, kv[i][0], kv[i][1], err, sizeof err), 0);
    assert_int_equal(lindy_faults_init(&g_faults, f, nf, 1, LINDY_PERIOD_US), 0);
    assert_int_equal(lindy_lcm_open(&g_run.link, "memq://", err, sizeof err), 0);
    assert_int_equal(lindy_lcm_subscribe_rig_io(&g_run.link, &g_rig_sub, NULL, &g_rig, on_rig, NULL), 0);
    assert_int_equal(lindy_lcm_subscribe_ground_truth(&g_run.link, &g_gt_sub, NULL, &g_gt, NULL, NULL), 0);
    double tau[LINDY_MAX_LEGS] = { 0 }, pos_err = 0, rot_err = 0;
    int valid = 0, masked = 0;
    for (int k = 0; k < 150; k++) {
        double e[3], rot[9], tw[6], twd[6];
        lindy_plant_state_t s;
        lindy_traj_se3_eval(&tr, 0.002 * k, e, rot, tw, twd);
        assert_int_equal(lindy_plant_sample(g_run.pl, tau, &s), 0);
        assert_int_equal(lindy_playback_torque_se3(&g_pb, e, rot, tw, twd, s.q, s.qd, tau), LINDY_OK);
        memcpy(g_run.tau, tau, sizeof g_run.tau);
        const int before = g_nrig;
        assert_int_equal(lindy_plant_publish_truth(&g_run, &g_faults, k), 0);
        assert_true(lindy_lcm_handle(&g_run.link, 0) >= 2);
        assert_int_equal(g_nrig, before + 1);
        assert_int_equal(g_gt.seq, k);
        g_hist[k] = g_gt;
        assert_int_equal(g_rig.seq, k);
        const int in_window = k >= 50 && k < 75;
        assert_int_equal(g_rig.nan_mask, in_window ? 1 << 5 : 0);
        masked += in_window;
        assert_int_equal(g_rig.ee_valid, k >= 2);
        if (g_rig.ee_valid) {
            /* the sample of period k - 2 (4 ms before), against the truth of that period */
            assert_int_equal(g_rig.ee_t_us, (int64_t)(k - 2) * LINDY_PERIOD_US);
            const lindy_ground_truth_t *t = &g_hist[k - 2];
            for (int j = 0; j < 3; j++) pos_err = fmax(pos_err, fabs(g_rig.ee_pose[j] - t->pose[j]));
            lindy_real_t ra[3] = { g_rig.ee_pose[3], g_rig.ee_pose[4], g_rig.ee_pose[5] };
            lindy_real_t rb[3] = { t->pose[3], t->pose[4], t->pose[5] }, Ra[9], Rb[9];
            lindy_se3_rot_exp(ra, Ra);
            lindy_se3_rot_exp(rb, Rb);
            rot_err = fmax(rot_err, (double)lindy_se3_rot_dist(Ra, Rb));
            valid++;
        }
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(g_run.pl, tau, err, (int)sizeof err), 0);
    }
    /* measured: the noise reaches 99.5 um and 0.0163 deg of its 100 um and 0.01 sqrt 3 = 0.0173 deg bounds */
    print_message("gough rig: %d samples, position noise max %.1f um, orientation %.4f deg; nan_mask bit 5 in %d periods\n",
                  valid, 1e6 * pos_err, rot_err * 180 / M_PI, masked);
    assert_true(pos_err <= 1e-4 * (1 + 1e-9) && pos_err > 0.9e-4);
    assert_true(rot_err <= sqrt(3.0) * 0.01 * M_PI / 180 * (1 + 1e-6) && rot_err > 0.5 * 0.01 * M_PI / 180);
    assert_int_equal(masked, 25);
    lindy_lcm_close(&g_run.link);
    lindy_plant_destroy(g_run.pl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gough_truth),
        cmocka_unit_test(test_quattro_truth),
        cmocka_unit_test(test_gough_rig_io),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
