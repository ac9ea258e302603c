/* lindy-run: the scenario runner (DESIGN §5).
 *
 *   lindy-run SCENARIO.ini [--lockstep|--realtime] [--bus auto|socketcan:IF|loopback]
 *             [--out DIR] [--seed N] [--quiet] [--no-plots] [--pil TARGET]
 *
 * Starts lindy-plant (the MuJoCo plant with its emulated CiA 402 drives and
 * ROI camera) and lindy-ctl (the firmware app) as two processes on one CAN
 * bus and one LCM URL chosen for this run only, so that runs side by side do
 * not hear each other. It records the plant's ground truth and the
 * controller's telemetry, shows a progress line, and at the end writes:
 *   DIR/metrics.json   the DESIGN §5 blocks, plus telemetry_hash (FNV-1a 64 of
 *                      the encoded telemetry in seq order, with the measured
 *                      compute and wake-up times zeroed: equal seeds in
 *                      lockstep give equal hashes, and metrics.json files
 *                      that differ only in their "timing" block), lost
 *                      messages and the controller's fault records (DIR/ctl.json)
 *   DIR/run.lcmlog     every recorded message in LCM log format (lcm-logplayer,
 *                      lcm-spy), ordered by (time, channel) so that it is
 *                      reproducible
 *   DIR/run.csv        the joined record, and the PNG plots of tools/plot_run.py
 * --pil cortex-m7 (lockstep): lindy-ctl steps the cycle on the emulated
 * Cortex-M7 (tools/pil/pil_host.h); metrics.json gets its "pil" block.
 * Exit status: 0 the run completed (final state READY, or SAFE when the
 * scenario injects a fault); 1 bad usage or scenario; 2 a process failed, the
 * run ended in FAULT, or it stopped without an injected fault. The reason is
 * printed.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <lcm/eventlog.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "camera/camera_model.h"
#include "can.h"
#include "conf/conf_camera.h"
#include "conf/conf_text.h"
#include "ctl/ctl_config.h"
#include "ctl/ctl_drives.h"
#include "ctrl/safety.h"
#include "lcm_link.h"
#include "pil/pil_host.h"
#include "plant_config.h"
#include "robot/robot_params.h"
#include "run/run_ctl_json.h"
#include "run/run_metrics.h"
#include "run/run_preflight.h"

typedef struct {
    const char *scenario, *bus, *out;
    const char *pil;           /* --pil TARGET, NULL without */
    int realtime, quiet, plots;
    long long seed;            /* -1: the scenario's */
} options_t;

typedef struct {
    options_t o;
    lindy_plant_config_t cfg;
    char name[128];
    char lcm_url[128], can_bus[128], bin_dir[1024];
    int has_faults;
    lindy_lcm_link_t link;
    lindy_lcm_sub_t gt_sub, tel_sub;
    lindy_ground_truth_t gt_msg;
    lindy_ctl_telemetry_t tel_msg;
    lindy_ground_truth_t *gt;
    long ngt, gt_cap;
    lindy_ctl_telemetry_t *tel;
    long ntel, tel_cap;
    pid_t plant, ctl;
    int plant_status, ctl_status, plant_done, ctl_done;
    int ncpu;
    lindy_preflight_t preflight;
    double plan_s;             /* the longest the controller's run plan can take from READY */
} runner_t;

static volatile sig_atomic_t g_stop;
static void on_signal(int sig) { (void)sig; g_stop = 1; }

