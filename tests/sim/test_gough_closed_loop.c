/* The Gough-Stewart under vision-based LCS-CTC in the plant: every 2 ms the
 * plant camera renders one ROI on each of the six pistons where the
 * predicted pose puts them, core/vision/edge_fit fits their edges, one step
 * of the SE(3) virtual visual servoing (core/vision/vvs_se3) corrects the
 * predicted pose, the twist comes from the encoders' rates through M_q, and
 * core/ctrl/ctc_se3 turns the circle of lindy-idm-check (0.1 m across at
 * 1 m/s, turning about all three axes) into leg forces for MuJoCo.
 *
 * The camera's timing is the HIL run's: the ROIs are placed two cycles
 * before their exposure, exposed over the first 0.5 ms of a period on the
 * moving scene (two snapshots, motion blur), and their images fitted one
 * period later, on the pose predicted for the middle of the exposure, which
 * is then carried to the present with the encoders' twist and the command.
 * What is missing of the HIL run is its transports: no CAN, no LCM. Tracking is the true pose against the
 * reference; the observer's error the estimate against the true pose. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "camera/render.h"
#include "ctrl/ctc_se3.h"
#include "kin/pose_se3.h"
#include "plant.h"
#include "traj/traj_se3.h"
#include "vision/edge_fit.h"
#include "vision/edge_kin.h"
#include "vision/vvs_se3.h"
#include "../harness/plant_test_util.h"

#define P (&lindy_params_gough_stewart)
#define ROI 48
#define PERIOD_S 0.002
#define EXPOSURE_S 0.0005
#define SETTLE_S 0.2
#define BOUND_FAST_MEAN 130e-6
#define BOUND_PERT_MEAN 255e-6

static lindy_model_t g_m;
static lindy_kin_t g_k, g_kc;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_camera_t g_cam;
static lindy_vvs_se3_work_t g_vw;
static lindy_edge_result_t g_fits[LINDY_MAX_LEGS];
static lindy_cam_snapshot_t g_snaps[2];
static lindy_plant_capsule_t g_caps[LINDY_PLANT_MAX_CAPSULES];

/* The ROI placed on each piston for one exposure: its window, the predicted edges as pixel
 * lines, and its image once rendered. */
typedef struct {
    int ok;
    lindy_cam_window_t w;
    lindy_real_t pred[2][3];
    uint8_t pix[ROI * ROI];
} roi_plan_t;
/* As lindy-ctl does, the ROIs of an exposure are requested two cycles before it (README,
 * "ROI requests go out two cycles ahead of their exposure"): a ring of three cycles' plans. */
#define PLAN_AHEAD 2
static roi_plan_t g_plan[PLAN_AHEAD + 1][LINDY_MAX_LEGS];

/* A case: the circle (diameter, speed, laps, the three rotation amplitudes), the renderer's
 * noise seed, the plant's perturbation (NULL: nominal), and whether the VVS corrects the pose
 * (0: the prediction alone, dead reckoning on the encoders' twist). */
typedef struct {
    double size_m, speed_mps, amp[3];
    int laps;
    uint64_t seed;
    const lindy_plant_noise_t *noise;
    int vision;
} loop_case_t;

typedef struct {
    double track_mean_m, track_max_m, track_max_rad;
    double obs_mean_m, obs_max_m, obs_max_rad;
    int nsat, fitted, sides, cycles;
} loop_result_t;

/* One ROI per piston at the middle of its part out of the cylinder, as the predicted state k
 * puts it. */
static void plan_rois(const lindy_kin_t *k, roi_plan_t *plan)
{
    const lindy_camera_params_t *cp = &P->camera;
    for (int i = 0; i < g_m.nleg; i++) {
        roi_plan_t *pl = &plan[i];
        pl->ok = 0;
        const lindy_real_t *x = k->ke[g_m.leg_ke[i][1]].x;
        const lindy_real_t mid = (lindy_real_t)0.5 * (g_m.p.leg[i].upper_len_m + k->q[i]);
        lindy_real_t p[3], uv[2];
        for (int c = 0; c < 3; c++) p[c] = g_m.p.leg[i].base_m[c] + mid * x[c];
        if (lindy_camera_project(&g_cam, p, uv) != LINDY_OK) continue;
        const lindy_cam_window_t w = { (int)lround((double)uv[0]) - ROI / 2, (int)lround((double)uv[1]) - ROI / 2, ROI,
                                       ROI };
        if (w.x < 0 || w.y < 0 || w.x + ROI > cp->width_px || w.y + ROI > cp->height_px) continue;
        lindy_edge_kin_t ek;
        const lindy_real_t m0[12] = { 0 };
        if (lindy_edge_kin(&g_cam, x, k->b[i], g_m.p.leg[i].rod_radius_m, m0, m0, &ek) != LINDY_OK) continue;
        const lindy_real_t cu = (lindy_real_t)(w.x + 0.5 * (ROI - 1)), cv = (lindy_real_t)(w.y + 0.5 * (ROI - 1));
        for (int s = 0; s < 2; s++)
            assert_int_equal(lindy_camera_plane_to_pixel_line(&g_cam, ek.n[s], cu, cv, 20, pl->pred[s]), LINDY_OK);
        pl->w = w;
        pl->ok = 1;
    }
}

