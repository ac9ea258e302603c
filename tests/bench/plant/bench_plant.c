/* Plant benchmarks: ns per physics step along the thesis circle, and the
 * lockstep real-time factor with an instant stub controller (the playback
 * source computing joint PD + core IDM feedforward every 2 ms), without and
 * with the camera serving one 48 x 48 ROI per period (requested in-process,
 * on the middle of a rod, each frame encoded as for LCM): the camera's cost
 * per period (capsule snapshots, render, encode) is reported too. One JSON
 * object per line, as bench_core.c. */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "camera/camera_model.h"
#include "camera_link.h"
#include "lcm_link.h"
#include "la/la.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"
#include "../bench_util.h"


static lindy_playback_t g_pb;
static lindy_traj_source_t g_src;

static uint8_t g_frame_buf[LINDY_LCM_SIZE_ROI_FRAME];

static int encode_frame(const lindy_roi_frame_t *f, void *user)
{
    (void)user;
    return lindy_roi_frame_t_encode(g_frame_buf, 0, (int)sizeof g_frame_buf, f) > 0 ? 0 : -1;
}

/* A 48 x 48 window on the middle of rod 0_0 where it is now. */
static lindy_roi_request_t rod_request(lindy_plant_t *pl, int64_t seq)
{
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    lindy_roi_request_t q;
    double mid[3], uv[2] = { 512, 512 };
    memset(&q, 0, sizeof q);
    if (lindy_plant_capsules(pl, caps, LINDY_PLANT_MAX_CAPSULES) > 0) {
        for (int k = 0; k < 3; k++) mid[k] = 0.5 * (caps[0].p0[k] + caps[0].p1[k]);
        lindy_cam_project(&lindy_params_quattro.camera, mid, uv);
    }
    q.seq = seq;
    q.x = (int16_t)fmin(fmax(lround(uv[0]) - 24, 0), 1024 - 48);
    q.y = (int16_t)fmin(fmax(lround(uv[1]) - 24, 0), 1024 - 48);
    q.w = q.h = 48;
    q.exposure_us = 500;
    return q;
}

/* The lockstep loop again, with the camera; returns the real-time factor. */
static double rtf_with_camera(long periods, double *cam_ns_p50, double *cam_ns_p99, uint64_t *frames)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
    lindy_camlink_t *cl = pl ? lindy_camlink_create(pl, &lindy_params_quattro.camera, NULL, encode_frame, NULL, err,
                                                    sizeof err)
                             : NULL;
    double *cam_ns = malloc(sizeof(double) * (size_t)periods), tau[LINDY_MAX_LEGS] = { 0 };
    if (!pl || !cl || !cam_ns) {
        fprintf(stderr, "bench_plant: camera: %s\n", err);
        exit(1);
    }
    int sub = (int)lround(LINDY_PERIOD_S / lindy_plant_dt(pl));
    lindy_plant_state_t s;
    double t0 = bench_now_ns();
    for (long p = 0; p < periods; p++) {
        double x[4], xd[4], xdd[4], t = fmod(p * LINDY_PERIOD_S, g_src.duration_s);
        if (lindy_plant_sample(pl, tau, &s) != 0) exit(1);
        lindy_traj_source_eval(&g_src, t, x, xd, xdd);
        if (lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau) != LINDY_OK) exit(1);
        double a = bench_now_ns(), c = 0;
        lindy_roi_request_t q = rod_request(pl, p);
        if (lindy_camlink_submit(cl, &q, NULL) != 0 || lindy_camlink_tick(cl) < 0) exit(1);
        c += bench_now_ns() - a;
        for (int j = 0; j < sub; j++) {
            if (lindy_plant_step(pl, tau, err, sizeof err) != 0) {
                fprintf(stderr, "bench_plant: %s\n", err);
                exit(1);
            }
            a = bench_now_ns();
            if (lindy_camlink_tick(cl) < 0) exit(1);
            c += bench_now_ns() - a;
        }
        cam_ns[p] = c;
    }
    double wall_s = (bench_now_ns() - t0) * 1e-9;
    qsort(cam_ns, (size_t)periods, sizeof *cam_ns, bench_cmp_double);
    *cam_ns_p50 = cam_ns[periods / 2];
    *cam_ns_p99 = cam_ns[(long)(0.99 * (double)(periods - 1))];
    *frames = lindy_camlink_stats(cl)->frames;
    free(cam_ns);
    lindy_camlink_destroy(cl);
    lindy_plant_destroy(pl);
    return periods * LINDY_PERIOD_S / wall_s;
}

