/* Tests of the plant side of the emulated camera (sim/camera_link.h), driven
 * directly with a plant and no LCM: exposure start, end and publish time in
 * sim time; a rod's silhouette in a window placed on its projection; bad
 * requests answered by counted error frames; identical pixels for the same
 * seed and requests. The plant runs without torque: over the few
 * milliseconds of a test the mechanism moves by micrometres. */
#define _GNU_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "camera/camera_model.h"
#include "camera_link.h"
#include "plant.h"

/* The Quattro's capsules: an arm and the rods of each of its four legs, and the four nacelle bars. */
#define QUATTRO_CAPSULES (4 * (LINDY_PLANT_RODS + 1) + 4)

#define MAX_FRAMES 16
#define ROI 48

typedef struct {
    lindy_plant_t *pl;
    lindy_camlink_t *cl;
    int nframe;
    int64_t emitted_at[MAX_FRAMES];
    lindy_roi_frame_t frame[MAX_FRAMES];
} rig_t;

static rig_t g_rig[2];

static int on_frame(const lindy_roi_frame_t *f, void *user)
{
    rig_t *r = user;
    assert_true(r->nframe < MAX_FRAMES);
    r->emitted_at[r->nframe] = lindy_camlink_now_us(r->cl);
    r->frame[r->nframe++] = *f;
    return 0;
}

static void rig_open(rig_t *r, uint64_t seed)
{
    char err[256] = "";
    memset(r, 0, sizeof *r);
    r->pl = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
    assert_non_null(r->pl);
    lindy_camlink_opts_t o;
    lindy_camlink_defaults(&o);
    o.render.seed = seed;
    r->cl = lindy_camlink_create(r->pl, &lindy_params_quattro.camera, &o, on_frame, r, err, sizeof err);
    if (!r->cl) fail_msg("%s", err);
    assert_int_equal(lindy_camlink_tick(r->cl), 0);
}

static void rig_close(rig_t *r)
{
    lindy_camlink_destroy(r->cl);
    lindy_plant_destroy(r->pl);
}

/* n physics steps, the camera ticked after each. */
static void run_steps(rig_t *r, int n)
{
    static const double tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    char err[256] = "";
    for (int i = 0; i < n; i++) {
        assert_int_equal(lindy_plant_step(r->pl, tau, err, sizeof err), 0);
        assert_true(lindy_camlink_tick(r->cl) >= 0);
    }
}

static lindy_roi_request_t request(int64_t seq, int64_t start_us, int x, int y, int w, int h, int exposure_us)
{
    lindy_roi_request_t q;
    memset(&q, 0, sizeof q);
    q.seq = seq;
    q.start_us = start_us;
    q.x = (int16_t)x;
    q.y = (int16_t)y;
    q.w = (int16_t)w;
    q.h = (int16_t)h;
    q.exposure_us = exposure_us;
    return q;
}

/* A 48 x 48 window centred on the projection of the middle of rod 0_0 now. */
static lindy_roi_request_t request_on_rod(rig_t *r, int64_t seq, int64_t start_us)
{
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    assert_true(lindy_plant_capsules(r->pl, caps, LINDY_PLANT_MAX_CAPSULES) == QUATTRO_CAPSULES);
    double mid[3], uv[2];
    for (int k = 0; k < 3; k++) mid[k] = 0.5 * (caps[0].p0[k] + caps[0].p1[k]);
    assert_int_equal(lindy_cam_project(&lindy_params_quattro.camera, mid, uv), 0);
    return request(seq, start_us, (int)lround(uv[0]) - ROI / 2, (int)lround(uv[1]) - ROI / 2, ROI, ROI, 500);
}

//---------------------------------------------------------------- timing

