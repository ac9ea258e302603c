/* Driver of the ROI camera (roi_camera.h). */
#include "roi_camera.h"

#include <string.h>

int lindy_roicam_init(lindy_roicam_t *c, int sensor_w, int sensor_h, int64_t timeout_us)
{
    if (c == NULL || sensor_w < 1 || sensor_h < 1 || timeout_us <= 0) return LINDY_ROICAM_ERR_ARG;
    memset(c, 0, sizeof *c);
    c->sensor_w = sensor_w;
    c->sensor_h = sensor_h;
    c->timeout_us = timeout_us;
    return 0;
}

static int window_ok(const lindy_roicam_t *c, int x, int y, int w, int h)
{
    return w >= 1 && h >= 1 && w <= LINDY_ROICAM_MAX_SIDE && h <= LINDY_ROICAM_MAX_SIDE && x >= 0 && y >= 0
           && x <= c->sensor_w - w && y <= c->sensor_h - h;
}

int lindy_roicam_pending_count(const lindy_roicam_t *c)
{
    int n = 0;
    for (int i = 0; i < LINDY_ROICAM_MAX_PENDING; i++) n += c->pending[i].seq != 0;
    return n;
}

int64_t lindy_roicam_request(lindy_roicam_t *c, int64_t now_us, int x, int y, int w, int h, int64_t start_us,
                             int32_t exposure_us, long tag, lindy_roi_request_t *msg)
{
    if (c == NULL || msg == NULL || !window_ok(c, x, y, w, h) || exposure_us < 1
        || exposure_us > LINDY_ROICAM_MAX_EXPOSURE_US || start_us < 0)
        return LINDY_ROICAM_ERR_ARG;
    int free_slot = -1;
    for (int i = 0; i < LINDY_ROICAM_MAX_PENDING && free_slot < 0; i++)
        if (c->pending[i].seq == 0) free_slot = i;
    if (free_slot < 0) {
        c->stats.busy++;
        return LINDY_ROICAM_ERR_BUSY;
    }
    const int64_t seq = ++c->last_seq;
    c->pending[free_slot] = (lindy_roicam_pending_t){ seq, now_us, tag, x, y, w, h, start_us, exposure_us };
    memset(msg, 0, sizeof *msg);
    msg->timestamp_us = now_us;
    msg->seq = seq;
    msg->start_us = start_us;
    msg->x = (int16_t)x;
    msg->y = (int16_t)y;
    msg->w = (int16_t)w;
    msg->h = (int16_t)h;
    msg->exposure_us = exposure_us;
    c->stats.sent++;
    return seq;
}

int64_t lindy_roicam_pending_seq(const lindy_roicam_t *c, long tag)
{
    if (c == NULL) return 0;
    for (int i = 0; i < LINDY_ROICAM_MAX_PENDING; i++)
        if (c->pending[i].seq != 0 && c->pending[i].tag == tag) return c->pending[i].seq;
    return 0;
}

static int answered(const lindy_roicam_t *c, int64_t seq)
{
    for (int i = 0; i < LINDY_ROICAM_ANSWERED; i++)
        if (c->answered[i] == seq) return 1;
    return 0;
}

static void mark_answered(lindy_roicam_t *c, int p)
{
    c->answered[c->answered_next] = c->pending[p].seq;
    c->answered_next = (c->answered_next + 1) % LINDY_ROICAM_ANSWERED;
    c->pending[p].seq = 0;
}

static int pixels_zero(const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (p[i]) return 0;
    return 1;
}

/* Checks of the frame alone, against the sensor (roi_frame_t.lcm): nothing of a frame that
 * fails here is used or remembered, its seq included. */
static int malformed(const lindy_roicam_t *c, const lindy_roi_frame_t *f)
{
    if (f->w < 1 || f->h < 1 || f->w > LINDY_ROICAM_MAX_SIDE || f->h > LINDY_ROICAM_MAX_SIDE) return 1;
    if (f->x < 0 || f->y < 0 || f->x > c->sensor_w - f->w || f->y > c->sensor_h - f->h) return 1;
    if (f->status > 0 || f->status < -6 || f->timestamp_us < 0 || f->error_count < 0) return 1;
    const size_t n = (size_t)f->w * (size_t)f->h;
    if (!pixels_zero(f->pixels + n, sizeof f->pixels - n)) return 1;
    if (f->status < 0) return f->exposure_start_us != 0 || f->exposure_end_us != 0 || !pixels_zero(f->pixels, n);
    if (f->exposure_start_us < 0 || f->exposure_end_us <= f->exposure_start_us) return 1;
    if (f->exposure_end_us - f->exposure_start_us > LINDY_ROICAM_MAX_EXPOSURE_US) return 1;
    return f->timestamp_us < f->exposure_end_us;
}

