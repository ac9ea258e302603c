/* The calibration's measurements from a lindy-run log (calib_collect.h). */
#include "calib_collect.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "conf/conf_text.h"
#include "kin/fkm.h"
#include "lindy_vec.h"
#include "vision/edge_fit.h"
#include "vision/edge_kin.h"

#define NROD (2 * LINDY_MAX_LEGS)
#define MAX_FITS 48     /* fits kept per rod and hold */
#define AXIS_SAMPLES 64 /* samples along a rod's axis to find its stretch inside a window */
#define INSET_PX 3.0    /* samples closer than this to the window's border are not read */
#define MIN_SEEN_PX 12.0 /* a rod shorter than this in the window does not take part in the shift */
#define MIN_FIT_PX 40.0  /* ... and one shorter than this is not fitted */

void lindy_calib_collect_defaults(lindy_calib_collect_opts_t *o)
{
    o->search_px = 40;
    o->still_radps = 0.02;
    o->min_hold_s = 0.1;
    o->reach_m = 0.003;
    o->min_inliers = 8;
    o->max_frames = 256;
}

/* One rod as a window sees it: its predicted contours and the middle of its stretch inside. */
typedef struct {
    int leg, rod;
    double line[2][3]; /* predicted contours a u + b v + c = 0, (a, b) outward */
    double mid[2];     /* middle of the stretch inside the window, px */
    double len_px;     /* length of that stretch */
    double along;      /* where along the rod (0 at A, 1 at B) the stretch's middle is */
} rod_view_t;

typedef struct {
    const uint8_t *pix;
    int x, y, w, h;
} win_t;

typedef struct {
    lindy_edge_result_t res;
    double along;
    int inliers;
} rod_fit_t;

static rod_fit_t g_fits[NROD][MAX_FITS];
static int g_nfits[NROD];

/* Bilinear level at sensor pixel (u, v); the caller keeps it inside the window. */
static double level(const win_t *w, double u, double v)
{
    const double x = u - w->x, y = v - w->y;
    const int i = (int)floor(x), j = (int)floor(y);
    const double fx = x - i, fy = y - j;
    const uint8_t *p = w->pix + (long)j * w->w + i;
    return (1 - fy) * ((1 - fx) * p[0] + fx * p[1]) + fy * ((1 - fx) * p[w->w] + fx * p[w->w + 1]);
}

static int inside(const win_t *w, double u, double v, double inset)
{
    return u >= w->x + inset && v >= w->y + inset && u <= w->x + w->w - 1 - inset && v <= w->y + w->h - 1 - inset;
}

/* Mean gradient across the contour `line` moved by (du, dv), dark inside to bright outside, over its stretch
 * about mid; 0 when no sample is inside the window. */
static double contour_score(const win_t *w, const double line[3], const double mid[2], double len, double du, double dv)
{
    const double a = line[0], b = line[1], c = line[2] - (a * du + b * dv);
    const double s = a * mid[0] + b * mid[1] + c;
    const double p0[2] = { mid[0] - s * a, mid[1] - s * b }, t[2] = { -b, a };
    const double off = 1.5 + INSET_PX;
    double sum = 0;
    int n = 0;
    for (double k = -0.5 * len; k <= 0.5 * len; k += 4.0) {
        const double u = p0[0] + k * t[0], v = p0[1] + k * t[1];
        if (!inside(w, u - off, v - off, 0) || !inside(w, u + off, v + off, 0)) continue;
        if (!inside(w, u, v, INSET_PX)) continue;
        sum += level(w, u + 1.5 * a, v + 1.5 * b) - level(w, u - 1.5 * a, v - 1.5 * b);
        n++;
    }
    return n ? sum / n : 0.0;
}

static double window_score(const win_t *w, const rod_view_t *rv, int nrv, double du, double dv)
{
    double s = 0;
    for (int r = 0; r < nrv; r++)
        for (int sd = 0; sd < 2; sd++) s += contour_score(w, rv[r].line[sd], rv[r].mid, rv[r].len_px, du, dv);
    return s;
}

