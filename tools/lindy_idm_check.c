/* lindy-idm-check: the core's linear IDM against the plant's exact reference.
 *
 *   lindy-idm-check --robot quattro --traj square|halfcircle|circle
 *                   [--mass-frac F] [--geometry-m G] [--seed N] [--json]
 *
 * The plant (MuJoCo model of the real mechanism, optionally perturbed) plays
 * the thesis trajectory with the playback source (joint PD + feedforward of
 * the nominal core IDM). Every control period (2 ms) the tool takes the
 * plant's own motion (pose, velocity, acceleration of E and theta), feeds it
 * to the core IDM of the nominal model, and compares
 *   - nrmse: the torques of the ideal IDM, M qacc + bias - passive =
 *     B tau + J_eq^T lambda in least squares (lindy_plant_reference_torque),
 *     with the core IDM of the same ideal model (viscous friction, no dry
 *     friction: in stiction a dry friction torque follows the other forces,
 *     not the motion, so no IDM of the motion can reproduce it);
 *   - nrmse_vs_applied: the torques the plant's motors applied, dry friction
 *     included, with the core IDM of the full model (smoothed Coulomb).
 * NRMSE per motor as in thesis (4.18): RMSE / (max - min) of the core's
 * torques. The first 0.2 s at rest let the soft loop closures settle and are
 * not scored.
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

#include "dyn/idm.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"

#define CTL_PERIOD_S 0.002
#define SETTLE_S 0.2

typedef struct {
    const char *robot, *traj;
    lindy_plant_noise_t noise;
    int json;
} options_t;

typedef struct {
    long n;
    double se_ref[LINDY_MAX_LEGS], se_app[LINDY_MAX_LEGS];
    double tmin[LINDY_MAX_LEGS], tmax[LINDY_MAX_LEGS];   /* range of the ideal core torques */
    double fmin[LINDY_MAX_LEGS], fmax[LINDY_MAX_LEGS];   /* range of the full core torques */
    double viol_max, resid_max, track_max_m;
} stats_t;

static lindy_playback_t g_pb;
static lindy_model_t g_model, g_ideal; /* full model, and the same without dry friction */
static lindy_kin_t g_kin;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_traj_source_t g_src;

static void usage(const char *prg)
{
    fprintf(stderr,
            "Usage: %s --robot quattro --traj square|halfcircle|circle [options]\n"
            "Compares the core's linear IDM with the plant's exact reference torques.\n\n"
            "  -r, --robot NAME      parameter set (the plant models the Quattro)\n"
            "  -t, --traj NAME       square (thesis 4.1.4), halfcircle (3.2.3.3), circle (3.3.4)\n"
            "  -m, --mass-frac F     plant masses and inertias off by up to F (0 <= F < 1)\n"
            "  -g, --geometry-m G    plant rod joint centres off by up to G metres\n"
            "  -s, --seed N          seed of the perturbations (default 1)\n"
            "  -j, --json            JSON on stdout\n"
            "  -h, --help\n",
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
        { "help", no_argument, 0, 'h' },            { 0, 0, 0, 0 },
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
        case 'h': usage(argv[0]); exit(0);
        default: usage(argv[0]); return -1;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "error: unexpected argument '%s'\n", argv[optind]);
        return -1;
    }
    if (!o->robot || !o->traj) {
        usage(argv[0]);
        return -1;
    }
    if (!lindy_params_find(o->robot)) {
        fprintf(stderr, "error: unknown robot '%s' (known: quattro, delta)\n", o->robot);
        return -1;
    }
    int k = lindy_traj_source_kind(o->traj);
    if (k != LINDY_SRC_SQUARE && k != LINDY_SRC_CIRCLE && k != LINDY_SRC_HALFCIRCLE) {
        fprintf(stderr, "error: unknown trajectory '%s' (known: square, halfcircle, circle)\n", o->traj);
        return -1;
    }
    return 0;
}

