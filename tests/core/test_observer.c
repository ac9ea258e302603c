/* Tests of core/vision/observer: the sequential VVS observer on synthetic
 * contours of the Quattro's lower-leg rods.
 *
 * The truth moves along X(t) = X0 + t V + t^2/2 A. At every 2 ms one leg's
 * rod is "seen": contour points exactly on its true edges at that instant
 * (normalized coordinates), pushed with their instant. The observer starts
 * from encoder readings of a perturbed pose, so it must pull itself onto the
 * truth from the images alone.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "ctrl/ctc.h"
#include "kin/kin.h"
#include "vision/observer.h"
#include "vision/rod.h"
#include "vision/vvs_rows.h"
#include "../harness/alloc_count.h"
#include "../harness/edge_points.h"
#include "../harness/test_util.h"
#include "../harness/robot_util.h"

typedef lindy_real_t real;

#define PTS 16

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_camera_t g_cam;
static lindy_obs_t g_ob;
static lindy_scratch_t g_scratch;

static const real k_x0[4] = { (real)0.02, (real)-0.01, (real)-0.88, (real)0.1 };

static void truth_at(double t, const real v[4], const real a[4], real x[4], real xd[4])
{
    for (int j = 0; j < 4; j++) {
        x[j] = k_x0[j] + (real)t * v[j] + (real)(0.5 * t * t) * a[j];
        xd[j] = v[j] + (real)t * a[j];
    }
}

/* Edge kinematics of rod `rod` of leg `leg` at pose x. */
static void rod_edges(const real x[4], int leg, int rod, lindy_edge_kin_t *ek)
{
    const real zero[4] = { 0, 0, 0, 0 };
    assert_int_equal(lindy_kin_ikm(&g_m, x, &g_k), LINDY_OK);
    assert_int_equal(lindy_kin_dkm1(&g_m, zero, &g_k), LINDY_OK);
    const int e = g_m.leg_ke[leg][1];
    real b[3], lb[12];
    lindy_rod_end(&g_m, &g_k, leg, rod, b);
    test_lb4(&g_k, leg, lb);
    assert_int_equal(lindy_edge_kin(&g_cam, g_k.ke[e].x, b, g_m.p.leg[leg].rod_radius_m, g_k.comp[g_m.ke[e].comp_x].m4,
                                    lb, ek),
                     LINDY_OK);
}

/* Contour points on both true edges of the rod, around the image of its middle. */
static void contour(const real x[4], int leg, int rod, lindy_edge_result_t *fit)
{
    lindy_edge_kin_t ek;
    rod_edges(x, leg, rod, &ek);
    real mid[3], c[3];
    const int e = g_m.leg_ke[leg][1];
    for (int i = 0; i < 3; i++) mid[i] = (real)0.5 * (g_k.ke[e].a[i] + g_k.b[leg][i]);
    lindy_camera_to_camera(&g_cam, mid, c);
    const double x0 = (double)(c[0] / c[2]), y0 = (double)(c[1] / c[2]);
    for (int s = 0; s < 2; s++) test_points_on_edge(ek.n[s], x0, y0, PTS, 0.003, &fit->side[s]);
}

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

/* Encoder readings of pose x. */
static void encoders(const real x[4], real q[4])
{
    assert_int_equal(lindy_kin_ikm(&g_m, x, &g_k), LINDY_OK);
    for (int i = 0; i < 4; i++) q[i] = g_k.q[i];
}

/* Starts the observer off the truth at t = 0 by start_off, with the true velocity; x, xd: the truth. */
static void start_off_truth(const lindy_obs_opts_t *o, const real v[4], const real a[4], const real start_off[4], real x[4],
                            real xd[4])
{
    real q[LINDY_NQ_MAX] = { 0 }, xs[4];
    truth_at(0, v, a, x, xd);
    for (int j = 0; j < 4; j++) xs[j] = x[j] + start_off[j];
    encoders(xs, q);
    assert_int_equal(lindy_obs_init(&g_ob, &g_m, &g_cam, o, &g_scratch), LINDY_OK);
    assert_int_equal(lindy_obs_start(&g_ob, 0, q, NULL, xs), LINDY_OK);
    for (int j = 0; j < 4; j++) g_ob.xd[j] = v[j];
}

