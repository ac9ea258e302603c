/* lindy-run's recording of the ROI requests and frames; see run_roi.h. */
#include "run_roi.h"

#include <stdlib.h>
#include <string.h>

#include "lindy_types.h"
#include "run_grow.h"

#define SIDE_MAX 128         /* roi_request_t.lcm: w, h 1..128 */
#define EXPOSURE_MAX_US 20000
#define STATUS_MIN (-6)      /* roi_frame_t.lcm: 0 image, -1 .. -6 refusals */
#define NPIX ((int)sizeof(((lindy_roi_frame_t *)0)->pixels))

#define CHECK(expr)                                                                                                    \
    do {                                                                                                               \
        const lindy_lcm_reject_t why_ = (expr);                                                                        \
        if (why_ != LINDY_LCM_REJ_NONE) return why_;                                                                   \
    } while (0)

static lindy_lcm_reject_t seq_in(int64_t seq, int64_t seq_max)
{
    return seq >= 1 && seq <= seq_max ? LINDY_LCM_REJ_NONE : LINDY_LCM_REJ_SEQ;
}

static int window_ok(int x, int y, int w, int h, int sw, int sh)
{
    return w >= 1 && w <= SIDE_MAX && h >= 1 && h <= SIDE_MAX && x >= 0 && y >= 0 && x + w <= sw && y + h <= sh;
}

lindy_lcm_reject_t lindy_run_check_roi_request(const lindy_roi_request_t *q, int64_t seq_max, int64_t t_max_us,
                                               int sensor_w, int sensor_h)
{
    CHECK(seq_in(q->seq, seq_max));
    /* sent by the controller's cycle, at its instant */
    if (q->timestamp_us < 0 || q->timestamp_us > t_max_us || q->timestamp_us % LINDY_PERIOD_US) return LINDY_LCM_REJ_TIMESTAMP;
    if (q->start_us < 0 || q->start_us > t_max_us) return LINDY_LCM_REJ_TIMESTAMP;
    if (!window_ok(q->x, q->y, q->w, q->h, sensor_w, sensor_h) || q->exposure_us < 1 || q->exposure_us > EXPOSURE_MAX_US)
        return LINDY_LCM_REJ_RANGE;
    return LINDY_LCM_REJ_NONE;
}

lindy_lcm_reject_t lindy_run_check_roi_frame(const lindy_roi_frame_t *f, int64_t seq_max, int64_t t_max_us, int sensor_w,
                                             int sensor_h)
{
    CHECK(seq_in(f->seq, seq_max));
    if (f->timestamp_us < 0 || f->timestamp_us > t_max_us) return LINDY_LCM_REJ_TIMESTAMP;
    if (f->status < STATUS_MIN || f->status > 0 || f->error_count < 0) return LINDY_LCM_REJ_RANGE;
    int used = 0;
    if (f->status == 0) {
        if (!window_ok(f->x, f->y, f->w, f->h, sensor_w, sensor_h)) return LINDY_LCM_REJ_RANGE;
        if (f->exposure_start_us < 0 || f->exposure_end_us - f->exposure_start_us < 1 ||
            f->exposure_end_us - f->exposure_start_us > EXPOSURE_MAX_US || f->exposure_end_us > f->timestamp_us)
            return LINDY_LCM_REJ_TIMESTAMP;
        used = f->w * f->h;
    } else if (f->exposure_start_us != 0 || f->exposure_end_us != 0) {
        return LINDY_LCM_REJ_RANGE; /* an error frame carries zero exposure times and zero pixels */
    }
    for (int i = used; i < NPIX; i++)
        if (f->pixels[i]) return LINDY_LCM_REJ_RANGE;
    return LINDY_LCM_REJ_NONE;
}

/* The seq a request is recorded under: its own, after a restart shifted past the first
 * controller's (the restarted one's first request sets the shift). */
static int64_t req_seq(const lindy_run_roi_t *r, int64_t seq)
{
    if (!r->restarted) return seq;
    return seq + (r->base_set ? r->base : r->newest);
}

/* A frame's: shifted once the restarted controller has asked for one; before, it answers a
 * request of the first controller (in flight when it stopped). */