/* The camera exposes exactly the requested time, from the requested start or the next
 * sensor slot after it (sim/camera_link.h). */
static int exposure_matches(const lindy_roicam_pending_t *rq, const lindy_roi_frame_t *f)
{
    return f->exposure_end_us - f->exposure_start_us == rq->exposure_us && f->exposure_start_us >= rq->start_us;
}

long lindy_roicam_refused(const lindy_roicam_stats_t *s)
{
    return s ? s->malformed + s->unknown + s->duplicate + s->stale + s->mismatch : 0;
}

lindy_roicam_status_t lindy_roicam_accept(lindy_roicam_t *c, int64_t now_us, const lindy_roi_frame_t *f,
                                          const lindy_roicam_frame_t **out)
{
    if (out != NULL) *out = NULL;
    if (c == NULL || f == NULL) return LINDY_ROICAM_ERR_ARG;
    if (malformed(c, f)) {
        c->stats.malformed++;
        return LINDY_ROICAM_MALFORMED;
    }
    if (f->seq <= 0 || f->seq > c->last_seq) {
        c->stats.unknown++;
        return LINDY_ROICAM_UNKNOWN;
    }
    int p = -1;
    for (int i = 0; i < LINDY_ROICAM_MAX_PENDING && p < 0; i++)
        if (c->pending[i].seq == f->seq) p = i;
    if (p < 0) {
        if (answered(c, f->seq)) {
            c->stats.duplicate++;
            return LINDY_ROICAM_DUPLICATE;
        }
        c->stats.stale++;
        return LINDY_ROICAM_STALE;
    }
    const lindy_roicam_pending_t *rq = &c->pending[p];
    if (f->x != rq->x || f->y != rq->y || f->w != rq->w || f->h != rq->h || (f->status == 0 && !exposure_matches(rq, f))) {
        c->stats.mismatch++;
        return LINDY_ROICAM_MISMATCH;
    }
    if (f->status < 0) {
        mark_answered(c, p);
        c->stats.camera_error++;
        return LINDY_ROICAM_CAMERA_ERROR;
    }
    lindy_roicam_frame_t *s = &c->slot[c->slot_next];
    c->slot_next = (c->slot_next + 1) % LINDY_ROICAM_FRAME_SLOTS;
    s->seq = f->seq;
    s->tag = rq->tag;
    s->request_us = rq->sent_us;
    s->exposure_start_us = f->exposure_start_us;
    s->exposure_end_us = f->exposure_end_us;
    s->received_us = now_us;
    s->x = f->x;
    s->y = f->y;
    s->w = f->w;
    s->h = f->h;
    memcpy(s->pixels, f->pixels, (size_t)f->w * (size_t)f->h);
    mark_answered(c, p);
    c->stats.accepted++;
    if (out != NULL) *out = s;
    return LINDY_ROICAM_ACCEPTED;
}

int lindy_roicam_expire(lindy_roicam_t *c, int64_t now_us)
{
    if (c == NULL) return 0;
    int n = 0;
    for (int i = 0; i < LINDY_ROICAM_MAX_PENDING; i++)
        if (c->pending[i].seq != 0 && now_us - c->pending[i].sent_us > c->timeout_us) {
            c->pending[i].seq = 0;
            n++;
        }
    c->stats.timeouts += n;
    return n;
}

const char *lindy_roicam_status_name(int status)
{
    switch (status) {
    case LINDY_ROICAM_ACCEPTED: return "accepted";
    case LINDY_ROICAM_ERR_ARG: return "bad argument";
    case LINDY_ROICAM_ERR_BUSY: return "busy";
    case LINDY_ROICAM_MALFORMED: return "malformed";
    case LINDY_ROICAM_UNKNOWN: return "unknown seq";
    case LINDY_ROICAM_DUPLICATE: return "duplicate";
    case LINDY_ROICAM_STALE: return "stale";
    case LINDY_ROICAM_MISMATCH: return "window mismatch";
    case LINDY_ROICAM_CAMERA_ERROR: return "camera error";
    default: return "unknown status";
    }
}