/* Runs n ROIs along the motion; returns the final position and theta errors. */
static void run(const lindy_obs_opts_t *o, const real v[4], const real a[4], const real start_off[4], int n,
                int with_accel, double *pos_err, double *th_err, double *vel_err)
{
    real x[4], xd[4];
    start_off_truth(o, v, a, start_off, x, xd);
    for (int k = 1; k <= n; k++) {
        const int64_t t_us = (int64_t)k * 2000;
        truth_at(1e-6 * (double)t_us, v, a, x, xd);
        lindy_edge_result_t fit;
        contour(x, k % 4, k % 2, &fit);
        const lindy_obs_input_t in = { NULL, 0, with_accel ? a : NULL };
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_obs_push(&g_ob, k % 4, k % 2, t_us, &fit));
        assert_int_equal(rc, LINDY_OK);
        LINDY_ASSERT_NO_ALLOC(rc = lindy_obs_update(&g_ob, &in));
        assert_int_equal(rc, LINDY_OK);
    }
    *pos_err = 0;
    for (int j = 0; j < 3; j++) *pos_err += (double)((g_ob.x[j] - x[j]) * (g_ob.x[j] - x[j]));
    *pos_err = sqrt(*pos_err);
    *th_err = fabs((double)(g_ob.x[3] - x[3]));
    *vel_err = 0;
    for (int j = 0; j < 3; j++) *vel_err += (double)((g_ob.xd[j] - xd[j]) * (g_ob.xd[j] - xd[j]));
    *vel_err = sqrt(*vel_err);
}

static void test_filter_converges_from_perturbed_start(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    const real v[4] = { (real)0.8, (real)-0.5, (real)0.3, (real)0.5 }, a[4] = { (real)-5, (real)3, (real)2, (real)-4 };
    const real off[4] = { (real)0.003, (real)-0.002, (real)0.002, (real)0.01 };
    double pe, te, ve;
    run(&o, v, a, off, 120, 1, &pe, &te, &ve);
    print_message("filter from 4 mm / 0.01 rad off: after 120 ROIs %.2e m, %.2e rad, velocity %.2e m/s\n", pe, te, ve);
    assert_true(pe < 5e-5);
    assert_true(te < 5e-4);
    assert_true(ve < 5e-3);
    assert_false(g_ob.diverged);
    /* The 12-state filter estimates the acceleration itself. */
    o.accel_prior = 0;
    run(&o, v, a, off, 200, 0, &pe, &te, &ve);
    print_message("12-state filter: %.2e m, %.2e rad, velocity %.2e m/s\n", pe, te, ve);
    assert_int_equal(g_ob.nstates, 12);
    assert_true(pe < 5e-4);
    assert_true(ve < 0.1);
}

/* The thesis variant on a robot at rest, started on the truth, with exact
 * contours: its first estimate waits for K ROIs, and it stays put. (It takes
 * the velocity from the pose steps, 3.2.3.3; lindy-observe measures how that
 * behaves in motion.) */
static void test_thesis_variant_holds_a_static_robot(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.velocity = LINDY_OBS_VEL_THESIS;
    const real z[4] = { 0, 0, 0, 0 };
    double pe, te, ve;
    for (int ev = 0; ev < 2; ev++) {
        o.evolution = ev ? LINDY_OBS_CONST_ACCEL : LINDY_OBS_CONST_VEL;
        run(&o, z, z, z, 40, 0, &pe, &te, &ve);
        print_message("thesis %s, static: %.2e m, %.2e rad, %.2e m/s\n", ev ? "const_accel" : "const_vel", pe, te, ve);
        assert_int_equal(g_ob.stats.updates, 40 - (o.window - 1));
        assert_true(pe < 1e-9);
        assert_true(te < 1e-8);
        assert_true(ve < 1e-6);
    }
}

/* The thesis variant along X(t) = x0 + t v from a start off the truth by off (with the true
 * velocity), one ROI per 2 ms, or all four legs at every instant when simultaneous; err[k] is
 * the largest pose error (m and rad) after update k. */
