/* Tests of the emulated camera (sim/camera/): the projection and its inverse,
 * the believed pose, the analytic cylinder edges (thesis 1.95, 1.99), and the
 * renderer: lines fitted to rendered rod edges against the analytic contour
 * projection (1.97-1.98), motion blur about the mid-exposure position, the
 * thesis image noise (3.2.3.3), determinism with a seed, and bad input. */
#define _GNU_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "camera/camera_model.h"
#include "camera/render.h"
#include "kin/kin.h"
#include "plant_geom.h"

#define ROI 48
#define EDGE_TOL_PX 0.05
#define HALF_SPAN 5 /* pixels each side of an edge summed by the area estimator */

static const lindy_camera_params_t *cam(void) { return &lindy_params_quattro.camera; }

typedef struct {
    double a[3], b[3], r;
} rod_t;

/* Statistics of the lines fitted to one ROI's two edges. */
typedef struct {
    int npts[2];
    double dev_px[2]; /* max |fitted - analytic| over the fitted span */
    double rms_px[2]; /* residual of the points about the fitted line */
} edge_fit_t;

static lindy_cam_snapshot_t g_snap[2];
static uint8_t g_img[ROI * ROI], g_img2[ROI * ROI];
static uint8_t g_full[1024 * 1024], g_clean[1024 * 1024];

//---------------------------------- scenes ------------------------------------

/* The eight rods of the real mechanism at home (plant_geom.h) and the arms. */
static int home_rods(rod_t rods[8], lindy_cam_snapshot_t *s)
{
    static lindy_plant_geom_t g;
    char err[256] = "";
    assert_int_equal(lindy_plant_geom_build(&g, &lindy_params_quattro, NULL, err, sizeof err), 0);
    int n = 0;
    s->t_s = 0.0;
    s->nbody = 0;
    for (int i = 0; i < g.nleg; i++) {
        double elbow[3];
        for (int j = 0; j < LINDY_PLANT_RODS; j++, n++) {
            memcpy(rods[n].a, g.rod[i][j].upper, sizeof rods[n].a);
            memcpy(rods[n].b, g.rod[i][j].lower, sizeof rods[n].b);
            rods[n].r = g.rod[i][j].radius;
            lindy_cam_body_t *b = &s->body[s->nbody++];
            memcpy(b->p0, rods[n].a, sizeof b->p0);
            memcpy(b->p1, rods[n].b, sizeof b->p1);
            b->radius = rods[n].r;
        }
        for (int c = 0; c < 3; c++) elbow[c] = 0.5 * (g.rod[i][0].upper[c] + g.rod[i][1].upper[c]);
        lindy_cam_body_t *arm = &s->body[s->nbody++];
        memcpy(arm->p0, g.base[i], sizeof arm->p0);
        memcpy(arm->p1, elbow, sizeof arm->p1);
        arm->radius = 0.02;
    }
    return n;
}

/* The rods of the core IKM at a pose: A = ke[lower].a, B = b[i], offset by
 * +-rod_spacing/2 along the motor axis. */
