/* Tests of hal/camera/roi_camera: requests and frames matched by seq,
 * timeouts, and the rejection of malformed, unknown, duplicate, stale and
 * mismatched frames, each counted. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "camera/roi_camera.h"
#include "../harness/alloc_count.h"

static lindy_roicam_t g_c;
static lindy_roi_request_t g_rq;
static lindy_roi_frame_t g_f;

/* The frame the camera would send for the request. */
static void answer(const lindy_roi_request_t *rq, int64_t start_us, int32_t status)
{
    memset(&g_f, 0, sizeof g_f);
    g_f.seq = rq->seq;
    g_f.x = rq->x;
    g_f.y = rq->y;
    g_f.w = rq->w;
    g_f.h = rq->h;
    g_f.status = status;
    if (status == 0) {
        g_f.exposure_start_us = start_us;
        g_f.exposure_end_us = start_us + rq->exposure_us;
        g_f.timestamp_us = g_f.exposure_end_us + 100; /* the transfer */
        for (int i = 0; i < rq->w * rq->h; i++) g_f.pixels[i] = (uint8_t)(i * 7);
    }
}

static int setup(void **state)
{
    (void)state;
    return lindy_roicam_init(&g_c, 1024, 1024, 5000);
}

static void test_round_trip(void **state)
{
    (void)state;
    const int64_t seq = lindy_roicam_request(&g_c, 1000, 100, 200, 48, 40, 0, 500, 0, &g_rq);
    assert_true(seq == 1);
    assert_int_equal(g_rq.seq, 1);
    assert_int_equal(g_rq.w, 48);
    assert_int_equal(g_rq.exposure_us, 500);
    assert_int_equal(lindy_roicam_pending_count(&g_c), 1);
    answer(&g_rq, 1100, 0);
    const lindy_roicam_frame_t *fr = NULL;
    lindy_roicam_status_t st;
    LINDY_ASSERT_NO_ALLOC(st = lindy_roicam_accept(&g_c, 1700, &g_f, &fr));
    assert_int_equal(st, LINDY_ROICAM_ACCEPTED);
    assert_non_null(fr);
    assert_true(fr->seq == 1 && fr->x == 100 && fr->y == 200 && fr->w == 48 && fr->h == 40);
    assert_true(fr->exposure_start_us == 1100 && fr->exposure_end_us == 1600 && fr->request_us == 1000);
    assert_int_equal(fr->pixels[47 * 1 + 3], (uint8_t)((47 + 3) * 7));
    assert_int_equal(lindy_roicam_pending_count(&g_c), 0);
    /* The same frame again: a duplicate, no frame. */
    assert_int_equal(lindy_roicam_accept(&g_c, 1800, &g_f, &fr), LINDY_ROICAM_DUPLICATE);
    assert_null(fr);
    assert_int_equal(g_c.stats.accepted, 1);
    assert_int_equal(g_c.stats.duplicate, 1);
}

static void test_out_of_order_frames_match_by_seq(void **state)
{
    (void)state;
    lindy_roi_request_t r1, r2, r3;
    assert_true(lindy_roicam_request(&g_c, 0, 0, 0, 16, 16, 0, 100, 11, &r1) > 0);
    assert_true(lindy_roicam_request(&g_c, 0, 500, 500, 32, 32, 0, 100, 12, &r2) > 0);
    assert_true(lindy_roicam_request(&g_c, 0, 900, 10, 8, 8, 0, 100, 13, &r3) > 0);
    assert_true(lindy_roicam_pending_seq(&g_c, 12) == r2.seq);
    assert_true(lindy_roicam_pending_seq(&g_c, 14) == 0);
    const lindy_roicam_frame_t *fr;
    answer(&r3, 10, 0);
    assert_int_equal(lindy_roicam_accept(&g_c, 300, &g_f, &fr), LINDY_ROICAM_ACCEPTED);
    assert_true(fr->seq == r3.seq && fr->x == 900 && fr->tag == 13);
    assert_true(lindy_roicam_pending_seq(&g_c, 13) == 0);
    answer(&r1, 10, 0);
    assert_int_equal(lindy_roicam_accept(&g_c, 300, &g_f, &fr), LINDY_ROICAM_ACCEPTED);
    assert_true(fr->seq == r1.seq && fr->w == 16 && fr->tag == 11);
    answer(&r2, 10, -5); /* busy: an error frame answers the request */
    assert_int_equal(lindy_roicam_accept(&g_c, 300, &g_f, &fr), LINDY_ROICAM_CAMERA_ERROR);
    assert_null(fr);
    assert_int_equal(g_c.stats.camera_error, 1);
    assert_int_equal(lindy_roicam_pending_count(&g_c), 0);
}

