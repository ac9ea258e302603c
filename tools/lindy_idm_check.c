/* lindy-idm-check: the core's linear IDM against the plant's exact reference.
 *
 *   lindy-idm-check --robot quattro|delta|three_rrr|orthoglide|five_bar|gough_stewart
 *                   --traj square|halfcircle|circle
 *                   [--mass-frac F] [--geometry-m G] [--seed N] [--json]
 *
 * See sim/idm_check.h for what is compared and how.
 *
 * The motions are the thesis's, about the robot's home pose, for both
 * robots. The thesis circle (3.3.4: 0.2 m across, 2 m/s, 4 g) fits the
 * Delta's workspace as it is (x, y within +-0.1 m of home, z within
 * -0.934 .. -0.734 m, inside params_delta.c's box), so it is not scaled.
 * The thesis motions keep theta at 0, which leaves the Delta's fourth motor
 * (the tool axis, theta4 = theta, A.71) with nothing but rounding to drive
 * and its NRMSE (4.18), a ratio to the torque's range, undefined. On the
 * Delta the tool therefore turns with the motion as a pick-and-place
 * Delta's does, theta = DELTA_THETA_AMP sin(phi) along every arc: 0.5 rad is
 * the largest amplitude within the thesis's tool limits on the circle
 * (10 rad/s, 200 rad/s^2, traj.h). The square has no arcs, so on it the
 * Delta's fourth NRMSE stays a ratio of rounding to rounding.
 *
 * The other robots (robot_motion()):
 *   three_rrr   a planar robot (A.3) cannot leave its plane, so every
 *               motion lies in xy (the square unturned by rotate_x) and the
 *               circle's three planes become three passes of its xy circle,
 *               a motion as long as the thesis's. Its workspace (x, y
 *               within +-0.05 m, params_three_rrr.c) is half the thesis
 *               circle, so circles and half-circles are 0.1 m across: with
 *               the thesis's 4 g that caps the speed at sqrt(39.24 0.05) =
 *               1.40 m/s (circle.h), the thesis's acceleration kept. Its
 *               platform turns with the motion as the Delta's tool does,
 *               THREE_RRR_THETA_AMP = 0.15 rad: the tool limits (theta-ddot
 *               <= 200 rad/s^2, amp 4 g / r, circle.h) would allow 0.25
 *               rad, but its motors (0.95 Nm peak through a gear of 10,
 *               params_three_rrr.c) cannot follow that: 9.9 Nm of the 9.5
 *               Nm they have. 0.15 rad asks 9.3 Nm, which leaves the
 *               friction and the joint PD their share.
 *   five_bar    planar as well, xy only and three passes; its workspace
 *               (y within +-0.1 m of home, x within +-0.12 m) holds the
 *               thesis circle as it is. theta is not one of its dofs.
 *   orthoglide  translates in x, y, z within +-0.1 m of home
 *               (params_orthoglide.c): the thesis motions as they are (its
 *               slides' peak force, 600 N, covers the circle's 240 N); theta
 *               is not one of its dofs. Its efforts are forces, in N.
 *   gough_stewart  its platform turns freely (A.1): the circle only, as
 *               sim/traj_se3.h plays it, E on a horizontal circle through
 *               home and the platform turning about x, y and z with it. Its
 *               workspace is a 0.2 m box about home (params_gough_stewart.c)
 *               and it carries its 11.8 kg of rotor on every leg, so the
 *               circle is half the thesis's, GOUGH_SIZE_M across, at
 *               GOUGH_SPEED_MPS (2 g on the circle, the thesis's 4 g being
 *               for a Quattro of a few kilograms), GOUGH_LAPS laps (the
 *               ramps up and down together one of them), each rotation of
 *               GOUGH_ROT_AMP (x, y, z at 1, 2, 3 times the lap frequency).
 *               Its legs then stay within 0.42 .. 0.68 m and their forces
 *               within the actuators' 2400 N peak. Efforts in N.
 *
 * Exit status: 0 success, 1 bad usage, 2 simulation or model failure.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "idm_check.h"

#define DELTA_THETA_AMP 0.5      /* rad */
#define THREE_RRR_THETA_AMP 0.15 /* rad */
#define THREE_RRR_SIZE_M 0.1     /* the circles' diameter within the 3-RRR's workspace */
#define PLANAR_PASSES 3          /* one xy circle per thesis plane */
#define GOUGH_SIZE_M 0.1         /* m, the circle's diameter */
#define GOUGH_SPEED_MPS 1.0
#define GOUGH_LAPS 4
#define GOUGH_ROT_AMP 0.1        /* rad */

