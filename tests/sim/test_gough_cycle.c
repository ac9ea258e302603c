/* The Gough-Stewart through the controller's cycle (core/cycle/cycle.h,
 * cycle_se3.h) in the plant, on the HIL run's time line without its
 * transports: at cycle k the encoders give the state at t_k; the plant
 * then runs period k with the forces of cycle k - 1 (they latch at SYNC k),
 * and its camera exposes, over the period's first 0.5 ms, the windows the
 * cycle asked for two cycles before; cycle k fits them, and its forces act
 * over period k + 1. The cycle runs its plan (BOOT, INIT, READY, the
 * approach, the SE(3) circle, the hold) and its supervisor on what it
 * measures, as lindy-ctl runs it. Tracking is the plant's pose against the
 * reference at t_k; the observer's error its estimate against the plant. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "camera/render.h"
#include "cycle/cycle.h"
#include "kin/pose_se3.h"
#include "plant.h"
#include "../harness/plant_test_util.h"

#define P (&lindy_params_gough_stewart)
#define PERIOD_US 2000
#define EXPOSURE_US 500
#define RING 3
#define FAST_MEAN 67.9e-6 /* measured, the faster circle of test_unseen */

static lindy_model_t g_m;
static lindy_camera_t g_cam;
static lindy_cycle_model_t g_cm;
static lindy_cycle_t g_cy;
static lindy_traj_se3_t g_tr;
static lindy_cam_snapshot_t g_snaps[2];
static lindy_plant_capsule_t g_caps[LINDY_PLANT_MAX_CAPSULES];
/* the requests of the last cycles by the cycle they are for, and their images */
static struct {
    long cycle;
    int n;
    lindy_cam_window_t w[LINDY_CYCLE_WINDOWS];
    uint8_t pix[LINDY_CYCLE_WINDOWS][128 * 128];
} g_req[RING];

typedef struct {
    double size_m, speed_mps, amp[3]; /**< the SE(3) circle (traj/traj_se3.h), 4 laps */
    int blackout_from, blackout_to; /**< cycles of the run whose frames do not come (-1: none) */
    const lindy_plant_noise_t *noise;
    uint64_t seed;
} case_t;

typedef struct {
    double track_mean_m, track_max_m, track_max_rad, obs_mean_m, obs_max_m, obs_max_rad;
    long run_cycles, fitted, windows, nsat, law_errors;
    int finished, stopped;
    lindy_sm_state_t final_state;
    lindy_sm_cause_t cause;
} result_t;

static void setup_model(double size_m, double speed_mps, const double amp[3])
{
    assert_int_equal(lindy_model_init(&g_m, P, NULL), LINDY_OK);
    assert_int_equal(lindy_camera_init(&g_cam, &P->camera), LINDY_OK);
    const double home[3] = { P->home[0], P->home[1], P->home[2] };
    assert_int_equal(lindy_traj_se3_circle(&g_tr, home, size_m, speed_mps, 4, amp), 0);
    memset(&g_cm, 0, sizeof g_cm);
    g_cm.model = &g_m;
    g_cm.cam = &g_cam;
    g_cm.traj_se3 = &g_tr;
    lindy_edge_defaults(&g_cm.edge);
    lindy_roipred_defaults(&g_cm.roi);
    g_cm.ctc.space = LINDY_CTC_LCS;
    /* lindy-ctl's LCS gains for the Quattro (w = 60 rad/s, critically damped), the VVS of the loop test */
    g_cm.ctc_se3 = (lindy_ctc_se3_opts_t){ 60, 1, 1 };
    g_cm.vvs_se3 = (lindy_vvs_se3_opts_t){ 1, 1e-6 };
    g_cm.acquisition = LINDY_CYCLE_SIMULTANEOUS;
    lindy_sm_defaults(&g_cm.sm);
    for (int i = 0; i < LINDY_NQ_MAX; i++) g_cm.sm.torque_limit_nm[i] = 0; /* the law's */
    for (int i = 0; i < 3; i++) {
        g_cm.sm.work_min[i] = P->home[i] - 0.15;
        g_cm.sm.work_max[i] = P->home[i] + 0.15;
    }
    g_cm.period_us = PERIOD_US;
    /* the forces latch a period after the cycle and are held over the next: their middle */
    g_cm.lead_us = 3 * PERIOD_US / 2;
    g_cm.exposure_us = EXPOSURE_US;
    g_cm.duration_us = 1000000;
    g_cm.settle_s = 0.1;
    g_cm.hold_s = 0.1;
    g_cm.approach_min_s = 0.2;
    g_cm.approach_accel = 1;
}

