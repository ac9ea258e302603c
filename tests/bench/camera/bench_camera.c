/* Camera benchmark: ns per 48 x 48 ROI on a lower-leg rod of the Quattro at
 * home, moving 2 mm along x_o (about 2.5 px) over the 0.5 ms exposure, with
 * 4 sub-exposures, the default optical blur, shot and read noise. One JSON
 * object per line, as bench_core.c. */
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
#include "../bench_util.h"

#define CALLS 5000
#define ROI 48

static lindy_plant_geom_t g_geom;
static lindy_cam_snapshot_t g_snap[3];
static double g_ns[CALLS];

static void add_body(lindy_cam_snapshot_t *s, const double a[3], const double b[3], double r)
{
    lindy_cam_body_t *body = &s->body[s->nbody++];
    memcpy(body->p0, a, sizeof body->p0);
    memcpy(body->p1, b, sizeof body->p1);
    body->radius = r;
}

/* The rods and arms at home, then moved along x_o over the exposure: three
 * snapshots as the plant's 0.25 ms steps give over 0.5 ms. */
static void build_scene(void)
{
    lindy_cam_snapshot_t *s = &g_snap[0];
    for (int i = 0; i < g_geom.nleg; i++) {
        double elbow[3];
        for (int j = 0; j < LINDY_PLANT_RODS; j++) {
            const lindy_plant_rod_t *rod = &g_geom.rod[i][j];
            add_body(s, rod->upper, rod->lower, rod->radius);
        }
        for (int c = 0; c < 3; c++) elbow[c] = 0.5 * (g_geom.rod[i][0].upper[c] + g_geom.rod[i][1].upper[c]);
        add_body(s, g_geom.base[i], elbow, 0.02);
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

int main(void)
{
    char err[256] = "";
    if (lindy_plant_geom_build(&g_geom, &lindy_params_quattro, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "bench_camera: %s\n", err);
        return 1;
    }
    build_scene();
    lindy_cam_render_opts_t o;
    lindy_cam_render_defaults(&o);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&lindy_params_quattro.camera, &o);
    double p[3], uv[2];
    const lindy_plant_rod_t *rod = &g_geom.rod[0][0];
    for (int c = 0; c < 3; c++) p[c] = rod->upper[c] + 0.55 * (rod->lower[c] - rod->upper[c]);
    if (!r || lindy_cam_project(&lindy_params_quattro.camera, p, uv) != 0) {
        fprintf(stderr, "bench_camera: setup failed\n");
        return 1;
    }
    const lindy_cam_window_t w = { (int)lround(uv[0]) - ROI / 2, (int)lround(uv[1]) - ROI / 2, ROI, ROI };
    static uint8_t img[ROI * ROI];
    unsigned sum = 0;
    for (int k = 0; k < CALLS; k++) {
        const double a = bench_now_ns();
        if (lindy_cam_render_roi(r, &w, 0.0, 5e-4, g_snap, 3, (uint64_t)k, img) != LINDY_CAM_OK) {
            fprintf(stderr, "bench_camera: render failed\n");
            return 1;
        }
        g_ns[k] = bench_now_ns() - a;
        sum += img[k % (ROI * ROI)];
    }
    qsort(g_ns, CALLS, sizeof *g_ns, bench_cmp_double);
    printf("{\"name\": \"camera.roi48\", \"backend\": \"ref\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"calls\": %d}\n",
           g_ns[CALLS / 2], g_ns[(int)(0.99 * (CALLS - 1))], CALLS);
    lindy_cam_renderer_destroy(r);
    return sum == 0; /* the images were read */
}
