/* lindy-calibrate: the camera-robot calibration from the legs' edges (thesis
 * 4.1.3), through the HIL stack.
 *
 *   lindy-calibrate SCENARIO.ini --out DIR [--seed N] [--reuse] [--quiet]
 *
 * 1. Poses (tools/calibrate/calib_poses.h): candidates in the workspace,
 *    the best conditioned subset of [calibration] poses of them chosen with
 *    the camera the controller believes in (the scenario's [noise] calib_*
 *    keys: the prior calibration being improved, mounting and intrinsics).
 * 2. The motion: a waypoints scenario visiting them with a hold at each,
 *    the controller in joint space on the encoders, 96 px windows (CALIB_ROI_PX), the
 *    scenario's own [noise], [plant], [camera] and [fault.N], run by
 *    lindy-run --lockstep (the plant, the CAN drives and lindy-ctl, the
 *    normal HIL stack) into DIR/run, with DIR/believed.ini as its camera.
 * 3. The images (tools/calibrate/calib_collect.h): the frames of DIR/run's
 *    log exposed during each hold, the rods placed by the encoders' forward
 *    kinematics, their edges found by a coarse search and edge_fit.
 * 4. The estimate: the linear solution (4.1)-(4.8) and the non-linear
 *    refinement (calib_linear.h, calib_refine.h), then the edges searched
 *    again through that estimate and the refinement repeated. The coarse to
 *    fine correction (4.9)-(4.11) of the believed camera is reported beside,
 *    not used: per hold, the position the edges give through the believed
 *    camera against the encoders' (README: the offset is not the rigid one
 *    (4.9) assumes on this robot and camera).
 *
 * Writes DIR/calibration.ini (the [camera] section lindy-run, lindy-ctl
 * --calibration read), DIR/calibration.json and DIR/residuals.png. The
 * plant's true camera (the parameter set's) is read only to report the
 * error of the estimate. Exit 0 calibrated; 1 bad usage or scenario (too
 * few poses among them); 2 the run or the estimation failed (the reason
 * printed); 3 the plot could not be written.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "calibrate/calib_c2f.h"
#include "calibrate/calib_collect.h"
#include "calibrate/calib_estimate.h"
#include "calibrate/calib_la.h"
#include "calibrate/calib_linear.h"
#include "calibrate/calib_poses.h"
#include "calibrate/calib_refine.h"
#include "calibrate/calib_report.h"
#include "calibrate/calib_scenario.h"
#include "camera/camera_model.h"
#include "cli.h"
#include "conf/conf_camera.h"
#include "conf/conf_ini.h"
#include "conf/conf_set.h"
#include "conf/conf_text.h"
#include "conf/conf_traj.h"
#include "ctl/ctl_config.h"
#include "lindy_vec.h"
#include "replay/replay_log.h"
#include "robot/robot_params.h"
#include "vision/edge_kin.h"

#define PATH_MAX_OUT 900
/* The run's windows: the largest the controller ran the calibration motion with. With 112 or 128 px the runs
 * stopped SAFE 0.2 s in (observer, workspace), with or without a calibration error; 96 px ran to READY with
 * 3 deg / 10 mm. Near the home pose the four legs' rods image within some 100 px of each other, so such windows
 * hold other legs' rods too, the likely cause (not established). */
#define CALIB_ROI_PX 96
#define INTR_DEFAULT_NAME "auto" /* README "Vision", calibration: auto against none and all */

typedef struct {
    const char *scenario, *out;
    long long seed; /* -1: the scenario's */
    int reuse, quiet;
    const char *sets[LINDY_CFG_SET_MAX]; /* --set, applied to the scenario's text in order */
    int nsets;
} options_t;

static lindy_model_t g_model;
static lindy_calib_set_t g_cand, g_set;
static lindy_calib_refine_t g_ref;
static lindy_replay_log_t g_log;

