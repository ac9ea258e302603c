/* Tests of the Gough-Stewart plant (thesis A.1; sim/plant_geom_gough.c,
 * plant_mjcf_gough.c, plant_platform.c) and of its motion (traj_se3.c):
 * the mechanism loads and closes at home where the core puts it, its
 * slides are the core's leg lengths q (m) and their efforts forces (N), it
 * holds on the core's static forces, the circle's twist is the derivative
 * of its pose, the plant's exact reference forces agree with the core's
 * IDM along the start of the circle and along all of it (lindy-idm-check),
 * a mass error shows, and its perturbations follow the seed. */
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
#include "traj/traj_se3.h"
#include "../harness/plant_test_util.h"

#define P (&lindy_params_gough_stewart)
#define NLEG 6

/* lindy-idm-check's circle for this robot (tools/lindy_idm_check.c) */
#define SIZE_M 0.1
#define SPEED_MPS 1.0
#define LAPS 4
#define ROT_AMP 0.1

static test_plant_core_t g_core;
static lindy_traj_se3_t g_traj;

static const double g_eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };

/* The core's IDM (model m) of a free rotation at [E, R], twist, twist-dot. */
static int core_idm(const lindy_model_t *m, const double e[3], const double rot[9], const double tw[6],
                    const double twd[6], double tau[LINDY_MAX_LEGS])
{
    lindy_real_t E[3], R[9], V[6], A[6];
    for (int j = 0; j < 3; j++) E[j] = e[j];
    for (int j = 0; j < 9; j++) R[j] = rot[j];
    for (int j = 0; j < 6; j++) V[j] = tw[j], A[j] = twd[j];
    int rc = lindy_kin_ikm_se3(m, E, R, &g_core.kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(m, V, &g_core.kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm2_twist(m, A, &g_core.kin);
    if (rc == LINDY_OK) rc = lindy_idm(m, &g_core.kin, &g_core.idm, &g_core.work);
    for (int i = 0; i < m->nleg; i++) tau[i] = g_core.idm.tau[i];
    return rc;
}

static void plan_circle(void)
{
    const double home[3] = { P->home[0], P->home[1], P->home[2] }, amp[3] = { ROT_AMP, ROT_AMP, ROT_AMP };
    assert_int_equal(lindy_traj_se3_circle(&g_traj, home, SIZE_M, SPEED_MPS, LAPS, amp), 0);
}

static double rot_dev(const double r[9])
{
    double m = 0;
    for (int k = 0; k < 9; k++) m = fmax(m, fabs(r[k] - g_eye[k]));
    return m;
}

/* Loops closed at qpos0, the pose there the parameter set's home with
 * R = I, the slides the core's IKM of it, the model's structure as
 * documented. */
static void test_gough_loads_at_home(void **state)
{
    (void)state;
    lindy_plant_t *pl = test_plant_make(P, NULL);
    int nq, nv, ne;
    lindy_plant_sizes(pl, &nq, &nv, &ne);
    /* 6 legs of a ball joint (3 dofs, a quaternion) and a slide, the free platform */
    assert_int_equal(nv, NLEG * 4 + 6);
    assert_int_equal(nq, NLEG * 5 + 7);
    assert_int_equal(ne, NLEG * 3); /* six ball closures at B_i */
    const char *x = lindy_plant_mjcf_text(pl);
    assert_int_equal(test_plant_count(x, "<connect "), NLEG);
    assert_int_equal(test_plant_count(x, "type=\"slide\""), NLEG);
    assert_int_equal(test_plant_count(x, "type=\"ball\""), NLEG);
    assert_int_equal(test_plant_count(x, "<freejoint "), 1);
    assert_int_equal(test_plant_count(x, "frictionloss="), NLEG);
    lindy_plant_state_t s;
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12);
    for (int j = 0; j < 3; j++) assert_true(fabs(s.pose[j] - P->home[j]) < 1e-12);
    assert_true(rot_dev(s.rot) < 1e-12);
    for (int j = 0; j < 6; j++) assert_true(fabs(s.twist[j]) < 1e-12);
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    const lindy_real_t e[3] = { P->home[0], P->home[1], P->home[2] }, r[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    assert_int_equal(lindy_kin_ikm_se3(&g_core.model, e, r, &g_core.kin), LINDY_OK);
    for (int i = 0; i < NLEG; i++) {
        if (fabs(s.q[i] - g_core.kin.q[i]) > 1e-12)
            fail_msg("q%d: plant %.17g m, core IKM %.17g m", i, s.q[i], (double)g_core.kin.q[i]);
        assert_true(fabs(s.qd[i]) < 1e-12);
        double ax[3];
        for (int k = 0; k < 3; k++) ax[k] = (g_core.kin.b[i][k] - P->leg[i].base_m[k]) / g_core.kin.q[i];
        for (int k = 0; k < 3; k++) assert_true(fabs(s.xp[i][k] - ax[k]) < 1e-12 && fabs(s.xa[i][k] - ax[k]) < 1e-12);
    }
    /* camera bodies: 6 pistons (inner end to B_i), 6 cylinders (A_i, l_c long), the platform's 6 edges */
    lindy_plant_capsule_t c[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(pl, c, LINDY_PLANT_MAX_CAPSULES), 3 * NLEG);
    for (int i = 0; i < NLEG; i++) {
        const double b[3] = { g_core.kin.b[i][0], g_core.kin.b[i][1], g_core.kin.b[i][2] },
                     a[3] = { P->leg[i].base_m[0], P->leg[i].base_m[1], P->leg[i].base_m[2] };
        assert_true(test_plant_dist3(c[i].p1, b) < 1e-12);
        assert_true(fabs(test_plant_dist3(c[i].p0, c[i].p1) - P->leg[i].lower_len_m) < 1e-12);
        assert_true(test_plant_dist3(c[NLEG + i].p0, a) < 1e-12);
        assert_true(fabs(test_plant_dist3(c[NLEG + i].p0, c[NLEG + i].p1) - P->leg[i].upper_len_m) < 1e-12);
    }
    lindy_plant_destroy(pl);
}

/* What the Gough-Stewart's model relies on is checked, with a message. */
static void test_gough_rejects_other_structures(void **state)
{
    (void)state;
    lindy_robot_params_t bad = *P;
    bad.leg[2].wrist.viscous = 0.01;
    test_plant_expect_rejected(&bad, "frictionless ball joints");
    bad = *P;
    bad.leg[4].elbow.coulomb = 0.1;
    test_plant_expect_rejected(&bad, "frictionless ball joints");
    /* a piston that would leave its cylinder within the leg's range: the core refuses the set */
    bad = *P;
    bad.leg[0].q_max_rad = 0.8;
    test_plant_expect_rejected(&bad, "parameter set rejected");
}

/* The core's static forces keep the plant at home: every leg pushes, the
 * platform neither drifts nor turns. */
static void test_gough_holds_on_core_statics(void **state)
{
    (void)state;
    lindy_plant_t *pl = test_plant_make(P, NULL);
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    const double e[3] = { P->home[0], P->home[1], P->home[2] }, zero[6] = { 0 };
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(core_idm(&g_core.model, e, g_eye, zero, zero, tau), LINDY_OK);
    print_message("gough_stewart: static forces at home %.4g %.4g %.4g %.4g %.4g %.4g N\n", tau[0], tau[1], tau[2],
                  tau[3], tau[4], tau[5]);
    for (int i = 0; i < NLEG; i++) assert_true(tau[i] > 10);
    char err[128];
    for (int k = 0; k < 2000; k++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    lindy_plant_state_t s;
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    const double drift = test_plant_dist3(s.pose, e), dth = rot_dev(s.rot);
    print_message("gough_stewart: hold on the core's static forces for 0.5 s: drift %.3g m, rotation %.3g\n", drift,
                  dth);
    assert_true(drift < 1e-6);
    assert_true(dth < 1e-6);
    lindy_plant_destroy(pl);
}

/* The circle: its twist is the time derivative of its pose (omega from
 * R-dot R^T), at rest at home at both ends; its legs stay within their
 * range and its core forces within the actuators' peak. */
static void test_gough_circle_motion(void **state)
{
    (void)state;
    plan_circle();
    assert_int_equal(lindy_model_init(&g_core.model, P, NULL), LINDY_OK);
    double e[3], r[9], tw[6], twd[6], err_v = 0, err_a = 0, qmin = 1, qmax = 0, fmax_n = 0;
    const double h = 1e-6;
    for (double t = 0; t <= g_traj.duration_s; t += 0.002) {
        double ep[3], rp[9], twp[6], twdp[6], em[3], rm[9], twm[6], twdm[6];
        lindy_traj_se3_eval(&g_traj, t, e, r, tw, twd);
        lindy_traj_se3_eval(&g_traj, t + h, ep, rp, twp, twdp);
        lindy_traj_se3_eval(&g_traj, t - h, em, rm, twm, twdm);
        double rd[9], w[9];
        for (int k = 0; k < 9; k++) rd[k] = (rp[k] - rm[k]) / (2 * h);
        for (int i = 0; i < 3; i++) /* R-dot R^T = [omega]x */
            for (int j = 0; j < 3; j++) {
                w[3 * i + j] = 0;
                for (int k = 0; k < 3; k++) w[3 * i + j] += rd[3 * i + k] * r[3 * j + k];
            }
        const double om[3] = { w[7], w[2], w[3] };
        for (int k = 0; k < 3; k++) {
            err_v = fmax(err_v, fabs((ep[k] - em[k]) / (2 * h) - tw[k]));
            err_v = fmax(err_v, fabs(om[k] - tw[3 + k]));
        }
        for (int k = 0; k < 6; k++) err_a = fmax(err_a, fabs((twp[k] - twm[k]) / (2 * h) - twd[k]));
        double f[LINDY_MAX_LEGS];
        assert_int_equal(core_idm(&g_core.model, e, r, tw, twd, f), LINDY_OK);
        for (int i = 0; i < NLEG; i++) {
            qmin = fmin(qmin, g_core.kin.q[i]);
            qmax = fmax(qmax, g_core.kin.q[i]);
            fmax_n = fmax(fmax_n, fabs(f[i]));
        }
    }
    lindy_traj_se3_eval(&g_traj, g_traj.duration_s, e, r, tw, twd);
    for (int k = 0; k < 3; k++) assert_true(fabs(e[k] - P->home[k]) < 1e-12);
    assert_true(rot_dev(r) < 1e-12);
    for (int k = 0; k < 6; k++) assert_true(fabs(tw[k]) < 1e-12 && fabs(twd[k]) < 1e-9);
    print_message("gough_stewart circle: %.3f s, twist vs finite differences %.3g, its derivative %.3g; legs %.4f .. "
                  "%.4f m, peak core force %.4g N\n",
                  g_traj.duration_s, err_v, err_a, qmin, qmax, fmax_n);
    assert_true(err_v < 1e-6 && err_a < 1e-4);
    assert_true(qmin > P->leg[0].q_min_rad && qmax < P->leg[0].q_max_rad);
    const double peak = P->leg[0].act.peak_torque_nm * P->leg[0].act.gear_ratio;
    assert_true(fmax_n < peak);
}

/* The plant's exact reference forces against the core's IDM (no dry
 * friction in either) along the first 0.4 s of the circle, sampled every
 * control period: max |error| / force range per leg. */
static void test_gough_reference_vs_core_idm(void **state)
{
    (void)state;
    plan_circle();
    lindy_robot_params_t ideal = *P;
    for (int i = 0; i < NLEG; i++) ideal.leg[i].act.friction.coulomb = 0;
    assert_int_equal(lindy_model_init(&g_core.model, &ideal, NULL), LINDY_OK);
    assert_int_equal(lindy_playback_init(&g_core.pb, P, 0, 0), LINDY_OK);
    lindy_plant_t *pl = test_plant_make(P, NULL);
    double tau[LINDY_MAX_LEGS] = { 0 }, emax[LINDY_MAX_LEGS] = { 0 }, lo[LINDY_MAX_LEGS], hi[LINDY_MAX_LEGS];
    double resid_max = 0, viol = 0, track = 0, track_body = 0;
    char err[128];
    for (int k = 0; k <= 200; k++) {
        lindy_plant_state_t s;
        double e[3], r[9], tw[6], twd[6], ref[LINDY_MAX_LEGS], core[LINDY_MAX_LEGS], resid;
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_traj_se3_eval(&g_traj, k * 0.002, e, r, tw, twd);
        assert_int_equal(lindy_playback_torque_se3(&g_core.pb, e, r, tw, twd, s.q, s.qd, tau), LINDY_OK);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        assert_int_equal(lindy_plant_reference_torque(pl, ref, &resid), 0);
        assert_int_equal(core_idm(&g_core.model, s.pose, s.rot, s.twist, s.twist_d, core), LINDY_OK);
        resid_max = fmax(resid_max, resid);
        viol = fmax(viol, s.loop_violation_m);
        for (int j = 0; j < 3; j++) {
            /* the same omega read as a body-frame vector, R^T omega, the free joint's qvel form */
            const double wb = s.rot[j] * s.twist[3] + s.rot[3 + j] * s.twist[4] + s.rot[6 + j] * s.twist[5];
            track = fmax(track, fabs(s.twist[3 + j] - tw[3 + j]));
            track_body = fmax(track_body, fabs(wb - tw[3 + j]));
        }
        for (int i = 0; i < NLEG; i++) {
            emax[i] = fmax(emax[i], fabs(ref[i] - core[i]));
            if (k == 0 || core[i] < lo[i]) lo[i] = core[i];
            if (k == 0 || core[i] > hi[i]) hi[i] = core[i];
        }
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    }
    double rel[LINDY_MAX_LEGS], worst = 0;
    for (int i = 0; i < NLEG; i++) rel[i] = emax[i] / (hi[i] - lo[i]), worst = fmax(worst, rel[i]);
    print_message("gough_stewart: reference vs core IDM over 0.4 s: max |error| / range %.3g %.3g %.3g %.3g %.3g %.3g, "
                  "fit residual %.3g, loop violation %.3g m, omega off the reference by %.3g rad/s (read in the body "
                  "frame: %.3g rad/s)\n",
                  rel[0], rel[1], rel[2], rel[3], rel[4], rel[5], resid_max, viol, track, track_body);
    /* measured 0.0017 .. 0.0029 (the start, as the soft loops settle, dominates): bound at twice that */
    assert_true(worst < 0.006);
    for (int i = 0; i < NLEG; i++) assert_true(hi[i] - lo[i] > 100); /* the motion drives every leg */
    assert_true(resid_max < 1e-9);
    /* the plant's omega, in the base frame, follows the reference's within the playback's tracking (measured
     * 0.056 rad/s of some 6 rad/s); read as the free joint's body-frame vector it is off ten times more (0.54) */
    assert_true(track < 0.11);
    assert_true(track < 0.2 * track_body);
    lindy_plant_destroy(pl);
}

/* lindy-idm-check's Gough-Stewart motion, and a 10 % error of the platform's
 * mass (an unknown payload of 0.6 kg at E) must show. */
static void test_gough_idm_check_circle(void **state)
{
    (void)state;
    lindy_traj_spec_t spec;
    lindy_traj_spec_defaults(&spec);
    spec.size_m = SIZE_M;
    spec.peak_speed_mps = SPEED_MPS;
    spec.repeat = LAPS;
    spec.theta_amp_rad = ROT_AMP;
    lindy_idm_check_t r, w;
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    char err[256] = "";
    if (lindy_idm_check_run(P, &spec, &n, &r, err, sizeof err) != 0) fail_msg("%s", err);
    double fmax_n = 0;
    for (int i = 0; i < NLEG; i++) fmax_n = fmax(fmax_n, fmax(fabs(r.tau_min[i]), fabs(r.tau_max[i])));
    print_message("gough_stewart IDM check circle: NRMSE %.4f %.4f %.4f %.4f %.4f %.4f %% (max %.4f %%), loop "
                  "violation %.3g m, %ld samples, peak leg force %.4g N, tracking %.3g m\n",
                  100 * r.nrmse[0], 100 * r.nrmse[1], 100 * r.nrmse[2], 100 * r.nrmse[3], 100 * r.nrmse[4],
                  100 * r.nrmse[5], 100 * r.nrmse_max, r.loop_violation_max_m, r.samples, fmax_n,
                  r.tracking_err_max_m);
    assert_true(r.samples > 700);
    /* measured 0.084 .. 0.111 %, 2.4 um: bounds at twice that */
    for (int i = 0; i < NLEG; i++) assert_true(r.nrmse[i] <= 0.0023);
    assert_true(r.loop_violation_max_m <= 5e-6);
    const double peak = P->leg[0].act.peak_torque_nm * P->leg[0].act.gear_ratio;
    assert_true(fmax_n < peak);
    n.payload_kg = 0.1 * P->tool.mass_kg;
    if (lindy_idm_check_run(P, &spec, &n, &w, err, sizeof err) != 0) fail_msg("%s", err);
    print_message("gough_stewart IDM check circle, the platform 10 %% heavier: NRMSE %.3f %.3f %.3f %.3f %.3f %.3f %%\n",
                  100 * w.nrmse[0], 100 * w.nrmse[1], 100 * w.nrmse[2], 100 * w.nrmse[3], 100 * w.nrmse[4],
                  100 * w.nrmse[5]);
    /* measured 0.35 .. 0.45 %, four times the nominal: the rotors (11.8 kg on every leg) and the legs' own
     * masses carry much of the forces */
    for (int i = 0; i < NLEG; i++) assert_true(w.nrmse[i] > 3 * r.nrmse[i]);
    /* the square is not a free rotation's motion */
    spec.type = LINDY_TRAJ_TYPE_SQUARE;
    assert_int_not_equal(lindy_idm_check_run(P, &spec, &n, &w, err, sizeof err), 0);
    assert_non_null(strstr(err, "circle only"));
}

/* The perturbations reach the Gough-Stewart's bodies and follow the seed. */
static void test_gough_noise(void **state)
{
    (void)state;
    lindy_plant_t *nom, *a = test_plant_noise_pair(P, test_plant_noise(), &nom);
    test_plant_slide_perturbed(a, nom);
    /* geometry_m moves A_i and B_i: the slide reads the perturbed leg's length */
    lindy_plant_state_t s, t;
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(lindy_plant_sample(a, tau, &s), 0);
    assert_int_equal(lindy_plant_sample(nom, tau, &t), 0);
    double dq = 0;
    for (int i = 0; i < NLEG; i++) dq = fmax(dq, fabs(s.q[i] - t.q[i]));
    assert_true(dq > 1e-6 && dq < 4e-4);
    lindy_plant_destroy(a);
    lindy_plant_destroy(nom);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gough_loads_at_home),
        cmocka_unit_test(test_gough_rejects_other_structures),
        cmocka_unit_test(test_gough_holds_on_core_statics),
        cmocka_unit_test(test_gough_circle_motion),
        cmocka_unit_test(test_gough_reference_vs_core_idm),
        cmocka_unit_test(test_gough_idm_check_circle),
        cmocka_unit_test(test_gough_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
