/* The plant side of the emulated ROI camera (see camera_link.h). */
#include "camera_link.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int used;
    lindy_roi_request_t req;
    int64_t t0_us, t1_us, publish_us;
    int64_t next_snap_us, stride_us, last_snap_us; /* snapshot schedule */
    int nsnap, nplant; /* snapshots taken; the plant's bodies in each */
    lindy_cam_snapshot_t snap[LINDY_CAM_MAX_SNAPS];
} exposure_t;

struct lindy_camlink {
    lindy_plant_t *pl;
    lindy_camera_params_t cam;
    lindy_camlink_opts_t o;
    lindy_cam_renderer_t *r;
    lindy_camlink_emit_fn emit;
    void *user;
    int64_t dt_us;
    exposure_t ex[LINDY_CAMLINK_PENDING];
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    lindy_roi_frame_t frame;
    lindy_camlink_stats_t st;
    lindy_camlink_occlude_fn occlude;
    void *occlude_user;
    lindy_camlink_bodies_fn bodies;
    void *bodies_user;
    lindy_cam_snapshot_t probe[LINDY_CAM_MAX_SNAPS]; /* the occluder's bodies alone */
    uint8_t probe_px[LINDY_CAM_ROI_MAX * LINDY_CAM_ROI_MAX];
};

void lindy_camlink_defaults(lindy_camlink_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->slot_us = 100;
    o->transfer_us = 100;
    o->pixel_rate_mpx_s = 80;
    o->late_tol_us = 1000;
    lindy_cam_render_defaults(&o->render);
}

static void set_err(char *err, int errsz, const char *msg)
{
    if (err && errsz > 0) snprintf(err, (size_t)errsz, "camera: %s", msg);
}

lindy_camlink_t *lindy_camlink_create(lindy_plant_t *pl, const lindy_camera_params_t *cam,
                                      const lindy_camlink_opts_t *o, lindy_camlink_emit_fn emit, void *user,
                                      char *err, int errsz)
{
    lindy_camlink_opts_t d;
    if (!o) {
        lindy_camlink_defaults(&d);
        o = &d;
    }
    if (!pl || !cam || !emit || o->slot_us <= 0 || o->transfer_us < 0 || o->late_tol_us < 0 ||
        !(o->pixel_rate_mpx_s > 0) || !isfinite(o->pixel_rate_mpx_s)) {
        set_err(err, errsz, "bad arguments (slot > 0, transfer >= 0, tolerance >= 0, pixel rate > 0, emit set)");
        return NULL;
    }
    double dt_us = lindy_plant_dt(pl) * 1e6;
    if (fabs(dt_us - round(dt_us)) > 1e-6 || round(dt_us) < 1) {
        set_err(err, errsz, "the physics step is not a whole number of microseconds");
        return NULL;
    }
    lindy_camlink_t *cl = calloc(1, sizeof *cl);
    if (!cl) {
        set_err(err, errsz, "out of memory");
        return NULL;
    }
    cl->pl = pl;
    cl->cam = *cam;
    cl->o = *o;
    cl->emit = emit;
    cl->user = user;
    cl->dt_us = (int64_t)round(dt_us);
    cl->r = lindy_cam_renderer_create(cam, &o->render);
    if (!cl->r) {
        set_err(err, errsz, "renderer rejected the camera or the options, or no memory");
        free(cl);
        return NULL;
    }
    return cl;
}

void lindy_camlink_destroy(lindy_camlink_t *cl)
{
    if (!cl) return;
    lindy_cam_renderer_destroy(cl->r);
    free(cl);
}

int64_t lindy_camlink_now_us(const lindy_camlink_t *cl) { return (int64_t)llround(lindy_plant_time(cl->pl) * 1e6); }

const lindy_camlink_stats_t *lindy_camlink_stats(const lindy_camlink_t *cl) { return &cl->st; }

int lindy_camlink_pending(const lindy_camlink_t *cl)
{
    int n = 0;
    for (int i = 0; i < LINDY_CAMLINK_PENDING; i++) n += cl->ex[i].used;
    return n;
}

static int64_t ceil_to(int64_t t, int64_t q) { return t >= 0 ? (t + q - 1) / q * q : -((-t) / q * q); }
static int64_t floor_to(int64_t t, int64_t q) { return t >= 0 ? t / q * q : -ceil_to(-t, q); }

/* Order of the checks: a request that is broken in several ways gets the
 * most basic reason, so a client sees the same status for the same mistake. */
static int validate(const lindy_camlink_t *cl, const lindy_roi_request_t *q, int64_t now)
{
    if (q->w < 1 || q->h < 1 || q->exposure_us < 1 || q->exposure_us > LINDY_CAMLINK_EXPOSURE_MAX_US ||
        q->start_us < 0 || (q->start_us > 0 && q->start_us - now > LINDY_CAMLINK_LEAD_MAX_US))
        return LINDY_CAMLINK_MALFORMED;
    if (q->w > LINDY_CAM_ROI_MAX || q->h > LINDY_CAM_ROI_MAX) return LINDY_CAMLINK_OVERSIZE;
    if (q->x < 0 || q->y < 0 || q->x + q->w > cl->cam.width_px || q->y + q->h > cl->cam.height_px)
        return LINDY_CAMLINK_OFF_SENSOR;
    if (q->start_us > 0 && q->start_us < now - cl->o.late_tol_us) return LINDY_CAMLINK_LATE;
    return LINDY_CAMLINK_OK;
}

