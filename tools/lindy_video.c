/* lindy-video: the camera video of a recorded run.
 *
 *   lindy-video RUNDIR [--out FILE] [--index FILE] [--fps N] [--quiet]
 *
 * RUNDIR is a lindy-run output directory (as lindy-replay reads it:
 * run.lcmlog, metrics.json and its scenario, camera.ini). The video
 * (default RUNDIR/camera.mp4, H.264 by ffmpeg) shows the whole sensor at
 * --fps frames per second of simulated time (25: 40 ms, twenty 2 ms cycles
 * a frame, played at the run's own speed; the full 1024 x 1024 render of
 * each, 30-40 ms, keeps a 10 s run near 10 s of wall time).
 * Each frame is a cycle of the run:
 *   - the robot at its true pose over that cycle's exposure, rendered by the
 *     plant camera's renderer (tools/video/video_scene.h);
 *   - the ROI frames that cycle fitted, pasted where they were exposed, so
 *     the windows show the recorded pixels, each outlined (green);
 *   - the contour lines predicted with the window's request (cyan, drawn
 *     past the window's ends) and the ones the edge fit found in it (red,
 *     inside the window): the cycle's own edge fit, stepped again on the log
 *     with lindy-replay's stages (tools/replay/replay_cycle.h), since the
 *     telemetry carries neither line;
 *   - the controller's state, time, tracking error (|E_ref - E_est|, the
 *     telemetry's), cycle, leg and prediction error in a top corner, and
 *     the colours' legend in a bottom one (the left, or the right when a
 *     window is under the left).
 * In sequential acquisition a cycle sees one leg, and 20 cycles are a
 * multiple of the four legs, so frame i takes the first cycle at or after
 * its instant whose window is on leg i mod 4 (at most 3 cycles, 6 ms,
 * later): the video shows every leg in turn, not always the same one.
 * The controller is not involved: it runs after the run, on its record.
 * --index FILE writes a CSV of what each frame shows, one row per window
 * (frame, cycle, t_s, state, leg, window, x, y, w, h; window -1 and no box
 * for a frame without one), to find a frame's cycle or its boxes.
 * Exit status: 0 video written; 1 bad usage, or a missing or unsound run
 * directory (the reason on stderr); 2 the video could not be made (no
 * ffmpeg, ffmpeg failed, rendering or writing failed).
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
#include <unistd.h>

#include "camera/render.h"
#include "cli.h"
#include "ctrl/safety.h"
#include "replay/replay_cycle.h"
#include "run/run_metrics.h"
#include "video/video_draw.h"
#include "video/video_font.h"
#include "video/video_proc.h"
#include "video/video_scene.h"

#define FPS_DEFAULT 25
#define FPS_MAX 100
#define TEXT_SCALE 3
#define PRED_REACH_PX 12 /* predicted lines drawn this far past the window, so the fit does not hide them */

static const lindy_video_rgb_t k_roi = { 0, 220, 0 }, k_pred = { 0, 200, 255 }, k_fit = { 255, 40, 40 },
                               k_text = { 255, 255, 255 }, k_panel = { 0, 0, 0 };

typedef struct {
    const char *dir, *out, *index;
    int fps, quiet;
} options_t;

typedef struct {
    lindy_replay_run_t run;
    const lindy_camera_params_t *truecam; /* the plant's: the parameter set's */
    lindy_cam_renderer_t *ren;
    lindy_run_joined_t *join;
    lindy_kin_t kin;
    lindy_cam_snapshot_t snap[2];
    uint8_t *gray;
    lindy_video_img_t img;
    lindy_video_enc_t enc;
    FILE *index;
    long frames, rendered_fail;
    double render_s;
    double diff_sum, diff_px; /* |recorded - rendered| over the windows pasted: how well the view matches them */
} video_t;

