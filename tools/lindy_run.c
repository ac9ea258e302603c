/* lindy-run: the scenario runner (DESIGN §5).
 *
 *   lindy-run SCENARIO.ini [--lockstep|--realtime]
 *             [--bus auto|socketcan:IF|loopback|loopback:GROUP:PORT] [--lcm-url URL]
 *             [--out DIR] [--seed N] [--quiet] [--no-plots] [--pil TARGET]
 *             [--restart-ctl] [--calibration FILE] [--video] [--can-to-lcm] [--params FILE]
 *
 * --params FILE hands lindy-ctl that dynamic parameter set (hal/conf/conf_params.h, e.g.
 * lindy-identify's DIR/params.ini) for its IDM in place of the robot's nominal one; the file is
 * read here first, so that a missing or invalid one is bad usage (exit 1) before anything starts.
 *
 * --can-to-lcm publishes every CAN frame the recording hears on the run's LCM
 * group too (LINDY_CAN_FRAME, tools/run/run_canlog.h), for lcm-spy.
 * --calibration FILE hands lindy-ctl that camera (a [camera] file,
 * hal/conf/conf_camera.h) in place of the one the scenario's [noise]
 * calib_* keys make; DIR/camera.ini is then its copy.
 *
 * Starts lindy-plant (the MuJoCo plant with its emulated CiA 402 drives and
 * ROI camera) and lindy-ctl (the firmware app) as two processes on one CAN
 * bus and one LCM URL chosen for this run only, so that runs side by side do
 * not hear each other: --bus loopback and auto without vcan0 take a loopback
 * group of the run's own, and the LCM URL is the run's own unless --lcm-url
 * names one (udpm://, since the processes and lindy-run all join it). Both
 * are in the start-up line and in the summary's first line. It records the
 * plant's ground truth and the controller's telemetry, shows a progress
 * line, and at the end writes:
 *   DIR/metrics.json   the DESIGN §5 blocks, plus telemetry_hash (FNV-1a 64 of
 *                      the encoded telemetry in seq order, with the measured
 *                      compute and wake-up times zeroed: equal seeds in
 *                      lockstep give equal hashes, and metrics.json files
 *                      that differ only in their "timing" block), lost
 *                      messages, the verdict, the events the run rode
 *                      through, the messages refused per channel and reason
 *                      by each process, and the controller's own record
 *                      (DIR/ctl.json)
 *   DIR/run.lcmlog     every recorded message in LCM log format (lcm-logplayer,
 *                      lcm-spy), ordered by (time, channel) so that it is
 *                      reproducible, with every frame of the CAN bus
 *                      (LINDY_CAN_FRAME, tools/run/run_canlog.h); event times
 *                      are the run's start on the wall clock plus sim us
 *   DIR/can.log        the CAN bus in candump -L notation (canplayer, python-can)
 *   DIR/run.mcap       the log for Foxglove (tools/run/run_mcap.h; not with --no-plots)
 *   DIR/run.csv        the joined record, and the PNG plots of tools/plot_run.py
 * --pil cortex-m7 (lockstep): lindy-ctl steps the cycle on the emulated
 * Cortex-M7 (tools/pil/pil_host.h); metrics.json gets its "pil" block.
 * --restart-ctl: a controller that crashes (killed by a signal lindy-run did
 * not send) while the plant runs is started again, once, as firmware that
 * reboots on a powered rig: it finds the drives as its predecessor left them
 * (in real time they have stopped by their own timers) and must bring them
 * back; its log is DIR/ctl-restart.log, its record DIR/ctl.json, and
 * metrics.json's "restarts" lists the crash. The plant is given time for a
 * second plan.
 *
 * --video: after the run, DIR/camera.mp4 and DIR/camera.csv by lindy-video
 * (tools/lindy_video.c), made from the record alone, so the run itself is the
 * same with or without it; ffmpeg is looked for before anything starts.
 *
 * Supervision (tools/run/run_supervise.h): the children run in a process
 * group of their own and die with lindy-run; a process that ends early or
 * stalls (no new message for 1.5 s of wall time) is named and both are
 * stopped; SIGINT and SIGTERM stop both and say "interrupted". The messages
 * on the LCM group are checked before they are recorded
 * (tools/run/run_record.h), and the verdict is taken from the processes' own
 * records (DIR/ctl.json, the plant's record line), never from the group,
 * which any program on the host may publish to.
 * Exit status: 0 the run completed (final state READY, or SAFE when the
 * scenario injects a fault, with cycles in RUN); 1 bad usage or scenario; 2 a
 * process failed, stalled or ended early, the run ended in FAULT, stopped
 * without an injected fault, never reached RUN, or was interrupted. The
 * reason is printed and is metrics.json's "verdict"; 3 --video and no
 * ffmpeg (before the run), or the run completed but its video could not be
 * made (the reason printed).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "camera/camera_model.h"
#include "can.h"
#include "cli.h"
#include "conf/conf_camera.h"
#include "conf/conf_params.h"
#include "conf/conf_set.h"
#include "conf/conf_text.h"
#include "ctl/ctl_app.h"
#include "ctl/ctl_config.h"
#include "ctl/ctl_drives.h"
#include "ctrl/safety.h"
#include "lcm_link.h"
#include "pil/pil_host.h"
#include "plant_config.h"
#include "plant_rx.h"
#include "robot/robot_params.h"
#include "run/run_ctl_json.h"
#include "run/run_json.h"
#include "run/run_mcap.h"
#include "run/run_metrics.h"
#include "run/run_options.h"
#include "run/run_preflight.h"
#include "run/run_record.h"
#include "run/run_report.h"
#include "run/run_supervise.h"
#include "video/video_run.h"

typedef struct {
    lindy_run_options_t o;
    lindy_plant_config_t cfg;
    char name[128];
    char lcm_url[128], can_bus[128], bin_dir[1024];
    int has_faults;
    lindy_lcm_link_t link;
    lindy_run_rec_t rec;
    lindy_run_super_t sv;
    int ncpu;
    lindy_preflight_t preflight;
    double plan_s;             /* the longest the controller's run plan can take from READY */
    char dir[1024];            /* the run's output directory */
    char scen_path[1100];      /* the scenario both processes read: SCENARIO, or DIR/scenario.ini with --set */
    lindy_run_canlog_t can;    /* the CAN bus's record (run_canlog.h) */
    int have_can;
    long long epoch_us;        /* the wall clock when the recording started: the log's time base */
} runner_t;