static void thesis_run(const lindy_obs_opts_t *o, const real v[4], const real off[4], int n, int simultaneous,
                       double *err)
{
    const real z[4] = { 0, 0, 0, 0 };
    real x[4], xd[4];
    start_off_truth(o, v, z, off, x, xd);
    for (int k = 1; k <= n; k++) {
        const int64_t t_us = (int64_t)k * 2000;
        truth_at(1e-6 * (double)t_us, v, z, x, xd);
        for (int l = 0; l < (simultaneous ? 4 : 1); l++) {
            const int leg = (k + l) % 4, rod = (k + l) % 2;
            lindy_edge_result_t fit;
            contour(x, leg, rod, &fit);
            assert_int_equal(lindy_obs_push(&g_ob, leg, rod, t_us, &fit), LINDY_OK);
        }
        assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_OK);
        err[k] = 0;
        for (int j = 0; j < 4; j++) err[k] = fmax(err[k], fabs((double)(g_ob.x[j] - x[j])));
    }
}

/* The thesis's law with its interaction matrix L_e = C* H (3.24, 3.27) on edges evolved back
 * with the estimated velocity (3.18), velocity from the pose law (3.2.3.3), pulls the virtual
 * robot onto a moving one. The earlier transcription (no 3.18, rows dt H from the last
 * estimate) grew errors 1.07 x a cycle: from 0.2 mm it left the workspace. */
static void test_thesis_accel_pulls_in_in_motion(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.velocity = LINDY_OBS_VEL_THESIS;
    o.evolution = LINDY_OBS_CONST_ACCEL;
    const real v[4] = { (real)0.5, (real)-0.3, (real)0.2, 0 };
    const real off[4] = { (real)2e-4, (real)-1e-4, (real)1e-4, (real)1e-3 };
    static double err[201];
    thesis_run(&o, v, off, 200, 0, err);
    print_message("thesis const_accel from 0.2 mm / 1 mrad off, 0.6 m/s: %.2e after 4 ROIs, %.2e after 100, %.2e after 200\n",
                  err[4], err[100], err[200]);
    assert_true(err[100] < 0.1 * off[3]);
    assert_true(err[200] < 0.05 * off[3]);
}

/* The thesis variant's stacked system is the thesis's, point by point: for K ROIs of a virtual
 * robot at X with velocity V, its normal equations equal those of lindy_vvs_rows on the edges
 * evolved back to each ROI, n - tau M_n V (3.18), with the rows C* [M_n, tau/2 M_n] of (3.24),
 * (3.27) and tau the ROI's offset from the newest (the observer scales the second block by
 * 1 / T_w and whitens by fx / sigma). */
