/* lindy-ctl: the firmware application (DESIGN §1-§2).
 *
 *   lindy-ctl SCENARIO.ini [--lockstep|--realtime] [--bus SPEC] [--lcm-url URL]
 *             [--seed N] [--out DIR] [--cpu N] [--quiet]
 *
 * Boots the CiA 402 drives (NMT, SDO set-up, DS402 enable), then runs the
 * 2 ms cycle of DESIGN §1 until the scenario is over:
 *   SYNC -> TPDOs (encoders, torque actual) -> the ROI frame requested last
 *   cycle -> edge fit -> observer update (VVS, + encoder fusion) -> reference
 *   -> CTC -> safety -> RPDOs -> the next leg's ROI request -> telemetry.
 * The state used by the control law is the observer's, predicted to the
 * middle of the period the torque will act in (the next one: RPDOs latch at
 * the next SYNC), and the reference is taken at the same instant.
 * Run: READY holds the trajectory's start for [controller] settle_s, RUN
 * plays it, READY holds its end for hold_s; [scenario] duration_s counts
 * from READY. Then the drives are disabled and NMT stopped.
 * With --out DIR it writes DIR/ctl.json: the faults (kind, time, cause,
 * reaction), the drive and camera counters, the real-time set-up.
 * Exit status: 0 completed (final state READY, or SAFE after a fault: the
 * supervisor reacted as designed); 1 bad usage or configuration; 2 failure
 * (boot failed, FAULT: torque off not confirmed, LCM or CAN failure).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "camera/camera_model.h"
#include "ctl/ctl_clock.h"
#include "ctl/ctl_config.h"
#include "ctl/ctl_drives.h"
#include "ctl/ctl_vision.h"
#include "ctrl/ctc.h"
#include "ctrl/safety.h"
#include "kin/kin.h"
#include "lcm_link.h"
#include "traj/traj.h"
#include "vision/observer.h"

#define NQ 4
#define PERIOD_US 2000
#define LOCKSTEP_WAIT_MS 3000 /* wall wait for a lockstep answer: the plant may be slow (sanitizers) */
#define MAX_FAULTS 16
#define LOCKSTEP_FIRST_TPDO2_MS 300 /* generous: a VM under TCG runs 25 times slower */
#define LOCKSTEP_GRACE_MS 50
#define REALTIME_TPDO_BY_US 1000  /* real time: the TPDOs are waited for until deadline + this */
#define REALTIME_FRAME_BY_US 1600 /* and the frame until deadline + this; the law needs < 0.1 ms */
#define APPROACH_MIN_S 0.05
#define APPROACH_ACCEL 5.0   /* m/s^2, the approach to the trajectory's start */
#define REQ_RING 4            /* cycles of ROI requests remembered */
/* A frame is due two periods after its request plus the exposure and transfer: a request
 * older than four periods has been lost (counted as a driver timeout). */
#define FRAME_TIMEOUT_US (4 * PERIOD_US)
/* Lockstep: once an answer has been missing for two cycles in a row (a silent bus or camera,
 * injected or real), the next waits are short; the first miss still waits the long way, so
 * that a merely slow plant never turns into a lost frame. */
#define LOCKSTEP_SHORT_WAIT_MS 20
#define LOCKSTEP_FRAME_WAIT_MS 1000 /* a frame takes the plant about 1 ms to render */

typedef struct {
    const char *scenario, *bus, *lcm_url, *out;
    int realtime, quiet, cpu;
    long long seed;
} options_t;

typedef struct {
    char kind[32], cause[96];
    double t_s, reaction_ms;
} fault_rec_t;

typedef struct {
    options_t o;
    lindy_ctl_config_t cfg;
    const lindy_robot_params_t *p;
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_obs_t obs;
    lindy_ctc_t ctc;
    lindy_scratch_t scratch; /* shared by obs and ctc, which run one after the other */
    lindy_sm_t sm;
    lindy_traj_t traj;
    lindy_kin_t kin;
    lindy_ctl_drives_t drv;
    lindy_lcm_link_t link;
    lindy_ctl_vision_t vis;
    lindy_lcm_sub_t gt_sub;
    lindy_ground_truth_t gt;          /* space = ee: the emulated end-effector sensor's source */
    int have_gt;
    int64_t gt_seq;                   /* newest ground-truth period seen */
    uint64_t ee_rng;
    lindy_clock_t clk;
    char rt_msg[256];
    int64_t t_nmt_us;                 /* master time base (lockstep) */
    int64_t lead_us;                  /* [controller] lead_s */
    long k;                           /* cycle, = SYNC number = plant period */
    int started;                      /* observer started */
    int64_t t_ready_us, t_run_us, t_end_us;
    int finished, shutdown_sent;
    lindy_real_t pose_acc[4];         /* last commanded pose acceleration: the observer's prior */
    lindy_real_t start_pose[4], end_pose[4], ready_pose[4];
    double approach_s;                /* READY: blend from ready_pose to start_pose */
    lindy_ctl_telemetry_t tel;
    lindy_real_t q_prev[NQ];          /* last cycle's encoders, for the joint rates */
    int have_q_prev;
    int64_t req_seq[REQ_RING];        /* its request's seq */
    int64_t req_start[REQ_RING];      /* exposure start asked for the frame of cycle k % REQ_RING, -1 none */
    fault_rec_t faults[MAX_FAULTS];
    int nfaults;
    long stale_cycles, deadline_misses, ctc_errors, obs_errors;
    int last_missed;
    int frame_misses;                 /* cycles in a row without the awaited frame */
    char err[512];
} app_t;

/* Defined by the test's preloaded allocation counter (tests/harness/preload/alloc_preload.c), absent otherwise. */
void lindy_alloc_mark(int on, long cycles) __attribute__((weak));
#define ALLOC_MARK_CYCLE 100 /* the LCM subscriptions' first messages are behind us */