static void render_rois(lindy_cam_renderer_t *r, roi_plan_t *plan, uint64_t key)
{
    for (int i = 0; i < g_m.nleg; i++)
        if (plan[i].ok)
            assert_int_equal(lindy_cam_render_roi(r, &plan[i].w, 0.0, EXPOSURE_S, g_snaps, 2, key * 8 + (uint64_t)i,
                                                  plan[i].pix),
                             LINDY_CAM_OK);
}

static void fit_rois(const lindy_edge_opts_t *eo, const roi_plan_t *plan, int *fitted)
{
    memset(g_fits, 0, sizeof g_fits);
    for (int i = 0; i < g_m.nleg; i++) {
        const roi_plan_t *pl = &plan[i];
        if (!pl->ok) continue;
        const lindy_roi_t roi = { pl->pix, pl->w.x, pl->w.y, ROI, ROI };
        assert_int_equal(lindy_edge_fit(&g_cam, &roi, (const lindy_real_t(*)[3])pl->pred, eo, &g_fits[i]), LINDY_OK);
        *fitted += g_fits[i].side[0].found + g_fits[i].side[1].found;
    }
}

/* [e, rot] moved by (3.45) over t with the twist tw and its derivative twd. */
static void advance(lindy_se3_motion_t *x, const double tw[6], const double twd[6], double t)
{
    lindy_real_t a[6], b[6];
    for (int j = 0; j < 6; j++) a[j] = (lindy_real_t)tw[j], b[j] = (lindy_real_t)twd[j];
    lindy_se3_advance(x->e, x->rot, a, b, (lindy_real_t)t, x->e, x->rot);
}