static void run(const case_t *cs, result_t *res)
{
    memset(res, 0, sizeof *res);
    setup_model(cs->size_m, cs->speed_mps, cs->amp);
    assert_int_equal(lindy_cycle_init(&g_cm, &g_cy), LINDY_OK);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&P->camera, &ro);
    assert_non_null(r);
    lindy_plant_t *pl = test_plant_make(P, cs->noise);
    const int sub = (int)lround(1e-6 * PERIOD_US / lindy_plant_dt(pl));
    const int sub_exp = (int)lround(1e-6 * EXPOSURE_US / lindy_plant_dt(pl));
    for (int i = 0; i < RING; i++) g_req[i].cycle = -1;
    double tau[LINDY_MAX_LEGS] = { 0 };
    test_se3_score_t sc;
    memset(&sc, 0, sizeof sc);
    char err[256] = "";
    int off = 0; /* the drives have been told to stop producing torque, and have */
    assert_int_equal(lindy_cycle_booted(&g_cy, 0), LINDY_OK);
    for (long k = 0; k < 3000 && !lindy_cycle_done(&g_cy, (int64_t)k * PERIOD_US); k++) {
        const int64_t t_us = (int64_t)k * PERIOD_US;
        lindy_plant_state_t s;
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_cycle_in_t in;
        memset(&in, 0, sizeof in);
        in.t_us = t_us;
        for (int i = 0; i < g_m.nleg; i++) in.q[i] = (lindy_real_t)s.q[i], in.qd[i] = (lindy_real_t)s.qd[i];
        in.all_seen = 1;
        in.drives_enabled = k >= 5 && !off;
        in.drives_off = off;
        in.sync_gap_us = in.setpoint_age_us = PERIOD_US;
        /* period k: the forces of cycle k - 1, and the exposure of the windows asked for cycle k */
        test_plant_snapshot(pl, g_caps, &g_snaps[0], 0.0);
        for (int j = 0; j < sub; j++) {
            assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
            if (j + 1 == sub_exp) test_plant_snapshot(pl, g_caps, &g_snaps[1], 1e-6 * EXPOSURE_US);
        }
        const int slot = (int)(k % RING);
        const int dark = k >= cs->blackout_from && k < cs->blackout_to;
        if (g_req[slot].cycle == k && !dark) {
            for (int w = 0; w < g_req[slot].n; w++) {
                assert_int_equal(lindy_cam_render_roi(r, &g_req[slot].w[w], 0.0, 1e-6 * EXPOSURE_US, g_snaps, 2,
                                                      cs->seed * 1000003u + (uint64_t)k * 8 + (uint64_t)w, g_req[slot].pix[w]),
                                 LINDY_CAM_OK);
                in.frame[w].present = 1;
                in.frame[w].cycle = k;
                in.frame[w].window = w;
                in.frame[w].pixels = g_req[slot].pix[w];
                in.frame[w].x = g_req[slot].w[w].x, in.frame[w].y = g_req[slot].w[w].y;
                in.frame[w].w = g_req[slot].w[w].w, in.frame[w].h = g_req[slot].w[w].h;
                in.frame[w].exposure_start_us = t_us;
                in.frame[w].exposure_end_us = t_us + EXPOSURE_US;
            }
        }
        lindy_cycle_out_t o;
        assert_int_equal(lindy_cycle_step(&g_cm, &g_cy, &in, &o), LINDY_OK);
        for (int i = 0; i < g_m.nleg; i++) tau[i] = (double)o.tau[i];
        off |= o.act == LINDY_ACT_TORQUE_OFF;
        if (o.law_rc != LINDY_OK) res->law_errors++;
        if (o.state == LINDY_SM_STOPPING || o.state == LINDY_SM_SAFE || o.state == LINDY_SM_FAULT) res->stopped = 1;
        if (o.state == LINDY_SM_SAFE || o.state == LINDY_SM_FAULT) break;
        /* the windows of cycle k + 2 */
        const int next = (int)((k + 2) % RING);
        g_req[next].cycle = o.roi_request ? k + 2 : -1;
        g_req[next].n = o.roi_request;
        for (int w = 0; w < o.roi_request; w++) {
            g_req[next].w[w] = (lindy_cam_window_t){ o.roi[w].x, o.roi[w].y, o.roi[w].w, o.roi[w].h };
            res->windows++;
        }
        res->fitted += o.frame_fitted;
        if (o.state_before == LINDY_SM_RUN && o.act == LINDY_ACT_TRACK) {
            lindy_se3_motion_t ref, est;
            lindy_cycle_se3_reference(&g_cm, &g_cy, LINDY_ACT_TRACK, t_us, &ref);
            lindy_cycle_se3_estimate(&g_cy, t_us, &est);
            test_se3_score(&sc, &s, &ref, &est);
            res->run_cycles++;
            res->nsat += o.law.nsaturated;
        }
    }
    res->finished = lindy_cycle_done(&g_cy, (int64_t)g_cy.k * PERIOD_US);
    res->final_state = g_cy.sm.state;
    res->cause = g_cy.sm.fault.cause;
    res->track_max_m = sc.track_max_m, res->obs_max_m = sc.obs_max_m;
    res->track_max_rad = sc.track_max_rad, res->obs_max_rad = sc.obs_max_rad;
    if (res->run_cycles) {
        res->track_mean_m = sc.sum_track_m / (double)res->run_cycles;
        res->obs_mean_m = sc.sum_obs_m / (double)res->run_cycles;
    }
    print_message("gough_stewart cycle: %s after %ld cycles (%ld tracking), cause %s; tracking mean %.1f um, max %.1f um, "
                  "%.2e rad; observer mean %.1f um, max %.1f um, %.2e rad; %ld of %ld windows fitted, %ld unplaced; "
                  "VVS steps %ld, refused %ld; %ld forces clamped\n",
                  res->finished ? "done" : "not done", g_cy.k, res->run_cycles, lindy_sm_cause_name(res->cause),
                  1e6 * res->track_mean_m, 1e6 * res->track_max_m, res->track_max_rad, 1e6 * res->obs_mean_m,
                  1e6 * res->obs_max_m, res->obs_max_rad, res->fitted, res->windows, g_cy.unplaced, g_cy.se3.vvs_steps,
                  g_cy.se3.vvs_errors, res->nsat);
    lindy_plant_destroy(pl);
    lindy_cam_renderer_destroy(r);
}