static void usage(FILE *f)
{
    fprintf(f, "Usage: lindy-run SCENARIO.ini [--lockstep|--realtime] [--bus auto|socketcan:IF|loopback]\n"
               "                 [--out DIR] [--seed N] [--quiet] [--no-plots] [--pil TARGET]\n"
               "Runs lindy-plant and lindy-ctl on the scenario and writes DIR/metrics.json, DIR/run.lcmlog,\n"
               "DIR/run.csv and plots (default DIR: out/<scenario name>).\n"
               "  --pil TARGET    lockstep: the cycle on the emulated target (cortex-m7)\n"
               "Exit status: 0 completed, 1 bad usage or scenario, 2 the run failed.\n");
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option longopts[] = {
        { "lockstep", no_argument, 0, 'L' }, { "realtime", no_argument, 0, 'R' }, { "bus", required_argument, 0, 'b' },
        { "out", required_argument, 0, 'o' }, { "seed", required_argument, 0, 's' }, { "quiet", no_argument, 0, 'q' },
        { "no-plots", no_argument, 0, 'P' }, { "help", no_argument, 0, 'h' }, { "pil", required_argument, 0, 'p' },
        { 0, 0, 0, 0 }
    };
    memset(o, 0, sizeof *o);
    o->bus = "auto";
    o->plots = 1;
    o->seed = -1;
    int c;
    while ((c = getopt_long(argc, argv, "qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'L': o->realtime = 0; break;
        case 'R': o->realtime = 1; break;
        case 'b': o->bus = optarg; break;
        case 'o': o->out = optarg; break;
        case 's': {
            char *end;
            errno = 0;
            o->seed = strtoll(optarg, &end, 10);
            if (errno || *end || o->seed < 0) { fprintf(stderr, "lindy-run: --seed '%s': expected an integer >= 0\n", optarg); return 1; }
            break;
        }
        case 'q': o->quiet = 1; break;
        case 'P': o->plots = 0; break;
        case 'p': o->pil = optarg; break;
        case 'h': usage(stdout); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) { usage(stderr); return 1; }
    o->scenario = argv[optind];
    if (strcmp(o->bus, "auto") && strcmp(o->bus, "loopback") && strncmp(o->bus, "socketcan:", 10)) {
        fprintf(stderr, "lindy-run: --bus '%s': expected auto, socketcan:IF or loopback\n", o->bus);
        return 1;
    }
    if (o->pil && !lindy_pil_known(o->pil)) {
        fprintf(stderr, "lindy-run: --pil '%s': unknown target (known: cortex-m7)\n", o->pil);
        return 1;
    }
    if (o->pil && o->realtime) {
        fprintf(stderr, "lindy-run: --pil runs in lockstep only (the emulated target does not keep real time)\n");
        return 1;
    }
    return 0;
}

//---------------------------------------------------------------- recording

static int grow(void **p, long *cap, long need, size_t elem)
{
    if (need <= *cap) return 0;
    long nc = *cap ? *cap * 2 : 4096;
    while (nc < need) nc *= 2;
    void *q = realloc(*p, (size_t)nc * elem);
    if (!q) return -1;
    *p = q;
    *cap = nc;
    return 0;
}

static void on_gt(const lindy_lcm_sub_t *sub, void *user)
{
    runner_t *r = user;
    if (grow((void **)&r->gt, &r->gt_cap, r->ngt + 1, sizeof *r->gt) == 0) r->gt[r->ngt++] = *(const lindy_ground_truth_t *)sub->dst;
}

static void on_tel(const lindy_lcm_sub_t *sub, void *user)
{
    runner_t *r = user;
    if (grow((void **)&r->tel, &r->tel_cap, r->ntel + 1, sizeof *r->tel) == 0) r->tel[r->ntel++] = *(const lindy_ctl_telemetry_t *)sub->dst;
}

static int cmp_gt(const void *a, const void *b)
{
    const int64_t x = ((const lindy_ground_truth_t *)a)->seq, y = ((const lindy_ground_truth_t *)b)->seq;
    return (x > y) - (x < y);
}

static int cmp_tel(const void *a, const void *b)
{
    const int64_t x = ((const lindy_ctl_telemetry_t *)a)->seq, y = ((const lindy_ctl_telemetry_t *)b)->seq;
    return (x > y) - (x < y);
}

/* Sorted by seq, duplicates (LCM never duplicates, but a resend might) dropped. */
static long dedup_gt(lindy_ground_truth_t *v, long n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_gt);
    long m = 0;
    for (long i = 0; i < n; i++)
        if (m == 0 || v[i].seq != v[m - 1].seq) v[m++] = v[i];
    return m;
}

static long dedup_tel(lindy_ctl_telemetry_t *v, long n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_tel);
    long m = 0;
    for (long i = 0; i < n; i++)
        if (m == 0 || v[i].seq != v[m - 1].seq) v[m++] = v[i];
    return m;
}

static uint64_t fnv1a(uint64_t h, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) { h ^= p[i]; h *= 1099511628211ULL; }
    return h;
}

/* The log in (time, channel) order: ground truth of a period before the telemetry of that cycle. */
static int write_log(runner_t *r, const char *path, uint64_t *tel_hash)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "w");
    if (!log) { fprintf(stderr, "lindy-run: cannot create %s: %s\n", path, strerror(errno)); return -1; }
    static uint8_t buf[4096];
    long i = 0, j = 0, ev = 0;
    *tel_hash = 1469598103934665603ULL;
    while (i < r->ngt || j < r->ntel) {
        const int take_gt = j >= r->ntel || (i < r->ngt && r->gt[i].timestamp_us <= r->tel[j].timestamp_us);
        lcm_eventlog_event_t e;
        memset(&e, 0, sizeof e);
        int n;
        if (take_gt) {
            n = lindy_ground_truth_t_encode(buf, 0, (int)sizeof buf, &r->gt[i]);
            e.timestamp = r->gt[i++].timestamp_us;
            e.channel = (char *)LINDY_LCM_CH_GROUND_TRUTH;
        } else {
            /* The hash leaves out the measured compute and wake times: they are the machine's, not the run's. */
            lindy_ctl_telemetry_t h = r->tel[j];
            h.wake_late_us = h.core_us = h.edgefit_us = h.vvs_us = h.ctc_us = 0;
            h.deadline_missed = 0;
            n = lindy_ctl_telemetry_t_encode(buf, 0, (int)sizeof buf, &h);
            if (n > 0) *tel_hash = fnv1a(*tel_hash, buf, (size_t)n);
            n = lindy_ctl_telemetry_t_encode(buf, 0, (int)sizeof buf, &r->tel[j]);
            e.timestamp = r->tel[j++].timestamp_us;
            e.channel = (char *)LINDY_LCM_CH_CTL_TELEMETRY;
        }
        if (n <= 0) continue;
        e.eventnum = ev++;
        e.channellen = (int32_t)strlen(e.channel);
        e.datalen = n;
        e.data = buf;
        if (lcm_eventlog_write_event(log, &e) != 0) { lcm_eventlog_destroy(log); return -1; }
    }
    lcm_eventlog_destroy(log);
    return 0;
}