static volatile sig_atomic_t g_stop;
static void on_signal(int sig) { (void)sig; g_stop = 1; }

static int failf(app_t *a, const char *what, const char *why)
{
    snprintf(a->err, sizeof a->err, "%.200s: %.300s", what, why);
    return -1;
}

static double now_us_wall(void) { return 1e-3 * (double)lindy_clock_mono_ns(); }

//---------------------------------------------------------------- options

static void usage(FILE *f)
{
    fprintf(f, "Usage: lindy-ctl SCENARIO.ini [--lockstep|--realtime] [--bus SPEC] [--lcm-url URL]\n"
               "                 [--seed N] [--out DIR] [--cpu N] [--quiet]\n"
               "The firmware app: boots the CiA 402 drives and runs the 2 ms vision-based CTC cycle.\n"
               "  --bus SPEC      auto (default) | socketcan:IF | loopback[:GROUP:PORT]\n"
               "  --lcm-url URL   default " LINDY_LCM_URL_DEFAULT "\n"
               "  --cpu N         real time: pin to CPU N\n"
               "Exit status: 0 completed (READY, or SAFE after a fault), 1 bad usage or config, 2 failure.\n");
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        { "lockstep", no_argument, 0, 'L' },    { "realtime", no_argument, 0, 'R' }, { "bus", required_argument, 0, 'b' },
        { "lcm-url", required_argument, 0, 'u' }, { "seed", required_argument, 0, 's' }, { "out", required_argument, 0, 'o' },
        { "cpu", required_argument, 0, 'c' },   { "quiet", no_argument, 0, 'q' },    { "help", no_argument, 0, 'h' },
        { 0, 0, 0, 0 }
    };
    memset(o, 0, sizeof *o);
    o->bus = "auto";
    o->seed = -1;
    o->cpu = -1;
    int c;
    while ((c = getopt_long(argc, argv, "qh", lo, NULL)) != -1) {
        char *end;
        switch (c) {
        case 'L': o->realtime = 0; break;
        case 'R': o->realtime = 1; break;
        case 'b': o->bus = optarg; break;
        case 'u': o->lcm_url = optarg; break;
        case 'o': o->out = optarg; break;
        case 'q': o->quiet = 1; break;
        case 's':
        case 'c': {
            errno = 0;
            const long long v = strtoll(optarg, &end, 10);
            if (errno || *end || v < 0 || (c == 'c' && v > 1023)) {
                fprintf(stderr, "lindy-ctl: --%s '%s': expected an integer >= 0\n", c == 's' ? "seed" : "cpu", optarg);
                return 1;
            }
            if (c == 's') o->seed = v;
            else o->cpu = (int)v;
            break;
        }
        case 'h': usage(stdout); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) { usage(stderr); return 1; }
    o->scenario = argv[optind];
    return 0;
}

//---------------------------------------------------------------- faults

static void record_fault(app_t *a, const char *kind, const char *cause, int64_t t_us)
{
    if (a->nfaults >= MAX_FAULTS) return;
    fault_rec_t *f = &a->faults[a->nfaults++];
    snprintf(f->kind, sizeof f->kind, "%s", kind);
    snprintf(f->cause, sizeof f->cause, "%s", cause);
    f->t_s = 1e-6 * (double)t_us;
    f->reaction_ms = -1;
    if (!a->o.quiet) fprintf(stderr, "lindy-ctl: t %.3f s: fault %s: %s\n", f->t_s, kind, cause);
}

/* The master's events: runtime faults go to the supervisor; all are recorded. */
static int drive_events(app_t *a, int64_t t_us, int *node)
{
    lindy_co_event_t ev;
    int fault = 0;
    while (lindy_co_master_event_pop(&a->drv.m, &ev) == 1) {
        char cause[96];
        snprintf(cause, sizeof cause, "%s on node %u (code 0x%x)", lindy_co_fault_name(ev.kind), ev.node_id, ev.code);
        record_fault(a, "drive", cause, t_us);
        if (!fault) *node = ev.node_id;
        fault = 1;
    }
    return fault;
}

//---------------------------------------------------------------- set-up

static void on_gt(const lindy_lcm_sub_t *sub, void *user)
{
    app_t *a = user;
    const lindy_ground_truth_t *g = sub->dst;
    a->have_gt = 1;
    if (g->seq > a->gt_seq) a->gt_seq = g->seq;
}