static void test_exposure_timing(void **state)
{
    (void)state;
    rig_t *r = &g_rig[0];
    rig_open(r, 1);
    run_steps(r, 1); /* t = 250 us */
    lindy_roi_request_t q = request_on_rod(r, 1, 0);
    int st = 99;
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    assert_int_equal(st, LINDY_CAMLINK_OK);
    /* next slot after 250 us is 300 us; end 800; transfer and the 29 us readout of 48 x 48 at
     * 80 Mpx/s to 929; first step at or after: 1000 */
    run_steps(r, 2);
    assert_int_equal(r->nframe, 0);
    assert_int_equal(lindy_camlink_pending(r->cl), 1);
    run_steps(r, 1);
    assert_int_equal(r->nframe, 1);
    const lindy_roi_frame_t *f = &r->frame[0];
    assert_int_equal(f->status, 0);
    assert_int_equal(f->seq, 1);
    assert_int_equal(f->exposure_start_us, 300);
    assert_int_equal(f->exposure_end_us, 800);
    assert_int_equal(f->timestamp_us, 1000);
    assert_int_equal(r->emitted_at[0], 1000);
    assert_int_equal(f->w, ROI);
    assert_int_equal(f->h, ROI);
    assert_int_equal(f->error_count, 0);

    /* a requested start is kept as is: 1234 + 500 + 100 + 29 = 1863, published at 2000 */
    q = request_on_rod(r, 2, 1234);
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    assert_int_equal(st, LINDY_CAMLINK_OK);
    run_steps(r, 3); /* 1750 */
    assert_int_equal(r->nframe, 1);
    run_steps(r, 1); /* 2000 */
    assert_int_equal(r->nframe, 2);
    assert_int_equal(r->frame[1].exposure_start_us, 1234);
    assert_int_equal(r->frame[1].exposure_end_us, 1734);
    assert_int_equal(r->frame[1].timestamp_us, 2000);

    /* the longest exposure fits the snapshot capacity */
    q = request_on_rod(r, 3, 0);
    q.exposure_us = LINDY_CAMLINK_EXPOSURE_MAX_US;
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    run_steps(r, 81); /* 2000 + 81 * 250 = 22250 >= 2000 + 20000 + 100 + 29 */
    assert_int_equal(r->nframe, 3);
    assert_int_equal(r->frame[2].status, 0);
    assert_int_equal(r->frame[2].exposure_start_us, 2000);
    assert_int_equal(r->frame[2].timestamp_us, 22250);
    const lindy_camlink_stats_t *s = lindy_camlink_stats(r->cl);
    assert_int_equal(s->requests, 3);
    assert_int_equal(s->frames, 3);
    assert_int_equal(s->rejected, 0);
    rig_close(r);
}

/* The windows of one exposure (same start and length) are read out one after the other at the
 * pixel rate; a window of another exposure is not queued behind them. At 4.608 Mpx/s a
 * 48 x 48 window takes 500 us: exposure 1000-1500, then 1500 + 100 + 500 k for window k. */
static void test_multi_window_readout(void **state)
{
    (void)state;
    rig_t *r = &g_rig[0];
    rig_open(r, 1);
    lindy_camlink_destroy(r->cl);
    lindy_camlink_opts_t o;
    lindy_camlink_defaults(&o);
    o.pixel_rate_mpx_s = 2304.0 / 500.0;
    char err[256] = "";
    r->cl = lindy_camlink_create(r->pl, &lindy_params_quattro.camera, &o, on_frame, r, err, sizeof err);
    if (!r->cl) fail_msg("%s", err);
    for (int k = 0; k < 4; k++) {
        lindy_roi_request_t q = request_on_rod(r, 1 + k, 1000);
        q.x = (int16_t)(q.x + 2 * k);
        assert_int_equal(lindy_camlink_submit(r->cl, &q, NULL), 0);
    }
    lindy_roi_request_t other = request_on_rod(r, 5, 1250); /* exposure 1250-1750, alone */
    assert_int_equal(lindy_camlink_submit(r->cl, &other, NULL), 0);
    run_steps(r, 16); /* to 4000 us */
    assert_int_equal(r->nframe, 5);
    static const int64_t due[4] = { 2100, 2600, 3100, 3600 };
    int k = 0;
    for (int i = 0; i < r->nframe; i++) {
        const lindy_roi_frame_t *f = &r->frame[i];
        assert_int_equal(f->status, 0);
        if (f->seq == 5) {
            /* 1750 + 100 + 500 = 2350: the first tick at or after it */
            assert_int_equal(f->timestamp_us, 2500);
            continue;
        }
        assert_int_equal(f->seq, 1 + k);
        assert_int_equal(f->exposure_start_us, 1000);
        assert_int_equal(f->exposure_end_us, 1500);
        assert_true(f->timestamp_us >= due[k] && f->timestamp_us < due[k] + 250);
        k++;
    }
    assert_int_equal(k, 4);
    o.pixel_rate_mpx_s = 0;
    assert_null(lindy_camlink_create(r->pl, &lindy_params_quattro.camera, &o, on_frame, r, err, sizeof err));
    rig_close(r);
}

