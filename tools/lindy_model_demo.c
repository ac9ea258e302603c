/* lindy-model-demo: plays a reference trajectory through the ideal robot model.
 *
 *   lindy-model-demo --robot quattro --traj square [--dt 0.002] [--every N] [--csv]
 *
 * Trajectory "square" is the reference motion of thesis 4.1.4: a 0.08 m
 * square, 0.25 m/s and 1 m/s^2 at most, stopping at each corner, its plane
 * rotated 60 deg about the base x axis. It is centred on the robot's home
 * position and starts and ends at rest on its first corner,
 * home + R_x(60 deg) (-0.04, -0.04, 0); the move from home to that corner is
 * not part of the run. theta stays at the home value (no rotation).
 *
 * Every dt the tool evaluates the path, runs IKM + DKM1 + DKM2 and the linear
 * IDM (joint-side torques of the ideal model, no payload), and solves the
 * FKM back from the IKM joint angles, starting from the previous pose (from
 * home on the first step), to report the round-trip error. It prints a table
 * every N steps and a summary; --csv prints every step as CSV on stdout and
 * the summary on stderr.
 *
 * Exit status: 0 success, 1 bad usage, 2 a core call failed.
 */
#define _GNU_SOURCE /* getopt_long */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dyn/idm.h"
#include "kin/fkm.h"
#include "kin/kin.h"
#include "la/la.h"
#include "robot/model.h"
#include "robot/robot_params.h"
#include "traj/profile.h"

#define NCODES 8 /* status codes 0 .. -7 */

static const char *const k_robots[] = { "quattro", "delta", "five_bar", "three_rrr", "orthoglide" };
static const char *const k_trajs[] = { "square" };

typedef struct {
    const char *robot;
    const char *traj;
    double dt_s;
    long every;
    int csv;
    double side_m, vmax, amax, rot_x_deg;
} options_t;

typedef struct {
    long steps, ok_steps;
    double tau_max[LINDY_NQ_MAX], tau_sq[LINDY_NQ_MAX];
    double fkm_pos_max_m, fkm_th_max_rad;
    long fkm_iter_sum, fkm_iter_max, fkm_runs;
    long code_count[3][NCODES]; /* [kin, idm, fkm][-rc] */
    double first_fail_t;
} stats_t;

enum { CALL_KIN = 0, CALL_IDM = 1, CALL_FKM = 2 };
static const char *const k_call_names[] = { "kin_state", "idm", "fkm" };

/* Big structs live here, not on the stack. */
static lindy_model_t g_model;
static lindy_kin_t g_kin, g_kin_fkm;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_traj_path_t g_path;
static stats_t g_stats;

static void print_usage(FILE *f, const char *prg)
{
    fprintf(f,
            "Usage: %s --robot NAME --traj NAME [options]\n"
            "Plays a reference trajectory through the ideal robot model (IKM, DKM, IDM, FKM).\n\n"
            "  -r, --robot NAME    robot parameter set: quattro | delta | five_bar | three_rrr | orthoglide\n"
            "  -t, --traj NAME     trajectory: square (thesis 4.1.4), centred on home\n"
            "  -d, --dt SECONDS    sample period (default 0.002)\n"
            "  -n, --every N       print every N-th step in the table (default 25)\n"
            "  -c, --csv           every step as CSV on stdout, summary on stderr\n"
            "      --side M        square side (default 0.08)\n"
            "      --vmax MPS      peak speed (default 0.25)\n"
            "      --amax MPS2     peak acceleration (default 1)\n"
            "      --rot-x DEG     rotation of the square's plane about x (default 60)\n"
            "  -h, --help          this text\n"
            "      --version       the version line\n\n"
            "Exit status: 0 ok, 1 bad usage, 2 a core call failed.\n",
            prg);
}

static void list_names(FILE *f, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++) fprintf(f, "%s%s", i ? ", " : "", names[i]);
}

/** Finite double in [lo, hi]; prints the reason and returns -1 otherwise. */
static int parse_real(const char *opt, const char *s, double lo, double hi, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end != '\0' || !isfinite(v)) {
        fprintf(stderr, "error: --%s expects a number, got '%s'\n", opt, s);
        return -1;
    }
    if (v < lo || v > hi) {
        fprintf(stderr, "error: --%s must be in [%g, %g], got %g\n", opt, lo, hi, v);
        return -1;
    }
    *out = v;
    return 0;
}

static int parse_long(const char *opt, const char *s, long lo, long hi, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end != '\0' || v < lo || v > hi) {
        fprintf(stderr, "error: --%s expects an integer in [%ld, %ld], got '%s'\n", opt, lo, hi, s);
        return -1;
    }
    *out = v;
    return 0;
}

static int known(const char *name, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++) if (strcmp(name, names[i]) == 0) return 1;
    return 0;
}

