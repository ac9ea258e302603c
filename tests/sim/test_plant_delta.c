/* Tests of the Delta plant (sim/plant_geom_delta.c, plant_mjcf_delta.c,
 * plant_delta.c): the mechanism loads and closes at home where the core
 * puts it, it holds on the core's static torques, its exact reference
 * torques agree with the core's IDM along a short motion and along the
 * thesis circle, the payload lands on its tool, and its perturbations
 * follow the seed. */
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

#define P (&lindy_params_delta)
#define NRSS 3
#define SCREW 3 /* the screw leg's index */

static test_plant_core_t g_core;




/* Loops closed at qpos0, the pose there the parameter set's home, the
 * joints the core's IKM of it, the model's structure as documented. */
static void test_delta_loads_at_home(void **state)
{
    (void)state;
    lindy_plant_t *pl = test_plant_make(P, NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 3 RSS legs of 1 + 2 x 2 dofs, the free platform, the tool, the screw leg's motor, universal joint, 2 slides */
    assert_int_equal(nv, 3 * 5 + 6 + 1 + 3 + 2);
    /* 6 rod closures and the shaft's end (3 rows each), the telescope ratio, tool = q4 */
    assert_int_equal(ne, 7 * 3 + 2);
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(test_plant_count(x, "<connect "), 7);
    assert_int_equal(test_plant_count(x, "type=\"slide\""), 2);
    assert_int_equal(test_plant_count(x, "frictionloss="), 4);
    assert_int_equal(test_plant_count(x, "joint1=\"tool\" joint2=\"q3\" polycoef=\"0 1 0 0 0\""), 1); /* theta = q4 (A.71) */
    lindy_plant_state_t s;
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12);
    for (int j = 0; j < 4; j++) assert_true(fabs(s.pose[j] - P->home[j]) < 1e-12);
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    assert_int_equal(lindy_kin_ikm(&g_core.model, P->home, &g_core.kin), LINDY_OK);
    for (int i = 0; i < 4; i++) {
        if (fabs(s.q[i] - g_core.kin.q[i]) > 1e-12)
            fail_msg("q%d: plant %.17g, core IKM %.17g", i, s.q[i], (double)g_core.kin.q[i]);
        assert_true(fabs(s.qd[i]) < 1e-12);
    }
    const lindy_ke_state_t *e4 = &g_core.kin.ke[g_core.model.leg_ke[SCREW][0]];
    for (int k = 0; k < 3; k++) assert_true(fabs(s.xp[SCREW][k] - e4->x[k]) < 1e-12); /* x4 from P4 to E */
    /* camera bodies: 6 rods, 3 arms, the shaft from P4 to E, 3 platform edges */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 13);
    double p4[3] = { P->leg[SCREW].base_m[0], P->leg[SCREW].base_m[1], P->leg[SCREW].base_m[2] };
    assert_true(test_plant_dist3(c[9].p0, p4) < 1e-12);
    assert_true(test_plant_dist3(c[9].p1, s.pose) < 1e-12);
    assert_true(fabs(c[9].radius - P->leg[SCREW].rod_radius_m) < 1e-15);
    lindy_plant_destroy(pl);
}


/* What the Delta's closures rely on is checked, with a message. */
static void test_delta_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.amplification = 2;
    test_plant_expect_rejected(&bad, "kappa = 1");
    bad = *P;
    bad.leg[SCREW].axis[0] = 1, bad.leg[SCREW].axis[2] = 0;
    bad.leg[SCREW].zero_dir[0] = 0, bad.leg[SCREW].zero_dir[2] = 1;
    test_plant_expect_rejected(&bad, "axis equal to z_e");
    bad = *P;
    bad.nacelle[0].dir_sign = 1; /* a rotating nacelle element: the platform would not be one body */
    test_plant_expect_rejected(&bad, "translating nacelle elements");
}


/* The core's static torques keep the plant at home. */
static void test_delta_holds_on_core_statics(void **state)
{
    (void)state;
    double tau[LINDY_MAX_LEGS], drift, dth;
    test_plant_hold_home(&g_core, P, tau, &drift, &dth);
    print_message("delta: hold on the core's static torques for 0.5 s: drift %.3g m, theta %.3g rad\n", drift, dth);
    assert_true(drift < 1e-6);
    assert_true(dth < 1e-6);
}

/* The plant's exact reference torques against the core's IDM (no dry
 * friction in either) along the first 0.4 s of the circle with the tool
 * turning (the approach and the start of the first arc), sampled every
 * control period: max |error| / torque range per motor. */
static void test_delta_reference_vs_core_idm(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    assert_int_equal(lindy_traj_thesis_spec("circle", &spec), 0);
    spec.theta_amp_rad = 0.5;
    test_plant_ref_t r;
    test_plant_reference_vs_idm(&g_core, P, &spec, &r);
    print_message("delta: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g %.3g %.3g (ranges %.3g %.3g "
                  "%.3g %.3g Nm), fit residual %.3g\n",
                  r.rel[0], r.rel[1], r.rel[2], r.rel[3], r.range[0], r.range[1], r.range[2], r.range[3], r.resid_max);
    /* measured 0.0033 0.0030 0.0030 0.0019 (the start, as the soft loops settle, dominates): bounds below twice that */
    for (int i = 0; i < NRSS; i++) assert_true(r.rel[i] < 0.006);
    assert_true(r.rel[SCREW] < 0.0035);
    assert_true(r.range[SCREW] > 0.3); /* the tool axis is driven, not idle */
    assert_true(r.resid_max < 1e-9);
}

