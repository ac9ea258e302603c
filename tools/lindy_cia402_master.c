/* lindy-cia402-master: a minimal CiA 402 master for tests and demos of the
 * plant's emulated drives (lindy-plant --source can).
 *
 *   lindy-cia402-master [--can-bus SPEC] [--cycles N] [--robot quattro]
 *                       [--timeout S] [--heartbeat-ms MS] [--realtime] [--quiet]
 *
 * Sequence: NMT reset communication (repeated until every node 1..nleg has
 * sent its boot-up); per node by expedited SDO: 0x6060 = 10 (cst), read the
 * rated torque 0x6076, 0x1017 = heartbeat; NMT start; then N cycles of
 *   SYNC, wait for every TPDO1, send every RPDO1,
 * the controlword of each drive stepping through shutdown, switch on and
 * enable operation as its TPDO1 statusword reports the states (fault reset
 * on a fault), the target torque being the core IDM at the home pose with
 * zero velocity (gravity compensation) plus joint PD toward the home angles
 * (sim/stub_ctl.h) on the reported encoder angles, in per mille of the rated
 * torque. The RPDOs after the last cycle's TPDOs say shutdown; one more SYNC
 * latches them and its TPDO1s give the final statuswords; then NMT stop.
 * The run thus sends N + 1 SYNCs: against a lockstep plant, N = periods - 1.
 *
 * The master sends each SYNC as soon as the previous cycle is complete, so a
 * lockstep plant runs as fast as the round trip allows; --realtime paces
 * the SYNCs to 2 ms of wall clock instead.
 *
 * Exit status: 0 every drive reached operation enabled and ended in ready
 * to switch on without a timeout or fault; 1 bad usage; 2 otherwise.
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
#include "canopen/co_sdo.h"
#include "robot/robot_params.h"
#include "stub_ctl.h"

#define NLEG LINDY_MAX_LEGS
#define PERIOD_NS 2000000LL
#define RESET_RESEND_S 0.5 /* a reset sent before the plant listens is lost: say it again */
#define SDO_TIMEOUT_S 1.0
#define TWO_PI 6.283185307179586

typedef struct {
    const char *bus, *robot;
    long cycles;
    double timeout_s;
    int heartbeat_ms, realtime, quiet;
} options_t;

typedef struct {
    lindy_can_t *can;
    lindy_stub_ctl_t law;
    const lindy_robot_params_t *p;
    int n;
    double rated_nm[NLEG];
    uint16_t sw[NLEG], cw[NLEG];
    double q[NLEG], q_prev[NLEG];
    int have_q;
    uint8_t booted[NLEG], got_tpdo[NLEG];
    int sdo_node;                 /* node whose SDO response is awaited, 0: none */
    int sdo_done;
    lindy_co_sdo_msg_t sdo_resp;
    long syncs, timeouts, enabled_cycles, faults, emcy;
    double tau_max_nm;
} master_t;

static master_t g_m;
static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void usage(const char *prg)
{
    fprintf(stderr,
            "Usage: %s [options]\n"
            "A minimal CiA 402 master: boots, configures and enables the drives 1..4, then holds the arm\n"
            "with gravity compensation + joint PD in cyclic synchronous torque mode.\n\n"
            "  -b, --can-bus SPEC     loopback[:GROUP:PORT] | socketcan:IF | auto (default)\n"
            "  -n, --cycles N         torque cycles before the disabling SYNC (default 100)\n"
            "  -r, --robot NAME       parameter set (default quattro)\n"
            "  -t, --timeout S        longest wait for boot-ups, one SDO or one cycle's TPDOs (default 5)\n"
            "      --heartbeat-ms MS  0x1017 written to every drive (default 100)\n"
            "      --realtime         pace the SYNCs to 2 ms of wall clock\n"
            "  -q, --quiet            no start-up line\n"
            "  -h, --help\n"
            "Exit status: 0 ok, 1 bad usage, 2 timeout, fault or drive not enabled.\n",
            prg);
}

static int parse_args(int argc, char **argv, options_t *o)
{
    static const struct option lo[] = {
        { "can-bus", required_argument, 0, 'b' }, { "cycles", required_argument, 0, 'n' },
        { "robot", required_argument, 0, 'r' },   { "timeout", required_argument, 0, 't' },
        { "heartbeat-ms", required_argument, 0, 'H' }, { "realtime", no_argument, 0, 'R' },
        { "quiet", no_argument, 0, 'q' },         { "help", no_argument, 0, 'h' },
        { 0, 0, 0, 0 },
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
        case 'h': usage(argv[0]); exit(0);
        default: usage(argv[0]); return 1;
        }
    }
    if (optind < argc) return fprintf(stderr, "unexpected argument '%s'\n", argv[optind]), 1;
    if (!lindy_params_find(o->robot)) return fprintf(stderr, "--robot: unknown parameter set '%s'\n", o->robot), 1;
    return 0;
}