static int64_t frm_seq(const lindy_run_roi_t *r, int64_t seq) { return r->restarted && r->base_set ? seq + r->base : seq; }

void lindy_run_roi_frame(const lindy_run_roi_t *r, long i, lindy_roi_frame_t *f)
{
    const lindy_run_frame_t *k = &r->frm[i];
    memset(f, 0, sizeof *f);
    f->timestamp_us = k->timestamp_us;
    f->seq = k->seq;
    f->exposure_start_us = k->exposure_start_us;
    f->exposure_end_us = k->exposure_end_us;
    f->x = k->x;
    f->y = k->y;
    f->w = k->w;
    f->h = k->h;
    f->status = k->status;
    f->error_count = k->error_count;
    if (k->status == 0) memcpy(f->pixels, r->pool + k->pix, (size_t)k->w * (size_t)k->h);
}

/* A seq taken before: the same bytes again are a duplicate, other bytes a conflict (both dropped). */
static lindy_lcm_reject_t taken(int32_t at, uint8_t *conflict, int same)
{
    if (at < 0 && !*conflict) return LINDY_LCM_REJ_NONE;
    if (at >= 0 && !*conflict && same) return LINDY_LCM_REJ_DUPLICATE;
    *conflict = 1;
    return LINDY_LCM_REJ_CONFLICT;
}

static lindy_lcm_reject_t req_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    lindy_run_roi_t *r = user;
    lindy_roi_request_t q = *(const lindy_roi_request_t *)msg;
    q.seq = req_seq(r, q.seq);
    CHECK(lindy_run_check_roi_request(&q, r->seq_max, r->t_max_us, r->sensor_w, r->sensor_h));
    const int32_t i = r->req_at[q.seq];
    return taken(i, &r->req_conflict[q.seq], i >= 0 && !memcmp(&r->req[i], &q, sizeof q));
}

static lindy_lcm_reject_t frm_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    lindy_run_roi_t *r = user;
    static lindy_roi_frame_t f, kept;
    f = *(const lindy_roi_frame_t *)msg;
    f.seq = frm_seq(r, f.seq);
    CHECK(lindy_run_check_roi_frame(&f, r->seq_max, r->t_max_us, r->sensor_w, r->sensor_h));
    const int32_t i = r->frm_at[f.seq];
    if (i >= 0) lindy_run_roi_frame(r, i, &kept);
    return taken(i, &r->frm_conflict[f.seq], i >= 0 && !memcmp(&kept, &f, sizeof f));
}

static void note_seq(lindy_run_roi_t *r, int64_t seq)
{
    if (seq > r->newest) r->newest = seq;
}

static void on_req(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_run_roi_t *r = user;
    lindy_roi_request_t q = *(const lindy_roi_request_t *)sub->dst;
    const int64_t raw = q.seq;
    q.seq = req_seq(r, raw);
    if (lindy_run_grow((void **)&r->req, &r->req_cap, r->nreq + 1, sizeof *r->req)) {
        r->no_memory++;
        return;
    }
    if (r->restarted && !r->base_set) {
        r->base = q.seq - raw;
        r->base_set = 1;
    }
    note_seq(r, q.seq);
    r->req_at[q.seq] = (int32_t)r->nreq;
    r->req[r->nreq++] = q;
}

static void on_frm(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_run_roi_t *r = user;
    const lindy_roi_frame_t *f = sub->dst;
    const long n = f->status == 0 ? (long)f->w * f->h : 0;
    if (lindy_run_grow((void **)&r->frm, &r->frm_cap, r->nfrm + 1, sizeof *r->frm) ||
        lindy_run_grow((void **)&r->pool, &r->pool_cap, r->npool + n, 1)) {
        r->no_memory++;
        return;
    }
    const int64_t seq = frm_seq(r, f->seq);
    note_seq(r, seq);
    lindy_run_frame_t k = { f->timestamp_us, seq, f->exposure_start_us, f->exposure_end_us, f->x, f->y, f->w, f->h,
                            f->status, f->error_count, r->npool };
    if (n) memcpy(r->pool + r->npool, f->pixels, (size_t)n);
    r->npool += n;
    r->frm_at[seq] = (int32_t)r->nfrm;
    r->frm[r->nfrm++] = k;
}

