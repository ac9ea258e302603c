/* ctl.cycle, ctl.cycle_simultaneous and ctl.cycle_payload: lindy_cycle_step, the whole cycle, on ROIs the plant's
 * camera renders (see bench_edge_fit.c) in the windows the cycle asks for (one, or one per leg),
 * with the robot holding home. */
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
static uint8_t g_pix[LINDY_CYCLE_REQ_RING][LINDY_CYCLE_WINDOWS][ROI_MAX];
static struct {
    int nwin;
    lindy_roipred_t roi[LINDY_CYCLE_WINDOWS];
} g_req[LINDY_CYCLE_REQ_RING];

static int setup(const lindy_camera_t *cam, int calls, int simultaneous, int payload)
{
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    if (lindy_kin_ikm(&g_m, lindy_params_quattro.home, &g_k) != LINDY_OK) return -1;
    if (test_hold_traj(&g_traj) != LINDY_OK) return -1;
    lindy_cycle_model_t *cm = &g_cm;
    test_cycle_model(cm, &g_m, cam, &g_traj);
    cm->obs.image_sigma_px = (lindy_real_t)1.2;
    cm->duration_us = (int64_t)(calls + 10) * 2000;
    if (simultaneous) {
        cm->acquisition = LINDY_CYCLE_SIMULTANEOUS;
        cm->obs.rois_per_update = LINDY_CTL_NQ;
        cm->obs.window = 2 * LINDY_CTL_NQ;
    }
    lindy_cycle_pest_defaults(&cm->pest);
    cm->pest.on = payload;
    cm->pest.qd_min = 0; /* the robot holds: every row taken, the update's whole cost */
    memset(g_req, 0, sizeof g_req);
    if (lindy_cycle_init(cm, &g_cy) != LINDY_OK || lindy_cycle_booted(&g_cy, 0) != LINDY_OK) return -1;
    return 0;
}

int lindy_bench_cycle(const lindy_camera_t *cam, lindy_bench_render_fn render, void *user, double *ns, int calls,
                      int simultaneous, int payload)
{
    if (setup(cam, calls, simultaneous, payload)) return -1;
    long fails = 0, fitted = 0, updates = 0;
    const int per = simultaneous ? LINDY_CTL_NQ : 1;
    for (int k = 0; k < calls; k++) {
        lindy_cycle_in_t in;
        memset(&in, 0, sizeof in);
        in.t_us = (int64_t)k * 2000;
        memcpy(in.q, g_k.q, sizeof in.q);
        in.all_seen = in.drives_enabled = 1;
        in.sync_gap_us = in.setpoint_age_us = 2000;
        const int slot = k % LINDY_CYCLE_REQ_RING;
        int n = 0;
        for (int w = 0; w < g_req[slot].nwin; w++) {
            const lindy_roipred_t *r = &g_req[slot].roi[w];
            if (r->leg < 0) continue;
            if (r->w * r->h > ROI_MAX || render(user, r->x, r->y, r->w, r->h, (uint64_t)(k * per + w), g_pix[slot][n]))
                return -1;
            in.frame[n].present = 1;
            in.frame[n].cycle = k;
            in.frame[n].window = w;
            in.frame[n].pixels = g_pix[slot][n];
            in.frame[n].x = r->x;
            in.frame[n].y = r->y;
            in.frame[n].w = r->w;
            in.frame[n].h = r->h;
            in.frame[n].exposure_start_us = in.t_us;
            in.frame[n].exposure_end_us = in.t_us + 500;
            n++;
        }
        g_req[slot].nwin = 0;
        lindy_cycle_out_t out;
        const double t0 = bench_now_ns();
        const int rc = lindy_cycle_step(&g_cm, &g_cy, &in, &out);
        ns[k] = bench_now_ns() - t0;
        fails += rc != LINDY_OK || out.law_rc != LINDY_OK || out.obs_rc != LINDY_OK;
        updates += out.pest_updated;
        fitted += out.frame_fitted;
        const int next = (k + 2) % LINDY_CYCLE_REQ_RING;
        g_req[next].nwin = out.roi_request;
        for (int w = 0; w < out.roi_request; w++) g_req[next].roi[w] = out.roi[w]; /* a placeholder has leg -1 */
    }
    const char *name = simultaneous ? "ctl.cycle_simultaneous" : payload ? "ctl.cycle_payload" : "ctl.cycle";
    if (fails || g_cy.sm.state != LINDY_SM_READY || fitted < (long)per * (calls - 10) || (payload && updates < calls - 100)) {
        fprintf(stderr, "%s: %ld of %d cycles failed, %ld frames fitted, %ld payload updates, final state %s\n", name, fails,
                calls, fitted, updates, lindy_sm_state_name(g_cy.sm.state));
        return -1;
    }
    qsort(ns, (size_t)calls, sizeof *ns, bench_cmp_double);
    printf("{\"name\": \"%s\", \"backend\": \"ref\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"ns_p999\": %.1f, "
           "\"calls\": %d, \"frames_fitted\": %ld, \"stages\": \"lindy_cycle_step: edgefit48 x %d, observer (filter, K %d, "
           "fused), reference, supervision, %slcs-ctc, NaN guard, ROI prediction\"}\n",
           name, ns[calls / 2], ns[(int)(0.99 * (calls - 1))], ns[(int)(0.999 * (calls - 1))], calls, fitted, per,
           g_cm.obs.window, payload ? "payload estimate, " : "");
    return 0;
}