static int setup(app_t *a)
{
    char err[1024];
    lindy_ctl_config_defaults(&a->cfg);
    if (lindy_ctl_config_load(&a->cfg, a->o.scenario, err, sizeof err) ||
        lindy_ctl_config_check(&a->cfg, err, sizeof err)) {
        fprintf(stderr, "lindy-ctl: %s\n", err);
        return 1;
    }
    lindy_plant_config_t *pc = &a->cfg.base.plant;
    if (a->o.seed >= 0) pc->noise.seed = (uint64_t)a->o.seed;
    a->p = lindy_params_find(pc->robot);
    if (!a->p || a->p->nleg != NQ) { fprintf(stderr, "lindy-ctl: robot '%s' is not supported\n", pc->robot); return 1; }
    if (lindy_model_init(&a->model, a->p, NULL) != LINDY_OK) return failf(a, "model", "parameter set rejected"), 2;
    /* The controller sees through the camera it believes in: the true one with the calibration error. */
    lindy_camera_params_t believed;
    lindy_cam_believed(&a->p->camera, a->cfg.base.calib_rot_deg, a->cfg.base.calib_pos_m,
                       pc->noise.seed ^ 0x5eedca1bULL, &believed);
    if (lindy_camera_init(&a->cam, &believed) != LINDY_OK) return failf(a, "camera", "model rejected"), 2;
    lindy_obs_opts_t oo = a->cfg.base.obs;
    if (!a->cfg.base.encoder_sigma_set) {
        const double counts = (double)a->p->leg[0].act.encoder_counts * (double)a->p->leg[0].act.gear_ratio;
        oo.encoder_sigma_rad = (lindy_real_t)(2 * M_PI / counts / sqrt(12.0));
    }
    if (lindy_obs_init(&a->obs, &a->model, &a->cam, &oo, &a->scratch) != LINDY_OK)
        return failf(a, "observer", "options rejected"), 2;
    lindy_ctc_opts_t co;
    lindy_ctc_defaults(&co);
    co.space = (lindy_ctc_space_t)a->cfg.space;
    co.omega_radps = (lindy_real_t)a->cfg.omega_radps;
    co.zeta = (lindy_real_t)a->cfg.zeta;
    co.torque_scale = (lindy_real_t)a->cfg.torque_frac;
    if (lindy_ctc_init(&a->ctc, &a->model, &a->cam, &co, &a->scratch) != LINDY_OK)
        return failf(a, "CTC", "options rejected"), 2;
    a->lead_us = (int64_t)llround(a->cfg.lead_s * 1e6);
    lindy_sm_opts_t so;
    lindy_sm_defaults(&so);
    for (int i = 0; i < NQ; i++) so.torque_limit_nm[i] = a->ctc.tau_max[i];
    for (int i = 0; i < 4; i++) {
        so.work_min[i] = a->p->work_min[i];
        so.work_max[i] = a->p->work_max[i];
    }
    so.track_err_max_m = (lindy_real_t)a->cfg.track_err_max_m;
    so.track_err_max_rad = (lindy_real_t)a->cfg.track_err_max_rad;
    so.deadline_miss_max = a->cfg.deadline_miss_max;
    if (lindy_sm_init(&a->sm, &so) != LINDY_OK) return failf(a, "safety", "options rejected"), 2;
    const char *why = NULL;
    if (lindy_traj_init(&a->traj, &a->cfg.traj, a->p->home, &why) != LINDY_OK)
        return fprintf(stderr, "lindy-ctl: %s: [trajectory]: %s\n", a->o.scenario, why ? why : "cannot be planned"), 1;
    lindy_real_t v[4], acc[4];
    lindy_traj_eval(&a->traj, 0, a->start_pose, v, acc);
    lindy_traj_eval(&a->traj, lindy_traj_duration(&a->traj) + 1, a->end_pose, v, acc);
    if (lindy_ctl_drives_open(&a->drv, a->o.bus, a->p, err, sizeof err)) return failf(a, "drives", err), 2;
    if (lindy_lcm_open(&a->link, a->o.lcm_url, err, sizeof err) != LINDY_LCM_OK) return failf(a, "LCM", err), 2;
    if (lindy_ctl_vision_init(&a->vis, &a->link, &a->model, &a->cam, &a->cfg.base.edge, &a->cfg.base.roi,
                              a->cfg.base.exposure_us, FRAME_TIMEOUT_US))
        return failf(a, "camera", a->vis.err), 2;
    /* The ground truth is the emulated end-effector sensor (space = ee) and, in lockstep, the
     * plant's mark that it has answered a SYNC: it publishes period k's truth after the TPDOs
     * of SYNC k. No other use is made of it. */
    a->gt_seq = -1;
    if ((a->cfg.space == LINDY_SPACE_EE || !a->o.realtime) &&
        lindy_lcm_subscribe_ground_truth(&a->link, &a->gt_sub, NULL, &a->gt, on_gt, a) != LINDY_LCM_OK)
        return failf(a, "LCM", "cannot subscribe to the ground truth"), 2;
    a->ee_rng = pc->noise.seed * 0x9E3779B97F4A7C15ULL + 1;
    if (a->o.realtime) lindy_clock_rt_setup(&a->clk, 80, a->o.cpu, a->rt_msg, sizeof a->rt_msg);
    else snprintf(a->rt_msg, sizeof a->rt_msg, "lockstep: the plant's time, 2 ms per SYNC");
    if (!a->o.quiet) fprintf(stderr, "lindy-ctl: %s; bus %s; %s\n", a->cfg.base.name[0] ? a->cfg.base.name : a->o.scenario,
                             a->drv.info, a->rt_msg);
    return 0;
}

/* NMT reset to NMT start, as fast as the drives answer (the plant stands still meanwhile).
 * The master's clock runs 1 ms per boot step rather than with the wall: the drives'
 * heartbeat timers run in the plant's time, which stands still until the first SYNC, so a
 * boot slowed down by a loaded machine must not age the heartbeats it has seen. */
#define BOOT_STEP_US 1000
#define BOOT_WALL_S 30.0
static int boot(app_t *a)
{
    const double t0 = now_us_wall();
    lindy_co_master_t *m = &a->drv.m;
    if (lindy_co_master_start(m, 0) != 0) return failf(a, "drives", "master start refused");
    int64_t t = 0;
    while (m->phase == LINDY_CO_PHASE_RESET || m->phase == LINDY_CO_PHASE_CONFIG || m->phase == LINDY_CO_PHASE_IDLE) {
        if (g_stop) return failf(a, "boot", "interrupted");
        if (now_us_wall() - t0 > BOOT_WALL_S * 1e6) return failf(a, "boot", "no progress within 30 s of wall time");
        t += BOOT_STEP_US;
        lindy_co_master_process(m, t);
        lindy_ctl_drives_flush(&a->drv);
        lindy_ctl_drives_receive(&a->drv, t, 0, 5);
        lindy_co_master_process(m, t);
        lindy_ctl_drives_flush(&a->drv);
    }
    int node = 0;
    if (m->phase == LINDY_CO_PHASE_FAILED || drive_events(a, t, &node)) {
        lindy_sm_raise(&a->sm, LINDY_CAUSE_BOOT, node, 0);
        return failf(a, "boot", a->nfaults ? a->faults[0].cause : lindy_co_phase_name(m->phase));
    }
    a->t_nmt_us = t;
    lindy_sm_booted(&a->sm, 0);
    if (!a->o.quiet) fprintf(stderr, "lindy-ctl: drives configured in %.0f ms of wall time, enabling\n", 1e-3 * (now_us_wall() - t0));
    return 0;
}