static void run_loop(const lindy_ctc_se3_opts_t *co, const loop_case_t *lc, loop_result_t *res)
{
    memset(res, 0, sizeof *res);
    assert_int_equal(lindy_model_init(&g_m, P, NULL), LINDY_OK);
    assert_int_equal(lindy_camera_init(&g_cam, &P->camera), LINDY_OK);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&P->camera, &ro);
    assert_non_null(r);
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    lindy_traj_se3_t tr;
    const double home[3] = { P->home[0], P->home[1], P->home[2] };
    assert_int_equal(lindy_traj_se3_circle(&tr, home, lc->size_m, lc->speed_mps, lc->laps, lc->amp), 0);
    lindy_plant_t *pl = test_plant_make(P, lc->noise);
    const int sub = (int)lround(PERIOD_S / lindy_plant_dt(pl));
    const lindy_vvs_se3_opts_t vo = { 1, 1e-6 };
    /* the estimate starts where the robot is: at home, at rest */
    lindy_se3_motion_t est, ref;
    memset(&est, 0, sizeof est);
    for (int j = 0; j < 3; j++) est.e[j] = P->home[j];
    for (int j = 0; j < 9; j++) est.rot[j] = j % 4 == 0;
    double tau[LINDY_MAX_LEGS] = { 0 }, om_prev[6] = { 0, 0, 0, 0, 0, 0 }, tw_prev[6] = { 0, 0, 0, 0, 0, 0 };
    test_se3_score_t sc;
    memset(&sc, 0, sizeof sc);
    const long n = (long)lround((SETTLE_S + tr.duration_s + 0.1) / PERIOD_S);
    const int sub_exp = (int)lround(EXPOSURE_S / lindy_plant_dt(pl));
    int have_image = 0;
    char err[256] = "";
    for (long c = 0; c < n; c++) {
        const double t = c * PERIOD_S - SETTLE_S;
        lindy_plant_state_t s;
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        if (have_image) {
            /* the image exposed over the last period's first EXPOSURE_S: one VVS step on the pose
             * predicted for its middle (3.45), then carried to now with the rates of then */
            double tw_m[6];
            advance(&est, tw_prev, om_prev, 0.5 * EXPOSURE_S);
            for (int j = 0; j < 6; j++) tw_m[j] = tw_prev[j] + 0.5 * EXPOSURE_S * om_prev[j];
            fit_rois(&eo, g_plan[(c - 1) % (PLAN_AHEAD + 1)], &res->fitted);
            assert_int_equal(lindy_kin_ikm_se3(&g_m, est.e, est.rot, &g_k), LINDY_OK);
            if (lc->vision)
                assert_int_equal(lindy_vvs_se3_step(&g_m, &g_cam, g_fits, &vo, &g_k, &g_vw, est.e, est.rot, NULL),
                                 LINDY_OK);
            advance(&est, tw_m, om_prev, PERIOD_S - 0.5 * EXPOSURE_S);
        }
        /* the twist from the encoders' rates: q-dot = M_q zeta (3.115) at the estimated pose */
        static const lindy_real_t zero6[6] = { 0, 0, 0, 0, 0, 0 };
        lindy_real_t qd[LINDY_NQ_MAX];
        for (int i = 0; i < g_m.nleg; i++) qd[i] = (lindy_real_t)s.qd[i];
        assert_int_equal(lindy_kin_ikm_se3(&g_m, est.e, est.rot, &g_k), LINDY_OK);
        assert_int_equal(lindy_kin_dkm1_twist(&g_m, zero6, &g_k), LINDY_OK);
        assert_int_equal(lindy_la_solve(est.twist, g_k.mq6, qd, g_m.nleg, 1e-10, &g_work, NULL), LINDY_OK);
        /* the law */
        double e[3], rot[9], rtw[6], rtwd[6];
        lindy_traj_se3_eval(&tr, t, e, rot, rtw, rtwd);
        for (int j = 0; j < 3; j++) ref.e[j] = e[j];
        for (int j = 0; j < 9; j++) ref.rot[j] = rot[j];
        for (int j = 0; j < 6; j++) ref.twist[j] = rtw[j];
        /* the feed-forward at the middle of the period the forces are then held over (zero-order
         * hold): it halved the tracking on both circles (89.7 -> 48.5 um, 115.8 -> 65.2 um, measured
         * with images at the cycle's instant), where a whole period overshoots (96.7 um) */
        double ef[3], rf[9], twf[6];
        lindy_traj_se3_eval(&tr, t + 0.5 * PERIOD_S, ef, rf, twf, rtwd);
        for (int j = 0; j < 6; j++) ref.twist_d[j] = rtwd[j];
        lindy_ctc_se3_out_t out;
        assert_int_equal(lindy_ctc_se3_step(&g_m, co, &ref, &est, &g_kc, &g_idm, &g_work, &out), LINDY_OK);
        for (int j = 0; j < 6; j++) om_prev[j] = g_kc.pose6_dd[j], tw_prev[j] = est.twist[j];
        for (int i = 0; i < g_m.nleg; i++) tau[i] = out.tau[i];
        res->nsat += out.nsaturated;
        /* scores, over the motion: the truth against the reference and against the estimate */
        if (t >= 0 && t <= tr.duration_s) {
            test_se3_score(&sc, &s, &ref, &est);
            res->cycles++;
        }
        /* the ROIs for the exposure two cycles on, where the pose predicted for its middle puts the
         * pistons; at the start also those of the first two exposures, which nothing requested */
        for (long ahead = c == 0 ? 0 : PLAN_AHEAD; ahead <= PLAN_AHEAD; ahead++) {
            lindy_se3_motion_t pred = est;
            advance(&pred, tw_prev, om_prev, ahead * PERIOD_S + 0.5 * EXPOSURE_S);
            assert_int_equal(lindy_kin_ikm_se3(&g_m, pred.e, pred.rot, &g_k), LINDY_OK);
            plan_rois(&g_k, g_plan[(c + ahead) % (PLAN_AHEAD + 1)]);
        }
        test_plant_snapshot(pl, g_caps, &g_snaps[0], 0.0);
        for (int k = 0; k < sub; k++) {
            assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
            if (k + 1 == sub_exp) test_plant_snapshot(pl, g_caps, &g_snaps[1], EXPOSURE_S);
        }
        render_rois(r, g_plan[c % (PLAN_AHEAD + 1)], lc->seed * 1000003u + (uint64_t)c);
        have_image = 1;
    }
    res->sides = 12 * (int)(n - 1);
    res->track_max_m = sc.track_max_m, res->obs_max_m = sc.obs_max_m;
    res->track_max_rad = sc.track_max_rad, res->obs_max_rad = sc.obs_max_rad;
    res->track_mean_m = sc.sum_track_m / res->cycles;
    res->obs_mean_m = sc.sum_obs_m / res->cycles;
    lindy_plant_destroy(pl);
    lindy_cam_renderer_destroy(r);
}

