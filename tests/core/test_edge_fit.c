/* Tests of core/vision/edge_fit on synthetic ROIs with known contours.
 *
 * A rod is a dark band between two straight pixel lines on a bright
 * background, rendered by 16 x 16 supersampling per pixel (exact to about
 * 1/256 of the contrast), optionally blurred with a separable Gaussian,
 * noised, saturated, cut short or partly covered by a dark blob. The camera
 * has no distortion, so a straight pixel line is a straight normalized line
 * and the fitted ^c n can be compared with the truth exactly.
 *
 * Error of a side: the largest distance, in px, between the true contour and
 * the fitted one at the two ends of the true contour's chord through the ROI.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "robot/robot_params.h"
#include "vision/edge_fit.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

typedef lindy_real_t real;

#define ROI 48
#define TEST_PI 3.14159265358979323846

typedef struct {
    double cu, cv;     /* a point on the axis, sensor px */
    double ang;        /* axis direction angle, rad (u right, v down) */
    double half_w;     /* half width, px */
    double t_min;      /* the rod exists for axis parameter t >= t_min (px from (cu, cv)); -1e9 = everywhere */
    double blur;       /* Gaussian sigma px, 0 = none */
    double noise;      /* uniform noise amplitude, levels */
    double bright, dark;
    int blob;          /* a dark disc over the left contour */
} scene_t;

static lindy_camera_t g_cam;
static uint8_t g_pix[ROI * ROI];
static const int ROI_X = 400, ROI_Y = 300;

static void scene_default(scene_t *s)
{
    memset(s, 0, sizeof *s);
    s->cu = ROI_X + 23.3;
    s->cv = ROI_Y + 24.1;
    s->ang = 0.3;
    s->half_w = 9.7;
    s->t_min = -1e9;
    s->bright = 230.0;
    s->dark = 20.0;
}

/* Outward unit normals: left = +perp, right = -perp, perp = (-sin, cos). */
static void true_lines(const scene_t *s, double line[2][3])
{
    const double px = -sin(s->ang), py = cos(s->ang);
    for (int k = 0; k < 2; k++) {
        const double sg = k == LINDY_EDGE_LEFT ? 1.0 : -1.0;
        const double a = sg * px, b = sg * py;
        line[k][0] = a;
        line[k][1] = b;
        line[k][2] = -(a * s->cu + b * s->cv) - s->half_w;
    }
}

static int inside_rod(const scene_t *s, double u, double v)
{
    const double du = u - s->cu, dv = v - s->cv;
    const double t = du * cos(s->ang) + dv * sin(s->ang);
    const double d = -du * sin(s->ang) + dv * cos(s->ang);
    return fabs(d) <= s->half_w && t >= s->t_min;
}

static void render(const scene_t *s, uint64_t seed)
{
    static double img[ROI * ROI], tmp[ROI * ROI];
    /* The blob: a disc of radius 4 px centred 2 px outside the left contour. */
    double blob_c[2];
    {
        double l[2][3];
        true_lines(s, l);
        const double bu = ROI_X + 12.0, bv = ROI_Y + 30.0;
        const double d = l[0][0] * bu + l[0][1] * bv + l[0][2] - 2.0;
        blob_c[0] = bu - d * l[0][0];
        blob_c[1] = bv - d * l[0][1];
    }
    for (int y = 0; y < ROI; y++)
        for (int x = 0; x < ROI; x++) {
            int cover = 0;
            for (int j = 0; j < 16; j++)
                for (int i = 0; i < 16; i++) {
                    const double u = ROI_X + x - 0.5 + (i + 0.5) / 16.0, v = ROI_Y + y - 0.5 + (j + 0.5) / 16.0;
                    int in = inside_rod(s, u, v);
                    if (s->blob && hypot(u - blob_c[0], v - blob_c[1]) < 4.0) in = 1;
                    cover += in;
                }
            img[y * ROI + x] = s->bright + (s->dark - s->bright) * cover / 256.0;
        }
    if (s->blur > 0) {
        double k[13];
        double sum = 0;
        for (int i = -6; i <= 6; i++) sum += (k[i + 6] = exp(-0.5 * i * i / (s->blur * s->blur)));
        for (int i = 0; i < 13; i++) k[i] /= sum;
        for (int pass = 0; pass < 2; pass++) {
            for (int y = 0; y < ROI; y++)
                for (int x = 0; x < ROI; x++) {
                    double a = 0;
                    for (int i = -6; i <= 6; i++) {
                        int xx = pass ? x : x + i, yy = pass ? y + i : y;
                        xx = xx < 0 ? 0 : (xx >= ROI ? ROI - 1 : xx);
                        yy = yy < 0 ? 0 : (yy >= ROI ? ROI - 1 : yy);
                        a += k[i + 6] * img[yy * ROI + xx];
                    }
                    tmp[y * ROI + x] = a;
                }
            memcpy(img, tmp, sizeof img);
        }
    }
    test_rng_t rng;
    test_rng_seed(&rng, seed);
    for (int i = 0; i < ROI * ROI; i++) {
        double l = img[i] + (s->noise > 0 ? test_rng_uniform(&rng, -s->noise, s->noise) : 0.0);
        l = floor(l + 0.5);
        g_pix[i] = (uint8_t)(l < 0 ? 0 : (l > 255 ? 255 : l));
    }
}

