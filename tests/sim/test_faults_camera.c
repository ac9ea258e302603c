/* Tests of the plant's fault injection (sim/faults.h) on the camera link:
 *   - camera_blackout: the frames withheld inside the window only;
 *   - frame_corrupt: every corruption rejected by the controller's camera
 *     driver (hal/camera/roi_camera.h) as LINDY_ROICAM_MALFORMED, at the rate
 *     asked for, the three corruptions in turn;
 *   - occlusion: on the plant's camera, a window showing the target leg's rod
 *     rendered at the silhouette level, where the core's edge fit finds no
 *     contour (and finds both on the same frame unoccluded); the exposure
 *     against the window's boundaries; what lindy_camlink_view_shows() sees;
 *   - nan_torque: left to the controller.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "camera/camera_model.h"
#include "camera/roi_camera.h"
#include "faults.h"
#include "fault_test_util.h"
#include "plant.h"
#include "vision/edge_fit.h"
#include "vision/edge_kin.h"

#define ROI 48

//---------------------------------------------------------------- frames on the wire

static lindy_roi_frame_t g_fr;

static void frame_at(lindy_roi_frame_t *fr, int64_t seq, int64_t t_us, int status)
{
    memset(fr, 0, sizeof *fr);
    fr->timestamp_us = t_us;
    fr->seq = seq;
    fr->x = 100;
    fr->y = 200;
    fr->w = ROI;
    fr->h = ROI;
    fr->status = status;
    if (status == 0) {
        fr->exposure_start_us = t_us - 600;
        fr->exposure_end_us = t_us - 100;
        memset(fr->pixels, 200, ROI * ROI);
    }
}

static void test_camera_blackout(void **state)
{
    (void)state;
    lindy_faults_t f;
    faults_one(&f, spec(3, LINDY_FAULT_CAMERA_BLACKOUT, 0.2, 0.5, 0, 1), 1);
    const int64_t t[] = { 199999, 200000, 450000, 699999, 700000 };
    const int withheld[] = { 0, 1, 1, 1, 0 };
    for (int i = 0; i < 5; i++) {
        frame_at(&g_fr, i + 1, t[i], i == 2 ? LINDY_CAMLINK_LATE : 0);
        const lindy_roi_frame_t *out = lindy_faults_camera_out(&f, &g_fr);
        if (withheld[i]) assert_null(out);
        else assert_ptr_equal(out, &g_fr);
    }
    assert_int_equal(f.cnt[0].withheld, 3);
}

static lindy_roicam_t g_cam_drv;
static lindy_roicam_frame_t g_not_set;

static void test_corruption_malformed(void **state)
{
    (void)state;
    assert_int_equal(lindy_roicam_init(&g_cam_drv, 1024, 1024, 20000), 0);
    for (int m = 0; m < LINDY_FAULT_CORRUPT_NMODES; m++) {
        lindy_roi_request_t q;
        const int64_t seq = lindy_roicam_request(&g_cam_drv, 1000, 100, 200, ROI, ROI, 0, 500, 0, &q);
        assert_true(seq > 0);
        frame_at(&g_fr, seq, 1700, 0);
        lindy_roi_frame_t good = g_fr;
        lindy_faults_corrupt(&g_fr, m);
        const lindy_roicam_frame_t *out = &g_not_set;
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, 1800, &g_fr, &out), LINDY_ROICAM_MALFORMED);
        assert_null(out);
        /* the same frame uncorrupted is accepted: the corruption is what the driver rejects */
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, 1800, &good, &out), LINDY_ROICAM_ACCEPTED);
        /* an error frame corrupted the same way is malformed too */
        frame_at(&g_fr, seq, 1700, LINDY_CAMLINK_BUSY);
        lindy_faults_corrupt(&g_fr, m);
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, 1800, &g_fr, &out), LINDY_ROICAM_MALFORMED);
    }
    assert_int_equal(g_cam_drv.stats.malformed, 2 * LINDY_FAULT_CORRUPT_NMODES);
}