static void usage(FILE *f)
{
    fprintf(f, "usage: lindy-calibrate SCENARIO.ini --out DIR [--seed N] [--set SECTION.KEY=VALUE]... [--reuse] [--quiet]\n"
               "  brings the robot through lindy-run (plant, CAN drives, lindy-ctl in joint space) to a set of\n"
               "  calibration poses, finds the legs' edges in the camera's windows and estimates the camera pose\n"
               "  in the base frame (thesis 4.1.3). SCENARIO's [calibration] section: poses (12), candidates (48),\n"
               "  box_frac, hold_s, speed_mps, accel_mps2, jerk_mps3, margin_px (tools/calibrate/calib_poses.h), and\n"
               "  intrinsics = auto | none | all | a list of focal, center, k1 (" INTR_DEFAULT_NAME "): those refined beside\n"
               "  the pose (auto: all, kept when one is 3 standard deviations from the believed value);\n"
               "  its [noise], [plant], [camera], [fault.N] go to the run, [noise] calib_rot_deg, calib_pos_m,\n"
               "  calib_focal_frac, calib_center_px, calib_k1 make the camera believed before calibrating.\n"
               "  --out DIR   writes DIR/calibration.ini (for --calibration), DIR/calibration.json, DIR/residuals.png,\n"
               "              and the run in DIR/run\n"
               "  --seed N    the run's seed (default: the scenario's)\n"
               "  --set SECTION.KEY=VALUE  a key of SCENARIO changed (or added) before it is read; repeatable\n"
               "  --reuse     estimate from DIR/run of an earlier call with the same scenario instead of running\n"
               "  --quiet     no progress lines\n"
               "  --help, --version\n"
               "Exit status: 0 calibrated; 1 bad usage or scenario (too few poses among them); 2 the run or the\n"
               "estimation failed (the reason on stderr); 3 the plot could not be written.\n");
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option longopts[] = { { "out", required_argument, 0, 'o' }, { "seed", required_argument, 0, 's' },
                                              { "set", required_argument, 0, 'S' },
                                              { "reuse", no_argument, 0, 'r' },     { "quiet", no_argument, 0, 'q' },
                                              { "help", no_argument, 0, 'h' },      { "version", no_argument, 0, 'V' },
                                              { 0, 0, 0, 0 } };
    memset(o, 0, sizeof *o);
    o->seed = -1;
    int c;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': o->out = optarg; break;
        case 's': {
            char *end;
            errno = 0;
            o->seed = strtoll(optarg, &end, 10);
            if (errno || *end || o->seed < 0) {
                fprintf(stderr, "lindy-calibrate: --seed '%s': expected an integer >= 0\n", optarg);
                return 1;
            }
            break;
        }
        case 'S':
            if (o->nsets == LINDY_CFG_SET_MAX) {
                fprintf(stderr, "lindy-calibrate: more than %d --set options\n", LINDY_CFG_SET_MAX);
                return 1;
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 'r': o->reuse = 1; break;
        case 'q': o->quiet = 1; break;
        case 'h': usage(stdout); exit(0);
        case 'V': lindy_cli_print_version("lindy-calibrate"); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 1;
    }
    o->scenario = argv[optind];
    if (!o->out || !o->out[0] || strlen(o->out) > PATH_MAX_OUT) {
        fprintf(stderr, "lindy-calibrate: --out DIR is required (at most %d characters)\n", PATH_MAX_OUT);
        return 1;
    }
    return 0;
}

//---------------------------------------------------------------- the motion

/* The segments between the planned poses, sampled: a pose whose path from the one before leaves the reach of the
 * IKM is dropped, with a message. Returns the poses kept. */
static int drop_unreachable(lindy_calib_plan_t *plan, const lindy_robot_params_t *p, int quiet)
{
    lindy_real_t from[LINDY_NPOSE];
    memcpy(from, p->home, sizeof from);
    int kept = 0;
    for (int i = 0; i < plan->nchosen; i++) {
        int ok = 1;
        for (int k = 1; k <= 50 && ok; k++) {
            lindy_real_t x[LINDY_NPOSE];
            for (int c = 0; c < LINDY_NPOSE; c++) x[c] = from[c] + (plan->pose[i][c] - from[c]) * (lindy_real_t)(k / 50.0);
            lindy_kin_t kin;
            ok = lindy_kin_ikm(&g_model, x, &kin) == LINDY_OK;
        }
        if (!ok) {
            if (!quiet)
                fprintf(stderr, "lindy-calibrate: pose %d (%.3f %.3f %.3f) skipped: the straight path to it leaves the reach of "
                                "the legs\n", i + 1, plan->pose[i][0], plan->pose[i][1], plan->pose[i][2]);
            continue;
        }
        memmove(plan->pose[kept], plan->pose[i], sizeof plan->pose[i]);
        memcpy(from, plan->pose[i], sizeof from);
        kept++;
    }
    plan->nchosen = kept;
    return kept;
}