/* Largest distance (px) between the fitted line and the true one at the ends
 * of the true contour's chord through the window. */
static double side_error(const lindy_edge_side_t *f, const double truth[3])
{
    const double a = truth[0], b = truth[1], c = truth[2];
    const double mu = ROI_X + 23.5, mv = ROI_Y + 23.5;
    const double d = a * mu + b * mv + c;
    const double p0[2] = { mu - d * a, mv - d * b }, dir[2] = { -b, a };
    double worst = 0;
    for (int e = -1; e <= 1; e += 2) {
        /* Walk to the window border along the chord. */
        double t = 0;
        for (int i = 0; i < 200; i++) {
            const double u = p0[0] + (t + e * 0.25) * dir[0], v = p0[1] + (t + e * 0.25) * dir[1];
            if (u < ROI_X || v < ROI_Y || u > ROI_X + ROI - 1 || v > ROI_Y + ROI - 1) break;
            t += e * 0.25;
        }
        const double u = p0[0] + t * dir[0], v = p0[1] + t * dir[1];
        const double x = (u - 511.5) / 512.0, y = (v - 511.5) / 512.0;
        const double n0 = (double)f->n[0], n1 = (double)f->n[1], n2 = (double)f->n[2];
        const double dist = fabs(n0 * x + n1 * y + n2) / hypot(n0, n1) * 512.0;
        if (dist > worst) worst = dist;
    }
    return worst;
}

/* Predicted lines: the truth shifted outward by shift px and turned by rot rad about the ROI centre. */
static void predicted(const scene_t *s, double shift, double rot, real pred[2][3])
{
    scene_t p = *s;
    p.ang += rot;
    p.half_w += shift;
    double l[2][3];
    true_lines(&p, l);
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < 3; j++) pred[k][j] = (real)l[k][j];
}

static lindy_roi_t roi(void)
{
    lindy_roi_t r = { g_pix, ROI_X, ROI_Y, ROI, ROI };
    return r;
}

static int setup(void **state)
{
    (void)state;
    lindy_camera_params_t p = lindy_params_quattro.camera;
    p.k1 = 0;
    p.k2 = 0;
    return lindy_camera_init(&g_cam, &p) == LINDY_OK ? 0 : -1;
}

/* Runs the fit on the current image; returns the worst side error, both sides required found. */
static double fit_error(const scene_t *s, double shift, double rot, const lindy_edge_opts_t *o, lindy_edge_result_t *res)
{
    real pred[2][3];
    predicted(s, shift, rot, pred);
    lindy_roi_t r = roi();
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_edge_fit(&g_cam, &r, (const real(*)[3])pred, o, res));
    assert_int_equal(rc, LINDY_OK);
    double truth[2][3], worst = 0;
    true_lines(s, truth);
    for (int k = 0; k < 2; k++) {
        assert_true(res->side[k].found);
        const double e = side_error(&res->side[k], truth[k]);
        if (e > worst) worst = e;
    }
    return worst;
}