static void test_thesis_rows_are_the_interaction_matrix(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.velocity = LINDY_OBS_VEL_THESIS;
    o.evolution = LINDY_OBS_CONST_ACCEL;
    const real off[4] = { (real)1e-3, (real)-5e-4, (real)8e-4, (real)4e-3 };
    const real vv[4] = { (real)0.3, (real)-0.2, (real)0.1, (real)0.4 };
    real xs[4], q[LINDY_NQ_MAX] = { 0 };
    for (int j = 0; j < 4; j++) xs[j] = k_x0[j] + off[j];
    encoders(xs, q);
    assert_int_equal(lindy_obs_init(&g_ob, &g_m, &g_cam, &o, &g_scratch), LINDY_OK);
    assert_int_equal(lindy_obs_start(&g_ob, 0, q, NULL, xs), LINDY_OK);
    memcpy(g_ob.xd, vv, sizeof vv);
    const int K = o.window;
    static lindy_edge_result_t fits[LINDY_OBS_MAX_WINDOW];
    static real e[LINDY_OBS_MAX_WINDOW * 2 * PTS], L[LINDY_OBS_MAX_WINDOW * 2 * PTS * 8];
    for (int k = 1; k <= K; k++) {
        contour(k_x0, k % 4, k % 2, &fits[k - 1]);
        assert_int_equal(lindy_obs_push(&g_ob, k % 4, k % 2, (int64_t)k * 2000, &fits[k - 1]), LINDY_OK);
    }
    assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_OK);
    const lindy_obs_work_t *w = &g_scratch.stage.obs;
    const int rows = g_ob.stats.rows;
    int nrows = 0;
    for (int k = 1; k <= K; k++) {
        lindy_edge_kin_t ek;
        rod_edges(xs, k % 4, k % 2, &ek);
        const real tau = (real)(2e-3 * (k - K));
        real n[2][3];
        for (int sd = 0; sd < 2; sd++)
            for (int r = 0; r < 3; r++) {
                n[sd][r] = ek.n[sd][r];
                for (int j = 0; j < 4; j++) n[sd][r] += tau * ek.mn[sd][r * 4 + j] * vv[j];
            }
        assert_int_equal(lindy_vvs_rows(&fits[k - 1], (const real(*)[3])n, &ek, tau, 8, e, L,
                                        LINDY_OBS_MAX_WINDOW * 2 * PTS, &nrows), LINDY_OK);
    }
    const double wi = (double)g_cam.p.fx / (double)o.image_sigma_px, tw = 2e-3 * K;
    double n_obs[8][8], n_pts[8][8], g_obs[8], g_pts[8], ee = 0;
    for (int r = 0; r < nrows; r++) ee += wi * wi * (double)e[r] * (double)e[r];
    for (int i = 0; i < 8; i++) {
        const double di = i < 4 ? 1 : 1 / tw;
        g_obs[i] = g_pts[i] = 0;
        for (int r = 0; r < rows; r++) g_obs[i] += (double)w->a[r * 8 + i] * (double)w->b[r];
        for (int r = 0; r < nrows; r++) g_pts[i] -= wi * wi * di * (double)L[r * 8 + i] * (double)e[r];
        for (int j = 0; j < 8; j++) {
            const double dj = j < 4 ? 1 : 1 / tw;
            n_obs[i][j] = n_pts[i][j] = 0;
            for (int r = 0; r < rows; r++) n_obs[i][j] += (double)w->a[r * 8 + i] * (double)w->a[r * 8 + j];
            for (int r = 0; r < nrows; r++) n_pts[i][j] += wi * wi * di * dj * (double)L[r * 8 + i] * (double)L[r * 8 + j];
        }
    }
    /* each entry against the scale of its row and column, sqrt(N_ii N_jj) and sqrt(N_ii e^T e) */
    double worst = 0;
    for (int i = 0; i < 8; i++) {
        worst = fmax(worst, fabs(g_obs[i] - g_pts[i]) / sqrt(n_pts[i][i] * ee));
        for (int j = 0; j < 8; j++) worst = fmax(worst, fabs(n_obs[i][j] - n_pts[i][j]) / sqrt(n_pts[i][i] * n_pts[j][j]));
    }
    print_message("thesis rows: %d compressed, %d points; normal equations equal to %.1e (relative)\n", rows, nrows, worst);
    assert_int_equal(rows, 6 * K);
    assert_true(worst < 1e-9);
}

/* The pose step alone (const_vel) with Xdot = Xdot_u: a velocity error eps moves a ROI of age
 * i cycles by i T eps; the step takes it up and becomes the next velocity. Each pose direction
 * is seen mostly by one leg, so its ROI ages 0..3 in turn and the error map is [[1-g, g i],
 * [-g, g i]] on (error/T, eps) with g = lambda T: 1.32 x a cycle at g = 1, stable below 0.5
 * (README, "The thesis variant"). All four legs at one instant leave no age: stable at g = 1. */
static void test_thesis_const_vel_stability(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.velocity = LINDY_OBS_VEL_THESIS;
    o.evolution = LINDY_OBS_CONST_VEL;
    const real z[4] = { 0, 0, 0, 0 }, off[4] = { (real)1e-4, 0, 0, 0 };
    static double err[101];
    thesis_run(&o, z, off, 24, 0, err);
    const double growth = pow(err[24] / err[8], 1.0 / 16);
    print_message("const_vel, gain 1, sequential: %.2e after 24 ROIs, %.3f x a cycle\n", err[24], growth);
    assert_true(err[24] > 10 * off[0]);
    assert_true(growth > 1.2 && growth < 1.45);
    o.gain = (real)0.4;
    thesis_run(&o, z, off, 100, 0, err);
    print_message("const_vel, gain 0.4, sequential: %.2e after 100 ROIs\n", err[100]);
    assert_true(err[100] < 1e-3 * off[0]);
    o.gain = 1;
    thesis_run(&o, z, off, 8, 1, err);
    print_message("const_vel, gain 1, simultaneous: %.2e after 8 instants\n", err[8]);
    assert_true(err[8] < 1e-6 * off[0]);
}