/* The signal's number: the supervisor names it. */
static volatile sig_atomic_t g_stop;
static void on_signal(int sig) { g_stop = sig; }

//---------------------------------------------------------------- processes

/* The plant's run: the controller's longest plan plus room for its boot and stop, and at least
 * the controller's INIT bound, so that a run that never leaves INIT ends on the controller's
 * own named cause rather than on a plant that has finished. */
static double plant_run_s(const runner_t *r)
{
    const double one = fmax(r->plan_s + 2.0, LINDY_CTL_INIT_MAX_CYCLES * LINDY_PERIOD_S + 1.0);
    return r->o.restart_ctl ? 2.0 * one : one;
}

static void progress(void *user, double wall)
{
    const runner_t *r = user;
    if (r->o.quiet || r->rec.ntel == 0) return;
    const lindy_ctl_telemetry_t *t = &r->rec.tel[r->rec.ntel - 1];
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

/* lindy-ctl on the run's bus and group, its log at log_path. */
static int spawn_ctl(runner_t *r, const char *log_path)
{
    char ctl_bin[1100], calib[1200];
    snprintf(ctl_bin, sizeof ctl_bin, "%s/lindy-ctl", r->bin_dir);
    snprintf(calib, sizeof calib, "%s/camera.ini", r->dir);
    const int split = r->o.realtime && r->ncpu >= 2;
    char *cargv[16] = { ctl_bin, r->scen_path, "--bus", r->can_bus, "--lcm-url", r->lcm_url,
                        r->o.realtime ? "--realtime" : "--lockstep", "--calibration", calib, "--out", r->dir, NULL };
    if (split) { cargv[11] = "--cpu"; cargv[12] = CPU_CTL; cargv[13] = NULL; }
    if (r->o.pil) { cargv[11] = "--pil"; cargv[12] = (char *)r->o.pil; cargv[13] = NULL; }
    if (r->o.params) {
        int n = 11;
        while (cargv[n]) n++;
        cargv[n] = "--params";
        cargv[n + 1] = (char *)r->o.params;
        cargv[n + 2] = NULL;
    }
    /* LINDY_ALLOC_PRELOAD: the test's allocation counter, for the controller only; in the
     * plant's process group, so that one signal reaches both */
    return lindy_run_spawn(&r->sv.ctl, "lindy-ctl", ctl_bin, cargv, log_path, getenv("LINDY_ALLOC_PRELOAD"), r->sv.plant.pgid);
}

static int start_processes(runner_t *r, const char *dir)
{
    char plant_bin[1100], plog[1200], clog[1200], seed[32], dur[32];
    snprintf(plant_bin, sizeof plant_bin, "%s/lindy-plant", r->bin_dir);
    snprintf(plog, sizeof plog, "%s/plant.log", dir);
    snprintf(clog, sizeof clog, "%s/ctl.log", dir);
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)r->cfg.noise.seed);
    /* The controller boots, enables and settles before its duration_s starts: give the plant room. */
    snprintf(dur, sizeof dur, "%.3f", plant_run_s(r));
    /* The plant computes each period when the controller's SYNC starts it, as the drives answer
     * the SYNC: in real time the controller's absolute 2 ms timer paces both processes, and the
     * plant waits for nothing else (mode sync: a late camera request must not hold up the
     * mechanism and with it the drives' answer to the next SYNC). */
    const char *mode = r->o.realtime ? "sync" : "lockstep";
    /* Real time: the plant answers every SYNC within the cycle, so it is as much a part of the
     * loop as the controller: both at SCHED_FIFO, each on a CPU of its own where there are two
     * (the controller on CPU_CTL, the plant on CPU_PLANT); this runner only records. */
    const int split = r->o.realtime && r->ncpu >= 2;
    char *pargv[24] = { plant_bin, "--config", r->scen_path, "--source", "can", "--camera", "on", "--bus",
                        r->can_bus, "--lcm-url", r->lcm_url, "--mode", (char *)mode, "--seed", seed, "--duration", dur,
                        "--quiet", NULL };
    int np = 18;
    if (r->o.realtime) { pargv[np++] = "--rt-prio"; pargv[np++] = PLANT_RT_PRIO; }
    if (split) { pargv[np++] = "--cpu"; pargv[np++] = CPU_PLANT; }
    pargv[np] = NULL;
    if (lindy_run_spawn(&r->sv.plant, "lindy-plant", plant_bin, pargv, plog, NULL, 0)) return -1;
    return spawn_ctl(r, clog);
}

