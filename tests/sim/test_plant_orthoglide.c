/* Tests of the Orthoglide plant (thesis A.4; sim/plant_geom_orthoglide.c,
 * plant_mjcf_orthoglide.c, plant_platform.c): the mechanism loads and
 * closes at home where the core puts it, its slides are the core's q (m)
 * and their efforts forces (N), it holds on the core's static forces, its
 * platform only translates, its exact reference forces agree with the
 * core's IDM along a short motion and along the thesis circle, the payload
 * lands on its platform, and its perturbations follow the seed. */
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

#define P (&lindy_params_orthoglide)
#define NLEG 3

static test_plant_core_t g_core;




/* Loops closed at qpos0, the pose there the parameter set's home, the
 * slides the core's IKM of it, the model's structure as documented. */
static void test_orthoglide_loads_at_home(void **state)
{
    (void)state;
    lindy_plant_t *pl = test_plant_make(P, NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 3 legs of a slide and 2 x 2 universal-joint dofs, the free platform */
    assert_int_equal(nv, 3 * 5 + 6);
    assert_int_equal(nq, nv + 1);
    assert_int_equal(ne, 6 * 3); /* six rod closures */
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(test_plant_count(x, "<connect "), 6);
    assert_int_equal(test_plant_count(x, "type=\"slide\""), 3);
    assert_int_equal(test_plant_count(x, "<freejoint "), 1);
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
            fail_msg("q%d: plant %.17g m, core IKM %.17g m", i, s.q[i], (double)g_core.kin.q[i]);
        assert_true(fabs(s.qd[i]) < 1e-12);
        for (int k = 0; k < 3; k++) assert_true(fabs(s.xp[i][k] - P->leg[i].axis[k]) < 1e-12); /* the slide */
    }
    /* camera bodies: 6 rods, 3 sliders, the platform's 3 edges */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 12);
    for (int i = 0; i < NLEG; i++) {
        double b[3] = { g_core.kin.b[i][0], g_core.kin.b[i][1], g_core.kin.b[i][2] }, mid[3];
        for (int k = 0; k < 3; k++) mid[k] = 0.5 * (c[2 * i].p1[k] + c[2 * i + 1].p1[k]);
        assert_true(test_plant_dist3(mid, b) < 1e-12);                                   /* the rods either side of B_i */
        assert_true(fabs(test_plant_dist3(c[2 * i].p1, c[2 * i + 1].p1) - P->leg[i].rod_spacing_m) < 1e-12);
    }
    lindy_plant_destroy(pl);
}


/* What the Orthoglide's closures rely on is checked, with a message. */
static void test_orthoglide_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.leg[1].rod_spacing_m = 0;
    test_plant_expect_rejected(&bad, "parallelograms");
    bad = *P;
    bad.leg[0].attach_rot_m[0] = 0.01;
    test_plant_expect_rejected(&bad, "no turning joints");
    bad = *P;
    /* the z leg tilted toward y, rail and platform joint with it: reachable at home, not orthogonal */
    const double tilt[3] = { 0, 0.6, 0.8 };
    for (int k = 0; k < 3; k++) {
        bad.leg[2].axis[k] = (lindy_real_t)tilt[k];
        bad.leg[2].base_m[k] = (lindy_real_t)(-0.6 * tilt[k]);
        bad.leg[2].attach_fix_m[k] = (lindy_real_t)(-0.04 * tilt[k]);
    }
    test_plant_expect_rejected(&bad, "orthogonal");
}

/* The core's static forces keep the plant at home: the z slide carries the
 * weight, the others nothing. */
static void test_orthoglide_holds_on_core_statics(void **state)
{
    (void)state;
    double tau[LINDY_MAX_LEGS], drift, dth;
    test_plant_hold_home(&g_core, P, tau, &drift, &dth);
    print_message("orthoglide: static forces at home %.4g %.4g %.4g N\n", tau[0], tau[1], tau[2]);
    assert_true(fabs(tau[0]) < 1e-9 && fabs(tau[1]) < 1e-9 && tau[2] > 10);
    print_message("orthoglide: hold on the core's static forces for 0.5 s: drift %.3g m, rotation %.3g rad\n", drift, dth);
    assert_true(drift < 1e-6);
    assert_true(dth < 1e-6);
}

/* The plant's exact reference forces against the core's IDM (no dry
 * friction in either) along the first 0.4 s of the thesis circle (the
 * approach and the start of the first arc), sampled every control period:
 * max |error| / force range per motor; the platform does not turn. */
static void test_orthoglide_reference_vs_core_idm(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    assert_int_equal(lindy_traj_thesis_spec("circle", &spec), 0);
    test_plant_ref_t r;
    test_plant_reference_vs_idm(&g_core, P, &spec, &r);
    print_message("orthoglide: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g %.3g (ranges %.4g %.4g "
                  "%.4g N), fit residual %.3g, platform rotation about z_e %.3g rad\n",
                  r.rel[0], r.rel[1], r.rel[2], r.range[0], r.range[1], r.range[2], r.resid_max, r.theta_dev_max);
    /* measured 0.0012 0.0012 0.0099 (the z slide's range is the smallest; the start, as the soft loops settle,
     * dominates): bounds below twice that */
    assert_true(r.rel[0] < 0.0025 && r.rel[1] < 0.0025 && r.rel[2] < 0.02);
    for (int i = 0; i < NLEG; i++) assert_true(r.range[i] > 50); /* the motion drives every slide */
    assert_true(r.resid_max < 1e-9);
    assert_true(r.theta_dev_max < 1.2e-5); /* the parallelograms hold the platform's orientation: measured 6e-6 rad */
}