static void usage(FILE *f)
{
    fprintf(f, "usage: lindy-video RUNDIR [--out FILE] [--index FILE] [--fps N] [--quiet]\n"
               "  the camera video of a lindy-run output directory: the whole sensor at N frames per second\n"
               "  of simulated time (default %d, at most %d), each a cycle with its ROI windows (green), the\n"
               "  predicted contour lines (cyan), the fitted ones (red) and the controller's state; H.264 MP4\n"
               "  by ffmpeg (LINDY_FFMPEG=PATH names another), default RUNDIR/camera.mp4; --index FILE: a CSV\n"
               "  of each frame's cycle, time, state and windows\n"
               "  --help, --version\n"
               "Exit status: 0 video written, 1 bad usage or a missing or unsound run directory (the reason on\n"
               "stderr), 2 the video could not be made (no ffmpeg, ffmpeg failed, rendering or writing failed).\n",
            FPS_DEFAULT, FPS_MAX);
}

static int parse_args(int argc, char **argv, options_t *o, char *outbuf, size_t outsz)
{
    static const struct option lo[] = { { "out", required_argument, 0, 'o' }, { "fps", required_argument, 0, 'f' },
                                        { "index", required_argument, 0, 'i' },
                                        { "quiet", no_argument, 0, 'q' },     { "help", no_argument, 0, 'h' },
                                        { "version", no_argument, 0, 'V' },   { 0, 0, 0, 0 } };
    memset(o, 0, sizeof *o);
    o->fps = FPS_DEFAULT;
    int ch;
    while ((ch = getopt_long(argc, argv, "o:f:i:qh", lo, NULL)) != -1) {
        switch (ch) {
        case 'o': o->out = optarg; break;
        case 'i': o->index = optarg; break;
        case 'f': {
            char *end;
            errno = 0;
            const long v = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || v < 1 || v > FPS_MAX) {
                fprintf(stderr, "lindy-video: --fps '%s': expected an integer in [1, %d]\n", optarg, FPS_MAX);
                return 1;
            }
            o->fps = (int)v;
            break;
        }
        case 'q': o->quiet = 1; break;
        case 'h': usage(stdout); exit(0);
        case 'V': lindy_cli_print_version("lindy-video"); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 1;
    }
    o->dir = argv[optind];
    struct stat st;
    if (stat(o->dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "lindy-video: %s: not a directory\n", o->dir);
        return 1;
    }
    if (!o->out) {
        if ((size_t)snprintf(outbuf, outsz, "%s/camera.mp4", o->dir) >= outsz) {
            fprintf(stderr, "lindy-video: %s: path too long\n", o->dir);
            return 1;
        }
        o->out = outbuf;
    }
    if (!o->out[0] || strlen(o->out) > 1000) {
        fprintf(stderr, "lindy-video: --out: empty or longer than 1000 characters\n");
        return 1;
    }
    return 0;
}

/* The prediction the request of frame f was made with, NULL when the ring no longer holds it or the window was a
 * placeholder (not fitted). Read before the cycle is stepped: its ROI prediction reuses the slot. */
static const lindy_roipred_t *prediction(const lindy_cycle_t *c, long cycle, int window)
{
    const int slot = (int)(((cycle % LINDY_CYCLE_REQ_RING) + LINDY_CYCLE_REQ_RING) % LINDY_CYCLE_REQ_RING);
    if (c->req[slot].cycle != cycle || window < 0 || window >= c->req[slot].nwin || !c->req[slot].placed[window]) return NULL;
    return &c->req[slot].pred[window];
}

