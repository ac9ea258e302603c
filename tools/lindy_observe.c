/* lindy-observe: the vision state observer in closed loop over the ROIs.
 *
 *   lindy-observe SCENARIO.ini [--out DIR] [--seed N] [--set SECTION.KEY=VALUE]... [--no-plots] [--quiet]
 *
 * In one process and in lockstep: the MuJoCo plant follows the scenario's
 * trajectory (playback source), the emulated ROI camera (sim/camera_link)
 * exposes the windows the ROI driver (hal/camera/roi_camera) requests, and
 * the core observer (core/vision) fits the contours, runs one VVS step per
 * ROI and predicts the next window. Each 2 ms cycle requests one leg,
 * round-robin; the window comes from the observer's own prediction, so a
 * wrong estimate loses the rod.
 *
 * Writes DIR/metrics.json (the observer block of DESIGN §5 plus the ROI
 * figures), DIR/observe.csv (one row per ROI) and, through
 * tools/plot_observe.py, DIR/path3d.png, DIR/errors.png and DIR/roi_pred.png.
 * Exit status: 0 done, 1 bad command line or scenario, 2 run failed, 3 the
 * plots could not be written.
 */
#define _GNU_SOURCE
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "camera/camera_model.h"
#include "camera/roi_camera.h"
#include "camera_link.h"
#include "kin/kin.h"
#include "observe/observe_config.h"
#include "observe/observe_metrics.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"
#include "vision/camera.h"
#include "vision/edge_fit.h"
#include "vision/observer.h"
#include "vision/roi_predict.h"

#define NLEG 4
#define TRUTH_RING 32
#define PENDING 8
#define SETTLE_CYCLES 250 /* 0.5 s at the start pose when the trajectory does not begin at home */

typedef struct {
    int64_t seq;
    lindy_roipred_t pred;
} pending_t;

typedef struct {
    lindy_observe_config_t cfg;
    const lindy_robot_params_t *p;
    lindy_plant_t *pl;
    lindy_camlink_t *cl;
    lindy_playback_t pb;
    lindy_traj_source_t src;
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_obs_t obs;
    lindy_scratch_t scratch;
    lindy_kin_t kin_pred;
    lindy_roicam_t drv;
    pending_t pend[PENDING];
    lindy_plant_state_t ring[TRUTH_RING];
    int ring_n, ring_next;
    double tau[NLEG];
    double q_res[NLEG];
    lindy_real_t q_enc[NLEG];
    int64_t q_t_us;
    int last_rod[NLEG];
    long visits[NLEG];
    long settle_k;                   /* cycles holding the trajectory's start before the observer starts */
    int64_t t0_us;                   /* the observer's (and the trajectory's) start */
    lindy_observe_sample_t *samples;
    int nsamples, cap;
    double *t_fit_us, *t_vvs_us;
    int ntimes;
    long rois, losses, partial, unplaced, update_errors, pred_compared;
    double pred_err_max, pred_err_sum;
    double loop_violation_max;
    int quiet;
    char err[512];
} run_t;

static double mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
}

static int failf(run_t *r, const char *what, const char *why)
{
    snprintf(r->err, sizeof r->err, "%.250s: %.250s", what, why);
    return -1;
}

//---------------------------------------------------------------- truth and encoders

static int sample_truth(run_t *r)
{
    lindy_plant_state_t *s = &r->ring[r->ring_next];
    if (lindy_plant_sample(r->pl, r->tau, s)) return failf(r, "plant", "evaluation failed");
    if (s->loop_violation_m > r->loop_violation_max) r->loop_violation_max = s->loop_violation_m;
    r->ring_next = (r->ring_next + 1) % TRUTH_RING;
    if (r->ring_n < TRUTH_RING) r->ring_n++;
    return 0;
}

