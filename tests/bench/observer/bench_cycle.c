/* ctl.cycle: edge fit + observer update + LCS-CTC per cycle, on ROIs the
 * plant's camera rendered (see bench_edge_fit.c), with the robot at home. */
#define _GNU_SOURCE
#include "bench_cycle.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ctrl/ctc.h"
#include "kin/kin.h"
#include "vision/observer.h"
#include "../bench_util.h"

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_obs_t g_ob;
static lindy_ctc_t g_ctc;
static lindy_scratch_t g_scratch; /* one scratch for the observer and the CTC, as on the target */

int lindy_bench_cycle(const lindy_camera_t *cam, const lindy_bench_cycle_roi_t *rois, int nroi, double *ns, int calls)
{
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    const lindy_real_t *home = lindy_params_quattro.home;
    if (lindy_kin_ikm(&g_m, home, &g_k) != LINDY_OK) return -1;
    lindy_real_t q[LINDY_NQ_MAX];
    memcpy(q, g_k.q, sizeof q);
    lindy_obs_opts_t oo;
    lindy_obs_defaults(&oo);
    oo.fusion = 1;
    lindy_ctc_opts_t co;
    lindy_ctc_defaults(&co);
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    if (lindy_obs_init(&g_ob, &g_m, cam, &oo, &g_scratch) != LINDY_OK || lindy_obs_start(&g_ob, 0, q, NULL, home) != LINDY_OK ||
        lindy_ctc_init(&g_ctc, &g_m, cam, &co, &g_scratch) != LINDY_OK)
        return -1;
    static lindy_edge_result_t fit;
    lindy_ctc_ref_t ref;
    memset(&ref, 0, sizeof ref);
    memcpy(ref.x, home, sizeof ref.x);
    long fails = 0;
    for (int k = 0; k < calls; k++) {
        const lindy_bench_cycle_roi_t *r = &rois[k % nroi];
        const int64_t t_us = (int64_t)(k + 1) * 2000;
        const double t0 = bench_now_ns();
        int rc = lindy_edge_fit(cam, r->roi, (const lindy_real_t(*)[3])r->pred, &eo, &fit);
        if (rc == LINDY_OK) rc = lindy_obs_push(&g_ob, r->leg, 0, t_us, &fit);
        const lindy_obs_input_t in = { q, t_us, NULL };
        if (rc == LINDY_OK) rc = lindy_obs_update(&g_ob, &in);
        lindy_ctc_meas_t meas;
        memset(&meas, 0, sizeof meas);
        lindy_obs_predict(&g_ob, t_us + 4500, NULL, meas.x, meas.xd);
        lindy_ctc_out_t out;
        if (rc == LINDY_OK) rc = lindy_ctc_step(&g_ctc, &ref, &meas, &out);
        ns[k] = bench_now_ns() - t0;
        fails += rc != LINDY_OK;
    }
    if (fails) {
        fprintf(stderr, "ctl.cycle: %ld of %d cycles failed\n", fails, calls);
        return -1;
    }
    qsort(ns, (size_t)calls, sizeof *ns, bench_cmp_double);
    printf("{\"name\": \"ctl.cycle\", \"backend\": \"ref\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"ns_p999\": %.1f, "
           "\"calls\": %d, \"stages\": \"edgefit48 + observer (filter, K 4, fused) + lcs-ctc\"}\n",
           ns[calls / 2], ns[(int)(0.99 * (calls - 1))], ns[(int)(0.999 * (calls - 1))], calls);
    return 0;
}
