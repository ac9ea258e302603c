/* Sub-pixel contour fit of one rod in a ROI (edge_fit.h). */
#include "edge_fit.h"

#include <math.h>
#include <stddef.h>
#include <string.h>


#define IRLS_SETTLED LINDY_R(1e-3) /* largest weight change that ends the reweighting */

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

/* One search line: level t is row[(x0 + step t) stride], at 1 px steps
 * outward from x0, inside the window for t in [t0, t1). */
typedef struct {
    const uint8_t *row;
    int x0, step;
    ptrdiff_t stride;
    int t0, t1;
} search_line_t;

/* The sub-pixel offset t of the largest dark -> bright rise on a search line
 * of m levels: a local maximum of the central difference g(t) that reaches
 * the (doubled) gradient floor, with g(t - 1), g(t + 1) non-negative and all
 * three inside the window; the first of equal maxima wins. 0 when none. */
static int profile_peak(const search_line_t *l, int m, int min_rise2, lindy_real_t *pos)
{
    const int lo = l->t0 + 2 > 2 ? l->t0 + 2 : 2, hi = l->t1 - 3 < m - 3 ? l->t1 - 3 : m - 3;
    if (lo > hi) return 0;
    /* p walks the levels from lo; every level it reads, lo - 2 .. hi + 2, is inside the window */
    const ptrdiff_t d = (ptrdiff_t)l->step * l->stride;
    const uint8_t *p = l->row + (ptrdiff_t)(l->x0 + l->step * lo) * l->stride;
    int best = -1, gbest = 0, bm = 0, bp = 0;
    int gm = (int)p[0] - (int)p[-2 * d], g0 = (int)p[d] - (int)p[-d];
    for (int t = lo; t <= hi; t++, p += d) {
        const int gp = (int)p[2 * d] - (int)p[0];
        if (g0 >= min_rise2 && g0 > gbest && gm >= 0 && gp >= 0 && g0 >= gm && g0 >= gp) {
            gbest = g0;
            best = t;
            bm = gm;
            bp = gp;
        }
        gm = g0;
        g0 = gp;
    }
    if (best < 0) return 0;
    const lindy_real_t gm_r = (lindy_real_t)bm, g0_r = (lindy_real_t)gbest, gp_r = (lindy_real_t)bp;
    const lindy_real_t den = gm_r - LINDY_R(2.0) * g0_r + gp_r;
    lindy_real_t delta = (den < LINDY_R(0.0)) ? LINDY_R(0.5) * (gm_r - gp_r) / den : LINDY_R(0.0);
    if (delta > LINDY_R(0.5)) delta = LINDY_R(0.5);
    if (delta < LINDY_R(-0.5)) delta = LINDY_R(-0.5);
    *pos = (lindy_real_t)best + delta;
    return 1;
}

/* The contours are searched along pixel rows (an edge nearer vertical) or
 * columns (nearer horizontal) rather than along the exact normal: the profile
 * is then the pixels themselves, with no interpolation to smooth or bias it,
 * and a straight edge crosses every row at one sub-pixel position. */
