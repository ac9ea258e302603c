/* Tests of the plant's fault injection (sim/faults.h) on the camera link:
 *   - camera_blackout: the frames withheld inside the window only;
 *   - frame_corrupt: every corruption rejected by the controller's camera
 *     driver (hal/camera/roi_camera.h) as LINDY_ROICAM_MALFORMED, at the rate
 *     asked for, the three corruptions in turn;
 *   - occlusion: on the plant's camera, a window showing the target leg's rod
 *     rendered at the silhouette level, where the core's edge fit finds no
 *     contour (and finds both on the same frame unoccluded); the exposure
 *     against the window's boundaries; what lindy_camlink_view_shows() sees;
 *   - occluder: its path (out of sight before and after its crossing, at
 *     the image's centre halfway, the documented width there), its rod
 *     rendered with the robot's bodies: a band of the predicted width and
 *     place in an empty part of the image, a window on a rod fully covered
 *     (no contour where the same frame without it has both), the frames
 *     out of its sight bit for bit as without the fault, the frames that
 *     show it counted;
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

/* The Quattro's capsules: an arm and the rods of each of its four legs, and the four nacelle bars. */
#define QUATTRO_CAPSULES (4 * (LINDY_PLANT_RODS + 1) + 4)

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
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), QUATTRO_CAPSULES);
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
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), QUATTRO_CAPSULES);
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

//---------------------------------------------------------------- occluder

/* A w x h window at (x, y) exposed from t0_us for exposure_us: the plant
 * stepped (zero torque) up to the request, then until the frame is out. */
static const lindy_roi_frame_t *shoot_at(cam_rig_t *r, int64_t seq, int x, int y, int w, int h, int64_t t0_us,
                                         int exposure_us)
{
    while (lindy_camlink_now_us(r->cl) + 250 <= t0_us) cam_steps(r, 1);
    r->nframe = 0;
    lindy_roi_request_t q;
    memset(&q, 0, sizeof q);
    q.seq = seq;
    q.x = (int16_t)x;
    q.y = (int16_t)y;
    q.w = (int16_t)w;
    q.h = (int16_t)h;
    q.start_us = t0_us;
    q.exposure_us = exposure_us;
    int st = 99;
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    assert_int_equal(st, LINDY_CAMLINK_OK);
    for (int k = 0; k < 200 && r->nframe == 0; k++) cam_steps(r, 1);
    assert_int_equal(r->nframe, 1);
    assert_int_equal(r->frame[0].status, 0);
    assert_int_equal(r->frame[0].exposure_start_us, t0_us);
    return &r->frame[0];
}

/* The occluder's path in camera coordinates: the axis' ends at the start, and the end of p0. */
static void path_in_camera(double c0[3], double c1[3], double c2[3])
{
    const lindy_camera_params_t *cam = &lindy_params_quattro.camera;
    lindy_fault_occluder_path_t p;
    assert_int_equal(lindy_faults_occluder_path(cam, &p), 0);
    double end[3];
    for (int k = 0; k < 3; k++) end[k] = p.p0[k] + p.travel[k];
    lindy_cam_to_camera(cam, p.p0, c0);
    lindy_cam_to_camera(cam, p.p1, c1);
    lindy_cam_to_camera(cam, end, c2);
}

/* The crossing's progress at which the rod's axis passes pixel (u, v). */
static double progress_at(double u, double v)
{
    double c0[3], c1[3], c2[3], xy[2];
    path_in_camera(c0, c1, c2);
    assert_int_equal(lindy_cam_pixel_to_norm(&lindy_params_quattro.camera, u, v, xy), 0);
    return (xy[0] * c0[2] - c0[0]) / (c2[0] - c0[0]);
}