/* When the motion arrives at each pose, s after its start (RUN): the first sample of the planned path at it. */
static double g_arrive_s[LINDY_CALIB_PLAN_MAX_POSES];

static void arrival_times(const lindy_traj_t *traj, const lindy_calib_plan_t *plan)
{
    const double end = (double)lindy_traj_duration(traj);
    for (int i = 0, k = 0; i < plan->nchosen; i++) {
        g_arrive_s[i] = end;
        for (; k * LINDY_PERIOD_S <= end; k++) {
            lindy_real_t x[4], xd[4], xdd[4];
            if (lindy_traj_eval(traj, (lindy_real_t)(k * LINDY_PERIOD_S), x, xd, xdd) != LINDY_OK) break;
            double d2 = 0;
            for (int c = 0; c < 3; c++) d2 += (x[c] - plan->pose[i][c]) * (x[c] - plan->pose[i][c]);
            if (d2 < 1e-10) {
                g_arrive_s[i] = k * LINDY_PERIOD_S;
                break;
            }
        }
    }
}

/* The planned motion's duration, planned by the core's planner from the section's text, and checked as the
 * controller will check it. 0, or 1 printed. */
static int plan_duration(const char *traj_text, const lindy_calib_plan_t *plan, const lindy_robot_params_t *p, double *traj_s)
{
    lindy_traj_spec_t spec;
    lindy_traj_spec_defaults(&spec);
    char line[LINDY_INI_VALUE_MAX + 100], err[512];
    const char *q = traj_text;
    while (*q) {
        const char *nl = strchr(q, '\n');
        const size_t n = nl ? (size_t)(nl - q) : strlen(q);
        if (n >= sizeof line) return 1;
        memcpy(line, q, n);
        line[n] = 0;
        q += n + (nl ? 1 : 0);
        char *eq = strstr(line, " = ");
        if (!eq) continue;
        *eq = 0;
        if (lindy_traj_config_set(&spec, line, eq + 3, err, sizeof err)) {
            fprintf(stderr, "lindy-calibrate: the calibration motion: %s\n", err);
            return 1;
        }
    }
    static lindy_traj_t traj;
    const char *why = NULL;
    if (lindy_traj_init(&traj, &spec, p->home, &why) != LINDY_OK) {
        fprintf(stderr, "lindy-calibrate: the calibration motion is refused by the planner: %s\n", why ? why : "?");
        return 1;
    }
    if (lindy_traj_config_check_motion(&traj, &g_model, err, sizeof err)) {
        fprintf(stderr, "lindy-calibrate: the calibration motion: %s\n", err);
        return 1;
    }
    *traj_s = (double)lindy_traj_duration(&traj);
    arrival_times(&traj, plan);
    return 0;
}

static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const int bad = fputs(text, f) < 0;
    return (fclose(f) || bad) ? -1 : 0;
}

static int write_camera(const char *path, const lindy_camera_params_t *cam, const char *note)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const int bad = lindy_conf_camera_write(f, cam, note);
    return (fclose(f) || bad) ? -1 : 0;
}

//---------------------------------------------------------------- the run

static volatile sig_atomic_t g_stop;
static void on_signal(int sig) { g_stop = sig; }

/* Follows lindy-run's own progress line ("t T s  STATE ...") in the text it wrote: once in RUN, the pose the motion
 * is at or heading to. The line comes every 0.25 s of wall time, so RUN's start is known to that much and the pose
 * shown may lag by one. */
typedef struct {
    char line[512];
    size_t len;
    double t_run, t;
    int npose;
} follow_t;

static void follow_segment(follow_t *fw)
{
    fw->line[fw->len] = 0;
    double t;
    char state[16];
    if (sscanf(fw->line, " t %lf s %15s", &t, state) == 2) {
        fw->t = t;
        if (fw->t_run < 0 && !strcmp(state, "RUN")) fw->t_run = t;
    }
    fw->len = 0;
}