static int restart_ctl(void *user)
{
    runner_t *r = user;
    char clog[1200];
    snprintf(clog, sizeof clog, "%s/ctl-restart.log", r->dir);
    return spawn_ctl(r, clog);
}

/* DIR/camera.ini: the camera the controller is handed (lindy-ctl --calibration), the true one
 * with the scenario's calibration error ([noise] calib_*: mounting and intrinsics). The controller
 * knows no more of the plant's camera than this file says. */
static int write_believed_camera(const runner_t *r, const char *dir)
{
    const lindy_robot_params_t *p = lindy_params_find(r->cfg.robot);
    if (!p) { fprintf(stderr, "lindy-run: robot '%s' is not supported\n", r->cfg.robot); return -1; }
    lindy_camera_params_t believed;
    char path[1200], note[1300];
    if (r->o.calibration) {
        char err[512];
        if (lindy_conf_camera_load(&believed, r->o.calibration, err, sizeof err)) {
            fprintf(stderr, "lindy-run: --calibration: %s\n", err);
            return -1;
        }
        snprintf(note, sizeof note, "the camera lindy-ctl believes in: --calibration %s", r->o.calibration);
    } else {
        char err[256];
        lindy_cam_believed(&p->camera, &r->cfg.calib, r->cfg.noise.seed ^ LINDY_CAM_BELIEVED_SALT, &believed);
        lindy_cam_calib_err_describe(&r->cfg.calib, err, sizeof err);
        snprintf(note, sizeof note, "the camera lindy-ctl believes in: %s's, with %s, seed %llu", p->name, err,
                 (unsigned long long)r->cfg.noise.seed);
    }
    snprintf(path, sizeof path, "%s/camera.ini", dir);
    FILE *f = fopen(path, "w");
    const int bad = !f || lindy_conf_camera_write(f, &believed, note);
    if (f && fclose(f)) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return -1; }
    if (bad) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return -1; }
    return 0;
}

