/* Tests of the five-bar plant (2BB, thesis Fig. 2.6, (2.80)-(2.98);
 * sim/plant_geom_planar.c, plant_mjcf_planar.c, plant_platform.c): the
 * mechanism is planar in MuJoCo and closes at home where the core puts it,
 * gravity does no work on it, its exact reference torques agree with the
 * core's IDM along a short motion and along lindy-idm-check's circle, the
 * payload lands on its holder at E, and its perturbations follow the seed
 * and keep it planar. */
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
#include "../harness/plant_test_util.h"

#define P (&lindy_params_five_bar)
#define NLEG 2

static test_plant_core_t g_core;



/* lindy-idm-check's five-bar motion: the thesis circle in xy, three passes. */
static void circle_spec(lindy_traj_spec_t *spec)
{
    assert_int_equal(lindy_traj_thesis_spec("circle", spec), 0);
    spec->nplane = 1;
    spec->plane[0] = LINDY_TRAJ_PLANE_XY;
    spec->repeat = 3;
}

/* Loops closed at qpos0, the pose there the parameter set's home, the
 * joints the core's IKM of it, the model's structure as documented. */
static void test_five_bar_loads_at_home(void **state)
{
    (void)state;
    lindy_plant_t *pl = test_plant_make(P, NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 2 legs of a motor and an elbow hinge, the holder's two slides (theta is not a dof) */
    assert_int_equal(nv, 2 * 2 + 2);
    assert_int_equal(nq, nv);
    assert_int_equal(ne, 2 * 3); /* both bars closed at E; the z rows are empty */
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(test_plant_count(x, "<connect "), 2);
    assert_int_equal(test_plant_count(x, "type=\"slide\""), 2);
    assert_int_equal(test_plant_count(x, "type=\"hinge\""), 2 * 2);
    /* every hinge about z (leg 1's along -z_o, params_five_bar.c): the mechanism is planar */
    assert_int_equal(test_plant_count(x, "axis=\"0 0 1\"") + test_plant_count(x, "axis=\"0 0 -1\""), 2 * 2);
    assert_int_equal(test_plant_count(x, "frictionloss="), 2);
    lindy_plant_state_t s;
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12);
    for (int j = 0; j < 4; j++) assert_true(fabs(s.pose[j] - P->home[j]) < 1e-12);
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    assert_int_equal(lindy_kin_ikm(&g_core.model, P->home, &g_core.kin), LINDY_OK);
    for (int i = 0; i < NLEG; i++) {
        if (fabs(s.q[i] - g_core.kin.q[i]) > 1e-12)
            fail_msg("q%d: plant %.17g, core IKM %.17g", i, s.q[i], (double)g_core.kin.q[i]);
        assert_true(fabs(s.qd[i]) < 1e-12);
    }
    /* camera bodies: 2 lower bars, 2 upper bars */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 4);
    for (int i = 0; i < NLEG; i++) {
        double b[3] = { g_core.kin.b[i][0], g_core.kin.b[i][1], g_core.kin.b[i][2] }, d = 0;
        for (int k = 0; k < 3; k++) d += pow(c[i].p1[k] - b[k], 2);
        assert_true(sqrt(d) < 1e-12);                   /* bar i ends at B_i = E */
        assert_true(fabs(c[i].radius - P->leg[i].rod_radius_m) < 1e-15);
    }
    lindy_plant_destroy(pl);
}


/* What the planar closures rely on is checked, with a message. */
static void test_five_bar_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.leg[1].rod_spacing_m = 0.02;
    test_plant_expect_rejected(&bad, "one rod");
    bad = *P;
    bad.leg[1].axis[1] = 0.6, bad.leg[1].axis[2] = 0.8; /* still normal to its zero direction +x */
    test_plant_expect_rejected(&bad, "along z_o");
    bad = *P;
    bad.leg[1].attach_rot_m[0] = 0.01;
    test_plant_expect_rejected(&bad, "does not turn");
    bad = *P;
    bad.gravity[0] = 1;
    test_plant_expect_rejected(&bad, "gravity");
    bad = *P;
    bad.amplification = 2;
    test_plant_expect_rejected(&bad, "kappa = 1");
}


/* Gravity along -z does no work on a planar mechanism: without torques the
 * plant stays at home, as the core's static torques (zero) say. */
