/* Tests of core/cycle: lindy_cycle_step on its own, no processes. The robot
 * stands at home and its camera is a renderer of the true rod silhouettes in
 * each requested window; the tests drive the inputs a real cycle gets (the
 * drives' states, missing frames, stale encoders, a NaN in the law) and check
 * the outputs and the state machine's paths. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "cycle/cycle.h"
#include "robot/robot_params.h"
#include "vision/rod.h"
#include "../harness/alloc_count.h"
#include "../harness/cycle_util.h"

#define ROI 48

static const lindy_robot_params_t *g_p = &lindy_params_quattro; /* the robot the cycle runs */
static lindy_model_t g_m;
static lindy_camera_t g_cam;
static lindy_traj_t g_traj;
static lindy_cycle_model_t g_cm;
static lindy_cycle_t g_cy;
static lindy_kin_t g_kin;
static uint8_t g_pix[LINDY_CYCLE_WINDOWS][ROI * ROI];
static lindy_real_t g_q_home[LINDY_NQ_MAX];

/* The windows the cycle asked for, by the cycle they are for. */
static struct {
    int valid, nwin;
    int placed[LINDY_CYCLE_WINDOWS];
    lindy_roipred_t roi[LINDY_CYCLE_WINDOWS];
} g_req[LINDY_CYCLE_REQ_RING];

/* Model, camera, a hold at home and the encoders at home of robot p. */
static int use_robot(const lindy_robot_params_t *p)
{
    g_p = p;
    if (lindy_model_init(&g_m, p, NULL) != LINDY_OK) return -1;
    if (lindy_camera_init(&g_cam, &p->camera) != LINDY_OK) return -1;
    lindy_traj_spec_t spec;
    lindy_traj_spec_defaults(&spec);
    spec.type = LINDY_TRAJ_TYPE_HOLD;
    spec.hold_s = (lindy_real_t)0.1;
    const char *why = NULL;
    if (lindy_traj_init(&g_traj, &spec, p->home, &why) != LINDY_OK) return -1;
    if (lindy_kin_ikm(&g_m, p->home, &g_kin) != LINDY_OK) return -1;
    for (int i = 0; i < 4; i++) g_q_home[i] = g_kin.q[i];
    return 0;
}

static int setup(void **state)
{
    (void)state;
    return use_robot(&lindy_params_quattro);
}

static void model_defaults(lindy_cycle_model_t *cm) { test_cycle_model(cm, &g_m, &g_cam, &g_traj); }

static void start(void)
{
    model_defaults(&g_cm);
    assert_int_equal(lindy_cycle_init(&g_cm, &g_cy), LINDY_OK);
    assert_int_equal(lindy_cycle_booted(&g_cy, 0), LINDY_OK);
    memset(g_req, 0, sizeof g_req);
}

/* The rod of the request, seen at the true pose (home): 4 x 4 samples a pixel, dark between
 * its two contour lines, the left one moved widen_px outward (another body's border). */
static void render_widened(const lindy_roipred_t *asked, uint8_t *pix, double widen_px)
{
    lindy_roipred_t truth;
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &g_cm.roi, g_p->home, asked->leg, asked->rod,
                                       (lindy_real_t)0.5, &g_kin, &truth),
                     LINDY_OK);
    /* the true contours' interpretation planes (1.97-1.98), imaged as lines near this window */
    const double cu = asked->x + 0.5 * ROI, cv = asked->y + 0.5 * ROI;
    lindy_real_t line[2][3];
    double s0[2];
    for (int s = 0; s < 2; s++) {
        assert_int_equal(lindy_camera_plane_to_pixel_line(&g_cam, truth.n[s], (lindy_real_t)cu, (lindy_real_t)cv, (lindy_real_t)ROI,
                                                          line[s]),
                         LINDY_OK);
        s0[s] = (double)line[s][0] * cu + (double)line[s][1] * cv + (double)line[s][2];
    }
    for (int r = 0; r < ROI; r++)
        for (int c = 0; c < ROI; c++) {
            int in = 0;
            for (int i = 0; i < 16; i++) {
                const double u = asked->x + c + (i % 4 + 0.5) / 4, v = asked->y + r + (i / 4 + 0.5) / 4;
                int inside = 1;
                for (int s = 0; s < 2; s++) {
                    const double d = (double)line[s][0] * u + (double)line[s][1] * v + (double)line[s][2];
                    const double w = s == 0 ? widen_px : 0;
                    inside &= s0[s] > 0 ? d > -w : d < w;
                }
                in += inside;
            }
            pix[r * ROI + c] = (uint8_t)(220 - (200 * in) / 16);
        }
}

static void render(const lindy_roipred_t *asked, uint8_t *pix) { render_widened(asked, pix, 0); }

