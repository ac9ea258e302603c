/* ROI prediction (thesis 3.48-3.49, 3.2.3.1); see roi_predict.h. */
#include "roi_predict.h"

#include <math.h>
#include <string.h>

#include "lindy_vec.h"
#include "vision/edge_kin.h"
#include "vision/rod.h"
#include "vision/observer.h"

#define NSEG 4 /* pieces a capsule is cut into before projection, for the lens's bending */

void lindy_roipred_defaults(lindy_roipred_opts_t *o)
{
    o->roi_w = o->roi_h = 48;
    o->margin_px = 2;
    o->end_margin_m = LINDY_R(0.02);
    o->clear_px = 3;
    o->arm_radius_m = LINDY_R(0.02);
    o->nacelle_radius_m = LINDY_R(0.02);
    o->nslide = 9;
    o->schedule = LINDY_ROIPRED_ALTERNATE;
}

void lindy_roipred_schedule(const lindy_roipred_opts_t *o, long visit, int last_rod, int *rod,
                            lindy_real_t *frac)
{
    const int last = last_rod == 1;
    if (o->schedule == LINDY_ROIPRED_FIXED) {
        *rod = last;
        *frac = LINDY_R(0.5);
        return;
    }
    *rod = 1 - last;
    *frac = (visit / 2) % 2 ? LINDY_R(0.0) : LINDY_R(1.0);
}

int lindy_roipred_check_opts(const lindy_roipred_opts_t *o, const lindy_camera_t *cam)
{
    if (!o || !cam) return LINDY_ERR_ARG;
    if (o->roi_w < 8 || o->roi_w > 128 || o->roi_h < 8 || o->roi_h > 128 || o->margin_px < 0) return LINDY_ERR_ARG;
    if (o->roi_w + 2 * o->margin_px > cam->p.width_px || o->roi_h + 2 * o->margin_px > cam->p.height_px)
        return LINDY_ERR_ARG;
    if (!(o->end_margin_m >= 0) || !(o->clear_px >= 0) || !(o->arm_radius_m >= 0) || !(o->nacelle_radius_m >= 0))
        return LINDY_ERR_ARG;
    if (!isfinite(o->end_margin_m) || !isfinite(o->clear_px) || !isfinite(o->arm_radius_m) ||
        !isfinite(o->nacelle_radius_m))
        return LINDY_ERR_ARG;
    if (o->nslide < 1 || o->nslide > LINDY_ROIPRED_MAX_SLIDE) return LINDY_ERR_ARG;
    if (o->schedule != LINDY_ROIPRED_FIXED && o->schedule != LINDY_ROIPRED_ALTERNATE) return LINDY_ERR_ARG;
    return LINDY_OK;
}

typedef struct {
    lindy_real_t x0, y0, x1, y1;
} rect_t;

/* Whether the 2-D segment p-q meets the rectangle (Liang-Barsky clipping). */
static int segment_meets_rect(const lindy_real_t p[2], const lindy_real_t q[2], const rect_t *r)
{
    const lindy_real_t dx = q[0] - p[0], dy = q[1] - p[1];
    const lindy_real_t pk[4] = { -dx, dx, -dy, dy };
    const lindy_real_t qk[4] = { p[0] - r->x0, r->x1 - p[0], p[1] - r->y0, r->y1 - p[1] };
    lindy_real_t t0 = 0, t1 = 1;
    for (int i = 0; i < 4; i++) {
        if (pk[i] == 0) {
            if (qk[i] < 0) return 0;
            continue;
        }
        const lindy_real_t t = qk[i] / pk[i];
        if (pk[i] < 0) {
            if (t > t1) return 0;
            if (t > t0) t0 = t;
        } else {
            if (t < t0) return 0;
            if (t < t1) t1 = t;
        }
    }
    return 1;
}

/* Whether the capsule p0-p1 of radius rad comes within clear px of the window. */
static int capsule_near(const lindy_camera_t *cam, const lindy_real_t p0[3], const lindy_real_t p1[3], lindy_real_t rad,
                        const rect_t *win, lindy_real_t clear)
{
    lindy_real_t prev[2] = { 0, 0 }, prev_r = 0;
    int have_prev = 0;
    for (int i = 0; i <= NSEG; i++) {
        const lindy_real_t t = (lindy_real_t)i / NSEG;
        lindy_real_t p[3], c[3], uv[2];
        for (int k = 0; k < 3; k++) p[k] = p0[k] + t * (p1[k] - p0[k]);
        lindy_camera_to_camera(cam, p, c);
        if (!(c[2] > 0) || lindy_camera_project(cam, p, uv) != LINDY_OK) {
            have_prev = 0;
            continue;
        }
        const lindy_real_t rpx = rad * cam->p.fx / c[2];
        if (have_prev) {
            const lindy_real_t grow = (rpx > prev_r ? rpx : prev_r) + clear;
            const rect_t r = { win->x0 - grow, win->y0 - grow, win->x1 + grow, win->y1 + grow };
            if (segment_meets_rect(prev, uv, &r)) return 1;
        }
        prev[0] = uv[0];
        prev[1] = uv[1];
        prev_r = rpx;
        have_prev = 1;
    }
    return 0;
}

