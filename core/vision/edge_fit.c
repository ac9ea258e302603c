/* Sub-pixel contour fit of one rod in a ROI (edge_fit.h). */
#include "edge_fit.h"

#include <math.h>
#include <string.h>

#include "la/qr_stream.h"

void lindy_edge_defaults(lindy_edge_opts_t *o)
{
    o->max_points = LINDY_EDGE_MAX_POINTS;
    o->range_px = 5;
    o->min_gradient = LINDY_R(20.0);
    o->min_points = 4;
    o->robust = LINDY_EDGE_ROBUST_TUKEY;
    o->tukey_c = LINDY_R(4.685);
    o->min_scale_px = LINDY_R(0.1);
    o->irls_passes = 3;
}

int lindy_edge_check_opts(const lindy_edge_opts_t *o)
{
    if (o == NULL) return LINDY_ERR_ARG;
    if (o->max_points < 1 || o->max_points > LINDY_EDGE_MAX_POINTS) return LINDY_ERR_ARG;
    if (o->range_px < 1 || o->range_px > LINDY_EDGE_MAX_RANGE_PX) return LINDY_ERR_ARG;
    if (!(o->min_gradient > LINDY_R(0.0)) || !isfinite(o->min_gradient)) return LINDY_ERR_ARG;
    if (o->min_points < 2 || o->min_points > o->max_points) return LINDY_ERR_ARG;
    if (o->robust != LINDY_EDGE_ROBUST_NONE && o->robust != LINDY_EDGE_ROBUST_TUKEY) return LINDY_ERR_ARG;
    if (!(o->tukey_c > LINDY_R(0.0)) || !isfinite(o->tukey_c)) return LINDY_ERR_ARG;
    if (!(o->min_scale_px > LINDY_R(0.0)) || !isfinite(o->min_scale_px)) return LINDY_ERR_ARG;
    if (o->irls_passes < 0 || o->irls_passes > LINDY_EDGE_MAX_IRLS) return LINDY_ERR_ARG;
    return LINDY_OK;
}

/* Bilinear level at window coordinates (u, v); -1 outside the pixel centres. */
static lindy_real_t sample(const lindy_roi_t *r, lindy_real_t u, lindy_real_t v)
{
    if (!(u >= LINDY_R(0.0) && v >= LINDY_R(0.0) && u <= (lindy_real_t)(r->w - 1) && v <= (lindy_real_t)(r->h - 1)))
        return LINDY_R(-1.0);
    int iu = (int)u, iv = (int)v;
    if (iu > r->w - 2) iu = r->w - 2;
    if (iv > r->h - 2) iv = r->h - 2;
    if (iu < 0) iu = 0;
    if (iv < 0) iv = 0;
    const lindy_real_t fu = u - (lindy_real_t)iu, fv = v - (lindy_real_t)iv;
    const uint8_t *p = r->pixels + (size_t)iv * (size_t)r->w + (size_t)iu;
    const int du = r->w > 1 ? 1 : 0, dv = r->h > 1 ? r->w : 0;
    const lindy_real_t a = p[0] + fu * (lindy_real_t)(p[du] - p[0]);
    const lindy_real_t b = p[dv] + fu * (lindy_real_t)(p[dv + du] - p[dv]);
    return a + fv * (b - a);
}

/* The part [t0, t1] of the line p0 + t d inside the window (Liang-Barsky). */
static int clip(const lindy_roi_t *r, const lindy_real_t p0[2], const lindy_real_t d[2], lindy_real_t *t0,
                lindy_real_t *t1)
{
    const lindy_real_t lo[2] = { LINDY_R(0.0), LINDY_R(0.0) };
    const lindy_real_t hi[2] = { (lindy_real_t)(r->w - 1), (lindy_real_t)(r->h - 1) };
    lindy_real_t a = LINDY_R(-1e30), b = LINDY_R(1e30);
    for (int k = 0; k < 2; k++) {
        if ((lindy_real_t)fabs(d[k]) < LINDY_R(1e-12)) {
            if (p0[k] < lo[k] || p0[k] > hi[k]) return 0;
            continue;
        }
        lindy_real_t ta = (lo[k] - p0[k]) / d[k], tb = (hi[k] - p0[k]) / d[k];
        if (ta > tb) { const lindy_real_t t = ta; ta = tb; tb = t; }
        if (ta > a) a = ta;
        if (tb < b) b = tb;
    }
    *t0 = a;
    *t1 = b;
    return b > a;
}

