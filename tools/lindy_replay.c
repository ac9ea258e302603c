/* lindy-replay: the observer of a recorded run, estimated again off line
 * (thesis 4.1.6).
 *
 *   lindy-replay RUNDIR --out DIR [--set observer.KEY=VALUE]...
 *
 * RUNDIR is a lindy-run output directory: its run.lcmlog (the ground truth,
 * the controller's telemetry, the ROI requests and frames), its metrics.json
 * (which names the scenario file, read again: it must still be there) and
 * its camera.ini (the camera the controller believed in). The controller's
 * cycle is stepped again on the recorded frames in cycle order with the
 * stages that estimate: the edge fit against the ROI prediction, the
 * observer, the ROI prediction (core/cycle/cycle.h lindy_cycle_vision,
 * lindy_cycle_roi_prediction: the cycle's own). What those
 * stages took from the rest of the cycle comes from the telemetry as
 * recorded: the encoders the cycle used (q, a stale one already carried
 * forward), the drives' rates, which frame the cycle took and the cycle its
 * request was for, the stale mask, whether every drive had been heard, the
 * degraded flag, and the law's pose acceleration, which is the observer's
 * prior and the ROI prediction's; the law itself is not run again, so the
 * motion is the recorded one whatever the observer estimates (an open-loop
 * replay). On an unchanged build and settings the estimate is the live one
 * bit for bit; DIR/metrics.json says whether it was ("replay") and holds the
 * observer block of lindy-run's metrics.json for the replayed estimate
 * ("observer") and for the live one ("live_observer"), against the recorded
 * ground truth. With --set the observer's options differ ([observer] keys:
 * hal/conf/conf_observer.h), the same images are fitted and estimated anew.
 * The set-up and the replayed stages are tools/replay/replay_cycle.h, which
 * lindy-video steps too.
 * Exit 0; 1 on a bad argument or a missing or unsound run directory (the
 * reason on stderr: a log event refused, a cycle's telemetry or a frame a
 * cycle took missing); 2 when the output cannot be written.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cli.h"
#include "replay/replay_cycle.h"
#include "run/run_json.h"
#include "run/run_metrics.h"
#include "wire_pose.h"

#define SETS_MAX 64

typedef struct {
    lindy_replay_run_t run;
    /* results */
    lindy_ctl_telemetry_t *est;   /**< the telemetry with the replayed pose_est and vel_est */
    long compared, differing, fit_mismatch, window_mismatch, windows, obs_errors, fitted;
    double max_diff, max_vel_diff;
} replay_t;

static void usage(FILE *f)
{
    fprintf(f, "usage: lindy-replay RUNDIR --out DIR [--set observer.KEY=VALUE]...\n"
               "  re-runs the edge fit and the observer of lindy-ctl's cycle on RUNDIR/run.lcmlog\n"
               "  (a lindy-run output directory) and writes DIR/metrics.json. [observer] keys:\n"
               "  hal/conf/conf_observer.h\n"
               "  --help, --version\n"
               "Exit status: 0 replayed, 1 bad argument or a missing or unsound run directory (the reason\n"
               "on stderr), 2 the output cannot be written.\n");
}

static int make_dir(const char *d)
{
    struct stat st;
    if (stat(d, &st) == 0) return S_ISDIR(st.st_mode) ? 0 : -1;
    return mkdir(d, 0777);
}

