/* Tests of the 3-RRR plant (thesis A.3; sim/plant_geom_planar.c,
 * plant_mjcf_planar.c, plant_platform.c): the mechanism is planar in MuJoCo
 * and closes at home where the core puts it, gravity does no work on it,
 * its exact reference torques agree with the core's IDM along a short
 * motion and along lindy-idm-check's circle, the payload lands on its
 * platform, and its perturbations follow the seed and keep it planar. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "dyn/idm.h"
#include "idm_check.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"

#define P (&lindy_params_three_rrr)
#define NLEG 3

static lindy_model_t g_model;
static lindy_kin_t g_kin;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_playback_t g_pb;
static lindy_traj_source_t g_src;

static lindy_plant_t *make_plant(const lindy_plant_noise_t *noise)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(P, noise, NULL, err, sizeof err);
    if (!pl) fail_msg("plant: %s", err);
    return pl;
}

static int count(const char *text, const char *what)
{
    int n = 0;
    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what)) n++;
    return n;
}

/* lindy-idm-check's 3-RRR motion: the xy circle 0.1 m across, three
 * passes, the platform turning 0.15 rad along the arcs. */
static void circle_spec(lindy_traj_spec_t *spec)
{
    assert_int_equal(lindy_traj_thesis_spec("circle", spec), 0);
    spec->nplane = 1;
    spec->plane[0] = LINDY_TRAJ_PLANE_XY;
    spec->size_m = LINDY_R(0.1);
    spec->repeat = 3;
    spec->theta_amp_rad = LINDY_R(0.15);
}

/* Loops closed at qpos0, the pose there the parameter set's home, the
 * joints the core's IKM of it, the model's structure as documented. */
static void test_three_rrr_loads_at_home(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 3 legs of a motor and an elbow hinge, the platform's two slides and its hinge */
    assert_int_equal(nv, 3 * 2 + 3);
    assert_int_equal(nq, nv);
    assert_int_equal(ne, 3 * 3); /* three connects; their z rows are empty */
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(count(x, "<connect "), 3);
    assert_int_equal(count(x, "type=\"slide\""), 2);
    assert_int_equal(count(x, "type=\"hinge\""), 3 * 2 + 1);
    assert_int_equal(count(x, "axis=\"0 0 1\""), 3 * 2 + 1); /* every hinge about z: the mechanism is planar */
    assert_int_equal(count(x, "frictionloss="), 3);
    lindy_plant_state_t s;
    double tau[4] = { 0, 0, 0, 0 };
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12);
    for (int j = 0; j < 4; j++) assert_true(fabs(s.pose[j] - P->home[j]) < 1e-12);
    assert_int_equal(lindy_model_init(&g_model, P, NULL), LINDY_OK);
    assert_int_equal(lindy_kin_ikm(&g_model, P->home, &g_kin), LINDY_OK);
    for (int i = 0; i < NLEG; i++) {
        if (fabs(s.q[i] - g_kin.q[i]) > 1e-12)
            fail_msg("q%d: plant %.17g, core IKM %.17g", i, s.q[i], (double)g_kin.q[i]);
        assert_true(fabs(s.qd[i]) < 1e-12);
    }
    /* camera bodies: 3 lower bars, 3 upper bars, the platform's 3 edges */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 9);
    for (int i = 0; i < NLEG; i++) {
        double b[3] = { g_kin.b[i][0], g_kin.b[i][1], g_kin.b[i][2] }, d = 0;
        for (int k = 0; k < 3; k++) d += pow(c[i].p1[k] - b[k], 2);
        assert_true(sqrt(d) < 1e-12);                   /* bar i ends at B_i */
        assert_true(fabs(c[i].radius - P->leg[i].rod_radius_m) < 1e-15);
    }
    lindy_plant_destroy(pl);
}

static void expect_rejected(const lindy_robot_params_t *p, const char *word)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(p, NULL, NULL, err, sizeof err);
    assert_null(pl);
    if (!strstr(err, word)) fail_msg("error '%s' does not mention '%s'", err, word);
}