/* Ground truth at t by linear interpolation between the physics steps around it. */
static int truth_at(const run_t *r, double t, double x[4], double xd[4])
{
    for (int i = 1; i < r->ring_n; i++) {
        const lindy_plant_state_t *b = &r->ring[(r->ring_next - i + TRUTH_RING) % TRUTH_RING];
        const lindy_plant_state_t *a = &r->ring[(r->ring_next - i - 1 + TRUTH_RING) % TRUTH_RING];
        if (a->t_s <= t + 1e-12 && t <= b->t_s + 1e-12) {
            const double w = b->t_s > a->t_s ? (t - a->t_s) / (b->t_s - a->t_s) : 0;
            for (int j = 0; j < 4; j++) {
                x[j] = a->pose[j] + w * (b->pose[j] - a->pose[j]);
                xd[j] = a->pose_d[j] + w * (b->pose_d[j] - a->pose_d[j]);
            }
            return 0;
        }
    }
    return -1;
}

/* The encoders: the plant's joint angles quantised to the increments. */
static void read_encoders(run_t *r, const lindy_plant_state_t *s, int64_t t_us)
{
    for (int i = 0; i < NLEG; i++) r->q_enc[i] = (lindy_real_t)(r->q_res[i] * floor(s->q[i] / r->q_res[i] + 0.5));
    r->q_t_us = t_us;
}

//---------------------------------------------------------------- frames

static pending_t *find_pending(run_t *r, int64_t seq)
{
    for (int i = 0; i < PENDING; i++)
        if (r->pend[i].seq == seq) return &r->pend[i];
    return NULL;
}


/* The trajectory's own time: it starts after the settling hold. */
static double traj_time(const run_t *r, double t) { return t - 1e-6 * (double)r->t0_us; }

static void cmd_accel(const run_t *r, double t, lindy_real_t a[4])
{
    double x[4], xd[4], xdd[4];
    lindy_traj_source_eval(&r->src, traj_time(r, t), x, xd, xdd);
    for (int j = 0; j < 4; j++) a[j] = (lindy_real_t)xdd[j];
}

static int process_frame(run_t *r, const lindy_roicam_frame_t *f)
{
    pending_t *pd = find_pending(r, f->seq);
    if (!pd) return failf(r, "camera", "accepted frame without its prediction");
    const lindy_roipred_t pr = pd->pred;
    pd->seq = 0;
    const lindy_roi_t roi = { f->pixels, f->x, f->y, f->w, f->h };
    lindy_edge_result_t res;
    double t0 = mono_us();
    int rc = lindy_edge_fit(&r->cam, &roi, (const lindy_real_t(*)[3])pr.pred, &r->cfg.ob.edge, &res);
    double t1 = mono_us();
    if (rc != LINDY_OK) return failf(r, "edge fit", lindy_status_name(rc));
    const int64_t t_mid = (f->exposure_start_us + f->exposure_end_us) / 2;
    rc = lindy_obs_push(&r->obs, pr.leg, pr.rod, t_mid, &res);
    if (rc != LINDY_OK) return failf(r, "observer push", lindy_status_name(rc));
    lindy_real_t acc[4];
    cmd_accel(r, 1e-6 * (double)t_mid, acc);
    const lindy_obs_input_t in = { r->q_enc, r->q_t_us, acc };
    double t2 = mono_us();
    rc = lindy_obs_update(&r->obs, &in);
    double t3 = mono_us();
    if (rc != LINDY_OK) r->update_errors++;
    if (r->ntimes < r->cap) {
        r->t_fit_us[r->ntimes] = t1 - t0;
        r->t_vvs_us[r->ntimes] = t3 - t2;
        r->ntimes++;
    }
    const int sides = res.side[0].found + res.side[1].found;
    r->rois++;
    if (sides == 0) r->losses++;
    else if (sides == 1) r->partial++;
    const double pe = (double)lindy_roipred_error_px(&r->cam, &pr, &res);
    if (pe >= 0) {
        r->pred_compared++;
        r->pred_err_sum += pe;
        if (pe > r->pred_err_max) r->pred_err_max = pe;
    }
    r->last_rod[pr.leg] = pr.rod;
    r->visits[pr.leg]++;
    if (r->nsamples >= r->cap) return 0;
    lindy_observe_sample_t *s = &r->samples[r->nsamples];
    s->t_s = 1e-6 * (double)r->obs.t_us;
    if (truth_at(r, s->t_s, s->tru, s->tru_d)) return failf(r, "ground truth", "ROI instant outside the kept steps");
    for (int j = 0; j < 4; j++) {
        s->est[j] = (double)r->obs.x[j];
        s->est_d[j] = (double)r->obs.xd[j];
    }
    s->leg = pr.leg;
    s->rod = pr.rod;
    s->pred_err_px = pe;
    s->sides = sides;
    s->resid_px = (double)r->obs.stats.resid_px;
    s->d_m = (double)pr.d_m;
    r->nsamples++;
    return 0;
}

