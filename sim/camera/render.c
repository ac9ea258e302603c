/* Rendering of the emulated ROI camera (render.h): analytic back-lit capsule
 * silhouettes, motion blur by sub-exposures, OpenCV optical blur, seeded
 * noise and the thesis edge jitter (3.2.3.3). */
#include "render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "camera_model.h"
#include "render_pixels.h"

#define GOLDEN 0x9E3779B97F4A7C15ull
#define MARGIN_MAX ((int)(3.0 * LINDY_CAM_MAX_SIGMA_PX + 1.0))
#define LINE_MAX (LINDY_CAM_ROI_MAX + 2 * MARGIN_MAX) /* longest row or column of an extended window */

struct lindy_cam_renderer {
    lindy_camera_params_t cam;
    lindy_cam_render_opts_t o;
    int margin; /* blur margin rendered around a window, px */
    /* unit rays (camera axes) and pixels per radian of view angle of every
     * pixel centre of the sensor and the margin around it, row stride tab_w */
    float *rx, *ry, *rz, *ppr;
    int tab_w, tab_h;
    /* the current extended window (the ROI plus the margin) */
    size_t ray0;                        /* ray table index of its first pixel */
    float *cov, *light, *img, *blurred; /* coverage of one sub-exposure, light over all, levels */
    double centre_ray[3];               /* its central ray */
    double cone_rad;                    /* half-angle of a cone about it holding all its rays */
};

/* One body of one sub-exposure in camera coordinates: the axis from w0
 * (relative to the optical centre) along d. */
typedef struct {
    double w0[3], d[3], side[3];
    double a, e, r;
    double lam;           /* true pixels across the edge per isotropic pixel, at the window */
    float ba, bb, inv2cs; /* box coverage of the edge's pixel-space normal (kbox) */
    int by_rows;        /* the edge is closer to vertical in the image */
    int index;
} cam_body_t;

/* min/max without the NaN rules of fmin/fmax, which GCC leaves to libm
 * calls; every value here is finite (validated input). */
static inline double mind(double a, double b) { return a < b ? a : b; }
static inline double maxd(double a, double b) { return a > b ? a : b; }
static inline double clampd(double x, double lo, double hi) { return mind(maxd(x, lo), hi); }
static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }

void lindy_cam_render_defaults(lindy_cam_render_opts_t *o)
{
    o->level_bright = 230.0;
    o->level_dark = 20.0;
    o->subexposures = 4;
    o->blur_sigma_px = 0.7;
    o->shot_e_per_level = 40.0;
    o->read_noise_levels = 1.0;
    o->image_px = 0.0;
    o->seed = 1;
}

//---------------------------------- random numbers ----------------------------

/* splitmix64 finalizer: a counter-based generator, so every draw is a pure
 * function of (seed, frame key, what it perturbs) and needs no state. */
static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t frame_base(const lindy_cam_renderer_t *r, uint64_t key, uint64_t stream)
{
    return mix64(mix64(r->o.seed + GOLDEN) ^ mix64(key * GOLDEN + stream));
}

/* Unit-variance Gaussian, Irwin-Hall approximation: the sum of four 16-bit
 * uniforms of one draw, centred and scaled (tails end at 3.46 sigma, enough
 * for sensor noise and far cheaper than Box-Muller). */
static float gauss_from(uint64_t h)
{
    const uint64_t s = (h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48);
    return (float)(((double)s - 131070.0) * (1.7320508075688772 / 65536.0));
}

//---------------------------------- setup -------------------------------------

static int opts_valid(const lindy_cam_render_opts_t *o)
{
    return isfinite(o->level_bright) && isfinite(o->level_dark) && o->subexposures >= 1 &&
           o->subexposures <= LINDY_CAM_MAX_SUBEXP && o->blur_sigma_px >= 0.0 &&
           o->blur_sigma_px <= LINDY_CAM_MAX_SIGMA_PX && o->shot_e_per_level >= 0.0 &&
           isfinite(o->shot_e_per_level) && o->read_noise_levels >= 0.0 && isfinite(o->read_noise_levels) &&
           o->image_px >= 0.0 && isfinite(o->image_px);
}

static int build_rays(lindy_cam_renderer_t *r);

