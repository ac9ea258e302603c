/* The firmware's camera model with a direct undistortion (camera.h). */
#include "camera.h"

#include <math.h>
#include <string.h>

#include "la/qr_stream.h"

static lindy_real_t dist_factor(const lindy_camera_params_t *p, lindy_real_t r2)
{
    return LINDY_R(1.0) + r2 * (p->k1 + r2 * p->k2);
}

/* d r_d / d r = 1 + 3 k1 r^2 + 5 k2 r^4 */
static lindy_real_t dist_slope(const lindy_camera_params_t *p, lindy_real_t r2)
{
    return LINDY_R(1.0) + r2 * (LINDY_R(3.0) * p->k1 + LINDY_R(5.0) * r2 * p->k2);
}

static int params_finite(const lindy_camera_params_t *p)
{
    const lindy_real_t v[] = { p->fx, p->fy, p->cx, p->cy, p->k1, p->k2, p->pos_m[0], p->pos_m[1], p->pos_m[2] };
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(v[i])) return 0;
    for (int i = 0; i < 9; i++)
        if (!isfinite(p->rot[i])) return 0;
    return 1;
}

/* Largest distorted radius on the sensor, in normalized units. */
static lindy_real_t corner_radius(const lindy_camera_params_t *p)
{
    const lindy_real_t du = (lindy_real_t)fmax(p->cx + LINDY_R(0.5), (lindy_real_t)p->width_px - LINDY_R(0.5) - p->cx);
    const lindy_real_t dv = (lindy_real_t)fmax(p->cy + LINDY_R(0.5), (lindy_real_t)p->height_px - LINDY_R(0.5) - p->cy);
    const lindy_real_t x = du / p->fx, y = dv / p->fy;
    return (lindy_real_t)sqrt(x * x + y * y);
}

/* Undistorted radius whose image is at rd, by bisection on the monotonic map
 * (init only; 60 halvings reach machine precision). -1 when not monotonic. */
static lindy_real_t undistorted_radius(const lindy_camera_params_t *p, lindy_real_t rd)
{
    lindy_real_t hi = rd;
    for (int i = 0; i < 60 && hi * dist_factor(p, hi * hi) < rd; i++) {
        if (!(dist_slope(p, hi * hi) > LINDY_R(0.0))) return LINDY_R(-1.0);
        hi *= LINDY_R(1.25);
    }
    if (hi * dist_factor(p, hi * hi) < rd) return LINDY_R(-1.0);
    lindy_real_t lo = LINDY_R(0.0);
    for (int i = 0; i < 60; i++) {
        const lindy_real_t mid = LINDY_R(0.5) * (lo + hi);
        if (mid * dist_factor(p, mid * mid) < rd) lo = mid; else hi = mid;
    }
    return LINDY_R(0.5) * (lo + hi);
}

static lindy_real_t undist_factor(const lindy_camera_t *cam, lindy_real_t rd2)
{
    lindy_real_t s = LINDY_R(0.0);
    for (int k = LINDY_CAMERA_UNDIST_TERMS - 1; k >= 0; k--) s = (s + cam->undist[k]) * rd2;
    return LINDY_R(1.0) + s;
}

int lindy_camera_init(lindy_camera_t *cam, const lindy_camera_params_t *p)
{
    if (cam == NULL || p == NULL) return LINDY_ERR_ARG;
    if (!params_finite(p)) return LINDY_ERR_NONFINITE;
    if (p->width_px < 1 || p->height_px < 1 || !(p->fx > LINDY_R(0.0)) || !(p->fy > LINDY_R(0.0))) return LINDY_ERR_ARG;
    memset(cam, 0, sizeof *cam);
    cam->p = *p;
    cam->inv_fx = LINDY_R(1.0) / p->fx;
    cam->inv_fy = LINDY_R(1.0) / p->fy;
    cam->rd_max = corner_radius(p);
    const lindy_real_t ru_max = undistorted_radius(p, cam->rd_max);
    if (!(ru_max > LINDY_R(0.0))) return LINDY_ERR_SINGULAR;
    for (int i = 0; i <= LINDY_CAMERA_FIT_SAMPLES; i++)
        if (!(dist_slope(p, ru_max * ru_max * (lindy_real_t)i / LINDY_CAMERA_FIT_SAMPLES) > LINDY_R(0.0)))
            return LINDY_ERR_SINGULAR;

    /* Fit r / r_d - 1 = sum_k p_k r_d^(2k), sampled uniformly in r; each row is
     * weighted by r_d times the slope of the map, so the fit minimises the
     * error as it shows in the image. */
    lindy_qrs_t q;
    (void)lindy_qrs_reset(&q, LINDY_CAMERA_UNDIST_TERMS);
    for (int i = 1; i <= LINDY_CAMERA_FIT_SAMPLES; i++) {
        const lindy_real_t r = ru_max * (lindy_real_t)i / LINDY_CAMERA_FIT_SAMPLES;
        const lindy_real_t rd = r * dist_factor(p, r * r), rd2 = rd * rd;
        lindy_real_t a[LINDY_CAMERA_UNDIST_TERMS], pw = rd2;
        for (int k = 0; k < LINDY_CAMERA_UNDIST_TERMS; k++) { a[k] = pw; pw *= rd2; }
        lindy_qrs_add(&q, a, r / rd - LINDY_R(1.0), rd * dist_slope(p, r * r));
    }
    if (lindy_qrs_solve(&q, LINDY_R(1e-12), cam->undist) != LINDY_OK) return LINDY_ERR_SINGULAR;

    /* Worst error, in pixels along the radius, on a grid twice as fine. */
    const lindy_real_t f = (lindy_real_t)fmax(p->fx, p->fy);
    lindy_real_t worst = LINDY_R(0.0);
    for (int i = 1; i <= 2 * LINDY_CAMERA_FIT_SAMPLES; i++) {
        const lindy_real_t r = ru_max * (lindy_real_t)i / (2 * LINDY_CAMERA_FIT_SAMPLES);
        const lindy_real_t rd = r * dist_factor(p, r * r);
        const lindy_real_t rf = rd * undist_factor(cam, rd * rd);
        /* An error in r shows in the image scaled by the local slope of the map. */
        const lindy_real_t e = (lindy_real_t)fabs(rf - r) * dist_slope(p, r * r) * f;
        if (e > worst) worst = e;
    }
    cam->undist_err_px = worst;
    return worst <= LINDY_CAMERA_UNDIST_TOL_PX ? LINDY_OK : LINDY_ERR_NOT_CONVERGED;
}