/* Whether any body but rod (leg, rod) comes near the window. */
static int occluded(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o,
                    const lindy_kin_t *k, int leg, int rod, const rect_t *win)
{
    for (int l = 0; l < m->nleg; l++) {
        if (lindy_rod_count(m, l) == 0) {
            /* a leg without rods (the screw leg, an S-P-S leg) is one shaft of its rod radius from
             * its base to B; a piston's own shaft is what its window looks at */
            if (l == leg && m->p.leg[l].type == LINDY_LEG_SPS) continue;
            if (capsule_near(cam, k->ke[m->leg_ke[l][0]].a, k->b[l], m->p.leg[l].rod_radius_m, win, o->clear_px)) return 1;
            continue;
        }
        for (int r = 0; r < 2; r++) {
            if (l == leg && r == rod) continue;
            lindy_real_t a[3], b[3];
            lindy_rod_points(m, k, l, r, a, b);
            if (capsule_near(cam, a, b, m->p.leg[l].rod_radius_m, win, o->clear_px)) return 1;
        }
        const lindy_real_t *p = k->ke[m->leg_ke[l][0]].a, *e = k->ke[m->leg_ke[l][1]].a;
        if (capsule_near(cam, p, e, o->arm_radius_m, win, o->clear_px)) return 1;
        if (capsule_near(cam, k->b[l], k->b[(l + 1) % m->nleg], o->nacelle_radius_m, win, o->clear_px)) return 1;
    }
    return 0;
}

/* Tries one candidate d; LINDY_OK when it is inside the sensor and free. */
static int try_candidate(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o,
                         const lindy_kin_t *k, int leg, int rod, const lindy_real_t b[3], const lindy_real_t x[3],
                         lindy_real_t d, lindy_roipred_t *out)
{
    lindy_real_t c[3], uv[2];
    for (int i = 0; i < 3; i++) c[i] = b[i] - d * x[i]; /* thesis (3.49) */
    if (lindy_camera_project(cam, c, uv) != LINDY_OK) return LINDY_ERR_UNREACHABLE;
    const int wx = (int)lround((double)uv[0] - 0.5 * (o->roi_w - 1));
    const int wy = (int)lround((double)uv[1] - 0.5 * (o->roi_h - 1));
    if (wx < o->margin_px || wy < o->margin_px || wx + o->roi_w > cam->p.width_px - o->margin_px ||
        wy + o->roi_h > cam->p.height_px - o->margin_px)
        return LINDY_ERR_UNREACHABLE;
    const rect_t win = { (lindy_real_t)wx - LINDY_R(0.5), (lindy_real_t)wy - LINDY_R(0.5),
                         (lindy_real_t)(wx + o->roi_w) - LINDY_R(0.5), (lindy_real_t)(wy + o->roi_h) - LINDY_R(0.5) };
    if (occluded(m, cam, o, k, leg, rod, &win)) return LINDY_ERR_UNREACHABLE;
    lindy_real_t xc[3], bc[3];
    lindy_camera_dir_to_camera(cam, x, xc);
    lindy_camera_to_camera(cam, b, bc);
    int rc = lindy_edge_normals(xc, bc, m->p.leg[leg].rod_radius_m, out->n);
    if (rc != LINDY_OK) return rc;
    const lindy_real_t cu = (lindy_real_t)wx + LINDY_R(0.5) * (lindy_real_t)(o->roi_w - 1);
    const lindy_real_t cv = (lindy_real_t)wy + LINDY_R(0.5) * (lindy_real_t)(o->roi_h - 1);
    const lindy_real_t chord = (lindy_real_t)(o->roi_w > o->roi_h ? o->roi_w : o->roi_h);
    for (int s = 0; s < 2; s++) {
        rc = lindy_camera_plane_to_pixel_line(cam, out->n[s], cu, cv, chord, out->pred[s]);
        if (rc != LINDY_OK) return rc;
    }
    out->leg = leg;
    out->rod = rod;
    out->d_m = d;
    out->x = wx;
    out->y = wy;
    out->w = o->roi_w;
    out->h = o->roi_h;
    out->center_uv[0] = uv[0];
    out->center_uv[1] = uv[1];
    return LINDY_OK;
}