static void locate_points(const lindy_camera_t *cam, const lindy_roi_t *r, const lindy_real_t line[3],
                          const lindy_edge_opts_t *o, lindy_edge_side_t *s)
{
    const lindy_real_t a = line[0], b = line[1];
    const lindy_real_t c = line[2] + a * (lindy_real_t)r->x + b * (lindy_real_t)r->y; /* window coordinates */
    /* along_u: the search runs along u (rows), samples are taken over v. */
    const int along_u = (lindy_real_t)fabs(a) >= (lindy_real_t)fabs(b);
    const lindy_real_t na = along_u ? a : b, nb = along_u ? b : a; /* na: search axis, nb: sample axis */
    const int nsearch = along_u ? r->w : r->h, nsample = along_u ? r->h : r->w;
    const int step = na > LINDY_R(0.0) ? 1 : -1; /* outward along the search axis */
    const int stride_search = along_u ? 1 : r->w, stride_sample = along_u ? r->w : 1;
    const int m = 2 * o->range_px + 3;
    /* Twice the central difference, in integers: the floor is doubled to match. */
    const int min_rise2 = (int)ceil(LINDY_R(2.0) * o->min_gradient);
    /* Sample lines whose predicted crossing x(j) = x_0 + slope j lies inside the window. */
    const lindy_real_t x_0 = -c / na, slope = -nb / na, xmax = (lindy_real_t)(nsearch - 1);
    int first, last;
    s->npoints = 0;
    if ((lindy_real_t)fabs(slope) < LINDY_R(1e-9)) {
        if (!(x_0 >= LINDY_R(0.0) && x_0 <= xmax)) return;
        first = 0;
        last = nsample - 1;
    } else {
        lindy_real_t ja = (LINDY_R(0.0) - x_0) / slope, jb = (xmax - x_0) / slope;
        if (ja > jb) { const lindy_real_t t = ja; ja = jb; jb = t; }
        if (!(jb >= LINDY_R(0.0) && ja <= (lindy_real_t)(nsample - 1))) return;
        first = ja <= LINDY_R(0.0) ? 0 : (int)ceil(ja);
        last = jb >= (lindy_real_t)(nsample - 1) ? nsample - 1 : (int)floor(jb);
        if (last < first) return;
    }
    const int span = last - first + 1;
    const int k = span < o->max_points ? span : o->max_points;
    for (int i = 0; i < k; i++) {
        const int j = first + (int)(((long)(2 * i + 1) * span) / (2L * k));
        const lindy_real_t x = x_0 + slope * (lindy_real_t)j;
        /* x lies in [0, xmax], so truncation rounds it */
        const int x0 = (int)(x + LINDY_R(0.5)) - step * (o->range_px + 1);
        /* t in [t0, t1) stays inside the window: x0 + step t in [0, nsearch) */
        search_line_t l = { r->pixels + (size_t)j * (size_t)stride_sample, x0, step, stride_search,
                            step > 0 ? -x0 : x0 - nsearch + 1, step > 0 ? nsearch - x0 : x0 + 1 };
        if (l.t0 < 0) l.t0 = 0;
        if (l.t1 > m) l.t1 = m;
        lindy_real_t pos;
        if (!profile_peak(&l, m, min_rise2, &pos)) continue;
        const lindy_real_t xe = (lindy_real_t)x0 + (lindy_real_t)step * pos;
        lindy_real_t *uv = s->uv[s->npoints];
        uv[0] = (along_u ? xe : (lindy_real_t)j) + (lindy_real_t)r->x;
        uv[1] = (along_u ? (lindy_real_t)j : xe) + (lindy_real_t)r->y;
        lindy_camera_pixel_to_norm(cam, uv[0], uv[1], s->xy[s->npoints]);
        s->weight[s->npoints] = LINDY_R(1.0);
        s->npoints++;
    }
}

/* The weighted mean of the normalized points and the weight sum; 0 when no weight is left. */
static int weighted_mean(const lindy_edge_side_t *s, lindy_real_t *mx, lindy_real_t *my, lindy_real_t *sw)
{
    lindy_real_t x = LINDY_R(0.0), y = LINDY_R(0.0), w = LINDY_R(0.0);
    for (int i = 0; i < s->npoints; i++) {
        x += s->weight[i] * s->xy[i][0];
        y += s->weight[i] * s->xy[i][1];
        w += s->weight[i];
    }
    if (!(w > LINDY_R(0.0))) return 0;
    *mx = x / w;
    *my = y / w;
    *sw = w;
    return 1;
}

/* Weighted line fit through the normalized points (1.89): ^c n, and the
 * point distances in px (normalized distance times the focal length). The
 * null vector of the stacked homogeneous points [x y 1], once they are
 * centred on their weighted mean, has no third component (the centring
 * makes it orthogonal to the others) and its first two are the normal of the
 * smallest eigenvalue of the points' 2 x 2 weighted scatter: taken here in
 * closed form, then moved back to the uncentred line n . (x, y, 1) = 0. */