//---------------------------------------------------------------- one cycle

/* Plant (sensor) time of cycle k: the SYNC k starts plant period k. */
static int64_t sim_us(long k) { return (int64_t)k * PERIOD_US; }

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform_pm1(uint64_t *s) { return 2.0 * ((double)(splitmix(s) >> 11) * (1.0 / 9007199254740992.0)) - 1.0; }

/* The reference at t_us (cycle time) for the action of this cycle. */
static void reference(app_t *a, lindy_sm_action_t act, int64_t t_us, lindy_ctc_ref_t *ref)
{
    memset(ref, 0, sizeof *ref);
    if (act == LINDY_ACT_BRAKE) {
        memcpy(ref->x, a->sm.frozen_pose, sizeof ref->x);
        return;
    }
    if (act == LINDY_ACT_TRACK) {
        lindy_traj_eval(&a->traj, (lindy_real_t)(1e-6 * (double)(t_us - a->t_run_us)), ref->x, ref->xd, ref->xdd);
        return;
    }
    if (a->finished || a->t_ready_us < 0) {
        memcpy(ref->x, a->finished ? a->end_pose : a->start_pose, sizeof ref->x);
        return;
    }
    /* READY before the run: from where the robot was enabled to the trajectory's start,
     * a cosine blend over approach_s (3.48's reference must start where the robot is) */
    const double tau = 1e-6 * (double)(t_us - a->t_ready_us) / a->approach_s;
    const double c = tau >= 1 ? 1.0 : tau <= 0 ? 0.0 : 0.5 * (1.0 - cos(M_PI * tau));
    const double w = M_PI / a->approach_s;
    const double cd = tau > 0 && tau < 1 ? 0.5 * w * sin(M_PI * tau) : 0.0;
    const double cdd = tau > 0 && tau < 1 ? 0.5 * w * w * cos(M_PI * tau) : 0.0;
    for (int i = 0; i < 4; i++) {
        const double dp = (double)(a->start_pose[i] - a->ready_pose[i]);
        ref->x[i] = (lindy_real_t)((double)a->ready_pose[i] + c * dp);
        ref->xd[i] = (lindy_real_t)(cd * dp);
        ref->xdd[i] = (lindy_real_t)(cdd * dp);
    }
}

static int nonfinite4(const lindy_real_t *v)
{
    for (int i = 0; i < 4; i++)
        if (!isfinite(v[i])) return 1;
    return 0;
}

typedef struct {
    lindy_real_t q[NQ], qd[NQ], tau[NQ];
    int stale_mask, all_seen, enabled, off, fault, node;
} drive_read_t;

static void read_drives(app_t *a, int64_t t_us, drive_read_t *r)
{
    memset(r, 0, sizeof *r);
    r->all_seen = r->enabled = r->off = 1;
    for (int i = 0; i < NQ; i++) {
        const lindy_co_node_t *n = lindy_co_master_node(&a->drv.m, i);
        r->q[i] = (lindy_real_t)n->q_rad;
        r->qd[i] = (lindy_real_t)n->qd_radps;
        r->tau[i] = (lindy_real_t)n->tau_nm;
        if (n->tpdo1_stale) r->stale_mask |= 1 << i;
        r->all_seen &= n->tpdo1_seen != 0;
        r->enabled &= n->state == LINDY_CO_402_OPERATION_ENABLED;
        /* Torque is off in every state but the three with the power stage on. A node that has
         * not been heard for longer than the RPDO event timer the master wrote into it
         * (0x1400:05) has, by that timer, stopped itself: a cut bus still ends torque-free. */
        const int powered = n->state == LINDY_CO_402_OPERATION_ENABLED || n->state == LINDY_CO_402_SWITCHED_ON ||
                            n->state == LINDY_CO_402_QUICK_STOP_ACTIVE;
        const int64_t unheard_us = (int64_t)n->tpdo1_missed * PERIOD_US;
        const int silent = (n->faults & (1u << LINDY_CO_FAULT_HEARTBEAT_LOST)) != 0 ||
                           (n->rpdo_timer_set && unheard_us >= (int64_t)a->drv.m.opts.rpdo_timeout_ms * 1000 + 2 * PERIOD_US);
        r->off &= !powered || silent;
    }
    r->fault = drive_events(a, t_us, &r->node);
}

/* Observer: start from the encoders, then one update per frame (with the encoders when fused). */
static void observe(app_t *a, const drive_read_t *d, int64_t t_sim, int degraded, double *vvs_us)
{
    *vvs_us = 0;
    if (!a->started) {
        if (!d->all_seen) return;
        if (lindy_obs_start(&a->obs, t_sim, d->q, NULL, a->start_pose) == LINDY_OK) a->started = 1;
        return;
    }
    lindy_ctl_frame_t *f = &a->vis.last;
    if (f->valid) {
        f->valid = 0;
        if (lindy_obs_push(&a->obs, f->pred.leg, f->pred.rod, f->t_mid_us, &f->fit) == LINDY_OK) {
            const lindy_obs_input_t in = { a->cfg.base.obs.fusion ? d->q : NULL, t_sim, a->pose_acc };
            const double t0 = now_us_wall();
            if (lindy_obs_update(&a->obs, &in) != LINDY_OK) a->obs_errors++;
            *vvs_us = now_us_wall() - t0;
        }
    }
    if (degraded) {
        /* encoder-only: the state is the FKM of the encoders, from the last estimate */
        lindy_real_t guess[4];
        memcpy(guess, a->obs.x, sizeof guess);
        if (lindy_obs_start(&a->obs, t_sim, d->q, d->qd, guess) != LINDY_OK) a->obs_errors++;
    }
}