//---------------------------------------------------------------- bus

static int send(master_t *m, uint16_t id, uint8_t dlc, const uint8_t *data)
{
    lindy_can_frame_t f = { .id = id, .dlc = dlc };
    if (dlc) memcpy(f.data, data, dlc);
    int rc = lindy_can_send(m->can, &f);
    if (rc) fprintf(stderr, "lindy-cia402-master: send 0x%03x: %s\n", id, lindy_can_strerror(rc));
    return rc ? -1 : 0;
}

static int nmt(master_t *m, uint8_t cmd)
{
    uint8_t d[2] = { cmd, 0 };
    return send(m, LINDY_CO_COB_NMT, 2, d);
}

static int node_of(uint16_t cob, uint16_t base, const master_t *m)
{
    int id = (int)cob - (int)base;
    return id >= 1 && id <= m->n ? id : 0;
}

static void on_frame(master_t *m, const lindy_can_frame_t *cf)
{
    if (cf->id & (LINDY_CAN_EFF_FLAG | LINDY_CAN_RTR_FLAG | LINDY_CAN_ERR_FLAG)) return;
    lindy_co_frame_t f = { .cob_id = (uint16_t)cf->id, .dlc = cf->dlc };
    memcpy(f.data, cf->data, sizeof f.data);
    int id;
    if ((id = node_of(f.cob_id, LINDY_CO_COB_HEARTBEAT, m)) && f.dlc == 1 && f.data[0] == LINDY_CO_NMT_INITIALISING) {
        m->booted[id - 1] = 1;
    } else if ((id = node_of(f.cob_id, LINDY_CO_COB_TPDO1, m)) && f.dlc == 6) {
        m->sw[id - 1] = (uint16_t)(f.data[0] | f.data[1] << 8);
        int32_t pos = (int32_t)((uint32_t)f.data[2] | (uint32_t)f.data[3] << 8 | (uint32_t)f.data[4] << 16 |
                                (uint32_t)f.data[5] << 24);
        const lindy_actuator_params_t *a = &m->p->leg[id - 1].act;
        m->q[id - 1] = (double)pos * TWO_PI / ((double)a->encoder_counts * (double)a->gear_ratio);
        m->got_tpdo[id - 1] = 1;
    } else if ((id = node_of(f.cob_id, LINDY_CO_COB_SDO_TX, m)) && id == m->sdo_node) {
        if (lindy_co_sdo_parse_response(&f, (uint8_t)id, &m->sdo_resp) != LINDY_CO_SDO_INVALID) m->sdo_done = 1;
    } else if ((id = node_of(f.cob_id, LINDY_CO_COB_EMCY, m)) && f.dlc == 8) {
        m->emcy++;
        uint16_t code = (uint16_t)(f.data[0] | f.data[1] << 8);
        if (code) fprintf(stderr, "lindy-cia402-master: EMCY from node %d: 0x%04x\n", id, code);
    }
}

/* Handles frames until done(m) or the deadline; returns 0 when done. */
static int wait_until(master_t *m, double deadline, int (*done)(const master_t *))
{
    while (!done(m)) {
        if (g_stop) return -1;
        lindy_can_frame_t f;
        int rc = lindy_can_recv(m->can, &f);
        if (rc == 0) {
            on_frame(m, &f);
            continue;
        }
        if (rc != LINDY_CAN_EAGAIN) return -1;
        double left = deadline - mono_s();
        if (left <= 0) return -1;
        struct pollfd pfd = { .fd = lindy_can_fd(m->can), .events = POLLIN };
        if (poll(&pfd, 1, (int)ceil(left * 1e3)) < 0 && errno != EINTR) return -1;
    }
    return 0;
}

static int all_booted(const master_t *m)
{
    for (int i = 0; i < m->n; i++)
        if (!m->booted[i]) return 0;
    return 1;
}

static int all_tpdo(const master_t *m)
{
    for (int i = 0; i < m->n; i++)
        if (!m->got_tpdo[i]) return 0;
    return 1;
}

static int sdo_done(const master_t *m) { return m->sdo_done; }

//---------------------------------------------------------------- set-up

static int boot(master_t *m, double timeout_s)
{
    double end = mono_s() + timeout_s;
    while (!all_booted(m)) {
        memset(m->booted, 0, sizeof m->booted);
        if (nmt(m, LINDY_CO_NMT_CMD_RESET_COMM)) return -1;
        double until = fmin(end, mono_s() + RESET_RESEND_S);
        if (wait_until(m, until, all_booted) == 0) return 0;
        if (g_stop || mono_s() >= end) break;
    }
    if (all_booted(m)) return 0;
    fprintf(stderr, "lindy-cia402-master: boot-up missing from node(s)");
    for (int i = 0; i < m->n; i++)
        if (!m->booted[i]) fprintf(stderr, " %d", i + 1);
    fprintf(stderr, " within %g s\n", timeout_s);
    return -1;
}

