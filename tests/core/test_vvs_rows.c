/* Tests of core/vision/vvs_rows: the posture error (3.12) and interaction
 * matrix (3.27) of the VVS, on the Quattro's lower legs seen by its camera.
 *
 * Reference contour points are placed exactly on the true edges (normalized
 * coordinates), so the error vanishes at the true pose; the interaction
 * matrix is checked against central differences of the error; and repeated
 * damped least-squares steps (3.31)-(3.32) on the four legs at one instant
 * bring a perturbed virtual pose onto the true one.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "kin/kin.h"
#include "la/la.h"
#include "lindy_vec.h"
#include "vision/vvs_rows.h"
#include "../harness/alloc_count.h"
#include "../harness/edge_points.h"
#include "../harness/test_util.h"
#include "../harness/robot_util.h"

typedef lindy_real_t real;

/* Raw rows of four legs go to one dls, so they must fit the LA capacity (the observer
 * itself compresses each side to 3 rows). */
#define PTS 6
#define MAXR (4 * 2 * PTS)
_Static_assert(MAXR <= LINDY_LA_MAX_ROWS, "test rows exceed LINDY_LA_MAX_ROWS");

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_camera_t g_cam;
static lindy_la_work_t g_w;
static lindy_edge_result_t g_ref[4];
static real g_e[MAXR], g_L[MAXR * 8], g_e2[MAXR];

/* Edge kinematics of the lower-leg axis of every leg at pose. */
static void edges_at(const real pose[4], lindy_edge_kin_t ek[4])
{
    const real zero[4] = { 0, 0, 0, 0 };
    assert_int_equal(lindy_kin_ikm(&g_m, pose, &g_k), LINDY_OK);
    assert_int_equal(lindy_kin_dkm1(&g_m, zero, &g_k), LINDY_OK);
    for (int leg = 0; leg < 4; leg++) {
        const int e = g_m.leg_ke[leg][1];
        real lb[12];
        test_lb4(&g_k, leg, lb);
        assert_int_equal(lindy_edge_kin(&g_cam, g_k.ke[e].x, g_k.b[leg], g_m.p.leg[leg].rod_radius_m,
                                        g_k.comp[g_m.ke[e].comp_x].m4, lb, &ek[leg]),
                         LINDY_OK);
    }
}

/* Reference points on the true edges, spread around the rod's middle. */
static void reference_points(const real pose[4])
{
    lindy_edge_kin_t ek[4];
    edges_at(pose, ek);
    for (int leg = 0; leg < 4; leg++) {
        const int e = g_m.leg_ke[leg][1];
        real mid[3], c[3];
        for (int i = 0; i < 3; i++) mid[i] = (real)0.5 * (g_k.ke[e].a[i] + g_k.b[leg][i]);
        lindy_camera_to_camera(&g_cam, mid, c);
        const double x0 = (double)(c[0] / c[2]), y0 = (double)(c[1] / c[2]);
        for (int s = 0; s < 2; s++) test_points_on_edge(ek[leg].n[s], x0, y0, PTS, 0.004, &g_ref[leg].side[s]);
    }
}

/* Stacks the rows of the four legs for the virtual pose. */
static int stack(const real pose[4], int ncols, real dt, real *e, real *L)
{
    lindy_edge_kin_t ek[4];
    edges_at(pose, ek);
    int nrows = 0;
    for (int leg = 0; leg < 4; leg++) {
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_vvs_rows(&g_ref[leg], (const real(*)[3])ek[leg].n, &ek[leg], dt, ncols, e, L,
                                                  MAXR, &nrows));
        assert_int_equal(rc, LINDY_OK);
    }
    return nrows;
}

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

static const real k_truth[4] = { (real)0.03, (real)-0.02, (real)-0.52, (real)0.2 };

static void test_zero_error_at_truth(void **state)
{
    (void)state;
    reference_points(k_truth);
    const int n = stack(k_truth, 4, 0, g_e, g_L);
    assert_int_equal(n, MAXR);
    double worst = 0;
    for (int i = 0; i < n; i++) worst = fmax(worst, fabs((double)g_e[i]));
    assert_true(worst < 1e-12);
}

