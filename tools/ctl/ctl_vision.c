/* The controller's vision front end; see ctl_vision.h. */
#include "ctl_vision.h"

#include <stdio.h>
#include <string.h>

#define VISION_WAIT_SLICE_MS 20.0

int lindy_ctl_vision_init(lindy_ctl_vision_t *v, lindy_lcm_link_t *lcm, int width_px, int height_px, int exposure_us,
                          int64_t timeout_us)
{
    memset(v, 0, sizeof *v);
    v->exposure_us = exposure_us;
    if (lindy_roicam_init(&v->drv, width_px, height_px, timeout_us)) {
        snprintf(v->err, sizeof v->err, "camera driver: bad sensor size");
        return -1;
    }
    if (lindy_roilink_open_lcm(&v->link, &v->drv, lcm)) {
        snprintf(v->err, sizeof v->err, "%s", v->link.err);
        return -1;
    }
    return 0;
}

long lindy_ctl_vision_tag(long cycle, int window) { return cycle * LINDY_CYCLE_WINDOWS + window; }

int lindy_ctl_vision_request(lindy_ctl_vision_t *v, long cycle, int window, int64_t now_us, int64_t start_us, int x, int y,
                             int w, int h)
{
    lindy_roicam_expire(&v->drv, now_us);
    lindy_roi_request_t msg;
    const int64_t seq = lindy_roicam_request(&v->drv, now_us, x, y, w, h, start_us, v->exposure_us,
                                             lindy_ctl_vision_tag(cycle, window), &msg);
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
    if (v->link.ops->send(&v->link, &msg)) {
        snprintf(v->err, sizeof v->err, "%s", v->link.err);
        return -1;
    }
    v->requests++;
    return 1;
}

int64_t lindy_ctl_vision_pending(const lindy_ctl_vision_t *v, long cycle)
{
    int64_t last = 0;
    for (int w = 0; w < LINDY_CYCLE_WINDOWS; w++) {
        const int64_t s = lindy_roicam_pending_seq(&v->drv, lindy_ctl_vision_tag(cycle, w));
        if (s > last) last = s;
    }
    return last;
}

static int queued_of(const lindy_ctl_vision_t *v, long cycle)
{
    int n = 0;
    for (int i = 0; i < v->link.nqueue; i++) n += v->link.queue[i]->tag / LINDY_CYCLE_WINDOWS == cycle;
    return n;
}

int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, long cycle, int64_t now_us, double timeout_ms)
{
    v->link.now_us = now_us;
    /* Until the awaited frames themselves are in (the last window's is read out last): a frame
     * that missed its own cycle's wait and comes now must not end this wait, or every later
     * cycle would take the frame of the cycle before, one period late for good. It is used
     * only if the awaited ones do not come. */
    const int64_t seq = lindy_ctl_vision_pending(v, cycle);
    /* in slices, so that a signal (the stop it asks for) does not wait out a long frame wait */
    for (double left = timeout_ms; seq > 0 && v->link.answered_seq < seq && left > 0; left -= VISION_WAIT_SLICE_MS) {
        const double slice = left < VISION_WAIT_SLICE_MS ? left : VISION_WAIT_SLICE_MS;
        if (v->link.ops->wait(&v->link, (int64_t)(slice * 1e3), seq)) {
            snprintf(v->err, sizeof v->err, "%s", v->link.err);
            return -1;
        }
        if (v->stop && *v->stop) break;
    }
    return queued_of(v, cycle);
}

void lindy_ctl_vision_frame_in(const lindy_roicam_frame_t *f, lindy_cycle_in_t *in, int k)
{
    in->frame[k].present = 1;
    in->frame[k].cycle = f->tag / LINDY_CYCLE_WINDOWS;
    in->frame[k].window = (int)(f->tag % LINDY_CYCLE_WINDOWS);
    in->frame[k].pixels = f->pixels;
    in->frame[k].x = f->x;
    in->frame[k].y = f->y;
    in->frame[k].w = f->w;
    in->frame[k].h = f->h;
    in->frame[k].exposure_start_us = f->exposure_start_us;
    in->frame[k].exposure_end_us = f->exposure_end_us;
}

int lindy_ctl_vision_take(lindy_ctl_vision_t *v, lindy_cycle_in_t *in, int64_t *seq, long *cycle)
{
    const lindy_roicam_frame_t *q[LINDY_ROILINK_QUEUE];
    const int n = lindy_roilink_take(&v->link, q, LINDY_ROILINK_QUEUE);
    *seq = 0;
    *cycle = -1;
    if (n == 0) return 0;
    /* the newest cycle's frames, in window order; an older cycle's frame is late and dropped, as
     * the cycle would take only the newest */
    const long newest = q[n - 1]->tag / LINDY_CYCLE_WINDOWS;
    int k = 0;
    for (int i = 0; i < n && k < LINDY_CYCLE_WINDOWS; i++) {
        const lindy_roicam_frame_t *f = q[i];
        if (f->tag / LINDY_CYCLE_WINDOWS != newest) continue;
        if (k == 0) *seq = f->seq;
        lindy_ctl_vision_frame_in(f, in, k++);
    }
    *cycle = newest;
    return k;
}