//---------------------------------------------------------------- processes

static pid_t spawn(const char *path, char *const argv[], const char *log_path, const char *preload)
{
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        FILE *f = fopen(log_path, "w");
        if (f) { dup2(fileno(f), 2); fclose(f); }
        if (preload) setenv("LD_PRELOAD", preload, 1);
        execv(path, argv);
        fprintf(stderr, "exec %s: %s\n", path, strerror(errno));
        _exit(127);
    }
    return pid;
}

static void reap(runner_t *r)
{
    int st;
    if (!r->plant_done && waitpid(r->plant, &st, WNOHANG) == r->plant) { r->plant_done = 1; r->plant_status = st; }
    if (!r->ctl_done && waitpid(r->ctl, &st, WNOHANG) == r->ctl) { r->ctl_done = 1; r->ctl_status = st; }
}

static int exit_code(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0); }

static double mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void progress(const runner_t *r, double wall)
{
    if (r->o.quiet || r->ntel == 0) return;
    const lindy_ctl_telemetry_t *t = &r->tel[r->ntel - 1];
    fprintf(stderr, "\r  t %6.3f s  %-8s  err %7.3f mm  core %6.1f us  wake %6.1f us  wall %5.1f s ",
            1e-6 * (double)t->timestamp_us, lindy_sm_state_name((lindy_sm_state_t)t->state), 1e3 * t->track_err_m,
            (double)t->core_us, (double)t->wake_late_us, wall);
}

#define CPU_CTL "1"
#define CPU_PLANT "0"
#define PLANT_RT_PRIO "79" /* below the controller's 80: on a shared CPU the controller goes first */
#define CTL_RT_PRIO 80
#define PREFLIGHT_CYCLES 500

/* About a second of the controller's wake-up pattern on its CPU, before anything starts. */
static void preflight(runner_t *r)
{
    lindy_sm_opts_t so;
    lindy_sm_defaults(&so);
    so.setpoint_age_max_s = (lindy_real_t)(1e-3 * LINDY_CTL_RPDO_TIMEOUT_MS);
    if (lindy_preflight_run(&r->preflight, PREFLIGHT_CYCLES, r->ncpu >= 2 ? atoi(CPU_CTL) : -1, CTL_RT_PRIO, &so)) {
        fprintf(stderr, "lindy-run: %s\n", r->preflight.verdict);
        return;
    }
    const double period_us = 1e6 * (double)so.period_s;
    const lindy_preflight_t *p = &r->preflight;
    fprintf(stderr, "lindy-run: pre-flight, %d wake-ups of %.0f us (%s): p50 %.0f us, p99 %.0f us, max %.0f us\n", p->cycles,
            period_us, p->rt, p->p50_us, p->p99_us, p->max_us);
    fprintf(stderr, "lindy-run: %s\n", p->verdict);
}

