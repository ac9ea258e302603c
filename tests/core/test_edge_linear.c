/* Tests of core/vision/edge_linear: the linear edge observer of Lemma 2
 * (3.92-3.111).
 *
 * Exact edges of the Quattro's rods at random poses (lindy_rod_edges, the
 * observer's own geometry) give the pose and, with n-dot = M_s X-dot
 * (3.8-3.11), the velocity back to rounding; edges with a small error give a
 * pose error of the same order; too few legs and bad input are refused.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "kin/kin.h"
#include "lindy_vec.h"
#include "vision/edge_linear.h"
#include "vision/rod.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"
#include "../harness/robot_util.h"

typedef lindy_real_t real;

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_camera_t g_cam;
static lindy_la_work_t g_w;

#define TOL_POSE 1e-9 /* m and rad */
#define TOL_RATE 1e-9 /* relative to the largest rate */

/* The pairs of every leg's rod `rod_of(leg)` at pose x moving at v; 0, or -1 when the pose is
 * not placed or an edge is singular. */
static int exact_pairs(const real x[4], const real v[4], unsigned rods, lindy_edge_pair_t e[4])
{
    if (lindy_kin_ikm(&g_m, x, &g_k) != LINDY_OK || lindy_kin_dkm1(&g_m, v, &g_k) != LINDY_OK) return -1;
    for (int leg = 0; leg < 4; leg++) {
        lindy_edge_kin_t ek;
        const int rod = (int)((rods >> leg) & 1u);
        if (lindy_rod_edges(&g_m, &g_cam, &g_k, leg, rod, &ek) != LINDY_OK) return -1;
        e[leg].leg = leg;
        e[leg].rod = rod;
        for (int s = 0; s < 2; s++)
            for (int i = 0; i < 3; i++) {
                e[leg].n[s][i] = ek.n[s][i];
                real d = 0;
                for (int j = 0; j < 4; j++) d += ek.mn[s][i * 4 + j] * v[j];
                e[leg].nd[s][i] = d; /* (3.8)-(3.11) */
            }
    }
    return 0;
}

static void test_exact_edges(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 92);
    double worst_x = 0, worst_v = 0, cond_max = 0;
    int solved = 0;
    for (int trial = 0; trial < 200; trial++) {
        real x[4], v[4], a[4], xe[4], ve[4];
        test_random_pose(&rng, &g_m, 0.15, x);
        test_random_rates(&rng, 2.0, 5.0, v, a);
        lindy_edge_pair_t e[4];
        if (exact_pairs(x, v, (unsigned)trial & 15u, e)) continue;
        lindy_edge_linear_info_t info;
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_edge_linear_pose(&g_m, &g_cam, e, 4, &g_w, xe, &info));
        assert_int_equal(rc, LINDY_OK);
        assert_int_equal(info.rows, 8);
        assert_int_equal(lindy_edge_linear_rate(&g_m, &g_cam, e, 4, xe, &g_w, ve, NULL), LINDY_OK);
        for (int j = 0; j < 4; j++) {
            worst_x = fmax(worst_x, fabs((double)(xe[j] - x[j])));
            worst_v = fmax(worst_v, fabs((double)(ve[j] - v[j])) / 5.0);
        }
        cond_max = fmax(cond_max, (double)info.cond);
        solved++;
    }
    print_message("%d poses from exact edges: pose error %.2e (m, rad), velocity %.2e relative; cond max %.0f\n",
                  solved, worst_x, worst_v, cond_max);
    assert_true(solved > 150);
    assert_true(worst_x < TOL_POSE);
    assert_true(worst_v < TOL_RATE);
}

/* A tilt of each plane by up to 1.7e-5 rad (1e-5 rms, 0.005 px at f = 512 px) moves the pose by
 * up to 0.74 mm, almost all of it in z: the lower legs are nearly parallel, so a common slide of
 * the leg ends along their axes is fixed only by the rods' small convergence, and each axis's
 * depth by the rod's apparent width (README, "Simultaneous acquisition"). The bound catches a
 * doubling of that sensitivity. */
static void test_small_error(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 93);
    double worst = 0;
    int solved = 0;
    for (int trial = 0; trial < 50; trial++) {
        real x[4], v[4], a[4], xe[4];
        test_random_pose(&rng, &g_m, 0.1, x);
        test_random_rates(&rng, 0, 0, v, a);
        lindy_edge_pair_t e[4];
        if (exact_pairs(x, v, 0, e)) continue;
        for (int leg = 0; leg < 4; leg++)
            for (int s = 0; s < 2; s++) {
                for (int i = 0; i < 3; i++) e[leg].n[s][i] += (real)test_rng_uniform(&rng, -1.7e-5, 1.7e-5);
                const real nn = lindy_v3_norm(e[leg].n[s]);
                for (int i = 0; i < 3; i++) e[leg].n[s][i] /= nn;
            }
        assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 4, &g_w, xe, NULL), LINDY_OK);
        worst = fmax(worst, sqrt((double)((xe[0] - x[0]) * (xe[0] - x[0]) + (xe[1] - x[1]) * (xe[1] - x[1]) +
                                          (xe[2] - x[2]) * (xe[2] - x[2]))));
        solved++;
    }
    print_message("planes tilted by 1e-5 rad rms: worst position error %.1f um\n", worst * 1e6);
    assert_true(solved > 30);
    assert_true(worst > 0);      /* the error does reach the estimate */
    assert_true(worst < 1.5e-3);
}

static void test_refused(void **state)
{
    (void)state;
    real x[4] = { 0, 0, 0, 0 }, v[4] = { 0, 0, 0, 0 }, xe[4];
    memcpy(x, g_m.p.home, sizeof x);
    lindy_edge_pair_t e[4];
    assert_int_equal(exact_pairs(x, v, 0, e), 0);
    /* two legs: the pose is not fixed */
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 2, &g_w, xe, NULL), LINDY_ERR_RANK);
    /* the same leg twice is still two legs */
    lindy_edge_pair_t d[3] = { e[0], e[1], e[1] };
    d[2].rod = 1 - d[2].rod;
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, d, 3, &g_w, xe, NULL), LINDY_ERR_RANK);
    /* three legs suffice */
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 3, &g_w, xe, NULL), LINDY_OK);
    assert_true(fabs((double)(xe[2] - x[2])) < TOL_POSE);
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 0, &g_w, xe, NULL), LINDY_ERR_ARG);
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, LINDY_EDGE_LINEAR_MAX + 1, &g_w, xe, NULL), LINDY_ERR_ARG);
    assert_int_equal(lindy_edge_linear_pose(NULL, &g_cam, e, 4, &g_w, xe, NULL), LINDY_ERR_ARG);
    e[3].leg = 4;
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 4, &g_w, xe, NULL), LINDY_ERR_ARG);
    e[3].leg = 3;
    e[3].rod = 2;
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 4, &g_w, xe, NULL), LINDY_ERR_ARG);
    e[3].rod = 0;
    e[1].n[0][2] = (real)NAN;
    assert_int_equal(lindy_edge_linear_pose(&g_m, &g_cam, e, 4, &g_w, xe, NULL), LINDY_ERR_NONFINITE);
    e[1].n[0][2] = 0;
    assert_int_equal(exact_pairs(x, v, 0, e), 0);
    e[2].nd[1][0] = (real)INFINITY;
    assert_int_equal(lindy_edge_linear_rate(&g_m, &g_cam, e, 4, x, &g_w, v, NULL), LINDY_ERR_NONFINITE);
}

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_edges),
        cmocka_unit_test(test_small_error),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