/* One expedited transfer; value in/out. Returns 0 or -1 (message printed). */
static int sdo(master_t *m, int node, int write, uint16_t index, uint8_t sub, uint32_t *value, uint8_t size)
{
    lindy_co_frame_t req;
    int rc = write ? lindy_co_sdo_download_req(&req, (uint8_t)node, index, sub, *value, size)
                   : lindy_co_sdo_upload_req(&req, (uint8_t)node, index, sub);
    if (rc) return -1;
    m->sdo_node = node;
    m->sdo_done = 0;
    if (send(m, req.cob_id, req.dlc, req.data)) return -1;
    rc = wait_until(m, mono_s() + SDO_TIMEOUT_S, sdo_done);
    m->sdo_node = 0;
    if (rc) {
        fprintf(stderr, "lindy-cia402-master: node %d: no SDO response for 0x%04x:%u\n", node, index, sub);
        return -1;
    }
    const lindy_co_sdo_msg_t *r = &m->sdo_resp;
    if (r->kind == LINDY_CO_SDO_ABORT || r->index != index || r->sub != sub ||
        r->kind != (write ? LINDY_CO_SDO_DOWNLOAD : LINDY_CO_SDO_UPLOAD)) {
        fprintf(stderr, "lindy-cia402-master: node %d: SDO 0x%04x:%u failed (abort 0x%08x)\n", node, index, sub,
                r->kind == LINDY_CO_SDO_ABORT ? r->abort_code : 0u);
        return -1;
    }
    if (!write) *value = r->value;
    return 0;
}

static int configure(master_t *m, const options_t *o)
{
    for (int id = 1; id <= m->n; id++) {
        uint32_t mode = 10, rated = 0, hb = (uint32_t)o->heartbeat_ms;
        if (sdo(m, id, 1, LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, &mode, 1) ||
            sdo(m, id, 0, LINDY_CO_OD_6076_RATED_TORQUE, 0, &rated, 4) ||
            sdo(m, id, 1, LINDY_CO_OD_1017_HEARTBEAT_MS, 0, &hb, 2))
            return -1;
        if (rated == 0) {
            fprintf(stderr, "lindy-cia402-master: node %d reports rated torque 0\n", id);
            return -1;
        }
        m->rated_nm[id - 1] = 1e-3 * (double)rated;
    }
    return nmt(m, LINDY_CO_NMT_CMD_START);
}

//---------------------------------------------------------------- cycles

/* The controlword that moves a drive one step toward operation enabled. */
static uint16_t next_cw(uint16_t sw, uint16_t cw_prev, long *faults)
{
    if ((sw & LINDY_CO_SW_STATE_MASK_SHORT) == LINDY_CO_SW_FAULT) {
        (*faults)++;
        /* fault reset acts on the rising edge of bit 7 */
        return cw_prev & LINDY_CO_CW_FAULT_RESET ? 0 : LINDY_CO_CW_CMD_FAULT_RESET;
    }
    if ((sw & LINDY_CO_SW_STATE_MASK_SHORT) == LINDY_CO_SW_STATE_SWITCH_ON_DISABLED) return LINDY_CO_CW_CMD_SHUTDOWN;
    switch (sw & LINDY_CO_SW_STATE_MASK_LONG) {
    case LINDY_CO_SW_STATE_READY_TO_SWITCH_ON: return LINDY_CO_CW_CMD_SWITCH_ON;
    case LINDY_CO_SW_STATE_SWITCHED_ON:
    case LINDY_CO_SW_STATE_OPERATION_ENABLED: return LINDY_CO_CW_CMD_ENABLE_OPERATION;
    default: return LINDY_CO_CW_CMD_SHUTDOWN;
    }
}

static int16_t per_mille(double tau_joint, double gear, double rated_nm)
{
    double pm = round(1000.0 * tau_joint / gear / rated_nm);
    return (int16_t)fmax(-32768.0, fmin(32767.0, pm));
}

