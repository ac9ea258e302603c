/* lindy-ctl: the firmware application (DESIGN §1-§2).
 *
 *   lindy-ctl SCENARIO.ini [--lockstep|--realtime] [--bus SPEC] [--lcm-url URL]
 *             [--calibration FILE] [--params FILE] [--out DIR] [--cpu N] [--quiet] [--pil TARGET]
 *
 * --params FILE: the IDM of the law runs on that dynamic parameter set (hal/conf/conf_params.h,
 * lindy-identify's DIR/params.ini) instead of the robot's nominal one; a missing or invalid file
 * is a configuration error (exit 1) before the drives are touched.
 *
 * Boots the CiA 402 drives (NMT, SDO set-up, DS402 enable; the first 100
 * SYNCs with every power stage off), then runs the 2 ms cycle of DESIGN §1
 * until the scenario is over:
 *   SYNC -> TPDOs (encoders, torque actual) -> the ROI frame of this cycle
 *   -> lindy_cycle_step (core/cycle/cycle.h: edge fit, observer, reference,
 *   supervision, the law, the NaN guard, the ROI prediction) -> RPDOs -> the
 *   ROI request of the leg two cycles ahead -> telemetry.
 * This file and tools/ctl/ do the I/O around the step: CAN, the camera,
 * the rig's signals (the end-effector sensor, the fault-injection line:
 * rig_io_t), the clock, the telemetry, the fault records. It links the core
 * and hal/ only: no part of the plant (make test checks its link line,
 * symbols and includes). The scenario's sections it reads are its own
 * (tools/ctl/ctl_config.h); the camera it believes in is the parameter set's,
 * or the calibration file's.
 * Run: READY holds the trajectory's start for [controller] settle_s, RUN
 * plays it, READY holds its end for hold_s; [scenario] duration_s counts
 * from READY. Then the drives are disabled and NMT stopped.
 * With --out DIR it writes DIR/ctl.json: the faults (kind, time, cause,
 * reaction), the drive and camera counters, the real-time set-up, and for
 * space = es the RUN cycles whose law took measured edges (edges_measured)
 * and the legs so measured, summed over those cycles (edge_legs_measured), the
 * fitted sides the gate dropped (gated) and the windows asked again (regrabs).
 * With --pil cortex-m7 the step runs on the emulated Cortex-M7 and the
 * host's own step is its shadow (tools/pil/pil_host.h); lockstep only.
 * ctl.json also lists the events the run rode through (tools/ctl/ctl_events.h)
 * and the LCM messages refused, per channel and reason (tools/ctl/ctl_rx.c).
 * In lockstep a plant that answers no SYNC for PLANT_SILENT_CYCLES cycles in a
 * row has gone: the run ends with the fault "plant". SIGINT or SIGTERM stops
 * the robot (cause operator) and disables the drives, then exits; a second
 * signal exits at once.
 * Exit status: 0 completed (final state READY, or SAFE after a fault: the
 * supervisor reacted as designed); 1 bad usage or configuration; 2 failure
 * (boot failed, FAULT: torque off not confirmed, LCM or CAN failure, the
 * plant gone, interrupted by a signal).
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

#include "cli.h"
#include "ctl/ctl_app.h"

/* Defined by the test's preloaded allocation counter (tests/harness/preload/alloc_preload.c), absent otherwise. */
void lindy_alloc_mark(int on, long cycles) __attribute__((weak));
#define ALLOC_MARK_CYCLE 100 /* the LCM subscriptions' first messages are behind us */

/* Signals counted: the first asks for a stop of the robot (cause operator), a second ends
 * the process at once. */
static volatile sig_atomic_t g_stop, g_sig;
static void on_signal(int sig)
{
    g_sig = sig;
    if (g_stop < 2) g_stop++;
}

//---------------------------------------------------------------- options