/* Largest difference between two of the wire's poses (or velocities). */
static double absdiff(const double *a, const double *b)
{
    double d = 0;
    for (int i = 0; i < LINDY_WIRE_POSE_DIM; i++) d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* Cycle k again, from its telemetry and the frames it took; *next_req walks the recorded requests. 0, or 1 printed
 * (a frame the cycle took is not in the log: the run directory cannot be replayed). */
static int replay_cycle(replay_t *r, long k, long *next_req)
{
    const lindy_ctl_telemetry_t *t = &r->run.log.tel[k];
    lindy_cycle_t *c = &r->run.cy;
    lindy_cycle_in_t in;
    lindy_real_t q[LINDY_NQ_MAX];
    if (lindy_replay_inputs(&r->run, k, &in, q)) return 1;
    lindy_cycle_out_t out;
    lindy_replay_step(&r->run, k, &in, q, &out);
    if (out.obs_rc != LINDY_OK) r->obs_errors++;
    /* the estimate at the cycle instant, as lindy-ctl publishes it */
    lindy_ctl_telemetry_t *e = &r->est[k];
    *e = *t;
    if (c->started) {
        lindy_real_t x[4], xd[4];
        lindy_obs_predict(&c->obs, in.t_us, c->pose_acc, x, xd);
        double dx[4], dxd[4];
        for (int i = 0; i < 4; i++) {
            dx[i] = (double)x[i];
            dxd[i] = (double)xd[i];
        }
        lindy_wire_from_x4(dx, e->pose_est);
        lindy_wire_from_x4(dxd, e->vel_est);
        r->compared++;
        if (memcmp(e->pose_est, t->pose_est, sizeof e->pose_est) || memcmp(e->vel_est, t->vel_est, sizeof e->vel_est))
            r->differing++;
        r->max_diff = fmax(r->max_diff, absdiff(e->pose_est, t->pose_est));
        r->max_vel_diff = fmax(r->max_vel_diff, absdiff(e->vel_est, t->vel_est));
    }
    r->fitted += out.frame_fitted;
    if ((out.frame_fitted > 0) != (t->roi_leg >= 0) ||
        (out.frame_fitted && (out.frame_leg != t->roi_leg || out.frame_sides != t->roi_sides ||
                              out.frame_fitted != t->roi_frames || out.frame_lost != t->roi_lost ||
                              (float)out.frame_pred_err_px != t->roi_pred_err_px)))
        r->fit_mismatch++;
    /* the window asked for in this cycle against the one recorded (sent at the cycle's instant) */
    while (*next_req < r->run.log.nreq && r->run.log.req[*next_req].timestamp_us < in.t_us) (*next_req)++;
    for (int w = 0; w < out.roi_request && *next_req < r->run.log.nreq && r->run.log.req[*next_req].timestamp_us == in.t_us; w++) {
        const lindy_roi_request_t *q0 = &r->run.log.req[(*next_req)++];
        r->windows++;
        if (q0->x != out.roi[w].x || q0->y != out.roi[w].y || q0->w != out.roi[w].w || q0->h != out.roi[w].h)
            r->window_mismatch++;
    }
    return 0;
}

/* The observer block of lindy-run's metrics.json (tools/run/run_report.c), under name. */
static void observer_block(FILE *f, lindy_json_nonfinite_t *nf, const char *name, const lindy_run_metrics_t *m)
{
    char key[96];
    fprintf(f, "  \"%s\": {", name);
    static const char *k[6] = { "pos_rmse_m", "pos_hausdorff_m", "rot_rmse_rad", "rot_hausdorff_rad", "vel_rmse_mps", "angvel_rmse_radps" };
    const double v[6] = { m->obs_pos_rmse_m, m->obs_pos_hausdorff_m, m->obs_rot_rmse_rad, m->obs_rot_hausdorff_rad,
                          m->obs_vel_rmse_mps, m->obs_angvel_rmse_radps };
    for (int i = 0; i < 6; i++) {
        snprintf(key, sizeof key, "%s.%s", name, k[i]);
        fprintf(f, "%s\"%s\": ", i ? ", " : "", k[i]);
        lindy_json_number(f, nf, key, "%.6g", v[i]);
    }
    fprintf(f, ", \"samples\": %d},\n", m->obs_n);
}

/* The metrics of an estimate (tel with its pose_est, vel_est) against the recorded truth. */
static int metrics_of(replay_t *r, const lindy_ctl_telemetry_t *tel, lindy_run_metrics_t *m)
{
    lindy_run_joined_t *j = calloc((size_t)r->run.log.ntel, sizeof *j);
    if (!j) return -1;
    double qm = 0;
    const int off = lindy_run_join(tel, r->run.log.ntel, r->run.log.gt, r->run.log.ngt, j, &qm);
    lindy_run_metrics(j, r->run.log.ntel, &r->run.model, m);
    m->offset = off;
    m->q_match_rad = qm;
    free(j);
    return 0;
}

static int write_metrics(replay_t *r, const char *dir, const char *out, const char **sets, int nsets, double wall_s)
{
    static lindy_run_metrics_t mr, ml;
    if (metrics_of(r, r->est, &mr) || metrics_of(r, r->run.log.tel, &ml)) return -1;
    char path[1200];
    snprintf(path, sizeof path, "%s/metrics.json", out);
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "lindy-replay: cannot write %s: %s\n", path, strerror(errno)); return -1; }
    lindy_json_nonfinite_t nf;
    memset(&nf, 0, sizeof nf);
    fputs("{\n  \"tool\": \"lindy-replay\",\n  \"run_dir\": ", f);
    lindy_json_string(f, dir);
    fputs(",\n  \"scenario_file\": ", f);
    lindy_json_string(f, r->run.scenario);
    fputs(",\n  \"sets\": [", f);
    for (int i = 0; i < nsets; i++) {
        if (i) fputs(", ", f);
        lindy_json_string(f, sets[i]);
    }
    fputs("],\n", f);
    observer_block(f, &nf, "observer", &mr);
    observer_block(f, &nf, "live_observer", &ml);
    const int exact = r->compared > 0 && r->differing == 0 && r->fit_mismatch == 0 && r->window_mismatch == 0;
    fprintf(f, "  \"replay\": {\"cycles\": %ld, \"compared\": %ld, \"bit_exact\": %s, \"cycles_differing\": %ld, ",
            r->run.log.ntel, r->compared, exact ? "true" : "false", r->differing);
    lindy_json_field(f, &nf, 1, "replay.pose_est_max_abs_diff", "%.17g", r->max_diff);
    lindy_json_field(f, &nf, 0, "replay.vel_est_max_abs_diff", "%.17g", r->max_vel_diff);
    fprintf(f, ", \"frames_fitted\": %ld, \"fit_mismatches\": %ld, \"windows_compared\": %ld, \"window_mismatches\": %ld, "
               "\"observer_errors\": %ld, \"log_events\": %ld, \"roi_frames\": %ld, \"roi_requests\": %ld, ",
            r->fitted, r->fit_mismatch, r->windows, r->window_mismatch, r->obs_errors, r->run.log.events, r->run.log.nfrm, r->run.log.nreq);
    lindy_json_field(f, &nf, 1, "replay.wall_s", "%.3f", wall_s);
    fputs("},\n  \"nonfinite\": ", f);
    lindy_json_nonfinite_list(f, &nf);
    fputs("\n}\n", f);
    if (fclose(f)) { fprintf(stderr, "lindy-replay: cannot write %s\n", path); return -1; }
    printf("lindy-replay: %ld cycles, %ld compared: %s (max |pose_est - live| %.3g, %ld cycles differ; %ld frames fitted, "
           "%ld fit and %ld window mismatches)\n  observer pos RMSE %.4f mm (live %.4f mm), Hausdorff %.4f mm (live %.4f mm)\n"
           "  outputs: %s\n",
           r->run.log.ntel, r->compared, exact ? "bit-exact" : "differs", r->max_diff, r->differing, r->fitted, r->fit_mismatch,
           r->window_mismatch, 1e3 * mr.obs_pos_rmse_m, 1e3 * ml.obs_pos_rmse_m, 1e3 * mr.obs_pos_hausdorff_m,
           1e3 * ml.obs_pos_hausdorff_m, path);
    return 0;
}