/* The measured state at t_apply: the observer's prediction; for EE the end-effector sensor's
 * sample carried forward with its own rate and the commanded acceleration; the encoders
 * (JOINT) carried forward with their rate. */
static void fill_meas(app_t *a, const drive_read_t *d, int64_t t_sim, int64_t t_apply, lindy_ctc_meas_t *m)
{
    memset(m, 0, sizeof *m);
    lindy_obs_predict(&a->obs, t_apply, a->pose_acc, m->x, m->xd);
    if (a->cfg.space == LINDY_SPACE_EE && a->have_gt) {
        /* thesis 3.3.4.4: an end-effector sensor of 100 um / 0.01 deg, uniform noise */
        const double dt = 1e-6 * (double)(t_apply - a->gt.timestamp_us);
        for (int i = 0; i < 4; i++) {
            const double noise = i < 3 ? a->cfg.ee_noise_m : a->cfg.ee_noise_deg * M_PI / 180.0;
            m->x[i] = (lindy_real_t)(a->gt.pose[i] + noise * uniform_pm1(&a->ee_rng) + dt * a->gt.pose_vel[i] +
                                     0.5 * dt * dt * (double)a->pose_acc[i]);
            m->xd[i] = (lindy_real_t)(a->gt.pose_vel[i] + dt * (double)a->pose_acc[i]);
        }
    }
    /* Joint rates by the backward difference of the encoders (TPDO1, every SYNC): the drives'
     * velocity actual comes with TPDO2, only every 4th SYNC. The difference is centred half a
     * period back, hence the extra half period of extrapolation. */
    const lindy_real_t dtq = (lindy_real_t)(1e-6 * (double)(t_apply - t_sim) + 0.5 * 1e-6 * PERIOD_US);
    for (int i = 0; i < NQ; i++) {
        const lindy_real_t qd = a->have_q_prev ? (d->q[i] - a->q_prev[i]) / (lindy_real_t)(1e-6 * PERIOD_US) : d->qd[i];
        m->q[i] = d->q[i] + dtq * qd;
        m->qd[i] = qd;
    }
    memcpy(a->q_prev, d->q, sizeof a->q_prev);
    a->have_q_prev = 1;
}

static void reference(app_t *a, lindy_sm_action_t act, int64_t t_us, lindy_ctc_ref_t *ref);

/* Telemetry holds the reference and the estimate at the cycle instant t_us, the instant of
 * the plant's ground truth of the same period (the control law uses both 1.5 periods later). */
static void publish(app_t *a, int64_t t_us, lindy_sm_action_t act, const lindy_ctc_meas_t *meas_apply,
                    const lindy_ctc_out_t *out, const drive_read_t *d, const float stage[4], float wake_us, int missed)
{
    lindy_ctc_ref_t ref_now;
    reference(a, act, t_us, &ref_now);
    const lindy_ctc_ref_t *ref = &ref_now;
    lindy_ctc_meas_t now = *meas_apply;
    if (a->started) lindy_obs_predict(&a->obs, t_us, a->pose_acc, now.x, now.xd);
    const lindy_ctc_meas_t *meas = &now;
    lindy_ctl_telemetry_t *t = &a->tel;
    memset(t, 0, sizeof *t);
    t->timestamp_us = t_us;
    t->seq = a->k;
    t->state = (int8_t)a->sm.state;
    t->action = (int8_t)act;
    t->fault_cause = (int8_t)a->sm.fault.cause;
    t->degraded = (int8_t)a->sm.degraded;
    t->space = (int8_t)a->cfg.space;
    for (int i = 0; i < 4; i++) {
        t->pose_ref[i] = ref->x[i];
        t->vel_ref[i] = ref->xd[i];
        t->pose_est[i] = meas->x[i];
        t->vel_est[i] = meas->xd[i];
        t->q[i] = d->q[i];
        t->tau_cmd[i] = out->tau[i];
        t->tau_meas[i] = d->tau[i];
        if (out->saturated[i]) t->saturated |= (int8_t)(1 << i);
    }
    t->stale = (int8_t)d->stale_mask;
    const double dx = ref->x[0] - meas->x[0], dy = ref->x[1] - meas->x[1], dz = ref->x[2] - meas->x[2];
    t->track_err_m = sqrt(dx * dx + dy * dy + dz * dz);
    t->track_err_rad = fabs((double)(ref->x[3] - meas->x[3]));
    t->roi_leg = -1;
    t->roi_pred_err_px = -1;
    t->roi_resid_px = (float)a->obs.stats.resid_px;
    t->wake_late_us = wake_us;
    t->edgefit_us = stage[0];
    t->vvs_us = stage[1];
    t->ctc_us = stage[2];
    t->core_us = stage[0] + stage[1] + stage[2];
    t->deadline_missed = (int8_t)missed;
    const lindy_ctl_frame_t *f = &a->vis.last;
    if (stage[3] > 0) {
        t->roi_leg = (int8_t)f->pred.leg;
        t->roi_sides = (int8_t)f->sides;
        t->roi_pred_err_px = (float)f->pred_err_px;
    }
    lindy_lcm_publish_ctl_telemetry(&a->link, NULL, t);
}