/* The compressed rows reproduce the per-point error: the residual the
 * monitor reports equals the rms of the (3.12) errors over all points. */
static void test_compressed_residual_equals_point_residual(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.velocity = LINDY_OBS_VEL_THESIS;
    o.evolution = LINDY_OBS_CONST_ACCEL;
    o.window = 1; /* the newest ROI only: no evolution of the edges */
    real q[LINDY_NQ_MAX] = { 0 }, xv[4];
    const real off[4] = { (real)0.001, 0, (real)0.001, (real)0.003 };
    for (int j = 0; j < 4; j++) xv[j] = k_x0[j] + off[j];
    encoders(xv, q);
    assert_int_equal(lindy_obs_init(&g_ob, &g_m, &g_cam, &o, &g_scratch), LINDY_OK);
    assert_int_equal(lindy_obs_start(&g_ob, 0, q, NULL, xv), LINDY_OK);
    lindy_edge_result_t fit;
    contour(k_x0, 2, 1, &fit);
    fit.side[0].weight[3] = (real)0.25;
    assert_int_equal(lindy_obs_push(&g_ob, 2, 1, 0, &fit), LINDY_OK);
    assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_OK);
    lindy_edge_kin_t ek;
    rod_edges(xv, 2, 1, &ek);
    real e[2 * PTS], L[2 * PTS * 4];
    int nrows = 0;
    assert_int_equal(lindy_vvs_rows(&fit, (const real(*)[3])ek.n, &ek, 0, 4, e, L, 2 * PTS, &nrows), LINDY_OK);
    double s = 0;
    for (int i = 0; i < nrows; i++) s += (double)e[i] * (double)e[i];
    const double expect = sqrt(s / nrows) * (double)g_cam.p.fx;
    print_message("residual %.6f px, from the points %.6f px\n", (double)g_ob.stats.resid_px, expect);
    assert_true(expect > 0.1);
    assert_true(fabs((double)g_ob.stats.resid_px - expect) < 1e-6 * expect);
}

static void test_encoder_fusion_without_edges(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.fusion = 1;
    real q[LINDY_NQ_MAX] = { 0 }, xs[4], qt[4];
    for (int j = 0; j < 4; j++) xs[j] = k_x0[j] + (real)(j == 3 ? 0.01 : 0.002);
    encoders(xs, q);
    encoders(k_x0, qt);
    assert_int_equal(lindy_obs_init(&g_ob, &g_m, &g_cam, &o, &g_scratch), LINDY_OK);
    assert_int_equal(lindy_obs_start(&g_ob, 0, q, NULL, xs), LINDY_OK);
    lindy_edge_result_t empty;
    memset(&empty, 0, sizeof empty);
    for (int k = 1; k <= 30; k++) {
        assert_int_equal(lindy_obs_push(&g_ob, k % 4, 0, (int64_t)k * 2000, &empty), LINDY_OK);
        const lindy_obs_input_t in = { qt, (int64_t)k * 2000, NULL };
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_obs_update(&g_ob, &in));
        assert_int_equal(rc, LINDY_OK);
    }
    double err = 0;
    for (int j = 0; j < 4; j++) err = fmax(err, fabs((double)(g_ob.x[j] - k_x0[j])));
    print_message("encoders only, 30 updates: %.2e\n", err);
    assert_true(err < 1e-5);
    /* 30 ROIs without edges in a row raise the flag. */
    assert_true(g_ob.diverged);
    assert_int_equal(g_ob.stats.rois_no_edges, 30);
}

static void test_divergence_flag_on_large_residuals(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.div_count = 2;
    o.div_resid_px = 1;
    real q[LINDY_NQ_MAX] = { 0 };
    encoders(k_x0, q);
    assert_int_equal(lindy_obs_init(&g_ob, &g_m, &g_cam, &o, &g_scratch), LINDY_OK);
    assert_int_equal(lindy_obs_start(&g_ob, 0, q, NULL, k_x0), LINDY_OK);
    /* A good ROI, then two pushed under the wrong leg (no pose explains them). */
    const int wrong[3] = { 0, 1, 1 };
    const int flag[3] = { 0, 0, 1 };
    for (int k = 0; k < 3; k++) {
        lindy_edge_result_t fit;
        const int leg = k % 4;
        contour(k_x0, wrong[k] ? (leg + 2) % 4 : leg, 0, &fit);
        assert_int_equal(lindy_obs_push(&g_ob, leg, 0, (int64_t)(k + 1) * 2000, &fit), LINDY_OK);
        g_ob.o.window = 1; /* each update sees only its own ROI */
        (void)lindy_obs_update(&g_ob, NULL);
        if (wrong[k]) assert_true(g_ob.stats.resid_px > 1);
        assert_int_equal(g_ob.diverged, flag[k]);
    }
}