static void test_frame_corrupt_rate_and_window(void **state)
{
    (void)state;
    lindy_faults_t f;
    assert_int_equal(lindy_roicam_init(&g_cam_drv, 1024, 1024, 20000), 0); /* every seq unknown to it */
    faults_one(&f, spec(5, LINDY_FAULT_FRAME_CORRUPT, 0.01, 0.02, 0, 1.0), 1);
    const int64_t t[] = { 9999, 10000, 29999, 30000 };
    for (int i = 0; i < 4; i++) {
        frame_at(&g_fr, i + 1, t[i], 0);
        const lindy_roi_frame_t *out = lindy_faults_camera_out(&f, &g_fr);
        const int inside = i == 1 || i == 2;
        assert_ptr_equal(out, inside ? &f.scratch : &g_fr);
        assert_int_equal(g_fr.w, ROI); /* the original is untouched */
        const lindy_roicam_frame_t *acc;
        assert_int_equal(lindy_roicam_accept(&g_cam_drv, t[i], out, &acc),
                         inside ? LINDY_ROICAM_MALFORMED : LINDY_ROICAM_UNKNOWN);
    }
    assert_int_equal(f.cnt[0].corrupted, 2);

    const double rate = 0.25;
    faults_one(&f, spec(5, LINDY_FAULT_FRAME_CORRUPT, 0, 0, 0, rate), 21);
    assert_int_equal(lindy_roicam_init(&g_cam_drv, 1024, 1024, 20000), 0);
    uint64_t corrupted = 0;
    for (int64_t s = 1; s <= 4000; s++) {
        frame_at(&g_fr, s, 1000 + 2000 * s, 0);
        const lindy_roi_frame_t *out = lindy_faults_camera_out(&f, &g_fr);
        const lindy_roicam_frame_t *acc;
        /* unknown seq to the driver: malformed is checked first, so a corrupted frame says so */
        const int st = lindy_roicam_accept(&g_cam_drv, 1000 + 2000 * s, out, &acc);
        if (out != &g_fr) {
            corrupted++;
            assert_int_equal(st, LINDY_ROICAM_MALFORMED);
        } else {
            assert_int_equal(st, LINDY_ROICAM_UNKNOWN);
        }
    }
    print_message("frame_corrupt %.2f: %llu of 4000 (width %llu, exposure %llu, height %llu)\n", rate,
                  (unsigned long long)corrupted, (unsigned long long)f.cnt[0].by_mode[0],
                  (unsigned long long)f.cnt[0].by_mode[1], (unsigned long long)f.cnt[0].by_mode[2]);
    assert_int_equal(f.cnt[0].seen, 4000);
    assert_int_equal(f.cnt[0].corrupted, corrupted);
    assert_binomial(corrupted, 4000, rate, 5);
    for (int m = 0; m < LINDY_FAULT_CORRUPT_NMODES; m++) assert_binomial(f.cnt[0].by_mode[m], corrupted, 1.0 / 3, 5);
}

static void test_nan_torque_not_here(void **state)
{
    (void)state;
    lindy_faults_t f;
    faults_one(&f, spec(1, LINDY_FAULT_NAN_TORQUE, 0, 0, 2, 1), 1);
    frame_at(&g_fr, 1, 1000, 0);
    assert_ptr_equal(lindy_faults_camera_out(&f, &g_fr), &g_fr);
}

//---------------------------------------------------------------- occlusion on the plant's camera

typedef struct {
    lindy_plant_t *pl;
    lindy_camlink_t *cl;
    lindy_faults_t f;
    int nframe;
    lindy_roi_frame_t frame[4];
    int shows[4];  /* lindy_camlink_view_shows() answers of the probing occluder */
} cam_rig_t;

static cam_rig_t g_cr;

static int on_frame(const lindy_roi_frame_t *fr, void *user)
{
    cam_rig_t *r = user;
    assert_true(r->nframe < 4);
    r->frame[r->nframe++] = *fr;
    return 0;
}

static void cam_open(cam_rig_t *r, const lindy_fault_spec_t *s)
{
    char err[256] = "";
    memset(r, 0, sizeof *r);
    r->pl = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
    assert_non_null(r->pl);
    r->cl = lindy_camlink_create(r->pl, &lindy_params_quattro.camera, NULL, on_frame, r, err, sizeof err);
    if (!r->cl) fail_msg("%s", err);
    if (s) {
        assert_int_equal(lindy_faults_init(&r->f, s, 1, 1, LINDY_PERIOD_US), 0);
        lindy_faults_attach(&r->f, NULL, r->cl);
    }
    assert_int_equal(lindy_camlink_tick(r->cl), 0);
}