/** 0 on success, 1 on bad usage, -1 when --help or --version was answered. */
static int parse_args(int argc, char **argv, options_t *o)
{
    enum { OPT_SIDE = 256, OPT_VMAX, OPT_AMAX, OPT_ROTX, OPT_VERSION };
    static const struct option longopts[] = {
        { "robot", required_argument, NULL, 'r' }, { "traj", required_argument, NULL, 't' },
        { "dt", required_argument, NULL, 'd' },    { "every", required_argument, NULL, 'n' },
        { "csv", no_argument, NULL, 'c' },         { "help", no_argument, NULL, 'h' },
        { "side", required_argument, NULL, OPT_SIDE }, { "vmax", required_argument, NULL, OPT_VMAX },
        { "amax", required_argument, NULL, OPT_AMAX }, { "rot-x", required_argument, NULL, OPT_ROTX },
        { "version", no_argument, NULL, OPT_VERSION }, { NULL, 0, NULL, 0 },
    };
    *o = (options_t){ .robot = NULL, .traj = NULL, .dt_s = 0.002, .every = 25, .csv = 0,
                      .side_m = 0.08, .vmax = 0.25, .amax = 1.0, .rot_x_deg = 60.0 };
    int c, bad = 0;
    while ((c = getopt_long(argc, argv, "r:t:d:n:ch", longopts, NULL)) != -1) {
        switch (c) {
        case 'r': o->robot = optarg; break;
        case 't': o->traj = optarg; break;
        case 'd': bad |= parse_real("dt", optarg, 1e-6, 1.0, &o->dt_s); break;
        case 'n': bad |= parse_long("every", optarg, 1, 1000000000L, &o->every); break;
        case 'c': o->csv = 1; break;
        case OPT_SIDE: bad |= parse_real("side", optarg, 1e-6, 1.0, &o->side_m); break;
        case OPT_VMAX: bad |= parse_real("vmax", optarg, 1e-6, 100.0, &o->vmax); break;
        case OPT_AMAX: bad |= parse_real("amax", optarg, 1e-6, 1000.0, &o->amax); break;
        case OPT_ROTX: bad |= parse_real("rot-x", optarg, -360.0, 360.0, &o->rot_x_deg); break;
        case 'h': print_usage(stdout, argv[0]); return -1;
        case OPT_VERSION: lindy_cli_print_version("lindy-model-demo"); return -1;
        default: print_usage(stderr, argv[0]); return 1;
        }
    }
    if (bad) return 1;
    if (optind < argc) {
        fprintf(stderr, "error: unexpected argument '%s'\n", argv[optind]);
        print_usage(stderr, argv[0]);
        return 1;
    }
    if (!o->robot || !o->traj) {
        fprintf(stderr, "error: --robot and --traj are required\n");
        print_usage(stderr, argv[0]);
        return 1;
    }
    if (!known(o->robot, k_robots, sizeof k_robots / sizeof k_robots[0]) || !lindy_params_find(o->robot)) {
        fprintf(stderr, "error: unknown robot '%s' (known: ", o->robot);
        list_names(stderr, k_robots, sizeof k_robots / sizeof k_robots[0]);
        fprintf(stderr, ")\n");
        return 1;
    }
    /* a planar robot holds z (robot_params.h, pose_mask): its square must lie in the x-y plane */
    if (!((lindy_params_find(o->robot)->pose_mask >> 2) & 1u) && fmod(o->rot_x_deg, 180.0) != 0.0) {
        fprintf(stderr, "error: the %s moves in the x-y plane only: the square needs --rot-x 0 (got %g)\n", o->robot,
                o->rot_x_deg);
        return 1;
    }
    if (!known(o->traj, k_trajs, sizeof k_trajs / sizeof k_trajs[0])) {
        fprintf(stderr, "error: unknown trajectory '%s' (known: ", o->traj);
        list_names(stderr, k_trajs, sizeof k_trajs / sizeof k_trajs[0]);
        fprintf(stderr, ")\n");
        return 1;
    }
    return 0;
}

static int setup(const options_t *o)
{
    lindy_model_err_t err;
    int rc = lindy_model_init(&g_model, lindy_params_find(o->robot), &err);
    if (rc) {
        fprintf(stderr, "error: model '%s' rejected: %s (%s, leg %d, nacelle %d)\n", o->robot,
                lindy_status_name(rc), err.what ? err.what : "?", err.leg, err.nacelle);
        return rc;
    }
    const lindy_real_t *home = g_model.p.home;
    const lindy_real_t centre[3] = { home[0], home[1], home[2] };
    rc = lindy_traj_square(&g_path, (lindy_real_t)o->side_m, (lindy_real_t)o->vmax, (lindy_real_t)o->amax,
                           (lindy_real_t)o->rot_x_deg, centre);
    if (rc) fprintf(stderr, "error: trajectory rejected: %s\n", lindy_status_name(rc));
    return rc;
}

