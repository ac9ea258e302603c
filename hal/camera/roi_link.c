/* ROI camera transport, LCM and memory backends (roi_link.h). */
#define _GNU_SOURCE
#include "camera/roi_link.h"

#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

lindy_roicam_status_t lindy_roilink_deliver(lindy_roilink_t *l, const lindy_roi_frame_t *f)
{
    const lindy_roicam_frame_t *out = NULL;
    const lindy_roicam_status_t st = lindy_roicam_accept(l->drv, l->now_us, f, &out);
    /* only a request the driver knew as pending has been answered: its seq is then one the
     * driver issued, never a sender's invention */
    if ((st == LINDY_ROICAM_ACCEPTED || st == LINDY_ROICAM_CAMERA_ERROR) && f->seq > l->answered_seq)
        l->answered_seq = f->seq;
    if (st == LINDY_ROICAM_ACCEPTED && out) {
        /* a full queue drops its oldest: the driver reuses that one's slot for the next frame */
        if (l->nqueue == LINDY_ROILINK_QUEUE) {
            memmove(l->queue, l->queue + 1, (LINDY_ROILINK_QUEUE - 1) * sizeof l->queue[0]);
            l->nqueue--;
        }
        l->queue[l->nqueue++] = out;
    }
    return st;
}

int lindy_roilink_take(lindy_roilink_t *l, const lindy_roicam_frame_t **out, int cap)
{
    const int skip = l->nqueue > cap ? l->nqueue - cap : 0;
    const int n = l->nqueue - skip;
    for (int i = 0; i < n; i++) out[i] = l->queue[skip + i];
    l->nqueue = 0;
    return n;
}

static int arrived(const lindy_roilink_t *l, int64_t until_seq)
{
    return until_seq > 0 ? l->answered_seq >= until_seq : l->nqueue > 0;
}

//---------------------------------------------------------------- LCM

static void lcm_on_frame(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_roilink_deliver(user, sub->dst);
}

static int lcm_send(lindy_roilink_t *l, const lindy_roi_request_t *rq)
{
    const int rc = lindy_lcm_publish_roi_request(l->lcm, NULL, rq);
    if (rc) snprintf(l->err, sizeof l->err, "LCM: ROI request: %s", lindy_lcm_strerror(rc));
    return rc ? -1 : 0;
}

static int lcm_wait(lindy_roilink_t *l, int64_t timeout_us, int64_t until_seq)
{
    const int64_t end = mono_us() + timeout_us;
    while (!arrived(l, until_seq)) {
        const int64_t left = end - mono_us();
        if (left <= 0) break;
        /* to the microsecond: the real-time cycle's frame wait ends a fraction of a ms before the
         * next SYNC */
        struct pollfd pfd = { .fd = lindy_lcm_fileno(l->lcm), .events = POLLIN };
        const struct timespec ts = { (time_t)(left / 1000000), (long)(left % 1000000) * 1000 };
        if (pfd.fd < 0 || ppoll(&pfd, 1, &ts, NULL) <= 0) continue;
        const int rc = lindy_lcm_handle(l->lcm, 0);
        if (rc < 0) {
            snprintf(l->err, sizeof l->err, "LCM receive: %s", lindy_lcm_strerror(rc));
            return -1;
        }
    }
    return 0;
}

static const lindy_roilink_ops_t k_lcm_ops = { "lcm", lcm_send, lcm_wait };

int lindy_roilink_open_lcm(lindy_roilink_t *l, lindy_roicam_t *drv, lindy_lcm_link_t *lcm)
{
    if (!l) return -1;
    memset(l, 0, sizeof *l);
    if (!drv || !lcm) return snprintf(l->err, sizeof l->err, "ROI link: no driver or LCM link"), -1;
    l->ops = &k_lcm_ops;
    l->drv = drv;
    l->lcm = lcm;
    if (lindy_lcm_subscribe_roi_frame(lcm, &l->sub, NULL, &l->rx, lcm_on_frame, l))
        return snprintf(l->err, sizeof l->err, "LCM: cannot subscribe to the ROI frames"), -1;
    return 0;
}

//---------------------------------------------------------------- memory

static int mem_send(lindy_roilink_t *l, const lindy_roi_request_t *rq)
{
    lindy_roilink_mem_t *m = l->mem;
    if (m->nrequests == LINDY_ROILINK_MEM_REQUESTS) {
        memmove(&m->request[0], &m->request[1], sizeof m->request[0] * (LINDY_ROILINK_MEM_REQUESTS - 1));
        m->nrequests--;
    }
    m->request[m->nrequests++] = *rq;
    m->sent++;
    return 0;
}

/* Everything queued is delivered at once, in order; no wall time passes. */
static int mem_wait(lindy_roilink_t *l, int64_t timeout_us, int64_t until_seq)
{
    (void)timeout_us;
    (void)until_seq;
    lindy_roilink_mem_t *m = l->mem;
    for (int i = 0; i < m->nframes; i++) lindy_roilink_deliver(l, &m->frame[i]);
    m->nframes = 0;
    return 0;
}

static const lindy_roilink_ops_t k_mem_ops = { "memory", mem_send, mem_wait };

int lindy_roilink_open_mem(lindy_roilink_t *l, lindy_roicam_t *drv, lindy_roilink_mem_t *mem)
{
    if (!l || !drv || !mem) return -1;
    memset(l, 0, sizeof *l);
    l->ops = &k_mem_ops;
    l->drv = drv;
    l->mem = mem;
    mem->nframes = mem->nrequests = 0;
    mem->sent = 0;
    return 0;
}

int lindy_roilink_mem_push(lindy_roilink_mem_t *mem, const lindy_roi_frame_t *f)
{
    if (!mem || !f || mem->nframes == LINDY_ROILINK_MEM_FRAMES) return -1;
    mem->frame[mem->nframes++] = *f;
    return 0;
}