/* One contour point along the outward normal n from p (window coordinates):
 * the offset of the largest dark -> bright rise, sub-pixel; 0 when none. */
static int search_normal(const lindy_roi_t *r, const lindy_real_t p[2], const lindy_real_t n[2],
                         const lindy_edge_opts_t *o, lindy_real_t *offset)
{
    lindy_real_t lev[2 * LINDY_EDGE_MAX_RANGE_PX + 3];
    const int m = 2 * o->range_px + 3;
    for (int i = 0; i < m; i++) {
        const lindy_real_t s = (lindy_real_t)(i - o->range_px - 1);
        lev[i] = sample(r, p[0] + s * n[0], p[1] + s * n[1]);
    }
    /* Central differences g[i] at offset i - range - 1, for i = 1 .. m-2. */
    lindy_real_t g[2 * LINDY_EDGE_MAX_RANGE_PX + 3];
    for (int i = 0; i < m; i++) g[i] = LINDY_R(-1.0);
    for (int i = 1; i < m - 1; i++)
        if (lev[i - 1] >= LINDY_R(0.0) && lev[i + 1] >= LINDY_R(0.0)) g[i] = LINDY_R(0.5) * (lev[i + 1] - lev[i - 1]);
    int best = -1;
    lindy_real_t gbest = o->min_gradient;
    for (int i = 2; i < m - 2; i++)
        if (g[i] >= gbest && g[i - 1] >= LINDY_R(0.0) && g[i + 1] >= LINDY_R(0.0) && g[i] >= g[i - 1] && g[i] >= g[i + 1]) {
            gbest = g[i];
            best = i;
        }
    if (best < 0) return 0;
    const lindy_real_t gm = g[best - 1], g0 = g[best], gp = g[best + 1];
    const lindy_real_t den = gm - LINDY_R(2.0) * g0 + gp;
    lindy_real_t delta = (den < LINDY_R(0.0)) ? LINDY_R(0.5) * (gm - gp) / den : LINDY_R(0.0);
    if (delta > LINDY_R(0.5)) delta = LINDY_R(0.5);
    if (delta < LINDY_R(-0.5)) delta = LINDY_R(-0.5);
    *offset = (lindy_real_t)(best - o->range_px - 1) + delta;
    return 1;
}

static void locate_points(const lindy_camera_t *cam, const lindy_roi_t *r, const lindy_real_t line[3],
                          const lindy_edge_opts_t *o, lindy_edge_side_t *s)
{
    /* The predicted line in window coordinates: a u' + b v' + c' = 0. */
    const lindy_real_t a = line[0], b = line[1];
    const lindy_real_t c = line[2] + a * (lindy_real_t)r->x + b * (lindy_real_t)r->y;
    const lindy_real_t mid[2] = { LINDY_R(0.5) * (lindy_real_t)(r->w - 1), LINDY_R(0.5) * (lindy_real_t)(r->h - 1) };
    const lindy_real_t dist = a * mid[0] + b * mid[1] + c;
    const lindy_real_t p0[2] = { mid[0] - dist * a, mid[1] - dist * b };
    const lindy_real_t dir[2] = { -b, a }, nrm[2] = { a, b };
    lindy_real_t t0, t1;
    s->npoints = 0;
    if (!clip(r, p0, dir, &t0, &t1)) return;
    const lindy_real_t len = t1 - t0;
    int k = o->max_points;
    if ((lindy_real_t)k > len) k = (int)len;
    for (int i = 0; i < k; i++) {
        const lindy_real_t t = t0 + len * ((lindy_real_t)i + LINDY_R(0.5)) / (lindy_real_t)k;
        const lindy_real_t p[2] = { p0[0] + t * dir[0], p0[1] + t * dir[1] };
        lindy_real_t off;
        if (!search_normal(r, p, nrm, o, &off)) continue;
        lindy_real_t *uv = s->uv[s->npoints];
        uv[0] = p[0] + off * nrm[0] + (lindy_real_t)r->x;
        uv[1] = p[1] + off * nrm[1] + (lindy_real_t)r->y;
        lindy_camera_pixel_to_norm(cam, uv[0], uv[1], s->xy[s->npoints]);
        s->weight[s->npoints] = LINDY_R(1.0);
        s->npoints++;
    }
}

