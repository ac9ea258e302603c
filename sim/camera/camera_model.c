/* Camera geometry of the emulated ROI camera: projection, its inverse, the
 * believed mounting pose and the analytic cylinder edges (thesis 1.97-1.99). */
#include "camera_model.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Newton steps of the radial inverse: from r = r_d the iteration converges
 * quadratically; 8 steps reach machine precision well past the sensor corner
 * of a mild lens, and a fixed count keeps the cost and the result fixed. */
#define LINDY_CAM_NEWTON_STEPS 8

static const double k_pi = 3.14159265358979323846;

void lindy_cam_to_camera(const lindy_camera_params_t *cam, const double p[3], double c[3])
{
    const double d[3] = { p[0] - cam->pos_m[0], p[1] - cam->pos_m[1], p[2] - cam->pos_m[2] };
    lindy_cam_dir_to_camera(cam, d, c);
}

void lindy_cam_dir_to_camera(const lindy_camera_params_t *cam, const double v[3], double c[3])
{
    /* R is row-major with the camera axes as its columns: c_j = sum_i R[i][j] v_i */
    const lindy_real_t *R = cam->rot;
    for (int j = 0; j < 3; j++) c[j] = R[j] * v[0] + R[3 + j] * v[1] + R[6 + j] * v[2];
}

double lindy_cam_distortion_factor(const lindy_camera_params_t *cam, double r2)
{
    return 1.0 + cam->k1 * r2 + cam->k2 * r2 * r2;
}

void lindy_cam_norm_to_pixel(const lindy_camera_params_t *cam, double x, double y, double uv[2])
{
    const double g = lindy_cam_distortion_factor(cam, x * x + y * y);
    uv[0] = cam->fx * x * g + cam->cx;
    uv[1] = cam->fy * y * g + cam->cy;
}

int lindy_cam_project(const lindy_camera_params_t *cam, const double p[3], double uv[2])
{
    double c[3];
    lindy_cam_to_camera(cam, p, c);
    if (!(c[2] > 0.0)) return -1;
    lindy_cam_norm_to_pixel(cam, c[0] / c[2], c[1] / c[2], uv);
    return 0;
}

int lindy_cam_undistort(const lindy_camera_params_t *cam, double xd, double yd, double xy[2])
{
    const double rd = sqrt(xd * xd + yd * yd);
    if (rd == 0.0) {
        xy[0] = xy[1] = 0.0;
        return 0;
    }
    double r = rd;
    for (int i = 0; i < LINDY_CAM_NEWTON_STEPS; i++) {
        const double r2 = r * r;
        const double g = r * lindy_cam_distortion_factor(cam, r2) - rd;
        const double dg = 1.0 + 3.0 * cam->k1 * r2 + 5.0 * cam->k2 * r2 * r2;
        if (!(dg > 0.0)) return -1; /* past the fold of the radial map */
        r -= g / dg;
    }
    if (!(r > 0.0) || fabs(r * lindy_cam_distortion_factor(cam, r * r) - rd) > 1e-9 * (1.0 + rd)) return -1;
    xy[0] = xd * (r / rd);
    xy[1] = yd * (r / rd);
    return 0;
}

int lindy_cam_pixel_to_norm(const lindy_camera_params_t *cam, double u, double v, double xy[2])
{
    return lindy_cam_undistort(cam, (u - cam->cx) / cam->fx, (v - cam->cy) / cam->fy, xy);
}

//---------------------------------- believed pose -----------------------------

/* splitmix64: a counter-based stream, so each draw depends only on the seed
 * and its index. */
static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t *s) { return (double)(splitmix64(s) >> 11) * (1.0 / 9007199254740992.0); }

/* Uniform direction on the unit sphere (Archimedes: z uniform in [-1, 1]). */
static void random_unit(uint64_t *s, double v[3])
{
    const double z = 2.0 * uniform01(s) - 1.0, phi = 2.0 * k_pi * uniform01(s);
    const double rho = sqrt(fmax(0.0, 1.0 - z * z));
    v[0] = rho * cos(phi);
    v[1] = rho * sin(phi);
    v[2] = z;
}

/* Rodrigues: rotation by angle about the unit axis k, row-major. */
static void axis_angle(const double k[3], double angle, double m[9])
{
    const double c = cos(angle), s = sin(angle), t = 1.0 - c;
    m[0] = t * k[0] * k[0] + c;        m[1] = t * k[0] * k[1] - s * k[2]; m[2] = t * k[0] * k[2] + s * k[1];
    m[3] = t * k[0] * k[1] + s * k[2]; m[4] = t * k[1] * k[1] + c;        m[5] = t * k[1] * k[2] - s * k[0];
    m[6] = t * k[0] * k[2] - s * k[1]; m[7] = t * k[1] * k[2] + s * k[0]; m[8] = t * k[2] * k[2] + c;
}