lindy_cam_renderer_t *lindy_cam_renderer_create(const lindy_camera_params_t *cam, const lindy_cam_render_opts_t *o)
{
    if (!cam || !o || !opts_valid(o) || cam->width_px <= 0 || cam->height_px <= 0 || !(cam->fx > 0.0) ||
        !(cam->fy > 0.0))
        return NULL;
    lindy_cam_renderer_t *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->cam = *cam;
    r->o = *o;
    r->margin = o->blur_sigma_px > 0.0 ? (int)ceil(3.0 * o->blur_sigma_px) : 0;
    const size_t side = (size_t)(LINDY_CAM_ROI_MAX + 2 * r->margin), n = side * side;
    r->tab_w = cam->width_px + 2 * r->margin;
    r->tab_h = cam->height_px + 2 * r->margin;
    const size_t nt = (size_t)r->tab_w * (size_t)r->tab_h;
    r->rx = malloc(sizeof(float) * nt);
    r->ry = malloc(sizeof(float) * nt);
    r->rz = malloc(sizeof(float) * nt);
    r->ppr = malloc(sizeof(float) * nt);
    r->cov = malloc(sizeof(float) * n);
    r->light = malloc(sizeof(float) * n);
    r->img = malloc(sizeof(float) * n);
    r->blurred = malloc(sizeof(float) * n);
    if (!r->rx || !r->ry || !r->rz || !r->ppr || !r->cov || !r->light || !r->img ||
        !r->blurred || build_rays(r) != 0) {
        lindy_cam_renderer_destroy(r);
        return NULL;
    }
    return r;
}

void lindy_cam_renderer_destroy(lindy_cam_renderer_t *r)
{
    if (!r) return;
    free(r->rx);
    free(r->ry);
    free(r->rz);
    free(r->ppr);
    free(r->cov);
    free(r->light);
    free(r->img);
    free(r->blurred);
    free(r);
}

const lindy_cam_render_opts_t *lindy_cam_renderer_opts(const lindy_cam_renderer_t *r) { return &r->o; }

//---------------------------------- validation --------------------------------

static int window_valid(const lindy_cam_renderer_t *r, const lindy_cam_window_t *w)
{
    return w->w >= 1 && w->h >= 1 && w->w <= LINDY_CAM_ROI_MAX && w->h <= LINDY_CAM_ROI_MAX && w->x >= 0 &&
           w->y >= 0 && w->x <= r->cam.width_px - w->w && w->y <= r->cam.height_px - w->h;
}

static int body_finite(const lindy_cam_body_t *b)
{
    for (int i = 0; i < 3; i++)
        if (!isfinite(b->p0[i]) || !isfinite(b->p1[i])) return 0;
    return isfinite(b->radius) && b->radius > 0.0;
}

static int check_scene(double t0, double t1, const lindy_cam_snapshot_t *s, int nsnap)
{
    if (!s || nsnap < 1) return LINDY_CAM_ERR_ARG;
    if (nsnap > LINDY_CAM_MAX_SNAPS) return LINDY_CAM_ERR_CAPACITY;
    if (!isfinite(t0) || !isfinite(t1)) return LINDY_CAM_ERR_NONFINITE;
    if (t1 < t0) return LINDY_CAM_ERR_ARG;
    for (int k = 0; k < nsnap; k++) {
        if (s[k].nbody < 0) return LINDY_CAM_ERR_ARG;
        if (s[k].nbody > LINDY_CAM_MAX_BODIES) return LINDY_CAM_ERR_CAPACITY;
        if (s[k].nbody != s[0].nbody) return LINDY_CAM_ERR_ARG;
        if (!isfinite(s[k].t_s)) return LINDY_CAM_ERR_NONFINITE;
        if (k > 0 && s[k].t_s < s[k - 1].t_s) return LINDY_CAM_ERR_ARG;
        for (int b = 0; b < s[k].nbody; b++)
            if (!body_finite(&s[k].body[b])) return LINDY_CAM_ERR_NONFINITE;
    }
    return LINDY_CAM_OK;
}

//---------------------------------- rays --------------------------------------

/* Ray table index of pixel (i, j) of the current extended window. */
static size_t ray_at(const lindy_cam_renderer_t *r, int i, int j)
{
    return r->ray0 + (size_t)j * (size_t)r->tab_w + (size_t)i;
}

/* The cone about the central ray that holds the window: the widest ray is
 * on the border (the projection is monotonic), plus two pixels' angle for
 * the pixels' own extent. */