static void test_occluder_path(void **state)
{
    (void)state;
    const lindy_camera_params_t *cam = &lindy_params_quattro.camera;
    double c0[3], c1[3], c2[3];
    path_in_camera(c0, c1, c2);
    /* at its depth, along the camera's y, moving along its x */
    assert_true(fabs(c0[2] - 0.3) < 1e-12 && fabs(c1[2] - 0.3) < 1e-12 && fabs(c2[2] - 0.3) < 1e-12 && fabs(c0[0] - c1[0]) < 1e-12);
    assert_true(fabs(c0[1] + c1[1]) < 1e-12 && c1[1] > 0.3 && fabs(c2[0] + c0[0]) < 1e-12 && fabs(c2[1] - c0[1]) < 1e-12);
    /* out of sight at both ends: the silhouette edges (x = x_c +- R / sqrt(1 - (R / z)^2) z at
     * depth z, the planes through the lens tangent to the rod) beyond the sensor on every row */
    const double r = LINDY_FAULT_OCCLUDER_RADIUS_M, z = LINDY_FAULT_OCCLUDER_DEPTH_M, e = r / sqrt(z * z - r * r);
    for (int j = 0; j <= 16; j++) {
        const double yn = (c0[1] + (c1[1] - c0[1]) * j / 16.0) / z;
        double uv0[2], uv1[2];
        lindy_cam_norm_to_pixel(cam, c0[0] / z + e, yn, uv0);
        lindy_cam_norm_to_pixel(cam, c2[0] / z - e, yn, uv1);
        assert_true(uv0[0] < -3.0 && uv1[0] > cam->width_px + 2.0);
    }
    /* halfway, on the image's centre, about 68 px wide there */
    const double mid[3] = { 0.5 * (c0[0] + c2[0]), 0.5 * (c0[1] + c1[1]), z };
    double uv[2], lo[2], hi[2];
    lindy_cam_norm_to_pixel(cam, mid[0] / z, mid[1] / z, uv);
    assert_true(fabs(uv[0] - cam->cx) < 1e-9 && fabs(uv[1] - cam->cy) < 1e-9);
    lindy_cam_norm_to_pixel(cam, -e, 0, lo);
    lindy_cam_norm_to_pixel(cam, e, 0, hi);
    print_message("occluder: %.1f px wide at the image centre, crossing %.0f px per unit of progress there\n",
                  hi[0] - lo[0], cam->fx * (c2[0] - c0[0]) / z);
    assert_true(fabs(hi[0] - lo[0] - 68.4) < 0.5);
    /* the bodies: one per occluder, at its ends before and after the crossing */
    lindy_faults_t f;
    faults_one(&f, spec(1, LINDY_FAULT_OCCLUDER, 0.1, 0.2, 0, 1), 1);
    assert_int_equal(lindy_faults_occluder_path(cam, &f.occ[0]), 0);
    lindy_cam_body_t b[2];
    const int64_t t[3] = { 0, 200000, 400000 };
    const double want[3] = { c0[0], 0.0, c2[0] };
    for (int i = 0; i < 3; i++) {
        assert_int_equal(lindy_faults_occluder_bodies(&f, t[i], b, 2), 1);
        double q0[3], q1[3];
        lindy_cam_to_camera(cam, b[0].p0, q0);
        lindy_cam_to_camera(cam, b[0].p1, q1);
        assert_true(fabs(q0[0] - want[i]) < 1e-12 && fabs(q1[0] - want[i]) < 1e-12 && b[0].radius == r);
    }
    assert_int_equal(lindy_faults_occluder_bodies(&f, 0, b, 0), 0);
}

/* Where the rendered band's level crosses halfway between the levels, from its left, in
 * sensor columns: mean over the rows of each column, interpolated between columns. */
static void band_edges(const lindy_roi_frame_t *fr, double *left, double *right)
{
    double col[LINDY_CAM_ROI_MAX];
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    const double half = 0.5 * (ro.level_bright + ro.level_dark);
    for (int i = 0; i < fr->w; i++) {
        col[i] = 0;
        for (int j = 0; j < fr->h; j++) col[i] += fr->pixels[j * fr->w + i];
        col[i] /= fr->h;
    }
    *left = *right = -1;
    for (int i = 1; i < fr->w; i++) {
        const double a = col[i - 1] - half, b = col[i] - half;
        if (a >= 0 && b < 0 && *left < 0) *left = fr->x + i - 1 + a / (a - b);
        if (a < 0 && b >= 0) *right = fr->x + i - 1 + a / (a - b);
    }
}