static int start_processes(runner_t *r, const char *dir)
{
    char plant_bin[1100], ctl_bin[1100], plog[1200], clog[1200], seed[32], dur[32];
    snprintf(plant_bin, sizeof plant_bin, "%s/lindy-plant", r->bin_dir);
    snprintf(ctl_bin, sizeof ctl_bin, "%s/lindy-ctl", r->bin_dir);
    snprintf(plog, sizeof plog, "%s/plant.log", dir);
    snprintf(clog, sizeof clog, "%s/ctl.log", dir);
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)r->cfg.noise.seed);
    /* The controller boots, enables and settles before its duration_s starts: give the plant room. */
    snprintf(dur, sizeof dur, "%.3f", r->plan_s + 2.0);
    /* The plant computes each period when the controller's SYNC starts it, as the drives answer
     * the SYNC: in real time the controller's absolute 2 ms timer paces both processes. */
    const char *mode = "lockstep";
    /* Real time: the plant answers every SYNC within the cycle, so it is as much a part of the
     * loop as the controller: both at SCHED_FIFO, each on a CPU of its own where there are two
     * (the controller on CPU_CTL, the plant on CPU_PLANT); this runner only records. */
    const int split = r->o.realtime && r->ncpu >= 2;
    char *pargv[24] = { plant_bin, "--config", (char *)r->o.scenario, "--source", "can", "--camera", "on", "--can-bus",
                        r->can_bus, "--lcm-url", r->lcm_url, "--mode", (char *)mode, "--seed", seed, "--duration", dur,
                        "--quiet", NULL };
    int np = 18;
    if (r->o.realtime) { pargv[np++] = "--rt-prio"; pargv[np++] = PLANT_RT_PRIO; }
    if (split) { pargv[np++] = "--cpu"; pargv[np++] = CPU_PLANT; }
    pargv[np] = NULL;
    r->plant = spawn(plant_bin, pargv, plog, NULL);
    if (r->plant < 0) return -1;
    char outarg[1200];
    snprintf(outarg, sizeof outarg, "%s", dir);
    char calib[1200];
    snprintf(calib, sizeof calib, "%s/camera.ini", dir);
    char *cargv[16] = { ctl_bin, (char *)r->o.scenario, "--bus", r->can_bus, "--lcm-url", r->lcm_url,
                        r->o.realtime ? "--realtime" : "--lockstep", "--calibration", calib, "--out", outarg, NULL };
    if (split) { cargv[11] = "--cpu"; cargv[12] = CPU_CTL; cargv[13] = NULL; }
    if (r->o.pil) { cargv[11] = "--pil"; cargv[12] = (char *)r->o.pil; cargv[13] = NULL; }
    /* LINDY_ALLOC_PRELOAD: the test's allocation counter, for the controller only */
    r->ctl = spawn(ctl_bin, cargv, clog, getenv("LINDY_ALLOC_PRELOAD"));
    return r->ctl < 0 ? -1 : 0;
}

/* Records until the controller exits, then lets the plant's last messages in and stops it. */
static void record(runner_t *r)
{
    const double t0 = mono_s();
    double last = 0, ctl_end = -1, plant_fail = -1;
    for (;;) {
        lindy_lcm_handle(&r->link, 20);
        reap(r);
        const double now = mono_s();
        if (now - last > 0.25) { progress(r, now - t0); last = now; }
        if (g_stop) break;
        if (r->ctl_done && ctl_end < 0) ctl_end = now;
        if (ctl_end >= 0 && now - ctl_end > 0.3) break;
        /* A failed plant leaves the controller a silent bus: it gets 10 s to notice and stop. */
        if (r->plant_done && exit_code(r->plant_status) != 0 && plant_fail < 0) plant_fail = now;
        if (plant_fail >= 0 && now - plant_fail > 10.0) break;
    }
    if (!r->o.quiet) progress(r, mono_s() - t0), fputc('\n', stderr);
    if (!r->ctl_done) kill(r->ctl, SIGTERM);
    if (!r->plant_done) kill(r->plant, SIGTERM);
    for (int i = 0; i < 200 && (!r->ctl_done || !r->plant_done); i++) {
        reap(r);
        usleep(10000);
    }
    if (!r->ctl_done) { kill(r->ctl, SIGKILL); waitpid(r->ctl, &r->ctl_status, 0); r->ctl_done = 1; }
    if (!r->plant_done) { kill(r->plant, SIGKILL); waitpid(r->plant, &r->plant_status, 0); r->plant_done = 1; }
}

//---------------------------------------------------------------- report

