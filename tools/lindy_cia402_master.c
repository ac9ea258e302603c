/* lindy-cia402-master: a minimal CiA 402 master for tests and demos of the
 * plant's emulated drives (lindy-plant --source can), built on the
 * firmware's master module (hal/canopen/co_master.h) with this tool only
 * moving frames between it and the bus.
 *
 *   lindy-cia402-master [--bus SPEC] [--cycles N] [--robot quattro]
 *                       [--timeout S] [--heartbeat-ms MS] [--realtime] [--quiet]
 *
 * Sequence (the module's boot): NMT reset communication (repeated every
 * 0.5 s until every node 1..nleg has sent its boot-up); per node by
 * expedited SDO: 0x6060 = 10 (cst), read the rated torque 0x6076 and the
 * TPDO2 period 0x1801:02, 0x1017 = heartbeat, 0x1400:05 = 20 ms (RPDO
 * timeout), 0x6007 = 1 (abort connection: fault), with --realtime 0x1016:01
 * (the drives watch the master's heartbeat, node id 127, 100 ms); NMT
 * start and the master's heartbeat; then N cycles of
 *   SYNC, wait for every TPDO1 (and the TPDO2s due), send every RPDO1,
 * the controlword of each drive stepping through shutdown, switch on and
 * enable operation as its TPDO1 statusword reports the states (fault reset
 * on a fault), the target torque being the core IDM at the home pose with
 * zero velocity (gravity compensation) plus joint PD toward the home angles
 * (sim/stub_ctl.h) on the reported encoder angles, in per mille of the rated
 * torque; for a platform that turns freely (the Gough-Stewart, whose drives
 * move ball-screw legs: positions in m, forces in N) the same at the home
 * pose [E, I] through the playback law's SE(3) path (sim/playback.h), as
 * the stub's law takes an X4 pose. The RPDOs after the last cycle's TPDOs say shutdown (the module's
 * shutdown, mode disable); one more SYNC latches them and its TPDO1s give
 * the final statuswords; then NMT stop. The run thus sends N + 1 SYNCs:
 * against a lockstep plant, N = periods - 1.
 *
 * The master sends each SYNC as soon as the previous cycle is complete, so a
 * lockstep plant runs as fast as the round trip allows; --realtime paces
 * the SYNCs to 2 ms of wall clock instead. The heartbeat consumer runs with
 * --realtime only: a lockstep plant's clock, and so its heartbeats, stand
 * still while it waits for the SYNC, whatever the wall clock does; so does
 * the drives' watch of the master's own heartbeat (0x1016:01, written only
 * with --realtime), since the plant's clock runs ahead of the wall's when
 * the SYNCs come faster than every 2 ms.
 *
 * Exit status: 0 every drive reached operation enabled and ended in ready
 * to switch on without a timeout or fault, or the run was stopped by
 * SIGINT/SIGTERM; 1 bad usage; 2 otherwise.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "can.h"
#include "canopen/co_defs.h"
#include "canopen/co_master.h"
#include "cli.h"
#include "robot/robot_params.h"
#include "playback.h"
#include "stub_ctl.h"

#define NLEG LINDY_MAX_LEGS
#define PERIOD_NS (1000LL * LINDY_PERIOD_US)
#define RESET_RESEND_US 500000   /* a reset sent before the plant listens is lost: say it again */
#define SDO_TIMEOUT_US 1000000
#define BOOT_POLL_US 2000        /* longest sleep between two steps of the boot */
#define TPDO2_GRACE_US 2000      /* a due TPDO2 follows its TPDO1 on the wire: wait this much more for it */
#define HB_TIMEOUT_FACTOR 1.5
#define DRAIN_MAX 256            /* frames taken per wake-up, so a flood cannot trap the loop */

typedef struct {
    const char *bus, *robot;
    long cycles;
    double timeout_s;
    int heartbeat_ms, realtime, quiet;
} options_t;

typedef struct {
    lindy_can_t *can;
    lindy_co_master_t co;
    lindy_stub_ctl_t law;
    lindy_playback_t pb;          /* the law of a free rotation (free_rot) */
    int free_rot;
    const lindy_robot_params_t *p;
    int n;
    double q_prev[NLEG];
    int have_q;
    long timeouts, enabled_cycles;
    double tau_max_nm, timeout_s;
} master_t;