static int ikm_rods(const lindy_real_t pose[4], rod_t rods[8], lindy_cam_snapshot_t *s)
{
    static lindy_model_t m;
    static lindy_kin_t k;
    assert_int_equal(lindy_model_init(&m, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_kin_ikm(&m, pose, &k), LINDY_OK);
    int n = 0;
    s->t_s = 0.0;
    s->nbody = 0;
    for (int i = 0; i < m.nleg; i++) {
        const lindy_leg_params_t *lp = &m.p.leg[i];
        const lindy_real_t *a = k.ke[m.leg_ke[i][1]].a;
        for (int j = 0; j < 2; j++, n++) {
            const double off = (j ? 0.5 : -0.5) * lp->rod_spacing_m;
            for (int c = 0; c < 3; c++) {
                rods[n].a[c] = a[c] + off * lp->axis[c];
                rods[n].b[c] = k.b[i][c] + off * lp->axis[c];
            }
            rods[n].r = lp->rod_radius_m;
            lindy_cam_body_t *b = &s->body[s->nbody++];
            memcpy(b->p0, rods[n].a, sizeof b->p0);
            memcpy(b->p1, rods[n].b, sizeof b->p1);
            b->radius = rods[n].r;
        }
    }
    return n;
}

static lindy_cam_renderer_t *make_renderer(double sigma, double shot, double read, double image_px, uint64_t seed)
{
    lindy_cam_render_opts_t o;
    lindy_cam_render_defaults(&o);
    o.blur_sigma_px = sigma;
    o.shot_e_per_level = shot;
    o.read_noise_levels = read;
    o.image_px = image_px;
    o.seed = seed;
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(cam(), &o);
    assert_non_null(r);
    return r;
}

/* A ROI centred on the rod point at fraction f of A-B; 0 when off the sensor. */
static int roi_on_rod(const rod_t *rod, double f, lindy_cam_window_t *w)
{
    double p[3], uv[2];
    for (int c = 0; c < 3; c++) p[c] = rod->a[c] + f * (rod->b[c] - rod->a[c]);
    if (lindy_cam_project(cam(), p, uv) != 0) return 0;
    w->x = (int)lround(uv[0]) - ROI / 2;
    w->y = (int)lround(uv[1]) - ROI / 2;
    w->w = w->h = ROI;
    return w->x >= 0 && w->y >= 0 && w->x + ROI <= cam()->width_px && w->y + ROI <= cam()->height_px;
}

//---------------------------------- edge fitting ------------------------------

/* Sub-pixel edge along a pixel line (a row or a column, step apart) by the
 * area under the step: over the pixels a..b around the 50 % crossing between
 * i and i+1, the summed transmission is the distance of the edge from the
 * run's outer pixel border, exact for box coverage of a straight edge at the
 * line's centre. Returns 0 when the run leaves the ROI. */
static int line_edge(const uint8_t *px, int step, int n, int i, double lo, double hi, double *e)
{
    const int a = i - HALF_SPAN + 1, b = i + HALF_SPAN;
    if (a < 0 || b >= n) return 0;
    double sum = 0.0;
    for (int k = a; k <= b; k++) sum += (px[k * step] - lo) / (hi - lo);
    *e = px[i * step] > px[(i + 1) * step] ? (a - 0.5) + sum : (b + 0.5) - sum;
    return 1;
}

/* Total least squares line through points (normalized coordinates); returns
 * the analytic deviation at the span's ends and the residual rms, in px. */
static void fit_line(const double (*pt)[2], int n, const double line[3], double *dev, double *rms)
{
    double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
    for (int k = 0; k < n; k++) mx += pt[k][0] / n, my += pt[k][1] / n;
    for (int k = 0; k < n; k++) {
        const double dx = pt[k][0] - mx, dy = pt[k][1] - my;
        sxx += dx * dx, syy += dy * dy, sxy += dx * dy;
    }
    const double th = 0.5 * atan2(2 * sxy, sxx - syy), ux = cos(th), uy = sin(th);
    double tmin = INFINITY, tmax = -INFINITY, ss = 0;
    for (int k = 0; k < n; k++) {
        const double dx = pt[k][0] - mx, dy = pt[k][1] - my, t = dx * ux + dy * uy, q = -dx * uy + dy * ux;
        tmin = fmin(tmin, t), tmax = fmax(tmax, t), ss += q * q;
    }
    const double f = cam()->fx;
    *dev = 0.0;
    for (int s = 0; s < 2; s++) {
        const double t = s ? tmax : tmin, x = mx + t * ux, y = my + t * uy;
        *dev = fmax(*dev, fabs(line[0] * x + line[1] * y + line[2]) * f);
    }
    *rms = sqrt(ss / n) * f;
}

/* Edge points of a rendered ROI, each edge scanned along rows or columns,
 * whichever is closer to its normal (the run then spans at least 0.7 of its
 * length across the edge), kept within 1 px of the analytic edge and
 * undistorted; the fitted lines against the analytic ones. */
static void fit_edges(const uint8_t *img, const lindy_cam_window_t *w, const lindy_cam_edges_t *ed, edge_fit_t *out)
{
    static double pts[2 * ROI][2];
    const double lo = 20.0, hi = 230.0, mid = 0.5 * (lo + hi), f = cam()->fx;
    const double *lines[2] = { ed->line_left, ed->line_right };
    for (int s = 0; s < 2; s++) {
        const int by_rows = fabs(lines[s][0]) >= fabs(lines[s][1]);
        const int step = by_rows ? 1 : w->w, nline = by_rows ? w->h : w->w, len = by_rows ? w->w : w->h;
        int n = 0;
        for (int j = 0; j < nline; j++) {
            const uint8_t *px = img + (by_rows ? j * w->w : j);
            for (int i = 0; i + 1 < len; i++) {
                if ((px[i * step] > mid) == (px[(i + 1) * step] > mid)) continue;
                double e, xy[2];
                if (!line_edge(px, step, len, i, lo, hi, &e)) continue;
                const double u = w->x + (by_rows ? e : j), v = w->y + (by_rows ? j : e);
                assert_int_equal(lindy_cam_pixel_to_norm(cam(), u, v, xy), 0);
                const double d = (lines[s][0] * xy[0] + lines[s][1] * xy[1] + lines[s][2]) * f;
                if (fabs(d) < 1.0 && n < 2 * ROI) memcpy(pts[n++], xy, sizeof xy);
            }
        }
        out->npts[s] = n;
        out->dev_px[s] = out->rms_px[s] = INFINITY;
        if (n >= 3) fit_line((const double(*)[2])pts, n, lines[s], &out->dev_px[s], &out->rms_px[s]);
    }
}

//---------------------------------- camera model ------------------------------

static void test_projection_roundtrip(void **state)
{
    (void)state;
    for (int k = 0; k < 50; k++) {
        const double u = 3.0 + 20.3 * k, v = 1020.0 - 19.7 * k;
        double xy[2], uv[2];
        assert_int_equal(lindy_cam_pixel_to_norm(cam(), u, v, xy), 0);
        lindy_cam_norm_to_pixel(cam(), xy[0], xy[1], uv);
        assert_true(fabs(uv[0] - u) < 1e-9 && fabs(uv[1] - v) < 1e-9);
    }
    /* straight below the lens is the principal point; behind it does not project */
    const double below[3] = { 0.0, 0.0, -0.5 }, above[3] = { 0.0, 0.0, 0.1 };
    double uv[2];
    assert_int_equal(lindy_cam_project(cam(), below, uv), 0);
    assert_true(fabs(uv[0] - 511.5) < 1e-12 && fabs(uv[1] - 511.5) < 1e-12);
    assert_int_equal(lindy_cam_project(cam(), above, uv), -1);
}

/* The pixel line of a normalized line: both chord points of the line lie on it, it is
 * moved by exactly the shift, and its normal points to the side l is positive on. */
static void test_pixel_line(void **state)
{
    (void)state;
    const double l[3] = { 0.6, 0.8, -0.3 }, cu = 700.0, cv = 650.0;
    double out[3], moved[3];
    lindy_cam_pixel_line(cam(), l, cu, cv, 0.0, out);
    lindy_cam_pixel_line(cam(), l, cu, cv, 1.5, moved);
    assert_true(fabs(out[0] * out[0] + out[1] * out[1] - 1.0) < 1e-12);
    double xy0[2];
    assert_int_equal(lindy_cam_pixel_to_norm(cam(), cu, cv, xy0), 0);
    const double d = l[0] * xy0[0] + l[1] * xy0[1] + l[2];
    const double f[2] = { xy0[0] - d * l[0], xy0[1] - d * l[1] };
    for (int k = -1; k <= 1; k += 2) {
        double uv[2];
        lindy_cam_norm_to_pixel(cam(), f[0] - k * 0.02 * l[1], f[1] + k * 0.02 * l[0], uv);
        assert_true(fabs(out[0] * uv[0] + out[1] * uv[1] + out[2]) < 1e-9);
        assert_true(fabs(moved[0] * uv[0] + moved[1] * uv[1] + moved[2] + 1.5) < 1e-9);
    }
    double pos[2];
    lindy_cam_norm_to_pixel(cam(), f[0] + 0.01 * l[0], f[1] + 0.01 * l[1], pos);
    assert_true(out[0] * pos[0] + out[1] * pos[1] + out[2] > 0);
}

static void test_believed_pose(void **state)
{
    (void)state;
    lindy_camera_params_t b, b2;
    const lindy_cam_calib_err_t none = { 0 }, mount = { 1.0, 0.002, 0, 0, 0 };
    lindy_cam_believed(cam(), &none, 7, &b);
    assert_memory_equal(&b, cam(), sizeof b);
    lindy_cam_believed(cam(), &mount, 7, &b);
    lindy_cam_believed(cam(), &mount, 7, &b2);
    assert_memory_equal(&b, &b2, sizeof b);
    double tr = 0.0, dp = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) tr += b.rot[3 * i + j] * cam()->rot[3 * i + j]; /* trace(R'^T R) */
    for (int i = 0; i < 3; i++) dp += (b.pos_m[i] - cam()->pos_m[i]) * (b.pos_m[i] - cam()->pos_m[i]);
    assert_true(fabs(acos(0.5 * (tr - 1.0)) * 180.0 / M_PI - 1.0) < 1e-9);
    assert_true(fabs(sqrt(dp) - 0.002) < 1e-12);
    assert_true(b.fx == cam()->fx && b.fy == cam()->fy && b.cx == cam()->cx && b.cy == cam()->cy && b.k1 == cam()->k1);
    lindy_cam_believed(cam(), &mount, 8, &b2);
    assert_true(memcmp(&b, &b2, sizeof b) != 0);
    /* the intrinsics: the same mounting for the seed, then focal scaled by 1 +- 2 %, the principal point 5 px off,
     * k1 off by 0.01; both signs of the focal error over seeds */
    const lindy_cam_calib_err_t full = { 1.0, 0.002, 0.02, 5.0, 0.01 };
    int plus = 0, minus = 0;
    for (uint64_t sd = 1; sd <= 16; sd++) {
        lindy_cam_believed(cam(), &mount, sd, &b);
        lindy_cam_believed(cam(), &full, sd, &b2);
        assert_memory_equal(b.rot, b2.rot, sizeof b.rot);
        assert_memory_equal(b.pos_m, b2.pos_m, sizeof b.pos_m);
        const double sf = b2.fx / cam()->fx - 1.0;
        assert_true(fabs(fabs(sf) - 0.02) < 1e-12);
        assert_true(fabs(b2.fy / cam()->fy - 1.0 - sf) < 1e-12);
        assert_true(fabs(hypot(b2.cx - cam()->cx, b2.cy - cam()->cy) - 5.0) < 1e-9);
        assert_true(fabs(fabs(b2.k1 - cam()->k1) - 0.01) < 1e-12);
        assert_true(b2.k2 == cam()->k2 && b2.width_px == cam()->width_px && b2.height_px == cam()->height_px);
        plus += sf > 0;
        minus += sf < 0;
    }
    assert_true(plus > 0 && minus > 0);
    char text[256];
    lindy_cam_calib_err_describe(&full, text, sizeof text);
    assert_string_equal(text, "calib_rot_deg = 1, calib_pos_m = 0.002, calib_focal_frac = 0.02, calib_center_px = 5, calib_k1 = 0.01");
}