static int send_rpdos(master_t *m, int disable)
{
    double tau[NLEG] = { 0 }, qd[NLEG] = { 0 };
    if (!disable) {
        for (int i = 0; i < m->n; i++)
            qd[i] = m->have_q ? (m->q[i] - m->q_prev[i]) / (1e-9 * (double)PERIOD_NS) : 0.0;
        if (lindy_stub_ctl_torque(&m->law, m->law.home, m->q, qd, tau) != LINDY_OK) {
            fprintf(stderr, "lindy-cia402-master: control law failed\n");
            return -1;
        }
    }
    memcpy(m->q_prev, m->q, sizeof m->q);
    m->have_q = 1;
    int all_enabled = 1;
    for (int i = 0; i < m->n; i++) {
        uint16_t cw = disable ? LINDY_CO_CW_CMD_SHUTDOWN : next_cw(m->sw[i], m->cw[i], &m->faults);
        m->cw[i] = cw;
        if ((m->sw[i] & LINDY_CO_SW_STATE_MASK_LONG) != LINDY_CO_SW_STATE_OPERATION_ENABLED) all_enabled = 0;
        if (fabs(tau[i]) > m->tau_max_nm) m->tau_max_nm = fabs(tau[i]);
        int16_t t = per_mille(tau[i], (double)m->p->leg[i].act.gear_ratio, m->rated_nm[i]);
        uint8_t d[4] = { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)(uint16_t)t, (uint8_t)((uint16_t)t >> 8) };
        if (send(m, (uint16_t)(LINDY_CO_COB_RPDO1 + i + 1), 4, d)) return -1;
    }
    m->enabled_cycles += all_enabled;
    return 0;
}

/* SYNC, then every TPDO1 (bounded). Returns 0, or -1 on a timeout. */
static int sync_cycle(master_t *m, double timeout_s)
{
    memset(m->got_tpdo, 0, sizeof m->got_tpdo);
    if (send(m, LINDY_CO_COB_SYNC, 0, NULL)) return -1;
    m->syncs++;
    if (wait_until(m, mono_s() + timeout_s, all_tpdo) == 0) return 0;
    if (!g_stop) {
        m->timeouts++;
        fprintf(stderr, "lindy-cia402-master: SYNC %ld: TPDO1 missing after %g s\n", m->syncs, timeout_s);
    }
    return -1;
}

static void pace(const struct timespec *t0, long k)
{
    long long ns = (long long)t0->tv_nsec + (long long)k * PERIOD_NS;
    struct timespec dl = { t0->tv_sec + (time_t)(ns / 1000000000LL), (long)(ns % 1000000000LL) };
    while (!g_stop && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, NULL) == EINTR) {
    }
}

static int run(master_t *m, const options_t *o)
{
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long c = 0; c <= o->cycles; c++) {
        if (o->realtime) pace(&t0, c);
        if (sync_cycle(m, o->timeout_s)) return -1;
        if (c < o->cycles && send_rpdos(m, c == o->cycles - 1)) return -1;
    }
    return 0;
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
    if (lindy_stub_ctl_init(&m->law, m->p) != LINDY_OK) {
        fprintf(stderr, "lindy-cia402-master: core model rejected '%s'\n", o.robot);
        return 2;
    }
    char info[256];
    int rc = lindy_can_open(&m->can, o.bus, info, sizeof info);
    if (rc) {
        fprintf(stderr, "lindy-cia402-master: CAN bus '%s': %s\n", o.bus, info);
        return 2;
    }
    if (!o.quiet) fprintf(stderr, "lindy-cia402-master: %s, %d drives, %ld cycles\n", lindy_can_name(m->can), m->n, o.cycles);
    double w0 = mono_s();
    rc = boot(m, o.timeout_s);
    if (rc == 0) rc = configure(m, &o);
    if (rc == 0) rc = run(m, &o);
    if (nmt(m, LINDY_CO_NMT_CMD_STOP)) rc = -1;
    int final_ok = 1;
    for (int i = 0; i < m->n; i++)
        if ((m->sw[i] & LINDY_CO_SW_STATE_MASK_LONG) != LINDY_CO_SW_STATE_READY_TO_SWITCH_ON) final_ok = 0;
    if (rc == 0 && (!final_ok || m->enabled_cycles == 0 || m->faults)) rc = -1;
    double wall = mono_s() - w0;
    fprintf(stderr,
            "lindy-cia402-master summary (%s)\n"
            "  SYNCs %ld, cycles with every drive enabled %ld, timeouts %ld, faults seen %ld, EMCY %ld\n"
            "  max joint torque %.3f Nm, wall time %.3f s (%.1f us per SYNC)\n"
            "  final statuswords",
            g_stop ? "stopped by signal" : rc ? "failed" : "completed", m->syncs, m->enabled_cycles, m->timeouts,
            m->faults, m->emcy, m->tau_max_nm, wall, m->syncs ? 1e6 * wall / (double)m->syncs : 0.0);
    for (int i = 0; i < m->n; i++) fprintf(stderr, " 0x%04x", m->sw[i]);
    fprintf(stderr, "\n");
    lindy_can_close(m->can);
    if (g_stop) return 0;
    return rc ? 2 : 0;
}