/* Inputs of a healthy cycle k: exact encoders, drives as told, the frame its request asked for. */
static void inputs(long k, int enabled, int with_frame, lindy_cycle_in_t *in)
{
    memset(in, 0, sizeof *in);
    in->t_us = (int64_t)k * LINDY_PERIOD_US;
    memcpy(in->q, g_q_home, sizeof in->q);
    in->all_seen = 1;
    in->drives_enabled = enabled;
    in->drives_off = !enabled;
    in->sync_gap_us = in->setpoint_age_us = LINDY_PERIOD_US;
    const int slot = (int)(k % LINDY_CYCLE_REQ_RING);
    int n = 0;
    for (int w = 0; with_frame && g_req[slot].valid && w < g_req[slot].nwin; w++) {
        if (!g_req[slot].placed[w]) continue;
        render(&g_req[slot].roi[w], g_pix[n]);
        in->frame[n].present = 1;
        in->frame[n].cycle = k;
        in->frame[n].window = w;
        in->frame[n].pixels = g_pix[n];
        in->frame[n].x = g_req[slot].roi[w].x;
        in->frame[n].y = g_req[slot].roi[w].y;
        in->frame[n].w = in->frame[n].h = ROI;
        in->frame[n].exposure_start_us = in->t_us;
        in->frame[n].exposure_end_us = in->t_us + 500;
        n++;
    }
    g_req[slot].valid = 0;
}

static void finite_out(const lindy_cycle_out_t *o)
{
    for (int i = 0; i < 4; i++) assert_true(isfinite(o->tau[i]));
    if (o->act == LINDY_ACT_TORQUE_OFF || o->act == LINDY_ACT_NONE)
        for (int i = 0; i < 4; i++) assert_true(o->tau[i] == 0);
}

/* One cycle; the request it makes is kept for its frame two cycles on. */
static void step(lindy_cycle_in_t *in, lindy_cycle_out_t *o)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_cycle_step(&g_cm, &g_cy, in, o));
    assert_int_equal(rc, LINDY_OK);
    finite_out(o);
    const long k = g_cy.k - 1;
    if (o->roi_request) {
        const int slot = (int)((k + 2) % LINDY_CYCLE_REQ_RING);
        g_req[slot].valid = 1;
        g_req[slot].nwin = o->roi_request;
        for (int w = 0; w < o->roi_request; w++) {
            g_req[slot].placed[w] = o->roi_placed[w];
            g_req[slot].roi[w] = o->roi[w];
        }
    }
}

/* Runs healthy cycles until the state is `want` (bounded); returns the cycles run. */
static int run_to(lindy_sm_state_t want, int max, int enabled_from)
{
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    for (int n = 0; n < max; n++) {
        if (g_cy.sm.state == want) return n;
        inputs(g_cy.k, g_cy.k >= enabled_from, 1, &in);
        step(&in, &o);
    }
    fail_msg("state %s not reached in %d cycles (at %s)", lindy_sm_state_name(want), max, lindy_sm_state_name(g_cy.sm.state));
    return -1;
}

/* The cycle of model cm from boot to READY on healthy inputs. */
static void ready(const lindy_cycle_model_t *cm)
{
    assert_int_equal(lindy_cycle_init(cm, &g_cy), LINDY_OK);
    assert_int_equal(lindy_cycle_booted(&g_cy, 0), LINDY_OK);
    memset(g_req, 0, sizeof g_req);
    run_to(LINDY_SM_READY, 300, 5);
}

/* A fresh cycle brought to `want` with healthy inputs, the drives enabled from cycle 5. */
static void start_in(lindy_sm_state_t want)
{
    start();
    run_to(want, 300, 5);
}

/* INIT while the drives enable, READY on the estimate, RUN after the approach and settling,
 * READY when the trajectory is over, done after the duration; every frame fitted. */
/* A duration shorter than the plan does not cut the trajectory: RUN lasts all of it, and the run
 * is over only after the approach, the settle, the trajectory and the hold. */
static void test_short_duration_never_cuts(void **state)
{
    (void)state;
    model_defaults(&g_cm);
    g_cm.duration_us = 10000;
    assert_int_equal(lindy_cycle_init(&g_cm, &g_cy), LINDY_OK);
    assert_int_equal(lindy_cycle_booted(&g_cy, 0), LINDY_OK);
    memset(g_req, 0, sizeof g_req);
    run_to(LINDY_SM_READY, 50, 10);
    const int64_t t_ready = g_cy.t_ready_us;
    run_to(LINDY_SM_RUN, 200, 0);
    const long run_k = g_cy.k;
    run_to(LINDY_SM_READY, 200, 0);
    const double traj_s = (double)lindy_traj_duration(&g_traj);
    assert_true((double)(g_cy.k - run_k) * LINDY_PERIOD_S >= traj_s - LINDY_PERIOD_S);
    const double plan_s = (double)g_cy.approach_s + (double)g_cm.settle_s + traj_s + (double)g_cm.hold_s;
    assert_true(g_cy.t_end_us - t_ready >= (int64_t)(plan_s * 1e6));
    assert_false(lindy_cycle_done(&g_cy, g_cy.t_end_us - LINDY_PERIOD_US));
    assert_true(lindy_cycle_done(&g_cy, g_cy.t_end_us));
}