static void test_cylinder_edges(void **state)
{
    (void)state;
    rod_t rods[8];
    const int n = home_rods(rods, &g_snap[0]);
    for (int k = 0; k < n; k++) {
        lindy_cam_edges_t e;
        double pa[3], pb[3], ua[2], ub[2];
        assert_int_equal(lindy_cam_cylinder_edges(cam(), rods[k].a, rods[k].b, rods[k].r, &e), 0);
        lindy_cam_to_camera(cam(), rods[k].a, pa);
        lindy_cam_to_camera(cam(), rods[k].b, pb);
        for (int s = 0; s < 2; s++) {
            const double *nn = s ? e.n_right : e.n_left;
            assert_true(fabs(nn[0] * e.x[0] + nn[1] * e.x[1] + nn[2] * e.x[2]) < 1e-12); /* (1.95) */
            assert_true(fabs(nn[0] * pa[0] + nn[1] * pa[1] + nn[2] * pa[2] + rods[k].r) < 1e-12); /* (1.99) */
            assert_true(fabs(nn[0] * pb[0] + nn[1] * pb[1] + nn[2] * pb[2] + rods[k].r) < 1e-12);
        }
        /* "left" is on the left hand walking from A to B in the displayed image */
        lindy_cam_project(cam(), rods[k].a, ua);
        lindy_cam_project(cam(), rods[k].b, ub);
        const double du = ub[0] - ua[0], dv = ub[1] - ua[1];
        assert_true(du * e.line_left[1] - dv * e.line_left[0] < 0.0);
        assert_true(du * e.line_right[1] - dv * e.line_right[0] > 0.0);
    }
}