static master_t g_m;
static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static void usage(FILE *f, const char *prg)
{
    fprintf(f,
            "Usage: %s [options]\n"
            "A minimal CiA 402 master: boots, configures and enables the drives 1..4, then holds the arm\n"
            "with gravity compensation + joint PD in cyclic synchronous torque mode.\n\n"
            "  -b, --bus SPEC         loopback[:GROUP:PORT] | socketcan:IF | auto (default); --can-bus SPEC is\n"
            "                         the former spelling\n"
            "  -n, --cycles N         torque cycles before the disabling SYNC (default 100)\n"
            "  -r, --robot NAME       parameter set (default quattro)\n"
            "  -t, --timeout S        longest wait for boot-ups, one cycle's TPDOs or one DS402 step (default 5)\n"
            "      --heartbeat-ms MS  0x1017 written to every drive (default 100)\n"
            "      --realtime         pace the SYNCs to 2 ms of wall clock (and watch the heartbeats)\n"
            "  -q, --quiet            no start-up line\n"
            "  -h, --help\n"
            "      --version\n"
            "Exit status: 0 ok (or stopped by SIGINT/SIGTERM), 1 bad usage, 2 bus, timeout, fault or drive not enabled.\n",
            prg);
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        { "bus", required_argument, 0, 'b' },     { "can-bus", required_argument, 0, 'b' }, { "cycles", required_argument, 0, 'n' },
        { "robot", required_argument, 0, 'r' },   { "timeout", required_argument, 0, 't' },
        { "heartbeat-ms", required_argument, 0, 'H' }, { "realtime", no_argument, 0, 'R' },
        { "quiet", no_argument, 0, 'q' },         { "help", no_argument, 0, 'h' },
        { "version", no_argument, 0, 'V' },       { 0, 0, 0, 0 },
    };
    *o = (options_t){ "auto", "quattro", 100, 5.0, 100, 0, 0 };
    int ch;
    char *end;
    while ((ch = getopt_long(argc, argv, "b:n:r:t:qh", lo, NULL)) != -1) {
        switch (ch) {
        case 'b': o->bus = optarg; break;
        case 'r': o->robot = optarg; break;
        case 'q': o->quiet = 1; break;
        case 'R': o->realtime = 1; break;
        case 'n':
            o->cycles = strtol(optarg, &end, 10);
            if (*end || o->cycles < 1) return fprintf(stderr, "--cycles: expected an integer >= 1\n"), 1;
            break;
        case 't':
            o->timeout_s = strtod(optarg, &end);
            if (*end || !(o->timeout_s > 0)) return fprintf(stderr, "--timeout: expected seconds > 0\n"), 1;
            break;
        case 'H': {
            long v = strtol(optarg, &end, 10);
            if (*end || v < 0 || v > 65535) return fprintf(stderr, "--heartbeat-ms: expected 0..65535\n"), 1;
            o->heartbeat_ms = (int)v;
            break;
        }
        case 'h': usage(stdout, argv[0]); exit(0);
        case 'V': lindy_cli_print_version("lindy-cia402-master"); exit(0);
        default: usage(stderr, argv[0]); return 1;
        }
    }
    if (optind < argc) return fprintf(stderr, "unexpected argument '%s'\n", argv[optind]), 1;
    if (!lindy_params_find(o->robot)) return fprintf(stderr, "--robot: unknown parameter set '%s'\n", o->robot), 1;
    return 0;
}

//---------------------------------------------------------------- bus <-> module

/* Sends what the module has queued, in order. */
static int flush(master_t *m)
{
    lindy_co_frame_t f;
    while (lindy_co_master_tx_pop(&m->co, &f) == 1) {
        lindy_can_frame_t cf = { .id = f.cob_id, .dlc = f.dlc };
        memcpy(cf.data, f.data, sizeof cf.data);
        int rc = lindy_can_send(m->can, &cf);
        if (rc) {
            fprintf(stderr, "lindy-cia402-master: send 0x%03x: %s\n", f.cob_id, lindy_can_strerror(rc));
            return -1;
        }
    }
    return 0;
}

/* Hands every pending frame to the module. Returns the count, or -1. */
static int drain(master_t *m)
{
    int n = 0;
    for (int k = 0; k < DRAIN_MAX; k++) {
        lindy_can_frame_t cf;
        int rc = lindy_can_recv(m->can, &cf);
        if (rc == LINDY_CAN_EAGAIN) break;
        if (rc) return -1;
        if (cf.id & (LINDY_CAN_EFF_FLAG | LINDY_CAN_RTR_FLAG | LINDY_CAN_ERR_FLAG)) continue; /* not CANopen */
        lindy_co_frame_t f = { .cob_id = (uint16_t)cf.id, .dlc = cf.dlc };
        memcpy(f.data, cf.data, sizeof f.data);
        (void)lindy_co_master_rx(&m->co, &f, mono_us()); /* the module counts what it refuses */
        n++;
    }
    return n;
}