static void test_timeout_then_stale(void **state)
{
    (void)state;
    assert_true(lindy_roicam_request(&g_c, 0, 10, 10, 48, 48, 0, 500, 0, &g_rq) > 0);
    assert_int_equal(lindy_roicam_expire(&g_c, 5000), 0); /* exactly the timeout: still pending */
    assert_int_equal(lindy_roicam_expire(&g_c, 5001), 1);
    assert_int_equal(g_c.stats.timeouts, 1);
    answer(&g_rq, 100, 0);
    const lindy_roicam_frame_t *fr;
    assert_int_equal(lindy_roicam_accept(&g_c, 6000, &g_f, &fr), LINDY_ROICAM_STALE);
    assert_int_equal(g_c.stats.stale, 1);
    assert_int_equal(g_c.stats.accepted, 0);
}

static void test_rejections(void **state)
{
    (void)state;
    assert_true(lindy_roicam_request(&g_c, 0, 10, 10, 48, 48, 0, 500, 0, &g_rq) > 0);
    const lindy_roicam_frame_t *fr;
    /* Unknown seqs. */
    answer(&g_rq, 100, 0);
    g_f.seq = g_rq.seq + 1;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_UNKNOWN);
    g_f.seq = 0;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_UNKNOWN);
    /* Window other than requested. */
    answer(&g_rq, 100, 0);
    g_f.x = 11;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MISMATCH);
    /* Malformed: sizes, status, times. */
    answer(&g_rq, 100, 0);
    g_f.w = 129;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 100, 0);
    g_f.h = 0;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 100, 0);
    g_f.status = 3;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 100, 0);
    g_f.exposure_end_us = g_f.exposure_start_us - 1;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 100, 0);
    g_f.exposure_start_us = g_f.exposure_end_us = 0;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    assert_null(fr);
    assert_int_equal(g_c.stats.unknown, 2);
    assert_int_equal(g_c.stats.mismatch, 1);
    assert_int_equal(g_c.stats.malformed, 5);
    /* None of them consumed the request: the right frame is still accepted. */
    answer(&g_rq, 100, 0);
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_ACCEPTED);
    assert_int_equal(lindy_roicam_accept(NULL, 0, &g_f, &fr), LINDY_ROICAM_ERR_ARG);
}

/* Every field is checked before the seq or anything else of a frame is used: each of these
 * leaves the request pending, and the right frame still answers it. */