//---------------------------------- rendering ---------------------------------

/* Renders ROIs along every rod and checks both fitted edges; returns the
 * worst deviation and counts the ROIs checked. */
static double check_rods(lindy_cam_renderer_t *r, const rod_t *rods, int n, int *checked)
{
    static const double fracs[3] = { 0.35, 0.55, 0.75 };
    double worst = 0.0;
    for (int k = 0; k < n; k++)
        for (int q = 0; q < 3; q++) {
            lindy_cam_window_t w;
            lindy_cam_edges_t e;
            edge_fit_t fit;
            if (!roi_on_rod(&rods[k], fracs[q], &w)) continue;
            assert_int_equal(lindy_cam_render_roi(r, &w, 0.0, 5e-4, g_snap, 1, 1, g_img), LINDY_CAM_OK);
            assert_int_equal(lindy_cam_cylinder_edges(cam(), rods[k].a, rods[k].b, rods[k].r, &e), 0);
            fit_edges(g_img, &w, &e, &fit);
            for (int s = 0; s < 2; s++) {
                if (fit.npts[s] < 20) fail_msg("rod %d at %.2f: %d points on edge %d", k, fracs[q], fit.npts[s], s);
                if (!(fit.dev_px[s] <= EDGE_TOL_PX))
                    fail_msg("rod %d at %.2f edge %d: %.4f px from the analytic contour", k, fracs[q], s,
                             fit.dev_px[s]);
                worst = fmax(worst, fit.dev_px[s]);
            }
            (*checked)++;
        }
    return worst;
}