static void usage(FILE *f)
{
    fprintf(f, "Usage: lindy-ctl SCENARIO.ini [--lockstep|--realtime] [--bus SPEC] [--lcm-url URL]\n"
               "                 [--calibration FILE] [--params FILE] [--out DIR] [--cpu N] [--quiet] [--pil TARGET]\n"
               "                 [--set SECTION.KEY=VALUE]...\n"
               "The firmware app: boots the CiA 402 drives and runs the 2 ms vision-based CTC cycle.\n"
               "  --calibration FILE  the camera to believe ([camera] section; default: the parameter set's)\n"
               "  --params FILE   the IDM's dynamic parameters (lindy-identify's params.ini; default: the parameter set's)\n"
               "  --bus SPEC      auto (default) | socketcan:IF | loopback[:GROUP:PORT]\n"
               "  --lcm-url URL   default " LINDY_LCM_URL_DEFAULT "\n"
               "  --cpu N         real time: pin to CPU N\n"
               "  --set SECTION.KEY=VALUE  a key of SCENARIO changed (or added) before it is read; repeatable\n"
               "  --pil TARGET    lockstep: the cycle on the emulated target (cortex-m7), the host's beside it\n"
               "  --help, --version\n"
               "Exit status: 0 completed (READY, or SAFE after a fault), 1 bad usage or config, 2 failure\n"
               "(boot, FAULT, LCM or CAN, the plant gone, interrupted by a signal).\n");
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        { "lockstep", no_argument, 0, 'L' },    { "realtime", no_argument, 0, 'R' }, { "bus", required_argument, 0, 'b' },
        { "lcm-url", required_argument, 0, 'u' }, { "calibration", required_argument, 0, 'C' }, { "out", required_argument, 0, 'o' },
        { "cpu", required_argument, 0, 'c' },   { "quiet", no_argument, 0, 'q' },    { "help", no_argument, 0, 'h' },
        { "pil", required_argument, 0, 'p' },   { "version", no_argument, 0, 'V' }, { "set", required_argument, 0, 'S' },
        { "params", required_argument, 0, 'P' },
        { 0, 0, 0, 0 }
    };
    memset(o, 0, sizeof *o);
    o->bus = "auto";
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
        case 'C': o->calibration = optarg; break;
        case 'P': o->params = optarg; break;
        case 'p': o->pil = optarg; break;
        case 'S':
            if (o->nsets == LINDY_CFG_SET_MAX) {
                fprintf(stderr, "lindy-ctl: more than %d --set options\n", LINDY_CFG_SET_MAX);
                return 1;
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 'c': {
            errno = 0;
            const long v = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || v < 0 || v > 1023) {
                fprintf(stderr, "lindy-ctl: --cpu '%s': expected an integer in [0, 1023]\n", optarg);
                return 1;
            }
            o->cpu = (int)v;
            break;
        }
        case 'h': usage(stdout); exit(0);
        case 'V': lindy_cli_print_version("lindy-ctl"); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) { usage(stderr); return 1; }
    o->scenario = argv[optind];
    if (o->pil && !lindy_pil_known(o->pil)) {
        fprintf(stderr, "lindy-ctl: --pil '%s': unknown target (known: cortex-m7)\n", o->pil);
        return 1;
    }
    if (o->pil && o->realtime) {
        fprintf(stderr, "lindy-ctl: --pil runs in lockstep only (the emulated target does not keep real time)\n");
        return 1;
    }
    return 0;
}

//---------------------------------------------------------------- set-up

/* The cycle's profiling clock (lindy_cycle_model_t timer). */
static double cycle_timer(void *user)
{
    (void)user;
    return lindy_ctl_now_us();
}