static void test_every_field_checked(void **state)
{
    (void)state;
    assert_true(lindy_roicam_request(&g_c, 0, 976, 10, 48, 48, 200, 500, 0, &g_rq) > 0);
    const lindy_roicam_frame_t *fr;
    answer(&g_rq, 300, 0);
    g_f.timestamp_us = g_f.exposure_end_us - 1; /* published before its exposure ended */
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 300, 0);
    g_f.error_count = -1;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 300, 0);
    g_f.pixels[48 * 48] = 1; /* beyond the window */
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 300, 0);
    g_f.x = 977; /* off the sensor's right edge */
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 300, 0);
    g_f.exposure_end_us = g_f.exposure_start_us + LINDY_ROICAM_MAX_EXPOSURE_US + 1;
    g_f.timestamp_us = g_f.exposure_end_us;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 300, -5);
    g_f.exposure_end_us = 10; /* an error frame carries no exposure */
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    answer(&g_rq, 300, -5);
    g_f.pixels[0] = 1; /* nor pixels */
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MALFORMED);
    assert_int_equal(g_c.stats.malformed, 7);
    answer(&g_rq, 300, 0);
    g_f.exposure_end_us += 1; /* not the exposure requested */
    g_f.timestamp_us += 1;
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MISMATCH);
    answer(&g_rq, 100, 0); /* before the requested start */
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_MISMATCH);
    assert_int_equal(g_c.stats.mismatch, 2);
    assert_int_equal(lindy_roicam_refused(&g_c.stats), 9);
    answer(&g_rq, 300, 0);
    assert_int_equal(lindy_roicam_accept(&g_c, 0, &g_f, &fr), LINDY_ROICAM_ACCEPTED);
    assert_int_equal(lindy_roicam_refused(NULL), 0);
}

static void test_bad_requests_and_busy(void **state)
{
    (void)state;
    assert_int_equal(lindy_roicam_request(&g_c, 0, -1, 0, 48, 48, 0, 500, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 1000, 0, 48, 48, 0, 500, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 0, 0, 129, 48, 0, 500, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 0, 0, 48, 0, 0, 500, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 0, 0, 48, 48, 0, 0, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 0, 0, 48, 48, 0, 20001, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 0, 0, 48, 48, -5, 500, 0, &g_rq), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(g_c.stats.sent, 0);
    for (int i = 0; i < LINDY_ROICAM_MAX_PENDING; i++)
        assert_true(lindy_roicam_request(&g_c, 0, 976, 976, 48, 48, 0, 500, 0, &g_rq) == i + 1);
    assert_int_equal(lindy_roicam_request(&g_c, 0, 0, 0, 48, 48, 0, 500, 0, &g_rq), LINDY_ROICAM_ERR_BUSY);
    assert_int_equal(g_c.stats.busy, 1);
    assert_int_equal(lindy_roicam_expire(&g_c, 10000), LINDY_ROICAM_MAX_PENDING);
    assert_true(lindy_roicam_request(&g_c, 10000, 0, 0, 48, 48, 0, 500, 0, &g_rq) == LINDY_ROICAM_MAX_PENDING + 1);
    assert_int_equal(lindy_roicam_init(&g_c, 0, 10, 10), LINDY_ROICAM_ERR_ARG);
    assert_int_equal(lindy_roicam_init(&g_c, 10, 10, 0), LINDY_ROICAM_ERR_ARG);
    assert_string_equal(lindy_roicam_status_name(LINDY_ROICAM_STALE), "stale");
}

static void test_frame_slots_ring(void **state)
{
    (void)state;
    const lindy_roicam_frame_t *first = NULL, *fr = NULL;
    for (int i = 0; i < LINDY_ROICAM_FRAME_SLOTS + 1; i++) {
        assert_true(lindy_roicam_request(&g_c, i, 0, 0, 8, 8, 0, 100, 0, &g_rq) > 0);
        answer(&g_rq, 10 + i, 0);
        assert_int_equal(lindy_roicam_accept(&g_c, i, &g_f, &fr), LINDY_ROICAM_ACCEPTED);
        if (i == 0) first = fr;
    }
    /* The oldest slot is reused after LINDY_ROICAM_FRAME_SLOTS frames. */
    assert_ptr_equal(first, fr);
    assert_true(fr->seq == LINDY_ROICAM_FRAME_SLOTS + 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_round_trip, setup),
        cmocka_unit_test_setup(test_out_of_order_frames_match_by_seq, setup),
        cmocka_unit_test_setup(test_timeout_then_stale, setup),
        cmocka_unit_test_setup(test_rejections, setup),
        cmocka_unit_test_setup(test_every_field_checked, setup),
        cmocka_unit_test_setup(test_bad_requests_and_busy, setup),
        cmocka_unit_test_setup(test_frame_slots_ring, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
