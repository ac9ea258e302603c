/* Micro-benchmarks of the core: kinematics, IDM, FKM and the LA kernels.
 *
 * Built once per LA backend (bench-core-ref, bench-core-eigen); the backend
 * name comes from lindy_la_backend(). Each single call is timed on its own
 * with clock_gettime(CLOCK_MONOTONIC), after a warm-up, cycling through a
 * seeded set of random states; the line "timer.clock_gettime" gives the cost
 * of an empty timed call, which every other figure includes. Work that is
 * not being measured (copying a precomputed state into the scratch struct)
 * happens outside the timed window, so the state is cache-hot as it is in
 * a control cycle.
 *
 * Random states: poses uniform in the robot's workspace box (kept when the
 * IKM, DKM and IDM all succeed), velocities uniform in +-1 m/s and +-3 rad/s,
 * accelerations in +-20 m/s^2 and +-50 rad/s^2. FKM starts from the true
 * pose moved 5 mm in a random direction and 0.02 rad in theta.
 *
 * Output: one JSON object per line on stdout,
 *   {"name": "quattro.idm", "backend": "ref", "ns_p50": .., "ns_p99": .., "ns_mean": ..,
 *    "calls": .., "iters_mean": null | .., "errors": ..}
 * Exit status 0, or 1 if a set-up step failed.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dyn/idm.h"
#include "kin/fkm.h"
#include "kin/kin.h"
#include "la/la.h"
#include "robot/model.h"
#include "robot/robot_params.h"
#include "bench_util.h"

#define NSTATE 64     /* random states per robot, cycled */
#define NPROB 16      /* random LA problems, cycled */
#define CALLS 20000   /* timed calls per benchmark */
#define WARMUP 2000
#define DLS_M 52 /* the observer's largest stacked system, LINDY_OBS_MAX_ROWS (K = 8 with the encoders) */
#define DLS_N 8

typedef lindy_real_t real;

typedef struct {
    real pose[4], pose_d[4], pose_dd[4], guess[4];
} sample_t;

/* Big structs in static storage. */
static lindy_model_t g_m;
static lindy_kin_t g_k[NSTATE], g_ks;
static lindy_idm_t g_o;
static lindy_la_work_t g_w;
static sample_t g_s[NSTATE];
static real g_a4[NPROB][16], g_b4[NPROB][4], g_adls[NPROB][DLS_M * DLS_N], g_bdls[NPROB][DLS_M], g_x[16];
static double g_ns[CALLS];
static long g_iters;

//---------------------------------- helpers ------------------------------------