static int setup(app_t *a)
{
    static char text[LINDY_CFG_FILE_MAX + 2];
    char err[1024], name[1024];
    lindy_ctl_config_defaults(&a->cfg);
    if (lindy_cfg_read_with_sets(a->o.scenario, a->o.sets, a->o.nsets, text, name, sizeof name, err, sizeof err) ||
        lindy_ctl_config_load_string(&a->cfg, text, name, err, sizeof err) ||
        (a->o.calibration && lindy_ctl_config_load_camera(&a->cfg, a->o.calibration, err, sizeof err)) ||
        lindy_ctl_config_check(&a->cfg, err, sizeof err)) {
        fprintf(stderr, "lindy-ctl: %s\n", err);
        return 1;
    }
    a->p = lindy_params_find(a->cfg.robot);
    /* the four-axis robots' cycle drives four motors; a free rotation's (cycle_se3.h) one per leg */
    if (!a->p || (!a->p->free_rotation && a->p->nleg != LINDY_CTL_NQ) || a->p->nleg > LINDY_NQ_MAX) {
        if (a->p)
            fprintf(stderr, "lindy-ctl: robot '%s' is not supported: its %d motors are not the %d its cycle drives\n",
                    a->cfg.robot, a->p->nleg, LINDY_CTL_NQ);
        else
            fprintf(stderr, "lindy-ctl: robot '%s' is not supported\n", a->cfg.robot);
        return 1;
    }
    if (a->o.pil && a->p->free_rotation) {
        fprintf(stderr, "lindy-ctl: %s: robot '%s' turns freely, and the PIL target is built without the free rotation "
                        "(LINDY_WITH_FREE_ROTATION=0, the port's capacities); run it without --pil\n", a->o.scenario, a->cfg.robot);
        return 1;
    }
    if (a->o.params) {
        if (lindy_ctl_model_init(&a->model, a->p, a->o.params, err, sizeof err)) {
            fprintf(stderr, "lindy-ctl: --params: %s\n", err);
            return 1;
        }
    } else if (lindy_model_init(&a->model, a->p, NULL) != LINDY_OK) return lindy_ctl_fail(a, "model", "parameter set rejected"), 2;
    /* The controller sees through the camera it believes in: the calibration's, or the nominal one. */
    if (lindy_camera_init(&a->cam, a->cfg.have_camera ? &a->cfg.camera : &a->p->camera) != LINDY_OK) {
        fprintf(stderr, "lindy-ctl: %s: camera model rejected\n", a->cfg.have_camera ? a->o.calibration : "parameter set");
        return 1;
    }
    const char *why = NULL;
    lindy_cycle_model_t *cm = &a->cm;
    cm->model = &a->model;
    cm->cam = &a->cam;
    if (a->p->free_rotation) {
        const double home[3] = { a->p->home[0], a->p->home[1], a->p->home[2] };
        if (lindy_traj_se3_from_spec(&a->traj_se3, &a->cfg.traj, home, &why) != 0)
            return fprintf(stderr, "lindy-ctl: %s: [trajectory]: %s\n", a->o.scenario, why), 1;
        cm->traj_se3 = &a->traj_se3;
        cm->ctc_se3.omega_radps = (lindy_real_t)a->cfg.omega_radps;
        cm->ctc_se3.zeta = (lindy_real_t)a->cfg.zeta;
        cm->ctc_se3.torque_scale = (lindy_real_t)a->cfg.torque_frac;
        /* one full Gauss-Newton step per exposure, damped at 1e-6 of the largest column: the loop
         * of tests/sim/test_gough_closed_loop.c */
        cm->vvs_se3.gain = 1;
        cm->vvs_se3.damping = (lindy_real_t)1e-6;
    } else {
        if (lindy_traj_init(&a->traj, &a->cfg.traj, a->p->home, &why) != LINDY_OK)
            return fprintf(stderr, "lindy-ctl: %s: [trajectory]: %s\n", a->o.scenario, why ? why : "cannot be planned"), 1;
        cm->traj = &a->traj;
    }
    lindy_conf_observer_to_cycle(&a->cfg.ob, a->p, cm);
    lindy_ctc_defaults(&cm->ctc);
    cm->ctc.space = (lindy_ctc_space_t)a->cfg.space;
    cm->es_edges = a->cfg.es_edges ? LINDY_CYCLE_ES_ESTIMATE : LINDY_CYCLE_ES_MEASURED;
    cm->ee_window = a->cfg.ee_window;
    cm->ctc.omega_radps = (lindy_real_t)a->cfg.omega_radps;
    cm->ctc.zeta = (lindy_real_t)a->cfg.zeta;
    cm->ctc.torque_scale = (lindy_real_t)a->cfg.torque_frac;
    lindy_sm_opts_t *so = &cm->sm;
    lindy_sm_defaults(so);
    for (int i = 0; i < LINDY_NQ_MAX; i++) so->torque_limit_nm[i] = 0; /* the law's limits (lindy_cycle_init) */
    for (int i = 0; i < 4; i++) {
        so->work_min[i] = a->p->work_min[i];
        so->work_max[i] = a->p->work_max[i];
    }
    so->track_err_max_m = (lindy_real_t)a->cfg.track_err_max_m;
    so->track_err_max_rad = (lindy_real_t)a->cfg.track_err_max_rad;
    so->degraded_max_s = (lindy_real_t)a->cfg.degraded_max_s;
    so->period_s = (lindy_real_t)(1e-6 * LINDY_PERIOD_US);
    so->lateness_allow_s = (lindy_real_t)a->cfg.lateness_allow_s;
    so->lateness_budget_s = (lindy_real_t)a->cfg.lateness_budget_s;
    /* a set-point held as long as the drives' RPDO event timer (0x1400:05, written at boot) has
     * stopped them */
    so->setpoint_age_max_s = (lindy_real_t)(1e-3 * LINDY_CTL_RPDO_TIMEOUT_MS);
    cm->period_us = LINDY_PERIOD_US;
    cm->lead_us = (int64_t)llround(lindy_ctl_lead_s(&a->cfg) * 1e6);
    cm->duration_us = (int64_t)llround(a->cfg.duration_s * 1e6);
    cm->settle_s = (lindy_real_t)a->cfg.settle_s;
    cm->hold_s = (lindy_real_t)a->cfg.hold_s;
    cm->approach_min_s = (lindy_real_t)LINDY_CTL_APPROACH_MIN_S;
    cm->approach_accel = (lindy_real_t)LINDY_CTL_APPROACH_ACCEL;
    lindy_cycle_pest_defaults(&cm->pest);
    cm->pest.on = a->cfg.payload_est != 0;
    cm->pest.use = a->cfg.payload_est == 1;
    cm->pest.est.lambda = (lindy_real_t)a->cfg.payload_lambda;
    cm->pest.est.sigma_nm = (lindy_real_t)a->cfg.payload_sigma_nm;
    cm->pest.est.p0 = (lindy_real_t)a->cfg.payload_p0;
    cm->pest.est.p0_izz = (lindy_real_t)a->cfg.payload_p0_izz;
    cm->pest.est.p_max = 2 * cm->pest.est.p0;
    cm->pest.est.gate_k = (lindy_real_t)a->cfg.payload_gate_k;
    cm->pest.est.reset_after = (int)a->cfg.payload_reset_after;
    cm->pest.delay_periods = (lindy_real_t)a->cfg.payload_delay;
    cm->pest.instrument = a->cfg.payload_instrument;
    cm->pest.use_izz = a->cfg.payload_izz;
    cm->pest.qd_min = (lindy_real_t)a->cfg.payload_qd_min;
    cm->timer = cycle_timer;
    if (lindy_cycle_init(cm, &a->cy) != LINDY_OK) return lindy_ctl_fail(a, "cycle", "options rejected"), 2;
    if (a->o.pil && cm->acquisition != LINDY_CYCLE_SEQUENTIAL) {
        fprintf(stderr, "lindy-ctl: %s: [observer] acquisition = simultaneous: the PIL wire carries one frame a cycle "
                        "(tools/pil/pil_wire.h); run --pil with acquisition = sequential\n", a->o.scenario);
        return 1;
    }
    if (a->o.pil && cm->pest.on) {
        fprintf(stderr, "lindy-ctl: %s: [controller] payload_est: the PIL target is built without the payload "
                        "estimate (LINDY_PAYLOAD_EST=0, the port's capacities); run --pil with payload_est = off\n", a->o.scenario);
        return 1;
    }
    if (a->o.pil && lindy_pil_open(&a->pil, a->o.pil, a->o.out, a->p, cm, &a->cfg.traj, err, sizeof err))
        return lindy_ctl_fail(a, "pil", err), 2;
    if (lindy_ctl_drives_open(&a->drv, a->o.bus, a->p, err, sizeof err)) return lindy_ctl_fail(a, "drives", err), 2;
    if (lindy_lcm_open(&a->link, a->o.lcm_url, err, sizeof err) != LINDY_LCM_OK) return lindy_ctl_fail(a, "LCM", err), 2;
    if (lindy_ctl_vision_init(&a->vis, &a->link, a->cam.p.width_px, a->cam.p.height_px, a->cfg.ob.exposure_us,
                              FRAME_TIMEOUT_US))
        return lindy_ctl_fail(a, "camera", a->vis.err), 2;
    /* In lockstep the plant's ground truth is only its mark that it has answered a SYNC: it
     * publishes period k's truth after the TPDOs of SYNC k (its content is not read). The rig's
     * signals (the end-effector sensor, the fault-injection line) come before it. Both are
     * checked before use (tools/ctl/ctl_rx.c). */
    if (lindy_ctl_rx_subscribe(a)) return 2;
    a->vis.stop = a->stop;
    lindy_ctl_events_init(&a->ev, LINDY_PERIOD_US);
    if (a->o.realtime) lindy_clock_rt_setup(&a->clk, 80, a->o.cpu, a->rt_msg, sizeof a->rt_msg);
    else snprintf(a->rt_msg, sizeof a->rt_msg, "lockstep: the plant's time, 2 ms per SYNC");
    if (!a->o.quiet) fprintf(stderr, "lindy-ctl: %s; bus %s; %s\n", a->cfg.name[0] ? a->cfg.name : a->o.scenario,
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
    const double t0 = lindy_ctl_now_us();
    lindy_co_master_t *m = &a->drv.m;
    if (lindy_co_master_start(m, 0) != 0) return lindy_ctl_fail(a, "drives", "master start refused");
    int64_t t = 0;
    while (m->phase == LINDY_CO_PHASE_RESET || m->phase == LINDY_CO_PHASE_CONFIG || m->phase == LINDY_CO_PHASE_IDLE) {
        if (g_stop) return lindy_ctl_fail(a, "boot", "interrupted by a signal");
        if (lindy_ctl_now_us() - t0 > BOOT_WALL_S * 1e6) return lindy_ctl_fail(a, "boot", "no progress within 30 s of wall time");
        t += BOOT_STEP_US;
        lindy_co_master_process(m, t);
        lindy_ctl_drives_flush(&a->drv);
        lindy_ctl_drives_receive(&a->drv, t, 0, 5);
        lindy_co_master_process(m, t);
        lindy_ctl_drives_flush(&a->drv);
    }
    int node = 0;
    if (m->phase == LINDY_CO_PHASE_FAILED || lindy_ctl_drive_events(a, t, &node)) {
        lindy_sm_raise(&a->cy.sm, LINDY_CAUSE_BOOT, node, 0);
        return lindy_ctl_fail(a, "boot", a->nfaults ? a->faults[0].cause : lindy_co_phase_name(m->phase));
    }
    a->t_nmt_us = t;
    lindy_cycle_booted(&a->cy, 0);
    if (!a->o.quiet) fprintf(stderr, "lindy-ctl: drives configured in %.0f ms of wall time, enabling\n", 1e-3 * (lindy_ctl_now_us() - t0));
    return 0;
}

//---------------------------------------------------------------- report and main

/* A JSON string: the text between quotes, with quotes, backslashes and control characters escaped. */
static void json_str(FILE *f, const char *text)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p < 0x20) fprintf(f, "\\u%04x", *p);
        else fputc(*p, f);
    }
    fputc('"', f);
}