static void test_bad_arguments(void **state)
{
    (void)state;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    assert_int_equal(lindy_obs_check_opts(&o), LINDY_OK);
    lindy_obs_opts_t b = o;
    b.window = 0;
    assert_int_equal(lindy_obs_check_opts(&b), LINDY_ERR_ARG);
    b = o;
    b.window = LINDY_OBS_MAX_WINDOW + 1;
    assert_int_equal(lindy_obs_check_opts(&b), LINDY_ERR_ARG);
    b = o;
    b.image_sigma_px = 0;
    assert_int_equal(lindy_obs_check_opts(&b), LINDY_ERR_ARG);
    b = o;
    b.damping = (real)NAN;
    assert_int_equal(lindy_obs_check_opts(&b), LINDY_ERR_ARG);
    const real gains[3] = { 0, (real)1.01, (real)NAN };
    for (int i = 0; i < 3; i++) {
        b = o;
        b.gain = gains[i];
        assert_int_equal(lindy_obs_check_opts(&b), LINDY_ERR_ARG);
    }
    assert_int_equal(lindy_obs_init(&g_ob, &g_m, &g_cam, &o, &g_scratch), LINDY_OK);
    assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_ERR_ARG); /* not started */
    real q[LINDY_NQ_MAX] = { 0 };
    encoders(k_x0, q);
    assert_int_equal(lindy_obs_start(&g_ob, 0, q, NULL, NULL), LINDY_OK);
    assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_ERR_ARG); /* no ROI */
    lindy_edge_result_t fit;
    contour(k_x0, 0, 0, &fit);
    assert_int_equal(lindy_obs_push(&g_ob, 4, 0, 2000, &fit), LINDY_ERR_ARG);
    assert_int_equal(lindy_obs_push(&g_ob, 0, 2, 2000, &fit), LINDY_ERR_ARG);
    fit.side[0].xy[0][0] = (real)NAN;
    assert_int_equal(lindy_obs_push(&g_ob, 0, 0, 2000, &fit), LINDY_ERR_NONFINITE);
    /* A ROI older than the state is refused by the update. */
    contour(k_x0, 0, 0, &fit);
    assert_int_equal(lindy_obs_push(&g_ob, 0, 0, 4000, &fit), LINDY_OK);
    assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_OK);
    assert_int_equal(lindy_obs_push(&g_ob, 1, 0, 2000, &fit), LINDY_OK);
    assert_int_equal(lindy_obs_update(&g_ob, NULL), LINDY_ERR_ARG);
}

/* One scratch for the observer and the CTC, as lindy-ctl and the target run them, must give
 * exactly the results of a scratch each: neither keeps anything in it between calls, and
 * their working arrays overlay each other there (lindy_scratch.h). The whole shared one is
 * overwritten with garbage before every call. The CTC runs in LCS, BS and ES, which between
 * them use every working array of its stage. */
#define SHARED_NCTC 3
static void garbage(lindy_scratch_t *s, int call) { memset(s, 0xA5 ^ (call * 0x3C), sizeof *s); }