/* One window: its pixels, outline, predicted and fitted contour lines. */
static void draw_window(video_t *v, const lindy_cycle_model_t *cm, const lindy_cycle_in_t *in, int i, const lindy_roipred_t *pr)
{
    const uint8_t *px = in->frame[i].pixels;
    const int x = in->frame[i].x, y = in->frame[i].y, w = in->frame[i].w, h = in->frame[i].h;
    for (int r = 0; r < h; r++)
        for (int col = 0; col < w; col++) {
            if (x + col < 0 || y + r < 0 || x + col >= v->img.w || y + r >= v->img.h) continue;
            v->diff_sum += abs((int)px[r * w + col] - (int)v->gray[(size_t)(y + r) * (size_t)v->img.w + (size_t)(x + col)]);
            v->diff_px++;
        }
    lindy_video_blit_gray(&v->img, px, x, y, w, h);
    const lindy_video_box_t win = { x, y, x + w, y + h };
    lindy_video_outline(&v->img, win, 2, k_roi);
    if (!pr) return;
    const lindy_video_box_t reach = { win.x0 - PRED_REACH_PX, win.y0 - PRED_REACH_PX, win.x1 + PRED_REACH_PX,
                                      win.y1 + PRED_REACH_PX };
    for (int s = 0; s < 2; s++) {
        const double line[3] = { (double)pr->pred[s][0], (double)pr->pred[s][1], (double)pr->pred[s][2] };
        lindy_video_line(&v->img, line, reach, 2, k_pred);
    }
    const lindy_roi_t roi = { px, x, y, w, h };
    lindy_edge_result_t res;
    lindy_real_t pred[2][3];
    memcpy(pred, pr->pred, sizeof pred);
    if (lindy_edge_fit(cm->cam, &roi, (const lindy_real_t(*)[3])pred, &cm->edge, &res) != LINDY_OK) return;
    const lindy_real_t cu = (lindy_real_t)(x + 0.5 * (w - 1)), cv = (lindy_real_t)(y + 0.5 * (h - 1));
    for (int s = 0; s < 2; s++) {
        lindy_real_t l[3];
        if (!res.side[s].found || lindy_camera_plane_to_pixel_line(cm->cam, res.side[s].n, cu, cv, 20, l) != LINDY_OK)
            continue;
        const double line[3] = { (double)l[0], (double)l[1], (double)l[2] };
        lindy_video_line(&v->img, line, win, 2, k_fit);
    }
}

/* Whether box b keeps clear of the frame's windows and what is drawn around them. */
static int clear_of_windows(const lindy_cycle_in_t *in, lindy_video_box_t b)
{
    const int m = PRED_REACH_PX + 2;
    for (int i = 0; i < LINDY_CYCLE_WINDOWS && in->frame[i].present; i++) {
        const int x0 = in->frame[i].x - m, y0 = in->frame[i].y - m;
        const int x1 = in->frame[i].x + in->frame[i].w + m, y1 = in->frame[i].y + in->frame[i].h + m;
        if (x0 < b.x1 && b.x0 < x1 && y0 < b.y1 && b.y0 < y1) return 0;
    }
    return 1;
}

/* Box b in the left corner, or in the right one when only that one keeps clear of the windows. */
static lindy_video_box_t corner(const video_t *v, const lindy_cycle_in_t *in, lindy_video_box_t b)
{
    const lindy_video_box_t r = { v->img.w - b.x1, b.y0, v->img.w, b.y1 };
    return !clear_of_windows(in, b) && clear_of_windows(in, r) ? r : b;
}