/* What the planar closures rely on is checked, with a message. */
static void test_three_rrr_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.leg[1].rod_spacing_m = 0.02;
    expect_rejected(&bad, "one rod");
    bad = *P;
    bad.leg[0].axis[0] = 0.6, bad.leg[0].axis[2] = 0.8; /* still normal to its zero direction -y */
    expect_rejected(&bad, "along z_o");
    bad = *P;
    bad.gravity[0] = 1;
    expect_rejected(&bad, "gravity");
    bad = *P;
    bad.amplification = 2;
    expect_rejected(&bad, "kappa = 1");
}

static void core_idm(const lindy_model_t *m, const lindy_plant_state_t *s, double tau[4])
{
    lindy_real_t x[4], v[4], a[4];
    for (int j = 0; j < 4; j++) x[j] = s->pose[j], v[j] = s->pose_d[j], a[j] = s->pose_dd[j];
    assert_int_equal(lindy_kin_state(m, x, v, a, &g_kin), LINDY_OK);
    assert_int_equal(lindy_idm(m, &g_kin, &g_idm, &g_work), LINDY_OK);
    for (int i = 0; i < NLEG; i++) tau[i] = g_idm.tau[i];
}

/* Gravity along -z does no work on a planar mechanism: without torques the
 * plant stays at home, as the core's static torques (zero) say. */
static void test_three_rrr_gravity_does_no_work(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    assert_int_equal(lindy_model_init(&g_model, P, NULL), LINDY_OK);
    lindy_plant_state_t s;
    double tau[4] = { 0, 0, 0, 0 };
    memset(&s, 0, sizeof s);
    for (int j = 0; j < 4; j++) s.pose[j] = P->home[j];
    core_idm(&g_model, &s, tau);
    for (int i = 0; i < NLEG; i++) assert_true(fabs(tau[i]) < 1e-12);
    char err[128];
    for (int k = 0; k < 2000; k++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    double drift = sqrt(s.pose[0] * s.pose[0] + s.pose[1] * s.pose[1] + s.pose[2] * s.pose[2]);
    print_message("three_rrr: 0.5 s without torques: drift %.3g m, theta %.3g rad\n", drift, s.pose[3]);
    assert_true(drift < 1e-9);
    assert_true(fabs(s.pose[3]) < 1e-9);
    lindy_plant_destroy(pl);
}

/* The plant's exact reference torques against the core's IDM (no dry
 * friction in either) along the first 0.4 s of lindy-idm-check's circle
 * (the approach and most of the first pass), sampled every control
 * period: max |error| / torque range per motor. */
static void test_three_rrr_reference_vs_core_idm(void **state)
{
    (void)state;
    lindy_robot_params_t ideal = *P;
    for (int i = 0; i < ideal.nleg; i++) {
        ideal.leg[i].act.friction.coulomb = 0;
        ideal.leg[i].elbow.coulomb = ideal.leg[i].wrist.coulomb = ideal.leg[i].slide.coulomb = 0;
    }
    assert_int_equal(lindy_model_init(&g_model, &ideal, NULL), LINDY_OK);
    assert_int_equal(lindy_playback_init(&g_pb, P, 0, 0), LINDY_OK);
    lindy_traj_spec_t spec;
    circle_spec(&spec);
    double home[4] = { P->home[0], P->home[1], P->home[2], P->home[3] };
    assert_int_equal(lindy_traj_source_init(&g_src, &spec, home, NULL), LINDY_OK);
    lindy_plant_t *pl = make_plant(NULL);
    double tau[4] = { 0, 0, 0, 0 }, emax[NLEG] = { 0 }, lo[NLEG], hi[NLEG], resid_max = 0, viol = 0;
    char err[128];
    for (int k = 0; k <= 200; k++) {
        lindy_plant_state_t s;
        double x[4], xd[4], xdd[4], ref[4], core[4], resid;
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_traj_source_eval(&g_src, k * 0.002, x, xd, xdd);
        assert_int_equal(lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau), LINDY_OK);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        assert_int_equal(lindy_plant_reference_torque(pl, ref, &resid), 0);
        assert_true(fabs(s.pose[2]) < 1e-12); /* z held by the structure */
        core_idm(&g_model, &s, core);
        if (resid > resid_max) resid_max = resid;
        if (s.loop_violation_m > viol) viol = s.loop_violation_m;
        for (int i = 0; i < NLEG; i++) {
            if (fabs(ref[i] - core[i]) > emax[i]) emax[i] = fabs(ref[i] - core[i]);
            if (k == 0 || core[i] < lo[i]) lo[i] = core[i];
            if (k == 0 || core[i] > hi[i]) hi[i] = core[i];
        }
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    }
    double rel[NLEG];
    for (int i = 0; i < NLEG; i++) rel[i] = emax[i] / (hi[i] - lo[i]);
    print_message("three_rrr: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g %.3g (ranges %.3g %.3g "
                  "%.3g Nm), fit residual %.3g, loop violation %.3g m\n",
                  rel[0], rel[1], rel[2], hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], resid_max, viol);
    /* measured 0.0016 0.0020 0.0018: bounds at twice the largest */
    for (int i = 0; i < NLEG; i++) assert_true(rel[i] < 0.004);
    for (int i = 0; i < NLEG; i++) assert_true(hi[i] - lo[i] > 10); /* the motion drives every motor */
    assert_true(resid_max < 1e-9);
    assert_true(viol < 4e-6); /* measured 1.9 um */
    lindy_plant_destroy(pl);
}

