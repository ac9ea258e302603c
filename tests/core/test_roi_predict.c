/* Tests of core/vision/roi_predict: the window placement of (3.49) and the
 * visit schedule, on the Quattro with its base camera. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "kin/kin.h"
#include "vision/observer.h"
#include "vision/rod.h"
#include "vision/roi_predict.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

typedef lindy_real_t real;

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_camera_t g_cam;

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

static void test_alternate_schedule_covers_both_rods_at_both_ends(void **state)
{
    (void)state;
    lindy_roipred_opts_t o;
    lindy_roipred_defaults(&o);
    assert_int_equal(o.schedule, LINDY_ROIPRED_ALTERNATE);
    int seen[2][2] = { { 0, 0 }, { 0, 0 } };
    int last = 1;
    for (long v = 0; v < 4; v++) {
        int rod;
        real frac;
        lindy_roipred_schedule(&o, v, last, &rod, &frac);
        assert_int_not_equal(rod, last);
        assert_true(frac == 0 || frac == 1);
        seen[rod][frac > (real)0.5]++;
        last = rod;
    }
    for (int r = 0; r < 2; r++)
        for (int e = 0; e < 2; e++) assert_int_equal(seen[r][e], 1);
    o.schedule = LINDY_ROIPRED_FIXED;
    for (long v = 0; v < 4; v++) {
        int rod;
        real frac;
        lindy_roipred_schedule(&o, v, 1, &rod, &frac);
        assert_int_equal(rod, 1);
        assert_true(frac == (real)0.5);
    }
}

/* The window is centred on the image of B_j - d_j x_j of the rod asked for,
 * lies inside the sensor, and a preference for the upper end gives a larger
 * d_j than one for the lower end B_j. */
static void test_window_on_the_rod_and_inside_the_sensor(void **state)
{
    (void)state;
    lindy_roipred_opts_t o;
    lindy_roipred_defaults(&o);
    assert_int_equal(lindy_roipred_check_opts(&o, &g_cam), LINDY_OK);
    const real poses[3][4] = { { 0, 0, (real)-0.8903, 0 },
                               { (real)0.1, (real)-0.05, (real)-0.95, (real)0.3 },
                               { (real)-0.12, (real)0.1, (real)-0.80, (real)-0.4 } };
    for (int p = 0; p < 3; p++)
        for (int leg = 0; leg < 4; leg++)
            for (int rod = 0; rod < 2; rod++) {
                lindy_roipred_t low, high;
                int rc;
                LINDY_ASSERT_NO_ALLOC(rc = lindy_roi_predict(&g_m, &g_cam, &o, poses[p], leg, rod, 0, &g_k, &low));
                assert_int_equal(rc, LINDY_OK);
                LINDY_ASSERT_NO_ALLOC(rc = lindy_roi_predict(&g_m, &g_cam, &o, poses[p], leg, rod, 1, &g_k, &high));
                assert_int_equal(rc, LINDY_OK);
                const lindy_roipred_t *w[2] = { &low, &high };
                for (int i = 0; i < 2; i++) {
                    assert_int_equal(w[i]->leg, leg);
                    assert_true(w[i]->x >= o.margin_px && w[i]->y >= o.margin_px);
                    assert_true(w[i]->x + w[i]->w <= g_cam.p.width_px - o.margin_px);
                    assert_true(w[i]->y + w[i]->h <= g_cam.p.height_px - o.margin_px);
                    /* The centre is the image of the rod point at d_m from its lower end. */
                    real b[3], pt[3], uv[2];
                    assert_int_equal(lindy_kin_ikm(&g_m, poses[p], &g_k), LINDY_OK);
                    lindy_rod_end(&g_m, &g_k, leg, w[i]->rod, b);
                    const real *x = g_k.ke[g_m.leg_ke[leg][1]].x;
                    for (int j = 0; j < 3; j++) pt[j] = b[j] - w[i]->d_m * x[j];
                    assert_int_equal(lindy_camera_project(&g_cam, pt, uv), LINDY_OK);
                    assert_true(fabs((double)(uv[0] - w[i]->center_uv[0])) < 1e-6);
                    assert_true(fabs((double)(uv[1] - w[i]->center_uv[1])) < 1e-6);
                    assert_true(uv[0] >= (real)w[i]->x && uv[0] <= (real)(w[i]->x + w[i]->w));
                    assert_true(uv[1] >= (real)w[i]->y && uv[1] <= (real)(w[i]->y + w[i]->h));
                    /* Both predicted contours cross the window. */
                    for (int s = 0; s < 2; s++) {
                        const real *l = w[i]->pred[s];
                        const real dist = l[0] * uv[0] + l[1] * uv[1] + l[2];
                        assert_true(fabs((double)dist) < 0.5 * w[i]->w);
                    }
                }
                if (low.rod == high.rod) assert_true(high.d_m > low.d_m);
            }
}