static void test_edges_match_contour(void **state)
{
    (void)state;
    static const lindy_real_t poses[2][4] = { { 0.1, -0.05, -0.85, 0.2 }, { -0.12, 0.08, -0.95, -0.3 } };
    rod_t rods[8];
    for (int blur = 0; blur < 2; blur++) {
        lindy_cam_renderer_t *r = make_renderer(blur ? 0.7 : 0.0, 0.0, 0.0, 0.0, 1);
        int checked = 0;
        double worst = check_rods(r, rods, home_rods(rods, &g_snap[0]), &checked);
        for (int p = 0; p < 2; p++) {
            const int n = ikm_rods(poses[p], rods, &g_snap[0]);
            worst = fmax(worst, check_rods(r, rods, n, &checked));
        }
        print_message("edges (blur %s): %d ROIs, max |fitted - analytic| = %.4f px\n", blur ? "0.7" : "off", checked,
                      worst);
        assert_true(checked >= 24);
        lindy_cam_renderer_destroy(r);
    }
}

/* Mean 10 %-90 % transition length along the rows of a ROI, px. */
static double transition_px(const uint8_t *img)
{
    int n = 0, rows = 0;
    for (int j = 0; j < ROI; j++, rows++)
        for (int i = 0; i < ROI; i++) n += img[j * ROI + i] > 41 && img[j * ROI + i] < 209;
    return (double)n / (2.0 * rows);
}

