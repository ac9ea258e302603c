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
#include "../harness/plant_test_util.h"

#define P (&lindy_params_three_rrr)
#define NLEG 3

static test_plant_core_t g_core;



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
    lindy_plant_t *pl = test_plant_make(P, NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 3 legs of a motor and an elbow hinge, the platform's two slides and its hinge */
    assert_int_equal(nv, 3 * 2 + 3);
    assert_int_equal(nq, nv);
    assert_int_equal(ne, 3 * 3); /* three connects; their z rows are empty */
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(test_plant_count(x, "<connect "), 3);
    assert_int_equal(test_plant_count(x, "type=\"slide\""), 2);
    assert_int_equal(test_plant_count(x, "type=\"hinge\""), 3 * 2 + 1);
    assert_int_equal(test_plant_count(x, "axis=\"0 0 1\""), 3 * 2 + 1); /* every hinge about z: the mechanism is planar */
    assert_int_equal(test_plant_count(x, "frictionloss="), 3);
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
    /* camera bodies: 3 lower bars, 3 upper bars, the platform's 3 edges */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 9);
    for (int i = 0; i < NLEG; i++) {
        double b[3] = { g_core.kin.b[i][0], g_core.kin.b[i][1], g_core.kin.b[i][2] }, d = 0;
        for (int k = 0; k < 3; k++) d += pow(c[i].p1[k] - b[k], 2);
        assert_true(sqrt(d) < 1e-12);                   /* bar i ends at B_i */
        assert_true(fabs(c[i].radius - P->leg[i].rod_radius_m) < 1e-15);
    }
    lindy_plant_destroy(pl);
}


/* What the planar closures rely on is checked, with a message. */
static void test_three_rrr_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.leg[1].rod_spacing_m = 0.02;
    test_plant_expect_rejected(&bad, "one rod");
    bad = *P;
    bad.leg[0].axis[0] = 0.6, bad.leg[0].axis[2] = 0.8; /* still normal to its zero direction -y */
    test_plant_expect_rejected(&bad, "along z_o");
    bad = *P;
    bad.gravity[0] = 1;
    test_plant_expect_rejected(&bad, "gravity");
    bad = *P;
    bad.amplification = 2;
    test_plant_expect_rejected(&bad, "kappa = 1");
}


/* Gravity along -z does no work on a planar mechanism: without torques the
 * plant stays at home, as the core's static torques (zero) say. */
static void test_three_rrr_gravity_does_no_work(void **state)
{
    (void)state;
    double tau[LINDY_MAX_LEGS], drift, dth;
    test_plant_hold_home(&g_core, P, tau, &drift, &dth);
    for (int i = 0; i < NLEG; i++) assert_true(fabs(tau[i]) < 1e-12);
    print_message("three_rrr: 0.5 s without torques: drift %.3g m, theta %.3g rad\n", drift, dth);
    assert_true(drift < 1e-9);
    assert_true(dth < 1e-9);
}

/* The plant's exact reference torques against the core's IDM (no dry
 * friction in either) along the first 0.4 s of lindy-idm-check's circle
 * (the approach and most of the first pass), sampled every control
 * period: max |error| / torque range per motor. */
static void test_three_rrr_reference_vs_core_idm(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    circle_spec(&spec);
    test_plant_ref_t r;
    test_plant_reference_vs_idm(&g_core, P, &spec, &r);
    print_message("three_rrr: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g %.3g (ranges %.3g %.3g "
                  "%.3g Nm), fit residual %.3g, loop violation %.3g m\n",
                  r.rel[0], r.rel[1], r.rel[2], r.range[0], r.range[1], r.range[2], r.resid_max, r.viol_max);
    /* measured 0.00053 0.00059 0.00089 (0.0016 0.0020 0.0018 with the wrist friction on the bars' absolute
     * rate): bounds at twice the largest */
    for (int i = 0; i < NLEG; i++) assert_true(r.rel[i] < 0.0018);
    for (int i = 0; i < NLEG; i++) assert_true(r.range[i] > 10); /* the motion drives every motor */
    assert_true(r.resid_max < 1e-9);
    assert_true(r.viol_max < 4e-6); /* measured 1.9 um */
    assert_true(r.z_dev_max < 1e-12); /* z held by the structure */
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

/* A payload lands on the platform (test_plant_planar_payload). */
static void test_three_rrr_payload(void **state)
{
    (void)state;
    test_plant_planar_payload(P);
}

/* The perturbations follow the seed, keep the loops closed at qpos0 and the
 * mechanism in its plane (test_plant_planar_stays_home). */
static void test_three_rrr_noise(void **state)
{
    (void)state;
    test_plant_planar_stays_home(P);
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