static int on_frame(const lindy_roi_frame_t *f, void *user)
{
    run_t *r = user;
    const lindy_roicam_frame_t *out = NULL;
    const lindy_roicam_status_t st = lindy_roicam_accept(&r->drv, lindy_camlink_now_us(r->cl), f, &out);
    if (st != LINDY_ROICAM_ACCEPTED) {
        if (!r->quiet)
            fprintf(stderr, "lindy-observe: frame seq %lld rejected: %s (status %d)\n", (long long)f->seq,
                    lindy_roicam_status_name(st), f->status);
        pending_t *pd = find_pending(r, f->seq);
        if (pd) pd->seq = 0;
        return 0;
    }
    return process_frame(r, out) ? -1 : 0;
}

//---------------------------------------------------------------- one cycle

static int request_roi(run_t *r, long k, int64_t now_us)
{
    const int leg = (int)(k % NLEG);
    const int64_t t_mid = now_us + r->cfg.ob.exposure_us / 2;
    lindy_real_t acc[4], x[4], xd[4];
    cmd_accel(r, 1e-6 * (double)t_mid, acc);
    lindy_obs_predict(&r->obs, t_mid, acc, x, xd); /* thesis (3.48) */
    lindy_roipred_t pr;
    int rod;
    lindy_real_t frac;
    lindy_roipred_schedule(&r->cfg.ob.roi, r->visits[leg], r->last_rod[leg], &rod, &frac);
    int rc = lindy_roi_predict(&r->model, &r->cam, &r->cfg.ob.roi, x, leg, rod, frac, &r->kin_pred, &pr);
    if (rc != LINDY_OK) {
        r->unplaced++;
        if (!r->quiet && r->unplaced <= 10)
            fprintf(stderr, "lindy-observe: cycle %ld, leg %d: no window inside the sensor and free of other bodies (%s, %d tried)%s\n",
                    k, leg + 1, lindy_status_name(rc), pr.tried, r->unplaced == 10 ? "; further ones counted only" : "");
        return 0;
    }
    pending_t *slot = find_pending(r, 0);
    if (!slot) return failf(r, "camera", "more than 8 ROIs in flight");
    lindy_roi_request_t msg;
    const int64_t seq = lindy_roicam_request(&r->drv, now_us, pr.x, pr.y, pr.w, pr.h, now_us, r->cfg.ob.exposure_us, 0, &msg);
    if (seq <= 0) return failf(r, "camera driver", lindy_roicam_status_name((int)seq));
    slot->seq = seq;
    slot->pred = pr;
    int status = 0;
    if (lindy_camlink_submit(r->cl, &msg, &status) < 0) return -1;
    return 0;
}

static int run_cycle(run_t *r, long k, int sub_steps)
{
    const int64_t now_us = (int64_t)k * 2000;
    if (sample_truth(r)) return -1;
    const lindy_plant_state_t *s = &r->ring[(r->ring_next - 1 + TRUTH_RING) % TRUTH_RING];
    read_encoders(r, s, now_us);
    if (k < r->settle_k) {
        /* The plant starts at home: it is brought to the trajectory's start and left to settle first. */
        double x0[4], xd0[4], xdd0[4];
        lindy_traj_source_eval(&r->src, 0.0, x0, xd0, xdd0);
        int rc = lindy_playback_torque(&r->pb, x0, xd0, xdd0, s->q, s->qd, r->tau);
        if (rc != LINDY_OK) return failf(r, "playback", lindy_status_name(rc));
        for (int j = 0; j < sub_steps; j++) {
            if (lindy_plant_step(r->pl, r->tau, r->err, (int)sizeof r->err)) return -1;
            if (sample_truth(r)) return -1;
            if (lindy_camlink_tick(r->cl) < 0) return -1;
        }
        return 0;
    }
    if (k == r->settle_k) {
        int rc = lindy_obs_start(&r->obs, now_us, r->q_enc, NULL, NULL);
        if (rc != LINDY_OK) return failf(r, "observer start (FKM from the encoders)", lindy_status_name(rc));
    }
    double x[4], xd[4], xdd[4];
    lindy_traj_source_eval(&r->src, traj_time(r, 1e-6 * (double)now_us), x, xd, xdd);
    int rc = lindy_playback_torque(&r->pb, x, xd, xdd, s->q, s->qd, r->tau);
    if (rc != LINDY_OK) return failf(r, "playback", lindy_status_name(rc));
    if (request_roi(r, k, now_us)) return -1;
    if (lindy_camlink_tick(r->cl) < 0) return -1;
    for (int j = 0; j < sub_steps; j++) {
        if (lindy_plant_step(r->pl, r->tau, r->err, (int)sizeof r->err)) return -1;
        if (sample_truth(r)) return -1;
        if (lindy_camlink_tick(r->cl) < 0) return -1;
    }
    lindy_roicam_expire(&r->drv, lindy_camlink_now_us(r->cl));
    return 0;
}