static uint64_t g_rng = 0x2545F4914F6CDD1Dull;
static double uniform(double lo, double hi)
{
    g_rng ^= g_rng >> 12; g_rng ^= g_rng << 25; g_rng ^= g_rng >> 27;
    return lo + (hi - lo) * (double)((g_rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct {
    void (*prep)(int i); /* untimed, may be NULL */
    int (*call)(int i);  /* timed */
} bench_t;

/** Times CALLS single calls after WARMUP and prints the JSON line. */
static void run_bench(const char *name, const bench_t *b, int n_in_set, int with_iters)
{
    long errors = 0;
    for (int i = 0; i < WARMUP; i++) {
        if (b->prep) b->prep(i % n_in_set);
        b->call(i % n_in_set);
    }
    g_iters = 0;
    double sum = 0;
    for (int i = 0; i < CALLS; i++) {
        int j = i % n_in_set;
        if (b->prep) b->prep(j);
        double t0 = bench_now_ns();
        int rc = b->call(j);
        double t1 = bench_now_ns();
        g_ns[i] = t1 - t0;
        sum += g_ns[i];
        if (rc != LINDY_OK) errors++;
    }
    qsort(g_ns, CALLS, sizeof g_ns[0], bench_cmp_double);
    char iters[32] = "null";
    if (with_iters) snprintf(iters, sizeof iters, "%.3f", (double)g_iters / CALLS);
    printf("{\"name\": \"%s\", \"backend\": \"%s\", \"ns_p50\": %.1f, \"ns_p99\": %.1f, \"ns_mean\": %.1f, "
           "\"calls\": %d, \"iters_mean\": %s, \"errors\": %ld}\n",
           name, lindy_la_backend(), g_ns[CALLS / 2], g_ns[(CALLS * 99) / 100], sum / CALLS, CALLS, iters, errors);
    fflush(stdout);
}

//---------------------------------- robot benchmarks ---------------------------

static void copy_state(int i) { memcpy(&g_ks, &g_k[i], sizeof g_ks); }
static int call_nop(int i) { return i < 0; }
static int call_ikm(int i) { return lindy_kin_ikm(&g_m, g_s[i].pose, &g_ks); }
static int call_dkm1(int i) { return lindy_kin_dkm1(&g_m, g_s[i].pose_d, &g_ks); }
static int call_dkm2(int i) { return lindy_kin_dkm2(&g_m, g_s[i].pose_dd, &g_ks); }
static int call_idm(int i) { (void)i; return lindy_idm(&g_m, &g_ks, &g_o, &g_w); }
static int call_idm_full(int i)
{
    int rc = lindy_kin_ikm(&g_m, g_s[i].pose, &g_ks);
    if (!rc) rc = lindy_kin_dkm1(&g_m, g_s[i].pose_d, &g_ks);
    if (!rc) rc = lindy_kin_dkm2(&g_m, g_s[i].pose_dd, &g_ks);
    if (!rc) rc = lindy_idm(&g_m, &g_ks, &g_o, &g_w);
    return rc;
}
static int call_fkm(int i)
{
    real x[4];
    lindy_fkm_info_t info;
    int rc = lindy_fkm(&g_m, g_k[i].q, g_s[i].guess, NULL, &g_ks, &g_w, x, &info);
    g_iters += info.iterations;
    return rc;
}

/** One random state that the models accept; 0 on success. */
static int make_sample(sample_t *s, lindy_kin_t *k)
{
    for (int tries = 0; tries < 1000; tries++) {
        for (int j = 0; j < 4; j++) s->pose[j] = (real)uniform(g_m.p.work_min[j], g_m.p.work_max[j]);
        for (int j = 0; j < 3; j++) {
            s->pose_d[j] = (real)uniform(-1, 1);
            s->pose_dd[j] = (real)uniform(-20, 20);
        }
        s->pose_d[3] = (real)uniform(-3, 3);
        s->pose_dd[3] = (real)uniform(-50, 50);
        if (lindy_kin_state(&g_m, s->pose, s->pose_d, s->pose_dd, k)) continue;
        if (lindy_idm(&g_m, k, &g_o, &g_w)) continue;
        double d[3] = { uniform(-1, 1), uniform(-1, 1), uniform(-1, 1) };
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (n < 1e-3) continue;
        for (int j = 0; j < 3; j++) s->guess[j] = s->pose[j] + (real)(0.005 * d[j] / n);
        s->guess[3] = s->pose[3] + (real)(uniform(-1, 1) < 0 ? -0.02 : 0.02);
        return 0;
    }
    return -1;
}

static int bench_robot(const char *robot)
{
    lindy_model_err_t err;
    int rc = lindy_model_init(&g_m, lindy_params_find(robot), &err);
    if (rc) {
        fprintf(stderr, "bench: model %s: %s (%s)\n", robot, lindy_status_name(rc), err.what ? err.what : "?");
        return -1;
    }
    for (int i = 0; i < NSTATE; i++) {
        if (make_sample(&g_s[i], &g_k[i])) {
            fprintf(stderr, "bench: %s: no valid random state in the workspace box\n", robot);
            return -1;
        }
    }
    const struct { const char *what; bench_t b; int iters; } list[] = {
        { "ikm", { NULL, call_ikm }, 0 },
        { "dkm1", { copy_state, call_dkm1 }, 0 },
        { "dkm2", { copy_state, call_dkm2 }, 0 },
        { "idm", { copy_state, call_idm }, 0 },
        { "idm_full", { NULL, call_idm_full }, 0 },
        { "fkm", { NULL, call_fkm }, 1 },
    };
    char name[64];
    for (size_t j = 0; j < sizeof list / sizeof list[0]; j++) {
        snprintf(name, sizeof name, "%s.%s", robot, list[j].what);
        run_bench(name, &list[j].b, NSTATE, list[j].iters);
    }
    return 0;
}

//---------------------------------- LA benchmarks ------------------------------

static int call_lstsq4(int i) { return lindy_la_lstsq(g_x, g_a4[i], g_b4[i], 4, 4, 0, &g_w, NULL); }
static int call_dls(int i) { return lindy_la_dls(g_x, g_adls[i], g_bdls[i], DLS_M, DLS_N, (real)1e-3, &g_w, NULL); }

static void make_la_problems(void)
{
    for (int p = 0; p < NPROB; p++) {
        /* diagonal shift keeps the 4x4 systems well conditioned */
        for (int i = 0; i < 16; i++) g_a4[p][i] = (real)(uniform(-1, 1) + (i % 5 == 0 ? 4.0 : 0.0));
        for (int i = 0; i < 4; i++) g_b4[p][i] = (real)uniform(-1, 1);
        for (int i = 0; i < DLS_M * DLS_N; i++) g_adls[p][i] = (real)uniform(-1, 1);
        for (int i = 0; i < DLS_M; i++) g_bdls[p][i] = (real)uniform(-1, 1);
    }
}

int main(void)
{
    const bench_t nop = { NULL, call_nop }, lstsq = { NULL, call_lstsq4 }, dls = { NULL, call_dls };
    run_bench("timer.clock_gettime", &nop, 1, 0);
    if (bench_robot("quattro") || bench_robot("delta")) return 1;
    make_la_problems();
    run_bench("la.lstsq_4x4", &lstsq, NPROB, 0);
    run_bench("la.dls_52x8", &dls, NPROB, 0);
    return 0;
}