static void test_shared_scratch_with_ctc(void **state)
{
    (void)state;
    static const lindy_ctc_space_t spaces[SHARED_NCTC] = { LINDY_CTC_LCS, LINDY_CTC_BS, LINDY_CTC_ES };
    static lindy_obs_t ob[2];
    static lindy_ctc_t ctc[2][SHARED_NCTC];
    static lindy_scratch_t sh, own_ob, own_ctc[SHARED_NCTC];
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    o.fusion = 1;
    const real v[4] = { (real)0.05, (real)-0.03, (real)0.02, (real)0.2 }, a[4] = { 0, 0, 0, 0 };
    real q[LINDY_NQ_MAX] = { 0 };
    encoders(k_x0, q);
    assert_int_equal(lindy_obs_init(&ob[0], &g_m, &g_cam, &o, NULL), LINDY_ERR_ARG);
    assert_int_equal(lindy_obs_init(&ob[0], &g_m, &g_cam, &o, &sh), LINDY_OK);
    assert_int_equal(lindy_obs_init(&ob[1], &g_m, &g_cam, &o, &own_ob), LINDY_OK);
    for (int c = 0; c < SHARED_NCTC; c++) {
        lindy_ctc_opts_t co;
        lindy_ctc_defaults(&co);
        co.space = spaces[c];
        assert_int_equal(lindy_ctc_init(&ctc[0][c], &g_m, &g_cam, &co, &sh), LINDY_OK);
        assert_int_equal(lindy_ctc_init(&ctc[1][c], &g_m, &g_cam, &co, &own_ctc[c]), LINDY_OK);
    }
    for (int i = 0; i < 2; i++) {
        if (i == 0) garbage(&sh, 0);
        assert_int_equal(lindy_obs_start(&ob[i], 0, q, NULL, NULL), LINDY_OK);
    }
    for (int k = 1; k <= 40; k++) {
        const int64_t t_us = 2000 * (int64_t)k;
        real x[4], xd[4], qm[4];
        truth_at((double)t_us * 1e-6, v, a, x, xd);
        lindy_edge_result_t fit;
        contour(x, k % 4, k / 4 % 2, &fit);
        encoders(x, qm);
        const lindy_obs_input_t in = { qm, t_us, NULL };
        const lindy_ctc_ref_t ref = { { x[0], x[1], x[2], x[3] }, { xd[0], xd[1], xd[2], xd[3] }, { 0, 0, 0, 0 } };
        lindy_ctc_out_t out[2][SHARED_NCTC];
        for (int i = 0; i < 2; i++) {
            assert_int_equal(lindy_obs_push(&ob[i], k % 4, k / 4 % 2, t_us, &fit), LINDY_OK);
            if (i == 0) garbage(&sh, 1);
            assert_int_equal(lindy_obs_update(&ob[i], &in), LINDY_OK);
            lindy_ctc_meas_t meas;
            memset(&meas, 0, sizeof meas);
            lindy_obs_predict(&ob[i], t_us + 4500, NULL, meas.x, meas.xd);
            for (int c = 0; c < SHARED_NCTC; c++) {
                if (i == 0) garbage(&sh, 2 + c);
                assert_int_equal(lindy_ctc_step(&ctc[i][c], &ref, &meas, &out[i][c]), LINDY_OK);
            }
        }
        assert_memory_equal(ob[0].x, ob[1].x, sizeof ob[0].x);
        assert_memory_equal(ob[0].xd, ob[1].xd, sizeof ob[0].xd);
        assert_memory_equal(ob[0].cov, ob[1].cov, sizeof ob[0].cov);
        for (int c = 0; c < SHARED_NCTC; c++) {
            const lindy_ctc_out_t *s0 = &out[0][c], *s1 = &out[1][c];
            assert_memory_equal(s0->tau, s1->tau, sizeof s0->tau);
            assert_memory_equal(s0->tau_idm, s1->tau_idm, sizeof s0->tau_idm);
            assert_memory_equal(s0->pose_acc, s1->pose_acc, sizeof s0->pose_acc);
            assert_memory_equal(s0->omega, s1->omega, sizeof s0->omega);
            assert_memory_equal(&s0->err_norm, &s1->err_norm, sizeof s0->err_norm);
        }
    }
    assert_int_equal(ob[0].stats.updates, 40);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filter_converges_from_perturbed_start),
        cmocka_unit_test(test_thesis_variant_holds_a_static_robot),
        cmocka_unit_test(test_thesis_rows_are_the_interaction_matrix),
        cmocka_unit_test(test_thesis_accel_pulls_in_in_motion),
        cmocka_unit_test(test_thesis_const_vel_stability),
        cmocka_unit_test(test_compressed_residual_equals_point_residual),
        cmocka_unit_test(test_encoder_fusion_without_edges),
        cmocka_unit_test(test_divergence_flag_on_large_residuals),
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_shared_scratch_with_ctc),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