static void test_boot_to_done(void **state)
{
    (void)state;
    start();
    assert_int_equal(g_cy.sm.state, LINDY_SM_INIT);
    run_to(LINDY_SM_READY, 50, 10);
    assert_true(g_cy.k >= 10);
    run_to(LINDY_SM_RUN, 200, 0);
    const long run_k = g_cy.k;
    run_to(LINDY_SM_READY, 200, 0);
    assert_true(g_cy.finished);
    assert_true(g_cy.k - run_k >= 45); /* the 0.1 s hold trajectory */
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    while (!lindy_cycle_done(&g_cy, (int64_t)g_cy.k * LINDY_PERIOD_US)) {
        assert_true(g_cy.k < 1000);
        inputs(g_cy.k, 1, 1, &in);
        step(&in, &o);
        assert_int_equal(o.act, LINDY_ACT_HOLD);
    }
    assert_int_equal(g_cy.sm.fault.cause, LINDY_CAUSE_NONE);
    assert_true(g_cy.frames > 200);
    assert_int_equal(g_cy.losses, 0);
    assert_int_equal(g_cy.fit_errors, 0);
    /* the estimate on the true pose, the ROI predictions on the rods */
    /* The estimate near the true pose and the windows on the rods. This plant does not move
     * under the law's torques, so the commanded acceleration the observer takes as its prior
     * is wrong here and leaves some 0.2 mm and 1.5 mrad (measured). */
    for (int j = 0; j < 3; j++) assert_true(fabs((double)(g_cy.obs.x[j] - lindy_params_quattro.home[j])) < 5e-4);
    assert_true(fabs((double)(g_cy.obs.x[3] - lindy_params_quattro.home[3])) < 4e-3);
    assert_true(o.frame_fitted && o.frame_pred_err_px < 0.15);
}

/* A NaN in the law's output is replaced by zero torque, latched as the first cause, and the
 * controlled stop ends SAFE; no output of any cycle is non-finite (step() checks). */
static void test_nan_never_reaches_the_output(void **state)
{
    (void)state;
    start_in(LINDY_SM_RUN);
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    inputs(g_cy.k, 1, 1, &in);
    in.nan_mask = 1 << 2;
    step(&in, &o);
    assert_true(o.nan_guarded && o.nan_first);
    for (int i = 0; i < 4; i++) assert_true(o.tau[i] == 0);
    assert_int_equal(g_cy.sm.fault.cause, LINDY_CAUSE_NONFINITE);
    assert_int_equal(o.state, LINDY_SM_STOPPING);
    int n = 0;
    while (g_cy.sm.state != LINDY_SM_SAFE && n++ < 20) {
        inputs(g_cy.k, 1, 1, &in);
        in.drives_off = g_cy.sm.off_requested_us >= 0;
        in.nan_mask = 0xF; /* NaNs every cycle after: never out */
        step(&in, &o);
    }
    assert_int_equal(g_cy.sm.state, LINDY_SM_SAFE);
    assert_int_equal(o.act, LINDY_ACT_TORQUE_OFF);
}

/* A missing frame costs one update and no stop; eight missing degrade to encoder-only, frames
 * coming back end it, and 0.2 s without frames stops on the camera. */
static void test_missing_frames_degrade_and_recover(void **state)
{
    (void)state;
    start_in(LINDY_SM_READY);
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    const long frames0 = g_cy.frames;
    inputs(g_cy.k, 1, 0, &in);
    step(&in, &o);
    assert_false(o.frame_fitted);
    assert_int_equal(g_cy.frames, frames0);
    assert_false(g_cy.sm.degraded);
    /* a frame of a cycle whose prediction the ring no longer holds is not fitted */
    inputs(g_cy.k, 1, 1, &in);
    in.frame[0].cycle = g_cy.k - LINDY_CYCLE_REQ_RING;
    step(&in, &o);
    assert_false(o.frame_fitted);
    for (int n = 0; n < 10; n++) {
        inputs(g_cy.k, 1, 0, &in);
        step(&in, &o);
    }
    assert_true(g_cy.sm.degraded);
    assert_int_equal(g_cy.sm.state, LINDY_SM_READY);
    for (int n = 0; n < 3; n++) {
        inputs(g_cy.k, 1, 1, &in);
        step(&in, &o);
    }
    assert_false(g_cy.sm.degraded);
    assert_int_equal(g_cy.sm.fault.cause, LINDY_CAUSE_NONE);
    for (int n = 0; n < 150 && g_cy.sm.fault.cause == LINDY_CAUSE_NONE; n++) {
        inputs(g_cy.k, 1, 0, &in);
        step(&in, &o);
    }
    assert_int_equal(g_cy.sm.fault.cause, LINDY_CAUSE_CAMERA);
}