/* A JSON number, or null when it is not finite (JSON has no NaN). */
static void json_num(FILE *f, const char *fmt, double v)
{
    if (isfinite(v)) fprintf(f, fmt, v);
    else fputs("null", f);
}

static void report_faults(const app_t *a, FILE *f)
{
    fputc('[', f);
    for (int i = 0; i < a->nfaults; i++) {
        const fault_rec_t *r = &a->faults[i];
        double react = r->reaction_ms;
        if (i == 0 && a->cy.sm.fault.reaction_us >= 0) react = 1e-3 * (double)a->cy.sm.fault.reaction_us;
        fputs(i ? ", {\"kind\": " : "{\"kind\": ", f);
        json_str(f, r->kind);
        fputs(", \"t_s\": ", f);
        json_num(f, "%.4f", r->t_s);
        fprintf(f, ", \"cycle\": %ld, \"cause\": ", r->cycle);
        json_str(f, r->cause);
        fputs(", \"reaction_ms\": ", f);
        json_num(f, "%.3f", react);
        fputc('}', f);
    }
    fputc(']', f);
}

/* ctl.json's payload_est: the final estimate, the estimator's counters, when the mass last
 * left the band of 10 % (at least 20 g) about its final value (settled_s: from then on it
 * stays in it) and when the estimator last detected a change; and the mass every 10 ms. */