//---------------------------------------------------------------- image

static void test_rod_silhouette(void **state)
{
    (void)state;
    rig_t *r = &g_rig[0];
    rig_open(r, 1);
    lindy_roi_request_t q = request_on_rod(r, 5, 0);
    assert_int_equal(lindy_camlink_submit(r->cl, &q, NULL), 0);
    run_steps(r, 4);
    assert_int_equal(r->nframe, 1);
    const lindy_roi_frame_t *f = &r->frame[0];
    assert_int_equal(f->status, 0);
    int dark = 0, bright = 0;
    for (int i = 0; i < ROI * ROI; i++) {
        dark += f->pixels[i] < 60;
        bright += f->pixels[i] > 200;
    }
    /* the rod crosses the window through its centre; the rest is back light */
    assert_true(f->pixels[(ROI / 2) * ROI + ROI / 2] < 60);
    assert_true(dark > 2 * ROI && bright > ROI * ROI / 4);
    for (size_t i = ROI * ROI; i < sizeof f->pixels; i++) assert_int_equal(f->pixels[i], 0);
    rig_close(r);
}

//---------------------------------------------------------------- bad requests

static void expect_error(rig_t *r, lindy_roi_request_t q, int want, int count)
{
    int before = r->nframe, st = 99;
    assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
    assert_int_equal(st, want);
    assert_int_equal(r->nframe, before + 1);
    const lindy_roi_frame_t *f = &r->frame[before];
    assert_int_equal(f->status, want);
    assert_int_equal(f->seq, q.seq);
    assert_int_equal(f->error_count, count);
    assert_int_equal(f->timestamp_us, lindy_camlink_now_us(r->cl));
    assert_int_equal(f->exposure_start_us, 0);
    assert_int_equal(f->exposure_end_us, 0);
    assert_int_equal(f->pixels[0], 0);
}