/* A stale encoder is carried forward with its last rate, not held. */
static void test_stale_encoder_carried_forward(void **state)
{
    (void)state;
    start();
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    const lindy_real_t rate = (lindy_real_t)1e-4; /* rad per cycle on motor 1, drives still disabled */
    for (int n = 0; n < 3; n++) {
        inputs(g_cy.k, 0, 0, &in);
        in.q[1] += rate * (lindy_real_t)n;
        step(&in, &o);
    }
    inputs(g_cy.k, 0, 0, &in);
    in.q[1] += rate; /* the value held from the last TPDO */
    in.stale_mask = 1 << 1;
    step(&in, &o);
    assert_true(fabs((double)(o.q[1] - (g_q_home[1] + 3 * rate))) < 1e-12);
    assert_true(fabs((double)(o.q[0] - g_q_home[0])) < 1e-15);
    assert_int_equal(g_cy.sm.state, LINDY_SM_INIT);
}

/* The encoder rows are left out of the observer's update in a cycle with a stale encoder and
 * in the one after (its single sample may be the late one), and come back after that. */
static void test_no_fusion_on_stale_or_after(void **state)
{
    (void)state;
    start_in(LINDY_SM_READY);
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    int rows[4];
    for (int n = 0; n < 4; n++) {
        inputs(g_cy.k, 1, 1, &in);
        if (n == 1) in.stale_mask = 1 << 3;
        step(&in, &o);
        assert_true(o.frame_fitted);
        rows[n] = g_cy.obs.stats.rows;
    }
    assert_int_equal(rows[1], rows[0] - 4);
    assert_int_equal(rows[2], rows[0] - 4);
    assert_int_equal(rows[3], rows[0]);
}

/* A drive fault cuts torque at once; the outputs say torque off from then on. */
static void test_drive_fault_in_run(void **state)
{
    (void)state;
    start_in(LINDY_SM_RUN);
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    inputs(g_cy.k, 1, 1, &in);
    in.drive_fault = 1;
    in.drive_node = 3;
    step(&in, &o);
    assert_int_equal(g_cy.sm.fault.cause, LINDY_CAUSE_DRIVE);
    assert_int_equal(o.act, LINDY_ACT_TORQUE_OFF);
    inputs(g_cy.k, 1, 1, &in);
    in.drives_off = 1;
    step(&in, &o);
    assert_int_equal(o.state, LINDY_SM_SAFE);
}

/* K^-T n for the camera's pinhole: the pixel line of a unit normal, |K^T line| = 1 (ctc_edge.h). */
static void pixel_line(const lindy_real_t n[3], double line[3])
{
    const lindy_camera_params_t *p = &g_cam.p;
    line[0] = (double)n[0] / (double)p->fx;
    line[1] = (double)n[1] / (double)p->fy;
    line[2] = (double)n[2] - (double)p->cx * line[0] - (double)p->cy * line[1];
}

/* ES on measured edges (cycle.h): after each fitted frame, the virtual robot's edges at the
 * observer's estimate of the frame's instant plus the offset the cycle keeps are the lines
 * fitted in that frame (refitted here), of the rod the ROI saw; the law's input carries every
 * leg once its first ROI is in; with the observer's edges (ESTIMATE) it carries none; a leg
 * whose frames stop is dropped after LINDY_CYCLE_EDGE_AGE_MAX cycles. */
