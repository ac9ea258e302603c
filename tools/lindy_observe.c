/* lindy-observe: the vision state observer, evaluated in the controller's cycle on a known motion.
 *
 *   lindy-observe SCENARIO.ini [--out DIR] [--seed N] [--set SECTION.KEY=VALUE]... [--no-plots] [--quiet]
 *
 * In one process and in lockstep: the MuJoCo plant plays a motion (playback
 * source), the emulated ROI camera (sim/camera_link) exposes the windows the
 * ROI driver (hal/camera/roi_camera) requests, and lindy_cycle_step
 * (core/cycle/cycle.h) runs lindy-ctl's 2 ms cycle on what a controller gets:
 * the plant's encoders, drives that report enabled once the cycle enables
 * them, one period from SYNC to SYNC, and the frame that answers the
 * cycle's own ROI request of two cycles before. The cycle's model is
 * lindy-ctl's with the scenario's [observer] keys (tools/observe/observe_cycle.h),
 * and its run plan sets the motion: the plant follows the cycle's reference
 * (approach, settle, the trajectory from RUN on, hold), while the law's
 * torques are not applied to it. So the observer is judged on a known
 * motion, with the law's commanded acceleration as its prior as in lindy-ctl.
 *
 * Writes DIR/metrics.json (the observer block of DESIGN §5 over the RUN
 * state, as lindy-run's; the ROI and camera figures of the whole run),
 * DIR/observe.csv (one row per ROI fitted in RUN) and, through
 * tools/plot_observe.py, DIR/path3d.png, DIR/errors.png and DIR/roi_pred.png.
 * Exit status: 0 done, 1 bad command line or scenario, 2 run failed or the
 * supervisor stopped the robot (metrics.json says why), 3 the plots could
 * not be written.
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
#include "cli.h"
#include "conf/conf_camera.h"
#include "conf/conf_set.h"
#include "cycle/cycle.h"
#include "ctl/ctl_config.h"
#include "ctl/ctl_vision.h"
#include "observe/observe_config.h"
#include "observe/observe_cycle.h"
#include "observe/observe_metrics.h"
#include "vision/edge_linear.h"
#include "plant.h"
#include "playback.h"

/* A frame is due two periods after its request plus the exposure and the transfer: a
 * request older than four periods has been lost (the driver counts it as a timeout). */
#define FRAME_TIMEOUT_PERIODS 4
/* A bound on the run beyond the scenario's duration, which counts from READY: READY comes in
 * the first cycle here, where the drives enable at once, so it is reached only by a plan that
 * does not end. */
#define EXTRA_CYCLES 500