static int core_idm(const lindy_model_t *m, const lindy_plant_state_t *s, double tau[LINDY_MAX_LEGS])
{
    lindy_real_t x[4], v[4], a[4];
    for (int j = 0; j < 4; j++) x[j] = s->pose[j], v[j] = s->pose_d[j], a[j] = s->pose_dd[j];
    int rc = lindy_kin_state(m, x, v, a, &g_kin);
    if (rc == LINDY_OK) rc = lindy_idm(m, &g_kin, &g_idm, &g_work);
    for (int i = 0; i < m->nleg; i++) tau[i] = g_idm.tau[i];
    return rc;
}

/* The parameter set with every Coulomb coefficient at zero. */
static lindy_robot_params_t without_dry_friction(const lindy_robot_params_t *p)
{
    lindy_robot_params_t q = *p;
    for (int i = 0; i < q.nleg; i++) {
        q.leg[i].act.friction.coulomb = 0;
        q.leg[i].elbow.coulomb = q.leg[i].wrist.coulomb = q.leg[i].slide.coulomb = 0;
    }
    for (int k = 0; k < q.nnacelle; k++) q.nacelle[k].joint.coulomb = 0;
    return q;
}

static void score(stats_t *st, int nleg, const double *core, const double *full, const double *ref,
                  const lindy_plant_state_t *s)
{
    for (int i = 0; i < nleg; i++) {
        double dr = ref[i] - core[i], da = s->tau_applied[i] - full[i];
        st->se_ref[i] += dr * dr;
        st->se_app[i] += da * da;
        if (st->n == 0 || core[i] < st->tmin[i]) st->tmin[i] = core[i];
        if (st->n == 0 || core[i] > st->tmax[i]) st->tmax[i] = core[i];
        if (st->n == 0 || full[i] < st->fmin[i]) st->fmin[i] = full[i];
        if (st->n == 0 || full[i] > st->fmax[i]) st->fmax[i] = full[i];
    }
    if (s->loop_violation_m > st->viol_max) st->viol_max = s->loop_violation_m;
    st->n++;
}

/* One control period: torques from the playback source, then the scores. */
static int period(lindy_plant_t *pl, double t, stats_t *st, double tau[LINDY_MAX_LEGS], char *err, int errsz)
{
    lindy_plant_state_t s;
    double x[4], xd[4], xdd[4], core[LINDY_MAX_LEGS], full[LINDY_MAX_LEGS], ref[LINDY_MAX_LEGS], resid;
    if (lindy_plant_sample(pl, tau, &s) != 0) return snprintf(err, (size_t)errsz, "plant evaluation failed"), -1;
    double tm = t - SETTLE_S;
    lindy_traj_source_eval(&g_src, tm, x, xd, xdd);
    int rc = lindy_playback_torque(&g_pb, x, xd, xdd, s.q, s.qd, tau);
    if (rc != LINDY_OK) return snprintf(err, (size_t)errsz, "playback: %s", lindy_status_name(rc)), -1;
    if (lindy_plant_sample(pl, tau, &s) != 0) return snprintf(err, (size_t)errsz, "plant evaluation failed"), -1;
    if (tm < 0 || tm > g_src.duration_s) return 0;
    if (lindy_plant_reference_torque(pl, ref, &resid) != 0) return snprintf(err, (size_t)errsz, "reference failed"), -1;
    rc = core_idm(&g_ideal, &s, core);
    if (rc == LINDY_OK) rc = core_idm(&g_model, &s, full);
    if (rc != LINDY_OK) return snprintf(err, (size_t)errsz, "core IDM: %s", lindy_status_name(rc)), -1;
    score(st, g_model.nleg, core, full, ref, &s);
    if (resid > st->resid_max) st->resid_max = resid;
    double e = sqrt(pow(s.pose[0] - x[0], 2) + pow(s.pose[1] - x[1], 2) + pow(s.pose[2] - x[2], 2));
    if (e > st->track_max_m) st->track_max_m = e;
    return 0;
}