static void test_es_takes_the_measured_edges(void **state)
{
    (void)state;
    for (int mode = 0; mode < 2; mode++) {
        model_defaults(&g_cm);
        g_cm.ctc.space = LINDY_CTC_ES;
        g_cm.es_edges = mode ? LINDY_CYCLE_ES_ESTIMATE : LINDY_CYCLE_ES_MEASURED;
        ready(&g_cm);
        lindy_cycle_in_t in;
        lindy_cycle_out_t o;
        int checked = 0, rods_seen = 0;
        double worst = 0, largest_off = 0;
        for (int n = 0; n < 24; n++) {
            inputs(g_cy.k, 1, 1, &in);
            const lindy_roipred_t roi = g_req[g_cy.k % LINDY_CYCLE_REQ_RING].roi[0];
            step(&in, &o);
            assert_int_equal(o.law_rc, LINDY_OK);
            assert_true(o.frame_fitted && o.frame_sides == 2);
            if (mode) {
                assert_int_equal(o.meas.edge_legs, 0);
                assert_int_equal(g_cy.edge_seen[roi.leg].cycle, -1);
                continue;
            }
            if (n >= LINDY_CTL_NQ) assert_int_equal(o.meas.edge_legs, 0xF);
            assert_true(o.meas.edge_legs & (1 << roi.leg));
            assert_int_equal(o.meas.edge_rod[roi.leg], roi.rod);
            assert_int_equal(g_cy.edge_seen[roi.leg].cycle, g_cy.k - 1);
            rods_seen |= 1 << roi.rod;
            /* the frame's lines, fitted again, against the virtual edges plus the kept offset */
            lindy_edge_result_t fit;
            const lindy_roi_t win = { g_pix[0], in.frame[0].x, in.frame[0].y, ROI, ROI };
            assert_int_equal(lindy_edge_fit(&g_cam, &win, (const lindy_real_t(*)[3])roi.pred, &g_cm.edge, &fit), LINDY_OK);
            lindy_real_t x[4], xd[4];
            const lindy_real_t zero[4] = { 0, 0, 0, 0 };
            lindy_obs_predict(&g_cy.obs, (in.frame[0].exposure_start_us + in.frame[0].exposure_end_us) / 2, zero, x, xd);
            assert_int_equal(lindy_kin_state(&g_m, x, zero, zero, &g_kin), LINDY_OK);
            lindy_edge_kin_t ek;
            assert_int_equal(lindy_rod_edges(&g_m, &g_cam, &g_kin, roi.leg, roi.rod, &ek), LINDY_OK);
            for (int s = 0; s < 2; s++) {
                double lv[3], lm[3];
                pixel_line(ek.n[s], lv);
                pixel_line(fit.side[s].n, lm);
                const double sg = lm[0] * lv[0] + lm[1] * lv[1] > 0 ? 1 : -1;
                for (int i = 0; i < 3; i++) {
                    const double off = (double)o.meas.edge_off[6 * roi.leg + 3 * s + i];
                    worst = fmax(worst, fabs(lv[i] + off - sg * lm[i]) / fabs(lv[2]));
                    largest_off = fmax(largest_off, fabs(off) / fabs(lv[2]));
                }
            }
            checked++;
        }
        if (mode) continue;
        print_message("ES measured edges: %d frames, virtual + offset - fitted line worst %.2e (offsets up to %.2e), "
                      "relative to the line\n", checked, worst, largest_off);
        assert_int_equal(checked, 24);
        assert_int_equal(rods_seen, 3);  /* the schedule alternates the rods, and the law follows */
        assert_true(largest_off > 1e-7); /* the fit's own error: the offsets are not the zero of the old law */
        assert_true(worst < 1e-3 * largest_off);
        /* no frames: every leg falls back to the virtual edges once its last ROI is too old */
        for (int n = 0; n <= LINDY_CYCLE_EDGE_AGE_MAX; n++) {
            inputs(g_cy.k, 1, 0, &in);
            step(&in, &o);
        }
        assert_int_equal(o.meas.edge_legs, 0);
    }
}

/* The end-effector sample of cycle k: the pose of motion x(t) = home + v t + a t^2 / 2 (t from
 * t0) at the sensor's instant, latency_us before the cycle's. */
static void ee_sample(lindy_cycle_in_t *in, int64_t t0, int64_t latency_us, const double v[4], const double a[4])
{
    in->ee_valid = 1;
    in->ee_t_us = in->t_us - latency_us;
    const double t = 1e-6 * (double)(in->ee_t_us - t0);
    for (int i = 0; i < 4; i++) in->ee_pose[i] = (lindy_real_t)((double)lindy_params_quattro.home[i] + v[i] * t + 0.5 * a[i] * t * t);
}

/* The commanded pose acceleration the cycle kept before its last step, integrated exactly from
 * t0 to t1: linear between the commands' instants, held beyond the newest (cycle.h). */
static void commands_integral(int64_t t0, int64_t t1, double out[4])
{
    for (int i = 0; i < 4; i++) out[i] = 0;
    const int n = g_cy.acc_count - 1, last = g_cy.acc_next - 1; /* without the step's own command */
    for (int k = 0; k < n; k++) {
        const int j = (last - n + k + 2 * LINDY_CYCLE_ACC_HIST) % LINDY_CYCLE_ACC_HIST;
        const int jn = (j + 1) % LINDY_CYCLE_ACC_HIST;
        const int64_t a = g_cy.acc_hist[j].t_us, b = k + 1 < n ? g_cy.acc_hist[jn].t_us : INT64_MAX;
        const int64_t lo = a > t0 ? a : t0, hi = b < t1 ? b : t1;
        if (hi <= lo) continue;
        for (int i = 0; i < 4; i++) {
            const double fa = (double)g_cy.acc_hist[j].a[i], fb = k + 1 < n ? (double)g_cy.acc_hist[jn].a[i] : fa;
            const double wl = b == INT64_MAX ? 0 : (double)(lo - a) / (double)(b - a);
            const double wh = b == INT64_MAX ? 0 : (double)(hi - a) / (double)(b - a);
            out[i] += 1e-6 * (double)(hi - lo) * 0.5 * ((fa + wl * (fb - fa)) + (fa + wh * (fb - fa)));
        }
    }
}

