/* observer.vvs: one observer step per ROI (compression of the contour and
 * the single-iteration VVS update, the filter with K = 4), on exact contours
 * of the Quattro's four lower-leg rods at a pose at rest. */
#define _GNU_SOURCE
#include "bench_vvs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vision/edge_kin.h"
#include "vision/observer.h"
#include "vision/rod.h"
#include "../bench_util.h"
#include "../../harness/edge_points.h"

#define PTS 32

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_obs_t g_ob;
static lindy_scratch_t g_scratch;
static lindy_edge_result_t g_fit[4];

/* Contour points on both true edges of rod 0 of each leg. */
static int contours(const lindy_camera_t *cam, const lindy_real_t x[4])
{
    const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    if (lindy_kin_ikm(&g_m, x, &g_k) != LINDY_OK || lindy_kin_dkm1(&g_m, zero, &g_k) != LINDY_OK) return -1;
    for (int leg = 0; leg < 4; leg++) {
        const int e = g_m.leg_ke[leg][1];
        lindy_real_t b[3], xc[3], bc[3], n[2][3], mid[3], c[3];
        lindy_rod_end(&g_m, &g_k, leg, 0, b);
        lindy_camera_dir_to_camera(cam, g_k.ke[e].x, xc);
        lindy_camera_to_camera(cam, b, bc);
        if (lindy_edge_normals(xc, bc, g_m.p.leg[leg].rod_radius_m, n) != LINDY_OK) return -1;
        for (int i = 0; i < 3; i++) mid[i] = (lindy_real_t)0.5 * (g_k.ke[e].a[i] + b[i]);
        lindy_camera_to_camera(cam, mid, c);
        const double x0 = (double)(c[0] / c[2]), y0 = (double)(c[1] / c[2]);
        for (int s = 0; s < 2; s++) test_points_on_edge(n[s], x0, y0, PTS, 0.0015, &g_fit[leg].side[s]);
    }
    return 0;
}

int lindy_bench_vvs(const lindy_camera_t *cam, double *ns, int calls)
{
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    const lindy_real_t x[4] = { (lindy_real_t)0.02, (lindy_real_t)-0.01, (lindy_real_t)-0.88, (lindy_real_t)0.1 };
    if (contours(cam, x)) return -1;
    lindy_obs_opts_t o;
    lindy_obs_defaults(&o);
    if (lindy_obs_init(&g_ob, &g_m, cam, &o, &g_scratch) != LINDY_OK) return -1;
    if (lindy_kin_ikm(&g_m, x, &g_k) != LINDY_OK) return -1;
    lindy_real_t q[LINDY_NQ_MAX] = { 0 };
    for (int i = 0; i < 4; i++) q[i] = g_k.q[i];
    if (lindy_obs_start(&g_ob, 0, q, NULL, x) != LINDY_OK) return -1;
    const lindy_real_t acc[4] = { 0, 0, 0, 0 };
    const lindy_obs_input_t in = { NULL, 0, acc };
    double worst = 0;
    for (int k = 0; k < calls; k++) {
        const double t0 = bench_now_ns();
        int rc = lindy_obs_push(&g_ob, k % 4, 0, (int64_t)(k + 1) * 2000, &g_fit[k % 4]);
        if (rc == LINDY_OK) rc = lindy_obs_update(&g_ob, &in);
        ns[k] = bench_now_ns() - t0;
        if (rc != LINDY_OK) return -1;
        for (int j = 0; j < 3; j++) worst = fmax(worst, fabs((double)(g_ob.x[j] - x[j])));
    }
    qsort(ns, (size_t)calls, sizeof *ns, bench_cmp_double);
    printf("{\"name\": \"observer.vvs\", \"backend\": \"ref\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"calls\": %d, "
           "\"rows\": %d, \"pos_err_max_m\": %.3g}\n",
           ns[calls / 2], ns[(int)(0.99 * (calls - 1))], calls, g_ob.stats.rows, worst);
    return 0;
}