static void window_cone(lindy_cam_renderer_t *r, int w, int h)
{
    const size_t pc = ray_at(r, w / 2, h / 2);
    const double u[3] = { r->rx[pc], r->ry[pc], r->rz[pc] };
    double lo = 1.0;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i += (j == 0 || j == h - 1) ? 1 : (w > 1 ? w - 1 : 1)) {
            const size_t p = ray_at(r, i, j);
            lo = mind(lo, u[0] * r->rx[p] + u[1] * r->ry[p] + u[2] * r->rz[p]);
        }
    memcpy(r->centre_ray, u, sizeof u);
    r->cone_rad = acos(clampd(lo, -1.0, 1.0)) + 2.0 / r->ppr[pc];
}

/* The ray table, once at creation: every pixel centre undistorted (the
 * Newton inverse of camera_model.c) into a unit ray, with the pixels per
 * radian of view angle there: the geometric mean of the radial
 * f g'(r) (1 + r^2) and the tangential f g(r) sqrt(1 + r^2) scales,
 * g(r) = 1 + k1 r^2 + k2 r^4 the distortion factor. */
static int build_rays(lindy_cam_renderer_t *r)
{
    const lindy_camera_params_t *c = &r->cam;
    const double f = sqrt(c->fx * c->fy);
    for (int j = 0; j < r->tab_h; j++)
        for (int i = 0; i < r->tab_w; i++) {
            double xy[2];
            if (lindy_cam_pixel_to_norm(c, i - r->margin, j - r->margin, xy) != 0) return -1;
            const double r2 = xy[0] * xy[0] + xy[1] * xy[1], n = 1.0 / sqrt(1.0 + r2);
            const double g = lindy_cam_distortion_factor(c, r2), dg = 1.0 + 3.0 * c->k1 * r2 + 5.0 * c->k2 * r2 * r2;
            const size_t p = (size_t)j * (size_t)r->tab_w + (size_t)i;
            r->rx[p] = (float)(xy[0] * n);
            r->ry[p] = (float)(xy[1] * n);
            r->rz[p] = (float)n;
            r->ppr[p] = (float)(f * sqrt(dg * (1.0 + r2) * g * sqrt(1.0 + r2)));
        }
    return 0;
}

//---------------------------------- bodies ------------------------------------