/* lindy-idm-check's Delta motion: the thesis circle, the tool turning. */
static void test_delta_idm_check_circle(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    assert_int_equal(lindy_traj_thesis_spec("circle", &spec), 0);
    spec.theta_amp_rad = 0.5;
    lindy_idm_check_t r, w;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    char err[256] = "";
    if (lindy_idm_check_run(P, &spec, &n, &r, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("delta IDM check circle: NRMSE %.4f %.4f %.4f %.4f %% (max %.4f %%), loop violation %.3g m, %ld "
                  "samples\n",
                  100 * r.nrmse[0], 100 * r.nrmse[1], 100 * r.nrmse[2], 100 * r.nrmse[3], 100 * r.nrmse_max,
                  r.loop_violation_max_m, r.samples);
    assert_true(r.samples > 700);
    /* measured 0.10 % on the arms, 0.063 % on the tool axis: bounds below twice that */
    for (int i = 0; i < NRSS; i++) assert_true(r.nrmse[i] <= 0.002);
    assert_true(r.nrmse[SCREW] <= 0.0012);
    assert_true(r.loop_violation_max_m <= 10e-6);
    /* a 10 % mass error in the plant must show on the arms; the tool axis
     * moves mostly its rotor (armature, not a body mass), so an unknown
     * inertia on the tool, 2 % of the rotor's, must show there */
    n.mass_frac = 0.1;
    n.seed = 3;
    n.payload_izz = 4e-5;
    if (lindy_idm_check_run(P, &spec, &n, &w, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("delta IDM check circle, 10 %% mass error, 4e-5 kg m^2 on the tool: NRMSE %.3f %.3f %.3f %.3f %%\n",
                  100 * w.nrmse[0], 100 * w.nrmse[1], 100 * w.nrmse[2], 100 * w.nrmse[3]);
    for (int i = 0; i < 4; i++) assert_true(w.nrmse[i] > 3 * r.nrmse[i]);
}

/* A payload lands on the tool body: on the core's static torques (plus a
 * torque on the tool axis) the platform sinks faster and the tool axis
 * turns slower once it is set. */
static void test_delta_payload(void **state)
{
    (void)state;
    lindy_plant_t *pl = test_plant_make(P, NULL);
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    char err[128] = "";
    lindy_plant_state_t s0, s1;
    double tau[LINDY_MAX_LEGS], m, izz;
    memset(&s0, 0, sizeof s0);
    for (int j = 0; j < 4; j++) s0.pose[j] = P->home[j];
    test_plant_core_idm(&g_core, &g_core.model, &s0, tau);
    tau[SCREW] += 0.1;
    assert_int_equal(lindy_plant_sample(pl, tau, &s0), 0);
    if (lindy_plant_set_payload(pl, 0.5, 4e-5, err, sizeof err) != 0) fail_msg("%s", err);
    lindy_plant_payload(pl, &m, &izz);
    assert_true(m == 0.5 && izz == 4e-5);
    assert_int_equal(lindy_plant_sample(pl, tau, &s1), 0);
    print_message("delta: 0.5 kg, 4e-5 kg m^2 payload on the static torques: z-ddot %.3g -> %.3g m/s^2, "
                  "theta-ddot %.4g -> %.4g rad/s^2\n",
                  s0.pose_dd[2], s1.pose_dd[2], s0.pose_dd[3], s1.pose_dd[3]);
    /* 0.5 kg more on about 1.35 kg that the arms' torques no longer carry: some 0.3 g down */
    assert_true(s1.pose_dd[2] < s0.pose_dd[2] - 0.2);
    assert_true(s1.pose_dd[3] > 0 && s1.pose_dd[3] < 0.99 * s0.pose_dd[3]);
    assert_int_equal(lindy_plant_set_payload(pl, -1, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "payload"));
    lindy_plant_destroy(pl);
}

/* The perturbations reach the Delta's own bodies and follow the seed. */
static void test_delta_noise(void **state)
{
    (void)state;
    lindy_plant_t *nom, *a = test_plant_noise_pair(P, test_plant_noise(), &nom);
    /* the screw element's inertial line differs from the nominal one */
    const char *sa = strstr(lindy_plant_mjcf_text(a), "name=\"telescope_a\""),
               *sn = strstr(lindy_plant_mjcf_text(nom), "name=\"telescope_a\"");
    assert_non_null(sa);
    assert_non_null(sn);
    sa = strstr(sa, "mass=\""), sn = strstr(sn, "mass=\"");
    assert_true(strncmp(sa, sn, 30) != 0);
    lindy_plant_destroy(a);
    lindy_plant_destroy(nom);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_delta_loads_at_home),         cmocka_unit_test(test_delta_rejects_other_structures),
        cmocka_unit_test(test_delta_holds_on_core_statics), cmocka_unit_test(test_delta_reference_vs_core_idm),
        cmocka_unit_test(test_delta_idm_check_circle),      cmocka_unit_test(test_delta_payload),
        cmocka_unit_test(test_delta_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