/* --params FILE read as lindy-ctl will read it. 0, or -1 printed. */
static int check_params(const runner_t *r)
{
    static lindy_model_t m;
    const lindy_robot_params_t *p = lindy_params_find(r->cfg.robot);
    lindy_robot_params_t pp;
    lindy_regr_payload_t pl;
    char err[1024];
    if (!p || lindy_model_init(&m, p, NULL) != LINDY_OK) { fprintf(stderr, "lindy-run: robot '%s' is not supported\n", r->cfg.robot); return -1; }
    if (lindy_conf_params_load(&m, r->cfg.robot, r->o.params, &pp, &pl, err, sizeof err)) {
        fprintf(stderr, "lindy-run: --params: %s\n", err);
        return -1;
    }
    return 0;
}

static int setup(runner_t *r, char *dir, size_t dirsz)
{
    char err[1024], sname[1100];
    static char buf[LINDY_CFG_FILE_MAX + 2];
    lindy_plant_config_defaults(&r->cfg);
    if (lindy_cfg_read_with_sets(r->o.scenario, r->o.sets, r->o.nsets, buf, sname, sizeof sname, err, sizeof err) ||
        lindy_plant_config_load_string(&r->cfg, buf, sname, err, sizeof err)) {
        fprintf(stderr, "lindy-run: %s\n", err);
        return 1;
    }
    if (r->o.seed >= 0) r->cfg.noise.seed = (uint64_t)r->o.seed;
    /* The same text, read once, for the controller's sections: refused here, before anything starts. */
    static lindy_ctl_config_t ctl;
    lindy_ctl_config_defaults(&ctl);
    if (lindy_ctl_config_load_string(&ctl, buf, sname, err, sizeof err) || lindy_ctl_config_check(&ctl, err, sizeof err)) {
        fprintf(stderr, "lindy-run: %s\n", err);
        return 1;
    }
    /* the plant runs as long as the controller's plan can take (it never cuts the path) */
    static lindy_traj_t traj;
    const lindy_robot_params_t *rp = lindy_params_find(ctl.robot);
    double traj_s = 0;
    const char *why = NULL;
    if (rp && rp->free_rotation) {
        lindy_traj_se3_t se3;
        const double home[3] = { rp->home[0], rp->home[1], rp->home[2] };
        if (lindy_traj_se3_from_spec(&se3, &ctl.traj, home, &why) == 0) traj_s = se3.duration_s;
    } else if (rp && lindy_traj_init(&traj, &ctl.traj, rp->home, NULL) == LINDY_OK) {
        traj_s = (double)lindy_traj_duration(&traj);
    }
    if (!rp || !(traj_s > 0)) {
        fprintf(stderr, "lindy-run: %s: [trajectory] cannot be planned%s%s\n", r->o.scenario, why ? ": " : "", why ? why : "");
        return 1;
    }
    r->plan_s = lindy_ctl_plan_max_s(ctl.duration_s, ctl.settle_s, ctl.hold_s, traj_s, rp);
    /* every fault starts while the run is on, however short the plan turns out (a later one might never fire) */
    const double run_min_s = lindy_ctl_plan_min_s(ctl.duration_s, ctl.settle_s, ctl.hold_s, traj_s);
    for (int i = 0; i < r->cfg.nfaults; i++)
        if (lindy_fault_check_run(&r->cfg.faults[i], run_min_s, err, sizeof err)) {
            fprintf(stderr, "lindy-run: %s:%d: %s\n", sname, r->cfg.faults[i].line, err);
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
    if (r->o.params && check_params(r)) return 1;
    if (write_believed_camera(r, dir)) return 1;
    /* with --set the processes read the changed text, kept beside the run */
    snprintf(r->scen_path, sizeof r->scen_path, "%s", r->o.scenario);
    if (r->o.nsets > 0) {
        snprintf(r->scen_path, sizeof r->scen_path, "%s/scenario.ini", dir);
        FILE *f = fopen(r->scen_path, "w");
        const int bad = !f || fputs(buf, f) < 0;
        if ((f && fclose(f)) || bad) { fprintf(stderr, "lindy-run: cannot write %s\n", r->scen_path); return 1; }
    }
    /* One multicast group and port per run: parallel runs stay apart. The ports stay below
     * the kernel's ephemeral range (32768 and up by default), whose ports any socket may be
     * given, which would make the bind of this run fail. */
    const unsigned u = (unsigned)getpid();
    if (r->o.lcm_url)
        snprintf(r->lcm_url, sizeof r->lcm_url, "%s", r->o.lcm_url);
    else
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
    if (lindy_cli_exe_dir(r->bin_dir, (int)sizeof r->bin_dir)) { fprintf(stderr, "lindy-run: cannot locate itself\n"); return 2; }
    return 0;
}

/* The LCM group of this run and the recording on it (run_record.h), bounded by what the two
 * processes can send: the plant's periods, the controller's cycles (its plan and its limits). */
static int open_recording(runner_t *r)
{
    char err[256];
    if (lindy_lcm_open(&r->link, r->lcm_url, err, sizeof err) != LINDY_LCM_OK) {
        fprintf(stderr, "lindy-run: %s\n", err);
        return -1;
    }
    const int64_t gt_max = (int64_t)ceil(plant_run_s(r) / LINDY_PERIOD_S) + 1;
    /* after a restart the second controller's cycles are recorded after the plant's periods */
    const int64_t tel_max = (int64_t)ceil((r->plan_s + 20.0) / LINDY_PERIOD_S) + LINDY_CTL_INIT_MAX_CYCLES +
                            (r->o.restart_ctl ? gt_max : 0);
    const lindy_robot_params_t *p = lindy_params_find(r->cfg.robot);
    const lindy_run_robot_t robot = p && p->free_rotation ? (lindy_run_robot_t){ p->nleg, 1 } : lindy_run_four_axis;
    if (lindy_run_rec_open(&r->rec, &r->link, &robot, gt_max, tel_max) ||
        lindy_run_rec_open_roi(&r->rec, &r->link, p ? p->camera.width_px : 0, p ? p->camera.height_px : 0)) {
        fprintf(stderr, "lindy-run: cannot set up the recording (LCM subscribe, memory)\n");
        return -1;
    }
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    r->epoch_us = (long long)now.tv_sec * 1000000 + now.tv_nsec / 1000;
    err[0] = 0;
    /* a bus carries at most some 42 frames a 2 ms period at 1 Mbit/s; the boot's SDOs come on top */
    if (lindy_run_canlog_open(&r->can, r->can_bus, (long)(gt_max + 1) * 64 + 65536, r->o.realtime, err, sizeof err) ||
        (r->o.can_to_lcm && lindy_run_canlog_publish(&r->can, r->lcm_url, err, sizeof err)) || lindy_run_canlog_start(&r->can))
        fprintf(stderr, "lindy-run: %s; the run goes on without the CAN record\n", err[0] ? err : "the CAN tap's thread did not start");
    else
        r->have_can = 1;
    return 0;
}

/* The plant's record: the JSON of the last "lindy-plant record: " line of DIR/plant.log, when
 * it is sound (static buffer), else NULL. */
static const char *plant_record(const char *dir)
{
    static char line[4096], rec[4096];
    char path[1200];
    snprintf(path, sizeof path, "%s/plant.log", dir);
    FILE *f = fopen(path, "r");
    if (!f) return NULL;
    const size_t np = strlen(PLANT_RX_RECORD_PREFIX);
    int found = 0;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, PLANT_RX_RECORD_PREFIX, np)) {
            snprintf(rec, sizeof rec, "%s", line + np);
            rec[strcspn(rec, "\n")] = 0;
            found = 1;
        }
    fclose(f);
    return found && lindy_json_valid(rec) ? rec : NULL;
}