/* Run-plan transitions after the supervisor's step: settle, run, hold. */
static void plan(app_t *a, int64_t t_sim)
{
    if (a->sm.state == LINDY_SM_READY && a->t_ready_us < 0) {
        a->t_ready_us = t_sim;
        a->t_end_us = t_sim + (int64_t)llround(a->cfg.base.plant.duration_s * 1e6);
        memcpy(a->ready_pose, a->sm.frozen_pose, sizeof a->ready_pose);
        double d2 = 0;
        for (int i = 0; i < 3; i++) d2 += (double)((a->start_pose[i] - a->ready_pose[i]) * (a->start_pose[i] - a->ready_pose[i]));
        /* a cosine blend of length d over T peaks at pi^2 d / (2 T^2): keep it under APPROACH_ACCEL */
        a->approach_s = fmax(APPROACH_MIN_S, sqrt(M_PI * M_PI * sqrt(d2) / (2.0 * APPROACH_ACCEL)));
    }
    if (a->sm.state == LINDY_SM_READY && !a->finished && a->t_run_us < 0 &&
        t_sim >= a->t_ready_us + (int64_t)llround((a->approach_s + a->cfg.settle_s) * 1e6)) {
        if (lindy_sm_start(&a->sm, t_sim) == LINDY_OK) a->t_run_us = t_sim;
    }
    if (a->sm.state == LINDY_SM_RUN) {
        const int64_t traj_end = a->t_run_us + (int64_t)llround((double)lindy_traj_duration(&a->traj) * 1e6);
        if (t_sim >= traj_end || t_sim >= a->t_end_us - (int64_t)llround(a->cfg.hold_s * 1e6)) {
            lindy_sm_finish(&a->sm, t_sim);
            a->finished = 1;
        }
    }
}

/* [fault.N] kind = nan_torque: the control law's output of the target motor(s) becomes NaN. */
static void inject_nan(const app_t *a, int64_t t_sim, lindy_ctc_out_t *out)
{
    for (int f = 0; f < a->cfg.n_nan_fault; f++) {
        const lindy_ctl_nan_fault_t *n = &a->cfg.nan_fault[f];
        const int64_t t0 = (int64_t)llround(n->at_s * 1e6);
        const int64_t t1 = t0 + (n->duration_s > 0 ? (int64_t)llround(n->duration_s * 1e6) : PERIOD_US);
        if (t_sim < t0 || t_sim >= t1) continue;
        for (int i = 0; i < NQ; i++)
            if (n->target == 0 || n->target == i + 1) out->tau[i] = (lindy_real_t)NAN;
    }
}

/* Milliseconds left until cycle k's deadline + by_us (at least 0). */
static int budget_ms(const app_t *a, long k, int64_t by_us)
{
    const int64_t left = lindy_clock_deadline_ns(&a->clk, k) + by_us * 1000 - lindy_clock_mono_ns();
    return left > 0 ? (int)((left + 999999) / 1000000) : 0;
}

static int all_tpdo2_seen(const lindy_co_master_t *m)
{
    for (int i = 0; i < m->n; i++)
        if (m->node[i].tpdo2_every > 0 && !m->node[i].tpdo2_seen) return 0;
    return 1;
}

/* Lockstep: the TPDOs of SYNC k, until all have come or the plant has published period k's
 * truth (sent after them), bounded by the long wait. Two transports do not keep their order
 * (SocketCAN's vcan delivers from a softirq, as the loopback UDP does), so after the truth
 * the missing frames get a grace of LOCKSTEP_GRACE_MS: only what is still missing then was
 * dropped. */
static int lockstep_receive(app_t *a, int64_t t_m, long k)
{
    const unsigned what = LINDY_CO_RX_TPDO1 | LINDY_CO_RX_TPDO2;
    const double end = now_us_wall() + 1e3 * LOCKSTEP_WAIT_MS;
    a->vis.now_us = sim_us(k);
    for (;;) {
        if (lindy_ctl_drives_receive(&a->drv, t_m, what, 1)) return 0;
        if (lindy_lcm_handle(&a->link, 0) < 0) return -1;
        if (a->gt_seq >= k) {
            lindy_ctl_drives_receive(&a->drv, t_m, what, LOCKSTEP_GRACE_MS);
            return 0;
        }
        if (now_us_wall() > end) return 0;
    }
}

