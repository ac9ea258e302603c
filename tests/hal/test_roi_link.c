/* Tests of hal/camera/roi_link on its memory backend: requests go out with
 * the driver's seq, a frame comes back with the tag of its request, refused
 * frames are counted and never flagged, the newest accepted frame is the one
 * taken, and a wait allocates nothing. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "camera/roi_link.h"
#include "../harness/alloc_count.h"

static lindy_roicam_t g_drv;
static lindy_roilink_mem_t g_mem;
static lindy_roilink_t g_link;
static lindy_roi_frame_t g_f;

static int setup(void **state)
{
    (void)state;
    assert_int_equal(lindy_roicam_init(&g_drv, 1024, 1024, 8000), 0);
    assert_int_equal(lindy_roilink_open_mem(&g_link, &g_drv, &g_mem), 0);
    return 0;
}

/* A request through the link, tagged, and the frame the camera answers it with. */
static const lindy_roi_request_t *request(long tag, int x)
{
    lindy_roi_request_t rq;
    assert_true(lindy_roicam_request(&g_drv, 0, x, 100, 48, 48, 0, 500, tag, &rq) > 0);
    assert_int_equal(g_link.ops->send(&g_link, &rq), 0);
    return &g_mem.request[g_mem.nrequests - 1];
}

static void answer(const lindy_roi_request_t *rq, uint8_t value)
{
    memset(&g_f, 0, sizeof g_f);
    g_f.seq = rq->seq;
    g_f.x = rq->x;
    g_f.y = rq->y;
    g_f.w = rq->w;
    g_f.h = rq->h;
    g_f.exposure_start_us = 100;
    g_f.exposure_end_us = 600;
    g_f.timestamp_us = 700;
    memset(g_f.pixels, value, (size_t)rq->w * (size_t)rq->h);
    assert_int_equal(lindy_roilink_mem_push(&g_mem, &g_f), 0);
}

/* The newest of the queued frames, the queue emptied; NULL when none was queued. */
static const lindy_roicam_frame_t *take_newest(void)
{
    const lindy_roicam_frame_t *q[LINDY_ROILINK_QUEUE];
    const int n = lindy_roilink_take(&g_link, q, LINDY_ROILINK_QUEUE);
    return n ? q[n - 1] : NULL;
}

static void test_frame_carries_its_tag(void **state)
{
    (void)state;
    const lindy_roi_request_t *r7 = request(7, 10);
    const int64_t seq7 = r7->seq;
    const lindy_roi_request_t *r8 = request(8, 500);
    assert_int_equal(g_mem.sent, 2);
    assert_true(lindy_roicam_pending_seq(&g_drv, 8) == r8->seq);
    answer(r8, 200);
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = g_link.ops->wait(&g_link, 1000, r8->seq));
    assert_int_equal(rc, 0);
    const lindy_roicam_frame_t *f = take_newest();
    assert_non_null(f);
    assert_int_equal(f->tag, 8);
    assert_int_equal(f->x, 500);
    assert_int_equal(f->pixels[47 * 48 + 47], 200);
    assert_null(take_newest()); /* taken once */
    assert_true(lindy_roicam_pending_seq(&g_drv, 8) == 0);
    assert_true(lindy_roicam_pending_seq(&g_drv, 7) == seq7);
    assert_true(g_link.answered_seq == r8->seq);
}

static void test_refused_frames_never_flagged(void **state)
{
    (void)state;
    const lindy_roi_request_t *r = request(3, 10);
    answer(r, 1);
    g_mem.frame[0].w = 40; /* the window of another request */
    answer(r, 2);
    g_mem.frame[1].seq = 999; /* never issued */
    assert_int_equal(g_link.ops->wait(&g_link, 1000, 0), 0);
    assert_null(take_newest());
    assert_int_equal(g_drv.stats.malformed + g_drv.stats.mismatch, 1);
    assert_int_equal(g_drv.stats.unknown, 1);
    /* the right frame still answers it; a copy of it afterwards is a duplicate */
    answer(r, 3);
    answer(r, 4);
    assert_int_equal(g_link.ops->wait(&g_link, 1000, 0), 0);
    const lindy_roicam_frame_t *f = take_newest();
    assert_non_null(f);
    assert_int_equal(f->tag, 3);
    assert_int_equal(f->pixels[0], 3);
    assert_int_equal(g_drv.stats.duplicate, 1);
}