static void test_five_bar_gravity_does_no_work(void **state)
{
    (void)state;
    double tau[LINDY_MAX_LEGS], drift, dth;
    test_plant_hold_home(&g_core, P, tau, &drift, &dth);
    for (int i = 0; i < NLEG; i++) assert_true(fabs(tau[i]) < 1e-12);
    print_message("five_bar: 0.5 s without torques: drift %.3g m, theta %.3g rad\n", drift, dth);
    assert_true(drift < 1e-9);
    assert_true(dth < 1e-9);
}

/* The plant's exact reference torques against the core's IDM (no dry
 * friction in either) along the first 0.4 s of lindy-idm-check's circle
 * (the approach and most of the first pass), sampled every control
 * period: max |error| / torque range per motor. */
static void test_five_bar_reference_vs_core_idm(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    circle_spec(&spec);
    test_plant_ref_t r;
    test_plant_reference_vs_idm(&g_core, P, &spec, &r);
    print_message("five_bar: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g (ranges %.3g %.3g Nm), "
                  "fit residual %.3g, loop violation %.3g m\n",
                  r.rel[0], r.rel[1], r.range[0], r.range[1], r.resid_max, r.viol_max);
    /* measured 0.0015 0.0011: bounds below twice that */
    for (int i = 0; i < NLEG; i++) assert_true(r.rel[i] < 0.003);
    for (int i = 0; i < NLEG; i++) assert_true(r.range[i] > 5); /* the motion drives every motor */
    assert_true(r.resid_max < 1e-9);
    assert_true(r.viol_max < 7.5e-6); /* measured 3.6 um */
    assert_true(r.z_dev_max < 1e-12);  /* z held by the structure */
}

/* lindy-idm-check's five-bar motion. */
static void test_five_bar_idm_check_circle(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    circle_spec(&spec);
    lindy_idm_check_t r, w;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    char err[256] = "";
    if (lindy_idm_check_run(P, &spec, &n, &r, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("five_bar IDM check circle: NRMSE %.4f %.4f %% (max %.4f %%), loop violation %.3g m, %ld "
                  "samples, torques %.3g .. %.3g Nm\n",
                  100 * r.nrmse[0], 100 * r.nrmse[1], 100 * r.nrmse_max, r.loop_violation_max_m, r.samples,
                  r.tau_min[0], r.tau_max[0]);
    assert_true(r.samples > 700);
    /* measured 0.052 0.058 %, 3.6 um: bounds at twice that */
    for (int i = 0; i < NLEG; i++) assert_true(r.nrmse[i] <= 0.0012);
    assert_true(r.loop_violation_max_m <= 7.5e-6);
    /* within the motors' peak torque, 0.95 Nm through a gear of 10 */
    const double peak = P->leg[0].act.peak_torque_nm * P->leg[0].act.gear_ratio;
    for (int i = 0; i < NLEG; i++) assert_true(r.tau_max[i] < peak && r.tau_min[i] > -peak);
    /* a 10 % mass error in the plant must show */
    n.mass_frac = 0.1;
    n.seed = 3;
    if (lindy_idm_check_run(P, &spec, &n, &w, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("five_bar IDM check circle, 10 %% mass error: NRMSE %.3f %.3f %%\n", 100 * w.nrmse[0],
                  100 * w.nrmse[1]);
    for (int i = 0; i < NLEG; i++) assert_true(w.nrmse[i] > 3 * r.nrmse[i]);
}

/* A payload lands on the platform (test_plant_planar_payload). */
static void test_five_bar_payload(void **state)
{
    (void)state;
    test_plant_planar_payload(P);
}

/* The perturbations follow the seed, keep the loops closed at qpos0 and the
 * mechanism in its plane (test_plant_planar_stays_home). */
static void test_five_bar_noise(void **state)
{
    (void)state;
    test_plant_planar_stays_home(P);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_five_bar_loads_at_home),
        cmocka_unit_test(test_five_bar_rejects_other_structures),
        cmocka_unit_test(test_five_bar_gravity_does_no_work),
        cmocka_unit_test(test_five_bar_reference_vs_core_idm),
        cmocka_unit_test(test_five_bar_idm_check_circle),
        cmocka_unit_test(test_five_bar_payload),
        cmocka_unit_test(test_five_bar_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