/* Scene at time t: snapshots linearly interpolated, held outside their span. */
static void interp_body(const lindy_cam_snapshot_t *s, int nsnap, double t, int b, lindy_cam_body_t *out)
{
    int j = 0;
    while (j + 1 < nsnap && s[j + 1].t_s <= t) j++;
    if (j + 1 >= nsnap || t <= s[j].t_s) {
        *out = s[j].body[b];
        return;
    }
    const double span = s[j + 1].t_s - s[j].t_s, u = span > 0.0 ? (t - s[j].t_s) / span : 0.0;
    const lindy_cam_body_t *a = &s[j].body[b], *c = &s[j + 1].body[b];
    for (int i = 0; i < 3; i++) {
        out->p0[i] = a->p0[i] + u * (c->p0[i] - a->p0[i]);
        out->p1[i] = a->p1[i] + u * (c->p1[i] - a->p1[i]);
    }
    out->radius = a->radius + u * (c->radius - a->radius);
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double angle3(const double a[3], const double b[3])
{
    double c[3];
    cross3(a, b, c);
    return atan2(sqrt(dot3(c, c)), dot3(a, b));
}

/* Smallest angle between the ray u and the points of the segment q0-q1:
 * the segment's directions form a great-circle arc, nearest to u at the foot
 * of u on the arc's plane when that foot lies on the arc, else at an end. */
static double arc_angle(const double u[3], const double q0[3], const double q1[3])
{
    double n[3], f[3], c0[3], c1[3];
    const double ends = mind(angle3(u, q0), angle3(u, q1));
    cross3(q0, q1, n);
    const double nn = sqrt(dot3(n, n));
    if (!(nn > 0.0)) return ends;
    const double un = dot3(u, n) / nn;
    for (int i = 0; i < 3; i++) f[i] = u[i] - un * n[i] / nn;
    cross3(q0, f, c0);
    cross3(f, q1, c1);
    if (dot3(c0, n) >= 0.0 && dot3(c1, n) >= 0.0 && dot3(f, q0) + dot3(f, q1) > 0.0) return asin(mind(fabs(un), 1.0));
    return ends;
}

/* Whether a capsule may reach the window: its axis must come within the
 * capsule's angular radius asin(r / d), d the axis' nearest distance to the
 * lens, of the cone around the window's central ray that holds every ray of
 * the window. */
static int body_may_show(const lindy_cam_renderer_t *r, const double q0[3], const double q1[3], double rad)
{
    double d[3], near[3];
    for (int i = 0; i < 3; i++) d[i] = q1[i] - q0[i];
    const double dd = dot3(d, d), t = dd > 0.0 ? clampd(-dot3(q0, d) / dd, 0.0, 1.0) : 0.0;
    for (int i = 0; i < 3; i++) near[i] = q0[i] + t * d[i];
    const double dist = sqrt(dot3(near, near));
    if (dist <= rad) return 1;
    return arc_angle(r->centre_ray, q0, q1) - asin(rad / dist) <= r->cone_rad;
}

/* Camera coordinates to pixels; 0 when behind the lens. */
static int cam_pixel(const lindy_camera_params_t *c, const double q[3], double uv[2])
{
    if (!(q[2] > 0.0)) return 0;
    lindy_cam_norm_to_pixel(c, q[0] / q[2], q[1] / q[2], uv);
    return 1;
}

/* The edge's frame in pixels where the body is closest to the window's
 * central ray: the image normal (c, s) = sorted |components| of the axis'
 * image perpendicular, and the scale lam from ray_sd's isotropic pixels to
 * true pixels across the edge (the view angle per pixel differs radially
 * and tangentially), both from projecting the closest axis point moved
 * along the axis and along the common normal of axis and ray. */
static void edge_frame(const lindy_cam_renderer_t *r, size_t pc, cam_body_t *b)
{
    const double u[3] = { r->rx[pc], r->ry[pc], r->rz[pc] }, len = sqrt(b->a);
    double c = 1.0, s = 0.0, p[3], m[3], q1[3], q2[3], uv0[2], uv1[2], uv2[2];
    b->lam = 1.0;
    b->by_rows = 1;
    const double g = dot3(u, b->w0), bd = dot3(u, b->d);
    const double t = clampd((bd * g - b->e) / maxd(b->a - bd * bd, 1e-300), 0.0, 1.0);
    for (int i = 0; i < 3; i++) p[i] = b->w0[i] + t * b->d[i];
    cross3(u, b->d, m);
    const double mn = sqrt(dot3(m, m)), dist = sqrt(dot3(p, p)), eps = 0.01 * dist, del = 1e-4 * dist;
    for (int i = 0; i < 3; i++) {
        q1[i] = p[i] + eps * b->d[i] / len;
        q2[i] = p[i] + del * m[i] / mn;
    }
    if (len > 0.0 && mn > 1e-6 * len && dist > 0.0 && cam_pixel(&r->cam, p, uv0) && cam_pixel(&r->cam, q1, uv1) &&
        cam_pixel(&r->cam, q2, uv2)) {
        const double ex = uv1[0] - uv0[0], ey = uv1[1] - uv0[1], en = hypot(ex, ey);
        const double nx = -ey / en, ny = ex / en, across = fabs((uv2[0] - uv0[0]) * nx + (uv2[1] - uv0[1]) * ny);
        c = maxd(fabs(nx), fabs(ny));
        s = mind(fabs(nx), fabs(ny));
        b->by_rows = fabs(nx) >= fabs(ny);
        b->lam = across / (del * r->ppr[pc] / dist);
    }
    /* a normal along a pixel axis is the limit s -> 0 of the trapezoid; a
     * floor keeps its formula well conditioned and moves no 50 % point */
    s = maxd(s, 0.02);
    b->ba = (float)(0.5 * (c - s));
    b->bb = (float)(0.5 * (c + s));
    b->inv2cs = (float)(1.0 / (2.0 * c * s));
}

/* The bodies of one sub-exposure that may show, in camera coordinates. */
static int prepare_bodies(const lindy_cam_renderer_t *r, const lindy_cam_snapshot_t *s, int nsnap, double t, size_t pc,
                          cam_body_t *out)
{
    int n = 0;
    for (int b = 0; b < s[0].nbody; b++) {
        lindy_cam_body_t g;
        double q0[3], q1[3];
        interp_body(s, nsnap, t, b, &g);
        lindy_cam_to_camera(&r->cam, g.p0, q0);
        lindy_cam_to_camera(&r->cam, g.p1, q1);
        if (!body_may_show(r, q0, q1, g.radius)) continue;
        cam_body_t *cb = &out[n++];
        for (int i = 0; i < 3; i++) {
            cb->w0[i] = q0[i];
            cb->d[i] = q1[i] - q0[i];
        }
        cross3(cb->d, q0, cb->side); /* normal of the plane of the axis and the lens */
        cb->a = dot3(cb->d, cb->d);
        cb->e = dot3(cb->d, q0);
        cb->r = g.radius;
        cb->index = b;
        edge_frame(r, pc, cb);
    }
    return n;
}

//---------------------------------- silhouettes -------------------------------

static lindy_cam_kern_body_t kern_body(const cam_body_t *b)
{
    lindy_cam_kern_body_t k;
    for (int i = 0; i < 3; i++) {
        k.w0[i] = (float)b->w0[i];
        k.d[i] = (float)b->d[i];
        k.side[i] = (float)b->side[i];
    }
    k.a = (float)b->a;
    k.e = (float)b->e;
    k.r = (float)b->r;
    k.lam = (float)b->lam;
    k.ba = b->ba;
    k.bb = b->bb;
    k.inv2cs = b->inv2cs;
    return k;
}

/* Uniform draw in [-amp, amp] for one edge line of one body: per body and
 * sensor row (sensor column for an edge closer to horizontal, so that the
 * contour points an edge fit takes across the edge are perturbed
 * independently), per side of the axis. */
static float jitter(const lindy_cam_renderer_t *r, uint64_t base, const cam_body_t *b, int line, int side)
{
    const uint64_t slot = ((uint64_t)(int64_t)line * 64u + (uint64_t)b->index) * 2u + (uint64_t)!b->by_rows;
    const uint64_t key = slot * 2u + (uint64_t)side;
    const double u = (double)(mix64(base + key * GOLDEN) >> 11) * (1.0 / 9007199254740992.0);
    return (float)(r->o.image_px * (2.0 * u - 1.0));
}

/* Coverage of one body over the window, row by row. */
static void body_cover(lindy_cam_renderer_t *r, int w, int h, int x0, int y0, const cam_body_t *b, uint64_t base)
{
    float off[2][LINE_MAX];
    const lindy_cam_kern_body_t kb = kern_body(b);
    const int jit = r->o.image_px > 0.0;
    for (int s = 0; s < 2; s++)
        for (int i = 0; i < w; i++) off[s][i] = jit && !b->by_rows ? jitter(r, base, b, x0 + i, s) : 0.0f;
    for (int j = 0; j < h; j++) {
        if (jit && b->by_rows)
            for (int s = 0; s < 2; s++) {
                const float o = jitter(r, base, b, y0 + j, s);
                for (int i = 0; i < w; i++) off[s][i] = o;
            }
        const size_t q = ray_at(r, 0, j);
        float *cov = r->cov + (size_t)j * (size_t)w;
        lindy_cam_cover_pixels(r->rx + q, r->ry + q, r->rz + q, r->ppr + q, off[0], off[1], cov, w, &kb);
    }
}

/* Light reaching each pixel, averaged over the sub-exposures (motion blur). */
static void expose(lindy_cam_renderer_t *r, int w, int h, int x0, int y0, double t0, double t1,
                   const lindy_cam_snapshot_t *s, int nsnap, uint64_t key)
{
    const int n = w * h, ns = r->o.subexposures;
    const uint64_t jbase = frame_base(r, key, 2);
    cam_body_t bodies[LINDY_CAM_MAX_BODIES];
    for (int p = 0; p < n; p++) r->light[p] = 0.0f;
    for (int k = 0; k < ns; k++) {
        const double t = t0 + (t1 - t0) * (k + 0.5) / ns;
        const int nb = prepare_bodies(r, s, nsnap, t, ray_at(r, w / 2, h / 2), bodies);
        for (int p = 0; p < n; p++) r->cov[p] = 0.0f;
        for (int b = 0; b < nb; b++) {
            body_cover(r, w, h, x0, y0, &bodies[b], jbase);
        }
        for (int p = 0; p < n; p++) r->light[p] += 1.0f - r->cov[p];
    }
    const float dark = (float)r->o.level_dark, gain = (float)((r->o.level_bright - r->o.level_dark) / ns);
    for (int p = 0; p < n; p++) r->img[p] = dark + gain * r->light[p];
}

//---------------------------------- output ------------------------------------

/* Shot and read noise keyed by the sensor pixel, rounding and saturation. */
static void quantize(const lindy_cam_renderer_t *r, const float *src, int sw, int m, const lindy_cam_window_t *win,
                     uint64_t key, uint8_t *out, int stride)
{
    const int noisy = r->o.shot_e_per_level > 0.0 || r->o.read_noise_levels > 0.0;
    const float shot = r->o.shot_e_per_level > 0.0 ? (float)(1.0 / r->o.shot_e_per_level) : 0.0f;
    const float read2 = (float)(r->o.read_noise_levels * r->o.read_noise_levels);
    const uint64_t base = frame_base(r, key, 1);
    for (int j = 0; j < win->h; j++) {
        const float *row = src + (size_t)(j + m) * (size_t)sw + m;
        const uint64_t g0 = (uint64_t)(win->y + j) * (uint64_t)r->cam.width_px + (uint64_t)win->x;
        for (int i = 0; i < win->w; i++) {
            float v = row[i];
            if (noisy) v += sqrtf(maxf(v, 0.0f) * shot + read2) * gauss_from(mix64(base + (g0 + i) * GOLDEN));
            v = minf(maxf(v + 0.5f, 0.0f), 255.0f); /* round half up by truncation of a value >= 0 */
            out[(size_t)j * (size_t)stride + i] = (uint8_t)v;
        }
    }
}

static int render_window(lindy_cam_renderer_t *r, const lindy_cam_window_t *win, double t0, double t1,
                         const lindy_cam_snapshot_t *s, int nsnap, uint64_t key, uint8_t *out, int stride)
{
    const int m = r->margin, w = win->w + 2 * m, h = win->h + 2 * m;
    r->ray0 = (size_t)win->y * (size_t)r->tab_w + (size_t)win->x; /* the margin offsets cancel */
    window_cone(r, w, h);
    expose(r, w, h, win->x - m, win->y - m, t0, t1, s, nsnap, key);
    const float *src = r->img;
    if (r->o.blur_sigma_px > 0.0) {
        if (lindy_cam_blur_f32(r->img, r->blurred, w, h, r->o.blur_sigma_px) != 0) return LINDY_CAM_ERR_BLUR;
        src = r->blurred;
    }
    quantize(r, src, w, m, win, key, out, stride);
    return LINDY_CAM_OK;
}

int lindy_cam_render_roi(lindy_cam_renderer_t *r, const lindy_cam_window_t *win, double t0_s, double t1_s,
                         const lindy_cam_snapshot_t *snaps, int nsnap, uint64_t frame_key, uint8_t *out)
{
    if (!r || !win || !out) return LINDY_CAM_ERR_ARG;
    if (!window_valid(r, win)) return LINDY_CAM_ERR_WINDOW;
    const int st = check_scene(t0_s, t1_s, snaps, nsnap);
    if (st != LINDY_CAM_OK) return st;
    return render_window(r, win, t0_s, t1_s, snaps, nsnap, frame_key, out, win->w);
}

int lindy_cam_render_full(lindy_cam_renderer_t *r, double t0_s, double t1_s, const lindy_cam_snapshot_t *snaps,
                          int nsnap, uint64_t frame_key, uint8_t *out)
{
    if (!r || !out) return LINDY_CAM_ERR_ARG;
    const int st = check_scene(t0_s, t1_s, snaps, nsnap);
    if (st != LINDY_CAM_OK) return st;
    /* Tiles through the ROI buffers: each renders its own blur margin and the
     * noise and jitter are keyed by sensor pixel and row, so the seams do not show. */
    for (int y = 0; y < r->cam.height_px; y += LINDY_CAM_ROI_MAX)
        for (int x = 0; x < r->cam.width_px; x += LINDY_CAM_ROI_MAX) {
            lindy_cam_window_t t = { x, y, LINDY_CAM_ROI_MAX, LINDY_CAM_ROI_MAX };
            if (t.x + t.w > r->cam.width_px) t.w = r->cam.width_px - t.x;
            if (t.y + t.h > r->cam.height_px) t.h = r->cam.height_px - t.y;
            const int rc =
                render_window(r, &t, t0_s, t1_s, snaps, nsnap, frame_key, out + (size_t)y * (size_t)r->cam.width_px + x,
                              r->cam.width_px);
            if (rc != LINDY_CAM_OK) return rc;
        }
    return LINDY_CAM_OK;
}