static int known_state(const char *s)
{
    for (int i = LINDY_SM_BOOT; i <= LINDY_SM_FAULT; i++)
        if (!strcmp(s, lindy_sm_state_name((lindy_sm_state_t)i))) return 1;
    return 0;
}

/* The verdict, from the processes' own records only (never from the LCM group). */
static void verdict(const runner_t *r, lindy_run_report_t *rp, long ntel)
{
    const int ctl_rc = rp->ctl_exit, plant_rc = rp->plant_exit;
    const char *fs = rp->final_state, *dir = rp->dir;
    char how[96];
    rp->exit_code = 2;
    rp->outcome = "failed";
    if (r->sv.end == LINDY_RUN_END_SIGNAL || r->sv.end == LINDY_RUN_END_STALL) {
        rp->outcome = r->sv.end == LINDY_RUN_END_SIGNAL ? "interrupted" : "stalled";
        snprintf(rp->reason, sizeof rp->reason, "%s", r->sv.reason);
    } else if (r->sv.end == LINDY_RUN_END_PLANT) {
        snprintf(rp->reason, sizeof rp->reason, "%s; lindy-ctl's final state %s (see %s/plant.log)", r->sv.reason, fs, dir);
    } else if (!rp->ctl) {
        snprintf(rp->reason, sizeof rp->reason, "lindy-ctl %s and left no sound record (%s/ctl.json; see %s/ctl.log)",
                 lindy_run_how_ended(&r->sv.ctl, how, sizeof how), dir, dir);
    } else if (ctl_rc != 0) {
        snprintf(rp->reason, sizeof rp->reason, "lindy-ctl exited with %d: %s (see %s/ctl.log)", ctl_rc,
                 lindy_run_first_fault(dir), dir);
    } else if (plant_rc != 0 && plant_rc != 128 + SIGTERM) {
        snprintf(rp->reason, sizeof rp->reason, "lindy-plant %s (see %s/plant.log)",
                 lindy_run_how_ended(&r->sv.plant, how, sizeof how), dir);
    } else if (ntel == 0) {
        snprintf(rp->reason, sizeof rp->reason, "no telemetry received (see %s/ctl.log and %s/plant.log)", dir, dir);
    } else if (!strcmp(fs, "FAULT")) {
        snprintf(rp->reason, sizeof rp->reason, "the run ended in FAULT (torque off was not confirmed): %s (see %s/ctl.log)",
                 lindy_run_first_fault(dir), dir);
    } else if (!strcmp(fs, "SAFE") && r->cfg.nfaults == 0) {
        /* the parsed [fault.N] sections, not the text: a commented-out one is none */
        snprintf(rp->reason, sizeof rp->reason, "the controller stopped the robot (SAFE) without an injected fault: %s (see %s/ctl.log)",
                 lindy_run_first_fault(dir), dir);
    } else if (strcmp(fs, "READY") && strcmp(fs, "SAFE")) {
        snprintf(rp->reason, sizeof rp->reason, "the run ended in %s", fs);
    } else if (rp->run_cycles <= 0) {
        snprintf(rp->reason, sizeof rp->reason, "the run never reached RUN (0 cycles in RUN): no tracking was measured");
    } else {
        rp->exit_code = 0;
        rp->outcome = "completed";
        if (!strcmp(fs, "READY")) snprintf(rp->reason, sizeof rp->reason, "READY, %ld cycles in RUN", rp->run_cycles);
        else snprintf(rp->reason, sizeof rp->reason, "SAFE after an injected fault: %s", lindy_run_first_fault(dir));
    }
}