static void test_no_window_off_the_sensor_and_bad_arguments(void **state)
{
    (void)state;
    lindy_roipred_opts_t o;
    lindy_roipred_defaults(&o);
    lindy_roipred_t w;
    const real home[4] = { 0, 0, (real)-0.8903, 0 };
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &o, home, 0, 0, (real)1.5, &g_k, &w), LINDY_ERR_ARG);
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &o, home, 0, 2, 0, &g_k, &w), LINDY_ERR_ARG);
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &o, home, 4, 0, 0, &g_k, &w), LINDY_ERR_ARG);
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &o, home, 0, 0, (real)NAN, &g_k, &w), LINDY_ERR_ARG);
    /* A window as large as the sensor cannot keep its margin. */
    o.roi_w = o.roi_h = 128;
    o.margin_px = 460;
    assert_int_equal(lindy_roipred_check_opts(&o, &g_cam), LINDY_ERR_ARG);
    lindy_roipred_defaults(&o);
    o.schedule = (lindy_roipred_schedule_t)7;
    assert_int_equal(lindy_roipred_check_opts(&o, &g_cam), LINDY_ERR_ARG);
    /* Clearance so large that every candidate meets another body. */
    lindy_roipred_defaults(&o);
    o.clear_px = 2000;
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &o, home, 0, 0, 0, &g_k, &w), LINDY_ERR_UNREACHABLE);
    assert_true(w.tried > 0);
}

/* The prediction error: zero for a fit on the predicted contours, the rod's
 * apparent width for a fit of the left side on the right contour. */
static void test_prediction_error(void **state)
{
    (void)state;
    lindy_roipred_opts_t o;
    lindy_roipred_defaults(&o);
    const real home[4] = { 0, 0, (real)-0.8903, 0 };
    lindy_roipred_t w;
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &o, home, 1, 0, (real)0.5, &g_k, &w), LINDY_OK);
    static lindy_edge_result_t fit;
    memset(&fit, 0, sizeof fit);
    assert_true(lindy_roipred_error_px(&g_cam, &w, &fit) < 0);
    for (int s = 0; s < 2; s++) {
        fit.side[s].found = 1;
        memcpy(fit.side[s].n, w.n[s], sizeof fit.side[s].n);
    }
    real e;
    LINDY_ASSERT_NO_ALLOC(e = lindy_roipred_error_px(&g_cam, &w, &fit));
    assert_true(e >= 0 && e < 0.02);
    memcpy(fit.side[0].n, w.n[1], sizeof fit.side[0].n);
    fit.side[1].found = 0;
    e = lindy_roipred_error_px(&g_cam, &w, &fit);
    /* the two contours are about a rod diameter apart: 2 r f / depth, 10 .. 40 px here */
    assert_true(e > 5 && e < 60);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alternate_schedule_covers_both_rods_at_both_ends),
        cmocka_unit_test(test_window_on_the_rod_and_inside_the_sensor),
        cmocka_unit_test(test_no_window_off_the_sensor_and_bad_arguments),
        cmocka_unit_test(test_prediction_error),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