/* Waits for frames until deadline_us; returns the count taken (0 at the deadline) or -1. */
static int wait_frames(master_t *m, int64_t deadline_us)
{
    int n = drain(m);
    if (n != 0) return n;
    int64_t left = deadline_us - mono_us();
    if (left <= 0) return 0;
    struct pollfd pfd = { .fd = lindy_can_fd(m->can), .events = POLLIN };
    if (poll(&pfd, 1, (int)((left + 999) / 1000)) < 0 && errno != EINTR) return -1;
    return drain(m);
}

static void report_events(master_t *m)
{
    lindy_co_event_t ev;
    while (lindy_co_master_event_pop(&m->co, &ev)) {
        switch (ev.kind) {
        case LINDY_CO_FAULT_BOOT_TIMEOUT: break; /* summed up by boot() */
        case LINDY_CO_FAULT_EMCY:
            fprintf(stderr, "lindy-cia402-master: EMCY from node %d: 0x%04x\n", ev.node_id, (unsigned)ev.code);
            break;
        case LINDY_CO_FAULT_SDO_TIMEOUT:
            fprintf(stderr, "lindy-cia402-master: node %d: no SDO response for 0x%04x:%u\n", ev.node_id, ev.od_index,
                    ev.od_sub);
            break;
        case LINDY_CO_FAULT_SDO_ABORT:
            fprintf(stderr, "lindy-cia402-master: node %d: SDO 0x%04x:%u failed (abort 0x%08x)\n", ev.node_id,
                    ev.od_index, ev.od_sub, (unsigned)ev.code);
            break;
        case LINDY_CO_FAULT_ENABLE_TIMEOUT:
        case LINDY_CO_FAULT_SHUTDOWN_TIMEOUT:
            fprintf(stderr, "lindy-cia402-master: node %d: %s in step '%s' (statusword 0x%04x, %g s)\n", ev.node_id,
                    lindy_co_fault_name(ev.kind), lindy_co_step_name((lindy_co_step_t)ev.step), (unsigned)ev.code,
                    m->timeout_s);
            break;
        default:
            fprintf(stderr, "lindy-cia402-master: node %d: %s (0x%x) at %.3f s\n", ev.node_id,
                    lindy_co_fault_name(ev.kind), (unsigned)ev.code, 1e-6 * (double)ev.t_us);
            break;
        }
    }
}

//---------------------------------------------------------------- set-up

/* The module's boot up to NMT start, stepped at each frame and every 2 ms. */
static int boot(master_t *m)
{
    if (lindy_co_master_start(&m->co, mono_us()) || flush(m)) return -1;
    while (!g_stop) {
        int64_t now = mono_us();
        if (lindy_co_master_process(&m->co, now) || flush(m)) return -1;
        report_events(m);
        lindy_co_phase_t ph = m->co.phase;
        if (ph == LINDY_CO_PHASE_ENABLE) return 0;
        if (ph != LINDY_CO_PHASE_RESET && ph != LINDY_CO_PHASE_CONFIG) break;
        if (wait_frames(m, now + BOOT_POLL_US) < 0) return -1;
    }
    if (m->co.event_count[LINDY_CO_FAULT_BOOT_TIMEOUT]) {
        fprintf(stderr, "lindy-cia402-master: boot-up missing from node(s)");
        for (int i = 0; i < m->n; i++)
            if (m->co.node[i].faults & (1u << LINDY_CO_FAULT_BOOT_TIMEOUT)) fprintf(stderr, " %d", m->co.node[i].id);
        fprintf(stderr, " within %g s\n", m->timeout_s);
    }
    return -1;
}

//---------------------------------------------------------------- cycles

static int set_torques(master_t *m)
{
    double q[NLEG] = { 0 }, qd[NLEG] = { 0 }, tau[NLEG] = { 0 };
    for (int i = 0; i < m->n; i++) {
        q[i] = lindy_co_master_node(&m->co, i)->q_rad;
        qd[i] = m->have_q ? (q[i] - m->q_prev[i]) / (1e-9 * (double)PERIOD_NS) : 0.0;
    }
    static const double eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, rest[6] = { 0 };
    const double home[3] = { (double)m->p->home[0], (double)m->p->home[1], (double)m->p->home[2] };
    const int rc = m->free_rot ? lindy_playback_torque_se3(&m->pb, home, eye, rest, rest, q, qd, tau)
                               : lindy_stub_ctl_torque(&m->law, m->law.home, q, qd, tau);
    if (rc != LINDY_OK) {
        fprintf(stderr, "lindy-cia402-master: control law failed\n");
        return -1;
    }
    memcpy(m->q_prev, q, sizeof q);
    m->have_q = 1;
    for (int i = 0; i < m->n; i++) {
        if (fabs(tau[i]) > m->tau_max_nm) m->tau_max_nm = fabs(tau[i]);
        if (lindy_co_master_set_torque(&m->co, i, tau[i]) < 0) {
            fprintf(stderr, "lindy-cia402-master: node %d: torque %g Nm refused\n", m->co.node[i].id, tau[i]);
            return -1;
        }
    }
    return 0;
}