static int write_metrics(const runner_t *r, const char *dir, const lindy_run_metrics_t *m, uint64_t hash,
                         long lost_gt, long lost_tel)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "lindy-run: cannot write %s: %s\n", path, strerror(errno)); return -1; }
    snprintf(path, sizeof path, "%s/ctl.json", dir);
    const char *ctl = lindy_run_read_small(path);
    static char faults[16384], bus[256];
    fprintf(f, "{\n  \"scenario\": \"%s\", \"mode\": \"%s\", \"bus\": \"%s\", \"seed\": %llu,\n", r->name,
            r->o.realtime ? "realtime" : "lockstep", lindy_run_json_value(ctl, "bus", bus, sizeof bus, r->can_bus),
            (unsigned long long)r->cfg.noise.seed);
    fprintf(f, "  \"faults\": %s,\n", lindy_run_json_value(ctl, "faults", faults, sizeof faults, "[]"));
    fprintf(f, "  \"cycles\": %ld, \"run_cycles\": %ld, \"deadline_misses\": %ld, \"final_state\": \"%s\",\n", m->cycles,
            m->run_cycles, m->deadline_misses, lindy_sm_state_name((lindy_sm_state_t)m->final_state));
    fprintf(f, "  \"observer\": {\"pos_rmse_m\": %.6g, \"pos_hausdorff_m\": %.6g, \"rot_rmse_rad\": %.6g, "
               "\"rot_hausdorff_rad\": %.6g, \"vel_rmse_mps\": %.6g, \"angvel_rmse_radps\": %.6g, \"samples\": %d},\n",
            m->obs_pos_rmse_m, m->obs_pos_hausdorff_m, m->obs_rot_rmse_rad, m->obs_rot_hausdorff_rad, m->obs_vel_rmse_mps,
            m->obs_angvel_rmse_radps, m->obs_n);
    fprintf(f, "  \"tracking\": {\"pos_err_mean_m\": %.6g, \"pos_err_std_m\": %.6g, \"pos_err_max_m\": %.6g, "
               "\"rot_err_mean_deg\": %.6g, \"rot_err_std_deg\": %.6g, \"rot_err_max_deg\": %.6g},\n",
            m->pos_err_mean_m, m->pos_err_std_m, m->pos_err_max_m, m->rot_err_mean_deg, m->rot_err_std_deg,
            m->rot_err_max_deg);
    fprintf(f, "  \"idm\": {\"nrmse\": [%.6g, %.6g, %.6g, %.6g], \"nrmse_max\": %.6g},\n", m->idm_nrmse[0], m->idm_nrmse[1],
            m->idm_nrmse[2], m->idm_nrmse[3], m->idm_nrmse_max);
    fprintf(f, "  \"torque\": {\"max_abs_nm\": [%.6g, %.6g, %.6g, %.6g], \"saturated_cycles\": %ld},\n",
            m->tau_max_abs_nm[0], m->tau_max_abs_nm[1], m->tau_max_abs_nm[2], m->tau_max_abs_nm[3], m->saturated_cycles);
    fprintf(f, "  \"timing\": {\"core_us_p50\": %.2f, \"core_us_p99\": %.2f, \"core_us_max\": %.2f, "
               "\"wake_jitter_us_p50\": %.2f, \"wake_jitter_us_p99\": %.2f, \"wake_jitter_us_max\": %.2f, "
               "\"edgefit_us_p50\": %.2f, \"vvs_us_p50\": %.2f, \"ctc_us_p50\": %.2f},\n",
            m->core_us_p50, m->core_us_p99, m->core_us_max, m->wake_us_p50, m->wake_us_p99, m->wake_us_max,
            m->edgefit_us_p50, m->vvs_us_p50, m->ctc_us_p50);
    fprintf(f, "  \"roi_pred_err_px_max\": %.4f, \"tracking_losses\": %ld, \"rois\": %ld,\n", m->roi_pred_err_px_max,
            m->tracking_losses, m->rois);
    fprintf(f, "  \"telemetry_hash\": \"%016llx\", \"lost_messages\": {\"ground_truth\": %ld, \"telemetry\": %ld}, "
               "\"cycle_offset\": %d,\n", (unsigned long long)hash, lost_gt, lost_tel, m->offset);
    fprintf(f, "  \"processes\": {\"plant_exit\": %d, \"ctl_exit\": %d},\n", exit_code(r->plant_status),
            exit_code(r->ctl_status));
    char pre[512];
    lindy_preflight_json(&r->preflight, pre, sizeof pre);
    fprintf(f, "  %s,\n", pre);
    static char pil[4096];
    if (lindy_run_json_value(ctl, "pil", pil, sizeof pil, NULL)) fprintf(f, "  \"pil\": %s,\n", pil);
    fprintf(f, "  \"controller\": %s\n}\n", ctl && ctl[0] == '{' ? ctl : "{\"faults\": []}");
    fclose(f);
    return 0;
}