static void test_every_angle_and_subpixel_position(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    double worst = 0, sum = 0;
    int n = 0;
    for (int ia = 0; ia < 24; ia++)
        for (int ip = 0; ip < 4; ip++) {
            scene_t s;
            scene_default(&s);
            s.ang = ia * TEST_PI / 24.0 + 0.013;
            s.cu += 0.25 * ip;
            s.cv -= 0.17 * ip;
            s.half_w = 8.0 + 0.37 * ip;
            s.blur = 0.7;
            render(&s, 1);
            /* The prediction off by up to 2 px and 2 degrees, as the observer's may be. */
            const double e = fit_error(&s, (ip - 1.5) * 1.3, ((ia % 3) - 1) * 0.035, &o, &res);
            assert_true(res.side[0].npoints >= 24 && res.side[1].npoints >= 24);
            worst = fmax(worst, e);
            sum += e;
            n++;
        }
    print_message("96 rods, sigma 0.7 px: contour error mean %.4f px, max %.4f px\n", sum / n, worst);
    assert_true(sum / n < 0.02);
    assert_true(worst < 0.05);
}

static void test_blur_and_noise(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    double worst = 0;
    for (int i = 0; i < 12; i++) {
        scene_t s;
        scene_default(&s);
        s.ang = 0.2 + 0.25 * i;
        s.blur = 1.5;
        s.noise = 8.0;
        render(&s, 100 + (uint64_t)i);
        worst = fmax(worst, fit_error(&s, 1.0, 0.02, &o, &res));
        assert_true(res.side[0].rms_px < 0.5 && res.side[1].rms_px < 0.5);
    }
    print_message("sigma 1.5 px, +-8 levels noise: contour error max %.4f px\n", worst);
    assert_true(worst < 0.25);
}

static void test_saturated_background(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    scene_t s;
    scene_default(&s);
    s.bright = 280.0; /* clipped to 255: the bright side of the profile is cut, which moves the gradient peak */
    s.dark = 0.0;
    s.blur = 1.0;
    render(&s, 3);
    const double e = fit_error(&s, 1.5, 0.0, &o, &res);
    print_message("saturated: contour error %.4f px\n", e);
    assert_true(e < 0.15);
}

static void test_partial_rod(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    scene_t s;
    scene_default(&s);
    s.ang = 1.4;
    s.t_min = 0.0; /* the rod ends at the ROI's middle: half the contour */
    s.blur = 0.7;
    render(&s, 4);
    const double e = fit_error(&s, 0.5, 0.0, &o, &res);
    assert_true(res.side[0].npoints < 24 && res.side[0].npoints >= o.min_points);
    print_message("half rod: %d + %d points, contour error %.4f px\n", res.side[0].npoints, res.side[1].npoints, e);
    /* The points next to the rod's end see its blurred end face: a little bias. */
    assert_true(e < 0.2);
}

static void test_no_rod(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    scene_t s;
    scene_default(&s);
    s.half_w = 0.0;
    s.noise = 6.0;
    render(&s, 5);
    real pred[2][3];
    scene_t p = s;
    p.half_w = 9.0;
    predicted(&p, 0, 0, pred);
    lindy_roi_t r = roi();
    assert_int_equal(lindy_edge_fit(&g_cam, &r, (const real(*)[3])pred, &o, &res), LINDY_OK);
    assert_false(res.side[0].found);
    assert_false(res.side[1].found);
    /* All dark (the ROI inside the rod, or a blocked view): nothing either. */
    memset(g_pix, 20, sizeof g_pix);
    assert_int_equal(lindy_edge_fit(&g_cam, &r, (const real(*)[3])pred, &o, &res), LINDY_OK);
    assert_false(res.side[0].found || res.side[1].found);
    assert_int_equal(res.side[0].npoints, 0);
}