/* One forged frame (the seq 2^62, with status -3, or a random payload) must change
 * nothing: before, it ended every later wait at once, and every run stopped SAFE (camera). */
static void test_forged_frames_change_nothing(void **state)
{
    (void)state;
    const lindy_roi_request_t *r = request(5, 10);
    answer(r, 1);
    g_mem.frame[0].seq = (int64_t)1 << 62;
    g_mem.frame[0].status = -3;
    answer(r, 2);
    g_mem.frame[1].seq = (int64_t)1 << 62;
    memset(&g_f, 0xa5, sizeof g_f); /* random-looking bytes with the right fingerprint */
    assert_int_equal(lindy_roilink_mem_push(&g_mem, &g_f), 0);
    assert_int_equal(g_link.ops->wait(&g_link, 1000, r->seq), 0);
    assert_true(g_link.answered_seq == 0);
    assert_null(take_newest());
    assert_int_equal(lindy_roicam_refused(&g_drv.stats), 3);
    /* the genuine frame still answers its request, and ends the wait for it */
    answer(r, 3);
    assert_int_equal(g_link.ops->wait(&g_link, 1000, r->seq), 0);
    assert_true(g_link.answered_seq == r->seq);
    const lindy_roicam_frame_t *f = take_newest();
    assert_non_null(f);
    assert_int_equal(f->tag, 5);
}

static void test_newest_frame_taken_and_queue_bounded(void **state)
{
    (void)state;
    const lindy_roi_request_t *a = request(20, 10), *b = request(21, 60);
    answer(a, 1);
    answer(b, 2);
    assert_int_equal(g_link.ops->wait(&g_link, 1000, 0), 0);
    /* both queued, oldest first; a take of one keeps the newest */
    const lindy_roicam_frame_t *q[LINDY_ROILINK_QUEUE];
    assert_int_equal(lindy_roilink_take(&g_link, q, LINDY_ROILINK_QUEUE), 2);
    assert_int_equal(q[0]->tag, 20);
    assert_int_equal(q[1]->tag, 21);
    assert_int_equal(lindy_roilink_take(&g_link, q, LINDY_ROILINK_QUEUE), 0);
    const lindy_roi_request_t *c = request(22, 10), *d = request(23, 60);
    answer(c, 1);
    answer(d, 2);
    assert_int_equal(g_link.ops->wait(&g_link, 1000, 0), 0);
    assert_int_equal(lindy_roilink_take(&g_link, q, 1), 1);
    const lindy_roicam_frame_t *f = q[0];
    assert_int_equal(f->tag, 23);
    for (int i = 0; i < LINDY_ROILINK_MEM_FRAMES; i++) assert_int_equal(lindy_roilink_mem_push(&g_mem, &g_f), 0);
    assert_int_equal(lindy_roilink_mem_push(&g_mem, &g_f), -1);
    assert_int_equal(lindy_roilink_mem_push(NULL, &g_f), -1);
    assert_int_equal(lindy_roilink_open_mem(&g_link, NULL, &g_mem), -1);
    lindy_roilink_t l;
    assert_int_equal(lindy_roilink_open_lcm(&l, &g_drv, NULL), -1);
    assert_non_null(strstr(l.err, "no driver or LCM link"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_frame_carries_its_tag, setup),
        cmocka_unit_test_setup(test_refused_frames_never_flagged, setup),
        cmocka_unit_test_setup(test_forged_frames_change_nothing, setup),
        cmocka_unit_test_setup(test_newest_frame_taken_and_queue_bounded, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