int lindy_run_roi_open(lindy_run_roi_t *r, lindy_lcm_link_t *link, int64_t seq_max, int64_t t_max_us, int sensor_w,
                       int sensor_h)
{
    memset(r, 0, sizeof *r);
    r->seq_max = seq_max;
    r->t_max_us = t_max_us;
    r->sensor_w = sensor_w;
    r->sensor_h = sensor_h;
    if (seq_max < 1 || seq_max >= INT32_MAX) return -1;
    const size_t n = (size_t)seq_max + 1;
    r->req_at = malloc(n * sizeof *r->req_at);
    r->frm_at = malloc(n * sizeof *r->frm_at);
    r->req_conflict = calloc(n, 1);
    r->frm_conflict = calloc(n, 1);
    if (!r->req_at || !r->frm_at || !r->req_conflict || !r->frm_conflict) return -1;
    memset(r->req_at, 0xff, n * sizeof *r->req_at);
    memset(r->frm_at, 0xff, n * sizeof *r->frm_at);
    if (lindy_lcm_subscribe_roi_request(link, &r->req_sub, NULL, &r->req_msg, on_req, r) ||
        lindy_lcm_set_check(&r->req_sub, req_check) ||
        lindy_lcm_subscribe_roi_frame(link, &r->frm_sub, NULL, &r->frm_msg, on_frm, r) ||
        lindy_lcm_set_check(&r->frm_sub, frm_check))
        return -1;
    return 0;
}

void lindy_run_roi_restart(lindy_run_roi_t *r)
{
    r->restarted = 1;
    r->base_set = 0;
}

void lindy_run_roi_free(lindy_run_roi_t *r)
{
    free(r->req);
    free(r->frm);
    free(r->pool);
    free(r->req_at);
    free(r->frm_at);
    free(r->req_conflict);
    free(r->frm_conflict);
    memset(r, 0, sizeof *r);
}

static int cmp_req(const void *a, const void *b)
{
    const lindy_roi_request_t *x = a, *y = b;
    if (x->timestamp_us != y->timestamp_us) return (x->timestamp_us > y->timestamp_us) - (x->timestamp_us < y->timestamp_us);
    return (x->seq > y->seq) - (x->seq < y->seq);
}

static int cmp_frm(const void *a, const void *b)
{
    const lindy_run_frame_t *x = a, *y = b;
    if (x->timestamp_us != y->timestamp_us) return (x->timestamp_us > y->timestamp_us) - (x->timestamp_us < y->timestamp_us);
    return (x->seq > y->seq) - (x->seq < y->seq);
}

void lindy_run_roi_finish(lindy_run_roi_t *r)
{
    long m = 0;
    for (long i = 0; i < r->nreq; i++) {
        if (r->req_conflict[r->req[i].seq]) r->req_conflicts++;
        else r->req[m++] = r->req[i];
    }
    r->nreq = m;
    m = 0;
    for (long i = 0; i < r->nfrm; i++) {
        if (r->frm_conflict[r->frm[i].seq]) r->frm_conflicts++;
        else r->frm[m++] = r->frm[i];
    }
    r->nfrm = m;
    if (r->nreq) qsort(r->req, (size_t)r->nreq, sizeof *r->req, cmp_req);
    if (r->nfrm) qsort(r->frm, (size_t)r->nfrm, sizeof *r->frm, cmp_frm);
}

static void sub_rejected(const lindy_lcm_sub_t *s, const char *channel, long conflicts, lindy_json_counts_t *c)
{
    for (int i = LINDY_LCM_REJ_NONE + 1; i < LINDY_LCM_REJ_COUNT; i++)
        lindy_json_counts_add(c, channel, lindy_lcm_reject_name(i),
                              (long long)s->stats.rejected[i] + (i == LINDY_LCM_REJ_CONFLICT ? conflicts : 0));
}

void lindy_run_roi_rejected(const lindy_run_roi_t *r, lindy_json_counts_t *c)
{
    sub_rejected(&r->req_sub, LINDY_LCM_CH_ROI_REQUEST, r->req_conflicts, c);
    sub_rejected(&r->frm_sub, LINDY_LCM_CH_ROI_FRAME, r->frm_conflicts, c);
}