int main(void)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(&lindy_params_quattro, NULL, NULL, err, sizeof err);
    if (!pl) {
        fprintf(stderr, "bench_plant: %s\n", err);
        return 1;
    }
    const double *h = NULL;
    double home[4];
    for (int j = 0; j < 4; j++) home[j] = lindy_params_quattro.home[j];
    (void)h;
    lindy_traj_spec_t spec;
    if (lindy_traj_thesis_spec("circle", &spec) != 0 || lindy_playback_init(&g_pb, &lindy_params_quattro, 0, 0) != LINDY_OK ||
        lindy_traj_source_init(&g_src, &spec, home, NULL) != LINDY_OK) {
        fprintf(stderr, "bench_plant: playback setup failed\n");
        return 1;
    }
    int sub = (int)lround(LINDY_PERIOD_S / lindy_plant_dt(pl));
    long periods = (long)(3 * g_src.duration_s / LINDY_PERIOD_S), nstep = periods * sub, k = 0;
    double *step_ns = malloc(sizeof(double) * (size_t)nstep), tau[LINDY_MAX_LEGS] = { 0 };
    if (!step_ns) return 1;
    lindy_plant_state_t s;
    double t0 = bench_now_ns();
    for (long p = 0; p < periods; p++) {
        double x[4], xd[4], xdd[4], t = fmod(p * LINDY_PERIOD_S, g_src.duration_s);
        if (lindy_plant_sample(pl, tau, &s) != 0) return 1;
        lindy_traj_source_eval(&g_src, t, x, xd, xdd);
        if (lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau) != LINDY_OK) return 1;
        for (int j = 0; j < sub; j++) {
            double a = bench_now_ns();
            if (lindy_plant_step(pl, tau, err, sizeof err) != 0) {
                fprintf(stderr, "bench_plant: %s\n", err);
                return 1;
            }
            step_ns[k++] = bench_now_ns() - a;
        }
    }
    double wall_s = (bench_now_ns() - t0) * 1e-9, sim_s = periods * LINDY_PERIOD_S;
    qsort(step_ns, (size_t)k, sizeof *step_ns, bench_cmp_double);
    printf("{\"name\": \"plant.step\", \"backend\": \"%s\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"calls\": %ld}\n",
           lindy_la_backend(), step_ns[k / 2], step_ns[(long)(0.99 * (double)(k - 1))], k);
    /* plant.rtf_lockstep is the figure with the camera serving one ROI per
     * period (devices issue); the same loop without the camera is kept as
     * plant.rtf_lockstep_nocamera to show the mechanism's own cost */
    printf("{\"name\": \"plant.rtf_lockstep_nocamera\", \"backend\": \"%s\", \"value\": %.2f, \"unit\": \"sim s per wall s\", "
           "\"calls\": %ld}\n",
           lindy_la_backend(), sim_s / wall_s, periods);
    double c50, c99;
    uint64_t frames;
    double rtf_cam = rtf_with_camera(periods, &c50, &c99, &frames);
    printf("{\"name\": \"plant.rtf_lockstep\", \"backend\": \"%s\", \"value\": %.2f, "
           "\"unit\": \"sim s per wall s\", \"calls\": %ld}\n",
           lindy_la_backend(), rtf_cam, periods);
    printf("{\"name\": \"plant.camera_period\", \"backend\": \"%s\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, "
           "\"calls\": %llu}\n",
           lindy_la_backend(), c50, c99, (unsigned long long)frames);
    free(step_ns);
    lindy_plant_destroy(pl);
    return 0;
}