static void test_interaction_matrix_by_central_differences(void **state)
{
    (void)state;
    reference_points(k_truth);
    const real x[4] = { (real)0.035, (real)-0.024, (real)-0.515, (real)0.23 };
    const int n = stack(x, 4, 0, g_e, g_L);
    const real v[4] = { (real)0.3, (real)-0.5, (real)0.4, (real)1.1 };
    const double h = 1e-6;
    real xp[4], xm[4];
    for (int j = 0; j < 4; j++) { xp[j] = x[j] + (real)h * v[j]; xm[j] = x[j] - (real)h * v[j]; }
    static real Lt[MAXR * 8];
    stack(xp, 4, 0, g_e2, Lt);
    static real em[MAXR];
    stack(xm, 4, 0, em, Lt);
    double worst = 0, scale = 0;
    for (int i = 0; i < n; i++) {
        double an = 0;
        for (int j = 0; j < 4; j++) an += (double)g_L[i * 4 + j] * (double)v[j];
        const double fd = ((double)g_e2[i] - (double)em[i]) / (2 * h);
        worst = fmax(worst, fabs(an - fd));
        scale = fmax(scale, fabs(fd));
    }
    print_message("L_e v vs central difference: worst %.2e of %.2e\n", worst, scale);
    assert_true(scale > 1e-3);
    assert_true(worst < 1e-6 * scale);
}

static void test_acceleration_columns(void **state)
{
    (void)state;
    reference_points(k_truth);
    const real dt = (real)-0.006;
    const int n = stack(k_truth, 8, dt, g_e, g_L);
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 4; k++)
            assert_true(fabs((double)g_L[i * 8 + 4 + k] - 0.5 * (double)dt * (double)g_L[i * 8 + k]) < 1e-15);
}

static void test_damped_steps_converge(void **state)
{
    (void)state;
    reference_points(k_truth);
    real x[4] = { k_truth[0] + (real)0.005, k_truth[1] - (real)0.004, k_truth[2] + (real)0.006, k_truth[3] - (real)0.05 };
    double err = 1;
    int it = 0;
    for (; it < 12 && err > 1e-10; it++) {
        const int n = stack(x, 4, 0, g_e, g_L);
        for (int i = 0; i < n; i++) g_e[i] = -g_e[i]; /* b = -lambda e, lambda = 1 (3.32) */
        real u[4];
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_la_dls(u, g_L, g_e, n, 4, (real)1e-9, &g_w, NULL));
        assert_int_equal(rc, LINDY_OK);
        for (int j = 0; j < 4; j++) x[j] += u[j];
        err = 0;
        for (int j = 0; j < 4; j++) err = fmax(err, fabs((double)(x[j] - k_truth[j])));
    }
    print_message("static VVS on 4 legs: %d damped steps to %.2e\n", it, err);
    assert_true(err < 1e-10);
    assert_true(it <= 8);
}

static void test_capacity_and_arguments(void **state)
{
    (void)state;
    reference_points(k_truth);
    lindy_edge_kin_t ek[4];
    edges_at(k_truth, ek);
    int nrows = MAXR - 2 * PTS + 1;
    assert_int_equal(lindy_vvs_rows(&g_ref[0], (const real(*)[3])ek[0].n, &ek[0], 0, 4, g_e, g_L, MAXR, &nrows),
                     LINDY_ERR_CAPACITY);
    assert_int_equal(nrows, MAXR - 2 * PTS + 1);
    nrows = 0;
    assert_int_equal(lindy_vvs_rows(&g_ref[0], (const real(*)[3])ek[0].n, &ek[0], 0, 6, g_e, g_L, MAXR, &nrows),
                     LINDY_ERR_ARG);
    /* Outliers and missing sides give no rows. */
    g_ref[0].side[1].found = 0;
    g_ref[0].side[0].weight[3] = 0;
    assert_int_equal(lindy_vvs_rows(&g_ref[0], (const real(*)[3])ek[0].n, &ek[0], 0, 4, g_e, g_L, MAXR, &nrows), LINDY_OK);
    assert_int_equal(nrows, PTS - 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_zero_error_at_truth),
        cmocka_unit_test(test_interaction_matrix_by_central_differences),
        cmocka_unit_test(test_acceleration_columns),
        cmocka_unit_test(test_damped_steps_converge),
        cmocka_unit_test(test_capacity_and_arguments),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