static int fit_line(const lindy_camera_t *cam, lindy_edge_side_t *s, lindy_real_t *dist_px)
{
    lindy_real_t mx, my, sw;
    if (!weighted_mean(s, &mx, &my, &sw)) return 0;
    lindy_real_t sxx = LINDY_R(0.0), sxy = LINDY_R(0.0), syy = LINDY_R(0.0);
    for (int i = 0; i < s->npoints; i++) {
        const lindy_real_t dx = s->xy[i][0] - mx, dy = s->xy[i][1] - my;
        sxx += s->weight[i] * dx * dx;
        sxy += s->weight[i] * dx * dy;
        syy += s->weight[i] * dy * dy;
    }
    const lindy_real_t h = LINDY_R(0.5) * (sxx - syy);
    const lindy_real_t lmin = LINDY_R(0.5) * (sxx + syy) - (lindy_real_t)sqrt(h * h + sxy * sxy);
    /* (S - lmin I) n = 0: either row gives n; the longer one is the one free of cancellation. */
    lindy_real_t a = sxy, b = lmin - sxx;
    const lindy_real_t a2 = lmin - syy, b2 = sxy;
    if (a2 * a2 + b2 * b2 > a * a + b * b) { a = a2; b = b2; }
    const lindy_real_t ab = (lindy_real_t)sqrt(a * a + b * b);
    if (!(ab > LINDY_R(0.0))) return 0;
    a /= ab;
    b /= ab;
    const lindy_real_t c = -(a * mx + b * my);
    const lindy_real_t f = LINDY_R(0.5) * (cam->p.fx + cam->p.fy);
    for (int i = 0; i < s->npoints; i++) dist_px[i] = (a * s->xy[i][0] + b * s->xy[i][1] + c) * f;
    const lindy_real_t nn = (lindy_real_t)sqrt(a * a + b * b + c * c);
    s->n[0] = a / nn;
    s->n[1] = b / nn;
    s->n[2] = c / nn;
    return 1;
}

/* The k-th smallest of t[0..n-1] (0-based), by Hoare selection in place:
 * every pass shrinks [lo, hi] by at least one, so at most n passes. */
static lindy_real_t select_kth(lindy_real_t *t, int n, int k)
{
    int lo = 0, hi = n - 1;
    for (int pass = 0; pass < n && lo < hi; pass++) {
        const lindy_real_t pivot = t[lo + (hi - lo) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (t[i] < pivot) i++;
            while (t[j] > pivot) j--;
            if (i <= j) {
                const lindy_real_t x = t[i];
                t[i] = t[j];
                t[j] = x;
                i++;
                j--;
            }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return t[k];
}

/* Median of v[0..n-1] (1 <= n <= LINDY_EDGE_MAX_POINTS), on a copy. */
static lindy_real_t median(const lindy_real_t *v, int n)
{
    lindy_real_t t[LINDY_EDGE_MAX_POINTS];
    memcpy(t, v, (size_t)n * sizeof *t);
    const lindy_real_t hi = select_kth(t, n, n / 2);
    if (n % 2) return hi;
    /* After selecting n/2, t[0 .. n/2-1] hold the lower half. */
    lindy_real_t lo = t[0];
    for (int i = 1; i < n / 2; i++)
        if (t[i] > lo) lo = t[i];
    return LINDY_R(0.5) * (lo + hi);
}

/* Tukey biweights from the distances d; returns the largest weight change. */
static lindy_real_t tukey_weights(const lindy_edge_opts_t *o, const lindy_real_t *d, lindy_edge_side_t *s)
{
    lindy_real_t change = LINDY_R(0.0);
    lindy_real_t ad[LINDY_EDGE_MAX_POINTS];
    for (int i = 0; i < s->npoints; i++) ad[i] = (lindy_real_t)fabs(d[i]);
    lindy_real_t scale = LINDY_R(1.4826) * median(ad, s->npoints);
    if (scale < o->min_scale_px) scale = o->min_scale_px;
    const lindy_real_t c = o->tukey_c * scale;
    for (int i = 0; i < s->npoints; i++) {
        const lindy_real_t u = ad[i] / c;
        const lindy_real_t w = (u < LINDY_R(1.0)) ? (LINDY_R(1.0) - u * u) : LINDY_R(0.0);
        const lindy_real_t dw = (lindy_real_t)fabs(w * w - s->weight[i]);
        if (dw > change) change = dw;
        s->weight[i] = w * w;
    }
    return change;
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
    const int passes = (o->robust == LINDY_EDGE_ROBUST_TUKEY) ? o->irls_passes : 0;
    if (!fit_line(cam, s, d)) return;
    /* Weights that no longer move (by less than IRLS_SETTLED) end the passes early. */
    for (int it = 0; it < passes; it++) {
        const int last = tukey_weights(o, d, s) < IRLS_SETTLED || it + 1 == passes;
        if (!fit_line(cam, s, d)) return;
        if (last) break;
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
