/* The core's contour fit on the plant camera's images: the lower-leg rods of
 * the Quattro at random poses, rendered by sim/camera (4 sub-exposures of a
 * static scene, default blur, shot and read noise), fitted by
 * core/vision/edge_fit from predictions 1.5 px off, and compared with the
 * analytic normals of core/vision/edge_kin (1.97-1.98).
 *
 * Error of a side: the angle between the fitted and the true ^c n, and the
 * distance in px between the true contour and the fitted one at the ROI
 * centre's nearest contour point.
 *
 * Then the Gough-Stewart: its cylinders, pistons and platform rendered from
 * above, one ROI on the visible part of every piston, and the pose the
 * SE(3) virtual visual servoing (core/vision/vvs_se3) finds in those fits.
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
#include "vision/vvs_se3.h"
#include "kin/pose_se3.h"
#include "../harness/test_util.h"
#include "../harness/robot_util.h"

#define ROI 48
/* The Gough-Stewart's pose from one image: 7.8 um and 1.2e-4 rad at most measured */
#define BOUND_E 1.6e-5
#define BOUND_R 2.5e-4

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_plant_geom_t g_geom;
static lindy_cam_snapshot_t g_snap[2];
static lindy_camera_t g_cam;
static uint8_t g_pix[ROI * ROI];

/* The robot's model, its camera, a renderer with the default blur and noise, and the fit's defaults. */
static lindy_cam_renderer_t *setup(const lindy_robot_params_t *p, lindy_edge_opts_t *eo)
{
    assert_int_equal(lindy_model_init(&g_m, p, NULL), LINDY_OK);
    assert_int_equal(lindy_camera_init(&g_cam, &p->camera), LINDY_OK);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&p->camera, &ro);
    assert_non_null(r);
    lindy_edge_defaults(eo);
    return r;
}

