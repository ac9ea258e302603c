/* lindy-identify: the dynamic parameters of the robot from a run through the
 * HIL stack (issue 18; the thesis's objective 4, with the IDM written
 * Gamma = Y pi, core/dyn/regressor.h, and the observation matrix of (1.75)).
 *
 *   lindy-identify SCENARIO.ini --out DIR [--seed N] [--quiet] [--set SECTION.KEY=VALUE]...
 *
 * 1. The excitation (tools/identify/ident_excite.h): seeded waypoint paths
 *    in the workspace, within the drives' torque, the best conditioned base
 *    regressor of them.
 * 2. The run: the excitation as the scenario's motion (its [noise], [plant],
 *    [camera] go along: the plant's masses, friction and payload perturbed,
 *    the controller on its nominal model, in joint space on the encoders),
 *    through lindy-run --lockstep (plant, CAN drives, lindy-ctl) into
 *    DIR/excite.
 * 3. The data (ident_data.h): the drives' position and torque actual of each
 *    RUN cycle from the telemetry, the pose by the encoders' forward
 *    kinematics, filtered and differentiated zero-phase (ident_signal.h), the
 *    observer's state beside it; each drive's torque actual at its own
 *    refresh instants (TPDO2, every 4th SYNC), the state's shift against it
 *    (quarter cycles) chosen by the fit's residual. The rows of a motor
 *    turning slower than vmin_radps (0.3) are left out of the fit: about
 *    the velocity reversals the plant's dry friction (MuJoCo's frictionloss,
 *    stiction) and the IDM's smoothed Coulomb law (README, departure 3)
 *    differ most, and fitted there the friction parameters absorb it (on
 *    identify-payload.ini, seeds 1 and 3: the closed loop on the identified
 *    set tracked 1.17 and 1.29x the exact parameters' error with every row,
 *    0.88 and 0.89x without those; the validation's NRMSE 0.35 -> 0.34 %,
 *    0.46 -> 0.43 %).
 * 4. The estimate (ident_ls.h): weighted least squares on the base
 *    parameters (their condition number, standard deviations and the
 *    residual's sigma per motor), then the parameter set: by default
 *    (method = map) the bounded maximum a posteriori estimate with a prior
 *    about the nominal set as wide as the stated uncertainty (prior_body_frac
 *    0.087 and prior_friction_frac 0.17: the standard deviations of the
 *    issue's +-15 % and +-30 %, uniform); method = project the feasible set
 *    nearest the nominal one that reproduces the WLS's base parameters. On
 *    identify-payload.ini (seed 1, every row fitted) both predict the
 *    validation's torques alike (NRMSE 0.35 and 0.37 %), and the closed
 *    loop on the MAP set tracked 1.17x the exact parameters' mean error
 *    against the projection's 1.51x: the plant's
 *    torques differ from any IDM's by some 0.25 Nm rms (the truth's own
 *    NRMSE, 0.36 %), which a fit free in every base direction absorbs into
 *    the friction and the prior holds back. DIR/params.ini
 *    (hal/conf/conf_params.h).
 * 5. Validation: a Lissajous motion with the tool turning (not the
 *    excitation), run on the nominal model, the torques predicted by the
 *    nominal and the identified sets on the plant's exact motion against the
 *    torques it applied (NRMSE per motor, (4.18)); then the same motion in
 *    closed loop with --params DIR/params.ini and with the plant's own
 *    parameters (DIR/truth.ini), and their tracking errors compared.
 * The plant's truth (ident_truth.h) is read from its configuration only to
 * report and for that last comparison.
 * Writes DIR/params.ini, DIR/truth.ini, DIR/identify.json, DIR/validation.csv
 * and DIR/validation.png. Exit 0 identified; 1 bad usage or scenario; 2 a run
 * or the estimation failed (a degenerate excitation, a set the model cannot
 * hold; the reason printed); 3 the plot could not be written.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "conf/conf_ini.h"
#include "conf/conf_params.h"
#include "conf/conf_set.h"
#include "conf/conf_text.h"
#include "ctl/ctl_config.h"
#include "identify/ident_data.h"
#include "identify/ident_excite.h"
#include "identify/ident_ls.h"
#include "identify/ident_report.h"
#include "identify/ident_run.h"
#include "identify/ident_truth.h"
#include "plant_config.h"
#include "replay/replay_log.h"

#define PATH_MAX_OUT 900
#define TEXT_MAX (LINDY_CFG_FILE_MAX + 8192)
/* The validation motion: the unseen-lissajous scenario's figure, the tool turning. */
#define VALIDATION_TRAJ                                                                                                        \
    "type = lissajous\nsize_m = 0.16\nfreq_ratio = 2 3\ntheta_amp_rad = 0.4\npeak_speed_mps = 1.5\npeak_accel_mps2 = 30\n"