static void follow_text(follow_t *fw, const char *buf, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (buf[i] == '\r' || buf[i] == '\n') follow_segment(fw);
        else if (fw->len + 1 < sizeof fw->line) fw->line[fw->len++] = buf[i];
    }
}

static int follow_pose(const follow_t *fw)
{
    if (fw->t_run < 0) return 0;
    int i = 0;
    while (i < fw->npose && g_arrive_s[i] <= fw->t - fw->t_run) i++;
    return i < 1 ? 1 : i;
}

/* lindy-run on the calibration scenario, its output in log_path, and a progress line while it runs: the pose the
 * robot is taking, from lindy-run's own progress line. Its exit status, or -1 when it could not be started. */
static int run_hil(const char *bin_dir, const char *scen, const char *run_dir, const char *believed, uint64_t seed,
                   const char *log_path, int npose, int quiet)
{
    char bin[1100], seed_s[32];
    snprintf(bin, sizeof bin, "%s/lindy-run", bin_dir);
    snprintf(seed_s, sizeof seed_s, "%llu", (unsigned long long)seed);
    /* a loopback bus of the run's own: calibrations side by side, or beside a vcan0 user, do not hear each other */
    char *argv[] = { bin, (char *)scen, "--lockstep", "--bus", "loopback", "--out", (char *)run_dir, "--seed", seed_s, "--calibration",
                     (char *)believed, "--no-plots", NULL };
    FILE *log = fopen(log_path, "w");
    int fd[2];
    if (!log || pipe(fd)) {
        if (log) fclose(log);
        return -1;
    }
    const pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (dup2(fileno(log), 1) < 0 || dup2(fd[1], 2) < 0) _exit(127);
        close(fd[0]);
        execv(bin, argv);
        _exit(127);
    }
    close(fd[1]);
    struct timespec now, start;
    clock_gettime(CLOCK_MONOTONIC, &start);
    follow_t fw = { .t_run = -1, .npose = npose };
    int status = 0, shown = -1;
    for (;;) {
        struct pollfd pf = { fd[0], POLLIN, 0 };
        char buf[4096];
        if (poll(&pf, 1, 250) > 0) {
            const ssize_t n = read(fd[0], buf, sizeof buf);
            if (n > 0) {
                fwrite(buf, 1, (size_t)n, log);
                follow_text(&fw, buf, (size_t)n);
            }
        }
        const pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) break;
        if (g_stop) kill(pid, SIGTERM); /* lindy-run stops both processes itself */
        clock_gettime(CLOCK_MONOTONIC, &now);
        const int at = follow_pose(&fw);
        if (!quiet && (at != shown || fw.t_run < 0)) {
            if (at == 0) fprintf(stderr, "\r  lindy-run: booting and homing, t %.2f s ", fw.t);
            else fprintf(stderr, "\r  lindy-run: pose %d/%d, t %.2f s, %.0f s of wall time   ", at, npose, fw.t,
                         (double)(now.tv_sec - start.tv_sec) + 1e-9 * (double)(now.tv_nsec - start.tv_nsec));
            shown = at;
        }
    }
    char rest[4096];
    for (ssize_t n; (n = read(fd[0], rest, sizeof rest)) > 0;) fwrite(rest, 1, (size_t)n, log);
    close(fd[0]);
    fclose(log);
    if (!quiet) fprintf(stderr, "\n");
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

//---------------------------------------------------------------- main

static int make_dir(const char *d)
{
    struct stat st;
    if (stat(d, &st) == 0) return S_ISDIR(st.st_mode) ? 0 : -1;
    return mkdir(d, 0777);
}

/* One calibration: what the stages below hand on. */
typedef struct {
    options_t o;
    lindy_calib_scen_t sc;
    const lindy_robot_params_t *p;
    lindy_camera_params_t believed;
    lindy_camera_t bcam;
    lindy_calib_plan_t plan;
    char run_dir[PATH_MAX_OUT + 64], bpath[PATH_MAX_OUT + 64], spath[PATH_MAX_OUT + 64];
    lindy_calib_collect_t col1, col; /* the first and the second search */
    lindy_calib_est_t e1, e;
    lindy_calib_refine_t ref1;
    lindy_calib_c2f_t off;
    lindy_camera_params_t fine;
    int rc_c2f;
} calib_t;

