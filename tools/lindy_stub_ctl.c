/* lindy-stub-ctl: a minimal external controller for the plant's lockstep
 * LCM handshake, so that tests can run plant and controller as separate
 * processes.
 *
 *   lindy-stub-ctl [--count N] [--lcm-url URL] [--robot quattro] [--quiet]
 *
 * Answers every sim_tick_t with a sim_ack_t of the same seq carrying
 *   tau = core IDM at the measured pose with zero velocity and acceleration
 *         (gravity compensation) + kp (q_home - q) - kd qd,
 * q_home from the core IKM of the home pose. The measurement of tick k is the
 * ground truth of period k-1 (the state the plant published before the tick;
 * tick 0 uses the home pose at rest), so the answer is a function of the
 * plant's messages only and lockstep runs stay bit-identical. A tick is
 * answered as soon as that ground truth (or, in realtime mode, a later one)
 * has arrived, from inside the message handlers: a later ground truth in the
 * same burst would otherwise overwrite it first.
 *
 * Exit status: 0 done (N acks sent, or SIGINT/SIGTERM), 1 bad usage, 2 LCM or
 * core failure.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "lcm_link.h"
#include "robot/robot_params.h"
#include "stub_ctl.h"

#define NLEG LINDY_CTL_NQ /* motors in the lindy_sim and ground-truth messages */
#define POLL_MS 100 /* longest wait before the stop flag is looked at again */

typedef struct {
    const char *url, *robot;
    long count; /* 0: until a signal */
    int quiet;
} options_t;

typedef struct {
    lindy_lcm_link_t link;
    lindy_lcm_sub_t tick_sub, gt_sub;
    lindy_sim_tick_t tick;
    lindy_ground_truth_t gt;
    int tick_pending, have_gt, failed;
    int64_t last_answered;
    lindy_stub_ctl_t law; /* the control law, shared with the plant's in-process stub */
    long limit; /* --count, 0: none */
    uint64_t acks, ticks, repeats, restarts, gaps_before_restart, lost_before_restart;
} ctl_t;

static ctl_t g_ctl;
static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *f, const char *prg)
{
    fprintf(f,
            "Usage: %s [options]\n"
            "Answers the plant's lockstep ticks with gravity compensation + joint PD toward home.\n\n"
            "  -n, --count N      exit after N acks (default: until SIGINT/SIGTERM)\n"
            "  -u, --lcm-url URL  default " LINDY_LCM_URL_DEFAULT "\n"
            "  -r, --robot NAME   parameter set (default quattro)\n"
            "  -q, --quiet        no ready line\n"
            "  -h, --help\n"
            "      --version\n"
            "Exit status: 0 done (N acks sent, or SIGINT/SIGTERM), 1 bad usage, 2 LCM or core failure.\n",
            prg);
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        { "count", required_argument, 0, 'n' }, { "lcm-url", required_argument, 0, 'u' },
        { "robot", required_argument, 0, 'r' }, { "quiet", no_argument, 0, 'q' },
        { "help", no_argument, 0, 'h' },        { "version", no_argument, 0, 'V' },
        { 0, 0, 0, 0 },
    };
    *o = (options_t){ NULL, "quattro", 0, 0 };
    int c;
    char *end;
    while ((c = getopt_long(argc, argv, "n:u:r:qh", lo, NULL)) != -1) {
        switch (c) {
        case 'n':
            errno = 0;
            o->count = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || o->count < 1) {
                fprintf(stderr, "error: --count must be an integer >= 1, got '%s'\n", optarg);
                return -1;
            }
            break;
        case 'u': o->url = optarg; break;
        case 'r': o->robot = optarg; break;
        case 'q': o->quiet = 1; break;
        case 'h': usage(stdout, argv[0]); exit(0);
        case 'V': lindy_cli_print_version("lindy-stub-ctl"); exit(0);
        default: usage(stderr, argv[0]); return -1;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "error: unexpected argument '%s'\n", argv[optind]);
        return -1;
    }
    const lindy_robot_params_t *p = lindy_params_find(o->robot);
    if (!p) {
        fprintf(stderr, "error: unknown robot '%s' (known: quattro, delta)\n", o->robot);
        return -1;
    }
    if (p->nleg > NLEG) {
        fprintf(stderr, "error: robot '%s': the stub's law is an IDM at an X4 pose, for up to %d motors; it has %d\n",
                o->robot, NLEG, p->nleg);
        return -1;
    }
    return 0;
}