/* Free span of d on one rod: the window's half diagonal, in metres along the rod, off both ends. */
static int slide_span(const lindy_camera_t *cam, const lindy_roipred_opts_t *o, const lindy_real_t a[3],
                      const lindy_real_t b[3], const lindy_real_t x[3], lindy_real_t len, lindy_real_t *lo,
                      lindy_real_t *hi)
{
    lindy_real_t mid[3], mid2[3], u0[2], u1[2];
    const lindy_real_t h = LINDY_R(0.01);
    for (int i = 0; i < 3; i++) { mid[i] = LINDY_R(0.5) * (a[i] + b[i]); mid2[i] = mid[i] + h * x[i]; }
    if (lindy_camera_project(cam, mid, u0) != LINDY_OK || lindy_camera_project(cam, mid2, u1) != LINDY_OK)
        return LINDY_ERR_UNREACHABLE;
    const lindy_real_t du = u1[0] - u0[0], dv = u1[1] - u0[1];
    const lindy_real_t px_per_m = LINDY_SQRT(du * du + dv * dv) / h;
    if (!(px_per_m > 0)) return LINDY_ERR_UNREACHABLE;
    const lindy_real_t half = LINDY_R(0.5) * LINDY_SQRT((lindy_real_t)(o->roi_w * o->roi_w + o->roi_h * o->roi_h)) / px_per_m;
    *lo = o->end_margin_m + half;
    *hi = len - o->end_margin_m - half;
    return *hi >= *lo ? LINDY_OK : LINDY_ERR_UNREACHABLE;
}

/* The candidates along the free span of the segment a b (unit x, length len) of leg `leg`, the
 * point pref_frac of it first and then the nslide grid points nearest to it; LINDY_OK at the
 * first inside the sensor and free, LINDY_ERR_UNREACHABLE when none is, or another error. */
static int try_span(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o, const lindy_kin_t *k,
                    int leg, int rod, const lindy_real_t a[3], const lindy_real_t b[3], const lindy_real_t x[3],
                    lindy_real_t len, lindy_real_t pref_frac, lindy_roipred_t *out)
{
    lindy_real_t lo, hi;
    if (slide_span(cam, o, a, b, x, len, &lo, &hi) != LINDY_OK) return LINDY_ERR_UNREACHABLE;
    const lindy_real_t pref = lo + pref_frac * (hi - lo);
    const lindy_real_t step = o->nslide > 1 ? (hi - lo) / (lindy_real_t)(o->nslide - 1) : 0;
    for (int i = 0; i < 2 * o->nslide - 1; i++) {
        /* pref, pref + step, pref - step, ...: the nslide grid points nearest first */
        const int j = (i + 1) / 2;
        const lindy_real_t d = pref + (i % 2 ? 1 : -1) * (lindy_real_t)j * step;
        if (d < lo - LINDY_R(1e-9) || d > hi + LINDY_R(1e-9)) continue;
        out->tried++;
        const int rc = try_candidate(m, cam, o, k, leg, rod, b, x, d, out);
        if (rc != LINDY_ERR_UNREACHABLE) return rc;
    }
    return LINDY_ERR_UNREACHABLE;
}

int lindy_roi_predict(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o,
                      const lindy_real_t pose[LINDY_NPOSE], int leg, int pref_rod, lindy_real_t pref_frac,
                      lindy_kin_t *k, lindy_roipred_t *out)
{
    if (!m || !cam || !o || !pose || !k || !out || lindy_rod_count(m, leg) == 0 || (pref_rod != 0 && pref_rod != 1) ||
        !(pref_frac >= 0 && pref_frac <= 1))
        return LINDY_ERR_ARG;
    memset(out, 0, sizeof *out);
    int rc = lindy_kin_ikm(m, pose, k);
    if (rc != LINDY_OK) return rc;
    for (int ri = 0; ri < 2; ri++) {
        const int rod = ri ? 1 - pref_rod : pref_rod;
        lindy_real_t a[3], b[3], x[3];
        lindy_rod_points(m, k, leg, rod, a, b);
        for (int i = 0; i < 3; i++) x[i] = b[i] - a[i];
        const lindy_real_t len = lindy_v3_norm(x);
        if (!(len > 0)) return LINDY_ERR_SINGULAR;
        for (int i = 0; i < 3; i++) x[i] /= len;
        rc = try_span(m, cam, o, k, leg, rod, a, b, x, len, pref_frac, out);
        if (rc != LINDY_ERR_UNREACHABLE) return rc;
    }
    return LINDY_ERR_UNREACHABLE;
}