static void report_payload(const app_t *a, FILE *f)
{
    const lindy_pest_t *e = &a->cy.pest.est;
    fprintf(f, "   \"payload_est\": {\"on\": %s", a->cm.pest.on ? "true" : "false");
    if (!a->cm.pest.on) {
        fputs("},\n", f);
        return;
    }
    const double m = (double)e->theta[0], band = fmax(0.1 * fabs(m), 0.02);
    double settled = a->pest_n > 0 ? (double)a->pest_t[0] : -1;
    for (long i = 0; i < a->pest_n; i++)
        if (fabs((double)a->pest_mass[i] - m) > band) settled = i + 1 < a->pest_n ? (double)a->pest_t[i + 1] : -1;
    fprintf(f, ", \"mass_kg\": %.6f, \"izz_kgm2\": %.6g, \"settled_s\": %.4f, \"updates\": %ld, \"rows_taken\": %ld, "
               "\"rows_gated\": %ld, \"rejected\": %ld, \"resets\": %ld, \"skipped\": %ld, \"slow\": %ld, \"fkm_errors\": %ld, \"trace\": [",
            m, (double)e->theta[1], settled, e->updates, e->rows_taken, e->rows_gated, e->rejected, e->resets,
            a->cy.pest.skipped, a->cy.pest.slow, a->cy.pest.fkm_errors);
    for (long i = 0; i < a->pest_n; i += 5)
        fprintf(f, "%s[%.3f, %.4f]", i ? ", " : "", (double)a->pest_t[i], (double)a->pest_mass[i]);
    fputs("]},\n", f);
}