/* EE on a pose sensor (cycle.h): no velocity comes in; the law's velocity is the samples' own.
 * With gains so low that the commands are small (the approach's), a motion of constant
 * acceleration gives the velocity of the window's mean instant, (ee_window - 1) / 2 periods
 * before the newest sample (the filter's documented delay), plus the commands over the carry.
 * With the default gains the same, the commands now large. A sensor silent for
 * LINDY_CYCLE_EE_SILENT cycles hands the law back to the observer. */
static void test_ee_velocity_from_the_samples(void **state)
{
    (void)state;
    const double v[4] = { 0.2, -0.1, 0.05, 0.5 }, acc[4] = { 2.0, -1.0, 0.5, 5.0 };
    const int64_t lat = 4000;
    for (int gains = 0; gains < 2; gains++) {
        model_defaults(&g_cm);
        g_cm.ctc.space = LINDY_CTC_EE;
        if (!gains) g_cm.ctc.omega_radps = (lindy_real_t)1e-3;
        ready(&g_cm);
        lindy_cycle_in_t in;
        lindy_cycle_out_t o;
        const int64_t t0 = (int64_t)g_cy.k * LINDY_PERIOD_US;
        const int n = LINDY_CYCLE_EE_WINDOW;
        double worst_v = 0, worst_x = 0;
        for (int c = 0; c < 3 * n; c++) {
            inputs(g_cy.k, 1, 1, &in);
            ee_sample(&in, t0, lat, v, acc);
            step(&in, &o);
            assert_int_equal(o.law_rc, LINDY_OK);
            if (c < n) continue;
            const int64_t t_s = in.ee_t_us, t_c = t_s - (int64_t)(n - 1) * LINDY_PERIOD_US / 2;
            const int64_t t_apply = in.t_us + g_cm.lead_us;
            double ia[4], ip[4] = { 0, 0, 0, 0 };
            commands_integral(t_c, t_apply, ia);
            /* the pose: the second integral of the commands, from the sample on (midpoints of 10 us) */
            for (int64_t t = t_s; t < t_apply; t += 10) {
                double im[4];
                commands_integral(t_c, t + 5, im);
                for (int i = 0; i < 4; i++) ip[i] += 1e-5 * im[i];
            }
            for (int i = 0; i < 4; i++) {
                const double vc = v[i] + acc[i] * 1e-6 * (double)(t_c - t0);
                worst_v = fmax(worst_v, fabs((double)o.meas.xd[i] - (vc + ia[i])) / fabs(acc[i] * 1e-6 * (double)(t_apply - t_c)));
                worst_x = fmax(worst_x, fabs((double)o.meas.x[i] - ((double)in.ee_pose[i] + vc * 1e-6 * (double)(t_apply - t_s) + ip[i])));
            }
        }
        print_message("EE (%s commands): velocity against the samples' at the window's mean (plus the commands) worst %.2e "
                      "of the acceleration over the carry; pose %.2e\n", gains ? "the law's" : "nil", worst_v, worst_x);
        /* a filter of twice the delay, or a velocity carried without the commands, is off by 1 */
        assert_true(worst_v < 1e-6);
        assert_true(worst_x < 1e-8);
    }
    /* silent: the observer's estimate again (the robot stands at home, the samples moved away) */
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    for (int c = 0; c <= LINDY_CYCLE_EE_SILENT; c++) {
        inputs(g_cy.k, 1, 1, &in);
        step(&in, &o);
    }
    for (int i = 0; i < 3; i++) assert_true(fabs((double)(o.meas.x[i] - lindy_params_quattro.home[i])) < 1e-3);
    assert_true(fabs((double)o.meas.xd[0]) < 0.05);
}

/* Simultaneous acquisition: every cycle asks for one window per leg, all in one exposure; their
 * frames are all fitted, and the observer makes one update on the four; a cycle without frames
 * makes none. At rest at home the estimate stays within 0.78 mm of the pose: this file's
 * two-level rendering of the contours biases the estimate by some hundreds of um (0.2 mm
 * sequentially at READY), so the bound catches a doubling, not the observer's accuracy, which
 * tests/tools/observe_test.sh holds on the plant's rendered images. */