static void frame_head(lindy_camlink_t *cl, const lindy_roi_request_t *q, int64_t now, int status)
{
    lindy_roi_frame_t *f = &cl->frame;
    f->timestamp_us = now;
    f->seq = q->seq;
    f->exposure_start_us = 0;
    f->exposure_end_us = 0;
    f->x = q->x;
    f->y = q->y;
    f->w = q->w;
    f->h = q->h;
    f->status = status;
    f->error_count = (int32_t)cl->st.rejected;
}

/* Every frame, good or bad, goes out through here so the counters match
 * what the client received. */
static int emit_frame(lindy_camlink_t *cl, const lindy_roi_request_t *q, int64_t now, int status)
{
    if (status != LINDY_CAMLINK_OK) {
        cl->st.rejected++;
        frame_head(cl, q, now, status);
        memset(cl->frame.pixels, 0, sizeof cl->frame.pixels);
    } else {
        cl->st.frames++;
    }
    cl->st.by_status[-status]++;
    return cl->emit(&cl->frame, cl->user);
}

int lindy_camlink_submit(lindy_camlink_t *cl, const lindy_roi_request_t *req, int *status)
{
    int64_t now = lindy_camlink_now_us(cl);
    cl->st.requests++;
    int s = validate(cl, req, now);
    exposure_t *e = NULL;
    for (int i = 0; s == LINDY_CAMLINK_OK && i < LINDY_CAMLINK_PENDING && !e; i++)
        if (!cl->ex[i].used) e = &cl->ex[i];
    if (s == LINDY_CAMLINK_OK && !e) s = LINDY_CAMLINK_BUSY;
    if (status) *status = s;
    if (s != LINDY_CAMLINK_OK) return emit_frame(cl, req, now, s);
    e->used = 1;
    e->req = *req;
    e->t0_us = req->start_us >= now ? req->start_us : ceil_to(now, cl->o.slot_us);
    e->t1_us = e->t0_us + req->exposure_us;
    /* read out after the windows of the same exposure already pending (camera_link.h) */
    const int64_t readout = (int64_t)ceil((double)req->w * (double)req->h / cl->o.pixel_rate_mpx_s);
    e->publish_us = e->t1_us + cl->o.transfer_us + readout;
    for (int i = 0; i < LINDY_CAMLINK_PENDING; i++) {
        const exposure_t *f = &cl->ex[i];
        if (f != e && f->used && f->t0_us == e->t0_us && f->t1_us == e->t1_us && f->publish_us + readout > e->publish_us)
            e->publish_us = f->publish_us + readout;
    }
    int64_t first = floor_to(e->t0_us, cl->dt_us), last = ceil_to(e->t1_us, cl->dt_us);
    int64_t steps = (last - first) / cl->dt_us, k = (steps + LINDY_CAM_MAX_SNAPS - 2) / (LINDY_CAM_MAX_SNAPS - 1);
    e->stride_us = (k < 1 ? 1 : k) * cl->dt_us;
    e->next_snap_us = first;
    e->last_snap_us = last;
    e->nsnap = 0;
    return 0;
}

static void snapshot(lindy_camlink_t *cl, exposure_t *e, int64_t now, int ncap)
{
    if (e->nsnap >= LINDY_CAM_MAX_SNAPS) return;
    lindy_cam_snapshot_t *s = &e->snap[e->nsnap++];
    s->t_s = 1e-6 * (double)now;
    s->nbody = ncap;
    for (int b = 0; b < ncap; b++) {
        memcpy(s->body[b].p0, cl->caps[b].p0, sizeof s->body[b].p0);
        memcpy(s->body[b].p1, cl->caps[b].p1, sizeof s->body[b].p1);
        s->body[b].radius = cl->caps[b].radius;
    }
    e->nplant = ncap;
    if (cl->bodies) {
        const int nx = cl->bodies(cl->bodies_user, now, s->body + ncap, LINDY_CAM_MAX_BODIES - ncap);
        if (nx > 0 && nx <= LINDY_CAM_MAX_BODIES - ncap) s->nbody += nx;
    }
    /* A late first call (time jumped past the schedule) still ends with a
     * snapshot at or after t1: the schedule moves on from now. */
    while (e->next_snap_us <= now) e->next_snap_us += e->stride_us;
    if (now < e->last_snap_us && e->next_snap_us > e->last_snap_us) e->next_snap_us = e->last_snap_us;
}

void lindy_camlink_set_occluder(lindy_camlink_t *cl, lindy_camlink_occlude_fn fn, void *user)
{
    if (!cl) return;
    cl->occlude = fn;
    cl->occlude_user = user;
}