static void test_occluder_renders(void **state)
{
    (void)state;
    const lindy_camera_params_t *cam = &lindy_params_quattro.camera;
    cam_rig_t *r = &g_cr;
    /* a strip at the top of the image, above the robot; the rod over its centre column at 26 ms */
    const int x = 448, y = 16, w = 128, h = 32, expo = 100;
    const double dur = 0.05, s = progress_at(cam->cx, y + 0.5 * (h - 1));
    assert_true(fabs(s - 0.5) < 1e-9);
    const int64_t t_mid = 26000, t0 = t_mid - expo / 2;
    lindy_fault_spec_t sp = spec(1, LINDY_FAULT_OCCLUDER, 1e-6 * (double)t_mid - s * dur, dur, 0, 1);
    lindy_roi_frame_t ref[2];
    cam_open(r, NULL);
    ref[0] = *shoot_at(r, 1, x, y, w, h, 800, expo);
    ref[1] = *shoot_at(r, 2, x, y, w, h, t0, expo);
    cam_close(r);
    assert_int_equal(count_below(&ref[1], 200), 0); /* nothing of the robot there */
    cam_open(r, &sp);
    /* before its crossing: out of sight, the frame as without the fault */
    const lindy_roi_frame_t *fr = shoot_at(r, 1, x, y, w, h, 800, expo);
    assert_memory_equal(fr->pixels, ref[0].pixels, (size_t)(w * h));
    assert_int_equal(r->f.cnt[0].crossed, 0);
    /* halfway: a band where the silhouette edges of the rod are, x_n = +-R / sqrt(z^2 - R^2) */
    fr = shoot_at(r, 2, x, y, w, h, t0, expo);
    assert_int_equal(r->f.cnt[0].crossed, 1);
    double left, right, xy[2], lo[2], hi[2];
    band_edges(fr, &left, &right);
    assert_int_equal(lindy_cam_pixel_to_norm(cam, cam->cx, y + 0.5 * (h - 1), xy), 0);
    const double e = LINDY_FAULT_OCCLUDER_RADIUS_M / sqrt(0.09 - LINDY_FAULT_OCCLUDER_RADIUS_M * LINDY_FAULT_OCCLUDER_RADIUS_M);
    lindy_cam_norm_to_pixel(cam, -e, xy[1], lo);
    lindy_cam_norm_to_pixel(cam, e, xy[1], hi);
    print_message("occluder band at rows %d..%d: %.2f .. %.2f px, predicted %.2f .. %.2f\n", y, y + h - 1, left, right,
                  lo[0], hi[0]);
    assert_true(fabs(left - lo[0]) < 1.0 && fabs(right - hi[0]) < 1.0);
    for (int i = 0; i < w * h; i++) {
        const int col = x + i % w;
        if (col > hi[0] + 4 || col < lo[0] - 4) assert_int_equal(fr->pixels[i], ref[1].pixels[i]);
    }
    cam_close(r);
}

static void test_occluder_hides_rod(void **state)
{
    (void)state;
    cam_rig_t *r = &g_cr;
    /* rod 0 of leg 1, where it is at the request (the robot falls a little, unheld) */
    cam_open(r, NULL);
    cam_steps(r, 40);
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    assert_int_equal(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES), QUATTRO_CAPSULES);
    double mid[3], uv[2];
    for (int k = 0; k < 3; k++) mid[k] = 0.5 * (caps[0].p0[k] + caps[0].p1[k]);
    assert_int_equal(lindy_cam_project(&lindy_params_quattro.camera, mid, uv), 0);
    const int x = (int)lround(uv[0]) - ROI / 2, y = (int)lround(uv[1]) - ROI / 2, expo = 200;
    const double dur = 0.05, s = progress_at(x + 0.5 * (ROI - 1), y + 0.5 * (ROI - 1));
    const int64_t t0 = 30000 + (int64_t)llround(1e6 * s * dur) / 100 * 100, t_mid = t0 + expo / 2;
    const lindy_fault_spec_t sp = spec(1, LINDY_FAULT_OCCLUDER, 1e-6 * (double)t_mid - s * dur, dur, 0, 1);
    assert_true(sp.at_s > 0);
    lindy_roi_frame_t ref = *shoot_at(r, 1, x, y, ROI, ROI, t0, expo);
    assert_int_equal(fit_sides(r, &ref), 2);
    cam_close(r);
    cam_open(r, &sp);
    cam_steps(r, 40);
    const lindy_roi_frame_t *fr = shoot_at(r, 1, x, y, ROI, ROI, t0, expo);
    assert_int_equal(count_below(fr, 60), ROI * ROI);
    assert_int_equal(fit_sides(r, fr), 0);
    assert_int_equal(r->f.cnt[0].crossed, 1);
    assert_int_equal(lindy_camlink_stats(r->cl)->occluded, 0); /* rendered, not blanked as occlusion blanks */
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
        cmocka_unit_test(test_occluder_path),
        cmocka_unit_test(test_occluder_renders),
        cmocka_unit_test(test_occluder_hides_rod),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
