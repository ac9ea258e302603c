/* lindy-run's command line (run_options.h). */
#define _GNU_SOURCE
#include "run_options.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "can.h"
#include "cli.h"
#include "conf/conf_camera.h"
#include "lcm_link.h"
#include "../pil/pil_host.h"

static void usage(FILE *f)
{
    fprintf(f, "Usage: lindy-run SCENARIO.ini [--lockstep|--realtime] [--bus SPEC] [--lcm-url URL]\n"
               "                 [--out DIR] [--seed N] [--quiet] [--no-plots] [--pil TARGET] [--restart-ctl]\n"
               "                 [--calibration FILE] [--video] [--can-to-lcm] [--params FILE] [--set SECTION.KEY=VALUE]...\n"
               "Runs lindy-plant and lindy-ctl on the scenario and writes DIR/metrics.json, DIR/run.lcmlog (with\n"
               "every CAN frame), DIR/can.log (candump -L), DIR/run.mcap (Foxglove; not with --no-plots),\n"
               "DIR/run.csv and plots (default DIR: out/<scenario name>).\n"
               "  --bus SPEC      auto (default: vcan0, else a loopback group of this run's own) | socketcan:IF\n"
               "                  | loopback (a group of this run's own) | loopback:GROUP:PORT\n"
               "  --lcm-url URL   udpm://GROUP:PORT[?OPTIONS] (default: a group of this run's own)\n"
               "  --set SECTION.KEY=VALUE  a key of SCENARIO changed (or added) before it is read; repeatable;\n"
               "                  both processes then read DIR/scenario.ini\n"
               "  --pil TARGET    lockstep: the cycle on the emulated target (cortex-m7)\n"
               "  --restart-ctl   start lindy-ctl again (once) when it crashes while the plant runs\n"
               "  --calibration FILE  the camera lindy-ctl is given (a [camera] file, hal/conf/conf_camera.h,\n"
               "                  e.g. lindy-calibrate's) in place of the scenario's [noise] calib_* keys\n"
               "  --video         after the run, DIR/camera.mp4: the camera's whole view with each frame's ROI\n"
               "                  windows, contours and the controller's state (lindy-video; needs ffmpeg)\n"
               "  --can-to-lcm    publish every CAN frame of the run on its LCM URL too (LINDY_CAN_FRAME, for lcm-spy)\n"
               "  --params FILE   the dynamic parameters of lindy-ctl's IDM (hal/conf/conf_params.h, e.g. lindy-identify's)\n"
               "  --help, --version\n"
               "Exit status: 0 completed, 1 bad usage or scenario, 2 the run failed (the reason is printed),\n"
               "3 --video without ffmpeg (before the run) or the video could not be made.\n");
}

/* The longest --bus and --lcm-url: they are copied into the runner and into both processes' argv. */
#define SPEC_MAX 127

/* --bus: a loopback group given by GROUP:PORT is opened and closed here, as both processes will
 * open it, so that a spec hal/can.h refuses is refused before anything starts; a failure of the
 * host (no multicast on lo) is left to the processes to report, as on the other buses. */
static int check_bus(const char *bus)
{
    if (!strcmp(bus, "auto") || !strcmp(bus, "loopback") || !strncmp(bus, "socketcan:", 10)) return 0;
    if (strncmp(bus, "loopback:", 9)) {
        fprintf(stderr, "lindy-run: --bus '%s': expected auto, socketcan:IF, loopback or loopback:GROUP:PORT\n", bus);
        return 1;
    }
    if (strlen(bus) > SPEC_MAX) {
        fprintf(stderr, "lindy-run: --bus: longer than %d characters\n", SPEC_MAX);
        return 1;
    }
    lindy_can_t *probe = NULL;
    char info[256];
    const int rc = lindy_can_open(&probe, bus, info, sizeof info);
    lindy_can_close(probe);
    if (rc == LINDY_CAN_ESPEC) {
        fprintf(stderr, "lindy-run: --bus '%s': %s\n", bus, info);
        return 1;
    }
    return 0;
}

/* --lcm-url: lindy-run records on the URL it hands to both processes, so it must be one that
 * reaches across processes (udpm://); it is opened and closed here, as lindy-ctl and
 * lindy-plant will open it, so that a URL they would refuse is refused before anything starts. */
static int check_lcm_url(const char *url)
{
    if (strncmp(url, "udpm://", 7)) {
        fprintf(stderr, "lindy-run: --lcm-url '%s': expected udpm://GROUP:PORT[?OPTIONS] (lindy-run and both "
                        "processes join it)\n", url);
        return 1;
    }
    if (strlen(url) > SPEC_MAX) {
        fprintf(stderr, "lindy-run: --lcm-url: longer than %d characters\n", SPEC_MAX);
        return 1;
    }
    static lindy_lcm_link_t probe;
    char err[512];
    if (lindy_lcm_open(&probe, url, err, sizeof err) != LINDY_LCM_OK) {
        fprintf(stderr, "lindy-run: --lcm-url '%s': %s\n", url, err);
        return 1;
    }
    lindy_lcm_close(&probe);
    return 0;
}

int lindy_run_parse_args(int argc, char **argv, lindy_run_options_t *o)
{
    static const struct option longopts[] = {
        { "lockstep", no_argument, 0, 'L' }, { "realtime", no_argument, 0, 'R' }, { "bus", required_argument, 0, 'b' },
        { "out", required_argument, 0, 'o' }, { "seed", required_argument, 0, 's' }, { "quiet", no_argument, 0, 'q' },
        { "no-plots", no_argument, 0, 'P' }, { "help", no_argument, 0, 'h' }, { "pil", required_argument, 0, 'p' },
        { "restart-ctl", no_argument, 0, 'r' }, { "lcm-url", required_argument, 0, 'u' },
        { "version", no_argument, 0, 'V' }, { "calibration", required_argument, 0, 'c' },
        { "params", required_argument, 0, 'A' },
        { "video", no_argument, 0, 'v' }, { "set", required_argument, 0, 'S' }, { "can-to-lcm", no_argument, 0, 'C' },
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
        case 'r': o->restart_ctl = 1; break;
        case 'u': o->lcm_url = optarg; break;
        case 'c': o->calibration = optarg; break;
        case 'A': o->params = optarg; break;
        case 'v': o->video = 1; break;
        case 'S':
            if (o->nsets == LINDY_CFG_SET_MAX) { fprintf(stderr, "lindy-run: more than %d --set options\n", LINDY_CFG_SET_MAX); return 1; }
            o->sets[o->nsets++] = optarg;
            break;
        case 'C': o->can_to_lcm = 1; break;
        case 'h': usage(stdout); exit(0);
        case 'V': lindy_cli_print_version("lindy-run"); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) { usage(stderr); return 1; }
    o->scenario = argv[optind];
    if (check_bus(o->bus) || (o->lcm_url && check_lcm_url(o->lcm_url))) return 1;
    if (o->out && (strlen(o->out) > LINDY_RUN_OUT_MAX || !o->out[0])) {
        fprintf(stderr, "lindy-run: --out: %s (at most %d characters)\n", o->out[0] ? "too long" : "empty", LINDY_RUN_OUT_MAX);
        return 1;
    }
    if (o->calibration) {
        /* read here, so that a missing or malformed file is bad usage before anything starts */
        lindy_camera_params_t cam;
        char err[512];
        if (lindy_conf_camera_load(&cam, o->calibration, err, sizeof err)) {
            fprintf(stderr, "lindy-run: --calibration: %s\n", err);
            return 1;
        }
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