/* A verdict reached by a restarted controller says so. */
static void verdict_restarts(const runner_t *r, lindy_run_report_t *rp)
{
    if (r->sv.restarts == 0) return;
    const size_t n = strlen(rp->reason);
    snprintf(rp->reason + n, sizeof rp->reason - n, " (lindy-ctl restarted after its crash at cycle %lld)",
             r->sv.restart_at[0].last_cycle);
}

/* The per-process refusals: lindy-run's own, then the records' "rejected" objects. */
static void rejected(const runner_t *r, lindy_run_report_t *rp)
{
    static char buf[8192];
    lindy_run_rec_rejected(&r->rec, &rp->rejected_by[0]);
    if (rp->ctl) lindy_json_counts_parse(&rp->rejected_by[1], lindy_run_json_value(rp->ctl, "rejected", buf, sizeof buf, "{}"));
    if (rp->plant_record)
        lindy_json_counts_parse(&rp->rejected_by[2], lindy_run_json_value(rp->plant_record, "rejected", buf, sizeof buf, "{}"));
    for (int p = 0; p < 3; p++)
        for (int i = 0; i < rp->rejected_by[p].n; i++)
            lindy_json_counts_add(&rp->rejected, rp->rejected_by[p].e[i].channel, rp->rejected_by[p].e[i].reason,
                                  rp->rejected_by[p].e[i].count);
}