/* The poses, chosen through the believed camera. An exit status. */
static int stage_poses(calib_t *c)
{
    /* the camera believed before calibrating, as lindy-run would make it from the same keys */
    lindy_cam_believed(&c->p->camera, &c->sc.calib, c->sc.seed ^ LINDY_CAM_BELIEVED_SALT, &c->believed);
    if (lindy_camera_init(&c->bcam, &c->believed) != LINDY_OK) {
        fprintf(stderr, "lindy-calibrate: the believed camera is refused by the camera model\n");
        return 1;
    }
    char err[1024];
    if (lindy_calib_plan_poses(&g_model, c->p, &c->bcam, &c->sc.plan, c->sc.seed, &g_cand, &c->plan, err, sizeof err)) {
        fprintf(stderr, "lindy-calibrate: %s: %s\n", c->o.scenario, err);
        return 1;
    }
    if (drop_unreachable(&c->plan, c->p, c->o.quiet) < LINDY_CALIB_MIN_POSES) {
        fprintf(stderr, "lindy-calibrate: %s: fewer than %d poses are left that the robot can reach\n", c->o.scenario,
                LINDY_CALIB_MIN_POSES);
        return 1;
    }
    if (!c->o.quiet)
        fprintf(stderr, "lindy-calibrate: %d poses chosen of %d candidates (%d unreachable, %d out of view), condition number "
                        "of (4.5) %.4g predicted\n",
                c->plan.nchosen, c->plan.ncand, c->plan.unreachable, c->plan.unseen, (double)c->plan.cond);
    return 0;
}

/* DIR/scenario.ini (the motion visiting the poses) and DIR/believed.ini. An exit status. */
static int stage_scenario(calib_t *c)
{
    static char traj[LINDY_INI_VALUE_MAX + 1024], scen[LINDY_CALIB_SCEN_TEXT_MAX + LINDY_INI_VALUE_MAX + 2048];
    double traj_s = 0;
    if (lindy_calib_plan_trajectory(&c->plan, c->p, &c->sc.plan, traj, sizeof traj) || plan_duration(traj, &c->plan, c->p, &traj_s)) {
        fprintf(stderr, "lindy-calibrate: the calibration motion cannot be written\n");
        return 1;
    }
    /* the controller's settle before the motion and hold after it (tools/ctl/ctl_config.h defaults) */
    const double settle_s = 0.2, hold_s = 0.2;
    const double duration = lindy_ctl_plan_max_s(0, settle_s, hold_s, traj_s, c->p) + 0.1;
    const lindy_calib_scen_t *sc = &c->sc;
    snprintf(scen, sizeof scen,
             "; written by lindy-calibrate from %s: the calibration poses with a hold at each\n"
             "[scenario]\nname = %s-calibration\nrobot = %s\nduration_s = %.3f\nseed = %llu\n\n%s\n"
             "[controller]\nspace = joint\ndegraded_max_s = 3600\n%s\n[observer]\nroi_px = %d\nfusion = encoders\ndiv_count = 100000\n%s%s",
             c->o.scenario, sc->name, sc->robot, duration, (unsigned long long)sc->seed, traj, sc->ctl, CALIB_ROI_PX, sc->obs, sc->copy);
    if (make_dir(c->o.out)) {
        fprintf(stderr, "lindy-calibrate: cannot create %s\n", c->o.out);
        return 2;
    }
    snprintf(c->run_dir, sizeof c->run_dir, "%s/run", c->o.out);
    snprintf(c->bpath, sizeof c->bpath, "%s/believed.ini", c->o.out);
    snprintf(c->spath, sizeof c->spath, "%s/scenario.ini", c->o.out);
    char note[400], errs[256];
    lindy_cam_calib_err_describe(&sc->calib, errs, sizeof errs);
    snprintf(note, sizeof note, "the camera believed before calibrating: %s, seed %llu", errs, (unsigned long long)sc->seed);
    if (write_text(c->spath, scen) || write_camera(c->bpath, &c->believed, note)) {
        fprintf(stderr, "lindy-calibrate: cannot write %s or %s\n", c->spath, c->bpath);
        return 2;
    }
    return 0;
}

