/* Tests of the plant (sim/): the generated mechanism loads and closes, its
 * ground truth agrees with the core, the exact IDM check meets its bound on
 * the thesis trajectories, lockstep stepping is deterministic, and bad
 * configuration is rejected. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "dyn/idm.h"
#include "idm_check.h"
#include "kin/fkm.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"

static lindy_model_t g_model;
static lindy_kin_t g_kin;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_playback_t g_pb;
static lindy_traj_source_t g_src;

static lindy_plant_t *make_plant(const lindy_plant_noise_t *noise)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(&lindy_params_quattro, noise, NULL, err, sizeof err);
    if (!pl) fail_msg("plant: %s", err);
    return pl;
}

static int count(const char *text, const char *what)
{
    int n = 0;
    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what)) n++;
    return n;
}

static void test_mechanism_loads(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 4 motors + 8 rod universal joints + free nacelle bar + 3 nacelle pivots + tool */
    assert_int_equal(nv, 4 + 8 * 2 + 6 + 3 + 1);
    /* 8 rod closures and C4 (3 rows each) + the amplification coupling */
    assert_int_equal(ne, 9 * 3 + 1);
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(count(x, "<connect "), 9);
    assert_int_equal(count(x, "name=\"elbow"), 16);
    assert_int_equal(count(x, "frictionloss="), 4); /* dry friction with stiction on the motors */
    assert_int_equal(count(x, "polycoef=\"0 3 0 0 0\""), 1); /* beta = kappa theta, kappa = 4 */
    lindy_plant_state_t s;
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12); /* closed at qpos0 */
    for (int j = 0; j < 4; j++) assert_true(fabs(s.pose[j] - lindy_params_quattro.home[j]) < 1e-12);
    lindy_plant_destroy(pl);
}

static void expect_rejected(const lindy_robot_params_t *p, const lindy_plant_noise_t *n, const lindy_plant_mjcf_opts_t *o,
                            const char *word)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(p, n, o, err, sizeof err);
    assert_null(pl);
    if (!strstr(err, word)) fail_msg("error '%s' does not mention '%s'", err, word);
}

static void test_rejects_bad_config(void **state)
{
    (void)state;
    /* the Delta with its screw leg before an RSS leg: neither layout (test_plant_delta.c checks the Delta) */
    lindy_robot_params_t odd = lindy_params_delta;
    odd.leg[2] = lindy_params_delta.leg[3];
    odd.leg[3] = lindy_params_delta.leg[2];
    odd.nacelle[2].leg = 3;
    expect_rejected(&odd, NULL, NULL, "R-(S-S)2");
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    n.mass_frac = 1.5;
    expect_rejected(&lindy_params_quattro, &n, NULL, "noise");
    memset(&n, 0, sizeof n);
    n.geometry_m = -1e-4;
    expect_rejected(&lindy_params_quattro, &n, NULL, "noise");
    memset(&n, 0, sizeof n);
    n.payload_com_z = NAN;
    expect_rejected(&lindy_params_quattro, &n, NULL, "noise");
    lindy_plant_mjcf_opts_t o = lindy_plant_default_opts();
    o.loop_tc_s = o.dt_s; /* MuJoCo would clamp it silently */
    expect_rejected(&lindy_params_quattro, NULL, &o, "time constant");
    o = lindy_plant_default_opts();
    o.dt_s = 0;
    expect_rejected(&lindy_params_quattro, NULL, &o, "dt");
    lindy_robot_params_t bad = lindy_params_quattro;
    bad.leg[0].lower.mass_kg = -1;
    expect_rejected(&bad, NULL, NULL, "parameter set rejected");
    lindy_plant_t *pl = make_plant(NULL);
    double nan4[LINDY_MAX_LEGS] = { 0, NAN, 0, 0 };
    char err[128] = "";
    assert_int_equal(lindy_plant_step(pl, nan4, err, sizeof err), -1);
    assert_non_null(strstr(err, "non-finite"));
    lindy_plant_destroy(pl);
}