static void cam_close(cam_rig_t *r)
{
    lindy_camlink_destroy(r->cl);
    lindy_plant_destroy(r->pl);
}

static void cam_steps(cam_rig_t *r, int n)
{
    static const double tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    char err[256] = "";
    for (int i = 0; i < n; i++) {
        assert_int_equal(lindy_plant_step(r->pl, tau, err, sizeof err), 0);
        assert_true(lindy_camlink_tick(r->cl) >= 0);
    }
}

/* At t = 250 us, a 48 x 48 window on the middle of rod 0 of leg 1, exposed
 * [300, 800] us and published at 1000 us. */
static void shoot_rod0(cam_rig_t *r, int64_t seq)
{
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), LINDY_PLANT_MAX_CAPSULES);
    double mid[3], uv[2];
    for (int k = 0; k < 3; k++) mid[k] = 0.5 * (caps[0].p0[k] + caps[0].p1[k]);
    assert_int_equal(lindy_cam_project(&lindy_params_quattro.camera, mid, uv), 0);
    lindy_roi_request_t q;
    memset(&q, 0, sizeof q);
    q.seq = seq;
    q.x = (int16_t)(lround(uv[0]) - ROI / 2);
    q.y = (int16_t)(lround(uv[1]) - ROI / 2);
    q.w = q.h = ROI;
    q.exposure_us = 500;
    cam_steps(r, 1);
    int st = 99;
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    assert_int_equal(st, LINDY_CAMLINK_OK);
    cam_steps(r, 3);
    assert_int_equal(r->nframe, 1);
    assert_int_equal(r->frame[0].status, 0);
    assert_int_equal(r->frame[0].exposure_start_us, 300);
    assert_int_equal(r->frame[0].exposure_end_us, 800);
}

static int count_below(const lindy_roi_frame_t *fr, int level)
{
    int n = 0;
    for (int i = 0; i < fr->w * fr->h; i++) n += fr->pixels[i] < level;
    return n;
}

/* The core's edge fit of rod 0 of leg 1 in the frame, from its true contours: sides found. */
static int fit_sides(cam_rig_t *r, const lindy_roi_frame_t *fr)
{
    static lindy_camera_t cam;
    assert_int_equal(lindy_camera_init(&cam, &lindy_params_quattro.camera), LINDY_OK);
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), LINDY_PLANT_MAX_CAPSULES);
    lindy_real_t a[3], x[3];
    double len = 0;
    for (int c = 0; c < 3; c++) {
        a[c] = (lindy_real_t)caps[0].p0[c];
        x[c] = (lindy_real_t)(caps[0].p1[c] - caps[0].p0[c]);
        len += (double)(x[c] * x[c]);
    }
    for (int c = 0; c < 3; c++) x[c] /= (lindy_real_t)sqrt(len);
    lindy_edge_kin_t ek;
    const lindy_real_t m0[12] = { 0 };
    assert_int_equal(lindy_edge_kin(&cam, x, a, (lindy_real_t)caps[0].radius, m0, m0, &ek), LINDY_OK);
    const lindy_real_t cu = (lindy_real_t)(fr->x + 0.5 * (ROI - 1)), cv = (lindy_real_t)(fr->y + 0.5 * (ROI - 1));
    lindy_real_t pred[2][3];
    for (int s = 0; s < 2; s++) assert_int_equal(lindy_camera_plane_to_pixel_line(&cam, ek.n[s], cu, cv, 20, pred[s]), LINDY_OK);
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    const lindy_roi_t roi = { fr->pixels, fr->x, fr->y, fr->w, fr->h };
    lindy_edge_result_t res;
    assert_int_equal(lindy_edge_fit(&cam, &roi, (const lindy_real_t(*)[3])pred, &eo, &res), LINDY_OK);
    return res.side[0].found + res.side[1].found;
}