/* Weighted line fit through the normalized points (1.89): n, and the point
 * distances in px (normalized distance times the focal length). */
static int fit_line(const lindy_camera_t *cam, lindy_edge_side_t *s, lindy_real_t *dist_px)
{
    lindy_real_t mx = LINDY_R(0.0), my = LINDY_R(0.0), sw = LINDY_R(0.0);
    for (int i = 0; i < s->npoints; i++) {
        mx += s->weight[i] * s->xy[i][0];
        my += s->weight[i] * s->xy[i][1];
        sw += s->weight[i];
    }
    if (!(sw > LINDY_R(0.0))) return 0;
    mx /= sw;
    my /= sw;
    lindy_real_t spread = LINDY_R(0.0);
    for (int i = 0; i < s->npoints; i++)
        spread += s->weight[i] * ((lindy_real_t)fabs(s->xy[i][0] - mx) + (lindy_real_t)fabs(s->xy[i][1] - my));
    spread /= sw;
    if (!(spread > LINDY_R(0.0))) return 0;
    /* Centring and scaling make the homogeneous system well conditioned. */
    lindy_qrs_t q;
    (void)lindy_qrs_reset(&q, 3);
    for (int i = 0; i < s->npoints; i++) {
        if (!(s->weight[i] > LINDY_R(0.0))) continue;
        const lindy_real_t row[3] = { (s->xy[i][0] - mx) / spread, (s->xy[i][1] - my) / spread, LINDY_R(1.0) };
        lindy_qrs_add(&q, row, LINDY_R(0.0), (lindy_real_t)sqrt(s->weight[i]));
    }
    lindy_real_t h[3];
    if (lindy_qrs_null(&q, h) < LINDY_R(0.0)) return 0;
    /* Back to unscaled normalized coordinates: n . (x, y, 1) = 0. */
    lindy_real_t n[3] = { h[0] / spread, h[1] / spread, h[2] - (h[0] * mx + h[1] * my) / spread };
    const lindy_real_t ab = (lindy_real_t)sqrt(n[0] * n[0] + n[1] * n[1]);
    if (!(ab > LINDY_R(0.0))) return 0;
    const lindy_real_t f = LINDY_R(0.5) * (cam->p.fx + cam->p.fy);
    for (int i = 0; i < s->npoints; i++)
        dist_px[i] = (n[0] * s->xy[i][0] + n[1] * s->xy[i][1] + n[2]) / ab * f;
    const lindy_real_t nn = (lindy_real_t)sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++) s->n[k] = n[k] / nn;
    return 1;
}

/* Median of v[0..n-1] (n <= LINDY_EDGE_MAX_POINTS), by insertion sort of a copy. */
static lindy_real_t median(const lindy_real_t *v, int n)
{
    lindy_real_t t[LINDY_EDGE_MAX_POINTS];
    for (int i = 0; i < n; i++) {
        int j = i;
        while (j > 0 && t[j - 1] > v[i]) { t[j] = t[j - 1]; j--; }
        t[j] = v[i];
    }
    return (n % 2) ? t[n / 2] : LINDY_R(0.5) * (t[n / 2 - 1] + t[n / 2]);
}