/* The receive window: every TPDO1 (bounded by --timeout), then a short
 * grace for the TPDO2s due this cycle. Returns 0, or -1 on a timeout. */
static int window(master_t *m)
{
    int64_t end = mono_us() + (int64_t)(m->timeout_s * 1e6);
    while (!lindy_co_master_rx_complete(&m->co, LINDY_CO_RX_TPDO1)) {
        if (g_stop) return -1;
        int rc = wait_frames(m, end);
        if (rc < 0) return -1;
        if (rc == 0 && mono_us() >= end) {
            m->timeouts++;
            fprintf(stderr, "lindy-cia402-master: SYNC %lu: TPDO1 missing after %g s\n",
                    (unsigned long)m->co.stat.syncs, m->timeout_s);
            return -1;
        }
    }
    int64_t grace = mono_us() + TPDO2_GRACE_US;
    while (!g_stop && !lindy_co_master_rx_complete(&m->co, LINDY_CO_RX_TPDO1 | LINDY_CO_RX_TPDO2)) {
        int rc = wait_frames(m, grace);
        if (rc < 0) return -1;
        if (rc == 0 && mono_us() >= grace) break;
    }
    return 0;
}

static void pace(const struct timespec *t0, long k)
{
    long long ns = (long long)t0->tv_nsec + (long long)k * PERIOD_NS;
    struct timespec dl = { t0->tv_sec + (time_t)(ns / 1000000000LL), (long)(ns % 1000000000LL) };
    while (!g_stop && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, NULL) == EINTR) {
    }
}

/* Cycles 0..N-1 send torques (the last one the shutdown); cycle N only
 * takes the final statuswords, and its cycle_end queues the NMT stop. */
static int run(master_t *m, const options_t *o)
{
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long c = 0; c <= o->cycles; c++) {
        if (o->realtime) pace(&t0, c);
        if (lindy_co_master_cycle_begin(&m->co, mono_us()) != 1 || flush(m)) return -1;
        if (window(m)) return -1;
        int rc = lindy_co_master_cycle_end(&m->co, mono_us());
        if (flush(m) || rc) return -1;
        report_events(m);
        if (m->co.phase == LINDY_CO_PHASE_FAILED) return -1;
        if (c == o->cycles) break;
        m->enabled_cycles += lindy_co_master_all_enabled(&m->co);
        if (c == o->cycles - 1) rc = lindy_co_master_shutdown(&m->co, mono_us(), LINDY_CO_SHUTDOWN_DISABLE);
        else rc = set_torques(m);
        if (rc || lindy_co_master_cycle_send(&m->co, mono_us()) < 0 || flush(m)) return -1;
    }
    return 0;
}

static void opts_from_robot(lindy_co_master_opts_t *co, const master_t *m, const options_t *o)
{
    lindy_co_master_opts_default(co);
    co->n_nodes = m->n;
    for (int i = 0; i < m->n; i++) {
        const lindy_actuator_params_t *a = &m->p->leg[i].act;
        co->node[i] = (lindy_co_node_opts_t){ (uint8_t)(i + 1), (double)a->gear_ratio, (double)a->encoder_counts };
    }
    co->heartbeat_ms = (uint16_t)o->heartbeat_ms;
    co->hb_timeout_factor = o->realtime ? HB_TIMEOUT_FACTOR : 0.0;
    /* the same the other way: this tool's heartbeat runs on the wall clock, and a lockstep
     * plant's drives, whose time runs 2 ms per SYNC however fast the SYNCs come, would see it
     * late; so they watch it (0x1016:01) with --realtime only */
    if (!o->realtime) co->hb_consumer_ms = 0;
    co->sdo_timeout_us = SDO_TIMEOUT_US;
    /* the module takes timeouts up to an hour; a longer --timeout waits that long */
    int64_t timeout_us = (int64_t)(fmin(o->timeout_s, 3600.0) * 1e6);
    co->boot_timeout_us = timeout_us > 0 ? timeout_us : 1;
    co->reset_resend_us = RESET_RESEND_US;
    co->enable_timeout_us = co->boot_timeout_us;
}