typedef struct {
    const char *calibration;   /* --calibration FILE, NULL: the scenario's believed camera */
    lindy_observe_config_t cfg;
    const lindy_robot_params_t *p;
    lindy_plant_t *pl;
    lindy_camlink_t *cl;
    lindy_playback_t pb;
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_traj_t traj;
    lindy_cycle_model_t cm;          /* the cycle, constant after set-up */
    lindy_cycle_t cy;                /* and its state */
    lindy_roicam_t drv;
    double plan_s;                     /* the longest the run plan can take from READY (ctl_config.h) */
    const lindy_roicam_frame_t *frames[LINDY_ROICAM_FRAME_SLOTS]; /* accepted frames not yet stepped, oldest first
                                                                     (in drv's slots; tags of lindy_ctl_vision_tag) */
    int nframes;
    lindy_observe_truth_t truth;       /* the physics steps of the last two periods */
    double tau[LINDY_NQ_MAX];        /* the playback's torques over this period */
    double q_res[LINDY_NQ_MAX];
    int torque_off;                    /* the cycle commanded torque off: the drives are off from then on */
    lindy_observe_sample_t *samples;
    lindy_observe_sample_t *lin;       /* the linear edge observer's poses from one image (Lemma 2), in RUN */
    int nlin;
    long lin_errors;                   /* images with three legs' lines that it refused */
    double lin_cond_max, lin_resid_max;
    lindy_la_work_t lin_work;
    int nsamples, cap;
    double *t_fit_us, *t_vvs_us;
    int ntimes;
    long partial, update_errors, law_errors, pred_compared, busy;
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

/* The cycle's profiling clock (lindy_cycle_model_t timer). */
static double cycle_timer(void *user)
{
    (void)user;
    return mono_us();
}

static int failf(run_t *r, const char *what, const char *why)
{
    snprintf(r->err, sizeof r->err, "%.250s: %.250s", what, why);
    return -1;
}

//---------------------------------------------------------------- truth and motion

static int sample_truth(run_t *r)
{
    lindy_plant_state_t s;
    if (lindy_plant_sample(r->pl, r->tau, &s)) return failf(r, "plant", "evaluation failed");
    if (s.loop_violation_m > r->loop_violation_max) r->loop_violation_max = s.loop_violation_m;
    lindy_observe_truth_push(&r->truth, &s);
    return 0;
}

/* The plant plays the cycle's reference at each period's start, the instant lindy-plant's
 * playback source takes, and so stands at any instant where the reference is: where the
 * law, which takes the reference a lead later for the torque it sends, means the robot to
 * be. Before READY it holds home, where it starts (a real robot's brakes would). */
static int playback_torque(run_t *r, int64_t t_us, const lindy_plant_state_t *s)
{
    const lindy_cycle_t *c = &r->cy;
    double x[4], xd[4] = { 0 }, xdd[4] = { 0 };
    if (c->t_ready_us < 0) {
        for (int j = 0; j < 4; j++) x[j] = (double)r->p->home[j];
    } else {
        const lindy_sm_state_t st = c->sm.state;
        const lindy_sm_action_t act = st == LINDY_SM_RUN        ? LINDY_ACT_TRACK
                                      : st >= LINDY_SM_STOPPING ? LINDY_ACT_BRAKE
                                                                : LINDY_ACT_HOLD;
        lindy_ctc_ref_t ref;
        lindy_cycle_reference(&r->cm, c, act, t_us, &ref);
        for (int j = 0; j < 4; j++) {
            x[j] = (double)ref.x[j];
            xd[j] = (double)ref.xd[j];
            xdd[j] = (double)ref.xdd[j];
        }
    }
    const int rc = lindy_playback_torque(&r->pb, x, xd, xdd, s->q, s->qd, r->tau);
    return rc == LINDY_OK ? 0 : failf(r, "playback", lindy_status_name(rc));
}

//---------------------------------------------------------------- camera

static int on_frame(const lindy_roi_frame_t *f, void *user)
{
    run_t *r = user;
    const lindy_roicam_frame_t *out = NULL;
    const lindy_roicam_status_t st = lindy_roicam_accept(&r->drv, lindy_camlink_now_us(r->cl), f, &out);
    if (st != LINDY_ROICAM_ACCEPTED || !out) {
        if (!r->quiet)
            fprintf(stderr, "lindy-observe: frame seq %lld rejected: %s (status %d)\n", (long long)f->seq,
                    lindy_roicam_status_name(st), f->status);
        return 0;
    }
    if (r->nframes == LINDY_ROICAM_FRAME_SLOTS) {
        memmove(r->frames, r->frames + 1, (LINDY_ROICAM_FRAME_SLOTS - 1) * sizeof r->frames[0]);
        r->nframes--;
    }
    r->frames[r->nframes++] = out;
    return 0;
}

/* The request the cycle made, for the frame of cycle `cycle`. */
static int request_roi(run_t *r, int64_t t_us, long cycle, const lindy_cycle_out_t *o)
{
    lindy_roicam_expire(&r->drv, t_us);
    for (int w = 0; w < o->roi_request; w++) {
        lindy_roi_request_t msg;
        const lindy_roipred_t *q = &o->roi[w];
        const int64_t seq = lindy_roicam_request(&r->drv, t_us, q->x, q->y, q->w, q->h, o->roi_start_us,
                                                 (int32_t)r->cm.exposure_us, lindy_ctl_vision_tag(cycle, w), &msg);
        if (seq == LINDY_ROICAM_ERR_BUSY) {
            /* every driver slot waits for a frame: the cycle's camera watchdog judges the silence */
            r->busy++;
            continue;
        }
        if (seq <= 0) return failf(r, "camera driver", lindy_roicam_status_name((int)seq));
        int status = 0;
        if (lindy_camlink_submit(r->cl, &msg, &status) < 0) return failf(r, "camera", "frame callback failed");
    }
    return 0;
}

//---------------------------------------------------------------- one cycle

/* What lindy-observe keeps of a step: the counts of the whole run, and in RUN one sample per
 * fitted frame, the observer's estimate at its own instant against the truth there. */
/* The linear edge observer (core/vision/edge_linear.h, Lemma 2) on the lines of this cycle's
 * frames, exposed around t_s, against the truth there: what one image gives without the VVS. */
static int record_linear(run_t *r, double t_s, const lindy_cycle_out_t *o)
{
    if (o->frame_nlines < 3 || o->state != LINDY_SM_RUN || r->nlin >= r->cap) return 0;
    lindy_edge_pair_t e[LINDY_CYCLE_WINDOWS];
    memset(e, 0, sizeof e);
    for (int i = 0; i < o->frame_nlines; i++) {
        e[i].leg = o->frame_line_leg[i];
        e[i].rod = o->frame_line_rod[i];
        memcpy(e[i].n, o->frame_lines[i], sizeof e[i].n);
    }
    lindy_real_t x[4];
    lindy_edge_linear_info_t info;
    if (lindy_edge_linear_pose(&r->model, &r->cam, e, o->frame_nlines, &r->lin_work, x, &info) != LINDY_OK) {
        r->lin_errors++;
        return 0;
    }
    lindy_observe_sample_t *s = &r->lin[r->nlin];
    memset(s, 0, sizeof *s);
    s->t_s = t_s;
    if (lindy_observe_truth_at(&r->truth, t_s, s->tru, s->tru_d))
        return failf(r, "ground truth", "exposure instant outside the kept steps");
    for (int j = 0; j < 4; j++) {
        s->est[j] = (double)x[j];
        s->est_d[j] = s->tru_d[j]; /* the pose only: its velocity error is not this sample's */
    }
    s->leg = -1;
    s->pred_err_px = -1;
    r->nlin++;
    if ((double)info.cond > r->lin_cond_max) r->lin_cond_max = (double)info.cond;
    if ((double)info.resid_m > r->lin_resid_max) r->lin_resid_max = (double)info.resid_m;
    return 0;
}

static int record(run_t *r, const lindy_roipred_t *pr, const lindy_cycle_out_t *o)
{
    const lindy_cycle_t *c = &r->cy;
    if (o->obs_rc != LINDY_OK) r->update_errors++;
    if (o->law_rc != LINDY_OK) r->law_errors++;
    if (!o->frame_fitted) return 0;
    r->partial += o->frame_partial;
    if (o->frame_pred_err_px >= 0) {
        r->pred_compared++;
        r->pred_err_sum += (double)o->frame_pred_err_px;
        if ((double)o->frame_pred_err_px > r->pred_err_max) r->pred_err_max = (double)o->frame_pred_err_px;
    }
    if (r->ntimes < r->cap) {
        r->t_fit_us[r->ntimes] = (double)o->stage_us[0];
        r->t_vvs_us[r->ntimes] = (double)o->stage_us[1];
        r->ntimes++;
    }
    if (o->state != LINDY_SM_RUN || r->nsamples >= r->cap) return 0;
    lindy_observe_sample_t *s = &r->samples[r->nsamples];
    s->t_s = 1e-6 * (double)c->obs.t_us;
    if (lindy_observe_truth_at(&r->truth, s->t_s, s->tru, s->tru_d))
        return failf(r, "ground truth", "ROI instant outside the kept steps");
    for (int j = 0; j < 4; j++) {
        s->est[j] = (double)c->obs.x[j];
        s->est_d[j] = (double)c->obs.xd[j];
    }
    s->leg = o->frame_leg;
    s->rod = pr->rod;
    s->pred_err_px = (double)o->frame_pred_err_px;
    s->sides = o->frame_sides;
    s->resid_px = (double)c->obs.stats.resid_px;
    s->d_m = (double)pr->d_m;
    r->nsamples++;
    return 0;
}

/* Cycle k in lockstep, as lindy-plant and lindy-ctl run it: SYNC k samples the encoders at
 * t_k; the plant computes period k, in which the camera exposes and sends the frame asked
 * for cycle k; the cycle steps on both; its request for cycle k + 2 goes out. */
static int run_cycle(run_t *r, int sub_steps)
{
    lindy_cycle_t *c = &r->cy;
    const long k = c->k;
    const int64_t t_us = (int64_t)k * r->cm.period_us;
    const lindy_plant_state_t s = *lindy_observe_truth_newest(&r->truth);
    lindy_cycle_in_t in;
    memset(&in, 0, sizeof in);
    in.t_us = t_us;
    for (int i = 0; i < LINDY_CTL_NQ; i++) {
        in.q[i] = (lindy_real_t)(r->q_res[i] * floor(s.q[i] / r->q_res[i] + 0.5)); /* the encoders' increments */
        in.qd[i] = (lindy_real_t)s.qd[i];
        in.tau_nm[i] = (lindy_real_t)s.tau_applied[i];
    }
    in.all_seen = 1;
    /* the drives enable in the cycle's INIT and stay enabled until it commands torque off */
    in.drives_enabled = c->sm.state != LINDY_SM_BOOT && !r->torque_off;
    in.drives_off = !in.drives_enabled;
    in.sync_gap_us = in.setpoint_age_us = r->cm.period_us;
    if (playback_torque(r, t_us, &s)) return -1;
    for (int j = 0; j < sub_steps; j++) {
        if (lindy_plant_step(r->pl, r->tau, r->err, (int)sizeof r->err)) return -1;
        if (sample_truth(r)) return -1;
        if (lindy_camlink_tick(r->cl) < 0) return failf(r, "camera", "frame callback failed");
    }
    /* the newest cycle's frames (in lockstep, this cycle's) */
    int nin = 0;
    const long newest = r->nframes ? r->frames[r->nframes - 1]->tag / LINDY_CYCLE_WINDOWS : -1;
    for (int i = 0; i < r->nframes && nin < LINDY_CYCLE_WINDOWS; i++)
        if (r->frames[i]->tag / LINDY_CYCLE_WINDOWS == newest) lindy_ctl_vision_frame_in(r->frames[i], &in, nin++);
    r->nframes = 0;
    /* the window the first frame was asked with (rod, sliding distance), before the step reuses its slot */
    const lindy_roipred_t pr = c->req[(nin ? in.frame[0].cycle : 0) % LINDY_CYCLE_REQ_RING].pred[nin ? in.frame[0].window : 0];
    lindy_cycle_out_t o;
    if (lindy_cycle_step(&r->cm, c, &in, &o) != LINDY_OK) return failf(r, "cycle", "step refused");
    if (o.act == LINDY_ACT_TORQUE_OFF) r->torque_off = 1;
    if (record(r, &pr, &o)) return -1;
    if (nin && record_linear(r, 1e-6 * (double)(in.frame[0].exposure_start_us + in.frame[0].exposure_end_us) / 2, &o))
        return -1;
    return request_roi(r, t_us, k + 2, &o);
}

//---------------------------------------------------------------- set-up

static int setup(run_t *r)
{
    const lindy_observe_config_t *c = &r->cfg;
    r->p = lindy_params_find(c->plant.robot);
    if (!r->p) return failf(r, "[scenario] robot", "unknown");
    if (r->p->nleg != LINDY_CTL_NQ) return failf(r, "[scenario] robot", "lindy-observe handles 4-leg robots");
    lindy_plant_mjcf_opts_t po = lindy_plant_default_opts();
    po.dt_s = c->plant.dt_s;
    if (po.loop_tc_s < 2 * po.dt_s) po.loop_tc_s = 2 * po.dt_s;
    r->pl = lindy_plant_create(r->p, &c->plant.noise, &po, r->err, (int)sizeof r->err);
    if (!r->pl) return -1;
    lindy_camlink_opts_t co;
    lindy_camlink_defaults(&co);
    co.transfer_us = (int64_t)llround(c->plant.camera_transfer_us);
    co.pixel_rate_mpx_s = c->plant.camera_pixel_rate_mpx_s;
    co.render.seed = c->plant.noise.seed;
    co.render.image_px = c->plant.camera_image_px;
    r->cl = lindy_camlink_create(r->pl, &r->p->camera, &co, on_frame, r, r->err, (int)sizeof r->err);
    if (!r->cl) return -1;
    if (lindy_playback_init(&r->pb, r->p, 0, 0) != LINDY_OK) return failf(r, "playback", "parameter set rejected");
    const char *why = NULL;
    if (lindy_traj_init(&r->traj, &c->plant.traj, r->p->home, &why) != LINDY_OK)
        return failf(r, "[trajectory]", why ? why : "planning failed");
    if (lindy_model_init(&r->model, r->p, NULL) != LINDY_OK) return failf(r, "core model", "parameter set rejected");
    /* The observer sees through the camera it believes in: the true one with the calibration error, or the
     * --calibration file's (read and checked in main) */
    lindy_camera_params_t believed;
    if (r->calibration) {
        char err[512];
        if (lindy_conf_camera_load(&believed, r->calibration, err, sizeof err)) return failf(r, "--calibration", err);
    } else {
        lindy_cam_believed(&r->p->camera, &c->plant.calib, c->plant.noise.seed ^ LINDY_CAM_BELIEVED_SALT, &believed);
    }
    int rc = lindy_camera_init(&r->cam, &believed);
    if (rc != LINDY_OK) return failf(r, "core camera", lindy_status_name(rc));
    if (lindy_roipred_check_opts(&c->ob.roi, &r->cam) != LINDY_OK)
        return failf(r, "[observer] roi_px", "does not fit the sensor");
    if (lindy_observe_cycle_model(c, r->p, &r->model, &r->cam, &r->traj, &r->cm) != LINDY_OK ||
        lindy_cycle_init(&r->cm, &r->cy) != LINDY_OK)
        return failf(r, "cycle", "options rejected");
    r->cm.timer = cycle_timer;
    /* no drives to boot: the cycle starts enabling them at once */
    lindy_cycle_booted(&r->cy, 0);
    for (int i = 0; i < LINDY_CTL_NQ; i++) {
        const double counts = (double)r->p->leg[i].act.encoder_counts * (double)r->p->leg[i].act.gear_ratio;
        r->q_res[i] = 2 * M_PI / counts;
    }
    const int64_t frame_timeout_us = FRAME_TIMEOUT_PERIODS * r->cm.period_us;
    if (lindy_roicam_init(&r->drv, r->p->camera.width_px, r->p->camera.height_px, frame_timeout_us))
        return failf(r, "camera driver", "bad sensor size");
    r->plan_s = lindy_ctl_plan_max_s(1e-6 * (double)r->cm.duration_us, (double)r->cm.settle_s, (double)r->cm.hold_s,
                                     (double)lindy_traj_duration(&r->traj), r->p);
    r->cap = (int)(r->plan_s / LINDY_PERIOD_S) + EXTRA_CYCLES + 8;
    r->samples = calloc((size_t)r->cap, sizeof *r->samples);
    r->lin = calloc((size_t)r->cap, sizeof *r->lin);
    r->t_fit_us = calloc((size_t)r->cap, sizeof *r->t_fit_us);
    r->t_vvs_us = calloc((size_t)r->cap, sizeof *r->t_vvs_us);
    /* a sample's instant (its frame's mid-exposure in period k) lies up to a period before the
     * newest step (the end of period k) */
    const int steps = (int)lround((double)r->cm.period_us * 1e-6 / lindy_plant_dt(r->pl));
    if (!r->samples || !r->lin || !r->t_fit_us || !r->t_vvs_us || lindy_observe_truth_init(&r->truth, 2 * steps + 2))
        return failf(r, "memory", "out of memory");
    if (sample_truth(r)) return -1;
    return lindy_camlink_tick(r->cl) < 0 ? failf(r, "camera", "frame callback failed") : 0;
}

static void teardown(run_t *r)
{
    if (r->cl) lindy_camlink_destroy(r->cl);
    if (r->pl) lindy_plant_destroy(r->pl);
    free(r->samples);
    free(r->lin);
    free(r->t_fit_us);
    free(r->t_vvs_us);
    lindy_observe_truth_free(&r->truth);
}

//---------------------------------------------------------------- output

static int write_metrics(run_t *r, const char *dir, const char *name, double wall_s)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    FILE *f = fopen(path, "w");
    if (!f) return failf(r, path, "cannot write");
    const lindy_cycle_t *c = &r->cy;
    lindy_observe_metrics_t m;
    lindy_observe_metrics(r->samples, r->nsamples, -1e300, &m);
    const lindy_roicam_stats_t *cs = &r->drv.stats;
    const double pred_mean = r->pred_compared ? r->pred_err_sum / (double)r->pred_compared : 0.0;
    fprintf(f, "{\n  \"scenario\": \"%s\", \"mode\": \"lockstep\", \"seed\": %llu, \"cycles\": %ld,\n", name,
            (unsigned long long)r->cfg.plant.noise.seed, c->k);
    fprintf(f, "  \"final_state\": \"%s\", \"fault\": \"%s\", \"fault_t_s\": %.3f, \"fault_detail\": %d, "
               "\"run_start_s\": %.3f, \"lead_s\": %.4f, \"law_errors\": %ld,\n",
            lindy_sm_state_name(c->sm.state), lindy_sm_cause_name(c->sm.fault.cause),
            c->sm.fault.cause == LINDY_CAUSE_NONE ? -1.0 : 1e-6 * (double)c->sm.fault.t_us, c->sm.fault.detail,
            c->t_run_us < 0 ? -1.0 : 1e-6 * (double)c->t_run_us, 1e-6 * (double)r->cm.lead_us, r->law_errors);
    lindy_observe_write_observer(f, &m, &c->obs, &r->cm.edge, &r->cm.roi, r->update_errors);
    lindy_observe_metrics_t ml;
    lindy_observe_metrics(r->lin, r->nlin, -1e300, &ml);
    fprintf(f,
            "  \"acquisition\": \"%s\",\n  \"linear_edge_observer\": {\"estimates\": %d, \"refused\": %ld, \"pos_rmse_m\": %.6g, "
            "\"pos_hausdorff_m\": %.6g, \"pos_err_max_m\": %.6g, \"rot_rmse_rad\": %.6g, \"cond_max\": %.4g, \"resid_max_m\": %.4g},\n",
            r->cm.acquisition == LINDY_CYCLE_SIMULTANEOUS ? "simultaneous" : "sequential", ml.n, r->lin_errors,
            ml.pos_rmse_m, ml.pos_hausdorff_m, ml.pos_err_max_m, ml.rot_rmse_rad, r->lin_cond_max, r->lin_resid_max);
    fprintf(f, "  \"roi_pred_err_px_max\": %.4f, \"roi_pred_err_px_mean\": %.4f, \"tracking_losses\": %ld, \"rois\": %ld,\n",
            r->pred_err_max, pred_mean, c->losses, c->frames);
    fprintf(f, "  \"rois_one_side\": %ld, \"rois_unplaced\": %ld, \"fit_errors\": %ld, \"plant_loop_violation_max_m\": %.3g,\n",
            r->partial, c->unplaced, c->fit_errors, r->loop_violation_max);
    fprintf(f,
            "  \"camera\": {\"sent\": %ld, \"accepted\": %ld, \"malformed\": %ld, \"unknown\": %ld, \"duplicate\": %ld, "
            "\"stale\": %ld, \"mismatch\": %ld, \"camera_error\": %ld, \"timeouts\": %ld, \"busy\": %ld},\n",
            cs->sent, cs->accepted, cs->malformed, cs->unknown, cs->duplicate, cs->stale, cs->mismatch, cs->camera_error,
            cs->timeouts, r->busy);
    double *tf = r->t_fit_us, *tv = r->t_vvs_us;
    const int n = r->ntimes;
    const double fit50 = lindy_observe_percentile(tf, n, 0.5), fit99 = lindy_observe_percentile(tf, n, 0.99);
    const double vvs50 = lindy_observe_percentile(tv, n, 0.5), vvs99 = lindy_observe_percentile(tv, n, 0.99);
    fprintf(f,
            "  \"timing\": {\"edgefit_us_p50\": %.2f, \"edgefit_us_p99\": %.2f, \"vvs_us_p50\": %.2f, \"vvs_us_p99\": "
            "%.2f, \"wall_s\": %.3f}\n}\n",
            fit50, fit99, vvs50, vvs99, wall_s);
    if (ferror(f) | fclose(f)) return failf(r, path, "write failed");
    if (!r->quiet) {
        printf("lindy-observe: %s: final state %s; %d estimates in RUN, %ld ROIs, %ld lost, %ld one-sided, %ld not placed\n",
               name, lindy_sm_state_name(c->sm.state), m.n, c->frames, c->losses, r->partial, c->unplaced);
        printf("  position  RMSE %.3f mm  Hausdorff %.3f mm  max %.3f mm\n", 1e3 * m.pos_rmse_m, 1e3 * m.pos_hausdorff_m,
               1e3 * m.pos_err_max_m);
        printf("  theta     RMSE %.5f rad  Hausdorff %.5f rad\n", m.rot_rmse_rad, m.rot_hausdorff_rad);
        printf("  velocity  RMSE %.4f m/s  rate RMSE %.4f rad/s\n", m.vel_rmse_mps, m.angvel_rmse_radps);
        printf("  ROI prediction error max %.3f px, mean %.3f px; edge fit p50 %.1f us, VVS p50 %.1f us\n",
               r->pred_err_max, pred_mean, fit50, vvs50);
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
    if (lindy_cli_exe_dir(exe, (int)sizeof exe)) return failf(r, "plots", "cannot locate the executable");
    /* Debian's interpreter, which has python3-matplotlib from make deps, before any other on PATH. */
    const char *py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
    char script[PATH_MAX];
    if (lindy_cli_script_path(exe, "plot_observe.py", script, (int)sizeof script))
        return failf(r, "plots", "plot_observe.py not found (neither the build tree's nor an installed one)");
    snprintf(cmd, sizeof cmd, "%s '%s' '%s'", py, script, dir);
    const int rc = system(cmd);
    if (rc != 0) return failf(r, "plots", "plot_observe.py failed (python3-matplotlib installed? make deps)");
    return 0;
}

//---------------------------------------------------------------- main

static void usage(FILE *f)
{
    fprintf(f,
            "usage: lindy-observe SCENARIO.ini [--out DIR] [--seed N] [--set SECTION.KEY=VALUE]... [--no-plots] [--quiet]\n"
            "                     [--calibration FILE]\n"
            "  Steps lindy-ctl's cycle (core/cycle) on a plant that plays the cycle's reference, with the emulated\n"
            "  ROI camera answering the cycle's requests; writes DIR/metrics.json, DIR/observe.csv and plots\n"
            "  (default DIR: out). [scenario] duration_s counts from READY, as in lindy-ctl.\n"
            "  [observer] keys: tools/observe/observe_config.h\n"
            "  --calibration FILE  the camera the cycle believes in (a [camera] file, hal/conf/conf_camera.h, e.g.\n"
            "                  lindy-calibrate's) in place of the scenario's [noise] calib_* keys\n"
            "  --help, --version\n"
            "Exit status: 0 done, 1 bad command line or scenario, 2 run failed or the supervisor stopped\n"
            "the robot (metrics.json says why), 3 the plots could not be written.\n");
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
    const char *sets[LINDY_CFG_SET_MAX];
    int nsets = 0, plots = 1;
    long long seed = -1;
    static const struct option lo[] = { { "out", required_argument, 0, 'o' },  { "seed", required_argument, 0, 's' },
                                        { "set", required_argument, 0, 'S' },  { "no-plots", no_argument, 0, 'P' },
                                        { "quiet", no_argument, 0, 'q' },      { "help", no_argument, 0, 'h' },
                                        { "version", no_argument, 0, 'V' },    { "calibration", required_argument, 0, 'c' },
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
            if (nsets >= LINDY_CFG_SET_MAX) { fprintf(stderr, "lindy-observe: more than %d --set options\n", LINDY_CFG_SET_MAX); return 1; }
            sets[nsets++] = optarg;
            break;
        case 'P': plots = 0; break;
        case 'c': r->calibration = optarg; break;
        case 'q': r->quiet = 1; break;
        case 'h': usage(stdout); return 0;
        case 'V': lindy_cli_print_version("lindy-observe"); return 0;
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 1;
    }
    const char *scenario = argv[optind];
    lindy_observe_config_defaults(&r->cfg);
    if (lindy_observe_config_load(&r->cfg, scenario, sets, nsets, r->err, sizeof r->err)) goto bad_config;
    if (seed >= 0) r->cfg.plant.noise.seed = (uint64_t)seed;
    if (lindy_observe_config_check(&r->cfg, r->err, sizeof r->err)) goto bad_config;
    if (r->calibration) {
        /* a missing or malformed file is a bad command line, before anything runs */
        lindy_camera_params_t cam;
        char err[512];
        if (lindy_conf_camera_load(&cam, r->calibration, err, sizeof err)) {
            fprintf(stderr, "lindy-observe: --calibration: %s\n", err);
            return 1;
        }
    }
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
    const int sub_steps = (int)lround((double)r->cm.period_us * 1e-6 / lindy_plant_dt(r->pl));
    const long max_cycles = (long)(r->plan_s / LINDY_PERIOD_S) + EXTRA_CYCLES;
    const double w0 = mono_us();
    for (;;) {
        const int64_t t_us = r->cy.k * r->cm.period_us;
        if (run_cycle(r, sub_steps)) goto run_failed;
        const lindy_sm_state_t st = r->cy.sm.state;
        if (!r->quiet && isatty(2) && r->cy.k % 50 == 0)
            fprintf(stderr, "\r  t %.3f s  %-8s ROIs %ld  lost %ld  residual %.2f px ", 1e-6 * (double)t_us,
                    lindy_sm_state_name(st), r->cy.frames, r->cy.losses, (double)r->cy.obs.stats.resid_px);
        if (lindy_cycle_done(&r->cy, t_us) || st == LINDY_SM_SAFE || st == LINDY_SM_FAULT) break;
        if (r->cy.k >= max_cycles) {
            failf(r, "run plan", "not over within the plan's longest and 1 s more");
            goto run_failed;
        }
    }
    if (!r->quiet && isatty(2)) fprintf(stderr, "\n");
    const double wall_s = 1e-6 * (mono_us() - w0);
    if (write_csv(r, out) || write_metrics(r, out, name, wall_s)) goto run_failed;
    status = 0;
    if (r->cy.sm.state != LINDY_SM_READY) {
        /* the supervisor stopped the robot before the plan's end: the figures cover what ran */
        fprintf(stderr, "lindy-observe: the supervisor stopped the run: %s (state %s)\n",
                lindy_sm_cause_name(r->cy.sm.fault.cause), lindy_sm_state_name(r->cy.sm.state));
        status = 2;
    }
    if (plots && run_plots(r, out)) {
        fprintf(stderr, "lindy-observe: %s\n", r->err);
        if (status == 0) status = 3;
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