/* DIR/ctl.json: the controller's own record, the one lindy-run's verdict is taken from. */
static int write_report(const app_t *a)
{
    if (!a->o.out) return 0;
    char path[1024];
    if (snprintf(path, sizeof path, "%s/ctl.json", a->o.out) >= (int)sizeof path)
        return fprintf(stderr, "lindy-ctl: --out '%s': too long\n", a->o.out), -1;
    FILE *f = fopen(path, "w");
    if (!f) return fprintf(stderr, "lindy-ctl: cannot write %s: %s\n", path, strerror(errno)), -1;
    fputs("{\"final_state\": ", f);
    json_str(f, lindy_sm_state_name(a->cy.sm.state));
    fputs(", \"scenario\": ", f);
    json_str(f, a->cfg.name);
    fputs(", \"space\": ", f);
    json_str(f, lindy_space_name(a->cfg.space));
    fputs(", \"bus\": ", f);
    json_str(f, lindy_can_name(a->drv.can));
    fprintf(f, ", \"cycles\": %ld, \"run_cycles\": %ld, \"edges_measured\": %ld, \"edge_legs_measured\": %ld, "
               "\"gated\": %ld, \"regrabs\": %ld, \"interrupted\": %s, \"faults\": ", a->cy.k, a->run_cycles,
            a->edges_measured, a->edge_legs_measured, a->cy.gated, a->cy.regrabs,
            g_stop ? "true" : "false");
    report_faults(a, f);
    fputs(",\n   \"events\": ", f);
    lindy_ctl_events_json(&a->ev, f);
    fprintf(f, ", \"events_dropped\": %ld,\n   \"rejected\": ", a->ev.dropped);
    lindy_ctl_rx_rejected_json(a, f);
    const lindy_co_master_stats_t *s = &a->drv.m.stat;
    fprintf(f, ",\n   \"drives\": {\"stale_cycles\": %ld, \"rx_frames\": %u, \"rx_malformed\": %u, \"rx_rejected\": %u, "
               "\"tx_failed\": %ld, \"events\": %u},\n", a->stale_cycles, s->rx_frames, s->rx_malformed, s->rx_rejected,
            a->drv.tx_failed, s->events);
    const lindy_roicam_stats_t *c = &a->vis.drv.stats;
    fprintf(f, "   \"camera\": {\"requests\": %ld, \"frames\": %ld, \"unplaced\": %ld, \"losses\": %ld, \"timeouts\": %ld, "
               "\"malformed\": %ld, \"stale\": %ld, \"duplicate\": %ld, \"unknown\": %ld, \"mismatch\": %ld, "
               "\"camera_errors\": %ld, \"busy\": %ld},\n", a->vis.requests, a->cy.frames, a->cy.unplaced, a->cy.losses,
            c->timeouts, c->malformed, c->stale, c->duplicate, c->unknown, c->mismatch, c->camera_error, a->vis.busy);
    const long rig_refused = lindy_ctl_rx_refused(a, LINDY_CTL_RX_RIG);
    fprintf(f, "   \"rig\": {\"received\": %ld, \"rejected\": %ld},\n", (long)a->rig_sub.stats.received + rig_refused,
            rig_refused);
    fprintf(f, "   \"lateness\": {\"late_cycles_torque\": %ld, \"late_cycles_idle\": %ld, \"late_gap_ms\": ", a->late_torque,
            a->late_idle);
    json_num(f, "%.3f", 1e3 * (double)a->cy.sm.o.late_gap_s);
    fprintf(f, ", \"sync_gap_max_ms\": %.3f, \"setpoint_age_max_ms\": %.3f, \"setpoint_age_limit_ms\": ",
            1e-3 * (double)a->cy.sm.sync_gap_max_us, 1e-3 * (double)a->cy.sm.setpoint_age_max_us);
    json_num(f, "%.3f", 1e3 * (double)a->cy.sm.o.setpoint_age_max_s);
    fprintf(f, ", \"lateness_bucket_max_ms\": %.3f, \"lateness_budget_ms\": ", 1e-3 * (double)a->cy.sm.late_level_max_us);
    json_num(f, "%.3f", 1e3 * (double)a->cy.sm.o.lateness_budget_s);
    fprintf(f, ", \"skipped_periods\": %ld, \"answer_us_max\": ", a->clk.skipped);
    json_num(f, "%.1f", a->answer_us_max);
    fprintf(f, ", \"stale_events_init\": %ld},\n", a->stale_idle);
    if (a->pil.active) fputs("   ", f), lindy_pil_json(&a->pil, f), fputs(",\n", f);
    report_payload(a, f);
#if LINDY_WITH_FREE_ROTATION
    if (a->p->free_rotation)
        fprintf(f, "   \"se3_observer\": {\"vvs_steps\": %ld, \"vvs_refused\": %ld, \"twist_errors\": %ld},\n",
                a->cy.se3.vvs_steps, a->cy.se3.vvs_errors, a->cy.se3.twist_errors);
#endif
    fprintf(f, "   \"errors\": {\"ctc\": %ld, \"observer\": %ld}, \"deadline_misses\": %ld, \"clock\": ", a->ctc_errors,
            a->obs_errors, a->deadline_misses);
    json_str(f, a->rt_msg);
    fputs("}\n", f);
    return fclose(f) ? fprintf(stderr, "lindy-ctl: cannot write %s\n", path), -1 : 0;
}