/* The rods of pose geo that image across window w through cam. */
static int rods_in_window(const lindy_camera_t *cam, const lindy_calib_pose_t *geo, const win_t *w, rod_view_t *rv)
{
    int n = 0;
    for (int j = 0; j + 1 < geo->nedge; j += 2) {
        const lindy_calib_edge_t *e = &geo->edge[j];
        double su = 0, sv = 0, sa = 0, first[2] = { 0, 0 }, last[2] = { 0, 0 };
        int cnt = 0;
        for (int i = 0; i <= AXIS_SAMPLES; i++) {
            const double f = (double)i / AXIS_SAMPLES;
            lindy_real_t q[3], uv[2];
            for (int k = 0; k < 3; k++) q[k] = e->a_o[k] + f * (e->b_o[k] - e->a_o[k]);
            if (lindy_camera_project(cam, q, uv) != LINDY_OK || !inside(w, uv[0], uv[1], INSET_PX)) continue;
            if (!cnt) first[0] = uv[0], first[1] = uv[1];
            last[0] = uv[0], last[1] = uv[1];
            su += uv[0], sv += uv[1], sa += f;
            cnt++;
        }
        if (cnt < 2) continue;
        const double len = hypot(last[0] - first[0], last[1] - first[1]);
        if (len < MIN_SEEN_PX) continue;
        rod_view_t *r = &rv[n];
        r->leg = e->leg;
        r->rod = e->rod;
        r->mid[0] = su / cnt;
        r->mid[1] = sv / cnt;
        r->len_px = len;
        r->along = sa / cnt;
        lindy_real_t xc[3], bc[3], nn[2][3];
        lindy_camera_dir_to_camera(cam, e->x_o, xc);
        lindy_camera_to_camera(cam, e->b_o, bc);
        if (lindy_edge_normals(xc, bc, e->radius_m, nn) != LINDY_OK) continue;
        int ok = 1;
        for (int sd = 0; sd < 2 && ok; sd++) {
            lindy_real_t line[3];
            ok = lindy_camera_plane_to_pixel_line(cam, nn[sd], r->mid[0], r->mid[1], 20, line) == LINDY_OK;
            for (int k = 0; k < 3; k++) r->line[sd][k] = line[k];
        }
        if (ok) n++;
    }
    return n;
}

/* The window's common shift: a 2 px grid over +-range, then 0.5 px steps about the best. */
static void coarse_shift(const win_t *w, const rod_view_t *rv, int nrv, int range, double shift[2])
{
    double best = -INFINITY, bu = 0, bv = 0;
    for (int du = -range; du <= range; du += 2)
        for (int dv = -range; dv <= range; dv += 2) {
            const double s = window_score(w, rv, nrv, du, dv);
            if (s > best) best = s, bu = du, bv = dv;
        }
    const double cu = bu, cv = bv;
    for (double du = cu - 2; du <= cu + 2; du += 0.5)
        for (double dv = cv - 2; dv <= cv + 2; dv += 0.5) {
            const double s = window_score(w, rv, nrv, du, dv);
            if (s > best) best = s, bu = du, bv = dv;
        }
    shift[0] = bu;
    shift[1] = bv;
}

/* Fits the rods of one window into g_fits; returns the rods fitted with both sides. */
static int fit_window(const lindy_camera_t *cam, const lindy_calib_pose_t *geo, const win_t *w, const lindy_calib_collect_opts_t *o,
                      lindy_calib_hold_t *h)
{
    rod_view_t rv[NROD];
    const int nrv = rods_in_window(cam, geo, w, rv);
    if (nrv == 0) return 0;
    double shift[2];
    coarse_shift(w, rv, nrv, o->search_px, shift);
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    const lindy_roi_t roi = { w->pix, w->x, w->y, w->w, w->h };
    int fitted = 0;
    for (int r = 0; r < nrv; r++) {
        if (rv[r].len_px < MIN_FIT_PX) continue;
        h->rods_tried++;
        /* this rod's own offset along its normal, about the window's shift */
        const double *nl = rv[r].line[0];
        double best = -INFINITY, bd = 0;
        for (double d = -3; d <= 3; d += 0.5) {
            const double du = shift[0] + d * nl[0], dv = shift[1] + d * nl[1];
            const double s = contour_score(w, rv[r].line[0], rv[r].mid, rv[r].len_px, du, dv) +
                             contour_score(w, rv[r].line[1], rv[r].mid, rv[r].len_px, du, dv);
            if (s > best) best = s, bd = d;
        }
        const double du = shift[0] + bd * nl[0], dv = shift[1] + bd * nl[1];
        lindy_real_t pred[2][3];
        for (int sd = 0; sd < 2; sd++) {
            pred[sd][0] = rv[r].line[sd][0];
            pred[sd][1] = rv[r].line[sd][1];
            pred[sd][2] = rv[r].line[sd][2] - (rv[r].line[sd][0] * du + rv[r].line[sd][1] * dv);
        }
        const int k = rv[r].leg * 2 + rv[r].rod;
        rod_fit_t *f = &g_fits[k][g_nfits[k] < MAX_FITS ? g_nfits[k] : MAX_FITS - 1];
        if (lindy_edge_fit(cam, &roi, (const lindy_real_t(*)[3])pred, &eo, &f->res) != LINDY_OK || !f->res.side[0].found ||
            !f->res.side[1].found || f->res.side[0].ninliers < o->min_inliers || f->res.side[1].ninliers < o->min_inliers) {
            h->rods_missed++;
            continue;
        }
        f->along = rv[r].along;
        f->inliers = f->res.side[0].ninliers + f->res.side[1].ninliers;
        if (g_nfits[k] < MAX_FITS) g_nfits[k]++;
        fitted++;
    }
    return fitted;
}