/* Samples dropped at each end of a run's RUN stretch: the filter's edges (3 periods of a 20 Hz cutoff). */
#define SKIP_SAMPLES 75
#define SHIFT_MAX_QUARTERS 4

typedef struct {
    const char *scenario, *out;
    long long seed;
    int quiet;
    const char *sets[LINDY_CFG_SET_MAX]; /* --set, applied to the scenario's text in order */
    int nsets;
} options_t;

typedef struct {
    char *copy;
    size_t cap;
    char name[LINDY_CFG_NAME_MAX + 1], robot[32];
    uint64_t seed;
    double cutoff_hz, prior_body, prior_friction, vmin;
    int method_map;
    ident_excite_opts_t ex;
    char ctl[8192], obs[8192];
    int in_copy;
} scen_t;

static lindy_model_t g_model;
static lindy_regr_layout_t g_lay;
static lindy_regr_base_t g_base;
static ident_excite_t g_ex;
static ident_fit_t g_fit;
static ident_feasible_t g_fe;
static lindy_replay_log_t g_log;
static char g_text[LINDY_CFG_FILE_MAX + 2];
static double g_vmin; /* [identification] vmin_radps */

static void usage(FILE *f)
{
    fprintf(f, "usage: lindy-identify SCENARIO.ini --out DIR [--seed N] [--quiet] [--set SECTION.KEY=VALUE]...\n"
               "  identifies the robot's dynamic parameters (the IDM's, core/dyn/regressor.h) through lindy-run: an exciting\n"
               "  motion chosen for the regressor's condition number, the drives' torque and position actual, weighted least\n"
               "  squares on the base parameters with physical feasibility, then a validation motion.\n"
               "  SCENARIO's [noise], [plant], [camera] go to the runs (the plant's perturbed masses, friction, payload);\n"
               "  [controller], [observer] keys to the controller; [identification]: cutoff_hz (180), vmin_radps (0.3),\n"
               "  method (map |\n"
               "  project), prior_body_frac (0.087), prior_friction_frac (0.17) (tools/identify/ident_ls.h), candidates (8),\n"
               "  points (24), box_frac, theta_frac, speed_mps, accel_mps2, jerk_mps3, theta_speed_radps,\n"
               "  theta_accel_radps2, theta_jerk_radps3, torque_frac (tools/identify/ident_excite.h).\n"
               "  --out DIR   writes DIR/params.ini (for lindy-ctl / lindy-run --params), DIR/identify.json,\n"
               "              DIR/validation.csv, DIR/validation.png, DIR/truth.ini, and the runs in DIR/excite, DIR/valid-*\n"
               "  --seed N    the runs' seed (default: the scenario's): the plant's perturbation and the candidates\n"
               "  --quiet     no progress lines\n"
               "  --set SECTION.KEY=VALUE  one key of the scenario changed (hal/conf/conf_set.h), repeatable\n"
               "  --help, --version\n"
               "Exit status: 0 identified; 1 bad usage or scenario; 2 a run or the estimation failed (a degenerate\n"
               "excitation, parameters the model cannot hold; the reason on stderr); 3 the plot could not be written.\n");
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = { { "out", required_argument, 0, 'o' }, { "seed", required_argument, 0, 's' },
                                        { "quiet", no_argument, 0, 'q' },      { "help", no_argument, 0, 'h' },
                                        { "version", no_argument, 0, 'V' },    { "set", required_argument, 0, 'S' },
                                        { 0, 0, 0, 0 } };
    memset(o, 0, sizeof *o);
    o->seed = -1;
    int c;
    while ((c = getopt_long(argc, argv, "h", lo, NULL)) != -1) {
        switch (c) {
        case 'o': o->out = optarg; break;
        case 's': {
            char *end;
            errno = 0;
            o->seed = strtoll(optarg, &end, 10);
            if (errno || *end || o->seed < 0 || end == optarg) {
                fprintf(stderr, "lindy-identify: --seed '%s': expected an integer >= 0\n", optarg);
                return 1;
            }
            break;
        }
        case 'q': o->quiet = 1; break;
        case 'S':
            if (o->nsets == LINDY_CFG_SET_MAX) {
                fprintf(stderr, "lindy-identify: more than %d --set options\n", LINDY_CFG_SET_MAX);
                return 1;
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 'h': usage(stdout); exit(0);
        case 'V': lindy_cli_print_version("lindy-identify"); exit(0);
        default: usage(stderr); return 1;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 1;
    }
    o->scenario = argv[optind];
    if (!o->out || !o->out[0] || strlen(o->out) > PATH_MAX_OUT) {
        fprintf(stderr, "lindy-identify: --out DIR is required (at most %d characters)\n", PATH_MAX_OUT);
        return 1;
    }
    return 0;
}

//---------------------------------------------------------------- the scenario

static int on_section(void *user, const char *section, int line, char *err, size_t errsz)
{
    scen_t *s = user;
    (void)line;
    s->in_copy = 0;
    if (!strcmp(section, "identification") || !strcmp(section, "scenario") || !strcmp(section, "trajectory") ||
        !strcmp(section, "controller") || !strcmp(section, "observer"))
        return 0;
    if (!strncmp(section, "fault.", 6))
        return lindy_cfg_fail(err, errsz, "[%s]: an identification run injects no faults (its data would be the fault's)", section);
    if (!lindy_cfg_section_owner(section))
        return lindy_cfg_fail(err, errsz, "unknown section [%s] (known: identification, %s)", section, LINDY_CFG_SECTIONS);
    s->in_copy = 1;
    return lindy_cfg_text_add_section(s->copy, s->cap, section) ? lindy_cfg_fail(err, errsz, "too long") : 0;
}

static int on_key(void *user, const char *section, const char *key, const char *value, int line, char *err, size_t errsz)
{
    scen_t *s = user;
    (void)line;
    double v;
    if (!strcmp(section, "identification")) {
        if (!strcmp(key, "cutoff_hz")) {
            if (lindy_cfg_number(value, &v) || !(v >= 1 && v <= 240))
                return lindy_cfg_fail(err, errsz, "[identification] cutoff_hz = '%s': expected a number in [1, 240]", value);
            s->cutoff_hz = v;
            return 0;
        }
        if (!strcmp(key, "prior_body_frac") || !strcmp(key, "prior_friction_frac")) {
            if (lindy_cfg_number(value, &v) || !(v > 0 && v <= 1e3))
                return lindy_cfg_fail(err, errsz, "[identification] %s = '%s': expected a number in (0, 1000]", key, value);
            *(!strcmp(key, "prior_body_frac") ? &s->prior_body : &s->prior_friction) = v;
            return 0;
        }
        if (!strcmp(key, "vmin_radps")) {
            if (lindy_cfg_number(value, &v) || !(v >= 0 && v <= 10))
                return lindy_cfg_fail(err, errsz, "[identification] vmin_radps = '%s': expected a number in [0, 10]", value);
            s->vmin = v;
            return 0;
        }
        if (!strcmp(key, "method")) {
            if (strcmp(value, "map") && strcmp(value, "project"))
                return lindy_cfg_fail(err, errsz, "[identification] method = '%s': expected map or project", value);
            s->method_map = !strcmp(value, "map");
            return 0;
        }
        const int rc = ident_excite_set(&s->ex, key, value, err, errsz);
        if (rc == 1)
            return lindy_cfg_fail(err, errsz, "[identification] %s: unknown key (known: cutoff_hz, vmin_radps, method, prior_body_frac, prior_friction_frac, candidates, points, box_frac, "
                                              "theta_frac, speed_mps, accel_mps2, jerk_mps3, theta_speed_radps, "
                                              "theta_accel_radps2, theta_jerk_radps3, torque_frac)", key);
        return rc;
    }
    if (!strcmp(section, "scenario")) {
        if (!strcmp(key, "name")) snprintf(s->name, sizeof s->name, "%s", value);
        else if (!strcmp(key, "robot")) snprintf(s->robot, sizeof s->robot, "%s", value);
        else if (!strcmp(key, "seed")) {
            if (lindy_cfg_number(value, &v) || v < 0 || v != floor(v) || v > 9.007199254740992e15)
                return lindy_cfg_fail(err, errsz, "[scenario] seed = '%s': expected an integer >= 0", value);
            s->seed = (uint64_t)v;
        }
        return 0; /* duration_s: the motions set their own */
    }
    /* the excitation runs in joint space, the validation in the scenario's: space is set per run */
    if (!strcmp(section, "controller"))
        return strcmp(key, "space") && lindy_cfg_text_add_key(s->ctl, sizeof s->ctl, key, value) ? lindy_cfg_fail(err, errsz, "too long") : 0;
    if (!strcmp(section, "observer"))
        return lindy_cfg_text_add_key(s->obs, sizeof s->obs, key, value) ? lindy_cfg_fail(err, errsz, "too long") : 0;
    if (!s->in_copy) return 0; /* [trajectory]: replaced by the excitation and the validation motions */
    return lindy_cfg_text_add_key(s->copy, s->cap, key, value) ? lindy_cfg_fail(err, errsz, "too long") : 0;
}

static int read_scenario(const char *path, const options_t *o, scen_t *s)
{
    char err[1024];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "identification");
    snprintf(s->robot, sizeof s->robot, "quattro");
    s->seed = 1;
    s->cutoff_hz = 180;
    s->method_map = 1;
    s->vmin = 0.3;
    s->prior_body = 0.15 / sqrt(3.0);
    s->prior_friction = 0.30 / sqrt(3.0);
    ident_excite_defaults(&s->ex);
    s->cap = TEXT_MAX;
    s->copy = malloc(s->cap);
    if (!s->copy) {
        fprintf(stderr, "lindy-identify: out of memory\n");
        return 1;
    }
    s->copy[0] = 0;
    char name[PATH_MAX_OUT + 32];
    if (lindy_cfg_read_with_sets(path, o->sets, o->nsets, g_text, name, sizeof name, err, sizeof err)) {
        fprintf(stderr, "lindy-identify: %s\n", err);
        return 1;
    }
    const lindy_ini_handler_t h = { on_section, on_key };
    if (lindy_ini_parse(g_text, name, &h, s, err, sizeof err)) {
        fprintf(stderr, "lindy-identify: %s\n", err);
        return 1;
    }
    return 0;
}

/* The motion's duration as the controller plans it. 0, or -1. */
static int motion_s(const char *traj, double *out)
{
    ident_cand_t c;
    if (ident_excite_score(&g_model, &g_lay, &g_base, traj, 1.0, &c) && !isfinite(c.duration_s)) return -1;
    if (!(c.duration_s > 0)) {
        fprintf(stderr, "lindy-identify: a motion is refused: %s\n", c.why);
        return -1;
    }
    *out = c.duration_s;
    return 0;
}

/* A run's scenario: the motion, the controller space, the user's sections. 0, or -1. */
static int write_scenario(const char *path, const scen_t *sc, const char *label, const char *traj, const char *space)
{
    double traj_s;
    if (motion_s(traj, &traj_s)) return -1;
    const double duration = lindy_ctl_plan_max_s(0, 0.2, 0.2, traj_s, &g_model.p) + 0.1;
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const int bad = fprintf(f,
                            "; written by lindy-identify: %s\n[scenario]\nname = %s-%s\nrobot = %s\nduration_s = %.3f\nseed = %llu\n\n"
                            "[trajectory]\n%s\n[controller]\n%s%s%s\n[observer]\n%s%s",
                            label, sc->name, label, sc->robot, duration, (unsigned long long)sc->seed, traj,
                            space ? "space = " : "", space ? space : "", space ? "\n" : "", sc->ctl, sc->obs) < 0 ||
                    fputs(sc->copy, f) < 0;
    return (fclose(f) || bad) ? -1 : 0;
}

//---------------------------------------------------------------- the runs

static int read_log(const char *run_dir, ident_data_t *d, double cutoff_hz)
{
    char path[PATH_MAX_OUT + 128], err[1024];
    snprintf(path, sizeof path, "%s/run.lcmlog", run_dir);
    lindy_replay_log_free(&g_log);
    if (lindy_replay_log_read(&g_log, path, g_model.p.camera.width_px, g_model.p.camera.height_px, err, sizeof err) ||
        ident_data_read(&g_log, &g_model, cutoff_hz, d, err, sizeof err)) {
        fprintf(stderr, "lindy-identify: %s: %s\n", path, err);
        return -1;
    }
    return 0;
}

//---------------------------------------------------------------- main

static double wall_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int write_params(const char *path, const double *pi, const char *note)
{
    lindy_real_t v[LINDY_REGR_MAX_NP];
    for (int j = 0; j < g_lay.np; j++) v[j] = (lindy_real_t)pi[j];
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const int bad = lindy_conf_params_write(f, &g_model, g_model.p.name, v, note);
    return (fclose(f) || bad) ? -1 : 0;
}

/* The excitation's fit at the torque's refresh instants, the state shifted by the quarter cycle of least
 * residual (the torque a drive reports stands for the period after its sample, the encoders for their
 * instant). 0, or an exit status. */
static int fit_excitation(const ident_data_t *d, ident_stack_t *s, double *shift, char *err, int errsz)
{
    double best = HUGE_VAL;
    *shift = 0;
    for (int l = -SHIFT_MAX_QUARTERS; l <= SHIFT_MAX_QUARTERS; l++) {
        if (ident_stack_build(&g_model, &g_lay, d->n, d->x, d->xd, d->xdd, d->tau_raw, d->fresh, 0.25 * l, g_vmin, SKIP_SAMPLES, s, err, errsz) ||
            ident_wls(s, &g_base, &g_fit, err, errsz))
            return 2;
        double ss = 0;
        for (int q = 0; q < s->nq; q++) ss += g_fit.rms_resid[q] * g_fit.rms_resid[q];
        if (ss < best) {
            best = ss;
            *shift = 0.25 * l;
        }
        ident_stack_free(s);
    }
    if (ident_stack_build(&g_model, &g_lay, d->n, d->x, d->xd, d->xdd, d->tau_raw, d->fresh, *shift, g_vmin, SKIP_SAMPLES, s, err, errsz))
        return 2;
    return ident_wls(s, &g_base, &g_fit, err, errsz) ? 2 : 0;
}

int main(int argc, char **argv)
{
    static options_t o;
    static scen_t sc;
    static ident_report_t rep;
    static double pi_nom[LINDY_REGR_MAX_NP], pi_truth[LINDY_REGR_MAX_NP];
    if (parse_args(argc, argv, &o) || read_scenario(o.scenario, &o, &sc)) return 1;
    if (o.seed >= 0) sc.seed = (uint64_t)o.seed;
    g_vmin = sc.vmin;
    const double w0 = wall_now();
    const lindy_robot_params_t *p = lindy_params_find(sc.robot);
    if (!p || lindy_model_init(&g_model, p, NULL) != LINDY_OK || lindy_regr_layout(&g_model, &g_lay) != LINDY_OK) {
        fprintf(stderr, "lindy-identify: %s: robot '%s' is not supported\n", o.scenario, sc.robot);
        return 1;
    }
    char err[1024];
    if (ident_base_structural(&g_model, &g_lay, 200, 7, &g_base) != LINDY_OK) {
        fprintf(stderr, "lindy-identify: the base parameters of robot '%s' cannot be found\n", sc.robot);
        return 2;
    }
    lindy_real_t nom[LINDY_REGR_MAX_NP];
    lindy_regr_pack(&g_model, &g_lay, nom);
    for (int j = 0; j < g_lay.np; j++) pi_nom[j] = nom[j];
    /* 1. the excitation */
    if (ident_excite_choose(&g_model, &g_lay, &g_base, &sc.ex, sc.seed, &g_ex, err, sizeof err)) {
        fprintf(stderr, "lindy-identify: %s: %s\n", o.scenario, err);
        return 1;
    }
    if (!o.quiet)
        fprintf(stderr, "lindy-identify: excitation %d of %d candidates, condition number %.4g, %.2f s, torques to %.2f of peak\n",
                g_ex.chosen + 1, g_ex.ncand, g_ex.cand[g_ex.chosen].cond, g_ex.cand[g_ex.chosen].duration_s,
                g_ex.cand[g_ex.chosen].torque_frac);
    struct stat st;
    if (!(stat(o.out, &st) == 0 ? S_ISDIR(st.st_mode) : mkdir(o.out, 0777) == 0)) {
        fprintf(stderr, "lindy-identify: cannot create %s\n", o.out);
        return 2;
    }
    char ex_scen[PATH_MAX_OUT + 64], va_scen[PATH_MAX_OUT + 64], ex_dir[PATH_MAX_OUT + 64], path[PATH_MAX_OUT + 128];
    char params[PATH_MAX_OUT + 64], truth_ini[PATH_MAX_OUT + 64];
    snprintf(ex_scen, sizeof ex_scen, "%s/excite.ini", o.out);
    snprintf(va_scen, sizeof va_scen, "%s/validate.ini", o.out);
    snprintf(ex_dir, sizeof ex_dir, "%s/excite", o.out);
    snprintf(params, sizeof params, "%s/params.ini", o.out);
    snprintf(truth_ini, sizeof truth_ini, "%s/truth.ini", o.out);
    if (write_scenario(ex_scen, &sc, "excitation", g_ex.traj, "joint") || write_scenario(va_scen, &sc, "validation", VALIDATION_TRAJ, NULL)) {
        fprintf(stderr, "lindy-identify: cannot write %s or %s\n", ex_scen, va_scen);
        return 2;
    }
    /* the plant's truth, from the configuration the runs' plant reads */
    static lindy_plant_config_t pc;
    lindy_plant_config_defaults(&pc);
    int have_truth = lindy_cfg_read_file(ex_scen, g_text, err, sizeof err) == 0 &&
                     lindy_plant_config_load_string(&pc, g_text, ex_scen, err, sizeof err) == 0;
    if (have_truth) {
        pc.noise.seed = sc.seed;
        have_truth = ident_truth(&g_model, &g_lay, &pc.noise, pi_truth, err, sizeof err) == 0;
    }
    if (!have_truth) fprintf(stderr, "lindy-identify: the plant's truth is not reported: %s\n", err);
    /* 2. the excitation run */
    int rc = ident_run_hil(ex_scen, ex_dir, NULL, (unsigned long long)sc.seed, o.quiet, "the excitation on the nominal model");
    if (rc) {
        fprintf(stderr, "lindy-identify: lindy-run failed on the excitation (exit %d): see %s.log\n", rc, ex_dir);
        return rc == 1 ? 1 : 2;
    }
    /* 3-4. the data and the estimate */
    static ident_data_t d;
    static ident_stack_t s, sx;
    if (read_log(ex_dir, &d, sc.cutoff_hz)) return 2;
    double shift = 0;
    if ((rc = fit_excitation(&d, &s, &shift, err, sizeof err)) ||
        (sc.method_map ? ident_map(&s, &g_model, &g_lay, &g_base, &g_fit, pi_nom, sc.prior_body, sc.prior_friction, &g_fe, err, sizeof err)
                       : ident_feasible(&g_model, &g_lay, &g_base, &g_fit, pi_nom, &g_fe, err, sizeof err))) {
        fprintf(stderr, "lindy-identify: %s\n", err);
        return 2;
    }
    if (!g_fe.physical) {
        fprintf(stderr, "lindy-identify: the identified set is not physical (a negative central moment or a mass centre off its "
                        "element): not written\n");
        return 2;
    }
    char note[PATH_MAX_OUT + 200];
    snprintf(note, sizeof note, "lindy-identify %s, seed %llu: %d base parameters, condition number %.4g", o.scenario,
             (unsigned long long)sc.seed, g_base.rank, g_fit.cond);
    if (write_params(params, g_fe.pi, note) ||
        (have_truth && write_params(truth_ini, pi_truth, "the plant's own parameters (lindy-identify, for comparison only)"))) {
        fprintf(stderr, "lindy-identify: cannot write %s\n", params);
        return 2;
    }
    /* the excitation's own exact torques, the fit's check */
    double pm[4];
    if (ident_stack_build(&g_model, &g_lay, d.n, d.gx, d.gxd, d.gxdd, d.gtau, NULL, 0, 0, SKIP_SAMPLES, &sx, err, sizeof err)) return 2;
    rep.fit_nom_max = ident_nrmse(&sx, pi_nom, pm);
    rep.fit_id_max = ident_nrmse(&sx, g_fe.pi, pm);
    ident_stack_free(&sx);
    rep.samples = d.n - 2 * SKIP_SAMPLES;
    rep.obs_rms_m = d.obs_rms_m;
    rep.obs_rms_rad = d.obs_rms_rad;
    rep.fkm_rms_m = d.fkm_rms_m;
    rep.dropped_after_gap = d.dropped_after_gap;
    if (d.dropped_after_gap && !o.quiet)
        fprintf(stderr, "lindy-identify: a cycle of the excitation is missing from the log: the %ld RUN cycles after it are not used\n",
                d.dropped_after_gap);
    ident_stack_free(&s);
    ident_data_free(&d);
    /* 5. validation */
    static const char *const vname[3] = { "valid-nominal", "valid-identified", "valid-exact" };
    ident_track_t *tr[3] = { &rep.track_nom, &rep.track_id, &rep.track_exact };
    for (int v = 0; v < 3; v++) {
        char vdir[PATH_MAX_OUT + 64];
        snprintf(vdir, sizeof vdir, "%s/%s", o.out, vname[v]);
        if (v == 2 && !have_truth) {
            ident_track_read("", -1, tr[v]);
            continue;
        }
        rc = ident_run_hil(va_scen, vdir, v == 0 ? NULL : v == 1 ? params : truth_ini, (unsigned long long)sc.seed, o.quiet, vname[v]);
        snprintf(path, sizeof path, "%s/metrics.json", vdir);
        ident_track_read(path, rc, tr[v]);
        if (v == 0 && rc) {
            fprintf(stderr, "lindy-identify: lindy-run failed on the validation (exit %d): see %s.log\n", rc, vdir);
            return 2;
        }
    }
    snprintf(path, sizeof path, "%s/%s", o.out, vname[0]);
    if (read_log(path, &d, sc.cutoff_hz) ||
        ident_stack_build(&g_model, &g_lay, d.n, d.gx, d.gxd, d.gxdd, d.gtau, NULL, 0, 0, SKIP_SAMPLES, &sx, err, sizeof err) ||
        ident_stack_build(&g_model, &g_lay, d.n, d.x, d.xd, d.xdd, d.tau_raw, d.fresh, shift, 0, SKIP_SAMPLES, &s, err, sizeof err)) {
        fprintf(stderr, "lindy-identify: the validation's data: %s\n", err);
        return 2;
    }
    rep.nrmse_nom_max = ident_nrmse(&sx, pi_nom, rep.nrmse_nom);
    rep.nrmse_id_max = ident_nrmse(&sx, g_fe.pi, rep.nrmse_id);
    rep.nrmse_truth_max = have_truth ? ident_nrmse(&sx, pi_truth, rep.nrmse_truth) : NAN;
    if (!have_truth)
        for (int q = 0; q < 4; q++) rep.nrmse_truth[q] = NAN;
    rep.meas_nom_max = ident_nrmse(&s, pi_nom, rep.meas_nom);
    rep.meas_id_max = ident_nrmse(&s, g_fe.pi, rep.meas_id);
    snprintf(path, sizeof path, "%s/validation.csv", o.out);
    if (ident_report_csv(path, &sx, &s, pi_nom, g_fe.pi, d.h)) {
        fprintf(stderr, "lindy-identify: cannot write %s\n", path);
        return 2;
    }
    rep.scenario = o.scenario;
    rep.robot = sc.robot;
    rep.seed = (unsigned long long)sc.seed;
    rep.lay = &g_lay;
    rep.base = &g_base;
    rep.ex = &g_ex;
    rep.fit = &g_fit;
    rep.fe = &g_fe;
    rep.pi_nom = pi_nom;
    rep.pi_truth = have_truth ? pi_truth : NULL;
    rep.cutoff_hz = sc.cutoff_hz;
    rep.shift = shift;
    rep.vmin = sc.vmin;
    rep.method = sc.method_map ? "map" : "project";
    rep.prior_body = sc.prior_body;
    rep.prior_friction = sc.prior_friction;
    rep.tau_period = d.tau_period;
    rep.skip = SKIP_SAMPLES;
    rep.wall_s = wall_now() - w0;
    snprintf(path, sizeof path, "%s/identify.json", o.out);
    if (ident_report_json(path, &rep)) {
        fprintf(stderr, "lindy-identify: cannot write %s\n", path);
        return 2;
    }
    printf("lindy-identify: %d base parameters of %d, condition number %.4g (planned %.4g), state shift %+.2f cycle, torque actual every %d cycles\n",
           g_base.rank, g_lay.np, g_fit.cond, g_ex.cand[g_ex.chosen].cond, shift, d.tau_period);
    printf("  validation NRMSE against the plant's torques: nominal %.4f, identified %.4f, the plant's own parameters %.4f\n",
           rep.nrmse_nom_max, rep.nrmse_id_max, rep.nrmse_truth_max);
    printf("  tracking (mean): nominal %.1f um, identified %.1f um, exact %.1f um\n", 1e6 * rep.track_nom.pos_mean_m,
           1e6 * rep.track_id.pos_mean_m, 1e6 * rep.track_exact.pos_mean_m);
    printf("  %s  %s/identify.json  %s/validation.png\n", params, o.out, o.out);
    ident_stack_free(&s);
    ident_stack_free(&sx);
    ident_data_free(&d);
    lindy_replay_log_free(&g_log);
    free(sc.copy);
    char dir[1024], script[1100], cmd[3 * PATH_MAX_OUT + 1400];
    if (lindy_cli_exe_dir(dir, (int)sizeof dir) || strchr(o.out, '\'') || strchr(dir, '\'') ||
        lindy_cli_script_path(dir, "plot_identify.py", script, (int)sizeof script)) {
        fprintf(stderr, "lindy-identify: the plot could not be written (plot_identify.py not found, or a quote in a path)\n");
        return 3;
    }
    snprintf(cmd, sizeof cmd, "/usr/bin/python3 '%s' '%s/validation.csv' '%s/identify.json' '%s/validation.png'", script, o.out, o.out,
             o.out);
    if (system(cmd) != 0) {
        fprintf(stderr, "lindy-identify: the plot could not be written (%s)\n", script);
        return 3;
    }
    return 0;
}