/* lindy-idm-check's Orthoglide motion: the thesis circle as it is. */
static void test_orthoglide_idm_check_circle(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    assert_int_equal(lindy_traj_thesis_spec("circle", &spec), 0);
    lindy_idm_check_t r, w;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    char err[256] = "";
    if (lindy_idm_check_run(P, &spec, &n, &r, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("orthoglide IDM check circle: NRMSE %.4f %.4f %.4f %% (max %.4f %%), loop violation %.3g m, %ld "
                  "samples, forces %.4g .. %.4g N\n",
                  100 * r.nrmse[0], 100 * r.nrmse[1], 100 * r.nrmse[2], 100 * r.nrmse_max, r.loop_violation_max_m,
                  r.samples, r.tau_min[2], r.tau_max[2]);
    assert_true(r.samples > 700);
    /* measured 0.041 0.045 0.051 %, 1.8 um: bounds at twice that */
    for (int i = 0; i < NLEG; i++) assert_true(r.nrmse[i] <= 0.001);
    assert_true(r.loop_violation_max_m <= 4e-6);
    /* within the slides' peak force, 1.9 Nm on a 20 mm lead: 597 N */
    const double peak = P->leg[0].act.peak_torque_nm * P->leg[0].act.gear_ratio;
    for (int i = 0; i < NLEG; i++) assert_true(r.tau_max[i] < peak && r.tau_min[i] > -peak);
    /* a 10 % mass error and an unknown 0.2 kg payload in the plant must show; the slides move mostly their
     * rotors (1.97 kg on the slide, an armature that mass_frac leaves alone), so the mass error alone
     * shows least on the z slide (2 x) */
    n.mass_frac = 0.1;
    n.seed = 3;
    n.payload_kg = 0.2;
    if (lindy_idm_check_run(P, &spec, &n, &w, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("orthoglide IDM check circle, 10 %% mass error, 0.2 kg payload: NRMSE %.3f %.3f %.3f %%\n",
                  100 * w.nrmse[0],
                  100 * w.nrmse[1], 100 * w.nrmse[2]);
    for (int i = 0; i < NLEG; i++) assert_true(w.nrmse[i] > 3 * r.nrmse[i]);
}

/* A payload lands on the platform: on the core's static forces the plant
 * with it sinks, the one without holds. 2 kg: the z slide's 5 N of dry
 * friction (friction loss, in stiction) would hold half a kilogram. */
static void test_orthoglide_payload(void **state)
{
    (void)state;
    lindy_plant_t *a = test_plant_make(P, NULL), *b = test_plant_make(P, NULL);
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    char err[128] = "";
    lindy_plant_state_t sa, sb;
    double tau[LINDY_MAX_LEGS] = { 0 }, m, izz;
    memset(&sa, 0, sizeof sa);
    for (int j = 0; j < 4; j++) sa.pose[j] = P->home[j];
    test_plant_core_idm(&g_core, &g_core.model, &sa, tau);
    if (lindy_plant_set_payload(b, 2, 0, err, sizeof err) != 0) fail_msg("%s", err);
    lindy_plant_payload(b, &m, &izz);
    assert_true(m == 2 && izz == 0);
    for (int k = 0; k < 400; k++) {
        assert_int_equal(lindy_plant_step(a, tau, err, sizeof err), 0);
        assert_int_equal(lindy_plant_step(b, tau, err, sizeof err), 0);
    }
    assert_int_equal(lindy_plant_sample(a, tau, &sa), 0);
    assert_int_equal(lindy_plant_sample(b, tau, &sb), 0);
    print_message("orthoglide: 0.1 s on the static forces: z %.3g m, with a 2 kg payload %.3g m\n", sa.pose[2],
                  sb.pose[2]);
    /* 19.6 N more, less 5 N of friction, on some 6.5 kg moving along z (the rotor included): about 2 m/s^2,
     * 10 mm in 0.1 s */
    assert_true(fabs(sa.pose[2]) < 1e-6);
    assert_true(sb.pose[2] < -5e-3);
    lindy_plant_destroy(a);
    lindy_plant_destroy(b);
}

/* The perturbations reach the Orthoglide's bodies and follow the seed. */
static void test_orthoglide_noise(void **state)
{
    (void)state;
    lindy_plant_t *nom, *a = test_plant_noise_pair(P, test_plant_noise(), &nom);
    /* the slider's friction and inertial lines differ from the nominal ones */
    test_plant_slide_perturbed(a, nom);
    lindy_plant_destroy(a);
    lindy_plant_destroy(nom);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orthoglide_loads_at_home),
        cmocka_unit_test(test_orthoglide_rejects_other_structures),
        cmocka_unit_test(test_orthoglide_holds_on_core_statics),
        cmocka_unit_test(test_orthoglide_reference_vs_core_idm),
        cmocka_unit_test(test_orthoglide_idm_check_circle),
        cmocka_unit_test(test_orthoglide_payload),
        cmocka_unit_test(test_orthoglide_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