static void test_motion_blur(void **state)
{
    (void)state;
    rod_t rods[8], mid;
    home_rods(rods, &g_snap[0]);
    const rod_t *rod = &rods[2];
    lindy_cam_window_t w;
    assert_true(roi_on_rod(rod, 0.55, &w));
    /* 3 px of motion across the rod's image at the ROI's depth, in the lens plane */
    double pm[3], pc[3], mv[3];
    lindy_cam_edges_t e0;
    for (int c = 0; c < 3; c++) pm[c] = rod->a[c] + 0.55 * (rod->b[c] - rod->a[c]);
    lindy_cam_to_camera(cam(), pm, pc);
    assert_int_equal(lindy_cam_cylinder_edges(cam(), rod->a, rod->b, rod->r, &e0), 0);
    const double shift = 3.0 * pc[2] / cam()->fx, *R = cam()->rot;
    for (int c = 0; c < 3; c++) mv[c] = shift * (R[3 * c] * e0.line_left[0] + R[3 * c + 1] * e0.line_left[1]);
    g_snap[1] = g_snap[0];
    g_snap[1].t_s = 1e-3;
    mid = *rod;
    for (int c = 0; c < 3; c++) {
        for (int b = 0; b < g_snap[1].nbody; b++) g_snap[1].body[b].p0[c] += mv[c], g_snap[1].body[b].p1[c] += mv[c];
        mid.a[c] += 0.5 * mv[c], mid.b[c] += 0.5 * mv[c];
    }
    lindy_cam_renderer_t *r = make_renderer(0.0, 0.0, 0.0, 0.0, 1);
    assert_int_equal(lindy_cam_render_roi(r, &w, 0.0, 1e-3, g_snap, 2, 1, g_img), LINDY_CAM_OK);
    assert_int_equal(lindy_cam_render_roi(r, &w, 0.0, 1e-3, g_snap, 1, 1, g_img2), LINDY_CAM_OK);
    lindy_cam_edges_t e;
    edge_fit_t fit;
    assert_int_equal(lindy_cam_cylinder_edges(cam(), mid.a, mid.b, mid.r, &e), 0);
    fit_edges(g_img, &w, &e, &fit);
    print_message("motion blur: edges %.4f / %.4f px from mid-exposure, transition %.2f px (still %.2f px)\n",
                  fit.dev_px[0], fit.dev_px[1], transition_px(g_img), transition_px(g_img2));
    for (int s = 0; s < 2; s++) {
        assert_true(fit.npts[s] >= 30);
        assert_true(fit.dev_px[s] <= EDGE_TOL_PX);
    }
    assert_true(transition_px(g_img) > transition_px(g_img2) + 1.5);
    lindy_cam_renderer_destroy(r);
}

static void test_image_noise_jitter(void **state)
{
    (void)state;
    const double amp = 0.5;
    rod_t rods[8];
    home_rods(rods, &g_snap[0]);
    lindy_cam_renderer_t *r = make_renderer(0.0, 0.0, 0.0, amp, 3);
    double ss = 0.0;
    int n = 0;
    for (int k = 0; k < 8; k++) {
        lindy_cam_window_t w;
        lindy_cam_edges_t e;
        edge_fit_t fit;
        if (!roi_on_rod(&rods[k], 0.55, &w)) continue;
        assert_int_equal(lindy_cam_render_roi(r, &w, 0.0, 5e-4, g_snap, 1, 1, g_img), LINDY_CAM_OK);
        assert_int_equal(lindy_cam_cylinder_edges(cam(), rods[k].a, rods[k].b, rods[k].r, &e), 0);
        fit_edges(g_img, &w, &e, &fit);
        for (int s = 0; s < 2; s++) ss += fit.rms_px[s] * fit.rms_px[s], n++;
    }
    const double rms = sqrt(ss / n), expect = amp / sqrt(3.0);
    print_message("image_px %.2f: edge residual rms %.3f px (uniform: %.3f)\n", amp, rms, expect);
    assert_true(n >= 8);
    assert_true(fabs(rms - expect) < 0.1 * expect);
    lindy_cam_renderer_destroy(r);
}

