/* lindy-replay's reader of a run log; see replay_log.h. */
#include "replay_log.h"

#include <errno.h>
#include <lcm/eventlog.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../run/run_canlog.h"
#include "../run/run_grow.h"
#include "../run/run_record.h"

/* The recorder's windows are the run's; a log is checked against the widest any run can have. */
#define SEQ_MAX (INT32_MAX - 1)
#define T_MAX_US ((int64_t)SEQ_MAX * 2000)
/* An LCM log event's framing: sync word, event number, time, channel and data lengths. */
#define EVENT_HEADER 28

static int fail(char *err, size_t errsz, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errsz, fmt, ap);
    va_end(ap);
    return -1;
}

typedef struct {
    long gt_cap, tel_cap, req_cap, frm_cap, pool_cap;
    lindy_roi_frame_t frame;
} caps_t;

/* One event's payload, decoded and checked, appended to its array. 0, or -1 with err. */
static int take(lindy_replay_log_t *l, caps_t *c, const lcm_eventlog_event_t *e, int sw, int sh, char *why, size_t whysz)
{
    const char *ch = e->channel;
    int n = -1;
    lindy_lcm_reject_t rej;
    if (!strcmp(ch, LINDY_LCM_CH_GROUND_TRUTH)) {
        if (e->datalen != LINDY_LCM_SIZE_GROUND_TRUTH) return fail(why, whysz, "%s of %d bytes, not %d", ch, e->datalen, LINDY_LCM_SIZE_GROUND_TRUTH);
        if (lindy_run_grow((void **)&l->gt, &c->gt_cap, l->ngt + 1, sizeof *l->gt)) return fail(why, whysz, "no memory");
        n = lindy_ground_truth_t_decode(e->data, 0, e->datalen, &l->gt[l->ngt]);
        rej = n == e->datalen ? lindy_run_check_truth(&l->gt[l->ngt], &lindy_run_four_axis, SEQ_MAX) : LINDY_LCM_REJ_DECODE;
        if (rej == LINDY_LCM_REJ_NONE) l->ngt++;
    } else if (!strcmp(ch, LINDY_LCM_CH_CTL_TELEMETRY)) {
        if (e->datalen != LINDY_LCM_SIZE_CTL_TELEMETRY)
            return fail(why, whysz, "%s of %d bytes, not %d (a log of another telemetry version?)", ch, e->datalen, LINDY_LCM_SIZE_CTL_TELEMETRY);
        if (lindy_run_grow((void **)&l->tel, &c->tel_cap, l->ntel + 1, sizeof *l->tel)) return fail(why, whysz, "no memory");
        n = lindy_ctl_telemetry_t_decode(e->data, 0, e->datalen, &l->tel[l->ntel]);
        rej = n == e->datalen ? lindy_run_check_telemetry(&l->tel[l->ntel], &lindy_run_four_axis, SEQ_MAX) : LINDY_LCM_REJ_DECODE;
        if (rej == LINDY_LCM_REJ_NONE) l->ntel++;
    } else if (!strcmp(ch, LINDY_LCM_CH_ROI_REQUEST)) {
        if (e->datalen != LINDY_LCM_SIZE_ROI_REQUEST) return fail(why, whysz, "%s of %d bytes, not %d", ch, e->datalen, LINDY_LCM_SIZE_ROI_REQUEST);
        if (lindy_run_grow((void **)&l->req, &c->req_cap, l->nreq + 1, sizeof *l->req)) return fail(why, whysz, "no memory");
        n = lindy_roi_request_t_decode(e->data, 0, e->datalen, &l->req[l->nreq]);
        rej = n == e->datalen ? lindy_run_check_roi_request(&l->req[l->nreq], SEQ_MAX, T_MAX_US, sw, sh) : LINDY_LCM_REJ_DECODE;
        if (rej == LINDY_LCM_REJ_NONE) l->nreq++;
    } else if (!strcmp(ch, LINDY_LCM_CH_ROI_FRAME)) {
        if (e->datalen != LINDY_LCM_SIZE_ROI_FRAME) return fail(why, whysz, "%s of %d bytes, not %d", ch, e->datalen, LINDY_LCM_SIZE_ROI_FRAME);
        lindy_roi_frame_t *f = &c->frame;
        n = lindy_roi_frame_t_decode(e->data, 0, e->datalen, f);
        rej = n == e->datalen ? lindy_run_check_roi_frame(f, SEQ_MAX, T_MAX_US, sw, sh) : LINDY_LCM_REJ_DECODE;
        if (rej == LINDY_LCM_REJ_NONE) {
            const long np = f->status == 0 ? (long)f->w * f->h : 0;
            if (lindy_run_grow((void **)&l->frm, &c->frm_cap, l->nfrm + 1, sizeof *l->frm) ||
                lindy_run_grow((void **)&l->pool, &c->pool_cap, l->npool + np, 1))
                return fail(why, whysz, "no memory");
            const lindy_run_frame_t k = { f->timestamp_us, f->seq, f->exposure_start_us, f->exposure_end_us, f->x, f->y,
                                          f->w, f->h, f->status, f->error_count, l->npool };
            if (np) memcpy(l->pool + l->npool, f->pixels, (size_t)np);
            l->npool += np;
            l->frm[l->nfrm++] = k;
        }
    } else if (!strcmp(ch, LINDY_LCM_CH_CAN_FRAME)) {
        /* the bus's record: nothing of the replay uses it, but it is checked like the rest */
        if (e->datalen != LINDY_LCM_SIZE_CAN_FRAME) return fail(why, whysz, "%s of %d bytes, not %d", ch, e->datalen, LINDY_LCM_SIZE_CAN_FRAME);
        lindy_canbus_frame_t m;
        n = lindy_canbus_frame_t_decode(e->data, 0, e->datalen, &m);
        rej = n == e->datalen ? lindy_run_check_can_frame(&m, l->ncan, T_MAX_US) : LINDY_LCM_REJ_DECODE;
        if (rej == LINDY_LCM_REJ_NONE) l->ncan++;
    } else {
        return fail(why, whysz, "unknown channel '%.60s'", ch);
    }
    if (rej == LINDY_LCM_REJ_DECODE) return fail(why, whysz, "%s does not decode (wrong fingerprint: another type or version)", ch);
    if (rej != LINDY_LCM_REJ_NONE) return fail(why, whysz, "%s refused by the recorder's check: %s", ch, lindy_lcm_reject_name(rej));
    return 0;
}

