/* The core's contour fit on the plant camera's images: the lower-leg rods of
 * the Quattro at random poses, rendered by sim/camera (4 sub-exposures of a
 * static scene, default blur, shot and read noise), fitted by
 * core/vision/edge_fit from predictions 1.5 px off, and compared with the
 * analytic normals of core/vision/edge_kin (1.97-1.98).
 *
 * Error of a side: the angle between the fitted and the true ^c n, and the
 * distance in px between the true contour and the fitted one at the ROI
 * centre's nearest contour point.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "camera/render.h"
#include "kin/kin.h"
#include "plant_geom.h"
#include "vision/edge_fit.h"
#include "vision/edge_kin.h"
#include "../harness/test_util.h"
#include "../harness/robot_util.h"

#define ROI 48

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_plant_geom_t g_geom;
static lindy_cam_snapshot_t g_snap[2];
static lindy_camera_t g_cam;
static uint8_t g_pix[ROI * ROI];

static void test_fit_on_rendered_rods(void **state)
{
    (void)state;
    const lindy_camera_params_t *cp = &lindy_params_quattro.camera;
    char err[256] = "";
    assert_int_equal(lindy_model_init(&g_m, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_plant_geom_build(&g_geom, &lindy_params_quattro, NULL, err, sizeof err), 0);
    assert_int_equal(lindy_camera_init(&g_cam, cp), LINDY_OK);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(cp, &ro);
    assert_non_null(r);
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    test_rng_t rng;
    test_rng_seed(&rng, 5);
    double worst_px = 0, worst_ang = 0, sum_px = 0;
    int sides = 0, missing = 0;
    for (int trial = 0; trial < 8; trial++) {
        lindy_real_t pr[4];
        test_random_pose(&rng, &g_m, 0.2, pr);
        assert_int_equal(lindy_kin_ikm(&g_m, pr, &g_k), LINDY_OK);
        const lindy_real_t zero[4] = { 0, 0, 0, 0 };
        assert_int_equal(lindy_kin_dkm1(&g_m, zero, &g_k), LINDY_OK);
        /* The plant's rods at this pose: each parallelogram rod offset along z_pi from the A-B line. */
        memset(g_snap, 0, sizeof g_snap);
        g_snap[1].t_s = 5e-4;
        for (int leg = 0; leg < g_m.nleg; leg++) {
            const int e = g_m.leg_ke[leg][1];
            for (int side = -1; side <= 1; side += 2) {
                lindy_cam_body_t *b = &g_snap[0].body[g_snap[0].nbody++];
                for (int c = 0; c < 3; c++) {
                    const double off = 0.5 * side * g_m.p.leg[leg].rod_spacing_m * g_m.p.leg[leg].axis[c];
                    b->p0[c] = g_k.ke[e].a[c] + off;
                    b->p1[c] = g_k.b[leg][c] + off;
                }
                b->radius = g_m.p.leg[leg].rod_radius_m;
            }
        }
        g_snap[1].nbody = g_snap[0].nbody;
        memcpy(g_snap[1].body, g_snap[0].body, sizeof g_snap[0].body);
        for (int rod = 0; rod < g_snap[0].nbody; rod++) {
            const lindy_cam_body_t *b = &g_snap[0].body[rod];
            lindy_real_t p[3], a[3], x[3], uv[2];
            for (int c = 0; c < 3; c++) {
                a[c] = (lindy_real_t)b->p0[c];
                x[c] = (lindy_real_t)(b->p1[c] - b->p0[c]);
            }
            const lindy_real_t len = (lindy_real_t)sqrt((double)(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
            for (int c = 0; c < 3; c++) { x[c] /= len; p[c] = a[c] + (lindy_real_t)0.6 * len * x[c]; }
            if (lindy_camera_project(&g_cam, p, uv) != LINDY_OK) continue;
            const lindy_cam_window_t w = { (int)lround((double)uv[0]) - ROI / 2, (int)lround((double)uv[1]) - ROI / 2, ROI, ROI };
            if (w.x < 0 || w.y < 0 || w.x + ROI > cp->width_px || w.y + ROI > cp->height_px) continue;
            assert_int_equal(lindy_cam_render_roi(r, &w, 0.0, 5e-4, g_snap, 2, (uint64_t)(trial * 16 + rod), g_pix), LINDY_CAM_OK);
            /* Truth from the core's edge model (velocity maps unused here). */
            lindy_edge_kin_t ek;
            const lindy_real_t m0[12] = { 0 };
            if (lindy_edge_kin(&g_cam, x, a, (lindy_real_t)b->radius, m0, m0, &ek) != LINDY_OK) continue;
            lindy_real_t pred[2][3], truth[2][3];
            const lindy_real_t cu = (lindy_real_t)(w.x + 0.5 * (ROI - 1)), cv = (lindy_real_t)(w.y + 0.5 * (ROI - 1));
            for (int s = 0; s < 2; s++) {
                assert_int_equal(lindy_camera_plane_to_pixel_line(&g_cam, ek.n[s], cu, cv, 20, truth[s]), LINDY_OK);
                memcpy(pred[s], truth[s], sizeof pred[s]);
                pred[s][2] -= (lindy_real_t)1.5; /* predicted 1.5 px outward */
            }
            /* Skip ROIs another rod crosses: occlusion is the ROI predictor's job. */
            int crowded = 0;
            for (int o = 0; o < g_snap[0].nbody && !crowded; o++) {
                if (o == rod) continue;
                lindy_real_t q[3], quv[2];
                for (int t = 0; t <= 20 && !crowded; t++) {
                    for (int c = 0; c < 3; c++)
                        q[c] = (lindy_real_t)(g_snap[0].body[o].p0[c] + 0.05 * t * (g_snap[0].body[o].p1[c] - g_snap[0].body[o].p0[c]));
                    if (lindy_camera_project(&g_cam, q, quv) == LINDY_OK && fabs((double)(quv[0] - uv[0])) < ROI && fabs((double)(quv[1] - uv[1])) < ROI)
                        crowded = 1;
                }
            }
            if (crowded) continue;
            const lindy_roi_t roi = { g_pix, w.x, w.y, ROI, ROI };
            lindy_edge_result_t res;
            assert_int_equal(lindy_edge_fit(&g_cam, &roi, (const lindy_real_t(*)[3])pred, &eo, &res), LINDY_OK);
            for (int s = 0; s < 2; s++) {
                if (!res.side[s].found) { missing++; continue; }
                const lindy_real_t *n = res.side[s].n, *t = ek.n[s];
                const double c = (double)(n[0] * t[0] + n[1] * t[1] + n[2] * t[2]);
                worst_ang = fmax(worst_ang, acos(fmin(1.0, c)));
                /* Pixel distance at the ROI centre's foot on the true line. */
                const double d = (double)(truth[s][0] * cu + truth[s][1] * cv + truth[s][2]);
                const double fu = (double)cu - d * (double)truth[s][0], fv = (double)cv - d * (double)truth[s][1];
                lindy_real_t fl[3];
                assert_int_equal(lindy_camera_plane_to_pixel_line(&g_cam, n, cu, cv, 20, fl), LINDY_OK);
                const double e = fabs((double)fl[0] * fu + (double)fl[1] * fv + (double)fl[2]);
                worst_px = fmax(worst_px, e);
                sum_px += e;
                sides++;
            }
        }
    }
    lindy_cam_renderer_destroy(r);
    print_message("%d rendered contours: mean %.4f px, worst %.4f px, worst normal angle %.2e rad, %d not found\n", sides,
                  sum_px / sides, worst_px, worst_ang, missing);
    assert_true(sides >= 20);
    assert_int_equal(missing, 0);
    assert_true(sum_px / sides < 0.02);
    assert_true(worst_px < 0.06);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_on_rendered_rods),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