static void note_code(int call, int rc, double t)
{
    int i = -rc;
    if (i < 0 || i >= NCODES) i = NCODES - 1;
    g_stats.code_count[call][i]++;
    if (rc && g_stats.first_fail_t < 0) g_stats.first_fail_t = t;
}

/** FKM of the current joint angles from guess; updates the round-trip statistics. */
static int fkm_roundtrip(const lindy_real_t pose[4], const lindy_real_t guess[4], double t, double *err_m)
{
    lindy_real_t back[4];
    lindy_fkm_info_t info;
    int rc = lindy_fkm(&g_model, g_kin.q, guess, NULL, &g_kin_fkm, &g_work, back, &info);
    note_code(CALL_FKM, rc, t);
    if (rc) return rc;
    double d[3] = { back[0] - pose[0], back[1] - pose[1], back[2] - pose[2] };
    *err_m = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double dth = fabs((double)back[3] - (double)pose[3]);
    if (*err_m > g_stats.fkm_pos_max_m) g_stats.fkm_pos_max_m = *err_m;
    if (dth > g_stats.fkm_th_max_rad) g_stats.fkm_th_max_rad = dth;
    g_stats.fkm_iter_sum += info.iterations;
    if (info.iterations > g_stats.fkm_iter_max) g_stats.fkm_iter_max = info.iterations;
    g_stats.fkm_runs++;
    return rc;
}

/** One sample: pose at t, models, statistics. Returns the first failing status. */
static int step(double t, lindy_real_t pose[4], const lindy_real_t guess[4], double *fkm_err_m)
{
    lindy_real_t p[3], v[3], a[3];
    int rc = lindy_traj_path_eval(p, v, a, &g_path, (lindy_real_t)t);
    if (rc) return rc;
    lindy_real_t pd[4] = { v[0], v[1], v[2], 0 }, pdd[4] = { a[0], a[1], a[2], 0 };
    pose[0] = p[0]; pose[1] = p[1]; pose[2] = p[2]; pose[3] = g_model.p.home[3];

    *fkm_err_m = NAN;
    rc = lindy_kin_state(&g_model, pose, pd, pdd, &g_kin);
    note_code(CALL_KIN, rc, t);
    if (rc) return rc;
    rc = lindy_idm(&g_model, &g_kin, &g_idm, &g_work);
    note_code(CALL_IDM, rc, t);
    if (rc) return rc;
    for (int i = 0; i < g_model.nleg; i++) {
        double tau = g_idm.tau[i];
        if (fabs(tau) > g_stats.tau_max[i]) g_stats.tau_max[i] = fabs(tau);
        g_stats.tau_sq[i] += tau * tau;
    }
    g_stats.ok_steps++;
    return fkm_roundtrip(pose, guess, t, fkm_err_m);
}

/* A slide's q is a length (shown in mm, m in CSV) and its effort a force; the others turn. */
static double q_shown(int i, int csv) { return g_model.act_force[i] ? (csv ? 1.0 : 1000.0) : 180.0 / 3.14159265358979323846; }
static const char *q_unit(int i, int csv) { return g_model.act_force[i] ? (csv ? "m" : "mm") : "deg"; }
static const char *tau_unit(int i, int csv) { return g_model.act_force[i] ? "N" : (csv ? "nm" : "Nm"); }

static void print_header(const options_t *o)
{
    int nq = g_model.nleg;
    if (o->csv) {
        printf("t_s,x_m,y_m,z_m,theta_rad");
        for (int i = 0; i < nq; i++) printf(",q%d_%s", i + 1, q_unit(i, 1));
        for (int i = 0; i < nq; i++) printf(",tau%d_%s", i + 1, tau_unit(i, 1));
        printf(",fkm_err_m,status\n");
        return;
    }
    printf("robot %s, trajectory %s (thesis 4.1.4): side %.4g m, vmax %.4g m/s, amax %.4g m/s^2, "
           "rot_x %.4g deg, dt %.4g s\n",
           g_model.p.name, o->traj, o->side_m, o->vmax, o->amax, o->rot_x_deg, o->dt_s);
    printf("%7s %9s %9s %9s", "t[s]", "x[m]", "y[m]", "z[m]");
    char col[24];
    for (int i = 0; i < nq; i++) {
        snprintf(col, sizeof col, "q%d[%s]", i + 1, q_unit(i, 0));
        printf(" %9s", col);
    }
    for (int i = 0; i < nq; i++) {
        snprintf(col, sizeof col, "tau%d[%s]", i + 1, tau_unit(i, 0));
        printf(" %9s", col);
    }
    printf("\n");
}

