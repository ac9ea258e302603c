/* ctl.cycle: lindy_cycle_step, the whole cycle, on ROIs the plant's camera renders (see
 * bench_edge_fit.c) in the windows the cycle asks for, with the robot holding home. */
#define _GNU_SOURCE
#include "bench_cycle.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cycle/cycle.h"
#include "../bench_util.h"
#include "../../harness/cycle_util.h"

#define ROI_MAX (128 * 128)

static lindy_model_t g_m;
static lindy_kin_t g_k;
static lindy_traj_t g_traj;
static lindy_cycle_model_t g_cm;
static lindy_cycle_t g_cy;
static uint8_t g_pix[LINDY_CYCLE_REQ_RING][ROI_MAX];
static struct { int valid; lindy_roipred_t roi; } g_req[LINDY_CYCLE_REQ_RING];

static int setup(const lindy_camera_t *cam, int calls)
{
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    if (lindy_kin_ikm(&g_m, lindy_params_quattro.home, &g_k) != LINDY_OK) return -1;
    if (test_hold_traj(&g_traj) != LINDY_OK) return -1;
    lindy_cycle_model_t *cm = &g_cm;
    test_cycle_model(cm, &g_m, cam, &g_traj);
    cm->obs.image_sigma_px = (lindy_real_t)1.2;
    cm->duration_us = (int64_t)(calls + 10) * 2000;
    if (lindy_cycle_init(cm, &g_cy) != LINDY_OK || lindy_cycle_booted(&g_cy, 0) != LINDY_OK) return -1;
    return 0;
}

int lindy_bench_cycle(const lindy_camera_t *cam, lindy_bench_render_fn render, void *user, double *ns, int calls)
{
    if (setup(cam, calls)) return -1;
    long fails = 0, fitted = 0;
    for (int k = 0; k < calls; k++) {
        lindy_cycle_in_t in;
        memset(&in, 0, sizeof in);
        in.t_us = (int64_t)k * 2000;
        memcpy(in.q, g_k.q, sizeof in.q);
        in.all_seen = in.drives_enabled = 1;
        in.sync_gap_us = in.setpoint_age_us = 2000;
        const int slot = k % LINDY_CYCLE_REQ_RING;
        if (g_req[slot].valid && g_req[slot].roi.leg >= 0) {
            const lindy_roipred_t *r = &g_req[slot].roi;
            if (r->w * r->h > ROI_MAX || render(user, r->x, r->y, r->w, r->h, (uint64_t)k, g_pix[slot])) return -1;
            in.frame[0].present = 1;
            in.frame[0].cycle = k;
            in.frame[0].pixels = g_pix[slot];
            in.frame[0].x = r->x;
            in.frame[0].y = r->y;
            in.frame[0].w = r->w;
            in.frame[0].h = r->h;
            in.frame[0].exposure_start_us = in.t_us;
            in.frame[0].exposure_end_us = in.t_us + 500;
        }
        g_req[slot].valid = 0;
        lindy_cycle_out_t out;
        const double t0 = bench_now_ns();
        const int rc = lindy_cycle_step(&g_cm, &g_cy, &in, &out);
        ns[k] = bench_now_ns() - t0;
        fails += rc != LINDY_OK || out.law_rc != LINDY_OK || out.obs_rc != LINDY_OK;
        fitted += out.frame_fitted;
        if (out.roi_request) {
            const int next = (k + 2) % LINDY_CYCLE_REQ_RING;
            g_req[next].valid = 1;
            g_req[next].roi = out.roi[0];
        }
    }
    if (fails || g_cy.sm.state != LINDY_SM_READY || fitted < calls - 10) {
        fprintf(stderr, "ctl.cycle: %ld of %d cycles failed, %ld frames fitted, final state %s\n", fails, calls, fitted,
                lindy_sm_state_name(g_cy.sm.state));
        return -1;
    }
    qsort(ns, (size_t)calls, sizeof *ns, bench_cmp_double);
    printf("{\"name\": \"ctl.cycle\", \"backend\": \"ref\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"ns_p999\": %.1f, "
           "\"calls\": %d, \"frames_fitted\": %ld, \"stages\": \"lindy_cycle_step: edgefit48, observer (filter, K 4, fused), "
           "reference, supervision, lcs-ctc, NaN guard, ROI prediction\"}\n",
           ns[calls / 2], ns[(int)(0.99 * (calls - 1))], ns[(int)(0.999 * (calls - 1))], calls, fitted);
    return 0;
}