typedef struct {
    const char *robot, *traj;
    lindy_plant_noise_t noise;
    int json;
} options_t;

static void usage(FILE *f, const char *prg)
{
    fprintf(f,
            "Usage: %s --robot quattro|delta|three_rrr|orthoglide|five_bar|gough_stewart --traj square|halfcircle|circle "
            "[options]\n"
            "Compares the core's linear IDM with the plant's exact reference torques.\n\n"
            "  -r, --robot NAME      parameter set: quattro, delta, three_rrr, orthoglide, five_bar,\n"
            "                        gough_stewart (the circle only, its platform turning)\n"
            "  -t, --traj NAME       square (thesis 4.1.4), halfcircle (3.2.3.3), circle (3.3.4);\n"
            "                        on the delta the tool also turns, 0.5 rad along the arcs;\n"
            "                        the planar three_rrr and five_bar move in xy only, three\n"
            "                        passes of the circle, the three_rrr's 0.1 m across and\n"
            "                        turning 0.15 rad along the arcs\n"
            "  -m, --mass-frac F     plant masses and inertias off by up to F (0 <= F < 1)\n"
            "  -g, --geometry-m G    plant rod joint centres off by up to G metres\n"
            "  -s, --seed N          seed of the perturbations (default 1)\n"
            "  -j, --json            JSON on stdout\n"
            "  -h, --help\n"
            "      --version\n"
            "Exit status: 0 compared, 1 bad usage, 2 simulation or model failure.\n",
            prg);
}

