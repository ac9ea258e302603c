/* The replayed stages of lindy-ctl's cycle on a recorded run; see replay_cycle.h. */
#include "replay_cycle.h"

#include <stdio.h>
#include <string.h>

#include "../run/run_ctl_json.h"
#include "../run/run_json.h"
#include "wire_pose.h"

int lindy_replay_configure(lindy_replay_run_t *r, const char *tool, const char *dir, const char **sets, int nsets)
{
    char path[1200], err[512];
    r->tool = tool;
    snprintf(path, sizeof path, "%s/metrics.json", dir);
    const char *text = lindy_run_read_small(path);
    if (!text || !lindy_json_valid(text)) {
        fprintf(stderr, "%s: %s: missing or not JSON (not a lindy-run output directory?)\n", tool, path);
        return 1;
    }
    char restarts[64];
    if (strcmp(lindy_run_json_value(text, "restarts", restarts, sizeof restarts, "[]"), "[]")) {
        /* the second controller's observer started afresh; its requests count from 1 again */
        fprintf(stderr, "%s: %s: the controller was restarted in this run: not replayable as one cycle sequence\n", tool, path);
        return 1;
    }
    if (!lindy_run_json_value(text, "scenario_file", r->scenario, sizeof r->scenario, NULL) || !r->scenario[0]) {
        fprintf(stderr, "%s: %s: no scenario_file\n", tool, path);
        return 1;
    }
    lindy_ctl_config_defaults(&r->cfg);
    if (lindy_ctl_config_load(&r->cfg, r->scenario, err, sizeof err)) {
        fprintf(stderr, "%s: the run's scenario (metrics.json scenario_file): %s\n", tool, err);
        return 1;
    }
    for (int i = 0; i < nsets; i++) {
        const char *dot = strchr(sets[i], '.'), *eq = strchr(sets[i], '=');
        if (strncmp(sets[i], "observer.", 9) || !dot || !eq || eq < dot + 2) {
            fprintf(stderr, "%s: --set '%s': expected observer.KEY=VALUE (the replay changes the observer only)\n", tool, sets[i]);
            return 1;
        }
        char ini[600];
        snprintf(ini, sizeof ini, "[observer]\n%.*s = %s\n", (int)(eq - dot - 1), dot + 1, eq + 1);
        if (lindy_ctl_config_load_string(&r->cfg, ini, "--set", err, sizeof err)) {
            fprintf(stderr, "%s: --set '%s': %s\n", tool, sets[i], err);
            return 1;
        }
    }
    snprintf(path, sizeof path, "%s/camera.ini", dir);
    if (lindy_ctl_config_load_camera(&r->cfg, path, err, sizeof err)) {
        fprintf(stderr, "%s: the camera the controller believed in: %s\n", tool, err);
        return 1;
    }
    if (lindy_ctl_config_check(&r->cfg, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", tool, err);
        return 1;
    }
    r->p = lindy_params_find(r->cfg.robot);
    if (r->p && r->p->free_rotation) {
        /* what is replayed is the four-axis observer (vision/observer.h); a free rotation's VVS on
         * SE(3) (cycle_se3.h) is not */
        fprintf(stderr, "%s: %s: robot '%s' turns freely; the off-line cycle re-runs the four-axis robots' observer only\n", tool,
                r->scenario, r->cfg.robot);
        return 1;
    }
    const char *why = NULL;
    if (!r->p || lindy_model_init(&r->model, r->p, NULL) != LINDY_OK || lindy_camera_init(&r->cam, &r->cfg.camera) != LINDY_OK ||
        lindy_traj_init(&r->traj, &r->cfg.traj, r->p->home, &why) != LINDY_OK) {
        fprintf(stderr, "%s: the robot, camera or trajectory of %s is refused%s%s\n", tool, r->scenario, why ? ": " : "", why ? why : "");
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
        fprintf(stderr, "%s: the observer's options are refused\n", tool);
        return 1;
    }
    for (int i = 0; i < LINDY_CYCLE_LEGS; i++) c->last_rod[i] = 1; /* as lindy_cycle_init(): the first visit takes rod 0 */
    if ((c->nseen = lindy_cycle_seen_legs(cm->model, c->seen_leg)) == 0) {
        fprintf(stderr, "%s: the robot of %s has no leg the camera sees\n", tool, r->scenario);
        return 1;
    }
    for (int i = 0; i < LINDY_CYCLE_REQ_RING; i++) c->req[i].cycle = -1;
    return 0;
}

int lindy_replay_load(lindy_replay_run_t *r, const char *dir)
{
    char path[1200], err[600];
    snprintf(path, sizeof path, "%s/run.lcmlog", dir);
    if (lindy_replay_log_read(&r->log, path, r->cam.p.width_px, r->cam.p.height_px, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", r->tool, err);
        return 1;
    }
    if (r->log.ntel == 0 || r->log.ngt == 0) {
        fprintf(stderr, "%s: %s: no telemetry or no ground truth to replay against\n", r->tool, path);
        return 1;
    }
    /* every cycle, in order: the observer's state is the sum of them all */
    for (long k = 0; k < r->log.ntel; k++) {
        if (r->log.tel[k].seq != k) {
            fprintf(stderr, "%s: %s: the telemetry of cycle %ld is missing (lost in the run): the replay needs every cycle\n",
                    r->tool, path, k);
            return 1;
        }
    }
    return 0;
}

long lindy_replay_request_index(const lindy_replay_log_t *l, int64_t seq)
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

int lindy_replay_inputs(const lindy_replay_run_t *r, long k, lindy_cycle_in_t *in, lindy_real_t q[LINDY_NQ_MAX])
{
    const lindy_ctl_telemetry_t *t = &r->log.tel[k];
    memset(in, 0, sizeof *in);
    in->t_us = t->timestamp_us;
    /* the telemetry's motors, 0 past the robot's (ctl_telemetry_t.lcm) */
    const int ntel = (int)(sizeof t->q / sizeof t->q[0]);
    for (int i = 0; i < LINDY_NQ_MAX; i++) q[i] = 0;
    for (int i = 0; i < LINDY_NQ_MAX && i < ntel; i++) {
        q[i] = (lindy_real_t)t->q[i];
        in->q[i] = q[i];
        in->qd[i] = (lindy_real_t)t->qd[i];
    }
    in->stale_mask = t->stale;
    in->all_seen = t->all_seen;
    if (t->roi_frame_seq <= 0) return 0;
    /* the cycle's frames: the first one taken, and the windows after it from the same request
     * (the requests of one cycle go out together, seqs in window order) */
    const long first_req = lindy_replay_request_index(&r->log, t->roi_frame_seq);
    if (first_req < 0) {
        fprintf(stderr, "%s: cycle %ld took ROI frame seq %lld, whose request the log does not hold\n", r->tool, k,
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
            fprintf(stderr, "%s: cycle %ld took ROI frame seq %lld, which the log %s\n", r->tool, k,
                    (long long)t->roi_frame_seq, f ? "holds as an error frame" : "does not hold (lost in the run)");
            return 1;
        }
        if (!f || f->status != 0) continue; /* a window whose frame the cycle did not get */
        in->frame[nin].present = 1;
        in->frame[nin].cycle = (long)t->roi_frame_cycle;
        in->frame[nin].window = (int)(j - w0);
        in->frame[nin].pixels = r->log.pool + f->pix;
        in->frame[nin].x = f->x;
        in->frame[nin].y = f->y;
        in->frame[nin].w = f->w;
        in->frame[nin].h = f->h;
        in->frame[nin].exposure_start_us = f->exposure_start_us;
        in->frame[nin].exposure_end_us = f->exposure_end_us;
        nin++;
    }
    return 0;
}

/* A recorded X4 (the log's checks refused the others, run_record.h). */
static void wire_x4(const double w[LINDY_WIRE_POSE_DIM], double x[4])
{
    if (lindy_wire_to_x4(w, x)) memset(x, 0, 4 * sizeof x[0]);
}

void lindy_replay_step(lindy_replay_run_t *r, long k, const lindy_cycle_in_t *in, const lindy_real_t q[LINDY_NQ_MAX],
                       lindy_cycle_out_t *out)
{
    const lindy_ctl_telemetry_t *t = &r->log.tel[k];
    lindy_cycle_t *c = &r->cy;
    /* the supervisor's flag as the observer saw it: the last cycle's, its step comes after */
    c->sm.degraded = k > 0 && r->log.tel[k - 1].degraded;
    /* the command acting over this update: the one two cycles back (cycle.c, stage 5) */
    double acc[4] = { 0, 0, 0, 0 };
    if (k > 1) wire_x4(r->log.tel[k - 2].pose_acc, acc);
    for (int i = 0; i < 4; i++) c->pose_acc_acting[i] = (lindy_real_t)acc[i];
    memset(out, 0, sizeof *out);
    lindy_cycle_vision(&r->cm, c, in, q, out);
    c->stale_prev = in->stale_mask;
    wire_x4(t->pose_acc, acc);
    for (int i = 0; i < 4; i++) c->pose_acc[i] = (lindy_real_t)acc[i];
    lindy_cycle_roi_prediction(&r->cm, c, in, out);
    c->k++;
}