static void test_simultaneous_windows(void **state)
{
    (void)state;
    model_defaults(&g_cm);
    g_cm.acquisition = LINDY_CYCLE_SIMULTANEOUS;
    g_cm.obs.rois_per_update = LINDY_CTL_NQ;
    g_cm.obs.window = 2 * LINDY_CTL_NQ;
    ready(&g_cm);
    assert_int_equal(g_cy.sm.state, LINDY_SM_READY);
    lindy_cycle_in_t in;
    lindy_cycle_out_t o;
    double worst = 0;
    for (int n = 0; n < 20; n++) {
        inputs(g_cy.k, 1, n != 10, &in);
        const long updates = g_cy.obs.stats.updates, rois = g_cy.obs.stats.rois;
        step(&in, &o);
        assert_int_equal(o.roi_request, LINDY_CTL_NQ);
        for (int w = 0; w < LINDY_CTL_NQ; w++) {
            assert_true(o.roi_placed[w]);
            assert_int_equal(o.roi[w].leg, w);
        }
        if (n == 10) {
            /* no frames: nothing fitted, no update */
            assert_int_equal(o.frame_fitted, 0);
            assert_int_equal(g_cy.obs.stats.updates, updates);
            continue;
        }
        assert_int_equal(o.frame_fitted, LINDY_CTL_NQ);
        assert_int_equal(o.frame_sides, 2 * LINDY_CTL_NQ);
        assert_int_equal(o.frame_lost, 0);
        assert_int_equal(g_cy.obs.stats.rois, rois + LINDY_CTL_NQ);
        assert_int_equal(g_cy.obs.stats.updates, updates + 1);
        for (int j = 0; j < 3; j++) worst = fmax(worst, fabs((double)(g_cy.obs.x[j] - lindy_params_quattro.home[j])));
    }
    print_message("simultaneous at rest: worst position error %.1f um\n", 1e6 * worst);
    assert_true(worst < 1.5e-3);
}

/* Occlusion (cycle.h): a frame whose left contour lies 3 px outward, as an occluder's border
 * does, has its left side dropped by a 2 px gate; a frame whose whole rod lies 3 px off (a
 * prediction that lags) keeps both sides. A window with no side left is lost; with regrab the
 * request made in that cycle goes to the same leg's other rod, in place of the leg whose turn it
 * was, and a lost re-grab is not asked again. Without the gate the widened contour is taken. */
static void test_gate_and_regrab(void **state)
{
    (void)state;
    for (int gate = 0; gate < 2; gate++) {
        model_defaults(&g_cm);
        g_cm.gate_px = gate ? 2 : 0;
        g_cm.regrab = 1;
        ready(&g_cm);
        lindy_cycle_in_t in;
        lindy_cycle_out_t o;
        inputs(g_cy.k, 1, 1, &in);
        render_widened(&g_req[g_cy.k % LINDY_CYCLE_REQ_RING].roi[0], g_pix[0], 3);
        step(&in, &o);
        assert_int_equal(o.frame_fitted, 1);
        assert_int_equal(o.frame_gated, gate);
        assert_int_equal(o.frame_sides, 2 - gate);
        assert_int_equal(o.roi_regrab[0], 0);
        if (!gate) continue;
        /* the whole rod 3 px off: the pair's width is right, both sides kept */
        inputs(g_cy.k, 1, 1, &in);
        const lindy_roipred_t *pr = &g_req[g_cy.k % LINDY_CYCLE_REQ_RING].roi[0];
        const double a = (double)pr->pred[0][0], b = (double)pr->pred[0][1], n = sqrt(a * a + b * b);
        in.frame[0].x += (int)lround(3 * a / n);
        in.frame[0].y += (int)lround(3 * b / n);
        step(&in, &o);
        assert_int_equal(o.frame_gated, 0);
        assert_int_equal(o.frame_sides, 2);
        /* no frame: lost, and the leg asked again on its other rod */
        inputs(g_cy.k, 1, 1, &in);
        const lindy_roipred_t shown = g_req[g_cy.k % LINDY_CYCLE_REQ_RING].roi[0];
        memset(g_pix[0], 220, sizeof g_pix[0]);
        step(&in, &o);
        assert_int_equal(o.frame_lost, 1);
        assert_int_equal(o.roi_regrab[0], 1);
        assert_int_equal(o.roi[0].leg, shown.leg);
        assert_int_equal(o.roi[0].rod, 1 - shown.rod);
        assert_int_equal(g_cy.regrabs, 1);
        /* the next cycle's request is the round-robin again */
        inputs(g_cy.k, 1, 1, &in);
        step(&in, &o);
        assert_int_equal(o.roi_regrab[0], 0);
        assert_int_equal(o.roi[0].leg, (int)((g_cy.k + 1) % LINDY_CTL_NQ));
        /* the re-grab's own frame, lost too, is not asked again */
        inputs(g_cy.k, 1, 1, &in);
        memset(g_pix[0], 220, sizeof g_pix[0]);
        step(&in, &o);
        assert_int_equal(o.frame_lost, 1);
        assert_int_equal(o.roi_regrab[0], 0);
        assert_int_equal(g_cy.regrabs, 1);
    }
}

/* The Delta (vision/rod.h): the sequential windows go round its three parallelogram legs only,
 * never to the screw leg; simultaneous acquisition gives that leg the unfitted placeholder. The
 * tool angle, which no rod shows, comes from the screw motor's encoder (fusion), so the estimate
 * at rest is home in all four coordinates. */
