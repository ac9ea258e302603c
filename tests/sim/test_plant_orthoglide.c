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

#define P (&lindy_params_orthoglide)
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

static double dist3(const double a[3], const double b[3])
{
    return sqrt(pow(a[0] - b[0], 2) + pow(a[1] - b[1], 2) + pow(a[2] - b[2], 2));
}

/* Loops closed at qpos0, the pose there the parameter set's home, the
 * slides the core's IKM of it, the model's structure as documented. */
static void test_orthoglide_loads_at_home(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 3 legs of a slide and 2 x 2 universal-joint dofs, the free platform */
    assert_int_equal(nv, 3 * 5 + 6);
    assert_int_equal(nq, nv + 1);
    assert_int_equal(ne, 6 * 3); /* six rod closures */
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(count(x, "<connect "), 6);
    assert_int_equal(count(x, "type=\"slide\""), 3);
    assert_int_equal(count(x, "<freejoint "), 1);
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
            fail_msg("q%d: plant %.17g m, core IKM %.17g m", i, s.q[i], (double)g_kin.q[i]);
        assert_true(fabs(s.qd[i]) < 1e-12);
        for (int k = 0; k < 3; k++) assert_true(fabs(s.xp[i][k] - P->leg[i].axis[k]) < 1e-12); /* the slide */
    }
    /* camera bodies: 6 rods, 3 sliders, the platform's 3 edges */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 12);
    for (int i = 0; i < NLEG; i++) {
        double b[3] = { g_kin.b[i][0], g_kin.b[i][1], g_kin.b[i][2] }, mid[3];
        for (int k = 0; k < 3; k++) mid[k] = 0.5 * (c[2 * i].p1[k] + c[2 * i + 1].p1[k]);
        assert_true(dist3(mid, b) < 1e-12);                                   /* the rods either side of B_i */
        assert_true(fabs(dist3(c[2 * i].p1, c[2 * i + 1].p1) - P->leg[i].rod_spacing_m) < 1e-12);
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

/* What the Orthoglide's closures rely on is checked, with a message. */
static void test_orthoglide_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.leg[1].rod_spacing_m = 0;
    expect_rejected(&bad, "parallelograms");
    bad = *P;
    bad.leg[0].attach_rot_m[0] = 0.01;
    expect_rejected(&bad, "no turning joints");
    bad = *P;
    /* the z leg tilted toward y, rail and platform joint with it: reachable at home, not orthogonal */
    const double tilt[3] = { 0, 0.6, 0.8 };
    for (int k = 0; k < 3; k++) {
        bad.leg[2].axis[k] = (lindy_real_t)tilt[k];
        bad.leg[2].base_m[k] = (lindy_real_t)(-0.6 * tilt[k]);
        bad.leg[2].attach_fix_m[k] = (lindy_real_t)(-0.04 * tilt[k]);
    }
    expect_rejected(&bad, "orthogonal");
}

static void core_idm(const lindy_model_t *m, const lindy_plant_state_t *s, double tau[4])
{
    lindy_real_t x[4], v[4], a[4];
    for (int j = 0; j < 4; j++) x[j] = s->pose[j], v[j] = s->pose_d[j], a[j] = s->pose_dd[j];
    assert_int_equal(lindy_kin_state(m, x, v, a, &g_kin), LINDY_OK);
    assert_int_equal(lindy_idm(m, &g_kin, &g_idm, &g_work), LINDY_OK);
    for (int i = 0; i < NLEG; i++) tau[i] = g_idm.tau[i];
}

/* The core's static forces keep the plant at home: the z slide carries the
 * weight, the others nothing. */
