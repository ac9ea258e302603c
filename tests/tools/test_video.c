/* lindy-video's drawing and scene helpers (tools/video/): the font's glyphs,
 * outlines just outside their box and clipped at the image's border, pixel
 * lines a u + b v + c = 0 drawn one point per column (or row) inside their
 * box and nothing for a line that misses it or is not one, text and shading;
 * the true pose carried between ground-truth samples, and the scene of the
 * Quattro at home (rods, arms, nacelle bars) where the camera sees it. */
#define _GNU_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "../../tools/video/video_draw.h"
#include "../../tools/video/video_font.h"
#include "../../tools/video/video_scene.h"
#include "robot/robot_params.h"
#include "vision/camera.h"

#define W 64
#define H 48

static uint8_t g_rgb[3 * W * H];
static lindy_video_img_t g_img = { g_rgb, W, H };
static const lindy_video_rgb_t RED = { 255, 0, 0 };

static void clear(uint8_t level) { memset(g_rgb, level, sizeof g_rgb); }
static const uint8_t *px(int x, int y) { return g_rgb + 3 * (y * W + x); }
static int is_red(int x, int y) { return px(x, y)[0] == 255 && px(x, y)[1] == 0 && px(x, y)[2] == 0; }
static int count_red(void)
{
    int n = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) n += is_red(x, y);
    return n;
}

static void test_font(void **state)
{
    (void)state;
    uint8_t a[LINDY_FONT_H], b[LINDY_FONT_H];
    assert_int_equal(lindy_font_glyph('A', a), 1);
    static const uint8_t want[LINDY_FONT_H] = { 0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11 };
    assert_memory_equal(a, want, LINDY_FONT_H);
    assert_int_equal(lindy_font_glyph('a', b), 1); /* lower case as upper case */
    assert_memory_equal(a, b, LINDY_FONT_H);
    assert_int_equal(lindy_font_glyph(' ', b), 1);
    for (int r = 0; r < LINDY_FONT_H; r++) assert_int_equal(b[r], 0);
    assert_int_equal(lindy_font_glyph('~', b), 0); /* not in the font: a box */
    assert_int_equal(b[0], 0x1F);
    assert_int_equal(b[3], 0x11);
    assert_int_equal(lindy_font_glyph((char)0xE9, b), 0);
    for (const char *s = "0123456789.:-/%()ABCDEFGHIJKLMNOPQRSTUVWXYZ"; *s; s++) {
        assert_int_equal(lindy_font_glyph(*s, b), 1);
        int bits = 0;
        for (int r = 0; r < LINDY_FONT_H; r++) {
            assert_true(b[r] < 0x20); /* five columns */
            bits += b[r] != 0;
        }
        assert_true(bits > 0);
    }
}

static void test_gray_and_blit(void **state)
{
    (void)state;
    static uint8_t gray[W * H];
    for (int i = 0; i < W * H; i++) gray[i] = (uint8_t)(i % 251);
    lindy_video_gray(&g_img, gray);
    assert_int_equal(px(5, 3)[0], gray[3 * W + 5]);
    assert_int_equal(px(5, 3)[2], gray[3 * W + 5]);
    const uint8_t win[4] = { 1, 2, 3, 4 }; /* 2 x 2, half off the right and bottom border */
    lindy_video_blit_gray(&g_img, win, W - 1, H - 1, 2, 2);
    assert_int_equal(px(W - 1, H - 1)[1], 1);
    lindy_video_blit_gray(&g_img, win, -1, -1, 2, 2);
    assert_int_equal(px(0, 0)[0], 4);
}

static void test_outline(void **state)
{
    (void)state;
    clear(100);
    const lindy_video_box_t b = { 10, 10, 20, 16 };
    lindy_video_outline(&g_img, b, 2, RED);
    /* the ring x 8..21, y 8..17 without the box itself */
    assert_int_equal(count_red(), 14 * 10 - 10 * 6);
    assert_true(is_red(8, 8) && is_red(21, 17) && is_red(9, 12) && is_red(20, 12));
    assert_false(is_red(10, 10) || is_red(19, 15) || is_red(7, 12) || is_red(22, 12));
    /* at the corner of the image: only what falls inside, nothing written outside the buffer */
    clear(100);
    lindy_video_outline(&g_img, (lindy_video_box_t){ 0, 0, 4, 4 }, 3, RED);
    assert_int_equal(count_red(), 7 * 7 - 4 * 4);
    clear(100);
    lindy_video_outline(&g_img, (lindy_video_box_t){ 200, 200, 210, 210 }, 2, RED);
    lindy_video_outline(&g_img, b, 0, RED);
    assert_int_equal(count_red(), 0);
}

