/* lindy-camera-shot: a full-frame picture of the emulated camera.
 *
 *   lindy-camera-shot [--robot quattro] [--traj hold|square|circle|halfcircle]
 *                     [--at S] [--seed N] [--image-px P] [--out FILE.pgm]
 *
 * The plant plays the trajectory with its playback source up to time --at
 * (default 0: the home pose), then the camera renders the whole 1024 x 1024
 * sensor over a 500 us exposure (the full-frame render on demand of the
 * devices issue, for calibration and pictures) and the tool writes it as a
 * binary PGM. Exit status: 0 success, 1 bad usage, 2 failure.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera/render.h"
#include "cli.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"

#define EXPOSURE_S 0.0005

typedef struct {
    const char *robot, *traj, *out;
    double at_s, image_px;
    uint64_t seed;
} options_t;

static lindy_playback_t g_pb;
static lindy_traj_source_t g_src;
static lindy_cam_snapshot_t g_snap[2];

static void usage(FILE *f, const char *prg)
{
    fprintf(f,
            "Usage: %s [options]\n"
            "Renders the whole sensor of the emulated camera to a PGM file.\n\n"
            "  -r, --robot NAME     parameter set (quattro)\n"
            "  -t, --traj NAME      hold | square | circle | halfcircle (default hold)\n"
            "  -a, --at S           simulated time of the picture along the trajectory (default 0)\n"
            "  -s, --seed N         noise seed (default 1)\n"
            "  -p, --image-px P     thesis edge jitter amplitude, px (default 0)\n"
            "  -o, --out FILE       output PGM (default camera.pgm)\n"
            "  -h, --help\n"
            "      --version\n"
            "Exit status: 0 picture written, 1 bad usage, 2 rendering or writing failed.\n",
            prg);
}

static int parse_num(const char *s, double lo, double hi, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(x) || x < lo || x > hi) return -1;
    *v = x;
    return 0;
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        { "robot", required_argument, 0, 'r' }, { "traj", required_argument, 0, 't' },
        { "at", required_argument, 0, 'a' },    { "seed", required_argument, 0, 's' },
        { "image-px", required_argument, 0, 'p' }, { "out", required_argument, 0, 'o' },
        { "help", no_argument, 0, 'h' },        { "version", no_argument, 0, 'V' },
        { 0, 0, 0, 0 },
    };
    *o = (options_t){ "quattro", "hold", "camera.pgm", 0, 0, 1 };
    double v;
    int c;
    while ((c = getopt_long(argc, argv, "r:t:a:s:p:o:h", lo, NULL)) != -1) {
        switch (c) {
        case 'r': o->robot = optarg; break;
        case 't': o->traj = optarg; break;
        case 'o': o->out = optarg; break;
        case 'a':
            if (parse_num(optarg, 0, 60, &o->at_s)) return fprintf(stderr, "error: --at must be in [0, 60] s\n"), -1;
            break;
        case 'p':
            if (parse_num(optarg, 0, 5, &o->image_px)) return fprintf(stderr, "error: --image-px must be in [0, 5]\n"), -1;
            break;
        case 's':
            if (parse_num(optarg, 1, 4294967295.0, &v) || v != floor(v))
                return fprintf(stderr, "error: --seed must be an integer >= 1\n"), -1;
            o->seed = (uint64_t)v;
            break;
        case 'h': usage(stdout, argv[0]); exit(0);
        case 'V': lindy_cli_print_version("lindy-camera-shot"); exit(0);
        default: usage(stderr, argv[0]); return -1;
        }
    }
    if (optind < argc) return fprintf(stderr, "error: unexpected argument '%s'\n", argv[optind]), -1;
    if (!lindy_params_find(o->robot)) return fprintf(stderr, "error: unknown robot '%s'\n", o->robot), -1;
    lindy_traj_spec_t spec;
    if (lindy_traj_thesis_spec(o->traj, &spec) != 0)
        return fprintf(stderr, "error: unknown trajectory '%s' (hold, square, circle, halfcircle)\n", o->traj), -1;
    /* the playback here plays X4 motions, which a free rotation's core model refuses */
    if (lindy_params_find(o->robot)->free_rotation && (spec.type != LINDY_TRAJ_TYPE_HOLD || o->at_s > 0))
        return fprintf(stderr, "error: robot '%s' (a free rotation): a picture at home only (--traj hold, --at 0)\n",
                       o->robot),
               -1;
    return 0;
}