static void test_bad_requests(void **state)
{
    (void)state;
    rig_t *r = &g_rig[0];
    rig_open(r, 1);
    run_steps(r, 12); /* t = 3000 us */
    expect_error(r, request(10, 0, 1000, 0, 48, 48, 500), LINDY_CAMLINK_OFF_SENSOR, 1);
    expect_error(r, request(11, 0, -1, 10, 48, 48, 500), LINDY_CAMLINK_OFF_SENSOR, 2);
    expect_error(r, request(12, 0, 0, 1000, 10, 25, 500), LINDY_CAMLINK_OFF_SENSOR, 3);
    expect_error(r, request(13, 0, 100, 100, 200, 10, 500), LINDY_CAMLINK_OVERSIZE, 4);
    expect_error(r, request(14, 0, 100, 100, 48, 48, 0), LINDY_CAMLINK_MALFORMED, 5);
    expect_error(r, request(15, 0, 100, 100, 0, 48, 500), LINDY_CAMLINK_MALFORMED, 6);
    expect_error(r, request(16, 0, 100, 100, 48, -3, 500), LINDY_CAMLINK_MALFORMED, 7);
    expect_error(r, request(17, 0, 100, 100, 48, 48, 20001), LINDY_CAMLINK_MALFORMED, 8);
    expect_error(r, request(18, -5, 100, 100, 48, 48, 500), LINDY_CAMLINK_MALFORMED, 9);
    expect_error(r, request(19, 3000 + 1000001, 100, 100, 48, 48, 500), LINDY_CAMLINK_MALFORMED, 10);
    expect_error(r, request(20, 1999, 100, 100, 48, 48, 500), LINDY_CAMLINK_LATE, 11);
    /* within the tolerance: served from the next slot */
    int st = 99;
    lindy_roi_request_t ok = request(21, 2000, 100, 100, 48, 48, 500);
    assert_int_equal(lindy_camlink_submit(r->cl, &ok, &st), 0);
    assert_int_equal(st, LINDY_CAMLINK_OK);
    /* the queue holds LINDY_CAMLINK_PENDING requests; one more is busy */
    for (int i = 1; i < LINDY_CAMLINK_PENDING; i++) {
        lindy_roi_request_t q = request(21 + i, 500000, 100, 100, 8, 8, 100);
        assert_int_equal(lindy_camlink_submit(r->cl, &q, &st), 0);
        assert_int_equal(st, LINDY_CAMLINK_OK);
    }
    expect_error(r, request(40, 0, 100, 100, 48, 48, 500), LINDY_CAMLINK_BUSY, 12);
    run_steps(r, 4);
    const lindy_roi_frame_t *f = &r->frame[r->nframe - 1];
    assert_int_equal(f->seq, 21);
    assert_int_equal(f->status, 0);
    assert_int_equal(f->exposure_start_us, 3000);
    assert_int_equal(f->error_count, 12);
    const lindy_camlink_stats_t *s = lindy_camlink_stats(r->cl);
    assert_int_equal(s->requests, 12 + LINDY_CAMLINK_PENDING);
    assert_int_equal(s->rejected, 12);
    assert_int_equal(s->frames, 1);
    assert_int_equal(s->by_status[-LINDY_CAMLINK_OFF_SENSOR], 3);
    assert_int_equal(s->by_status[-LINDY_CAMLINK_MALFORMED], 6);
    assert_int_equal(s->by_status[-LINDY_CAMLINK_LATE], 1);
    assert_int_equal(s->by_status[-LINDY_CAMLINK_BUSY], 1);
    rig_close(r);
}

//---------------------------------------------------------------- determinism

static void run_sequence(rig_t *r)
{
    for (int k = 0; k < 3; k++) {
        lindy_roi_request_t q = request_on_rod(r, 100 + k, 0);
        q.exposure_us = 400 + 300 * k;
        assert_int_equal(lindy_camlink_submit(r->cl, &q, NULL), 0);
        run_steps(r, 8);
    }
    assert_int_equal(r->nframe, 3);
}

static void test_determinism(void **state)
{
    (void)state;
    rig_open(&g_rig[0], 42);
    rig_open(&g_rig[1], 42);
    run_sequence(&g_rig[0]);
    run_sequence(&g_rig[1]);
    for (int k = 0; k < 3; k++) assert_memory_equal(&g_rig[0].frame[k], &g_rig[1].frame[k], sizeof(lindy_roi_frame_t));
    rig_close(&g_rig[1]);
    rig_open(&g_rig[1], 43);
    run_sequence(&g_rig[1]);
    assert_memory_not_equal(g_rig[0].frame[0].pixels, g_rig[1].frame[0].pixels, ROI * ROI);
    rig_close(&g_rig[0]);
    rig_close(&g_rig[1]);
}

//---------------------------------------------------------------- set-up

static void test_bad_create(void **state)
{
    (void)state;
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
    assert_non_null(pl);
    lindy_camlink_opts_t o;
    lindy_camlink_defaults(&o);
    o.slot_us = 0;
    assert_null(lindy_camlink_create(pl, &lindy_params_quattro.camera, &o, on_frame, NULL, err, sizeof err));
    assert_non_null(strstr(err, "camera:"));
    assert_null(lindy_camlink_create(pl, &lindy_params_quattro.camera, NULL, NULL, NULL, err, sizeof err));
    lindy_plant_destroy(pl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exposure_timing), cmocka_unit_test(test_multi_window_readout),
        cmocka_unit_test(test_rod_silhouette),
        cmocka_unit_test(test_bad_requests),    cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_bad_create),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