#if LINDY_WITH_FREE_ROTATION
int lindy_roi_predict_piston(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o,
                             const lindy_kin_t *k, int leg, lindy_roipred_t *out)
{
    if (!m || !cam || !o || !k || !out || leg < 0 || leg >= m->nleg || m->p.leg[leg].type != LINDY_LEG_SPS)
        return LINDY_ERR_ARG;
    memset(out, 0, sizeof *out);
    const lindy_ke_state_t *pi = &k->ke[m->leg_ke[leg][1]];
    lindy_real_t a[3];
    /* the piston's part out of the cylinder: from the cylinder's end to B, along x_a */
    for (int i = 0; i < 3; i++) a[i] = k->b[leg][i] - pi->d * pi->x[i];
    /* from the middle of the free span outward, as on a rod */
    return try_span(m, cam, o, k, leg, 0, a, k->b[leg], pi->x, pi->d, LINDY_R(0.5), out);
}
#endif

lindy_real_t lindy_roipred_side_error_px(const lindy_camera_t *cam, const lindy_roipred_t *pr,
                                         const lindy_edge_result_t *fit, int s)
{
    if (s < 0 || s > 1 || !fit->side[s].found) return LINDY_R(-1.0);
    const lindy_real_t cu = (lindy_real_t)pr->x + LINDY_R(0.5) * (lindy_real_t)(pr->w - 1);
    const lindy_real_t cv = (lindy_real_t)pr->y + LINDY_R(0.5) * (lindy_real_t)(pr->h - 1);
    lindy_real_t lf[3];
    if (lindy_camera_plane_to_pixel_line(cam, fit->side[s].n, cu, cv, (lindy_real_t)pr->w, lf) != LINDY_OK)
        return LINDY_R(-1.0);
    /* the fitted line's foot point from the centre, measured against the predicted line */
    const lindy_real_t d = lf[0] * cu + lf[1] * cv + lf[2];
    const lindy_real_t fu = cu - d * lf[0], fv = cv - d * lf[1];
    return (lindy_real_t)fabs(pr->pred[s][0] * fu + pr->pred[s][1] * fv + pr->pred[s][2]);
}

lindy_real_t lindy_roipred_width_error_px(const lindy_camera_t *cam, const lindy_roipred_t *pr,
                                          const lindy_edge_result_t *fit, int *worse)
{
    *worse = -1;
    if (!fit->side[0].found || !fit->side[1].found) return 0;
    const lindy_real_t cu = (lindy_real_t)pr->x + LINDY_R(0.5) * (lindy_real_t)(pr->w - 1);
    const lindy_real_t cv = (lindy_real_t)pr->y + LINDY_R(0.5) * (lindy_real_t)(pr->h - 1);
    lindy_real_t out[2], mag[2];
    for (int s = 0; s < 2; s++) {
        lindy_real_t lf[3];
        if (lindy_camera_plane_to_pixel_line(cam, fit->side[s].n, cu, cv, (lindy_real_t)pr->w, lf) != LINDY_OK) return 0;
        const lindy_real_t *p = pr->pred[s], *q = pr->pred[1 - s];
        const lindy_real_t d = lf[0] * cu + lf[1] * cv + lf[2];
        const lindy_real_t e = p[0] * (cu - d * lf[0]) + p[1] * (cv - d * lf[1]) + p[2];
        /* outward: the sign opposite to the other predicted line's side of this one */
        const lindy_real_t dq = q[0] * cu + q[1] * cv + q[2];
        const lindy_real_t other = p[0] * (cu - dq * q[0]) + p[1] * (cv - dq * q[1]) + p[2];
        out[s] = other > 0 ? -e : e;
        mag[s] = (lindy_real_t)fabs(e);
    }
    *worse = mag[0] >= mag[1] ? 0 : 1;
    return out[0] + out[1];
}

lindy_real_t lindy_roipred_error_px(const lindy_camera_t *cam, const lindy_roipred_t *pr,
                                    const lindy_edge_result_t *fit)
{
    lindy_real_t worst = LINDY_R(-1.0);
    for (int s = 0; s < 2; s++) {
        const lindy_real_t e = lindy_roipred_side_error_px(cam, pr, fit, s);
        if (e > worst) worst = e;
    }
    return worst;
}