static void summary(const runner_t *r, const lindy_run_metrics_t *m, const char *dir)
{
    printf("lindy-run %s (%s, bus %s, seed %llu): %ld cycles, final state %s\n", r->name,
           r->o.realtime ? "realtime" : "lockstep", r->can_bus, (unsigned long long)r->cfg.noise.seed, m->cycles,
           lindy_sm_state_name((lindy_sm_state_t)m->final_state));
    printf("  %-22s %10s %10s %10s\n", "", "mean", "std", "max");
    printf("  %-22s %10.1f %10.1f %10.1f   um\n", "tracking position", 1e6 * m->pos_err_mean_m, 1e6 * m->pos_err_std_m,
           1e6 * m->pos_err_max_m);
    printf("  %-22s %10.4f %10.4f %10.4f   deg\n", "tracking rotation", m->rot_err_mean_deg, m->rot_err_std_deg,
           m->rot_err_max_deg);
    printf("  %-22s %10s %10s %10s\n", "", "p50", "p99", "max");
    printf("  %-22s %10.1f %10.1f %10.1f   us\n", "core compute", m->core_us_p50, m->core_us_p99, m->core_us_max);
    printf("  %-22s %10.1f %10.1f %10.1f   us\n", "wake jitter", m->wake_us_p50, m->wake_us_p99, m->wake_us_max);
    if (r->o.pil) {
        char path[1200], err[400];
        static char pil[4096];
        snprintf(path, sizeof path, "%s/ctl.json", dir);
        const char *b = lindy_run_json_value(lindy_run_read_small(path), "pil", pil, sizeof pil, "");
        printf("  PIL %s: %.0f cycles on the target, instructions per cycle p50 %.0f, max %.0f; against the host: "
               "torque %.3g Nm, pose %.3g m %.3g rad, %.0f cycles in other states%s%s\n",
               r->o.pil, lindy_run_json_number(b, "cycles"), lindy_run_json_number(b, "instr_per_cycle_p50"),
               lindy_run_json_number(b, "instr_per_cycle_max"), lindy_run_json_number(b, "tau_diff_max_nm"),
               lindy_run_json_number(b, "pose_diff_max_m"), lindy_run_json_number(b, "pose_diff_max_rad"),
               lindy_run_json_number(b, "state_diff_cycles"), strstr(b, "\"failed\": true") ? "; FAILED: " : "",
               strstr(b, "\"failed\": true") ? lindy_run_json_value(b, "error", err, sizeof err, "?") : "");
    }
    printf("  observer RMSE %.3f mm, %.4f rad; IDM NRMSE max %.3f; deadline misses %ld; ROIs %ld, lost %ld\n",
           1e3 * m->obs_pos_rmse_m, m->obs_rot_rmse_rad, m->idm_nrmse_max, m->deadline_misses, m->rois,
           m->tracking_losses);
    if (r->o.realtime) {
        char path[1200];
        snprintf(path, sizeof path, "%s/ctl.json", dir);
        const char *ctl = lindy_run_read_small(path);
        printf("  real time: late cycles %.0f with torque, %.0f without (SYNC interval > %.1f ms), longest %.2f ms; "
               "set-point age max %.2f ms (limit %.1f ms); %.0f periods skipped\n",
               lindy_run_json_number(ctl, "late_cycles_torque"), lindy_run_json_number(ctl, "late_cycles_idle"), lindy_run_json_number(ctl, "late_gap_ms"),
               lindy_run_json_number(ctl, "sync_gap_max_ms"), lindy_run_json_number(ctl, "setpoint_age_max_ms"),
               lindy_run_json_number(ctl, "setpoint_age_limit_ms"), lindy_run_json_number(ctl, "skipped_periods"));
        if (r->preflight.ok)
            printf("  pre-flight wake-up p50 %.0f, p99 %.0f, max %.0f us: %s\n", r->preflight.p50_us, r->preflight.p99_us,
                   r->preflight.max_us, r->preflight.can_hold ? "holds a 2 ms cycle" : "CANNOT hold a 2 ms cycle");
    }
    if (m->final_state == LINDY_SM_SAFE || m->final_state == LINDY_SM_FAULT)
        printf("  stopped (%s): %s\n", lindy_sm_state_name((lindy_sm_state_t)m->final_state), lindy_run_first_fault(dir));
    printf("  outputs: %s/metrics.json, %s/run.lcmlog, %s/run.csv", dir, dir, dir);
    if (r->o.plots) printf(", %s/path3d.png, errors.png, torques.png, jitter.png, roi_pred.png", dir);
    printf("\n");
}

static int plots(const runner_t *r, const char *dir)
{
    char cmd[3000];
    const char *py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
    snprintf(cmd, sizeof cmd, "%s '%s/../../tools/plot_run.py' '%s'", py, r->bin_dir, dir);
    if (system(cmd) != 0) {
        fprintf(stderr, "lindy-run: tools/plot_run.py failed (python3-matplotlib installed? make deps)\n");
        return -1;
    }
    return 0;
}

//---------------------------------------------------------------- main

/* DIR/camera.ini: the camera the controller is handed (lindy-ctl --calibration), the true one
 * with the scenario's calibration error ([noise] calib_rot_deg, calib_pos_m). The controller
 * knows no more of the plant's camera than this file says. */
static int write_believed_camera(const runner_t *r, const char *dir)
{
    const lindy_robot_params_t *p = lindy_params_find(r->cfg.robot);
    if (!p) { fprintf(stderr, "lindy-run: robot '%s' is not supported\n", r->cfg.robot); return -1; }
    lindy_camera_params_t believed;
    lindy_cam_believed(&p->camera, r->cfg.calib_rot_deg, r->cfg.calib_pos_m, r->cfg.noise.seed ^ 0x5eedca1bULL, &believed);
    char path[1200], note[256];
    snprintf(path, sizeof path, "%s/camera.ini", dir);
    snprintf(note, sizeof note, "the camera lindy-ctl believes in: %s's, with calib_rot_deg = %g, calib_pos_m = %g, seed %llu",
             p->name, r->cfg.calib_rot_deg, r->cfg.calib_pos_m, (unsigned long long)r->cfg.noise.seed);
    FILE *f = fopen(path, "w");
    const int bad = !f || lindy_conf_camera_write(f, &believed, note);
    if (f && fclose(f)) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return -1; }
    if (bad) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return -1; }
    return 0;
}