/* lindy-idm-check's 3-RRR motion; and the platform joints' friction, which
 * both models apply on the bar's rate relative to the turning platform
 * (core/dyn/idm.c, m->end_ke): the agreement is the same with it as without. */
static void test_three_rrr_idm_check_circle(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    circle_spec(&spec);
    lindy_idm_check_t r, w, f;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    char err[256] = "";
    if (lindy_idm_check_run(P, &spec, &n, &r, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("three_rrr IDM check circle: NRMSE %.4f %.4f %.4f %% (max %.4f %%), loop violation %.3g m, %ld "
                  "samples\n",
                  100 * r.nrmse[0], 100 * r.nrmse[1], 100 * r.nrmse[2], 100 * r.nrmse_max, r.loop_violation_max_m,
                  r.samples);
    assert_true(r.samples > 500);
    /* measured 0.022 0.027 0.028 %, 1.9 um: bounds at twice that */
    const double bound[NLEG] = { 0.00045, 0.00055, 0.00057 };
    for (int i = 0; i < NLEG; i++) assert_true(r.nrmse[i] <= bound[i]);
    assert_true(r.loop_violation_max_m <= 4e-6);
    /* within the motors' peak torque, 0.95 Nm through a gear of 10 (measured 9.27 Nm) */
    const double peak = P->leg[0].act.peak_torque_nm * P->leg[0].act.gear_ratio;
    for (int i = 0; i < NLEG; i++) assert_true(r.tau_max[i] < peak && r.tau_min[i] > -peak);
    /* without the wrist friction the two models agree no better (measured the same to 1e-6 %; with the
     * friction on the bar's absolute rate, as the core had it, 0.075 0.103 0.071 % against these) */
    lindy_robot_params_t nowrist = *P;
    for (int i = 0; i < NLEG; i++) nowrist.leg[i].wrist.viscous = 0;
    if (lindy_idm_check_run(&nowrist, &spec, &n, &f, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("three_rrr IDM check circle without wrist friction: NRMSE %.4f %.4f %.4f %%\n", 100 * f.nrmse[0],
                  100 * f.nrmse[1], 100 * f.nrmse[2]);
    for (int i = 0; i < NLEG; i++) assert_true(r.nrmse[i] <= 1.2 * f.nrmse[i]);
    /* a 10 % mass error in the plant must show */
    n.mass_frac = 0.1;
    n.seed = 3;
    if (lindy_idm_check_run(P, &spec, &n, &w, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("three_rrr IDM check circle, 10 %% mass error: NRMSE %.3f %.3f %.3f %%\n", 100 * w.nrmse[0],
                  100 * w.nrmse[1], 100 * w.nrmse[2]);
    for (int i = 0; i < NLEG; i++) assert_true(w.nrmse[i] > 3 * r.nrmse[i]);
}

/* A payload lands on the platform: a torque on motor 1 accelerates it less
 * once the payload is set. The platform is a plate (its moments about x_e
 * and y_e sum to the one about z_e), so the payload is a mass on its axis:
 * any inertia about z_e on top would not be a body's (A + B >= C). */
static void test_three_rrr_payload(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    char err[128] = "";
    lindy_plant_state_t s0, s1;
    double tau[4] = { 0.5, 0, 0, 0 }, m, izz;
    assert_int_equal(lindy_plant_sample(pl, tau, &s0), 0);
    if (lindy_plant_set_payload(pl, 0.5, 0, err, sizeof err) != 0) fail_msg("%s", err);
    lindy_plant_payload(pl, &m, &izz);
    assert_true(m == 0.5 && izz == 0);
    assert_int_equal(lindy_plant_sample(pl, tau, &s1), 0);
    double a0 = hypot(s0.pose_dd[0], s0.pose_dd[1]), a1 = hypot(s1.pose_dd[0], s1.pose_dd[1]);
    print_message("three_rrr: 0.5 kg payload, 0.5 Nm on motor 1: |E-ddot| %.4g -> %.4g m/s^2\n", a0, a1);
    assert_true(a1 < 0.99 * a0);
    assert_true(fabs(s1.pose_dd[2]) < 1e-12);
    assert_int_equal(lindy_plant_set_payload(pl, 0.5, 1e-3, err, sizeof err), -1);
    assert_non_null(strstr(err, "A + B >= C"));
    lindy_plant_destroy(pl);
}

/* The perturbations follow the seed, keep the loops closed at qpos0 and the
 * mechanism in its plane: without torques it still stays at home. */
static void test_three_rrr_noise(void **state)
{
    (void)state;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    n.mass_frac = 0.05;
    n.friction_frac = 0.1;
    n.geometry_m = 1e-4;
    n.seed = 42;
    lindy_plant_t *a = make_plant(&n), *b = make_plant(&n), *nom = make_plant(NULL);
    assert_string_equal(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(b));
    assert_true(strcmp(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(nom)) != 0);
    lindy_plant_state_t s;
    double tau[4] = { 0, 0, 0, 0 };
    assert_int_equal(lindy_plant_sample(a, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12);
    char err[128];
    for (int k = 0; k < 400; k++) assert_int_equal(lindy_plant_step(a, tau, err, sizeof err), 0);
    assert_int_equal(lindy_plant_sample(a, tau, &s), 0);
    assert_true(fabs(s.pose[0]) + fabs(s.pose[1]) + fabs(s.pose[2]) < 1e-9);
    n.seed = 43;
    lindy_plant_t *c = make_plant(&n);
    assert_true(strcmp(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(c)) != 0);
    lindy_plant_destroy(a);
    lindy_plant_destroy(b);
    lindy_plant_destroy(c);
    lindy_plant_destroy(nom);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_three_rrr_loads_at_home),
        cmocka_unit_test(test_three_rrr_rejects_other_structures),
        cmocka_unit_test(test_three_rrr_gravity_does_no_work),
        cmocka_unit_test(test_three_rrr_reference_vs_core_idm),
        cmocka_unit_test(test_three_rrr_idm_check_circle),
        cmocka_unit_test(test_three_rrr_payload),
        cmocka_unit_test(test_three_rrr_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