static void static_torques(double tau[LINDY_MAX_LEGS])
{
    const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    assert_int_equal(lindy_model_init(&g_model, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_kin_state(&g_model, g_model.p.home, zero, zero, &g_kin), LINDY_OK);
    assert_int_equal(lindy_idm(&g_model, &g_kin, &g_idm, &g_work), LINDY_OK);
    for (int i = 0; i < 4; i++) tau[i] = g_idm.tau[i];
}

/* Holding the core's static torques keeps the plant at home. */
static void test_holds_on_core_statics(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    double tau[LINDY_MAX_LEGS];
    static_torques(tau);
    char err[128];
    for (int k = 0; k < 2000; k++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    lindy_plant_state_t s;
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    double drift = sqrt(pow(s.pose[0] - g_model.p.home[0], 2) + pow(s.pose[1] - g_model.p.home[1], 2) +
                        pow(s.pose[2] - g_model.p.home[2], 2));
    print_message("hold on the core's static torques for 0.5 s: drift %.3g m\n", drift);
    assert_true(drift < 1e-6);
    lindy_plant_destroy(pl);
}

/* Along the circle: plant pose vs core FKM of the plant's joint angles,
 * loop violation, and the acceleration read-out vs the velocity's slope. */
static void test_ground_truth_on_circle(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    double home[4] = { lindy_params_quattro.home[0], lindy_params_quattro.home[1], lindy_params_quattro.home[2],
                       lindy_params_quattro.home[3] };
    assert_int_equal(lindy_playback_init(&g_pb, &lindy_params_quattro, 0, 0), LINDY_OK);
    assert_int_equal(lindy_model_init(&g_model, &lindy_params_quattro, NULL), LINDY_OK);
    lindy_traj_spec_t spec;
    assert_int_equal(lindy_traj_thesis_spec("circle", &spec), 0);
    assert_int_equal(lindy_traj_source_init(&g_src, &spec, home, NULL), LINDY_OK);
    double tau[LINDY_MAX_LEGS] = { 0 }, worst_fkm = 0, worst_viol = 0, worst_acc = 0;
    char err[128];
    double dt = lindy_plant_dt(pl);
    lindy_plant_state_t s, s1;
    for (int k = 0; k * 0.002 < g_src.duration_s; k++) {
        double x[4], xd[4], xdd[4];
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_traj_source_eval(&g_src, k * 0.002, x, xd, xdd);
        assert_int_equal(lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau), LINDY_OK);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_real_t q[LINDY_NQ_MAX] = { 0 }, guess[4], got[4];
        for (int i = 0; i < 4; i++) q[i] = s.q[i], guess[i] = s.pose[i];
        assert_int_equal(lindy_fkm(&g_model, q, guess, NULL, &g_kin, &g_work, got, NULL), LINDY_OK);
        double e = sqrt(pow(got[0] - s.pose[0], 2) + pow(got[1] - s.pose[1], 2) + pow(got[2] - s.pose[2], 2));
        if (e > worst_fkm) worst_fkm = e;
        if (s.loop_violation_m > worst_viol) worst_viol = s.loop_violation_m;
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
        /* slope of the velocity over one physics step against the read-out */
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
        assert_int_equal(lindy_plant_sample(pl, tau, &s1), 0);
        for (int j = 0; j < 3; j++) {
            double fd = (s1.pose_d[j] - s.pose_d[j]) / dt, ea = fabs(fd - s.pose_dd[j]) / (1 + fabs(s.pose_dd[j]));
            if (ea > worst_acc) worst_acc = ea;
        }
    }
    print_message("circle: plant pose vs core FKM(q) max %.3g m, loop violation max %.3g m, acceleration read-out vs "
                  "slope max rel %.3g\n",
                  worst_fkm, worst_viol, worst_acc);
    assert_true(worst_fkm <= 20e-6);
    assert_true(worst_viol <= 10e-6);
    assert_true(worst_acc < 0.02); /* Euler: the slope over one step differs by the jerk dt */
    lindy_plant_destroy(pl);
}

/* The IDM check on the thesis motion of that name. */
static void check_trajectory(const char *name, double bound)
{
    lindy_traj_spec_t spec;
    assert_int_equal(lindy_traj_thesis_spec(name, &spec), 0);
    lindy_idm_check_t r;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    char err[256] = "";
    if (lindy_idm_check_run(&lindy_params_quattro, &spec, &n, &r, err, sizeof err) != 0) fail_msg("%s: %s", name, err);
    print_message("IDM check %s: NRMSE %.4f %.4f %.4f %.4f %% (max %.4f %%), vs applied max %.3f %%, loop violation %.3g "
                  "m, %ld samples\n",
                  name, 100 * r.nrmse[0], 100 * r.nrmse[1], 100 * r.nrmse[2], 100 * r.nrmse[3], 100 * r.nrmse_max,
                  100 * fmax(fmax(r.nrmse_vs_applied[0], r.nrmse_vs_applied[1]),
                             fmax(r.nrmse_vs_applied[2], r.nrmse_vs_applied[3])),
                  r.loop_violation_max_m, r.samples);
    assert_true(r.samples > 100);
    assert_true(r.nrmse_max <= bound);
    assert_true(r.loop_violation_max_m <= 10e-6);
    /* a 10 % mass error in the plant must show: the check is not blind */
    n.mass_frac = 0.1;
    n.seed = 3;
    lindy_idm_check_t w;
    if (lindy_idm_check_run(&lindy_params_quattro, &spec, &n, &w, err, sizeof err) != 0) fail_msg("%s: %s", name, err);
    print_message("IDM check %s with 10 %% mass error: NRMSE max %.3f %%\n", name, 100 * w.nrmse_max);
    assert_true(w.nrmse_max > 3 * r.nrmse_max);
}

static void test_idm_check_square(void **state)
{
    (void)state;
    check_trajectory("square", 0.005);
}

static void test_idm_check_circles(void **state)
{
    (void)state;
    check_trajectory("circle", 0.005);
    check_trajectory("halfcircle", 0.005);
}

/* Same seed, same torques: bit-identical states; another seed: another mechanism. */
static void test_lockstep_determinism(void **state)
{
    (void)state;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    n.geometry_m = 1e-4;
    n.mass_frac = 0.05;
    n.seed = 42;
    lindy_plant_t *a = make_plant(&n), *b = make_plant(&n);
    assert_string_equal(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(b));
    double tau[LINDY_MAX_LEGS];
    static_torques(tau);
    char err[128];
    lindy_plant_state_t sa, sb;
    for (int k = 0; k < 400; k++) {
        double t[LINDY_MAX_LEGS] = { 0 };
        for (int i = 0; i < 4; i++) t[i] = tau[i] + 2.0 * sin(0.05 * k + i);
        assert_int_equal(lindy_plant_step(a, t, err, sizeof err), 0);
        assert_int_equal(lindy_plant_step(b, t, err, sizeof err), 0);
    }
    assert_int_equal(lindy_plant_sample(a, tau, &sa), 0);
    assert_int_equal(lindy_plant_sample(b, tau, &sb), 0);
    assert_memory_equal(&sa, &sb, sizeof sa);
    n.seed = 43;
    lindy_plant_t *c = make_plant(&n);
    assert_true(strcmp(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(c)) != 0);
    lindy_plant_destroy(a);
    lindy_plant_destroy(b);
    lindy_plant_destroy(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mechanism_loads),        cmocka_unit_test(test_rejects_bad_config),
        cmocka_unit_test(test_holds_on_core_statics),  cmocka_unit_test(test_ground_truth_on_circle),
        cmocka_unit_test(test_idm_check_square),       cmocka_unit_test(test_idm_check_circles),
        cmocka_unit_test(test_lockstep_determinism),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