static int setup(runner_t *r, char *dir, size_t dirsz)
{
    char err[1024];
    static char buf[LINDY_CFG_FILE_MAX + 2];
    lindy_plant_config_defaults(&r->cfg);
    if (lindy_cfg_read_file(r->o.scenario, buf, err, sizeof err) ||
        lindy_plant_config_load_string(&r->cfg, buf, r->o.scenario, err, sizeof err)) {
        fprintf(stderr, "lindy-run: %s\n", err);
        return 1;
    }
    if (r->o.seed >= 0) r->cfg.noise.seed = (uint64_t)r->o.seed;
    /* The same text, read once, for the controller's sections: refused here, before anything starts. */
    static lindy_ctl_config_t ctl;
    lindy_ctl_config_defaults(&ctl);
    if (lindy_ctl_config_load_string(&ctl, buf, r->o.scenario, err, sizeof err) || lindy_ctl_config_check(&ctl, err, sizeof err)) {
        fprintf(stderr, "lindy-run: %s\n", err);
        return 1;
    }
    /* the plant runs as long as the controller's plan can take (it never cuts the path) */
    static lindy_traj_t traj;
    const lindy_robot_params_t *rp = lindy_params_find(ctl.robot);
    if (!rp || lindy_traj_init(&traj, &ctl.traj, rp->home, NULL) != LINDY_OK) {
        fprintf(stderr, "lindy-run: %s: [trajectory] cannot be planned\n", r->o.scenario);
        return 1;
    }
    const double traj_s = (double)lindy_traj_duration(&traj);
    r->plan_s = lindy_ctl_plan_max_s(ctl.duration_s, ctl.settle_s, ctl.hold_s, traj_s, rp);
    /* every fault starts while the run is on, however short the plan turns out (a later one might never fire) */
    const double run_min_s = lindy_ctl_plan_min_s(ctl.duration_s, ctl.settle_s, ctl.hold_s, traj_s);
    for (int i = 0; i < r->cfg.nfaults; i++)
        if (lindy_fault_check_run(&r->cfg.faults[i], run_min_s, err, sizeof err)) {
            fprintf(stderr, "lindy-run: %s:%d: %s\n", r->o.scenario, r->cfg.faults[i].line, err);
            return 1;
        }
    r->has_faults = r->cfg.nfaults > 0; /* the parsed sections: a commented-out one is none */
    const char *base = strrchr(r->o.scenario, '/');
    snprintf(r->name, sizeof r->name, "%s", base ? base + 1 : r->o.scenario);
    char *dot = strrchr(r->name, '.');
    if (dot) *dot = 0;
    if (r->o.out) snprintf(dir, dirsz, "%s", r->o.out);
    else snprintf(dir, dirsz, "out/%s", r->name);
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", dir);
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') { *p = 0; mkdir(tmp, 0777); *p = '/'; }
    if (mkdir(tmp, 0777) && errno != EEXIST) { fprintf(stderr, "lindy-run: cannot create %s: %s\n", dir, strerror(errno)); return 1; }
    if (write_believed_camera(r, dir)) return 1;
    /* One multicast group and port per run: parallel runs stay apart. The ports stay below
     * the kernel's ephemeral range (32768 and up by default), whose ports any socket may be
     * given, which would make the bind of this run fail. */
    const unsigned u = (unsigned)getpid();
    snprintf(r->lcm_url, sizeof r->lcm_url, "udpm://239.255.%u.%u:%u?ttl=0", 80 + (u >> 8) % 100, u % 250 + 1,
             20000 + u % 6000);
    /* auto: vcan0 where the kernel has it (as hal/can.h's auto), else a loopback group of this run's own */
    int loop = !strcmp(r->o.bus, "loopback");
    if (!strcmp(r->o.bus, "auto")) {
        lindy_can_t *probe = NULL;
        char info[256];
        if (lindy_can_open(&probe, "socketcan:vcan0", info, sizeof info) == 0) {
            lindy_can_close(probe);
            snprintf(r->can_bus, sizeof r->can_bus, "socketcan:vcan0");
        } else {
            loop = 1;
        }
    } else if (!loop) {
        snprintf(r->can_bus, sizeof r->can_bus, "%s", r->o.bus);
    }
    if (loop)
        snprintf(r->can_bus, sizeof r->can_bus, "loopback:239.254.%u.%u:%u", (u >> 8) % 250 + 1, u % 250 + 1,
                 26000 + u % 6000);
    cpu_set_t cpus;
    r->ncpu = sched_getaffinity(0, sizeof cpus, &cpus) == 0 ? CPU_COUNT(&cpus) : 1;
    const ssize_t n = readlink("/proc/self/exe", r->bin_dir, sizeof r->bin_dir - 1);
    if (n <= 0) { fprintf(stderr, "lindy-run: cannot locate itself\n"); return 2; }
    r->bin_dir[n] = 0;
    char *slash = strrchr(r->bin_dir, '/');
    if (slash) *slash = 0;
    if (lindy_lcm_open(&r->link, r->lcm_url, err, sizeof err) != LINDY_LCM_OK) { fprintf(stderr, "lindy-run: %s\n", err); return 2; }
    if (lindy_lcm_subscribe_ground_truth(&r->link, &r->gt_sub, NULL, &r->gt_msg, on_gt, r) ||
        lindy_lcm_subscribe_ctl_telemetry(&r->link, &r->tel_sub, NULL, &r->tel_msg, on_tel, r)) {
        fprintf(stderr, "lindy-run: LCM subscribe failed\n");
        return 2;
    }
    return 0;
}