static void print_row(const options_t *o, double t, const lindy_real_t pose[4], double fkm_err_m, int rc)
{
    int nq = g_model.nleg;
    if (o->csv) {
        printf("%.6f,%.9f,%.9f,%.9f,%.9f", t, pose[0], pose[1], pose[2], pose[3]);
        for (int i = 0; i < nq; i++) printf(",%.9f", rc ? NAN : g_kin.q[i] * q_shown(i, 1));
        for (int i = 0; i < nq; i++) printf(",%.9f", rc ? NAN : g_idm.tau[i]);
        printf(",%.3e,%s\n", fkm_err_m, lindy_status_name(rc));
        return;
    }
    printf("%7.3f %9.5f %9.5f %9.5f", t, pose[0], pose[1], pose[2]);
    if (rc) {
        printf("   failed: %s\n", lindy_status_name(rc));
        return;
    }
    for (int i = 0; i < nq; i++) printf(" %9.4f", g_kin.q[i] * q_shown(i, 0));
    for (int i = 0; i < nq; i++) printf(" %9.4f", g_idm.tau[i]);
    printf("\n");
}

static long print_codes(FILE *f)
{
    long failures = 0;
    for (int c = 0; c < 3; c++)
        for (int i = 1; i < NCODES; i++) {
            long n = g_stats.code_count[c][i];
            if (!n) continue;
            fprintf(f, "  %-10s %-18s %ld\n", k_call_names[c], lindy_status_name(-i), n);
            failures += n;
        }
    return failures;
}

static long print_summary(FILE *f, const options_t *o)
{
    int nq = g_model.nleg;
    double T = lindy_traj_path_duration(&g_path);
    fprintf(f, "summary: robot %s, trajectory %s, duration %.4f s, %ld steps of %.4g s, %ld fully evaluated\n",
            g_model.p.name, o->traj, T, g_stats.steps, o->dt_s, g_stats.ok_steps);
    double n = g_stats.ok_steps > 0 ? (double)g_stats.ok_steps : 1.0;
    fprintf(f, "  %-22s", g_model.act_force[0] ? "max |tau| [N]" : "max |tau| [Nm]");
    for (int i = 0; i < nq; i++) fprintf(f, " %9.4f", g_stats.tau_max[i]);
    fprintf(f, "\n  %-22s", g_model.act_force[0] ? "rms tau [N]" : "rms tau [Nm]");
    for (int i = 0; i < nq; i++) fprintf(f, " %9.4f", sqrt(g_stats.tau_sq[i] / n));
    fprintf(f, "\n  fkm round trip: max position error %.3e m, max theta error %.3e rad, "
               "iterations mean %.2f max %ld over %ld solves\n",
            g_stats.fkm_pos_max_m, g_stats.fkm_th_max_rad,
            g_stats.fkm_runs ? (double)g_stats.fkm_iter_sum / (double)g_stats.fkm_runs : 0.0, g_stats.fkm_iter_max,
            g_stats.fkm_runs);
    fprintf(f, "  core errors:");
    long failures = 0;
    for (int c = 0; c < 3; c++) for (int i = 1; i < NCODES; i++) failures += g_stats.code_count[c][i];
    if (!failures) {
        fprintf(f, " none\n");
        return 0;
    }
    fprintf(f, " %ld (first at t = %.4f s)\n", failures, g_stats.first_fail_t);
    return print_codes(f);
}

static long run(const options_t *o)
{
    double T = lindy_traj_path_duration(&g_path);
    long nstep = (long)ceil(T / o->dt_s - 1e-9);
    lindy_real_t pose[4], guess[4];
    memcpy(guess, g_model.p.home, sizeof guess);
    g_stats.first_fail_t = -1;
    print_header(o);
    for (long k = 0; k <= nstep; k++) {
        /* the last sample sits exactly on the end, so the run ends at rest */
        double t = k == nstep ? T : (double)k * o->dt_s, fkm_err = NAN;
        int rc = step(t, pose, guess, &fkm_err);
        g_stats.steps++;
        if (rc == LINDY_OK || rc == LINDY_ERR_NOT_CONVERGED) memcpy(guess, pose, sizeof guess);
        if (o->csv || k % o->every == 0 || k == nstep) print_row(o, t, pose, fkm_err, rc);
    }
    return print_summary(o->csv ? stderr : stdout, o);
}

int main(int argc, char **argv)
{
    options_t o;
    int prc = parse_args(argc, argv, &o);
    if (prc < 0) return 0;
    if (prc > 0) return 1;
    if (setup(&o)) return 2;
    long failures = run(&o);
    if (fflush(stdout) != 0) {
        perror("stdout");
        return 2;
    }
    return failures ? 2 : 0;
}