static void test_outliers_rejected_by_the_robust_weights(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    scene_t s;
    scene_default(&s);
    s.ang = 1.2;
    s.blob = 1;
    s.blur = 0.7;
    render(&s, 6);
    double truth[2][3];
    true_lines(&s, truth);
    const double robust = fit_error(&s, 0.0, 0.0, &o, &res);
    const int inl = res.side[0].ninliers, pts = res.side[0].npoints;
    o.robust = LINDY_EDGE_ROBUST_NONE;
    fit_error(&s, 0.0, 0.0, &o, &res);
    const double plain = side_error(&res.side[0], truth[0]);
    print_message("blob on the left contour: Tukey %.4f px (%d of %d inliers), plain %.4f px\n", robust, inl, pts, plain);
    assert_true(inl < pts);
    assert_true(robust < 0.08);
    assert_true(plain > 2.0 * robust);
}

static void test_orientation_of_the_normals(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    lindy_edge_result_t res;
    scene_t s;
    scene_default(&s);
    s.ang = 2.2;
    render(&s, 7);
    fit_error(&s, 0.0, 0.0, &o, &res);
    /* The axis point is on the rod side of both contours (1.99: n . c < 0), a far point outside one. */
    const double x = (s.cu - 511.5) / 512.0, y = (s.cv - 511.5) / 512.0;
    for (int k = 0; k < 2; k++) {
        const real *n = res.side[k].n;
        assert_true(fabs(sqrt((double)(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])) - 1.0) < 1e-6);
        assert_true((double)n[0] * x + (double)n[1] * y + (double)n[2] < 0.0);
    }
    /* Left and right normals point apart in the image. */
    const real *l = res.side[0].n, *r = res.side[1].n;
    assert_true((double)(l[0] * r[0] + l[1] * r[1]) < 0.0);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    assert_int_equal(lindy_edge_check_opts(&o), LINDY_OK);
    lindy_edge_result_t res;
    scene_t s;
    scene_default(&s);
    real pred[2][3];
    predicted(&s, 0, 0, pred);
    lindy_roi_t r = roi();
    assert_int_equal(lindy_edge_fit(NULL, &r, (const real(*)[3])pred, &o, &res), LINDY_ERR_ARG);
    lindy_roi_t small = r;
    small.w = 1;
    assert_int_equal(lindy_edge_fit(&g_cam, &small, (const real(*)[3])pred, &o, &res), LINDY_ERR_ARG);
    pred[1][0] *= 2;
    assert_int_equal(lindy_edge_fit(&g_cam, &r, (const real(*)[3])pred, &o, &res), LINDY_ERR_ARG);
    pred[1][0] = (real)NAN;
    assert_int_equal(lindy_edge_fit(&g_cam, &r, (const real(*)[3])pred, &o, &res), LINDY_ERR_NONFINITE);
    lindy_edge_opts_t bad = o;
    bad.max_points = LINDY_EDGE_MAX_POINTS + 1;
    assert_int_equal(lindy_edge_check_opts(&bad), LINDY_ERR_ARG);
    bad = o;
    bad.range_px = 0;
    assert_int_equal(lindy_edge_check_opts(&bad), LINDY_ERR_ARG);
    bad = o;
    bad.min_gradient = (real)NAN;
    assert_int_equal(lindy_edge_check_opts(&bad), LINDY_ERR_ARG);
    bad = o;
    bad.robust = (lindy_edge_robust_t)7;
    assert_int_equal(lindy_edge_check_opts(&bad), LINDY_ERR_ARG);
    bad = o;
    bad.min_points = o.max_points + 1;
    assert_int_equal(lindy_edge_check_opts(&bad), LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_angle_and_subpixel_position),
        cmocka_unit_test(test_blur_and_noise),
        cmocka_unit_test(test_saturated_background),
        cmocka_unit_test(test_partial_rod),
        cmocka_unit_test(test_no_rod),
        cmocka_unit_test(test_outliers_rejected_by_the_robust_weights),
        cmocka_unit_test(test_orientation_of_the_normals),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