static int plots(const runner_t *r, const char *dir)
{
    char cmd[sizeof r->bin_dir + 2 * LINDY_RUN_OUT_MAX + 256];
    const char *py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
    /* the directory as one quoted shell word whatever it holds: each ' becomes '\'' */
    char qdir[2 * LINDY_RUN_OUT_MAX + 64];
    size_t n = 0;
    for (const char *p = dir; *p && n + 5 < sizeof qdir; p++) {
        if (*p == '\'') { memcpy(qdir + n, "'\\''", 4); n += 4; }
        else qdir[n++] = *p;
    }
    qdir[n] = 0;
    char script[sizeof r->bin_dir + 64];
    if (lindy_cli_script_path(r->bin_dir, "plot_run.py", script, (int)sizeof script)) {
        fprintf(stderr, "lindy-run: %s not found (neither the build tree's nor an installed one)\n", script);
        return -1;
    }
    snprintf(cmd, sizeof cmd, "%s '%s' '%s'", py, script, qdir);
    if (system(cmd) != 0) {
        fprintf(stderr, "lindy-run: %s failed (python3-matplotlib installed? make deps)\n", script);
        return -1;
    }
    return 0;
}

/* After the run: the records, the recording cut to them, the metrics, the verdict, the files. */
static int finish(runner_t *r, const char *dir)
{
    char path[1200], state[32], sname[256];
    snprintf(path, sizeof path, "%s/ctl.json", dir);
    const char *text = lindy_run_read_small(path);
    char *ctl = text && lindy_json_valid(text) ? strdup(text) : NULL;
    static lindy_run_report_t rp;
    rp.plant_record = plant_record(dir);
    const char *fs = lindy_run_json_value(ctl, "final_state", state, sizeof state, "none");
    rp.final_state = known_state(fs) ? fs : "none";
    const double ctl_cycles = lindy_run_json_number(ctl, "cycles"), periods = lindy_run_json_number(rp.plant_record, "periods");
    const double run_cycles = lindy_run_json_number(ctl, "run_cycles");
    rp.run_cycles = isfinite(run_cycles) ? (long)run_cycles : -1;
    lindy_run_rec_finish(&r->rec, isfinite(ctl_cycles) ? (long)ctl_cycles : -1, isfinite(periods) ? (long)periods : -1);
    lindy_run_joined_t *j = calloc((size_t)(r->rec.ntel > 0 ? r->rec.ntel : 1), sizeof *j);
    if (!j) return 2;
    double qm = 0;
    const int off = lindy_run_join(r->rec.tel, r->rec.ntel, r->rec.gt, r->rec.ngt, j, &qm);
    static lindy_model_t model;
    const lindy_robot_params_t *p = lindy_params_find(r->cfg.robot);
    /* the controller's own model: with --params, the file's parameters (read and checked at set-up) */
    char merr[512];
    const int have_model = p && lindy_ctl_model_init(&model, p, r->o.params, merr, sizeof merr) == 0;
    static lindy_run_metrics_t m;
    lindy_run_metrics(j, r->rec.ntel, have_model ? &model : NULL, &m);
    m.offset = off;
    m.q_match_rad = qm;
    snprintf(path, sizeof path, "%s/run.lcmlog", dir);
    if (lindy_run_rec_write_log(&r->rec, r->have_can ? &r->can : NULL, r->epoch_us, path, &rp.hash)) return 2;
    static char can_json[1024], can_log[1200], mcap_why[1400];
    if (r->have_can) {
        snprintf(path, sizeof path, "%s/plant.log", dir);
        lindy_run_canlog_compare(&r->can, path);
        lindy_run_canlog_json(&r->can, can_json, sizeof can_json);
        snprintf(can_log, sizeof can_log, "%s/can.log", dir);
        if (lindy_run_canlog_write(&r->can, can_log, r->epoch_us)) return 2;
        rp.can_json = can_json;
        rp.can_log = can_log;
        rp.can_frames = r->can.n;
        rp.can_lost = r->can.lost;
    }
    const lindy_run_mcap_t mc = lindy_run_mcap(r->bin_dir, dir, r->o.plots, r->o.quiet, mcap_why, sizeof mcap_why);
    rp.mcap = lindy_run_mcap_name(mc);
    rp.mcap_why = mcap_why;
    rp.epoch_us = r->epoch_us;
    snprintf(path, sizeof path, "%s/run.csv", dir);
    FILE *csv = fopen(path, "w");
    if (!csv || lindy_run_write_csv(csv, j, r->rec.ntel) || fclose(csv)) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return 2; }
    free(j);
    rp.name = r->name;
    rp.scenario_name = lindy_run_json_value(ctl, "scenario", sname, sizeof sname, "");
    rp.scenario_file = r->o.scenario;
    rp.dir = dir;
    rp.bus = r->can_bus;
    rp.lcm_url = r->lcm_url;
    rp.pil = r->o.pil;
    rp.seed = (unsigned long long)r->cfg.noise.seed;
    rp.realtime = r->o.realtime;
    rp.plots = r->o.plots;
    rp.m = &m;
    rp.lost_gt = lindy_run_rec_lost_gt(&r->rec);
    rp.lost_tel = lindy_run_rec_lost_tel(&r->rec);
    rp.plant_exit = lindy_run_exit_code(r->sv.plant.status);
    rp.ctl_exit = lindy_run_exit_code(r->sv.ctl.status);
    rp.restarts = r->sv.restarts;
    rp.restart_at = r->sv.restart_at;
    rp.preflight = &r->preflight;
    rp.ctl = ctl;
    rejected(r, &rp);
    verdict(r, &rp, r->rec.ntel);
    verdict_restarts(r, &rp);
    if (mc == LINDY_RUN_MCAP_FAILED && rp.exit_code == 0) {
        rp.exit_code = 2;
        rp.outcome = "failed";
        snprintf(rp.reason, sizeof rp.reason, "%.500s", mcap_why);
    }
    if (lindy_run_write_metrics(&rp)) return 2;
    if (r->o.plots && r->rec.ntel > 0 && plots(r, dir) && rp.exit_code == 0) {
        rp.exit_code = 2;
        rp.outcome = "failed";
        snprintf(rp.reason, sizeof rp.reason, "the plots could not be made (tools/plot_run.py)");
        if (lindy_run_write_metrics(&rp)) return 2;
    }
    lindy_run_print_summary(&rp);
    if (rp.exit_code) fprintf(stderr, "lindy-run: %s\n", rp.reason);
    free(ctl);
    return rp.exit_code;
}