static double mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    static replay_t run;
    replay_t *r = &run;
    const char *out = NULL, *sets[SETS_MAX];
    int nsets = 0;
    static const struct option lo[] = { { "out", required_argument, 0, 'o' }, { "set", required_argument, 0, 'S' },
                                        { "help", no_argument, 0, 'h' }, { "version", no_argument, 0, 'V' },
                                        { 0, 0, 0, 0 } };
    int ch;
    while ((ch = getopt_long(argc, argv, "o:S:h", lo, NULL)) != -1) {
        switch (ch) {
        case 'o': out = optarg; break;
        case 'S':
            if (nsets >= SETS_MAX) { fprintf(stderr, "lindy-replay: more than %d --set options\n", SETS_MAX); return 1; }
            sets[nsets++] = optarg;
            break;
        case 'h': usage(stdout); return 0;
        case 'V': lindy_cli_print_version("lindy-replay"); return 0;
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1 || !out) {
        usage(stderr);
        return 1;
    }
    const char *dir = argv[optind];
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "lindy-replay: %s: not a directory\n", dir);
        return 1;
    }
    if (lindy_replay_configure(&r->run, "lindy-replay", dir, sets, nsets)) return 1;
    const double w0 = mono_s();
    if (lindy_replay_load(&r->run, dir)) return 1;
    r->est = calloc((size_t)r->run.log.ntel, sizeof *r->est);
    if (!r->est) return 2;
    long next_req = 0;
    for (long k = 0; k < r->run.log.ntel; k++)
        if (replay_cycle(r, k, &next_req)) return 1;
    const double wall_s = mono_s() - w0;
    if (make_dir(out)) {
        fprintf(stderr, "lindy-replay: --out %s: cannot create the directory\n", out);
        return 1;
    }
    if (write_metrics(r, dir, out, sets, nsets, wall_s)) return 2;
    free(r->est);
    lindy_replay_log_free(&r->run.log);
    return 0;
}