/* One playback period: torques from the state at t, then 2 ms of physics. */
static int advance(lindy_plant_t *pl, double t, double tau[LINDY_MAX_LEGS], char *err, int errsz)
{
    lindy_plant_state_t s;
    double x[4], xd[4], xdd[4];
    if (lindy_plant_sample(pl, tau, &s) != 0) return snprintf(err, (size_t)errsz, "plant evaluation failed"), -1;
    lindy_traj_source_eval(&g_src, t, x, xd, xdd);
    if (lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau) != LINDY_OK)
        return snprintf(err, (size_t)errsz, "playback failed"), -1;
    int sub = (int)lround(LINDY_PERIOD_S / lindy_plant_dt(pl));
    for (int j = 0; j < sub; j++)
        if (lindy_plant_step(pl, tau, err, errsz) != 0) return -1;
    return 0;
}

static void snapshot(lindy_plant_t *pl, lindy_cam_snapshot_t *s)
{
    lindy_plant_capsule_t caps[LINDY_PLANT_MAX_CAPSULES];
    int n = lindy_plant_capsules(pl, caps, LINDY_PLANT_MAX_CAPSULES);
    s->t_s = lindy_plant_time(pl);
    s->nbody = n < LINDY_CAM_MAX_BODIES ? n : LINDY_CAM_MAX_BODIES;
    for (int i = 0; i < s->nbody; i++) {
        memcpy(s->body[i].p0, caps[i].p0, sizeof caps[i].p0);
        memcpy(s->body[i].p1, caps[i].p1, sizeof caps[i].p1);
        s->body[i].radius = caps[i].radius;
    }
}

static int write_pgm(const char *path, const uint8_t *px, int w, int h)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    int ok = fprintf(f, "P5\n%d %d\n255\n", w, h) > 0 && fwrite(px, 1, (size_t)w * (size_t)h, f) == (size_t)w * (size_t)h;
    return fclose(f) == 0 && ok ? 0 : -1;
}

static int run(const options_t *o, char *err, int errsz)
{
    const lindy_robot_params_t *p = lindy_params_find(o->robot);
    lindy_plant_t *pl = lindy_plant_create(p, NULL, NULL, err, errsz);
    if (!pl) return -1;
    int rc = -1;
    uint8_t *img = NULL;
    lindy_cam_renderer_t *cam = NULL;
    double home[4] = { p->home[0], p->home[1], p->home[2], p->home[3] }, tau[LINDY_MAX_LEGS] = { 0 };
    lindy_traj_spec_t spec;
    lindy_traj_thesis_spec(o->traj, &spec); /* parse_args() checked the name */
    if (lindy_playback_init(&g_pb, p, 0, 0) != LINDY_OK || lindy_traj_source_init(&g_src, &spec, home, NULL) != LINDY_OK) {
        snprintf(err, (size_t)errsz, "trajectory planning failed");
        goto out;
    }
    for (double t = 0; t + LINDY_PERIOD_S <= o->at_s + 1e-12; t += LINDY_PERIOD_S)
        if (advance(pl, t, tau, err, errsz) != 0) goto out;
    /* the exposure: a snapshot at its start and one at its end */
    snapshot(pl, &g_snap[0]);
    int sub = (int)lround(EXPOSURE_S / lindy_plant_dt(pl));
    for (int j = 0; j < sub; j++)
        if (lindy_plant_step(pl, tau, err, errsz) != 0) goto out;
    snapshot(pl, &g_snap[1]);
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    ro.seed = o->seed;
    ro.image_px = o->image_px;
    cam = lindy_cam_renderer_create(&p->camera, &ro);
    img = malloc((size_t)p->camera.width_px * (size_t)p->camera.height_px);
    if (!cam || !img) {
        snprintf(err, (size_t)errsz, "camera renderer set-up failed");
        goto out;
    }
    int cr = lindy_cam_render_full(cam, g_snap[0].t_s, g_snap[1].t_s, g_snap, 2, 0, img);
    if (cr != LINDY_CAM_OK) {
        snprintf(err, (size_t)errsz, "render failed (%d)", cr);
        goto out;
    }
    if (write_pgm(o->out, img, p->camera.width_px, p->camera.height_px) != 0) {
        snprintf(err, (size_t)errsz, "cannot write %s: %s", o->out, strerror(errno));
        goto out;
    }
    rc = 0;
out:
    free(img);
    if (cam) lindy_cam_renderer_destroy(cam);
    lindy_plant_destroy(pl);
    return rc;
}

int main(int argc, char **argv)
{
    options_t o;
    if (parse_args(argc, argv, &o) != 0) return 1;
    char err[512] = "";
    if (run(&o, err, sizeof err) != 0) {
        fprintf(stderr, "error: %s\n", err);
        return 2;
    }
    fprintf(stderr, "lindy-camera-shot: wrote %s\n", o.out);
    return 0;
}