static void test_delta_sees_its_parallelograms(void **state)
{
    (void)state;
    assert_int_equal(use_robot(&lindy_params_delta), 0);
    for (int simultaneous = 0; simultaneous < 2; simultaneous++) {
        model_defaults(&g_cm);
        if (simultaneous) {
            g_cm.acquisition = LINDY_CYCLE_SIMULTANEOUS;
            g_cm.obs.rois_per_update = LINDY_CTL_NQ;
            g_cm.obs.window = 2 * LINDY_CTL_NQ;
        }
        ready(&g_cm);
        assert_int_equal(g_cy.sm.state, LINDY_SM_READY);
        assert_int_equal(g_cy.nseen, 3);
        lindy_cycle_in_t in;
        lindy_cycle_out_t o;
        int visits[4] = { 0, 0, 0, 0 };
        const long unplaced = g_cy.unplaced;
        double worst = 0, worst_th = 0;
        for (int n = 0; n < 24; n++) {
            inputs(g_cy.k, 1, 1, &in);
            step(&in, &o);
            assert_int_equal(o.roi_request, simultaneous ? LINDY_CTL_NQ : 1);
            for (int w = 0; w < o.roi_request; w++) {
                if (simultaneous && w == 3) {
                    assert_false(o.roi_placed[w]);
                    continue;
                }
                assert_true(o.roi_placed[w]);
                assert_true(o.roi[w].leg >= 0 && o.roi[w].leg < 3);
                visits[o.roi[w].leg]++;
            }
            for (int j = 0; j < 3; j++) worst = fmax(worst, fabs((double)(g_cy.obs.x[j] - g_p->home[j])));
            worst_th = fmax(worst_th, fabs((double)(g_cy.obs.x[3] - g_p->home[3])));
        }
        assert_int_equal(g_cy.unplaced, unplaced); /* the screw leg's placeholder is not a window lost */
        assert_int_equal(visits[3], 0);
        for (int l = 0; l < 3; l++) assert_int_equal(visits[l], simultaneous ? 24 : 8);
        print_message("delta %s at rest: worst position error %.1f um, angle %.2g rad\n",
                      simultaneous ? "simultaneous" : "sequential", 1e6 * worst, worst_th);
        assert_true(worst < (simultaneous ? 1.4e-3 : 6e-4)); /* measured 665 and 298 um */
        assert_true(worst_th < 1e-3);
    }
    /* neither a window nor a push for the screw leg */
    lindy_edge_result_t fit;
    lindy_roipred_t pr;
    memset(&fit, 0, sizeof fit);
    assert_int_equal(lindy_obs_push(&g_cy.obs, 3, 0, 0, &fit), LINDY_ERR_ARG);
    assert_int_equal(lindy_roi_predict(&g_m, &g_cam, &g_cm.roi, g_p->home, 3, 0, (lindy_real_t)0.5, &g_kin, &pr), LINDY_ERR_ARG);
    assert_int_equal(lindy_rod_count(&g_m, 3), 0);
    assert_int_equal(lindy_rod_count(&g_m, 2), 2);
    assert_int_equal(lindy_rod_count(&g_m, 4), 0);
    assert_int_equal(use_robot(&lindy_params_quattro), 0);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    lindy_cycle_model_t cm;
    model_defaults(&cm);
    cm.period_us = 0;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.traj = NULL;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.obs.window = 0;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.es_edges = (lindy_cycle_es_edges_t)2;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.ee_window = LINDY_EE_RATE_MAX + 1;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    /* the observer must update once per exposure's windows: 4 simultaneous, 1 sequential */
    model_defaults(&cm);
    cm.acquisition = LINDY_CYCLE_SIMULTANEOUS;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.obs.rois_per_update = LINDY_CTL_NQ;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.acquisition = (lindy_cycle_acquisition_t)2;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.gate_px = -1;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    model_defaults(&cm);
    cm.regrab = 2;
    assert_int_equal(lindy_cycle_init(&cm, &g_cy), LINDY_ERR_ARG);
    assert_int_equal(lindy_cycle_init(&cm, NULL), LINDY_ERR_ARG);
    start();
    lindy_cycle_out_t o;
    assert_int_equal(lindy_cycle_step(&g_cm, &g_cy, NULL, &o), LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_short_duration_never_cuts),
        cmocka_unit_test(test_boot_to_done),
        cmocka_unit_test(test_nan_never_reaches_the_output),
        cmocka_unit_test(test_missing_frames_degrade_and_recover),
        cmocka_unit_test(test_stale_encoder_carried_forward),
        cmocka_unit_test(test_no_fusion_on_stale_or_after),
        cmocka_unit_test(test_drive_fault_in_run),
        cmocka_unit_test(test_es_takes_the_measured_edges),
        cmocka_unit_test(test_ee_velocity_from_the_samples),
        cmocka_unit_test(test_simultaneous_windows),
        cmocka_unit_test(test_gate_and_regrab),
        cmocka_unit_test(test_delta_sees_its_parallelograms),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