static int run(const options_t *o, stats_t *st, char *err, int errsz)
{
    const lindy_robot_params_t *p = lindy_params_find(o->robot);
    lindy_plant_t *pl = lindy_plant_create(p, &o->noise, NULL, err, errsz);
    if (!pl) return -1;
    int rc = -1;
    double home[4] = { p->home[0], p->home[1], p->home[2], p->home[3] }, tau[LINDY_MAX_LEGS] = { 0, 0, 0, 0 };
    lindy_robot_params_t ideal = without_dry_friction(p);
    if (lindy_playback_init(&g_pb, p, 0, 0) != LINDY_OK || lindy_model_init(&g_model, p, NULL) != LINDY_OK ||
        lindy_model_init(&g_ideal, &ideal, NULL) != LINDY_OK) {
        snprintf(err, (size_t)errsz, "core model rejected the parameter set");
        goto out;
    }
    if (lindy_traj_source_init(&g_src, (lindy_src_kind_t)lindy_traj_source_kind(o->traj), home, 0) != LINDY_OK) {
        snprintf(err, (size_t)errsz, "trajectory planning failed");
        goto out;
    }
    int sub = (int)lround(CTL_PERIOD_S / lindy_plant_dt(pl));
    long periods = (long)ceil((SETTLE_S + g_src.duration_s) / CTL_PERIOD_S) + 1;
    memset(st, 0, sizeof *st);
    for (long k = 0; k < periods; k++) {
        if (period(pl, k * CTL_PERIOD_S, st, tau, err, errsz) != 0) goto out;
        for (int j = 0; j < sub; j++)
            if (lindy_plant_step(pl, tau, err, errsz) != 0) goto out;
    }
    rc = 0;
out:
    lindy_plant_destroy(pl);
    return rc;
}

static void report(const options_t *o, const stats_t *st, int nleg)
{
    double nr[LINDY_MAX_LEGS], na[LINDY_MAX_LEGS], worst = 0;
    for (int i = 0; i < nleg; i++) {
        nr[i] = sqrt(st->se_ref[i] / (double)st->n) / (st->tmax[i] - st->tmin[i]);
        na[i] = sqrt(st->se_app[i] / (double)st->n) / (st->fmax[i] - st->fmin[i]);
        if (nr[i] > worst) worst = nr[i];
    }
    if (o->json) {
        printf("{\"robot\": \"%s\", \"traj\": \"%s\", \"mass_frac\": %g, \"geometry_m\": %g, \"seed\": %llu, \"nrmse\": [",
               o->robot, o->traj, o->noise.mass_frac, o->noise.geometry_m, (unsigned long long)o->noise.seed);
        for (int i = 0; i < nleg; i++) printf("%s%.6g", i ? ", " : "", nr[i]);
        printf("], \"nrmse_max\": %.6g, \"nrmse_vs_applied\": [", worst);
        for (int i = 0; i < nleg; i++) printf("%s%.6g", i ? ", " : "", na[i]);
        printf("], \"loop_violation_max_m\": %.6g, \"reference_resid_max\": %.3g, \"tracking_err_max_m\": %.6g, "
               "\"samples\": %ld}\n",
               st->viol_max, st->resid_max, st->track_max_m, st->n);
        return;
    }
    printf("IDM check: robot %s, trajectory %s, mass_frac %g, geometry_m %g, %ld samples\n", o->robot, o->traj,
           o->noise.mass_frac, o->noise.geometry_m, st->n);
    for (int i = 0; i < nleg; i++)
        printf("  motor %d: NRMSE vs reference %.4f %%, vs applied %.4f %%, torque range %.3f .. %.3f Nm\n", i + 1,
               100 * nr[i], 100 * na[i], st->tmin[i], st->tmax[i]);
    printf("  max NRMSE %.4f %%, loop violation max %.3g m, tracking error max %.3g m\n", 100 * worst, st->viol_max,
           st->track_max_m);
}

int main(int argc, char **argv)
{
    options_t o;
    if (parse_args(argc, argv, &o) != 0) return 1;
    stats_t st;
    char err[512] = "";
    if (run(&o, &st, err, sizeof err) != 0 || st.n == 0) {
        fprintf(stderr, "error: %s\n", err[0] ? err : "no samples");
        return 2;
    }
    report(&o, &st, g_model.nleg);
    return 0;
}