/* The two fits of rod k farthest apart along it (b = -1 when it has one, both -1 when none). */
static void pick_pair(int k, int *a, int *b)
{
    *a = *b = -1;
    double far = -1;
    for (int i = 0; i < g_nfits[k]; i++) {
        if (*a < 0 || g_fits[k][i].inliers > g_fits[k][*a].inliers) *a = i;
        for (int j = i + 1; j < g_nfits[k]; j++) {
            const double d = fabs(g_fits[k][i].along - g_fits[k][j].along);
            if (d > far) far = d, *a = i, *b = j;
        }
    }
    /* two windows on the same stretch add averaging but no lever: one is kept */
    if (*b >= 0 && far < 0.05) *b = -1;
}

/* Appends the hold's entries to the set from its rods' fits. */
static void add_entries(const lindy_calib_pose_t *geo, lindy_calib_set_t *set, lindy_calib_hold_t *h)
{
    int pick[NROD][2];
    for (int k = 0; k < NROD; k++) pick_pair(k, &pick[k][0], &pick[k][1]);
    for (int slot = 0; slot < 2; slot++) {
        h->entry[slot] = -1;
        if (set->npose >= LINDY_CALIB_MAX_POSES) return;
        lindy_calib_pose_t *ps = &set->pose[set->npose];
        *ps = *geo;
        int found = 0;
        for (int j = 0; j < ps->nedge; j++) {
            lindy_calib_edge_t *e = &ps->edge[j];
            const int k = e->leg * 2 + e->rod, i = pick[k][slot];
            e->found = 0;
            if (i < 0) continue;
            if (lindy_calib_edge_from_fit(e, &g_fits[k][i].res.side[e->side]) == LINDY_OK && e->found) found++;
        }
        if (!found) continue;
        h->entry[slot] = set->npose++;
        h->edges += found;
    }
}

/* Whether every drive is still in cycle k. */
static int still(const lindy_ctl_telemetry_t *t, double lim)
{
    for (int i = 0; i < 4; i++)
        if (!(fabs(t->qd[i]) < lim)) return 0;
    return 1;
}

static lindy_la_work_t g_work;

/* The pose of the encoders' mean over cycles [k0, k1), from guess. */
static int hold_pose(const lindy_replay_log_t *log, const lindy_model_t *m, long k0, long k1, const lindy_real_t guess[4],
                     lindy_real_t pose[4])
{
    lindy_real_t q[LINDY_NQ_MAX] = { 0 };
    for (long k = k0; k < k1; k++)
        for (int i = 0; i < m->nleg; i++) q[i] += (lindy_real_t)(log->tel[k].q[i] / (double)(k1 - k0));
    lindy_kin_t kin;
    lindy_fkm_info_t info;
    return lindy_fkm(m, q, guess, NULL, &kin, &g_work, pose, &info);
}

