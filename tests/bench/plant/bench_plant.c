/* Plant benchmarks: ns per physics step along the thesis circle, and the
 * lockstep real-time factor with an instant stub controller (the playback
 * source computing joint PD + core IDM feedforward every 2 ms). One JSON
 * object per line, as bench_core.c. */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "la/la.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"

#define CTL_PERIOD_S 0.002

static lindy_playback_t g_pb;
static lindy_traj_source_t g_src;

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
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
    if (lindy_playback_init(&g_pb, &lindy_params_quattro, 0, 0) != LINDY_OK ||
        lindy_traj_source_init(&g_src, LINDY_SRC_CIRCLE, home, 0) != LINDY_OK) {
        fprintf(stderr, "bench_plant: playback setup failed\n");
        return 1;
    }
    int sub = (int)lround(CTL_PERIOD_S / lindy_plant_dt(pl));
    long periods = (long)(3 * g_src.duration_s / CTL_PERIOD_S), nstep = periods * sub, k = 0;
    double *step_ns = malloc(sizeof(double) * (size_t)nstep), tau[4] = { 0, 0, 0, 0 };
    if (!step_ns) return 1;
    lindy_plant_state_t s;
    double t0 = now_ns();
    for (long p = 0; p < periods; p++) {
        double x[4], xd[4], xdd[4], t = fmod(p * CTL_PERIOD_S, g_src.duration_s);
        if (lindy_plant_sample(pl, tau, &s) != 0) return 1;
        lindy_traj_source_eval(&g_src, t, x, xd, xdd);
        if (lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau) != LINDY_OK) return 1;
        for (int j = 0; j < sub; j++) {
            double a = now_ns();
            if (lindy_plant_step(pl, tau, err, sizeof err) != 0) {
                fprintf(stderr, "bench_plant: %s\n", err);
                return 1;
            }
            step_ns[k++] = now_ns() - a;
        }
    }
    double wall_s = (now_ns() - t0) * 1e-9, sim_s = periods * CTL_PERIOD_S;
    qsort(step_ns, (size_t)k, sizeof *step_ns, cmp);
    printf("{\"name\": \"plant.step\", \"backend\": \"%s\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"calls\": %ld}\n",
           lindy_la_backend(), step_ns[k / 2], step_ns[(long)(0.99 * (double)(k - 1))], k);
    printf("{\"name\": \"plant.rtf_lockstep\", \"backend\": \"%s\", \"value\": %.2f, \"unit\": \"sim s per wall s\", "
           "\"calls\": %ld}\n",
           lindy_la_backend(), sim_s / wall_s, periods);
    free(step_ns);
    lindy_plant_destroy(pl);
    return 0;
}