static void test_line(void **state)
{
    (void)state;
    const lindy_video_box_t box = { 4, 4, 40, 30 };
    clear(0);
    const double horiz[3] = { 0, 1, -10 }; /* v = 10 */
    assert_int_equal(lindy_video_line(&g_img, horiz, box, 1, RED), 36);
    assert_int_equal(count_red(), 36);
    assert_true(is_red(4, 10) && is_red(39, 10));
    assert_false(is_red(3, 10) || is_red(40, 10) || is_red(20, 9));
    clear(0);
    const double vert[3] = { -1, 0, 12 }; /* u = 12, the normal's sign does not matter */
    assert_int_equal(lindy_video_line(&g_img, vert, box, 2, RED), 26);
    assert_int_equal(count_red(), 52);
    assert_true(is_red(12, 4) && is_red(13, 29));
    clear(0);
    const double diag[3] = { M_SQRT1_2, -M_SQRT1_2, 0 }; /* u = v: from (4, 4) to (29, 29) */
    assert_int_equal(lindy_video_line(&g_img, diag, box, 1, RED), 26);
    assert_true(is_red(4, 4) && is_red(29, 29) && is_red(17, 17));
    assert_false(is_red(30, 30));
    clear(0);
    const double miss[3] = { 0, 1, -35 }, none[3] = { 0, 0, 1 }, nan_line[3] = { NAN, 1, 0 }, inf_line[3] = { 0, 1, -INFINITY };
    assert_int_equal(lindy_video_line(&g_img, miss, box, 1, RED), 0);
    assert_int_equal(lindy_video_line(&g_img, none, box, 1, RED), 0);
    assert_int_equal(lindy_video_line(&g_img, nan_line, box, 1, RED), 0);
    assert_int_equal(lindy_video_line(&g_img, inf_line, box, 1, RED), 0);
    const lindy_video_box_t off = { -100, -100, 1000, 1000 }; /* clipped to the image */
    const double steep[3] = { 1, 1e-9, -1e12 };
    assert_int_equal(lindy_video_line(&g_img, steep, off, 3, RED), 0);
    assert_int_equal(lindy_video_line(&g_img, horiz, off, 1, RED), W);
    assert_int_equal(count_red(), W);
}

static void test_text_and_shade(void **state)
{
    (void)state;
    clear(0);
    int w, h;
    lindy_video_text_size("RUN 1", 3, &w, &h);
    assert_int_equal(w, 5 * LINDY_FONT_ADVANCE * 3);
    assert_int_equal(h, LINDY_FONT_H * 3);
    assert_int_equal(lindy_video_text(&g_img, 1, 1, 2, RED, "I"), LINDY_FONT_ADVANCE * 2);
    /* I: 3 + 1 + 1 + 1 + 1 + 1 + 3 font pixels, each 2 x 2 */
    assert_int_equal(count_red(), 11 * 4);
    assert_true(is_red(1 + 2, 1) && is_red(1 + 2 * 2, 1 + 2 * 3));
    clear(0);
    lindy_video_text(&g_img, W - 4, H - 4, 1, RED, "HHHH"); /* off the border: clipped */
    assert_true(count_red() > 0 && count_red() < 4 * 4);
    clear(200);
    lindy_video_shade(&g_img, (lindy_video_box_t){ 0, 0, 2, 1 }, (lindy_video_rgb_t){ 0, 0, 0 }, 0.5);
    assert_int_equal(px(0, 0)[0], 100);
    assert_int_equal(px(1, 0)[2], 100);
    assert_int_equal(px(2, 0)[0], 200);
    lindy_video_shade(&g_img, (lindy_video_box_t){ 0, 0, 1, 1 }, (lindy_video_rgb_t){ 0, 0, 0 }, NAN);
    assert_int_equal(px(0, 0)[0], 100);
}