/* The frames of one hold fitted, and its entries added. */
static void collect_hold(const lindy_replay_log_t *log, const lindy_camera_t *cam, const lindy_model_t *m, long k0, long k1,
                         const lindy_calib_collect_opts_t *o, lindy_calib_set_t *set, lindy_calib_hold_t *h)
{
    lindy_calib_pose_t geo;
    memset(g_nfits, 0, sizeof g_nfits);
    if (lindy_calib_pose_geometry(m, h->pose, &geo) != LINDY_OK) return;
    const int64_t t0 = log->tel[k0].timestamp_us, t1 = log->tel[k1 - 1].timestamp_us;
    for (long k = k0; k < k1 && h->frames < o->max_frames; k++) {
        if (log->tel[k].roi_frame_seq <= 0) continue;
        const lindy_run_frame_t *f = lindy_replay_log_frame(log, log->tel[k].roi_frame_seq);
        if (!f || f->status != 0 || f->w < 16 || f->h < 16 || f->exposure_start_us < t0 || f->exposure_end_us > t1) continue;
        const win_t w = { log->pool + f->pix, f->x, f->y, f->w, f->h };
        h->frames++;
        if (fit_window(cam, &geo, &w, o, h) == 0) h->windows_empty++;
    }
    add_entries(&geo, set, h);
}

int lindy_calib_collect(const lindy_replay_log_t *log, const lindy_model_t *m, const lindy_camera_t *cam,
                        const lindy_real_t (*planned)[LINDY_NPOSE], int nplanned, const lindy_calib_collect_opts_t *o,
                        lindy_calib_set_t *set, lindy_calib_collect_t *out, char *err, size_t errsz)
{
    memset(out, 0, sizeof *out);
    set->npose = 0;
    if (nplanned < 1 || nplanned > LINDY_CALIB_PLAN_MAX_POSES)
        return lindy_cfg_fail(err, errsz, "%d planned poses: expected 1 .. %d", nplanned, LINDY_CALIB_PLAN_MAX_POSES);
    if (log->ntel < 2) return lindy_cfg_fail(err, errsz, "the run log has no telemetry");
    out->nplanned = nplanned;
    long span[LINDY_CALIB_PLAN_MAX_POSES][2];
    for (int i = 0; i < nplanned; i++) out->hold[i].entry[0] = out->hold[i].entry[1] = -1;
    const long need = (long)ceil(o->min_hold_s / LINDY_PERIOD_S);
    for (long k = 0; k < log->ntel;) {
        if (!still(&log->tel[k], o->still_radps)) {
            k++;
            continue;
        }
        long e = k;
        while (e < log->ntel && still(&log->tel[e], o->still_radps)) e++;
        if (e - k >= need) {
            /* the nearest planned pose is the FKM's start: the holds are at the planned poses or nowhere near */
            lindy_real_t pose[4];
            int best = -1;
            double bd = INFINITY;
            for (int i = 0; i < nplanned; i++) {
                if (hold_pose(log, m, k, e, planned[i], pose) != LINDY_OK) continue;
                lindy_real_t d[3];
                lindy_v3_sub(d, pose, planned[i]);
                if (lindy_v3_norm(d) < bd) bd = lindy_v3_norm(d), best = i;
            }
            if (best < 0) return lindy_cfg_fail(err, errsz, "the forward kinematics fails on the encoders held at t = %.3f s",
                                                1e-6 * (double)log->tel[k].timestamp_us);
            lindy_calib_hold_t *h = &out->hold[best];
            if (bd > o->reach_m) out->holds_unmatched++;
            else if (!h->reached || e - k > span[best][1] - span[best][0]) {
                h->reached = 1;
                span[best][0] = k;
                span[best][1] = e;
                (void)hold_pose(log, m, k, e, planned[best], h->pose);
                h->err_m = bd;
                h->t0_s = 1e-6 * (double)log->tel[k].timestamp_us;
                h->t1_s = 1e-6 * (double)log->tel[e - 1].timestamp_us;
            }
        }
        k = e;
    }
    for (int i = 0; i < nplanned; i++) {
        lindy_calib_hold_t *h = &out->hold[i];
        if (!h->reached) {
            out->unreached++;
            continue;
        }
        out->reached++;
        collect_hold(log, cam, m, span[i][0], span[i][1], o, set, h);
        out->frames += h->frames;
        out->windows_empty += h->windows_empty;
        out->rods_tried += h->rods_tried;
        out->rods_missed += h->rods_missed;
        out->edges += h->edges;
    }
    return 0;
}