static void test_orthoglide_holds_on_core_statics(void **state)
{
    (void)state;
    lindy_plant_t *pl = make_plant(NULL);
    assert_int_equal(lindy_model_init(&g_model, P, NULL), LINDY_OK);
    lindy_plant_state_t s;
    double tau[4] = { 0, 0, 0, 0 };
    memset(&s, 0, sizeof s);
    for (int j = 0; j < 4; j++) s.pose[j] = P->home[j];
    core_idm(&g_model, &s, tau);
    print_message("orthoglide: static forces at home %.4g %.4g %.4g N\n", tau[0], tau[1], tau[2]);
    assert_true(fabs(tau[0]) < 1e-9 && fabs(tau[1]) < 1e-9 && tau[2] > 10);
    char err[128];
    for (int k = 0; k < 2000; k++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    double drift = dist3(s.pose, (double[3]){ P->home[0], P->home[1], P->home[2] });
    print_message("orthoglide: hold on the core's static forces for 0.5 s: drift %.3g m, rotation %.3g rad\n", drift,
                  s.pose[3]);
    assert_true(drift < 1e-6);
    assert_true(fabs(s.pose[3]) < 1e-6);
    lindy_plant_destroy(pl);
}

/* The plant's exact reference forces against the core's IDM (no dry
 * friction in either) along the first 0.4 s of the thesis circle (the
 * approach and the start of the first arc), sampled every control period:
 * max |error| / force range per motor; the platform does not turn. */
static void test_orthoglide_reference_vs_core_idm(void **state)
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
    assert_int_equal(lindy_traj_thesis_spec("circle", &spec), 0);
    double home[4] = { P->home[0], P->home[1], P->home[2], P->home[3] };
    assert_int_equal(lindy_traj_source_init(&g_src, &spec, home, NULL), LINDY_OK);
    lindy_plant_t *pl = make_plant(NULL);
    double tau[4] = { 0, 0, 0, 0 }, emax[NLEG] = { 0 }, lo[NLEG], hi[NLEG], resid_max = 0, rot = 0;
    char err[128];
    for (int k = 0; k <= 200; k++) {
        lindy_plant_state_t s;
        double x[4], xd[4], xdd[4], ref[4], core[4], resid;
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_traj_source_eval(&g_src, k * 0.002, x, xd, xdd);
        assert_int_equal(lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau), LINDY_OK);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        assert_int_equal(lindy_plant_reference_torque(pl, ref, &resid), 0);
        core_idm(&g_model, &s, core);
        if (resid > resid_max) resid_max = resid;
        if (fabs(s.pose[3]) > rot) rot = fabs(s.pose[3]);
        for (int i = 0; i < NLEG; i++) {
            if (fabs(ref[i] - core[i]) > emax[i]) emax[i] = fabs(ref[i] - core[i]);
            if (k == 0 || core[i] < lo[i]) lo[i] = core[i];
            if (k == 0 || core[i] > hi[i]) hi[i] = core[i];
        }
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    }
    double rel[NLEG];
    for (int i = 0; i < NLEG; i++) rel[i] = emax[i] / (hi[i] - lo[i]);
    print_message("orthoglide: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g %.3g (ranges %.4g %.4g "
                  "%.4g N), fit residual %.3g, platform rotation about z_e %.3g rad\n",
                  rel[0], rel[1], rel[2], hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], resid_max, rot);
    /* measured 0.0012 0.0012 0.0099 (the z slide's range is the smallest; the start, as the soft loops settle,
     * dominates): bounds below twice that */
    assert_true(rel[0] < 0.0025 && rel[1] < 0.0025 && rel[2] < 0.02);
    for (int i = 0; i < NLEG; i++) assert_true(hi[i] - lo[i] > 50); /* the motion drives every slide */
    assert_true(resid_max < 1e-9);
    assert_true(rot < 1.2e-5); /* the parallelograms hold the platform's orientation: measured 6e-6 rad */
    lindy_plant_destroy(pl);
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
    lindy_plant_t *a = make_plant(NULL), *b = make_plant(NULL);
    assert_int_equal(lindy_model_init(&g_model, P, NULL), LINDY_OK);
    char err[128] = "";
    lindy_plant_state_t sa, sb;
    double tau[4] = { 0, 0, 0, 0 }, m, izz;
    memset(&sa, 0, sizeof sa);
    for (int j = 0; j < 4; j++) sa.pose[j] = P->home[j];
    core_idm(&g_model, &sa, tau);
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
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    n.mass_frac = 0.05;
    n.friction_frac = 0.1;
    n.geometry_m = 1e-4;
    n.seed = 42;
    lindy_plant_t *a = make_plant(&n), *b = make_plant(&n), *nom = make_plant(NULL);
    assert_string_equal(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(b));
    /* the slider's friction and inertial lines differ from the nominal ones */
    const char *sa = strstr(lindy_plant_mjcf_text(a), "name=\"q0\""),
               *sn = strstr(lindy_plant_mjcf_text(nom), "name=\"q0\"");
    assert_non_null(sa);
    assert_non_null(sn);
    sa = strstr(sa, "damping=\""), sn = strstr(sn, "damping=\"");
    assert_true(strncmp(sa, sn, 20) != 0);
    lindy_plant_state_t s;
    double tau[4] = { 0, 0, 0, 0 };
    assert_int_equal(lindy_plant_sample(a, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12); /* perturbed rods still close at qpos0 */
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