//---------------------------------------------------------------- set-up

static int setup(run_t *r)
{
    const lindy_observe_config_t *c = &r->cfg;
    r->p = lindy_params_find(c->plant.robot);
    if (!r->p) return failf(r, "[scenario] robot", "unknown");
    if (r->p->nleg != NLEG) return failf(r, "[scenario] robot", "lindy-observe handles 4-leg robots");
    lindy_plant_mjcf_opts_t po = lindy_plant_default_opts();
    po.dt_s = c->plant.dt_s;
    if (po.loop_tc_s < 2 * po.dt_s) po.loop_tc_s = 2 * po.dt_s;
    r->pl = lindy_plant_create(r->p, &c->plant.noise, &po, r->err, (int)sizeof r->err);
    if (!r->pl) return -1;
    lindy_camlink_opts_t co;
    lindy_camlink_defaults(&co);
    co.transfer_us = (int64_t)llround(c->plant.camera_transfer_us);
    co.render.seed = c->plant.noise.seed;
    co.render.image_px = c->plant.camera_image_px;
    r->cl = lindy_camlink_create(r->pl, &r->p->camera, &co, on_frame, r, r->err, (int)sizeof r->err);
    if (!r->cl) return -1;
    if (lindy_playback_init(&r->pb, r->p, 0, 0) != LINDY_OK) return failf(r, "playback", "parameter set rejected");
    const double home[4] = { r->p->home[0], r->p->home[1], r->p->home[2], r->p->home[3] };
    const char *why = NULL;
    if (lindy_traj_source_init(&r->src, &c->plant.traj, home, &why) != LINDY_OK)
        return failf(r, "[trajectory]", why ? why : "planning failed");
    if (lindy_model_init(&r->model, r->p, NULL) != LINDY_OK) return failf(r, "core model", "parameter set rejected");
    double x0[4], xd0[4], xdd0[4], away = 0;
    lindy_traj_source_eval(&r->src, 0.0, x0, xd0, xdd0);
    for (int j = 0; j < 4; j++) away = fmax(away, fabs(x0[j] - home[j]));
    r->settle_k = away > 1e-9 ? SETTLE_CYCLES : 0;
    r->t0_us = (int64_t)r->settle_k * 2000;
    /* The observer sees through the camera it believes in: the true one with the calibration error. */
    lindy_camera_params_t believed;
    lindy_cam_believed(&r->p->camera, c->plant.calib_rot_deg, c->plant.calib_pos_m, c->plant.noise.seed ^ 0x5eedca1bULL, &believed);
    int rc = lindy_camera_init(&r->cam, &believed);
    if (rc != LINDY_OK) return failf(r, "core camera", lindy_status_name(rc));
    if (lindy_roipred_check_opts(&c->ob.roi, &r->cam) != LINDY_OK) return failf(r, "[observer] roi_px", "does not fit the sensor");
    lindy_obs_opts_t oo = c->ob.obs;
    for (int i = 0; i < NLEG; i++) r->last_rod[i] = 1; /* the first visit of a leg takes rod 0 */
    for (int i = 0; i < NLEG; i++) {
        const double counts = (double)r->p->leg[i].act.encoder_counts * (double)r->p->leg[i].act.gear_ratio;
        r->q_res[i] = 2 * M_PI / counts;
    }
    if (!c->ob.encoder_sigma_set) oo.encoder_sigma_rad = (lindy_real_t)(r->q_res[0] / sqrt(12.0));
    rc = lindy_obs_init(&r->obs, &r->model, &r->cam, &oo, &r->scratch);
    if (rc != LINDY_OK) return failf(r, "observer", "options rejected");
    if (lindy_roicam_init(&r->drv, r->p->camera.width_px, r->p->camera.height_px, 5000))
        return failf(r, "camera driver", "bad sensor size");
    const long periods = (long)ceil(c->plant.duration_s / LINDY_PERIOD_S - 1e-9);
    r->cap = (int)(periods + 8);
    r->samples = calloc((size_t)r->cap, sizeof *r->samples);
    r->t_fit_us = calloc((size_t)r->cap, sizeof *r->t_fit_us);
    r->t_vvs_us = calloc((size_t)r->cap, sizeof *r->t_vvs_us);
    if (!r->samples || !r->t_fit_us || !r->t_vvs_us) return failf(r, "memory", "out of memory");
    return 0;
}

