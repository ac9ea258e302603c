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

int lindy_ctl_vision_request(lindy_ctl_vision_t *v, long cycle, int64_t now_us, int64_t start_us, int x, int y, int w, int h)
{
    lindy_roicam_expire(&v->drv, now_us);
    lindy_roi_request_t msg;
    const int64_t seq = lindy_roicam_request(&v->drv, now_us, x, y, w, h, start_us, v->exposure_us, cycle, &msg);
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

int lindy_ctl_vision_wait(lindy_ctl_vision_t *v, long cycle, int64_t now_us, double timeout_ms)
{
    v->link.now_us = now_us;
    /* Until the awaited frame itself is in: a frame that missed its own cycle's wait and comes
     * now must not end this wait, or every later cycle would take the frame of the cycle
     * before, one period late for good. It is used only if the awaited one does not come. */
    const int64_t seq = lindy_roicam_pending_seq(&v->drv, cycle);
    /* in slices, so that a signal (the stop it asks for) does not wait out a long frame wait */
    for (double left = timeout_ms; seq > 0 && v->link.answered_seq < seq && left > 0; left -= VISION_WAIT_SLICE_MS) {
        const double slice = left < VISION_WAIT_SLICE_MS ? left : VISION_WAIT_SLICE_MS;
        if (v->link.ops->wait(&v->link, (int64_t)(slice * 1e3), seq)) {
            snprintf(v->err, sizeof v->err, "%s", v->link.err);
            return -1;
        }
        if (v->stop && *v->stop) break;
    }
    return v->link.frame != NULL && v->link.frame->tag == cycle;
}

const lindy_roicam_frame_t *lindy_ctl_vision_take(lindy_ctl_vision_t *v) { return lindy_roilink_take(&v->link); }

void lindy_ctl_vision_frame_in(const lindy_roicam_frame_t *f, lindy_cycle_in_t *in)
{
    in->frame.present = 1;
    in->frame.cycle = f->tag;
    in->frame.pixels = f->pixels;
    in->frame.x = f->x;
    in->frame.y = f->y;
    in->frame.w = f->w;
    in->frame.h = f->h;
    in->frame.exposure_start_us = f->exposure_start_us;
    in->frame.exposure_end_us = f->exposure_end_us;
}