static void summary(const master_t *m, int rc)
{
    long faults = (long)m->co.event_count[LINDY_CO_FAULT_DRIVE_FAULT], emcy = 0;
    long timeouts = m->timeouts;
    const lindy_co_fault_kind_t tk[] = { LINDY_CO_FAULT_BOOT_TIMEOUT, LINDY_CO_FAULT_SDO_TIMEOUT,
                                         LINDY_CO_FAULT_ENABLE_TIMEOUT, LINDY_CO_FAULT_SHUTDOWN_TIMEOUT };
    for (int k = 0; k < 4; k++) timeouts += (long)m->co.event_count[tk[k]];
    for (int i = 0; i < m->n; i++) {
        faults += (long)m->co.node[i].fault_resets;
        emcy += (long)m->co.node[i].emcy_count;
    }
    unsigned long syncs = (unsigned long)m->co.stat.syncs;
    double wall = 1e-6 * (double)(mono_us() - m->co.boot_start_us);
    fprintf(stderr,
            "lindy-cia402-master summary (%s)\n"
            "  SYNCs %lu, cycles with every drive enabled %ld, timeouts %ld, faults seen %ld, EMCY %ld\n"
            "  max joint %s %.3f %s, wall time %.3f s (%.1f us per SYNC)\n"
            "  final statuswords",
            g_stop ? "stopped by signal" : rc ? "failed" : "completed", syncs, m->enabled_cycles, timeouts, faults,
            emcy, m->free_rot ? "force" : "torque", m->tau_max_nm, m->free_rot ? "N" : "Nm", wall,
            syncs ? 1e6 * wall / (double)syncs : 0.0);
    for (int i = 0; i < m->n; i++) fprintf(stderr, " 0x%04x", m->co.node[i].statusword);
    fprintf(stderr, "\n");
}

int main(int argc, char **argv)
{
    options_t o;
    if (parse_args(argc, argv, &o)) return 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    master_t *m = &g_m;
    m->p = lindy_params_find(o.robot);
    m->n = m->p->nleg;
    m->timeout_s = o.timeout_s;
    m->free_rot = LINDY_WITH_FREE_ROTATION && m->p->free_rotation;
    if (m->free_rot ? lindy_playback_init(&m->pb, m->p, 0, 0) != LINDY_OK : lindy_stub_ctl_init(&m->law, m->p) != LINDY_OK) {
        fprintf(stderr, "lindy-cia402-master: core model rejected '%s'\n", o.robot);
        return 2;
    }
    lindy_co_master_opts_t co;
    opts_from_robot(&co, m, &o);
    const char *what = NULL;
    if (lindy_co_master_opts_check(&co, &what) || lindy_co_master_init(&m->co, &co)) {
        fprintf(stderr, "lindy-cia402-master: '%s' gives a master option out of range (%s)\n", o.robot,
                what ? what : "?");
        return 2;
    }
    char info[256];
    int rc = lindy_can_open(&m->can, o.bus, info, sizeof info);
    if (rc) {
        fprintf(stderr, "lindy-cia402-master: CAN bus '%s': %s\n", o.bus, info);
        return 2;
    }
    if (!o.quiet) fprintf(stderr, "lindy-cia402-master: %s, %d drives, %ld cycles\n", lindy_can_name(m->can), m->n, o.cycles);
    rc = boot(m);
    if (rc == 0) rc = run(m, &o);
    if (!lindy_co_master_shutdown_done(&m->co)) {
        /* cut short: NMT stop now, the drives' abort connection reaction removes the torque */
        if (lindy_co_master_shutdown(&m->co, mono_us(), LINDY_CO_SHUTDOWN_NMT_STOP) || flush(m)) rc = -1;
    }
    int final_ok = 1;
    for (int i = 0; i < m->n; i++)
        if (m->co.node[i].state != LINDY_CO_402_READY_TO_SWITCH_ON) final_ok = 0;
    long faults = (long)m->co.event_count[LINDY_CO_FAULT_DRIVE_FAULT];
    for (int i = 0; i < m->n; i++) faults += (long)m->co.node[i].fault_resets;
    if (rc == 0 && (!final_ok || m->enabled_cycles == 0 || faults)) rc = -1;
    summary(m, rc);
    lindy_can_close(m->can);
    if (g_stop) return 0;
    return rc ? 2 : 0;
}