static int cmp_frm(const void *a, const void *b)
{
    const int64_t x = ((const lindy_run_frame_t *)a)->seq, y = ((const lindy_run_frame_t *)b)->seq;
    return (x > y) - (x < y);
}

/* Each stream in the order the recorder writes it: seqs rising, no seq twice. */
static int ordered(const lindy_replay_log_t *l, char *err, size_t errsz)
{
    for (long i = 1; i < l->ngt; i++)
        if (l->gt[i].seq <= l->gt[i - 1].seq) return fail(err, errsz, "ground truth seq %lld after %lld", (long long)l->gt[i].seq, (long long)l->gt[i - 1].seq);
    for (long i = 1; i < l->ntel; i++)
        if (l->tel[i].seq <= l->tel[i - 1].seq) return fail(err, errsz, "telemetry seq %lld after %lld", (long long)l->tel[i].seq, (long long)l->tel[i - 1].seq);
    for (long i = 1; i < l->nreq; i++)
        if (l->req[i].seq <= l->req[i - 1].seq) return fail(err, errsz, "ROI request seq %lld after %lld", (long long)l->req[i].seq, (long long)l->req[i - 1].seq);
    for (long i = 1; i < l->nfrm; i++)
        if (l->frm[i].seq == l->frm[i - 1].seq) return fail(err, errsz, "ROI frame seq %lld twice", (long long)l->frm[i].seq);
    return 0;
}

int lindy_replay_log_read(lindy_replay_log_t *l, const char *path, int sensor_w, int sensor_h, char *err, size_t errsz)
{
    memset(l, 0, sizeof *l);
    FILE *probe = fopen(path, "rb");
    if (!probe) return fail(err, errsz, "%s: %s", path, strerror(errno));
    if (fseek(probe, 0, SEEK_END) != 0) { fclose(probe); return fail(err, errsz, "%s: cannot seek", path); }
    const long size = ftell(probe);
    fclose(probe);
    if (size <= 0) return fail(err, errsz, "%s: empty", path);
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log) return fail(err, errsz, "%s: cannot open as an LCM log", path);
    static caps_t c;
    memset(&c, 0, sizeof c);
    char why[256];
    int rc = 0;
    int64_t t_prev = INT64_MIN;
    long at = 0;
    for (;;) {
        lcm_eventlog_event_t *e = lcm_eventlog_read_next_event(log);
        const long end = ftell(log->f);
        if (!e) {
            /* the reader returns NULL at the end and on an event cut short alike */
            if (at != size) rc = fail(err, errsz, "%s: event %ld at byte %ld: cut short or not an LCM event (file %ld bytes)", path, l->events, at, size);
            break;
        }
        if (end - at != EVENT_HEADER + e->channellen + e->datalen) {
            rc = fail(err, errsz, "%s: event %ld: %ld bytes of garbage before it at byte %ld", path, l->events,
                      end - at - (EVENT_HEADER + e->channellen + e->datalen), at);
        } else if (e->eventnum != l->events) {
            rc = fail(err, errsz, "%s: event %ld at byte %ld numbered %lld", path, l->events, at, (long long)e->eventnum);
        } else if (e->timestamp < t_prev) {
            rc = fail(err, errsz, "%s: event %ld at byte %ld: time %lld us before the last %lld us", path, l->events, at,
                      (long long)e->timestamp, (long long)t_prev);
        } else if (take(l, &c, e, sensor_w, sensor_h, why, sizeof why)) {
            rc = fail(err, errsz, "%s: event %ld at byte %ld: %s", path, l->events, at, why);
        }
        t_prev = e->timestamp;
        lcm_eventlog_free_event(e);
        if (rc) break;
        at = end;
        l->events++;
    }
    lcm_eventlog_destroy(log);
    if (rc) return rc;
    if (l->nfrm) qsort(l->frm, (size_t)l->nfrm, sizeof *l->frm, cmp_frm);
    if (ordered(l, why, sizeof why)) return fail(err, errsz, "%s: %s", path, why);
    return 0;
}

const lindy_run_frame_t *lindy_replay_log_frame(const lindy_replay_log_t *l, int64_t seq)
{
    long lo = 0, hi = l->nfrm - 1;
    while (lo <= hi) {
        const long mid = lo + (hi - lo) / 2;
        if (l->frm[mid].seq == seq) return &l->frm[mid];
        if (l->frm[mid].seq < seq) lo = mid + 1;
        else hi = mid - 1;
    }
    return NULL;
}

void lindy_replay_log_free(lindy_replay_log_t *l)
{
    free(l->gt);
    free(l->tel);
    free(l->req);
    free(l->frm);
    free(l->pool);
    memset(l, 0, sizeof *l);
}