static void report(const char *what, const loop_result_t *r)
{
    print_message("gough_stewart vision LCS-CTC, %s: tracking mean %.1f um, max %.1f um, %.2e rad; observer mean %.1f "
                  "um, max %.1f um, %.2e rad; %d of %d sides fitted, %d forces clamped\n",
                  what, 1e6 * r->track_mean_m, 1e6 * r->track_max_m, r->track_max_rad, 1e6 * r->obs_mean_m,
                  1e6 * r->obs_max_m, r->obs_max_rad, r->fitted, r->sides, r->nsat);
}

/* The gains of lindy-ctl's LCS-CTC for the Quattro (w = 60 rad/s, critically damped), not tuned here. */
static const lindy_ctc_se3_opts_t k_gains = { 60, 1, 1 };

/* lindy-idm-check's circle, three seeds of the renderer's noise. Bounds about twice the worst
 * measured: tracking mean 50.5-50.9 um, max 88.9 um, 7.3e-4 rad; observer mean 9.6-10.1 um, max
 * 41-75 um, 9.8e-4 rad. */
static void test_circle_seeds(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 3; seed++) {
        const loop_case_t lc = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, 4, seed, NULL, 1 };
        loop_result_t r;
        run_loop(&k_gains, &lc, &r);
        char what[96];
        snprintf(what, sizeof what, "the circle 0.1 m at 1 m/s turning 0.1 rad, seed %d", (int)seed);
        report(what, &r);
        assert_true(r.cycles > 700);
        assert_true(r.track_mean_m < 100e-6 && r.track_max_m < 170e-6 && r.track_max_rad < 1.5e-3);
        assert_true(r.obs_mean_m < 20e-6 && r.obs_max_m < 140e-6 && r.obs_max_rad < 1.8e-3);
        assert_true(r.fitted > 0.99 * r.sides);
        assert_int_equal(r.nsat, 0);
    }
}

/* Two cases nobody looked at while the loop was written: a larger and faster circle with other
 * turns (measured: tracking mean 68.3 um, max 118 um), and the first circle on a plant 10 % off
 * in its masses and 0.1 mm in its geometry (127.4 um, max 223 um: the geometry error biases the
 * observer, 123 um on average, as the thesis's mechanical noise does). Bounds about twice those. */
static void test_other_cases(void **state)
{
    (void)state;
    const loop_case_t fast = { 0.14, 1.4, { 0.06, 0.15, 0.1 }, 3, 4, NULL, 1 };
    loop_result_t r;
    run_loop(&k_gains, &fast, &r);
    report("a circle 0.14 m at 1.4 m/s turning 0.06 / 0.15 / 0.1 rad", &r);
    assert_true(r.track_mean_m < BOUND_FAST_MEAN);
    lindy_plant_noise_t pn;
    memset(&pn, 0, sizeof pn);
    pn.mass_frac = 0.1;
    pn.geometry_m = 1e-4;
    pn.seed = 2;
    const loop_case_t pert = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, 4, 5, &pn, 1 };
    run_loop(&k_gains, &pert, &r);
    report("the circle on a plant off by 10 % in mass and 0.1 mm in geometry", &r);
    assert_true(r.track_mean_m < BOUND_PERT_MEAN);
}

/* The edges do the work: without the VVS step the estimate drifts on the encoders' twist alone
 * (measured: observer mean 99.0 um against 10.1 um with it, tracking 102.5 um against 50.8 um). */
static void test_without_vision_drifts(void **state)
{
    (void)state;
    const loop_case_t with = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, 4, 1, NULL, 1 };
    const loop_case_t without = { 0.1, 1.0, { 0.1, 0.1, 0.1 }, 4, 1, NULL, 0 };
    loop_result_t a, b;
    run_loop(&k_gains, &with, &a);
    run_loop(&k_gains, &without, &b);
    report("the circle, the prediction alone (no VVS step)", &b);
    assert_true(b.obs_mean_m > 5 * a.obs_mean_m);
    assert_true(b.track_mean_m > 1.4 * a.track_mean_m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_circle_seeds),
        cmocka_unit_test(test_other_cases),
        cmocka_unit_test(test_without_vision_drifts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