void lindy_camlink_set_bodies(lindy_camlink_t *cl, lindy_camlink_bodies_fn fn, void *user)
{
    if (!cl) return;
    cl->bodies = fn;
    cl->bodies_user = user;
}

const lindy_camera_params_t *lindy_camlink_camera(const lindy_camlink_t *cl) { return cl ? &cl->cam : NULL; }

int lindy_camlink_view_shows(const lindy_camlink_view_t *v, uint32_t bodies)
{
    if (!v || !v->cl || v->slot < 0 || v->slot >= LINDY_CAMLINK_PENDING) return -1;
    lindy_camlink_t *cl = v->cl;
    const exposure_t *e = &cl->ex[v->slot];
    int nb = 0;
    for (int k = 0; k < e->nsnap; k++) {
        lindy_cam_snapshot_t *p = &cl->probe[k];
        p->t_s = e->snap[k].t_s;
        p->nbody = 0;
        for (int b = 0; b < e->snap[k].nbody && b < 32; b++)
            if (bodies & (1u << b)) p->body[p->nbody++] = e->snap[k].body[b];
        nb = p->nbody;
    }
    if (nb == 0 || e->nsnap == 0) return 0;
    const lindy_roi_request_t *q = &e->req;
    lindy_cam_window_t w = { q->x, q->y, q->w, q->h };
    if (lindy_cam_render_roi(cl->r, &w, 1e-6 * (double)e->t0_us, 1e-6 * (double)e->t1_us, cl->probe, e->nsnap,
                             (uint64_t)q->seq, cl->probe_px) != LINDY_CAM_OK)
        return -1;
    const lindy_cam_render_opts_t *o = lindy_cam_renderer_opts(cl->r);
    const double half = 0.5 * (o->level_bright + o->level_dark);
    for (int i = 0; i < q->w * q->h; i++)
        if ((double)cl->probe_px[i] < half) return 1;
    return 0;
}

/* The occluder's verdict on the frame of slot e: 1 covered. */
static int occluded(lindy_camlink_t *cl, exposure_t *e)
{
    if (!cl->occlude) return 0;
    lindy_camlink_view_t v = { &e->req, e->t0_us, e->t1_us, cl, (int)(e - cl->ex), e->nplant };
    return cl->occlude(cl->occlude_user, &v) == 1;
}

static int render_and_emit(lindy_camlink_t *cl, exposure_t *e, int64_t now)
{
    const lindy_roi_request_t *q = &e->req;
    lindy_cam_window_t w = { q->x, q->y, q->w, q->h };
    int rc = LINDY_CAM_OK;
    if (e->nsnap > 0 && occluded(cl, e)) {
        const double dark = lindy_cam_renderer_opts(cl->r)->level_dark;
        memset(cl->frame.pixels, (int)fmin(255.0, fmax(0.0, round(dark))), (size_t)q->w * (size_t)q->h);
        cl->st.occluded++;
    } else {
        rc = lindy_cam_render_roi(cl->r, &w, 1e-6 * (double)e->t0_us, 1e-6 * (double)e->t1_us, e->snap, e->nsnap,
                                  (uint64_t)q->seq, cl->frame.pixels);
    }
    e->used = 0;
    if (rc != LINDY_CAM_OK || e->nsnap == 0) return emit_frame(cl, q, now, LINDY_CAMLINK_RENDER);
    frame_head(cl, q, now, LINDY_CAMLINK_OK);
    cl->frame.exposure_start_us = e->t0_us;
    cl->frame.exposure_end_us = e->t1_us;
    size_t n = (size_t)q->w * (size_t)q->h;
    memset(cl->frame.pixels + n, 0, sizeof cl->frame.pixels - n);
    return emit_frame(cl, q, now, LINDY_CAMLINK_OK);
}

int lindy_camlink_tick(lindy_camlink_t *cl)
{
    int64_t now = lindy_camlink_now_us(cl);
    int ncap = -1, emitted = 0;
    for (int i = 0; i < LINDY_CAMLINK_PENDING; i++) {
        exposure_t *e = &cl->ex[i];
        if (!e->used || e->nsnap >= LINDY_CAM_MAX_SNAPS || now < e->next_snap_us || e->next_snap_us > e->last_snap_us)
            continue;
        if (ncap < 0) ncap = lindy_plant_capsules(cl->pl, cl->caps, LINDY_PLANT_MAX_CAPSULES);
        if (ncap > LINDY_CAM_MAX_BODIES) ncap = LINDY_CAM_MAX_BODIES;
        if (ncap >= 0) snapshot(cl, e, now, ncap);
    }
    /* Frames go out in request order when several are due at one tick. */
    for (;;) {
        exposure_t *due = NULL;
        for (int i = 0; i < LINDY_CAMLINK_PENDING; i++) {
            exposure_t *e = &cl->ex[i];
            if (e->used && now >= e->publish_us && (!due || e->req.seq < due->req.seq)) due = e;
        }
        if (!due) break;
        int rc = render_and_emit(cl, due, now);
        if (rc < 0) return rc;
        emitted++;
    }
    return emitted;
}