void lindy_cam_believed(const lindy_camera_params_t *truth, const lindy_cam_calib_err_t *err, uint64_t seed,
                        lindy_camera_params_t *believed)
{
    lindy_camera_params_t out = *truth;
    uint64_t s = seed ^ 0xCA11B8A7E5EEDull;
    double axis[3], dir[3], dr[9];
    random_unit(&s, axis);
    random_unit(&s, dir);
    axis_angle(axis, err->rot_deg * k_pi / 180.0, dr);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            double acc = 0.0;
            for (int l = 0; l < 3; l++) acc += dr[3 * i + l] * truth->rot[3 * l + j];
            out.rot[3 * i + j] = (lindy_real_t)acc;
        }
        out.pos_m[i] = (lindy_real_t)(truth->pos_m[i] + err->pos_m * dir[i]);
    }
    const double sf = uniform01(&s) < 0.5 ? -1.0 : 1.0, phi = 2.0 * k_pi * uniform01(&s);
    const double sk = uniform01(&s) < 0.5 ? -1.0 : 1.0;
    out.fx = (lindy_real_t)(truth->fx * (1.0 + sf * err->focal_frac));
    out.fy = (lindy_real_t)(truth->fy * (1.0 + sf * err->focal_frac));
    out.cx = (lindy_real_t)(truth->cx + err->center_px * cos(phi));
    out.cy = (lindy_real_t)(truth->cy + err->center_px * sin(phi));
    out.k1 = (lindy_real_t)(truth->k1 + sk * err->k1);
    *believed = out;
}

void lindy_cam_calib_err_describe(const lindy_cam_calib_err_t *err, char *buf, size_t n)
{
    snprintf(buf, n, "calib_rot_deg = %g, calib_pos_m = %g, calib_focal_frac = %g, calib_center_px = %g, calib_k1 = %g",
             err->rot_deg, err->pos_m, err->focal_frac, err->center_px, err->k1);
}

//---------------------------------- cylinder edges ----------------------------

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Plane normal n to the line a x + b y + c = 0 in normalized coordinates: the
 * point (x, y, 1) = c / c_z is on the plane iff n . (x, y, 1) = 0, and the
 * positive rescaling keeps the sign of n . c for points in front. */
static void plane_to_line(const double n[3], double l[3])
{
    const double s = 1.0 / sqrt(n[0] * n[0] + n[1] * n[1]);
    for (int i = 0; i < 3; i++) l[i] = n[i] * s;
}

int lindy_cam_cylinder_edges(const lindy_camera_params_t *cam, const double a[3], const double b[3], double r,
                             lindy_cam_edges_t *e)
{
    double pa[3], pb[3], x[3], n[3], xn[3];
    lindy_cam_to_camera(cam, a, pa);
    lindy_cam_to_camera(cam, b, pb);
    for (int i = 0; i < 3; i++) x[i] = pb[i] - pa[i];
    const double len = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    if (!(len > 0.0)) return -1;
    for (int i = 0; i < 3; i++) x[i] /= len;
    cross3(pa, x, n); /* n = P x x (1.84), |n| = d_x */
    const double dx = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(dx > r)) return -1;
    for (int i = 0; i < 3; i++) n[i] /= dx;
    cross3(x, n, xn);
    const double cphi = sqrt(dx * dx - r * r) / dx, sphi = r / dx;
    for (int i = 0; i < 3; i++) {
        e->x[i] = x[i];
        e->n_left[i] = -cphi * n[i] - sphi * xn[i]; /* thesis (1.97) */
        e->n_right[i] = cphi * n[i] - sphi * xn[i]; /* thesis (1.98) */
    }
    e->dist_m = dx;
    /* an interpretation plane normal to the optical axis has its edge at infinity */
    if (e->n_left[0] == 0.0 && e->n_left[1] == 0.0) return -1;
    if (e->n_right[0] == 0.0 && e->n_right[1] == 0.0) return -1;
    plane_to_line(e->n_left, e->line_left);
    plane_to_line(e->n_right, e->line_right);
    return 0;
}

void lindy_cam_pixel_line(const lindy_camera_params_t *cam, const double l[3], double cu, double cv, double shift,
                          double out[3])
{
    double xy0[2], p[2][2];
    lindy_cam_pixel_to_norm(cam, cu, cv, xy0);
    const double d = l[0] * xy0[0] + l[1] * xy0[1] + l[2];
    const double f[2] = { xy0[0] - d * l[0], xy0[1] - d * l[1] };
    for (int k = 0; k < 2; k++) {
        const double t = (k ? 1.0 : -1.0) * 0.02;
        lindy_cam_norm_to_pixel(cam, f[0] - t * l[1], f[1] + t * l[0], p[k]);
    }
    double a = -(p[1][1] - p[0][1]), b = p[1][0] - p[0][0];
    const double n = hypot(a, b);
    a /= n;
    b /= n;
    double q[2];
    lindy_cam_norm_to_pixel(cam, f[0] + 1e-3 * l[0], f[1] + 1e-3 * l[1], q);
    if (a * (q[0] - p[0][0]) + b * (q[1] - p[0][1]) < 0) { a = -a; b = -b; }
    out[0] = a;
    out[1] = b;
    out[2] = -(a * p[0][0] + b * p[0][1]) - shift;
}