static void test_occlusion_covers_target_leg(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    /* no fault: the rod's silhouette, both contours found */
    cam_open(r, NULL);
    shoot_rod0(r, 1);
    assert_true(count_below(&r->frame[0], 60) > 2 * ROI);
    assert_true(count_below(&r->frame[0], 200) < ROI * ROI * 3 / 4);
    assert_int_equal(fit_sides(r, &r->frame[0]), 2);
    cam_close(r);

    /* leg 1 occluded: every pixel at the silhouette level, no contour */
    lindy_fault_spec_t s = spec(1, LINDY_FAULT_OCCLUSION, 0, 0.5, 1, 1);
    cam_open(r, &s);
    shoot_rod0(r, 2);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    for (int i = 0; i < ROI * ROI; i++) assert_int_equal(r->frame[0].pixels[i], (int)lround(ro.level_dark));
    assert_int_equal(fit_sides(r, &r->frame[0]), 0);
    assert_int_equal(r->f.cnt[0].occluded, 1);
    assert_int_equal(lindy_camlink_stats(r->cl)->occluded, 1);
    cam_close(r);

    /* leg 3 occluded: this window does not show it, the frame is as without fault */
    s = spec(1, LINDY_FAULT_OCCLUSION, 0, 0.5, 3, 1);
    cam_open(r, &s);
    shoot_rod0(r, 3);
    assert_true(count_below(&r->frame[0], 60) > 2 * ROI);
    assert_int_equal(fit_sides(r, &r->frame[0]), 2);
    assert_int_equal(r->f.cnt[0].occluded, 0);
    cam_close(r);

    /* target 0: every frame */
    s = spec(1, LINDY_FAULT_OCCLUSION, 0, 0, 0, 1);
    cam_open(r, &s);
    shoot_rod0(r, 4);
    assert_int_equal(count_below(&r->frame[0], 60), ROI * ROI);
    cam_close(r);
}

/* The exposure [300, 800] us against the window [at, at + duration). */
static void test_occlusion_window(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    const struct {
        double at_s, duration_s;
        int covered;
    } cases[] = {
        { 800e-6, 0, 1 },    /* the window opens at the exposure's last instant */
        { 801e-6, 0, 0 },    /* after it */
        { 0, 300e-6, 0 },    /* closes at its first instant: [0, 300) */
        { 0, 301e-6, 1 },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const lindy_fault_spec_t s = spec(1, LINDY_FAULT_OCCLUSION, cases[i].at_s, cases[i].duration_s, 0, 1);
        cam_open(r, &s);
        shoot_rod0(r, 1);
        assert_int_equal(count_below(&r->frame[0], 60) == ROI * ROI, cases[i].covered);
        cam_close(r);
    }
}

/* An occluder that asks the camera what the window shows. */
static int probing_occluder(void *user, const lindy_camlink_view_t *v)
{
    cam_rig_t *r = user;
    r->shows[0] = lindy_camlink_view_shows(v, 1u << 0);           /* rod 0 of leg 1 */
    r->shows[1] = lindy_camlink_view_shows(v, 3u << 4);           /* rods of leg 3 */
    r->shows[2] = lindy_camlink_view_shows(v, 0);
    r->shows[3] = lindy_camlink_view_shows(v, 0xFFFFu);
    assert_int_equal(v->t0_us, 300);
    assert_int_equal(v->t1_us, 800);
    assert_int_equal(v->req->seq, 9);
    return 0;
}

static void test_view_shows(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    cam_open(r, NULL);
    lindy_camlink_set_occluder(r->cl, probing_occluder, r);
    shoot_rod0(r, 9);
    assert_int_equal(r->shows[0], 1);
    assert_int_equal(r->shows[1], 0);
    assert_int_equal(r->shows[2], 0);
    assert_int_equal(r->shows[3], 1);
    assert_true(count_below(&r->frame[0], 60) > 2 * ROI); /* the probe left the frame as it was */
    assert_int_equal(lindy_camlink_view_shows(NULL, 1), -1);
    cam_close(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_camera_blackout),
        cmocka_unit_test(test_corruption_malformed),
        cmocka_unit_test(test_frame_corrupt_rate_and_window),
        cmocka_unit_test(test_nan_torque_not_here),
        cmocka_unit_test(test_occlusion_covers_target_leg),
        cmocka_unit_test(test_occlusion_window),
        cmocka_unit_test(test_view_shows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