static void teardown(run_t *r)
{
    if (r->cl) lindy_camlink_destroy(r->cl);
    if (r->pl) lindy_plant_destroy(r->pl);
    free(r->samples);
    free(r->t_fit_us);
    free(r->t_vvs_us);
}

//---------------------------------------------------------------- output

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double percentile(double *v, int n, double q)
{
    if (n <= 0) return 0;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    int i = (int)floor(q * (n - 1) + 0.5);
    return v[i];
}

static const char *variant_name(const lindy_obs_opts_t *o)
{
    return o->velocity == LINDY_OBS_VEL_THESIS ? "thesis" : "filter";
}

static int write_metrics(run_t *r, const char *dir, const char *name, long cycles, double wall_s)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    FILE *f = fopen(path, "w");
    if (!f) return failf(r, path, "cannot write");
    lindy_observe_metrics_t m;
    lindy_observe_metrics(r->samples, r->nsamples, 0.0, &m);
    const lindy_obs_opts_t *o = &r->obs.o;
    const lindy_roicam_stats_t *cs = &r->drv.stats;
    fprintf(f, "{\n  \"scenario\": \"%s\", \"mode\": \"lockstep\", \"seed\": %llu, \"cycles\": %ld,\n", name,
            (unsigned long long)r->cfg.plant.noise.seed, cycles);
    fprintf(f,
            "  \"observer\": {\"pos_rmse_m\": %.6g, \"pos_hausdorff_m\": %.6g, \"rot_rmse_rad\": %.6g, "
            "\"rot_hausdorff_rad\": %.6g, \"vel_rmse_mps\": %.6g, \"angvel_rmse_radps\": %.6g,\n"
            "               \"pos_err_max_m\": %.6g, \"estimates\": %d, \"update_errors\": %ld, \"diverged\": %s,\n"
            "               \"variant\": \"%s\", \"evolution\": \"%s\", \"window\": %d, \"fusion\": \"%s\", "
            "\"timestamps\": \"%s\", \"accel_prior\": %s, \"robust\": %s, \"roi_schedule\": \"%s\"},\n",
            m.pos_rmse_m, m.pos_hausdorff_m, m.rot_rmse_rad, m.rot_hausdorff_rad, m.vel_rmse_mps, m.angvel_rmse_radps,
            m.pos_err_max_m, m.n, r->update_errors, r->obs.diverged ? "true" : "false", variant_name(o),
            o->evolution == LINDY_OBS_CONST_ACCEL ? "const_accel" : "const_vel", o->window,
            o->fusion ? "encoders" : "none", o->exposure_time ? "exposure" : "nominal", o->accel_prior ? "true" : "false",
            r->cfg.ob.edge.robust ? "true" : "false", r->cfg.ob.roi.schedule == LINDY_ROIPRED_FIXED ? "fixed" : "alternate");
    fprintf(f, "  \"roi_pred_err_px_max\": %.4f, \"roi_pred_err_px_mean\": %.4f, \"tracking_losses\": %ld, \"rois\": %ld,\n",
            r->pred_err_max, r->pred_compared ? r->pred_err_sum / (double)r->pred_compared : 0.0, r->losses, r->rois);
    fprintf(f, "  \"rois_one_side\": %ld, \"rois_unplaced\": %ld, \"plant_loop_violation_max_m\": %.3g,\n", r->partial,
            r->unplaced, r->loop_violation_max);
    fprintf(f,
            "  \"camera\": {\"sent\": %ld, \"accepted\": %ld, \"malformed\": %ld, \"unknown\": %ld, \"duplicate\": %ld, "
            "\"stale\": %ld, \"mismatch\": %ld, \"camera_error\": %ld, \"timeouts\": %ld},\n",
            cs->sent, cs->accepted, cs->malformed, cs->unknown, cs->duplicate, cs->stale, cs->mismatch, cs->camera_error,
            cs->timeouts);
    double *tf = r->t_fit_us, *tv = r->t_vvs_us;
    const int n = r->ntimes;
    const double fit50 = percentile(tf, n, 0.5), fit99 = percentile(tf, n, 0.99);
    const double vvs50 = percentile(tv, n, 0.5), vvs99 = percentile(tv, n, 0.99);
    fprintf(f,
            "  \"timing\": {\"edgefit_us_p50\": %.2f, \"edgefit_us_p99\": %.2f, \"vvs_us_p50\": %.2f, \"vvs_us_p99\": "
            "%.2f, \"wall_s\": %.3f}\n}\n",
            fit50, fit99, vvs50, vvs99, wall_s);
    if (fclose(f)) return failf(r, path, "write failed");
    if (!r->quiet) {
        printf("lindy-observe: %s: %d estimates, %ld ROIs, %ld lost, %ld one-sided, %ld not placed\n", name, m.n, r->rois,
               r->losses, r->partial, r->unplaced);
        printf("  position  RMSE %.3f mm  Hausdorff %.3f mm  max %.3f mm\n", 1e3 * m.pos_rmse_m, 1e3 * m.pos_hausdorff_m,
               1e3 * m.pos_err_max_m);
        printf("  theta     RMSE %.5f rad  Hausdorff %.5f rad\n", m.rot_rmse_rad, m.rot_hausdorff_rad);
        printf("  velocity  RMSE %.4f m/s  rate RMSE %.4f rad/s\n", m.vel_rmse_mps, m.angvel_rmse_radps);
        printf("  ROI prediction error max %.3f px, mean %.3f px; edge fit p50 %.1f us, VVS p50 %.1f us\n",
               r->pred_err_max, r->pred_compared ? r->pred_err_sum / (double)r->pred_compared : 0.0, fit50, vvs50);
        printf("  wrote %s\n", path);
    }
    return 0;
}