static void test_determinism(void **state)
{
    (void)state;
    rod_t rods[8];
    home_rods(rods, &g_snap[0]);
    lindy_cam_window_t w;
    assert_true(roi_on_rod(&rods[0], 0.55, &w));
    lindy_cam_renderer_t *a = make_renderer(0.7, 40.0, 1.0, 0.3, 11), *b = make_renderer(0.7, 40.0, 1.0, 0.3, 11);
    lindy_cam_renderer_t *c = make_renderer(0.7, 40.0, 1.0, 0.3, 12);
    assert_int_equal(lindy_cam_render_roi(a, &w, 0.0, 5e-4, g_snap, 1, 5, g_img), LINDY_CAM_OK);
    assert_int_equal(lindy_cam_render_roi(b, &w, 0.0, 5e-4, g_snap, 1, 5, g_img2), LINDY_CAM_OK);
    assert_memory_equal(g_img, g_img2, sizeof g_img);
    assert_int_equal(lindy_cam_render_roi(c, &w, 0.0, 5e-4, g_snap, 1, 5, g_img2), LINDY_CAM_OK);
    assert_true(memcmp(g_img, g_img2, sizeof g_img) != 0);
    assert_int_equal(lindy_cam_render_roi(a, &w, 0.0, 5e-4, g_snap, 1, 6, g_img2), LINDY_CAM_OK);
    assert_true(memcmp(g_img, g_img2, sizeof g_img) != 0);
    /* the ROI is the same pixels as the full frame of the same exposure */
    assert_int_equal(lindy_cam_render_full(a, 0.0, 5e-4, g_snap, 1, 5, g_full), LINDY_CAM_OK);
    int most = 0;
    for (int j = 0; j < ROI; j++)
        for (int i = 0; i < ROI; i++) most = fmax(most, abs(g_img[j * ROI + i] - g_full[(w.y + j) * 1024 + w.x + i]));
    assert_true(most <= 1); /* the edge frame is taken per window: within a level */
    /* background noise: shot sqrt(230 / 40) and read 1 level, where the clean frame is pure back light */
    lindy_cam_renderer_t *clean = make_renderer(0.7, 0.0, 0.0, 0.0, 11);
    assert_int_equal(lindy_cam_render_full(clean, 0.0, 5e-4, g_snap, 1, 5, g_clean), LINDY_CAM_OK);
    lindy_cam_renderer_destroy(clean);
    double s1 = 0, s2 = 0;
    int nb = 0;
    for (int p = 0; p < 1024 * 1024; p++)
        if (g_clean[p] == 230) s1 += g_full[p], s2 += (double)g_full[p] * g_full[p], nb++;
    const double sd = sqrt(s2 / nb - (s1 / nb) * (s1 / nb)), expect = sqrt(230.0 / 40.0 + 1.0);
    print_message("background: mean %.2f, sd %.2f levels (expected %.2f)\n", s1 / nb, sd, expect);
    assert_true(fabs(s1 / nb - 230.0) < 0.2 && fabs(sd - expect) < 0.1 * expect);
    lindy_cam_renderer_destroy(a);
    lindy_cam_renderer_destroy(b);
    lindy_cam_renderer_destroy(c);
}

