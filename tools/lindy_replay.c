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
#include "ctl/ctl_config.h"
#include "cycle/cycle.h"
#include "replay/replay_log.h"
#include "robot/robot_params.h"
#include "run/run_ctl_json.h"
#include "run/run_json.h"
#include "run/run_metrics.h"

#define SETS_MAX 64

typedef struct {
    lindy_ctl_config_t cfg;
    const lindy_robot_params_t *p;
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_traj_t traj;
    lindy_cycle_model_t cm;
    lindy_replay_log_t log;
    char scenario[1024];
    /* the replayed stages' state: the part of lindy_cycle_t they use */
    lindy_cycle_t cy;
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

/* The scenario and the camera of the run, with the --set options, and the model the controller built from them
 * (tools/lindy_ctl.c). 0, or 1 with the reason printed. */
static int configure(replay_t *r, const char *dir, const char **sets, int nsets)
{
    char path[1200], err[512];
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    const char *text = lindy_run_read_small(path);
    if (!text || !lindy_json_valid(text)) {
        fprintf(stderr, "lindy-replay: %s: missing or not JSON (not a lindy-run output directory?)\n", path);
        return 1;
    }
    char restarts[64];
    if (strcmp(lindy_run_json_value(text, "restarts", restarts, sizeof restarts, "[]"), "[]")) {
        /* the second controller's observer started afresh; its requests count from 1 again */
        fprintf(stderr, "lindy-replay: %s: the controller was restarted in this run: not replayable as one cycle sequence\n", path);
        return 1;
    }
    if (!lindy_run_json_value(text, "scenario_file", r->scenario, sizeof r->scenario, NULL) || !r->scenario[0]) {
        fprintf(stderr, "lindy-replay: %s: no scenario_file\n", path);
        return 1;
    }
    lindy_ctl_config_defaults(&r->cfg);
    if (lindy_ctl_config_load(&r->cfg, r->scenario, err, sizeof err)) {
        fprintf(stderr, "lindy-replay: the run's scenario (metrics.json scenario_file): %s\n", err);
        return 1;
    }
    for (int i = 0; i < nsets; i++) {
        const char *dot = strchr(sets[i], '.'), *eq = strchr(sets[i], '=');
        if (strncmp(sets[i], "observer.", 9) || !dot || !eq || eq < dot + 2) {
            fprintf(stderr, "lindy-replay: --set '%s': expected observer.KEY=VALUE (the replay changes the observer only)\n", sets[i]);
            return 1;
        }
        char ini[600];
        snprintf(ini, sizeof ini, "[observer]\n%.*s = %s\n", (int)(eq - dot - 1), dot + 1, eq + 1);
        if (lindy_ctl_config_load_string(&r->cfg, ini, "--set", err, sizeof err)) {
            fprintf(stderr, "lindy-replay: --set '%s': %s\n", sets[i], err);
            return 1;
        }
    }
    snprintf(path, sizeof path, "%s/camera.ini", dir);
    if (lindy_ctl_config_load_camera(&r->cfg, path, err, sizeof err)) {
        fprintf(stderr, "lindy-replay: the camera the controller believed in: %s\n", err);
        return 1;
    }
    if (lindy_ctl_config_check(&r->cfg, err, sizeof err)) {
        fprintf(stderr, "lindy-replay: %s\n", err);
        return 1;
    }
    r->p = lindy_params_find(r->cfg.robot);
    const char *why = NULL;
    if (!r->p || lindy_model_init(&r->model, r->p, NULL) != LINDY_OK || lindy_camera_init(&r->cam, &r->cfg.camera) != LINDY_OK ||
        lindy_traj_init(&r->traj, &r->cfg.traj, r->p->home, &why) != LINDY_OK) {
        fprintf(stderr, "lindy-replay: the robot, camera or trajectory of %s is refused%s%s\n", r->scenario, why ? ": " : "", why ? why : "");
        return 1;
    }
    /* the controller's cycle model as lindy-ctl builds it, for the stages replayed */
    lindy_cycle_model_t *cm = &r->cm;
    memset(cm, 0, sizeof *cm);
    cm->model = &r->model;
    cm->cam = &r->cam;
    cm->traj = &r->traj;
    lindy_conf_observer_to_cycle(&r->cfg.ob, r->p, cm);
    cm->period_us = LINDY_PERIOD_US;
    lindy_cycle_t *c = &r->cy;
    memset(c, 0, sizeof *c);
    lindy_real_t v[4], a[4];
    if (lindy_obs_init(&c->obs, cm->model, cm->cam, &cm->obs, &c->scratch) != LINDY_OK ||
        lindy_edge_check_opts(&cm->edge) != LINDY_OK || lindy_roipred_check_opts(&cm->roi, cm->cam) != LINDY_OK ||
        lindy_traj_eval(cm->traj, 0, c->start_pose, v, a) != LINDY_OK) {
        fprintf(stderr, "lindy-replay: the observer's options are refused\n");
        return 1;
    }
    for (int i = 0; i < LINDY_CYCLE_LEGS; i++) c->last_rod[i] = 1; /* as lindy_cycle_init(): the first visit takes rod 0 */
    for (int i = 0; i < LINDY_CYCLE_REQ_RING; i++) c->req[i].cycle = -1;
    return 0;
}

static double absdiff4(const double *a, const double *b)
{
    double d = 0;
    for (int i = 0; i < 4; i++) d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* The index of the request of seq in the log's requests (sent in seq order), -1 when none. */
static long request_index(const lindy_replay_log_t *l, int64_t seq)
{
    long lo = 0, hi = l->nreq - 1;
    while (lo <= hi) {
        const long mid = lo + (hi - lo) / 2;
        if (l->req[mid].seq == seq) return mid;
        if (l->req[mid].seq < seq) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

/* Cycle k again, from its telemetry and the frames it took; *next_req walks the recorded requests. 0, or 1 printed
 * (a frame the cycle took is not in the log: the run directory cannot be replayed). */
static int replay_cycle(replay_t *r, long k, long *next_req)
{
    const lindy_ctl_telemetry_t *t = &r->log.tel[k];
    lindy_cycle_t *c = &r->cy;
    const lindy_cycle_model_t *m = &r->cm;
    lindy_cycle_in_t in;
    memset(&in, 0, sizeof in);
    in.t_us = t->timestamp_us;
    lindy_real_t q[LINDY_NQ_MAX];
    for (int i = 0; i < LINDY_NQ_MAX; i++) {
        q[i] = (lindy_real_t)t->q[i];
        in.q[i] = q[i];
        in.qd[i] = (lindy_real_t)t->qd[i];
    }
    in.stale_mask = t->stale;
    in.all_seen = t->all_seen;
    if (t->roi_frame_seq > 0) {
        /* the cycle's frames: the first one taken, and the windows after it from the same request
         * (the requests of one cycle go out together, seqs in window order) */
        const long first_req = request_index(&r->log, t->roi_frame_seq);
        if (first_req < 0) {
            fprintf(stderr, "lindy-replay: cycle %ld took ROI frame seq %lld, whose request the log does not hold\n", k,
                    (long long)t->roi_frame_seq);
            return 1;
        }
        long w0 = first_req;
        while (w0 > 0 && r->log.req[w0 - 1].timestamp_us == r->log.req[first_req].timestamp_us) w0--;
        int nin = 0;
        for (long j = first_req; j < r->log.nreq && nin < LINDY_CYCLE_WINDOWS &&
                                 r->log.req[j].timestamp_us == r->log.req[first_req].timestamp_us; j++) {
            const lindy_run_frame_t *f = lindy_replay_log_frame(&r->log, r->log.req[j].seq);
            if (j == first_req && (!f || f->status != 0)) {
                fprintf(stderr, "lindy-replay: cycle %ld took ROI frame seq %lld, which the log %s\n", k,
                        (long long)t->roi_frame_seq, f ? "holds as an error frame" : "does not hold (lost in the run)");
                return 1;
            }
            if (!f || f->status != 0) continue; /* a window whose frame the cycle did not get */
            in.frame[nin].present = 1;
            in.frame[nin].cycle = (long)t->roi_frame_cycle;
            in.frame[nin].window = (int)(j - w0);
            in.frame[nin].pixels = r->log.pool + f->pix;
            in.frame[nin].x = f->x;
            in.frame[nin].y = f->y;
            in.frame[nin].w = f->w;
            in.frame[nin].h = f->h;
            in.frame[nin].exposure_start_us = f->exposure_start_us;
            in.frame[nin].exposure_end_us = f->exposure_end_us;
            nin++;
        }
    }
    /* the supervisor's flag as the observer saw it: the last cycle's, its step comes after */
    c->sm.degraded = k > 0 && r->log.tel[k - 1].degraded;
    /* the command acting over this update: the one two cycles back (cycle.c, stage 5) */
    for (int i = 0; i < 4; i++) c->pose_acc_acting[i] = k > 1 ? (lindy_real_t)r->log.tel[k - 2].pose_acc[i] : 0;
    lindy_cycle_out_t out;
    memset(&out, 0, sizeof out);
    lindy_cycle_vision(m, c, &in, q, &out);
    if (out.obs_rc != LINDY_OK) r->obs_errors++;
    c->stale_prev = in.stale_mask;
    for (int i = 0; i < 4; i++) c->pose_acc[i] = (lindy_real_t)t->pose_acc[i];
    lindy_cycle_roi_prediction(m, c, &in, &out);
    c->k++;
    /* the estimate at the cycle instant, as lindy-ctl publishes it */
    lindy_ctl_telemetry_t *e = &r->est[k];
    *e = *t;
    if (c->started) {
        lindy_real_t x[4], xd[4];
        lindy_obs_predict(&c->obs, in.t_us, c->pose_acc, x, xd);
        for (int i = 0; i < 4; i++) {
            e->pose_est[i] = x[i];
            e->vel_est[i] = xd[i];
        }
        r->compared++;
        if (memcmp(e->pose_est, t->pose_est, sizeof e->pose_est) || memcmp(e->vel_est, t->vel_est, sizeof e->vel_est))
            r->differing++;
        r->max_diff = fmax(r->max_diff, absdiff4(e->pose_est, t->pose_est));
        r->max_vel_diff = fmax(r->max_vel_diff, absdiff4(e->vel_est, t->vel_est));
    }
    r->fitted += out.frame_fitted;
    if ((out.frame_fitted > 0) != (t->roi_leg >= 0) ||
        (out.frame_fitted && (out.frame_leg != t->roi_leg || out.frame_sides != t->roi_sides ||
                              out.frame_fitted != t->roi_frames || out.frame_lost != t->roi_lost ||
                              (float)out.frame_pred_err_px != t->roi_pred_err_px)))
        r->fit_mismatch++;
    /* the window asked for in this cycle against the one recorded (sent at the cycle's instant) */
    while (*next_req < r->log.nreq && r->log.req[*next_req].timestamp_us < in.t_us) (*next_req)++;
    for (int w = 0; w < out.roi_request && *next_req < r->log.nreq && r->log.req[*next_req].timestamp_us == in.t_us; w++) {
        const lindy_roi_request_t *q0 = &r->log.req[(*next_req)++];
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
    lindy_run_joined_t *j = calloc((size_t)r->log.ntel, sizeof *j);
    if (!j) return -1;
    double qm = 0;
    const int off = lindy_run_join(tel, r->log.ntel, r->log.gt, r->log.ngt, j, &qm);
    lindy_run_metrics(j, r->log.ntel, &r->model, m);
    m->offset = off;
    m->q_match_rad = qm;
    free(j);
    return 0;
}

static int write_metrics(replay_t *r, const char *dir, const char *out, const char **sets, int nsets, double wall_s)
{
    static lindy_run_metrics_t mr, ml;
    if (metrics_of(r, r->est, &mr) || metrics_of(r, r->log.tel, &ml)) return -1;
    char path[1200];
    snprintf(path, sizeof path, "%s/metrics.json", out);
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "lindy-replay: cannot write %s: %s\n", path, strerror(errno)); return -1; }
    lindy_json_nonfinite_t nf;
    memset(&nf, 0, sizeof nf);
    fputs("{\n  \"tool\": \"lindy-replay\",\n  \"run_dir\": ", f);
    lindy_json_string(f, dir);
    fputs(",\n  \"scenario_file\": ", f);
    lindy_json_string(f, r->scenario);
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
            r->log.ntel, r->compared, exact ? "true" : "false", r->differing);
    lindy_json_field(f, &nf, 1, "replay.pose_est_max_abs_diff", "%.17g", r->max_diff);
    lindy_json_field(f, &nf, 0, "replay.vel_est_max_abs_diff", "%.17g", r->max_vel_diff);
    fprintf(f, ", \"frames_fitted\": %ld, \"fit_mismatches\": %ld, \"windows_compared\": %ld, \"window_mismatches\": %ld, "
               "\"observer_errors\": %ld, \"log_events\": %ld, \"roi_frames\": %ld, \"roi_requests\": %ld, ",
            r->fitted, r->fit_mismatch, r->windows, r->window_mismatch, r->obs_errors, r->log.events, r->log.nfrm, r->log.nreq);
    lindy_json_field(f, &nf, 1, "replay.wall_s", "%.3f", wall_s);
    fputs("},\n  \"nonfinite\": ", f);
    lindy_json_nonfinite_list(f, &nf);
    fputs("\n}\n", f);
    if (fclose(f)) { fprintf(stderr, "lindy-replay: cannot write %s\n", path); return -1; }
    printf("lindy-replay: %ld cycles, %ld compared: %s (max |pose_est - live| %.3g, %ld cycles differ; %ld frames fitted, "
           "%ld fit and %ld window mismatches)\n  observer pos RMSE %.4f mm (live %.4f mm), Hausdorff %.4f mm (live %.4f mm)\n"
           "  outputs: %s\n",
           r->log.ntel, r->compared, exact ? "bit-exact" : "differs", r->max_diff, r->differing, r->fitted, r->fit_mismatch,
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
    if (configure(r, dir, sets, nsets)) return 1;
    char path[1200], err[600];
    snprintf(path, sizeof path, "%s/run.lcmlog", dir);
    const double w0 = mono_s();
    if (lindy_replay_log_read(&r->log, path, r->cam.p.width_px, r->cam.p.height_px, err, sizeof err)) {
        fprintf(stderr, "lindy-replay: %s\n", err);
        return 1;
    }
    if (r->log.ntel == 0 || r->log.ngt == 0) {
        fprintf(stderr, "lindy-replay: %s: no telemetry or no ground truth to replay against\n", path);
        return 1;
    }
    r->est = calloc((size_t)r->log.ntel, sizeof *r->est);
    if (!r->est) return 2;
    long next_req = 0;
    for (long k = 0; k < r->log.ntel; k++) {
        /* every cycle, in order: the observer's state is the sum of them all */
        if (r->log.tel[k].seq != k) {
            fprintf(stderr, "lindy-replay: %s: the telemetry of cycle %ld is missing (lost in the run): the replay needs every cycle\n", path, k);
            return 1;
        }
        if (replay_cycle(r, k, &next_req)) return 1;
    }
    const double wall_s = mono_s() - w0;
    if (make_dir(out)) {
        fprintf(stderr, "lindy-replay: --out %s: cannot create the directory\n", out);
        return 1;
    }
    if (write_metrics(r, dir, out, sets, nsets, wall_s)) return 2;
    free(r->est);
    lindy_replay_log_free(&r->log);
    return 0;
}