/* Answers the pending tick once its measurement is there. Returns 1 when an
 * ack went out, 0 when still waiting, or -1 on failure. */
static int answer(ctl_t *c)
{
    if (!c->tick_pending || (c->limit > 0 && (long)c->acks >= c->limit)) return 0;
    int64_t k = c->tick.seq;
    if (k > 0 && !(c->have_gt && c->gt.seq >= k - 1)) return 0;
    static const double rest[LINDY_MAX_LEGS] = { 0 };
    double q[LINDY_MAX_LEGS] = { 0 }, qd[LINDY_MAX_LEGS] = { 0 }, tau[LINDY_MAX_LEGS] = { 0 };
    for (int i = 0; i < NLEG; i++) q[i] = c->gt.q[i], qd[i] = c->gt.qd[i];
    lindy_sim_ack_t a;
    memset(&a, 0, sizeof a);
    a.seq = k;
    a.timestamp_us = c->tick.timestamp_us;
    double pose[LINDY_WIRE_X4_DIM];
    (void)lindy_wire_to_x4(c->gt.pose, pose); /* truth_check() refused a pose it fails on */
    int rc = k == 0 ? lindy_stub_ctl_torque(&c->law, c->law.home, c->law.q_home, rest, tau)
                    : lindy_stub_ctl_torque(&c->law, pose, q, qd, tau);
    for (int i = 0; i < NLEG; i++) a.tau_cmd[i] = tau[i];
    if (rc != LINDY_OK) {
        fprintf(stderr, "lindy-stub-ctl: error: core IDM at tick %lld: %s\n", (long long)k, lindy_status_name(rc));
        return -1;
    }
    a.tau_valid = 1;
    rc = lindy_lcm_publish_sim_ack(&c->link, NULL, &a);
    if (rc) {
        fprintf(stderr, "lindy-stub-ctl: error: publish ack: %s\n", lindy_lcm_strerror(rc));
        return -1;
    }
    c->tick_pending = 0;
    c->last_answered = k;
    c->acks++;
    return 1;
}

/* A tick 0 after others means a new plant run: the seq counters restart. */
static void on_tick(const lindy_lcm_sub_t *sub, void *user)
{
    ctl_t *c = user;
    (void)sub;
    c->ticks++;
    if (c->tick.seq == c->last_answered) c->repeats++;
    if (c->tick.seq == 0 && c->ticks > 1 && c->last_answered != 0) {
        c->restarts++;
        c->gaps_before_restart += c->tick_sub.stats.gaps + c->gt_sub.stats.gaps;
        c->lost_before_restart += c->tick_sub.stats.lost + c->gt_sub.stats.lost;
        lindy_lcm_rx_reset(&c->tick_sub.stats);
        lindy_lcm_rx_reset(&c->gt_sub.stats);
        c->have_gt = 0;
    }
    c->tick_pending = 1;
    if (answer(c) < 0) c->failed = 1;
}

/* What the law reads of the truth, checked before it is used: a four-axis robot's pose
 * (r_x = r_y = 0, hal/wire_pose.h), finite, and finite joints. */