void lindy_camera_to_camera(const lindy_camera_t *cam, const lindy_real_t p[3], lindy_real_t c[3])
{
    const lindy_real_t d[3] = { p[0] - cam->p.pos_m[0], p[1] - cam->p.pos_m[1], p[2] - cam->p.pos_m[2] };
    lindy_camera_dir_to_camera(cam, d, c);
}

void lindy_camera_dir_to_camera(const lindy_camera_t *cam, const lindy_real_t v[3], lindy_real_t c[3])
{
    const lindy_real_t *R = cam->p.rot;
    for (int i = 0; i < 3; i++) c[i] = R[0 * 3 + i] * v[0] + R[1 * 3 + i] * v[1] + R[2 * 3 + i] * v[2];
}

void lindy_camera_norm_to_pixel(const lindy_camera_t *cam, lindy_real_t x, lindy_real_t y, lindy_real_t uv[2])
{
    const lindy_real_t s = dist_factor(&cam->p, x * x + y * y);
    uv[0] = cam->p.fx * x * s + cam->p.cx;
    uv[1] = cam->p.fy * y * s + cam->p.cy;
}

void lindy_camera_pixel_to_norm(const lindy_camera_t *cam, lindy_real_t u, lindy_real_t v, lindy_real_t xy[2])
{
    const lindy_real_t xd = (u - cam->p.cx) * cam->inv_fx, yd = (v - cam->p.cy) * cam->inv_fy;
    const lindy_real_t s = undist_factor(cam, xd * xd + yd * yd);
    xy[0] = xd * s;
    xy[1] = yd * s;
}

int lindy_camera_project(const lindy_camera_t *cam, const lindy_real_t p[3], lindy_real_t uv[2])
{
    lindy_real_t c[3];
    lindy_camera_to_camera(cam, p, c);
    if (!(c[2] > LINDY_R(0.0))) return LINDY_ERR_SINGULAR;
    lindy_camera_norm_to_pixel(cam, c[0] / c[2], c[1] / c[2], uv);
    return LINDY_OK;
}

int lindy_camera_plane_to_pixel_line(const lindy_camera_t *cam, const lindy_real_t n[3], lindy_real_t u0,
                                     lindy_real_t v0, lindy_real_t chord_px, lindy_real_t line[3])
{
    const lindy_real_t ab = (lindy_real_t)sqrt(n[0] * n[0] + n[1] * n[1]);
    if (!(ab > LINDY_REAL_EPS)) return LINDY_ERR_SINGULAR;
    const lindy_real_t na = n[0] / ab, nb = n[1] / ab, nc = n[2] / ab;
    lindy_real_t xy[2];
    lindy_camera_pixel_to_norm(cam, u0, v0, xy);
    const lindy_real_t d = na * xy[0] + nb * xy[1] + nc;
    const lindy_real_t f[2] = { xy[0] - d * na, xy[1] - d * nb };
    const lindy_real_t t = chord_px * cam->inv_fx;
    lindy_real_t p0[2], p1[2], pf[2], q[2];
    lindy_camera_norm_to_pixel(cam, f[0] + t * nb, f[1] - t * na, p0);
    lindy_camera_norm_to_pixel(cam, f[0] - t * nb, f[1] + t * na, p1);
    lindy_real_t a = -(p1[1] - p0[1]), b = p1[0] - p0[0];
    const lindy_real_t len = (lindy_real_t)sqrt(a * a + b * b);
    if (!(len > LINDY_REAL_EPS)) return LINDY_ERR_SINGULAR;
    a /= len;
    b /= len;
    /* The positive side of the plane, one pixel's worth off the line. */
    lindy_camera_norm_to_pixel(cam, f[0] + cam->inv_fx * na, f[1] + cam->inv_fx * nb, q);
    /* Through the image of f itself, along the chord: the tangent there. */
    lindy_camera_norm_to_pixel(cam, f[0], f[1], pf);
    const lindy_real_t mu = pf[0], mv = pf[1];
    if (a * (q[0] - mu) + b * (q[1] - mv) < LINDY_R(0.0)) {
        a = -a;
        b = -b;
    }
    line[0] = a;
    line[1] = b;
    line[2] = -(a * mu + b * mv);
    return LINDY_OK;
}