/* SIGINT or SIGTERM: the robot is stopped as for any other cause, then the drives disabled
 * (the run loop's shutdown), so that the process ends with torque off. */
static void operator_stop(app_t *a)
{
    char cause[96];
    snprintf(cause, sizeof cause, "stopped by signal %d (%s)", (int)g_sig, g_sig == SIGINT ? "SIGINT" : "SIGTERM");
    const int64_t t = lindy_ctl_sim_us(a->cy.k);
    if (a->cy.sm.state != LINDY_SM_SAFE && a->cy.sm.state != LINDY_SM_FAULT) lindy_sm_raise(&a->cy.sm, LINDY_CAUSE_OPERATOR, 0, t);
    lindy_ctl_record_fault(a, "operator", cause, t);
}

static int run(app_t *a)
{
    if (boot(a)) return -1;
    if (a->o.realtime) lindy_clock_start(&a->clk, (int64_t)LINDY_PERIOD_US * 1000);
    long safe_cycles = 0, shutdown_cycles = 0;
    const double traj_s = a->p->free_rotation ? a->traj_se3.duration_s : (double)lindy_traj_duration(&a->traj);
    const double plan_s = lindy_ctl_plan_max_s(a->cfg.duration_s, a->cfg.settle_s, a->cfg.hold_s, traj_s, a->p);
    const long max_cycles = (long)((plan_s + 10.0) / LINDY_PERIOD_S);
    long stop_cycles = 0;
    while (g_stop < 2 && a->cy.k < max_cycles) {
        if (a->cy.k == ALLOC_MARK_CYCLE && lindy_alloc_mark) lindy_alloc_mark(1, 0);
        if (g_stop && stop_cycles++ == 0) operator_stop(a);
        if (g_stop && stop_cycles > SIGNAL_STOP_CYCLES) break;
        if (lindy_ctl_cycle(a)) return -1;
        if (a->plant_gone) break; /* nobody answers a shutdown */
        const lindy_sm_state_t s = a->cy.sm.state;
        if (s == LINDY_SM_SAFE || s == LINDY_SM_FAULT) safe_cycles++;
        const int done = lindy_cycle_done(&a->cy, lindy_ctl_sim_us(a->cy.k)) || safe_cycles > 25;
        if (done && !a->shutdown_sent) {
            lindy_co_master_shutdown(&a->drv.m, a->t_nmt_us + lindy_ctl_sim_us(a->cy.k), LINDY_CO_SHUTDOWN_QUICK_STOP);
            a->shutdown_sent = 1;
        }
        if (a->shutdown_sent && (lindy_co_master_shutdown_done(&a->drv.m) || ++shutdown_cycles > 500)) break;
        if (a->cy.sm.state == LINDY_SM_INIT && a->cy.k > LINDY_CTL_INIT_MAX_CYCLES) {
            lindy_sm_raise(&a->cy.sm, LINDY_CAUSE_BOOT, 0, lindy_ctl_sim_us(a->cy.k));
            lindy_ctl_record_fault(a, "boot", "drives not enabled, or no state estimate, within 5 s", lindy_ctl_sim_us(a->cy.k));
        }
    }
    if (a->cy.k > ALLOC_MARK_CYCLE && lindy_alloc_mark) lindy_alloc_mark(0, a->cy.k - ALLOC_MARK_CYCLE);
    lindy_ctl_drives_flush(&a->drv);
    return 0;
}

int main(int argc, char **argv)
{
    static app_t a;
    if (parse_args(argc, argv, &a.o)) return 1;
    a.stop = &g_stop;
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
    lindy_pil_finish(&a.pil);
    write_report(&a);
    if (!a.o.quiet)
        fprintf(stderr, "lindy-ctl: %ld cycles, final state %s%s%s\n", a.cy.k, lindy_sm_state_name(a.cy.sm.state),
                a.cy.sm.fault.cause ? ", fault " : "", a.cy.sm.fault.cause ? lindy_sm_cause_name(a.cy.sm.fault.cause) : "");
    lindy_ctl_drives_close(&a.drv);
    lindy_lcm_close(&a.link);
    if (g_stop) fprintf(stderr, "lindy-ctl: interrupted by signal %d\n", (int)g_sig);
    if (failed || a.cy.sm.state == LINDY_SM_FAULT || g_stop || a.plant_gone) return 2;
    return 0;
}