/* lindy-idm-check's circle: 0.1 m across at 1 m/s, turning 0.1 rad about each axis. */
static const double k_amp[3] = { 0.1, 0.1, 0.1 };

/* What the four-axis cycle has that this one leaves out is refused, not run. */
static void test_refusals(void **state)
{
    (void)state;
    setup_model(0.1, 1.0, k_amp);
    lindy_cycle_model_t m = g_cm;
    m.acquisition = LINDY_CYCLE_SEQUENTIAL;
    assert_int_equal(lindy_cycle_init(&m, &g_cy), LINDY_ERR_ARG);
    m = g_cm;
    m.ctc.space = LINDY_CTC_ES;
    assert_int_equal(lindy_cycle_init(&m, &g_cy), LINDY_ERR_ARG);
    m = g_cm;
    m.traj_se3 = NULL;
    assert_int_equal(lindy_cycle_init(&m, &g_cy), LINDY_ERR_ARG);
    m = g_cm;
    m.ctc_se3.torque_scale = 0;
    assert_int_equal(lindy_cycle_init(&m, &g_cy), LINDY_ERR_ARG);
    m = g_cm;
    m.vvs_se3.gain = 1.5;
    assert_int_equal(lindy_cycle_init(&m, &g_cy), LINDY_ERR_ARG);
    assert_int_equal(lindy_cycle_init(&g_cm, &g_cy), LINDY_OK);
    /* the law's limits: the ball screws' peak force on the legs */
    for (int i = 0; i < g_m.nleg; i++)
        assert_true(fabs((double)g_cy.sm.o.torque_limit_nm[i] - P->leg[i].act.peak_torque_nm * P->leg[i].act.gear_ratio) < 1e-9);
}