static lindy_lcm_reject_t truth_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    (void)user;
    const lindy_ground_truth_t *g = msg;
    for (int i = 0; i < LINDY_WIRE_POSE_DIM; i++)
        if (!isfinite(g->pose[i])) return LINDY_LCM_REJ_NONFINITE;
    for (int i = 0; i < LINDY_WIRE_NUM_MOTORS; i++)
        if (!isfinite(g->q[i]) || !isfinite(g->qd[i])) return LINDY_LCM_REJ_NONFINITE;
    double x[LINDY_WIRE_X4_DIM];
    return lindy_wire_to_x4(g->pose, x) ? LINDY_LCM_REJ_RANGE : LINDY_LCM_REJ_NONE;
}

static void on_truth(const lindy_lcm_sub_t *sub, void *user)
{
    ctl_t *c = user;
    (void)sub;
    c->have_gt = 1;
    if (answer(c) < 0) c->failed = 1;
}

//---------------------------------------------------------------- set-up and loop

static int setup(ctl_t *c, const options_t *o)
{
    const lindy_robot_params_t *p = lindy_params_find(o->robot);
    c->last_answered = -1;
    c->limit = o->count;
    if (lindy_stub_ctl_init(&c->law, p) != LINDY_OK) {
        fprintf(stderr, "lindy-stub-ctl: error: core model or home IKM failed for '%s'\n", o->robot);
        return -1;
    }
    char err[256];
    int rc = lindy_lcm_open(&c->link, o->url, err, sizeof err);
    if (rc == 0) rc = lindy_lcm_subscribe_sim_tick(&c->link, &c->tick_sub, NULL, &c->tick, on_tick, c);
    if (rc == 0) rc = lindy_lcm_subscribe_ground_truth(&c->link, &c->gt_sub, NULL, &c->gt, on_truth, c);
    if (rc == 0) rc = lindy_lcm_set_check(&c->gt_sub, truth_check);
    if (rc) {
        fprintf(stderr, "lindy-stub-ctl: error: LCM: %s\n", err[0] ? err : lindy_lcm_strerror(rc));
        return -1;
    }
    return 0;
}

static int run(ctl_t *c, const options_t *o)
{
    while (!g_stop && (o->count == 0 || (long)c->acks < o->count)) {
        int rc = lindy_lcm_handle(&c->link, POLL_MS);
        if (rc < 0) {
            if (g_stop) break;
            fprintf(stderr, "lindy-stub-ctl: error: LCM receive: %s\n", lindy_lcm_strerror(rc));
            return -1;
        }
        if (c->failed) return -1;
    }
    return 0;
}

static void summary(const ctl_t *c)
{
    const lindy_lcm_rx_stats_t *t = &c->tick_sub.stats, *g = &c->gt_sub.stats;
    fprintf(stderr,
            "lindy-stub-ctl summary\n"
            "  acks sent %llu, ticks received %llu (repeated %llu), plant restarts %llu\n"
            "  tick rx: gaps %llu (lost %llu), duplicates %llu, decode errors %llu\n"
            "  ground truth rx: received %llu, gaps %llu (lost %llu), decode errors %llu\n"
            "  gaps before the last restart %llu (lost %llu)\n",
            (unsigned long long)c->acks, (unsigned long long)c->ticks, (unsigned long long)c->repeats,
            (unsigned long long)c->restarts, (unsigned long long)t->gaps, (unsigned long long)t->lost,
            (unsigned long long)t->duplicates, (unsigned long long)t->decode_errors, (unsigned long long)g->received,
            (unsigned long long)g->gaps, (unsigned long long)g->lost, (unsigned long long)g->decode_errors,
            (unsigned long long)c->gaps_before_restart, (unsigned long long)c->lost_before_restart);
}

int main(int argc, char **argv)
{
    options_t o;
    if (parse_args(argc, argv, &o) != 0) return 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    ctl_t *c = &g_ctl;
    if (setup(c, &o) != 0) {
        lindy_lcm_close(&c->link);
        return 2;
    }
    if (!o.quiet) {
        fprintf(stderr, "lindy-stub-ctl: ready on %s\n", c->link.url);
        fflush(stderr);
    }
    int rc = run(c, &o);
    summary(c);
    lindy_lcm_close(&c->link);
    return rc ? 2 : 0;
}