/* The state in a top corner, the legend in a bottom one, each where no window is. */
static void draw_status(video_t *v, const lindy_ctl_telemetry_t *t, const lindy_cycle_in_t *in)
{
    char lines[4][64];
    const double err_mm = 1e3 * t->track_err_m;
    snprintf(lines[0], sizeof lines[0], "%s  T %.3f S", lindy_sm_state_name((lindy_sm_state_t)t->state),
             1e-6 * (double)t->timestamp_us);
    if (isfinite(err_mm)) snprintf(lines[1], sizeof lines[1], "TRACK ERR %.3f MM", err_mm);
    else snprintf(lines[1], sizeof lines[1], "TRACK ERR -");
    if (t->roi_leg >= 0) snprintf(lines[2], sizeof lines[2], "CYCLE %lld  LEG %d", (long long)t->seq, t->roi_leg);
    else snprintf(lines[2], sizeof lines[2], "CYCLE %lld  NO ROI", (long long)t->seq);
    if (t->roi_pred_err_px >= 0) snprintf(lines[3], sizeof lines[3], "PRED ERR %.2f PX", (double)t->roi_pred_err_px);
    else snprintf(lines[3], sizeof lines[3], "PRED ERR -");
    const int pad = 2 * TEXT_SCALE, lh = (LINDY_FONT_H + 3) * TEXT_SCALE;
    int wmax = 0;
    for (int i = 0; i < 4; i++) {
        int w, h;
        lindy_video_text_size(lines[i], TEXT_SCALE, &w, &h);
        if (w > wmax) wmax = w;
    }
    const lindy_video_box_t panel = corner(v, in, (lindy_video_box_t){ 0, 0, wmax + 2 * pad, 4 * lh + 2 * pad });
    lindy_video_shade(&v->img, panel, k_panel, 0.6);
    for (int i = 0; i < 4; i++) lindy_video_text(&v->img, panel.x0 + pad, pad + i * lh, TEXT_SCALE, k_text, lines[i]);
    const int y = v->img.h - pad - LINDY_FONT_H * TEXT_SCALE;
    int w, h;
    lindy_video_text_size("ROI  PREDICTED  FITTED", TEXT_SCALE, &w, &h);
    const lindy_video_box_t legend = corner(v, in, (lindy_video_box_t){ 0, y - pad, w + 2 * pad, v->img.h });
    lindy_video_shade(&v->img, legend, k_panel, 0.6);
    int x = legend.x0 + pad;
    x += lindy_video_text(&v->img, x, y, TEXT_SCALE, k_roi, "ROI  ");
    x += lindy_video_text(&v->img, x, y, TEXT_SCALE, k_pred, "PREDICTED  ");
    lindy_video_text(&v->img, x, y, TEXT_SCALE, k_fit, "FITTED");
}

static double mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The frame of cycle k, whose inputs are in (read, with the predictions pr, before the cycle was stepped). */
static int render_frame(video_t *v, long k, const lindy_cycle_in_t *in, const lindy_roipred_t *const pr[LINDY_CYCLE_WINDOWS])
{
    const lindy_ctl_telemetry_t *t = &v->run.log.tel[k];
    const double w0 = mono_s();
    /* the exposure: the cycle's frame's, else the plant period of this cycle's (the join) */
    int64_t t0, t1;
    if (in->frame[0].present) {
        t0 = in->frame[0].exposure_start_us;
        t1 = in->frame[0].exposure_end_us;
    } else {
        t0 = v->join[k].gt ? v->join[k].gt->timestamp_us : t->timestamp_us;
        t1 = t0 + v->run.cm.exposure_us;
    }
    double pose[2][4];
    int ok = lindy_video_truth_pose(v->run.log.gt, v->run.log.ngt, t0, pose[0]) == 0 &&
             lindy_video_truth_pose(v->run.log.gt, v->run.log.ngt, t1, pose[1]) == 0 &&
             lindy_video_scene(&v->run.model, pose[0], 1e-6 * (double)t0, &v->kin, &v->snap[0]) == 0 &&
             lindy_video_scene(&v->run.model, pose[1], 1e-6 * (double)t1, &v->kin, &v->snap[1]) == 0;
    if (ok) {
        const int n = v->snap[0].t_s < v->snap[1].t_s ? 2 : 1;
        ok = lindy_cam_render_full(v->ren, v->snap[0].t_s, v->snap[n - 1].t_s, v->snap, n, (uint64_t)k, v->gray) == LINDY_CAM_OK;
    }
    if (!ok) {
        /* a pose the model cannot take: the back light alone, the frames and the state still drawn */
        memset(v->gray, (int)lround(lindy_cam_renderer_opts(v->ren)->level_bright), (size_t)v->img.w * (size_t)v->img.h);
        v->rendered_fail++;
    }
    lindy_video_gray(&v->img, v->gray);
    for (int i = 0; i < LINDY_CYCLE_WINDOWS && in->frame[i].present; i++) draw_window(v, &v->run.cm, in, i, pr[i]);
    draw_status(v, t, in);
    if (v->index) {
        const char *sn = lindy_sm_state_name((lindy_sm_state_t)t->state);
        int nwin = 0;
        for (int i = 0; i < LINDY_CYCLE_WINDOWS && in->frame[i].present; i++, nwin++)
            fprintf(v->index, "%ld,%ld,%.6f,%s,%d,%d,%d,%d,%d,%d\n", v->frames, k, 1e-6 * (double)t->timestamp_us, sn, t->roi_leg, i,
                    in->frame[i].x, in->frame[i].y, in->frame[i].w, in->frame[i].h);
        if (!nwin) fprintf(v->index, "%ld,%ld,%.6f,%s,%d,-1,,,,\n", v->frames, k, 1e-6 * (double)t->timestamp_us, sn, t->roi_leg);
    }
    v->render_s += mono_s() - w0;
    v->frames++;
    return lindy_video_enc_frame(&v->enc, v->img.rgb, 3 * (size_t)v->img.w * (size_t)v->img.h);
}