int main(int argc, char **argv)
{
    static runner_t r;
    if (lindy_run_parse_args(argc, argv, &r.o)) return 1;
    if (r.o.video && lindy_run_video_check()) return 3;
    char *dir = r.dir;
    int rc = setup(&r, r.dir, sizeof r.dir);
    if (rc) return rc;
    /* no SA_RESTART: a wait returns at the signal and the supervisor sees it */
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    if (open_recording(&r)) return 2;
    if (!r.o.quiet)
        fprintf(stderr, "lindy-run: %s, %s, bus %s, lcm %s, seed %llu, out %s\n", r.name,
                r.o.realtime ? "realtime" : "lockstep", r.can_bus, r.lcm_url, (unsigned long long)r.cfg.noise.seed, dir);
    if (r.o.realtime) preflight(&r);
    r.sv.link = &r.link;
    r.sv.rec = &r.rec;
    r.sv.stop = &g_stop;
    r.sv.progress = progress;
    r.sv.user = &r;
    r.sv.restarts_max = r.o.restart_ctl ? 1 : 0;
    r.sv.restart = restart_ctl;
    if (start_processes(&r, dir)) {
        fprintf(stderr, "lindy-run: cannot start the processes: %s\n", strerror(errno));
        lindy_run_kill(&r.sv.plant);
        return 2;
    }
    lindy_run_supervise(&r.sv);
    lindy_run_canlog_stop(&r.can);
    if (!r.o.quiet) progress(&r, 0), fputc('\n', stderr);
    lindy_lcm_close(&r.link);
    rc = finish(&r, dir);
    lindy_run_rec_free(&r.rec);
    lindy_run_canlog_free(&r.can);
    /* an interrupted run is not kept waiting for its video */
    if (r.o.video && !g_stop && lindy_run_video(r.bin_dir, dir) && rc == 0) rc = 3;
    return rc;
}