/* The circle from BOOT to the end of the hold, on the nominal plant. Bounds about twice the
 * measured: tracking mean 51.9 um, max 110.8 um, 1.74e-3 rad; observer mean 9.3 um, max 39.1 um. */
static void test_circle(void **state)
{
    (void)state;
    const case_t cs = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, -1, -1, NULL, 1 };
    result_t r;
    run(&cs, &r);
    assert_true(r.finished);
    assert_false(r.stopped);
    assert_int_equal(r.final_state, LINDY_SM_READY);
    assert_true(r.run_cycles > 700);
    assert_true(r.track_mean_m < 100e-6 && r.track_max_m < 220e-6 && r.track_max_rad < 3.5e-3);
    assert_true(r.obs_mean_m < 20e-6 && r.obs_max_m < 80e-6);
    assert_true(r.fitted > 0.99 * r.windows - 12);
    assert_int_equal(g_cy.unplaced, 0);
    assert_int_equal(r.law_errors, 0);
    assert_int_equal(r.nsat, 0);
}

/* Cases the cycle was not written on: the plant 10 % off in mass and 0.1 mm in geometry with
 * another noise seed (measured: tracking mean 158.6 um, the observer biased by 122.8 um on average),
 * and a larger, faster circle with other turns (measured: 67.9 um, max 119.7 um). Bounds about twice. */
static void test_unseen(void **state)
{
    (void)state;
    lindy_plant_noise_t pn;
    memset(&pn, 0, sizeof pn);
    pn.mass_frac = 0.1;
    pn.geometry_m = 1e-4;
    pn.seed = 2;
    const case_t pert = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, -1, -1, &pn, 5 };
    result_t r;
    run(&pert, &r);
    assert_true(r.finished);
    assert_false(r.stopped);
    assert_true(r.track_mean_m < 300e-6);
    const case_t fast = { 0.14, 1.4, { 0.06, 0.15, 0.1 }, -1, -1, NULL, 4 };
    run(&fast, &r);
    assert_true(r.finished);
    assert_false(r.stopped);
    assert_true(r.track_mean_m < 2 * FAST_MEAN);
    assert_int_equal(r.nsat, 0);
}

/* The camera dark for 0.4 s in the middle of the circle: the estimate goes on from the encoders
 * (degraded), and after the supervisor's 0.2 s the robot is stopped under control. */
static void test_camera_blackout_stops(void **state)
{
    (void)state;
    const case_t cs = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, 400, 600, NULL, 1 };
    result_t r;
    run(&cs, &r);
    assert_true(r.stopped);
    assert_int_equal(r.cause, LINDY_CAUSE_CAMERA);
    assert_int_equal(r.final_state, LINDY_SM_SAFE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_circle),
        cmocka_unit_test(test_unseen),
        cmocka_unit_test(test_camera_blackout_stops),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