/* Every cycle stepped in order (the fits need the observer's state), the frames rendered at theirs. 0, 1 printed
 * (the run cannot be replayed), 2 printed (the encoder stopped reading). */
static int make_frames(video_t *v, int fps, long nframes)
{
    const lindy_replay_log_t *l = &v->run.log;
    const int nleg = v->run.model.nleg > 0 ? v->run.model.nleg : 1;
    const int64_t t_first = l->tel[0].timestamp_us;
    long i = 0, due_since = -1;
    for (long k = 0; k < l->ntel; k++) {
        lindy_cycle_in_t in;
        lindy_real_t q[LINDY_NQ_MAX];
        if (lindy_replay_inputs(&v->run, k, &in, q)) return 1;
        const lindy_roipred_t *pr[LINDY_CYCLE_WINDOWS];
        for (int w = 0; w < LINDY_CYCLE_WINDOWS; w++)
            pr[w] = in.frame[w].present ? prediction(&v->run.cy, in.frame[w].cycle, in.frame[w].window) : NULL;
        while (i < nframes && l->tel[k].timestamp_us >= t_first + i * 1000000 / fps) {
            if (due_since < 0) due_since = k;
            const lindy_ctl_telemetry_t *t = &l->tel[k];
            /* leg i mod nleg's window, or any when the cycle has several, none, or the search is over */
            if (!(t->roi_leg == i % nleg || t->roi_frames > 1 || t->roi_leg < 0 || k - due_since >= nleg - 1 || k == l->ntel - 1))
                break;
            if (render_frame(v, k, &in, pr)) return 2;
            i++;
            due_since = -1;
        }
        lindy_cycle_out_t out;
        lindy_replay_step(&v->run, k, &in, q, &out);
    }
    return 0;
}