/* The robot through the poses (lindy-run). An exit status. */
static int stage_run(calib_t *c)
{
    if (c->o.reuse) return 0;
    char bin_dir[1024], logp[PATH_MAX_OUT + 64];
    if (lindy_cli_exe_dir(bin_dir, (int)sizeof bin_dir)) {
        fprintf(stderr, "lindy-calibrate: cannot find its own directory (/proc/self/exe)\n");
        return 2;
    }
    snprintf(logp, sizeof logp, "%s/lindy-run.log", c->o.out);
    const int rc = run_hil(bin_dir, c->spath, c->run_dir, c->bpath, c->sc.seed, logp, c->plan.nchosen, c->o.quiet);
    if (rc != 0) {
        fprintf(stderr, "lindy-calibrate: lindy-run %s (exit %d): see %s\n", rc == 1 ? "refused the calibration scenario" : "failed", rc,
                logp);
        return g_stop ? 2 : (rc == 1 ? 1 : 2);
    }
    return 0;
}

static void print_holds(const calib_t *c, const lindy_calib_collect_opts_t *co)
{
    for (int i = 0; i < c->col1.nplanned && !c->o.quiet; i++) {
        const lindy_calib_hold_t *h = &c->col1.hold[i];
        const lindy_real_t *x = c->plan.pose[i];
        if (!h->reached)
            fprintf(stderr, "  pose %2d/%d  (%.3f %.3f %.3f)  not reached: no hold within %.0f mm of it\n", i + 1, c->col1.nplanned, x[0],
                    x[1], x[2], 1e3 * co->reach_m);
        else
            fprintf(stderr, "  pose %2d/%d  (%.3f %.3f %.3f)  held %.2f-%.2f s, %.2f mm from the plan, %d windows, %d edges, %d rods "
                            "without both edges\n",
                    i + 1, c->col1.nplanned, x[0], x[1], x[2], h->t0_s, h->t1_s, 1e3 * h->err_m, h->frames, h->edges, h->rods_missed);
    }
}

/* The edges through the believed camera, the estimate, the edges again through it, the estimate again. An exit status. */
static int stage_estimate(calib_t *c)
{
    char path[PATH_MAX_OUT + 128], err[1024];
    snprintf(path, sizeof path, "%s/run.lcmlog", c->run_dir);
    if (lindy_replay_log_read(&g_log, path, c->p->camera.width_px, c->p->camera.height_px, err, sizeof err)) {
        fprintf(stderr, "lindy-calibrate: %s: %s\n", path, err);
        return 2;
    }
    const lindy_real_t(*planned)[LINDY_NPOSE] = (const lindy_real_t(*)[LINDY_NPOSE])c->plan.pose;
    lindy_calib_collect_opts_t co;
    lindy_calib_collect_defaults(&co);
    if (lindy_calib_collect(&g_log, &g_model, &c->bcam, planned, c->plan.nchosen, &co, &g_set, &c->col1, err, sizeof err)) {
        fprintf(stderr, "lindy-calibrate: %s: %s\n", path, err);
        return 2;
    }
    print_holds(c, &co);
    lindy_calib_estimate(&g_set, &c->believed, &c->believed, c->sc.free_intr, c->sc.intr_auto, &g_ref, &c->e1);
    if (!lindy_calib_est_ok(&c->e1)) {
        fprintf(stderr, "lindy-calibrate: the estimate failed on %d poses with %d edges: %s\n", c->col1.reached, c->col1.edges,
                lindy_calib_status_name(c->e1.rc_ref));
        return 2;
    }
    c->ref1 = g_ref;
    c->e1.ref = &c->ref1;

    /* the edges again through the first estimate: now a few pixels from their predictions at most */
    lindy_camera_t ecam;
    if (lindy_camera_init(&ecam, &c->e1.cam) != LINDY_OK) {
        fprintf(stderr, "lindy-calibrate: the first estimate is refused by the camera model\n");
        return 2;
    }
    co.search_px = 4;
    if (lindy_calib_collect(&g_log, &g_model, &ecam, planned, c->plan.nchosen, &co, &g_set, &c->col, err, sizeof err)) {
        fprintf(stderr, "lindy-calibrate: %s: %s\n", path, err);
        return 2;
    }
    lindy_calib_estimate(&g_set, &c->e1.cam, &c->believed, c->sc.free_intr, c->sc.intr_auto, &g_ref, &c->e);
    if (!lindy_calib_est_ok(&c->e)) {
        fprintf(stderr, "lindy-calibrate: the second estimate failed: %s\n", lindy_calib_status_name(c->e.rc_ref));
        return 2;
    }
    memset(&c->off, 0, sizeof c->off);
    c->rc_c2f = lindy_calib_coarse_to_fine(&g_model, &g_set, &c->col, &c->believed, &c->off, &c->fine);
    return 0;
}