static void test_rejects_bad_input(void **state)
{
    (void)state;
    rod_t rods[8];
    home_rods(rods, &g_snap[0]);
    lindy_cam_renderer_t *r = make_renderer(0.7, 40.0, 1.0, 0.0, 1);
    static const lindy_cam_window_t bad[] = { { -1, 0, 48, 48 }, { 0, -1, 48, 48 }, { 977, 0, 48, 48 },
                                              { 0, 977, 48, 48 }, { 0, 0, 129, 48 }, { 0, 0, 48, 129 },
                                              { 0, 0, 0, 48 },    { 0, 0, 48, 0 } };
    memset(g_img, 0x5A, sizeof g_img);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
        assert_int_equal(lindy_cam_render_roi(r, &bad[k], 0, 5e-4, g_snap, 1, 1, g_img), LINDY_CAM_ERR_WINDOW);
    const lindy_cam_window_t ok = { 976, 976, 48, 48 }, big = { 896, 0, 128, 128 };
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, g_snap, 1, 1, g_img), LINDY_CAM_OK);
    assert_int_equal(lindy_cam_render_roi(r, &big, 0, 5e-4, g_snap, 1, 1, g_full), LINDY_CAM_OK);
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, g_snap, 0, 1, g_img), LINDY_CAM_ERR_ARG);
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, g_snap, LINDY_CAM_MAX_SNAPS + 1, 1, g_img),
                     LINDY_CAM_ERR_CAPACITY);
    assert_int_equal(lindy_cam_render_roi(r, &ok, 5e-4, 0, g_snap, 1, 1, g_img), LINDY_CAM_ERR_ARG);
    assert_int_equal(lindy_cam_render_roi(r, &ok, NAN, 0, g_snap, 1, 1, g_img), LINDY_CAM_ERR_NONFINITE);
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, g_snap, 1, 1, NULL), LINDY_CAM_ERR_ARG);
    assert_int_equal(lindy_cam_render_roi(NULL, &ok, 0, 5e-4, g_snap, 1, 1, g_img), LINDY_CAM_ERR_ARG);
    g_snap[1] = g_snap[0];
    g_snap[1].t_s = -1.0;
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, g_snap, 2, 1, g_img), LINDY_CAM_ERR_ARG); /* unsorted */
    g_snap[1].t_s = 1.0;
    g_snap[1].nbody--;
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, g_snap, 2, 1, g_img), LINDY_CAM_ERR_ARG); /* body counts */
    lindy_cam_snapshot_t s = g_snap[0];
    s.body[3].p1[2] = NAN;
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, &s, 1, 1, g_img), LINDY_CAM_ERR_NONFINITE);
    assert_int_equal(lindy_cam_render_full(r, 0, 5e-4, &s, 1, 1, g_full), LINDY_CAM_ERR_NONFINITE);
    s = g_snap[0];
    s.body[0].radius = 0.0;
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, &s, 1, 1, g_img), LINDY_CAM_ERR_NONFINITE);
    s.nbody = LINDY_CAM_MAX_BODIES + 1;
    assert_int_equal(lindy_cam_render_roi(r, &ok, 0, 5e-4, &s, 1, 1, g_img), LINDY_CAM_ERR_CAPACITY);
    lindy_cam_renderer_destroy(r);
    lindy_cam_render_opts_t o;
    lindy_cam_render_defaults(&o);
    o.subexposures = 0;
    assert_null(lindy_cam_renderer_create(cam(), &o));
    lindy_cam_render_defaults(&o);
    o.blur_sigma_px = LINDY_CAM_MAX_SIGMA_PX + 1.0;
    assert_null(lindy_cam_renderer_create(cam(), &o));
    lindy_cam_render_defaults(&o);
    o.image_px = NAN;
    assert_null(lindy_cam_renderer_create(cam(), &o));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_projection_roundtrip), cmocka_unit_test(test_pixel_line),
        cmocka_unit_test(test_believed_pose),
        cmocka_unit_test(test_cylinder_edges),       cmocka_unit_test(test_edges_match_contour),
        cmocka_unit_test(test_motion_blur),          cmocka_unit_test(test_image_noise_jitter),
        cmocka_unit_test(test_determinism),          cmocka_unit_test(test_rejects_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