int main(int argc, char **argv)
{
    static video_t vid;
    video_t *v = &vid;
    options_t o;
    char outbuf[1200], err[600], ffmpeg[1024];
    if (parse_args(argc, argv, &o, outbuf, sizeof outbuf)) return 1;
    signal(SIGPIPE, SIG_IGN);
    if (lindy_replay_configure(&v->run, "lindy-video", o.dir, NULL, 0)) return 1;
    const double w0 = mono_s();
    if (lindy_replay_load(&v->run, o.dir)) return 1;
    v->truecam = &v->run.p->camera;
    const int w = v->truecam->width_px, h = v->truecam->height_px;
    if (w < 2 || h < 2 || w % 2 || h % 2 || w > 8192 || h > 8192 || w != v->run.cam.p.width_px || h != v->run.cam.p.height_px) {
        fprintf(stderr, "lindy-video: a %d x %d sensor (the believed one %d x %d): need equal, even sizes up to 8192\n", w, h,
                v->run.cam.p.width_px, v->run.cam.p.height_px);
        return 1;
    }
    const lindy_replay_log_t *l = &v->run.log;
    const int64_t span_us = l->tel[l->ntel - 1].timestamp_us - l->tel[0].timestamp_us;
    if (span_us < 0) {
        fprintf(stderr, "lindy-video: the telemetry's times run backwards\n");
        return 1;
    }
    const long nframes = (long)(span_us * o.fps / 1000000) + 1;
    if (lindy_video_find_ffmpeg(ffmpeg, sizeof ffmpeg, err, sizeof err)) {
        fprintf(stderr, "lindy-video: %s\n", err);
        return 2;
    }
    v->join = calloc((size_t)l->ntel, sizeof *v->join);
    v->gray = malloc((size_t)w * (size_t)h);
    v->img = (lindy_video_img_t){ malloc(3 * (size_t)w * (size_t)h), w, h };
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    v->ren = lindy_cam_renderer_create(v->truecam, &ro);
    if (!v->join || !v->gray || !v->img.rgb || !v->ren) {
        fprintf(stderr, "lindy-video: out of memory, or the camera renderer refused the camera\n");
        return 2;
    }
    double qm = 0;
    lindy_run_join(l->tel, l->ntel, l->gt, l->ngt, v->join, &qm);
    if (o.index) {
        v->index = fopen(o.index, "w");
        if (!v->index) {
            fprintf(stderr, "lindy-video: --index %s: %s\n", o.index, strerror(errno));
            return 2;
        }
        fputs("frame,cycle,t_s,state,leg,window,x,y,w,h\n", v->index);
    }
    char part[1300];
    snprintf(part, sizeof part, "%s.part", o.out);
    if (lindy_video_enc_open(&v->enc, ffmpeg, w, h, o.fps, part, err, sizeof err)) {
        fprintf(stderr, "lindy-video: %s\n", err);
        return 2;
    }
    const int rc = make_frames(v, o.fps, nframes);
    const int enc_rc = lindy_video_enc_close(&v->enc, err, sizeof err);
    if (v->index && fclose(v->index) && rc == 0) {
        fprintf(stderr, "lindy-video: --index %s: cannot write\n", o.index);
        unlink(part);
        return 2;
    }
    if (rc == 1) {
        unlink(part);
        return 1;
    }
    if (rc || enc_rc || v->frames != nframes) {
        fprintf(stderr, "lindy-video: %s: %s\n", o.out, enc_rc ? err : rc ? "ffmpeg stopped reading the frames" : "frames missing");
        unlink(part);
        return 2;
    }
    if (rename(part, o.out)) {
        fprintf(stderr, "lindy-video: %s: %s\n", o.out, strerror(errno));
        unlink(part);
        return 2;
    }
    struct stat st;
    const double mb = stat(o.out, &st) == 0 ? (double)st.st_size / 1e6 : 0;
    if (!o.quiet)
        printf("lindy-video: %s: %ld frames at %d fps (%.2f s of %ld cycles), %d x %d, %.2f MB, %.1f s (render %.1f s); "
               "windows against the rendered view: mean |difference| %.2f levels%s\n",
               o.out, v->frames, o.fps, 1e-6 * (double)span_us, l->ntel, w, h, mb, mono_s() - w0, v->render_s,
               v->diff_px > 0 ? v->diff_sum / v->diff_px : 0.0,
               v->rendered_fail ? " (some poses not rendered: the back light alone)" : "");
    lindy_cam_renderer_destroy(v->ren);
    free(v->img.rgb);
    free(v->gray);
    free(v->join);
    lindy_replay_log_free(&v->run.log);
    return 0;
}
