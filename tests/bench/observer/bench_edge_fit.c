/* Observer benchmark, edge fit: ns per 48 x 48 ROI for the core contour fit
 * (observer.edgefit48) and for an OpenCV Canny + fitLine reference on the
 * same ROIs in the same run (observer.opencv_ref48, single-threaded like the
 * core), with the mean contour
 * error of each against the analytic edges.
 *
 * ROIs: a lower-leg rod of each of the Quattro's legs at home, at five places
 * along the rod, rendered by the plant's camera (4 sub-exposures over 0.5 ms
 * while moving 2 mm, default blur, shot and read noise); the predicted lines
 * are the analytic edges moved 1 px outward, as a slightly wrong prediction.
 * One JSON object per line, as bench_core.c. */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "camera/camera_model.h"
#include "camera/render.h"
#include "plant_geom.h"
#include "vision/edge_fit.h"
#include "bench_cycle.h"
#include "bench_vvs.h"
#include "opencv_ref.h"
#include "../bench_util.h"

#define ROI 48
#define NROI 20
#define CALLS 4000

typedef struct {
    uint8_t pix[ROI * ROI];
    lindy_roi_t roi;
    double pred[2][3];  /* sensor pixels, outward */
    double truth[2][3]; /* sensor pixels, outward */
    int leg;
} bench_roi_t;

static lindy_plant_geom_t g_geom;
static lindy_cam_snapshot_t g_snap[3];
static bench_roi_t g_rois[NROI];
static double g_ns[CALLS];

static void build_scene(void)
{
    lindy_cam_snapshot_t *s = &g_snap[0];
    for (int i = 0; i < g_geom.nleg; i++)
        for (int j = 0; j < LINDY_PLANT_RODS; j++) {
            lindy_cam_body_t *b = &s->body[s->nbody++];
            memcpy(b->p0, g_geom.rod[i][j].upper, sizeof b->p0);
            memcpy(b->p1, g_geom.rod[i][j].lower, sizeof b->p1);
            b->radius = g_geom.rod[i][j].radius;
        }
    for (int k = 1; k < 3; k++) {
        g_snap[k] = g_snap[0];
        g_snap[k].t_s = 2.5e-4 * k;
        for (int b = 0; b < g_snap[k].nbody; b++) {
            g_snap[k].body[b].p0[0] += 1e-3 * k;
            g_snap[k].body[b].p1[0] += 1e-3 * k;
        }
    }
}


static int build_rois(lindy_cam_renderer_t *r, const lindy_camera_params_t *cam)
{
    for (int n = 0; n < NROI; n++) {
        const lindy_plant_rod_t *rod = &g_geom.rod[n % g_geom.nleg][0];
        const double frac = 0.45 + 0.05 * (n / g_geom.nleg);
        double p[3], uv[2];
        for (int c = 0; c < 3; c++) p[c] = rod->upper[c] + frac * (rod->lower[c] - rod->upper[c]);
        if (lindy_cam_project(cam, p, uv) != 0) return -1;
        bench_roi_t *b = &g_rois[n];
        const lindy_cam_window_t w = { (int)lround(uv[0]) - ROI / 2, (int)lround(uv[1]) - ROI / 2, ROI, ROI };
        if (lindy_cam_render_roi(r, &w, 0.0, 5e-4, g_snap, 3, (uint64_t)n, b->pix) != LINDY_CAM_OK) return -1;
        b->roi = (lindy_roi_t){ b->pix, w.x, w.y, ROI, ROI };
        b->leg = n % g_geom.nleg;
        /* Truth at mid-exposure: the rod moved 1 mm along x_o. */
        double a[3], e[3];
        memcpy(a, rod->upper, sizeof a);
        memcpy(e, rod->lower, sizeof e);
        a[0] += 1e-3;
        e[0] += 1e-3;
        lindy_cam_edges_t ed;
        if (lindy_cam_cylinder_edges(cam, a, e, rod->radius, &ed) != 0) return -1;
        const double cu = w.x + 0.5 * (ROI - 1), cv = w.y + 0.5 * (ROI - 1);
        lindy_cam_pixel_line(cam, ed.line_left, cu, cv, 0.0, b->truth[0]);
        lindy_cam_pixel_line(cam, ed.line_right, cu, cv, 0.0, b->truth[1]);
        lindy_cam_pixel_line(cam, ed.line_left, cu, cv, 1.0, b->pred[0]);
        lindy_cam_pixel_line(cam, ed.line_right, cu, cv, 1.0, b->pred[1]);
    }
    return 0;
}

/* The cycle bench's camera: the scene above in any window (lindy_bench_render_fn). */
static int render_window(void *user, int x, int y, int w, int h, uint64_t seed, uint8_t *pixels)
{
    const lindy_cam_window_t win = { x, y, w, h };
    return lindy_cam_render_roi(user, &win, 0.0, 5e-4, g_snap, 3, seed, pixels) == LINDY_CAM_OK ? 0 : -1;
}

/* Distance (px) of the true pixel line from a point, averaged over the two
 * ends of a 40 px chord of the fitted line through the window. */
static double err_of_line(const double truth[3], const double p0[2], const double dir[2])
{
    double e = 0;
    for (int k = -1; k <= 1; k += 2) {
        const double u = p0[0] + 20.0 * k * dir[0], v = p0[1] + 20.0 * k * dir[1];
        e += 0.5 * fabs(truth[0] * u + truth[1] * v + truth[2]);
    }
    return e;
}