static long gaps_gt(const lindy_ground_truth_t *v, long n)
{
    return n > 0 ? (long)(v[n - 1].seq - v[0].seq + 1) - n : 0;
}

static long gaps_tel(const lindy_ctl_telemetry_t *v, long n)
{
    return n > 0 ? (long)(v[n - 1].seq - v[0].seq + 1) - n : 0;
}

int main(int argc, char **argv)
{
    static runner_t r;
    if (parse_args(argc, argv, &r.o)) return 1;
    char dir[1024];
    int rc = setup(&r, dir, sizeof dir);
    if (rc) return rc;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);
    if (!r.o.quiet)
        fprintf(stderr, "lindy-run: %s, %s, bus %s, seed %llu, out %s\n", r.name, r.o.realtime ? "realtime" : "lockstep",
                r.can_bus, (unsigned long long)r.cfg.noise.seed, dir);
    if (r.o.realtime) preflight(&r);
    if (start_processes(&r, dir)) { fprintf(stderr, "lindy-run: cannot start the processes: %s\n", strerror(errno)); return 2; }
    record(&r);
    lindy_lcm_close(&r.link);
    r.ngt = dedup_gt(r.gt, r.ngt);
    r.ntel = dedup_tel(r.tel, r.ntel);
    const long lost_gt = gaps_gt(r.gt, r.ngt), lost_tel = gaps_tel(r.tel, r.ntel);
    lindy_run_joined_t *j = calloc((size_t)(r.ntel > 0 ? r.ntel : 1), sizeof *j);
    if (!j) return 2;
    double qm = 0;
    const int off = lindy_run_join(r.tel, r.ntel, r.gt, r.ngt, j, &qm);
    static lindy_model_t model;
    const lindy_robot_params_t *p = lindy_params_find(r.cfg.robot);
    const int have_model = p && lindy_model_init(&model, p, NULL) == LINDY_OK;
    lindy_run_metrics_t m;
    lindy_run_metrics(j, r.ntel, have_model ? &model : NULL, &m);
    m.offset = off;
    m.q_match_rad = qm;
    char path[1200];
    uint64_t hash = 0;
    snprintf(path, sizeof path, "%s/run.lcmlog", dir);
    if (write_log(&r, path, &hash)) return 2;
    snprintf(path, sizeof path, "%s/run.csv", dir);
    FILE *csv = fopen(path, "w");
    if (!csv || lindy_run_write_csv(csv, j, r.ntel)) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return 2; }
    fclose(csv);
    if (write_metrics(&r, dir, &m, hash, lost_gt, lost_tel)) return 2;
    if (r.o.plots && r.ntel > 0 && plots(&r, dir)) rc = 2;
    summary(&r, &m, dir);
    const int ctl_rc = exit_code(r.ctl_status), plant_rc = exit_code(r.plant_status);
    if (r.ntel == 0) { fprintf(stderr, "lindy-run: no telemetry received (see %s/ctl.log and %s/plant.log)\n", dir, dir); return 2; }
    if (ctl_rc != 0) { fprintf(stderr, "lindy-run: lindy-ctl exited with %d (see %s/ctl.log)\n", ctl_rc, dir); return 2; }
    if (plant_rc != 0 && plant_rc != 128 + SIGTERM) {
        fprintf(stderr, "lindy-run: lindy-plant exited with %d (see %s/plant.log)\n", plant_rc, dir);
        return 2;
    }
    if (m.final_state == LINDY_SM_FAULT) {
        fprintf(stderr, "lindy-run: the run ended in FAULT (torque off was not confirmed): %s (see %s/ctl.log)\n", lindy_run_first_fault(dir), dir);
        return 2;
    }
    if (m.final_state == LINDY_SM_SAFE && !r.has_faults) {
        fprintf(stderr, "lindy-run: the controller stopped the robot (SAFE) without an injected fault: %s (see %s/ctl.log)\n",
                lindy_run_first_fault(dir), dir);
        return 2;
    }
    if (m.final_state != LINDY_SM_READY && m.final_state != LINDY_SM_SAFE) {
        fprintf(stderr, "lindy-run: the run ended in %s\n", lindy_sm_state_name((lindy_sm_state_t)m.final_state));
        return 2;
    }
    free(j);
    return rc;
}