/* DIR/calibration.ini, DIR/calibration.json, the summary and DIR/residuals.png. An exit status. */
static int stage_outputs(calib_t *c, double wall_s)
{
    const lindy_camera_params_t *truth = &c->p->camera; /* read only to report */
    char path[PATH_MAX_OUT + 128], note[1200];
    snprintf(path, sizeof path, "%s/calibration.ini", c->o.out);
    snprintf(note, sizeof note, "lindy-calibrate %s: %d poses, %d edges, residual %.3f px rms", c->o.scenario, c->col.reached,
             c->col.edges, (double)c->e.ref->rms);
    if (write_camera(path, &c->e.cam, note)) {
        fprintf(stderr, "lindy-calibrate: cannot write %s\n", path);
        return 2;
    }
    snprintf(path, sizeof path, "%s/calibration.json", c->o.out);
    if (lindy_calib_write_json(path, c->o.scenario, &c->sc, g_set.npose, &c->plan, &c->col1, &c->col, &c->e1, &c->e, truth, &c->believed, c->rc_c2f, &c->off, &c->fine,
                   wall_s)) {
        fprintf(stderr, "lindy-calibrate: cannot write %s\n", path);
        return 2;
    }
    lindy_calib_print_summary(&c->col, &c->e, truth, &c->believed, c->sc.intr_auto, c->o.out);
    char cmd[3 * PATH_MAX_OUT + 1400], dir[1024];
    if (lindy_cli_exe_dir(dir, (int)sizeof dir) || strchr(c->o.out, '\'') || strchr(dir, '\'')) {
        fprintf(stderr, "lindy-calibrate: the residual plot could not be written (a quote in a path)\n");
        return 3;
    }
    char script[sizeof dir + 64];
    if (lindy_cli_script_path(dir, "plot_calib.py", script, (int)sizeof script)) {
        fprintf(stderr, "lindy-calibrate: the residual plot could not be written (%s not found)\n", script);
        return 3;
    }
    snprintf(cmd, sizeof cmd, "/usr/bin/python3 '%s' '%s/calibration.json' '%s/residuals.png'", script, c->o.out, c->o.out);
    if (system(cmd) != 0) {
        fprintf(stderr, "lindy-calibrate: the residual plot could not be written (%s)\n", script);
        return 3;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static calib_t c;
    if (parse_args(argc, argv, &c.o)) return 1;
    char err[1024];
    if (lindy_calib_scen_read(c.o.scenario, c.o.sets, c.o.nsets, &c.sc, err, sizeof err)) {
        fprintf(stderr, "lindy-calibrate: %s\n", err);
        lindy_calib_scen_free(&c.sc);
        return 1;
    }
    if (c.o.seed >= 0) c.sc.seed = (uint64_t)c.o.seed;
    c.p = lindy_params_find(c.sc.robot);
    if (!c.p || lindy_model_init(&g_model, c.p, NULL) != LINDY_OK) {
        fprintf(stderr, "lindy-calibrate: %s: robot '%s' is not supported\n", c.o.scenario, c.sc.robot);
        return 1;
    }
    struct timespec w0, w1;
    clock_gettime(CLOCK_MONOTONIC, &w0);
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    int rc = stage_poses(&c);
    if (!rc) rc = stage_scenario(&c);
    if (!rc) rc = stage_run(&c);
    if (!rc) rc = stage_estimate(&c);
    clock_gettime(CLOCK_MONOTONIC, &w1);
    if (!rc) rc = stage_outputs(&c, (double)(w1.tv_sec - w0.tv_sec) + 1e-9 * (double)(w1.tv_nsec - w0.tv_nsec));
    lindy_replay_log_free(&g_log);
    lindy_calib_scen_free(&c.sc);
    return rc;
}