static int cycle(app_t *a)
{
    const long k = a->k;
    float wake_us = 0;
    int64_t t_sim = sim_us(k), t_m = a->t_nmt_us + sim_us(k);
    /* The plant computes a period per SYNC in both modes, so plant time is the SYNC count;
     * in real time the absolute timer paces the SYNCs. */
    if (a->o.realtime) wake_us = (float)(1e-3 * (double)lindy_clock_wait_cycle(&a->clk, k));
    lindy_co_master_t *m = &a->drv.m;
    if (lindy_co_master_cycle_begin(m, t_m) < 0) return failf(a, "drives", "cycle refused");
    lindy_ctl_drives_flush(&a->drv);
    /* Real time: the answers are due within the cycle; the plant computes its period when the
     * SYNC arrives, like a drive that answers it, so they come well before the deadline. */
    if (a->o.realtime) {
        lindy_ctl_drives_receive(&a->drv, t_m, LINDY_CO_RX_TPDO1 | LINDY_CO_RX_TPDO2, budget_ms(a, k, REALTIME_TPDO_BY_US));
    } else if (lockstep_receive(a, t_m, k) < 0) {
        return failf(a, "LCM receive", "failed");
    }
    if (!a->o.realtime && m->phase >= LINDY_CO_PHASE_ENABLE && !all_tpdo2_seen(m)) {
        /* Until a drive's first TPDO2 the master cannot know on which SYNC it comes, so it
         * does not wait for it; in lockstep a short window keeps that first frame in the
         * cycle it answers, whatever the machine's load. */
        lindy_ctl_drives_receive(&a->drv, t_m, 0, LOCKSTEP_FIRST_TPDO2_MS);
    }
    lindy_co_master_cycle_end(m, t_m);
    drive_read_t d;
    read_drives(a, t_m, &d);
    if (d.stale_mask) a->stale_cycles++;
    /* the frame requested last cycle */
    float stage[4] = { 0, 0, 0, 0 };
    if (a->req_start[k % REQ_RING] >= 0) {
        const int got = lindy_ctl_vision_wait(&a->vis, t_sim, a->o.realtime ? budget_ms(a, k, REALTIME_FRAME_BY_US)
                                                        : a->frame_misses >= 2 ? LOCKSTEP_SHORT_WAIT_MS : LOCKSTEP_FRAME_WAIT_MS,
                                              a->req_seq[k % REQ_RING]);
        a->frame_misses = got ? 0 : a->frame_misses + 1;
        if (got < 0) return failf(a, "camera", a->vis.err);
        if (got) { stage[0] = (float)a->vis.last.fit_us; stage[3] = 1; }
    }
    const int camera_ok = stage[3] > 0 && a->vis.last.sides > 0;
    double vvs_us;
    observe(a, &d, t_sim, a->sm.degraded, &vvs_us);
    stage[1] = (float)vvs_us;
    /* The torque of this cycle acts over the next period, after the drive's lag: the law
     * takes the state and the reference at t_sim + lead_s ([controller] lead_s). */
    const int64_t t_apply = t_sim + a->lead_us;
    lindy_ctc_meas_t meas;
    fill_meas(a, &d, t_sim, t_apply, &meas);
    lindy_sm_input_t in;
    memset(&in, 0, sizeof in);
    in.t_us = t_sim;
    in.drive_fault = d.fault;
    in.drive_node = d.node;
    in.drives_enabled = d.enabled;
    in.drives_off = d.off;
    in.camera_ok = camera_ok;
    in.observer_diverged = a->obs.diverged;
    /* an overrun: the previous cycle ended after this cycle's deadline */
    in.deadline_missed = a->last_missed;
    in.nonfinite = nonfinite4(meas.x) || nonfinite4(meas.xd) || nonfinite4(d.q);
    for (int i = 0; i < NQ; i++) in.tau_meas_nm[i] = d.tau[i];
    memcpy(in.pose, meas.x, sizeof in.pose);
    in.have_pose = a->started;
    if (a->sm.state == LINDY_SM_RUN) {
        lindy_ctc_ref_t r0;
        reference(a, LINDY_ACT_TRACK, t_apply, &r0);
        const double dx = r0.x[0] - meas.x[0], dy = r0.x[1] - meas.x[1], dz = r0.x[2] - meas.x[2];
        in.track_err_m = (lindy_real_t)sqrt(dx * dx + dy * dy + dz * dz);
        in.track_err_rad = (lindy_real_t)fabs((double)(r0.x[3] - meas.x[3]));
    }
    const lindy_sm_state_t before = a->sm.state;
    const lindy_sm_action_t act = lindy_sm_step(&a->sm, &in);
    if (a->sm.state != before && a->sm.fault.cause != LINDY_CAUSE_NONE && before != LINDY_SM_STOPPING &&
        (a->sm.state == LINDY_SM_STOPPING || a->sm.state == LINDY_SM_SAFE)) {
        char cause[96];
        snprintf(cause, sizeof cause, "%s (detail %d)", lindy_sm_cause_name(a->sm.fault.cause), a->sm.fault.detail);
        if (a->sm.fault.cause != LINDY_CAUSE_DRIVE) record_fault(a, lindy_sm_cause_name(a->sm.fault.cause), cause, t_sim);
    }
    lindy_ctc_ref_t ref;
    reference(a, act, t_apply, &ref);
    lindy_ctc_out_t out;
    memset(&out, 0, sizeof out);
    if (act == LINDY_ACT_HOLD || act == LINDY_ACT_TRACK || act == LINDY_ACT_BRAKE) {
        const double t0 = now_us_wall();
        const int rc = lindy_ctc_step(&a->ctc, &ref, &meas, &out);
        stage[2] = (float)(now_us_wall() - t0);
        if (rc != LINDY_OK) a->ctc_errors++;
        /* the observer's prior is the commanded acceleration, unless a motor saturates and the
         * command will not be realised */
        if (out.nsaturated == 0) memcpy(a->pose_acc, out.pose_acc, sizeof a->pose_acc);
        else memset(a->pose_acc, 0, sizeof a->pose_acc);
    } else {
        memset(a->pose_acc, 0, sizeof a->pose_acc);
    }
    inject_nan(a, t_sim, &out);
    if (nonfinite4(out.tau) && act != LINDY_ACT_TORQUE_OFF) {
        /* A NaN must never reach the drives: zero torque this cycle, and the supervisor stops. */
        for (int i = 0; i < NQ; i++) out.tau[i] = 0;
        if (a->sm.fault.cause == LINDY_CAUSE_NONE) record_fault(a, "nonfinite", "NaN in the control law's torque", t_sim);
        lindy_sm_raise(&a->sm, LINDY_CAUSE_NONFINITE, 0, t_sim);
    }
    if (act == LINDY_ACT_TORQUE_OFF && !a->shutdown_sent) {
        lindy_co_master_shutdown(m, t_m, LINDY_CO_SHUTDOWN_DISABLE);
        a->shutdown_sent = 1;
    }
    for (int i = 0; i < NQ; i++) lindy_co_master_set_torque(m, i, act == LINDY_ACT_TORQUE_OFF ? 0.0 : (double)out.tau[i]);
    lindy_co_master_cycle_send(m, t_m);
    lindy_ctl_drives_flush(&a->drv);
    /* The window of the leg two cycles ahead, exposed from that period's start (thesis
     * 3.48-3.49). Two, not one: the plant takes LCM requests when its period starts, and the
     * request of this cycle has no ordering against the SYNC that starts the next period, so
     * a lead of one period would make the exposure depend on which came first. */
    a->req_start[(k + 2) % REQ_RING] = -1;
    if (a->started) {
        lindy_real_t xp[4], xdp[4];
        const int64_t t_exp = t_sim + 2 * PERIOD_US;
        lindy_obs_predict(&a->obs, t_exp + a->cfg.base.exposure_us / 2, a->pose_acc, xp, xdp);
        const int sent = lindy_ctl_vision_request(&a->vis, (int)((k + 2) % NQ), t_sim, t_exp, xp);
        if (sent < 0) return failf(a, "camera", a->vis.err);
        a->req_start[(k + 2) % REQ_RING] = t_exp;
        a->req_seq[(k + 2) % REQ_RING] = lindy_ctl_vision_last_seq(&a->vis);
    }
    plan(a, t_sim);
    const int missed = a->o.realtime && (lindy_clock_mono_ns() - lindy_clock_deadline_ns(&a->clk, k)) > PERIOD_US * 1000LL;
    if (missed) a->deadline_misses++;
    a->last_missed = missed;
    publish(a, t_sim, act, &meas, &out, &d, stage, wake_us, missed);
    a->k++;
    return 0;
}