static void emit(const char *name, double err_px, int fitted)
{
    qsort(g_ns, CALLS, sizeof *g_ns, bench_cmp_double);
    printf("{\"name\": \"%s\", \"backend\": \"ref\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"calls\": %d, "
           "\"err_px_mean\": %.4f, \"sides_fitted\": %d}\n",
           name, g_ns[CALLS / 2], g_ns[(int)(0.99 * (CALLS - 1))], CALLS, err_px, fitted);
}

static int bench_core(const lindy_camera_t *cam)
{
    lindy_edge_opts_t o;
    lindy_edge_defaults(&o);
    static lindy_edge_result_t res;
    double err = 0;
    int fitted = 0;
    for (int k = 0; k < CALLS; k++) {
        const bench_roi_t *b = &g_rois[k % NROI];
        lindy_real_t pred[2][3];
        for (int s = 0; s < 2; s++)
            for (int j = 0; j < 3; j++) pred[s][j] = (lindy_real_t)b->pred[s][j];
        const double t0 = bench_now_ns();
        const int rc = lindy_edge_fit(cam, &b->roi, (const lindy_real_t(*)[3])pred, &o, &res);
        g_ns[k] = bench_now_ns() - t0;
        if (rc != LINDY_OK) return -1;
        if (k >= NROI) continue;
        for (int s = 0; s < 2; s++) {
            if (!res.side[s].found) continue;
            /* The fitted plane as a pixel line at the points' mean. */
            const lindy_edge_side_t *sd = &res.side[s];
            lindy_real_t mean[2] = { 0, 0 }, fl[3];
            for (int i = 0; i < sd->npoints; i++) {
                mean[0] += sd->uv[i][0] / (lindy_real_t)sd->npoints;
                mean[1] += sd->uv[i][1] / (lindy_real_t)sd->npoints;
            }
            if (lindy_camera_plane_to_pixel_line(cam, sd->n, mean[0], mean[1], 20, fl) != LINDY_OK) return -1;
            const double d = fl[0] * mean[0] + fl[1] * mean[1] + fl[2];
            const double p0[2] = { mean[0] - d * fl[0], mean[1] - d * fl[1] }, dir[2] = { -fl[1], fl[0] };
            err += err_of_line(b->truth[s], p0, dir);
            fitted++;
        }
    }
    emit("observer.edgefit48", fitted ? err / fitted : -1.0, fitted);
    return 0;
}

static int bench_opencv(void)
{
    double err = 0;
    int fitted = 0;
    for (int k = 0; k < CALLS; k++) {
        const bench_roi_t *b = &g_rois[k % NROI];
        double pred[2][3], lines[2][4];
        for (int s = 0; s < 2; s++) {
            pred[s][0] = b->pred[s][0];
            pred[s][1] = b->pred[s][1];
            pred[s][2] = b->pred[s][2] + b->pred[s][0] * b->roi.x + b->pred[s][1] * b->roi.y;
        }
        const double t0 = bench_now_ns();
        const int n = lindy_bench_opencv_fit(b->pix, ROI, ROI, (const double(*)[3])pred, 5.0, lines);
        g_ns[k] = bench_now_ns() - t0;
        if (n < 0) return -1;
        if (k >= NROI) continue;
        for (int s = 0; s < 2 && n == 2; s++) {
            /* Canny marks the edge pixel nearest the gradient peak, in window pixels. */
            const double p0[2] = { lines[s][2] + b->roi.x, lines[s][3] + b->roi.y }, dir[2] = { lines[s][0], lines[s][1] };
            err += err_of_line(b->truth[s], p0, dir);
            fitted++;
        }
    }
    emit("observer.opencv_ref48", fitted ? err / fitted : -1.0, fitted);
    return 0;
}

int main(void)
{
    char errs[256] = "";
    if (lindy_plant_geom_build(&g_geom, &lindy_params_quattro, NULL, errs, sizeof errs) != 0) {
        fprintf(stderr, "bench_edge_fit: %s\n", errs);
        return 1;
    }
    build_scene();
    lindy_bench_opencv_single_thread();
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&lindy_params_quattro.camera, &ro);
    static lindy_camera_t cam;
    if (r == NULL || lindy_camera_init(&cam, &lindy_params_quattro.camera) != LINDY_OK
        || build_rois(r, &lindy_params_quattro.camera) != 0) {
        fprintf(stderr, "bench_edge_fit: setup failed\n");
        return 1;
    }
    const int rc = bench_core(&cam) != 0 || bench_opencv() != 0 || lindy_bench_vvs(&cam, g_ns, CALLS) != 0 ||
                   lindy_bench_cycle(&cam, render_window, r, g_ns, CALLS, 0, 0) != 0 ||
                   lindy_bench_cycle(&cam, render_window, r, g_ns, CALLS, 1, 0) != 0 ||
                   lindy_bench_cycle(&cam, render_window, r, g_ns, CALLS, 0, 1) != 0;
    lindy_cam_renderer_destroy(r);
    if (rc) {
        fprintf(stderr, "bench_edge_fit: a fit failed\n");
        return 1;
    }
    return 0;
}