static void test_fit_on_rendered_rods(void **state)
{
    (void)state;
    const lindy_camera_params_t *cp = &lindy_params_quattro.camera;
    char err[256] = "";
    assert_int_equal(lindy_plant_geom_build(&g_geom, &lindy_params_quattro, NULL, err, sizeof err), 0);
    lindy_edge_opts_t eo;
    lindy_cam_renderer_t *r = setup(&lindy_params_quattro, &eo);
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

/* The plant's capsules of the Gough-Stewart at the state in k (sim/plant_mjcf_gough.c): each
 * cylinder (0.02 m) from A_i, each piston to B_i, the platform's six edges. */
static void gough_scene(const lindy_model_t *m, const lindy_kin_t *k, lindy_cam_snapshot_t *snap)
{
    snap->nbody = 0;
    for (int i = 0; i < m->nleg; i++) {
        const lindy_leg_params_t *l = &m->p.leg[i];
        const lindy_real_t *x = k->ke[m->leg_ke[i][1]].x;
        lindy_cam_body_t *cy = &snap->body[snap->nbody++], *pi = &snap->body[snap->nbody++];
        for (int c = 0; c < 3; c++) {
            cy->p0[c] = l->base_m[c];
            cy->p1[c] = l->base_m[c] + l->upper_len_m * x[c];
            pi->p0[c] = k->b[i][c] - l->lower_len_m * x[c];
            pi->p1[c] = k->b[i][c];
        }
        cy->radius = 0.02;
        pi->radius = l->rod_radius_m;
    }
    for (int i = 0; i < m->nleg; i++) {
        lindy_cam_body_t *b = &snap->body[snap->nbody++];
        for (int c = 0; c < 3; c++) b->p0[c] = k->b[i][c], b->p1[c] = k->b[(i + 1) % m->nleg][c];
        b->radius = 0.01;
    }
}

static void test_gough_pose_from_rendered_legs(void **state)
{
    (void)state;
    const lindy_camera_params_t *cp = &lindy_params_gough_stewart.camera;
    lindy_edge_opts_t eo;
    lindy_cam_renderer_t *r = setup(&lindy_params_gough_stewart, &eo);
    static lindy_edge_result_t fits[LINDY_MAX_LEGS];
    static lindy_vvs_se3_work_t w;
    const lindy_vvs_se3_opts_t vo = { 1, 1e-6 };
    test_rng_t rng;
    test_rng_seed(&rng, 41);
    double worst_e = 0, worst_r = 0, sum_e = 0, worst_ang = 0;
    int poses = 0, rois = 0;
    for (int trial = 0; trial < 6; trial++) {
        lindy_real_t et[3], phi[3], rt[9];
        for (int j = 0; j < 3; j++) {
            et[j] = (lindy_real_t)(g_m.p.home[j] + test_rng_uniform(&rng, -0.04, 0.04));
            phi[j] = (lindy_real_t)test_rng_uniform(&rng, -0.1, 0.1);
        }
        lindy_se3_rot_exp(phi, rt);
        assert_int_equal(lindy_kin_ikm_se3(&g_m, et, rt, &g_k), LINDY_OK);
        memset(g_snap, 0, sizeof g_snap);
        gough_scene(&g_m, &g_k, &g_snap[0]);
        g_snap[1] = g_snap[0];
        g_snap[1].t_s = 5e-4;
        memset(fits, 0, sizeof fits);
        for (int i = 0; i < g_m.nleg; i++) {
            /* the middle of the piston's part out of the cylinder */
            const lindy_real_t *x = g_k.ke[g_m.leg_ke[i][1]].x;
            const lindy_real_t lc = g_m.p.leg[i].upper_len_m, mid = (lindy_real_t)0.5 * (lc + g_k.q[i]);
            lindy_real_t p[3], uv[2];
            for (int c = 0; c < 3; c++) p[c] = g_m.p.leg[i].base_m[c] + mid * x[c];
            if (lindy_camera_project(&g_cam, p, uv) != LINDY_OK) continue;
            const lindy_cam_window_t win = { (int)lround((double)uv[0]) - ROI / 2, (int)lround((double)uv[1]) - ROI / 2, ROI, ROI };
            if (win.x < 0 || win.y < 0 || win.x + ROI > cp->width_px || win.y + ROI > cp->height_px) continue;
            assert_int_equal(lindy_cam_render_roi(r, &win, 0.0, 5e-4, g_snap, 2, (uint64_t)(trial * 8 + i), g_pix),
                             LINDY_CAM_OK);
            lindy_edge_kin_t ek;
            const lindy_real_t m0[12] = { 0 };
            assert_int_equal(lindy_edge_kin(&g_cam, x, g_k.b[i], g_m.p.leg[i].rod_radius_m, m0, m0, &ek), LINDY_OK);
            lindy_real_t pred[2][3];
            const lindy_real_t cu = (lindy_real_t)(win.x + 0.5 * (ROI - 1)), cv = (lindy_real_t)(win.y + 0.5 * (ROI - 1));
            for (int s = 0; s < 2; s++) {
                assert_int_equal(lindy_camera_plane_to_pixel_line(&g_cam, ek.n[s], cu, cv, 20, pred[s]), LINDY_OK);
                pred[s][2] -= (lindy_real_t)1.5; /* predicted 1.5 px outward */
            }
            const lindy_roi_t roi = { g_pix, win.x, win.y, ROI, ROI };
            assert_int_equal(lindy_edge_fit(&g_cam, &roi, (const lindy_real_t(*)[3])pred, &eo, &fits[i]), LINDY_OK);
            rois += fits[i].side[0].found && fits[i].side[1].found;
            for (int s = 0; s < 2; s++) {
                const lindy_real_t *n = fits[i].side[s].n, *t = ek.n[s];
                worst_ang = fmax(worst_ang, acos(fmin(1.0, (double)(n[0] * t[0] + n[1] * t[1] + n[2] * t[2]))));
            }
        }
        /* from 5 mm and 0.02 rad off */
        lindy_real_t e[3] = { et[0] + (lindy_real_t)0.005, et[1] - (lindy_real_t)0.003, et[2] }, r0[9];
        const lindy_real_t dphi[3] = { 0.01, -0.01, 0.02 };
        lindy_real_t dr[9];
        lindy_se3_rot_exp(dphi, dr);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                r0[a * 3 + b] = 0;
                for (int c = 0; c < 3; c++) r0[a * 3 + b] += dr[a * 3 + c] * rt[c * 3 + b];
            }
        lindy_kin_t kw;
        int rc = LINDY_OK;
        for (int it = 0; it < 10 && rc == LINDY_OK; it++) rc = lindy_vvs_se3_step(&g_m, &g_cam, fits, &vo, &kw, &w, e, r0, NULL);
        assert_int_equal(rc, LINDY_OK);
        double de = 0;
        for (int j = 0; j < 3; j++) de = fmax(de, fabs((double)(e[j] - et[j])));
        worst_e = fmax(worst_e, de);
        worst_r = fmax(worst_r, (double)lindy_se3_rot_dist(r0, rt));
        sum_e += de;
        poses++;
    }
    lindy_cam_renderer_destroy(r);
    print_message("gough_stewart: %d poses, %d pistons fitted on both sides (worst normal %.2e rad): pose from one "
                  "image, E max %.3g m (mean %.3g), R max %.3g rad\n", poses, rois, worst_ang, worst_e, sum_e / poses,
                  worst_r);
    assert_int_equal(rois, 6 * poses);
    assert_true(worst_ang < 2.6e-3);
    assert_true(worst_e < BOUND_E);
    assert_true(worst_r < BOUND_R);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_on_rendered_rods),
        cmocka_unit_test(test_gough_pose_from_rendered_legs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