//---------------------------------------------------------------- report and main

static int write_report(const app_t *a)
{
    if (!a->o.out) return 0;
    char path[1024];
    snprintf(path, sizeof path, "%s/ctl.json", a->o.out);
    FILE *f = fopen(path, "w");
    if (!f) return fprintf(stderr, "lindy-ctl: cannot write %s: %s\n", path, strerror(errno)), -1;
    fprintf(f, "{\"final_state\": \"%s\", \"space\": \"%s\", \"bus\": \"%s\", \"cycles\": %ld, \"faults\": [",
            lindy_sm_state_name(a->sm.state), lindy_space_name(a->cfg.space), lindy_can_name(a->drv.can), a->k);
    for (int i = 0; i < a->nfaults; i++) {
        const fault_rec_t *r = &a->faults[i];
        double react = r->reaction_ms;
        if (i == 0 && a->sm.fault.reaction_us >= 0) react = 1e-3 * (double)a->sm.fault.reaction_us;
        fprintf(f, "%s{\"kind\": \"%s\", \"t_s\": %.4f, \"cause\": \"%s\", \"reaction_ms\": %.3f}", i ? ", " : "", r->kind,
                r->t_s, r->cause, react);
    }
    const lindy_co_master_stats_t *s = &a->drv.m.stat;
    fprintf(f, "],\n   \"drives\": {\"stale_cycles\": %ld, \"rx_frames\": %u, \"rx_malformed\": %u, \"rx_rejected\": %u, "
               "\"tx_failed\": %ld, \"events\": %u},\n", a->stale_cycles, s->rx_frames, s->rx_malformed, s->rx_rejected,
            a->drv.tx_failed, s->events);
    const lindy_roicam_stats_t *c = &a->vis.drv.stats;
    fprintf(f, "   \"camera\": {\"requests\": %ld, \"frames\": %ld, \"unplaced\": %ld, \"losses\": %ld, \"timeouts\": %ld, "
               "\"malformed\": %ld, \"stale\": %ld, \"duplicate\": %ld, \"busy\": %ld},\n", a->vis.requests, a->vis.frames,
            a->vis.unplaced, a->vis.losses, c->timeouts, c->malformed, c->stale, c->duplicate, a->vis.busy);
    fprintf(f, "   \"errors\": {\"ctc\": %ld, \"observer\": %ld}, \"deadline_misses\": %ld, \"clock\": \"%s\"}\n", a->ctc_errors,
            a->obs_errors, a->deadline_misses, a->rt_msg);
    fclose(f);
    return 0;
}

static int run(app_t *a)
{
    if (boot(a)) return -1;
    a->t_ready_us = a->t_run_us = -1;
    for (int i = 0; i < REQ_RING; i++) a->req_start[i] = -1;
    if (a->o.realtime) lindy_clock_start(&a->clk, (int64_t)PERIOD_US * 1000);
    long safe_cycles = 0, shutdown_cycles = 0;
    const long max_cycles = (long)((a->cfg.base.plant.duration_s + 10.0) / 0.002);
    while (!g_stop && a->k < max_cycles) {
        if (a->k == ALLOC_MARK_CYCLE && lindy_alloc_mark) lindy_alloc_mark(1, 0);
        if (cycle(a)) return -1;
        const lindy_sm_state_t s = a->sm.state;
        if (s == LINDY_SM_SAFE || s == LINDY_SM_FAULT) safe_cycles++;
        const int done = (s == LINDY_SM_READY && a->t_ready_us >= 0 && sim_us(a->k) >= a->t_end_us) || safe_cycles > 25;
        if (done && !a->shutdown_sent) {
            lindy_co_master_shutdown(&a->drv.m, a->t_nmt_us + sim_us(a->k), LINDY_CO_SHUTDOWN_DISABLE);
            a->shutdown_sent = 1;
        }
        if (a->shutdown_sent && (lindy_co_master_shutdown_done(&a->drv.m) || ++shutdown_cycles > 500)) break;
        if (a->sm.state == LINDY_SM_INIT && a->k > 2500) {
            lindy_sm_raise(&a->sm, LINDY_CAUSE_BOOT, 0, sim_us(a->k));
            record_fault(a, "boot", "drives not enabled, or no state estimate, within 5 s", sim_us(a->k));
        }
    }
    if (a->k > ALLOC_MARK_CYCLE && lindy_alloc_mark) lindy_alloc_mark(0, a->k - ALLOC_MARK_CYCLE);
    lindy_ctl_drives_flush(&a->drv);
    return 0;
}

int main(int argc, char **argv)
{
    static app_t a;
    if (parse_args(argc, argv, &a.o)) return 1;
    int rc = setup(&a);
    if (rc) {
        if (a.err[0]) fprintf(stderr, "lindy-ctl: %s\n", a.err);
        return rc;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    if (a.o.out) mkdir(a.o.out, 0777);
    const int failed = run(&a);
    if (failed) fprintf(stderr, "lindy-ctl: %s\n", a.err);
    write_report(&a);
    if (!a.o.quiet)
        fprintf(stderr, "lindy-ctl: %ld cycles, final state %s%s%s\n", a.k, lindy_sm_state_name(a.sm.state),
                a.sm.fault.cause ? ", fault " : "", a.sm.fault.cause ? lindy_sm_cause_name(a.sm.fault.cause) : "");
    lindy_ctl_drives_close(&a.drv);
    lindy_lcm_close(&a.link);
    if (failed || a.sm.state == LINDY_SM_FAULT) return 2;
    return 0;
}