static int write_csv(run_t *r, const char *dir)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/observe.csv", dir);
    FILE *f = fopen(path, "w");
    if (!f) return failf(r, path, "cannot write");
    int rc = lindy_observe_write_csv(f, r->samples, r->nsamples);
    if (fclose(f) || rc) return failf(r, path, "write failed");
    return 0;
}

/* tools/plot_observe.py beside the build tree this binary lives in. */
static int run_plots(run_t *r, const char *dir)
{
    char exe[PATH_MAX], cmd[3 * PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return failf(r, "plots", "cannot locate the executable");
    exe[n] = 0;
    char *slash = strrchr(exe, '/');
    if (slash) *slash = 0;
    /* Debian's interpreter, which has python3-matplotlib from make deps, before any other on PATH. */
    const char *py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
    snprintf(cmd, sizeof cmd, "%s '%s/../../tools/plot_observe.py' '%s'", py, exe, dir);
    const int rc = system(cmd);
    if (rc != 0) return failf(r, "plots", "tools/plot_observe.py failed (python3-matplotlib installed? make deps)");
    return 0;
}

//---------------------------------------------------------------- main

static void usage(FILE *f)
{
    fprintf(f,
            "usage: lindy-observe SCENARIO.ini [--out DIR] [--seed N] [--set SECTION.KEY=VALUE]... [--no-plots] [--quiet]\n"
            "  Runs the plant along the scenario's trajectory with the emulated ROI camera and the core observer\n"
            "  in closed loop over the ROIs; writes DIR/metrics.json, DIR/observe.csv and plots (default DIR: out).\n"
            "  [observer] keys: tools/observe/observe_config.h\n");
}

static int make_dir(const char *d)
{
    struct stat st;
    if (stat(d, &st) == 0) return S_ISDIR(st.st_mode) ? 0 : -1;
    return mkdir(d, 0777);
}

int main(int argc, char **argv)
{
    static run_t run;
    run_t *r = &run;
    const char *out = "out";
    const char *sets[64];
    int nsets = 0, plots = 1;
    long long seed = -1;
    static const struct option lo[] = { { "out", required_argument, 0, 'o' },  { "seed", required_argument, 0, 's' },
                                        { "set", required_argument, 0, 'S' },  { "no-plots", no_argument, 0, 'P' },
                                        { "quiet", no_argument, 0, 'q' },      { "help", no_argument, 0, 'h' },
                                        { 0, 0, 0, 0 } };
    int ch;
    while ((ch = getopt_long(argc, argv, "o:s:S:qh", lo, NULL)) != -1) {
        switch (ch) {
        case 'o': out = optarg; break;
        case 's': {
            char *end;
            seed = strtoll(optarg, &end, 10);
            if (*end || seed < 0) {
                fprintf(stderr, "lindy-observe: --seed '%s': expected an integer >= 0\n", optarg);
                return 1;
            }
            break;
        }
        case 'S':
            if (nsets >= 64) { fprintf(stderr, "lindy-observe: more than 64 --set options\n"); return 1; }
            sets[nsets++] = optarg;
            break;
        case 'P': plots = 0; break;
        case 'q': r->quiet = 1; break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 1;
    }
    const char *scenario = argv[optind];
    lindy_observe_config_defaults(&r->cfg);
    if (lindy_observe_config_load(&r->cfg, scenario, r->err, sizeof r->err)) goto bad_config;
    for (int i = 0; i < nsets; i++)
        if (lindy_observe_config_set(&r->cfg, sets[i], r->err, sizeof r->err)) goto bad_config;
    if (seed >= 0) r->cfg.plant.noise.seed = (uint64_t)seed;
    if (lindy_observe_config_check(&r->cfg, r->err, sizeof r->err)) goto bad_config;
    if (make_dir(out)) {
        fprintf(stderr, "lindy-observe: --out %s: cannot create the directory\n", out);
        return 1;
    }
    char name[128];
    if (r->cfg.name[0]) snprintf(name, sizeof name, "%.127s", r->cfg.name);
    else {
        const char *b = strrchr(scenario, '/');
        snprintf(name, sizeof name, "%.127s", b ? b + 1 : scenario);
    }
    int status = 2;
    if (setup(r)) goto run_failed;
    const int sub_steps = (int)lround(LINDY_PERIOD_S / lindy_plant_dt(r->pl));
    const long periods = r->settle_k + (long)ceil(r->cfg.plant.duration_s / LINDY_PERIOD_S - 1e-9);
    const double w0 = mono_us();
    long k = 0;
    for (; k < periods; k++) {
        if (run_cycle(r, k, sub_steps)) goto run_failed;
        if (!r->quiet && isatty(2) && (k % 50 == 0 || k == periods - 1))
            fprintf(stderr, "\r  t %.3f / %.3f s  ROIs %ld  lost %ld  residual %.2f px ", 2e-3 * (double)(k + 1),
                    r->cfg.plant.duration_s, r->rois, r->losses, (double)r->obs.stats.resid_px);
    }
    if (!r->quiet && isatty(2)) fprintf(stderr, "\n");
    const double wall_s = 1e-6 * (mono_us() - w0);
    if (write_csv(r, out) || write_metrics(r, out, name, k, wall_s)) goto run_failed;
    status = 0;
    if (plots && run_plots(r, out)) {
        fprintf(stderr, "lindy-observe: %s\n", r->err);
        status = 3;
    }
    teardown(r);
    return status;
run_failed:
    fprintf(stderr, "lindy-observe: %s\n", r->err[0] ? r->err : "run failed");
    teardown(r);
    return 2;
bad_config:
    fprintf(stderr, "lindy-observe: error: %s\n(try --help)\n", r->err);
    return 1;
}
