/* The controller's vision front end; see ctl_vision.h. */
#define _GNU_SOURCE
#include "ctl_vision.h"

#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static double mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
}

/* Copies and flags, nothing more: the fit is the cycle's. */
static void on_frame(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_ctl_vision_t *v = user;
    const lindy_roi_frame_t *msg = sub->dst;
    if (msg->seq > v->last_msg_seq) v->last_msg_seq = msg->seq;
    const lindy_roicam_frame_t *out = NULL;
    if (lindy_roicam_accept(&v->drv, v->now_us, sub->dst, &out) != LINDY_ROICAM_ACCEPTED || !out) return;
    int i;
    for (i = 0; i < LINDY_ROICAM_MAX_PENDING && v->pend[i].seq != out->seq; i++) {
    }
    if (i == LINDY_ROICAM_MAX_PENDING) return;
    v->last.valid = 1;
    v->last.cycle = v->pend[i].cycle;
    v->last.f = out;
    v->pend[i].seq = 0;
}

int lindy_ctl_vision_init(lindy_ctl_vision_t *v, lindy_lcm_link_t *link, int width_px, int height_px, int exposure_us,
                          int64_t timeout_us)
{
    memset(v, 0, sizeof *v);
    v->link = link;
    v->exposure_us = exposure_us;
    if (lindy_roicam_init(&v->drv, width_px, height_px, timeout_us)) {
        snprintf(v->err, sizeof v->err, "camera driver: bad sensor size");
        return -1;
    }
    if (lindy_lcm_subscribe_roi_frame(link, &v->sub, NULL, &v->msg, on_frame, v)) {
        snprintf(v->err, sizeof v->err, "LCM: cannot subscribe to the ROI frames");
        return -1;
    }
    return 0;
}

int lindy_ctl_vision_request(lindy_ctl_vision_t *v, long cycle, int64_t now_us, int64_t start_us, int x, int y, int w, int h)
{
    lindy_roicam_expire(&v->drv, now_us);
    lindy_roi_request_t msg;
    const int64_t seq = lindy_roicam_request(&v->drv, now_us, x, y, w, h, start_us, v->exposure_us, &msg);
    if (seq == LINDY_ROICAM_ERR_BUSY) {
        /* every slot waits for a frame the camera has not sent: counted by the driver (busy);
         * the camera watchdog decides what a silent camera means */
        v->busy++;
        return 0;
    }
    if (seq <= 0) {
        snprintf(v->err, sizeof v->err, "camera driver: %s", lindy_roicam_status_name((int)seq));
        return -1;
    }
    int i;
    for (i = 0; i < LINDY_ROICAM_MAX_PENDING && v->pend[i].seq != 0; i++) {
    }
    if (i == LINDY_ROICAM_MAX_PENDING) i = (int)(seq % LINDY_ROICAM_MAX_PENDING);
    v->pend[i].seq = seq;
    v->pend[i].cycle = cycle;
    const int rc = lindy_lcm_publish_roi_request(v->link, NULL, &msg);
    if (rc) {
        snprintf(v->err, sizeof v->err, "LCM: ROI request: %s", lindy_lcm_strerror(rc));
        return -1;
    }
    v->requests++;
    return 1;
}

int64_t lindy_ctl_vision_last_seq(const lindy_ctl_vision_t *v) { return v->drv.last_seq; }

int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, int64_t now_us, double timeout_ms, int64_t answer_seq)
{
    v->now_us = now_us;
    const double end = mono_us() + 1e3 * timeout_ms;
    /* Until the awaited frame itself is in: a frame that missed its own cycle's wait and comes
     * now must not end this wait, or every later cycle would take the frame of the cycle
     * before, one period late for good. It is used only if the awaited one does not come. */
    while (answer_seq > 0 ? v->last_msg_seq < answer_seq : !v->last.valid) {
        const double left_ms = (end - mono_us()) * 1e-3;
        if (left_ms <= 0) break;
        /* to the microsecond: the real-time cycle's frame wait ends a fraction of a ms before
         * the next SYNC */
        struct pollfd pfd = { .fd = lindy_lcm_fileno(v->link), .events = POLLIN };
        const struct timespec ts = { (time_t)(left_ms / 1e3), (long)(fmod(left_ms, 1e3) * 1e6) };
        if (pfd.fd < 0 || ppoll(&pfd, 1, &ts, NULL) <= 0) continue;
        const int rc = lindy_lcm_handle(v->link, 0);
        if (rc < 0) {
            snprintf(v->err, sizeof v->err, "LCM receive: %s", lindy_lcm_strerror(rc));
            return -1;
        }
    }
    return v->last.valid;
}