static void test_truth_pose(void **state)
{
    (void)state;
    lindy_ground_truth_t gt[2];
    memset(gt, 0, sizeof gt);
    gt[0].timestamp_us = 1000;
    gt[1].timestamp_us = 3000;
    gt[0].pose[0] = 1;
    gt[0].pose_vel[0] = 2;
    gt[0].pose_acc[0] = 4;
    gt[1].pose[0] = 5;
    double p[4];
    assert_int_equal(lindy_video_truth_pose(gt, 2, 2000, p), 0);
    assert_true(fabs(p[0] - (1 + 1e-3 * 2 + 0.5 * 1e-6 * 4)) < 1e-15);
    assert_int_equal(lindy_video_truth_pose(gt, 2, 3000, p), 0);
    assert_true(p[0] == 5);
    assert_int_equal(lindy_video_truth_pose(gt, 2, 0, p), 0); /* before the first: the first */
    assert_true(p[0] == 1);
    assert_int_equal(lindy_video_truth_pose(gt, 0, 0, p), -1);
    gt[1].pose_vel[2] = NAN;
    assert_int_equal(lindy_video_truth_pose(gt, 2, 4000, p), -1);
    /* theta_z is the wire's r_z; a pose that turns about x or y is not a four-axis robot's */
    gt[1].pose_vel[2] = 0;
    gt[1].pose[5] = 0.25;
    assert_int_equal(lindy_video_truth_pose(gt, 2, 3000, p), 0);
    assert_true(p[3] == 0.25);
    gt[1].pose[3] = 1e-3;
    assert_int_equal(lindy_video_truth_pose(gt, 2, 3000, p), -1);
    gt[1].pose[3] = 0;
    gt[1].pose_acc[4] = 1e-3;
    assert_int_equal(lindy_video_truth_pose(gt, 2, 3000, p), -1);
}

static void test_scene_home(void **state)
{
    (void)state;
    static lindy_model_t m;
    static lindy_kin_t k;
    static lindy_cam_snapshot_t s;
    static lindy_camera_t cam;
    assert_int_equal(lindy_model_init(&m, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_camera_init(&cam, &lindy_params_quattro.camera), LINDY_OK);
    const double home[4] = { lindy_params_quattro.home[0], lindy_params_quattro.home[1], lindy_params_quattro.home[2],
                             lindy_params_quattro.home[3] };
    assert_int_equal(lindy_video_scene(&m, home, 0.5, &k, &s), 0);
    assert_true(s.t_s == 0.5);
    /* 8 rods, 4 arms, the nacelle's 2 central and 2 lateral bars */
    assert_int_equal(s.nbody, 16);
    for (int i = 0; i < 8; i++) assert_true(fabs(s.body[i].radius - (double)lindy_params_quattro.leg[0].rod_radius_m) < 1e-12);
    for (int i = 8; i < 12; i++) assert_true(s.body[i].radius == LINDY_VIDEO_ARM_RADIUS_M);
    /* the nacelle is a closed outline: each bar's ends are shared with two others, about the tool point */
    double cx = 0, cy = 0;
    for (int i = 12; i < 16; i++) {
        int shared = 0;
        for (int j = 12; j < 16; j++) {
            if (j == i) continue;
            for (int e = 0; e < 2; e++)
                for (int f = 0; f < 2; f++) {
                    const double *a = e ? s.body[i].p1 : s.body[i].p0, *b = f ? s.body[j].p1 : s.body[j].p0;
                    shared += fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]) < 1e-9;
                }
        }
        assert_int_equal(shared, 2);
        cx += 0.125 * (s.body[i].p0[0] + s.body[i].p1[0]);
        cy += 0.125 * (s.body[i].p0[1] + s.body[i].p1[1]);
    }
    assert_true(hypot(cx - home[0], cy - home[1]) < 0.1);
    /* every rod's middle is on the sensor */
    for (int i = 0; i < 8; i++) {
        lindy_real_t p[3], uv[2];
        for (int c = 0; c < 3; c++) p[c] = (lindy_real_t)(0.5 * (s.body[i].p0[c] + s.body[i].p1[c]));
        assert_int_equal(lindy_camera_project(&cam, p, uv), LINDY_OK);
        assert_true(uv[0] >= 0 && uv[0] < 1024 && uv[1] >= 0 && uv[1] < 1024);
    }
    const double far[4] = { 5, 0, 0, 0 }; /* out of reach: refused, not a wrong scene */
    assert_int_equal(lindy_video_scene(&m, far, 0, &k, &s), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_font),          cmocka_unit_test(test_gray_and_blit), cmocka_unit_test(test_outline),
        cmocka_unit_test(test_line),          cmocka_unit_test(test_text_and_shade), cmocka_unit_test(test_truth_pose),
        cmocka_unit_test(test_scene_home),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