static void tukey_weights(const lindy_edge_opts_t *o, const lindy_real_t *d, lindy_edge_side_t *s)
{
    lindy_real_t ad[LINDY_EDGE_MAX_POINTS];
    for (int i = 0; i < s->npoints; i++) ad[i] = (lindy_real_t)fabs(d[i]);
    lindy_real_t scale = LINDY_R(1.4826) * median(ad, s->npoints);
    if (scale < o->min_scale_px) scale = o->min_scale_px;
    const lindy_real_t c = o->tukey_c * scale;
    for (int i = 0; i < s->npoints; i++) {
        const lindy_real_t u = ad[i] / c;
        const lindy_real_t w = (u < LINDY_R(1.0)) ? (LINDY_R(1.0) - u * u) : LINDY_R(0.0);
        s->weight[i] = w * w;
    }
}

/* n . c < 0 on the rod side (1.99): test a point 1 px inward of the fit. */
static void orient(const lindy_camera_t *cam, const lindy_real_t out[2], lindy_edge_side_t *s)
{
    lindy_real_t su = LINDY_R(0.0), sv = LINDY_R(0.0), sw = LINDY_R(0.0);
    for (int i = 0; i < s->npoints; i++) {
        su += s->weight[i] * s->uv[i][0];
        sv += s->weight[i] * s->uv[i][1];
        sw += s->weight[i];
    }
    lindy_real_t xy[2];
    lindy_camera_pixel_to_norm(cam, su / sw - out[0], sv / sw - out[1], xy);
    if (s->n[0] * xy[0] + s->n[1] * xy[1] + s->n[2] > LINDY_R(0.0))
        for (int k = 0; k < 3; k++) s->n[k] = -s->n[k];
}

static void fit_side(const lindy_camera_t *cam, const lindy_roi_t *r, const lindy_real_t line[3],
                     const lindy_edge_opts_t *o, lindy_edge_side_t *s)
{
    memset(s, 0, sizeof *s);
    locate_points(cam, r, line, o, s);
    if (s->npoints < o->min_points) return;
    lindy_real_t d[LINDY_EDGE_MAX_POINTS];
    if (!fit_line(cam, s, d)) return;
    const int passes = (o->robust == LINDY_EDGE_ROBUST_TUKEY) ? o->irls_passes : 0;
    for (int it = 0; it < passes; it++) {
        tukey_weights(o, d, s);
        if (!fit_line(cam, s, d)) return;
    }
    lindy_real_t e2 = LINDY_R(0.0), sw = LINDY_R(0.0);
    s->ninliers = 0;
    for (int i = 0; i < s->npoints; i++) {
        if (!(s->weight[i] > LINDY_R(0.0))) continue;
        s->ninliers++;
        e2 += s->weight[i] * d[i] * d[i];
        sw += s->weight[i];
    }
    if (s->ninliers < o->min_points) return;
    s->rms_px = (lindy_real_t)sqrt(e2 / sw);
    orient(cam, line, s);
    s->found = 1;
}

int lindy_edge_fit(const lindy_camera_t *cam, const lindy_roi_t *roi, const lindy_real_t pred[2][3],
                   const lindy_edge_opts_t *o, lindy_edge_result_t *out)
{
    if (cam == NULL || roi == NULL || roi->pixels == NULL || pred == NULL || out == NULL) return LINDY_ERR_ARG;
    if (roi->w < 2 || roi->h < 2 || lindy_edge_check_opts(o) != LINDY_OK) return LINDY_ERR_ARG;
    for (int s = 0; s < 2; s++) {
        for (int k = 0; k < 3; k++)
            if (!isfinite(pred[s][k])) return LINDY_ERR_NONFINITE;
        const lindy_real_t ab = pred[s][0] * pred[s][0] + pred[s][1] * pred[s][1];
        if ((lindy_real_t)fabs(ab - LINDY_R(1.0)) > LINDY_R(2e-3)) return LINDY_ERR_ARG;
    }
    for (int s = 0; s < 2; s++) fit_side(cam, roi, pred[s], o, &out->side[s]);
    return LINDY_OK;
}