static int parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v) || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option longopts[] = {
        { "robot", required_argument, 0, 'r' },     { "traj", required_argument, 0, 't' },
        { "mass-frac", required_argument, 0, 'm' }, { "geometry-m", required_argument, 0, 'g' },
        { "seed", required_argument, 0, 's' },      { "json", no_argument, 0, 'j' },
        { "help", no_argument, 0, 'h' },            { "version", no_argument, 0, 'V' },
        { 0, 0, 0, 0 },
    };
    memset(o, 0, sizeof *o);
    o->noise.seed = 1;
    int c;
    double v;
    while ((c = getopt_long(argc, argv, "r:t:m:g:s:jh", longopts, NULL)) != -1) {
        switch (c) {
        case 'r': o->robot = optarg; break;
        case 't': o->traj = optarg; break;
        case 'm':
            if (parse_double(optarg, 0, 0.99, &o->noise.mass_frac)) {
                fprintf(stderr, "error: --mass-frac must be in [0, 0.99], got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'g':
            if (parse_double(optarg, 0, 0.01, &o->noise.geometry_m)) {
                fprintf(stderr, "error: --geometry-m must be in [0, 0.01] m, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 's':
            if (parse_double(optarg, 1, 4294967295.0, &v) || v != floor(v)) {
                fprintf(stderr, "error: --seed must be an integer >= 1, got '%s'\n", optarg);
                return -1;
            }
            o->noise.seed = (uint64_t)v;
            break;
        case 'j': o->json = 1; break;
        case 'h': usage(stdout, argv[0]); exit(0);
        case 'V': lindy_cli_print_version("lindy-idm-check"); exit(0);
        default: usage(stderr, argv[0]); return -1;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "error: unexpected argument '%s'\n", argv[optind]);
        return -1;
    }
    if (!o->robot || !o->traj) {
        usage(stderr, argv[0]);
        return -1;
    }
    if (!lindy_params_find(o->robot)) {
        fprintf(stderr,
                "error: unknown robot '%s' (known: quattro, delta, three_rrr, orthoglide, five_bar, gough_stewart)\n",
                o->robot);
        return -1;
    }
    lindy_traj_spec_t spec;
    if (lindy_traj_thesis_spec(o->traj, &spec) != 0 || spec.type == LINDY_TRAJ_TYPE_HOLD) {
        fprintf(stderr, "error: unknown trajectory '%s' (known: square, halfcircle, circle)\n", o->traj);
        return -1;
    }
    if (lindy_params_find(o->robot)->free_rotation && spec.type != LINDY_TRAJ_TYPE_CIRCLE) {
        fprintf(stderr, "error: robot '%s' (a free rotation) plays the circle only\n", o->robot);
        return -1;
    }
    return 0;
}

/* Whether leg i's effort is a force: a slide's, a telescopic leg's. */
static int force(const lindy_robot_params_t *p, int i)
{
    return p->leg[i].type == LINDY_LEG_PRISM || p->leg[i].type == LINDY_LEG_SPS;
}

static void report(const options_t *o, const lindy_idm_check_t *r)
{
    if (o->json) {
        printf("{\"robot\": \"%s\", \"traj\": \"%s\", \"mass_frac\": %g, \"geometry_m\": %g, \"seed\": %llu, \"nrmse\": [",
               o->robot, o->traj, o->noise.mass_frac, o->noise.geometry_m, (unsigned long long)o->noise.seed);
        for (int i = 0; i < r->nleg; i++) printf("%s%.6g", i ? ", " : "", r->nrmse[i]);
        printf("], \"nrmse_max\": %.6g, \"nrmse_vs_applied\": [", r->nrmse_max);
        for (int i = 0; i < r->nleg; i++) printf("%s%.6g", i ? ", " : "", r->nrmse_vs_applied[i]);
        printf("], \"loop_violation_max_m\": %.6g, \"reference_resid_max\": %.3g, \"tracking_err_max_m\": %.6g, "
               "\"samples\": %ld}\n",
               r->loop_violation_max_m, r->reference_resid_max, r->tracking_err_max_m, r->samples);
        return;
    }
    printf("IDM check: robot %s, trajectory %s, mass_frac %g, geometry_m %g, %ld samples\n", o->robot, o->traj,
           o->noise.mass_frac, o->noise.geometry_m, r->samples);
    const lindy_robot_params_t *p = lindy_params_find(o->robot);
    for (int i = 0; i < r->nleg; i++) /* a slide's effort is a force */
        printf("  motor %d: NRMSE vs reference %.4f %%, vs applied %.4f %%, %s range %.3f .. %.3f %s\n", i + 1,
               100 * r->nrmse[i], 100 * r->nrmse_vs_applied[i], force(p, i) ? "force" : "torque",
               r->tau_min[i], r->tau_max[i], force(p, i) ? "N" : "Nm");
    printf("  max NRMSE %.4f %%, loop violation max %.3g m, tracking error max %.3g m\n", 100 * r->nrmse_max,
           r->loop_violation_max_m, r->tracking_err_max_m);
}

/* The motion on robots other than the Quattro (see the top of this file). */
static void robot_motion(const char *robot, lindy_traj_spec_t *spec)
{
    if (!strcmp(robot, "delta")) spec->theta_amp_rad = DELTA_THETA_AMP;
    if (!strcmp(robot, "gough_stewart")) {
        spec->size_m = LINDY_R(GOUGH_SIZE_M);
        spec->peak_speed_mps = LINDY_R(GOUGH_SPEED_MPS);
        spec->repeat = GOUGH_LAPS;
        spec->theta_amp_rad = LINDY_R(GOUGH_ROT_AMP);
        return;
    }
    const int three_rrr = !strcmp(robot, "three_rrr");
    if (!three_rrr && strcmp(robot, "five_bar")) return;
    spec->nplane = 1;
    spec->plane[0] = LINDY_TRAJ_PLANE_XY;
    spec->rotate_x_deg = 0;
    if (spec->type == LINDY_TRAJ_TYPE_SQUARE) return;
    spec->repeat = PLANAR_PASSES;
    if (!three_rrr) return;
    spec->size_m = LINDY_R(THREE_RRR_SIZE_M);
    spec->theta_amp_rad = LINDY_R(THREE_RRR_THETA_AMP);
}

int main(int argc, char **argv)
{
    options_t o;
    if (parse_args(argc, argv, &o) != 0) return 1;
    lindy_idm_check_t r;
    char err[512] = "";
    lindy_traj_spec_t spec;
    lindy_traj_thesis_spec(o.traj, &spec); /* a thesis motion: parse_args() checked the name */
    robot_motion(o.robot, &spec);
    if (lindy_idm_check_run(lindy_params_find(o.robot), &spec, &o.noise, &r, err, sizeof err) != 0) {
        fprintf(stderr, "error: %s\n", err);
        return 2;
    }
    report(&o, &r);
    return 0;
}
