/* The PIL link on the host: QEMU, the channel, the messages; see pil_host.h. */
#define _GNU_SOURCE
#include "pil_host.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

enum { INJ_NONE, INJ_CORRUPT, INJ_STALL, INJ_EXIT, INJ_HOST_CORRUPT, INJ_HOST_DIGEST };

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void set_err(char *err, size_t errsz, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errsz, fmt, ap);
    va_end(ap);
}

//---------------------------------------------------------------- the process

/* The target's files: build/pil/TARGET/ and the port's plugin, next to build/bin/lindy-ctl. */
static int find_files(const char *target, char *elf, char *markers, char *plugin, size_t sz)
{
    char exe[1024];
    if (lindy_cli_exe_dir(exe, (int)sizeof exe)) return -1;
    snprintf(elf, sz, "%s/../pil/%s/pil.elf", exe, target);
    snprintf(markers, sz, "%s/../pil/%s/pil.markers", exe, target);
    snprintf(plugin, sz, "%s/../port/libicount.so", exe);
    return 0;
}

/* pil.markers: one line "start=0x...,stop=0x..." written by tests/pil/pil.mk. */
static int read_markers(const char *path, char *out, size_t sz)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[128] = "";
    const int ok = fgets(line, sizeof line, f) != NULL;
    fclose(f);
    unsigned long long s, e;
    if (!ok || sscanf(line, "start=0x%llx,stop=0x%llx", &s, &e) != 2 || s == 0 || e == 0) return -1;
    snprintf(out, sz, "start=0x%llx,stop=0x%llx", s, e);
    return 0;
}

static void parse_inject(lindy_pil_t *p, char *append, size_t sz)
{
    append[0] = 0;
    const char *v = getenv("LINDY_PIL_INJECT");
    if (!v || !*v) return;
    static const struct { const char *name; int kind; } kinds[] = {
        { "corrupt", INJ_CORRUPT }, { "stall", INJ_STALL }, { "exit", INJ_EXIT },
        { "host-corrupt", INJ_HOST_CORRUPT }, { "host-digest", INJ_HOST_DIGEST }
    };
    const char *colon = strchr(v, ':');
    const size_t len = colon ? (size_t)(colon - v) : strlen(v);
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        if (strlen(kinds[i].name) != len || strncmp(v, kinds[i].name, len) != 0) continue;
        p->inject_kind = kinds[i].kind;
        p->inject_cycle = colon ? strtol(colon + 1, NULL, 10) : 0;
        if (p->inject_kind <= INJ_EXIT) snprintf(append, sz, "inject=%s:%ld", kinds[i].name, p->inject_cycle);
    }
}

/* QEMU with the target's ends of the pipes on descriptors 3 (PIL_WIRE_PATH_IN) and 4
 * (PIL_WIRE_PATH_OUT), its output in DIR/pil.log; nothing else of this process is inherited. */
static pid_t spawn_qemu(const lindy_pil_t *p, char *const argv[], int in_r, int out_w)
{
    char log[1100];
    snprintf(log, sizeof log, "%s/pil.log", p->dir);
    const int logfd = open(log, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (logfd < 0) return -1;
    const pid_t pid = fork();
    if (pid == 0) {
        const int a = fcntl(in_r, F_DUPFD, 10), b = fcntl(out_w, F_DUPFD, 10);
        const int nul = open("/dev/null", O_RDONLY);
        if (a < 0 || b < 0 || nul < 0 || dup2(nul, 0) < 0 || dup2(logfd, 1) < 0 || dup2(logfd, 2) < 0 ||
            dup2(a, 3) < 0 || dup2(b, 4) < 0)
            _exit(127);
        for (int fd = 5; fd < 1024; fd++) close(fd);
        unsetenv("LD_PRELOAD"); /* a test's allocation counter is lindy-ctl's, not QEMU's */
        execvp(argv[0], argv);
        dprintf(2, "lindy-ctl: cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    close(logfd);
    return pid;
}

/* The exit status of QEMU once it has gone (waiting up to wait_ms), else -1. */
static int reap(lindy_pil_t *p, int wait_ms)
{
    if (p->qemu <= 0) return p->target_exit;
    for (int i = 0; i <= wait_ms / 10; i++) {
        int st;
        const pid_t r = waitpid(p->qemu, &st, WNOHANG);
        if (r == p->qemu) {
            p->qemu = -1;
            p->target_exit = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
            return p->target_exit;
        }
        if (r < 0) {
            p->qemu = -1;
            return -1;
        }
        if (i < wait_ms / 10) usleep(10000);
    }
    return -1;
}

static void stop_qemu(lindy_pil_t *p)
{
    if (p->qemu > 0 && reap(p, 0) < 0 && p->qemu > 0) {
        kill(p->qemu, SIGKILL);
        reap(p, 2000);
    }
    if (p->to_fd >= 0) close(p->to_fd);
    if (p->from_fd >= 0) close(p->from_fd);
    p->to_fd = p->from_fd = -1;
}

//---------------------------------------------------------------- the channel

static int write_all(int fd, const uint8_t *b, size_t n, int timeout_ms)
{
    const double end = now_s() + 1e-3 * timeout_ms;
    while (n > 0) {
        const ssize_t w = write(fd, b, n);
        if (w > 0) {
            b += w;
            n -= (size_t)w;
            continue;
        }
        if (w < 0 && errno != EAGAIN && errno != EINTR) return PIL_E_CHANNEL;
        const int left = (int)(1e3 * (end - now_s()));
        if (left <= 0) return PIL_E_TIMEOUT;
        struct pollfd pf = { fd, POLLOUT, 0 };
        poll(&pf, 1, left);
    }
    return PIL_OK;
}

static int read_all(int fd, uint8_t *b, size_t n, double end)
{
    while (n > 0) {
        const ssize_t r = read(fd, b, n);
        if (r > 0) {
            b += r;
            n -= (size_t)r;
            continue;
        }
        if (r == 0) return PIL_E_CHANNEL;
        if (errno != EAGAIN && errno != EINTR) return PIL_E_CHANNEL;
        const int left = (int)(1e3 * (end - now_s()));
        if (left <= 0) return PIL_E_TIMEOUT;
        struct pollfd pf = { fd, POLLIN, 0 };
        poll(&pf, 1, left);
    }
    return PIL_OK;
}

static int send_frame(lindy_pil_t *p, pil_wr_t *w, int type)
{
    const size_t n = pil_wire_end(w, type, ++p->seq);
    if (n == 0) return PIL_E_LENGTH;
    if (p->inject_kind == INJ_HOST_CORRUPT && type == PIL_MSG_STEP && (long)p->d.cycles == p->inject_cycle)
        p->tx[n - 1] ^= 0x80; /* the CRC's last byte */
    return write_all(p->to_fd, p->tx, n, LINDY_PIL_STEP_TIMEOUT_MS);
}

/* The reply of type `type` to the last request, checked (header, CRC, type, seq) and ready
 * in r. An ERROR reply is PIL_E_TARGET with the target's code and detail in *tcode, *tdetail. */
static int receive(lindy_pil_t *p, int type, int timeout_ms, pil_rd_t *r, int *tcode, int *tdetail)
{
    const double end = now_s() + 1e-3 * timeout_ms;
    int rc = read_all(p->from_fd, p->rx, PIL_WIRE_HDR, end);
    if (rc != PIL_OK) return rc;
    int t;
    uint32_t seq, len;
    if ((rc = pil_wire_check_header(p->rx, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len)) != PIL_OK) return rc;
    if ((rc = read_all(p->from_fd, p->rx + PIL_WIRE_HDR, len + PIL_WIRE_CRC, end)) != PIL_OK) return rc;
    if ((rc = pil_wire_check_crc(p->rx, len)) != PIL_OK) return rc;
    if (seq != p->seq) return PIL_E_SEQ;
    pil_wire_reader(r, p->rx, len);
    if (t == PIL_MSG_ERROR) {
        pil_wire_error_t e = { 0, 0 };
        pil_io_t io = { NULL, r };
        pil_wire_io_error(&io, &e);
        if (pil_wire_read_done(r) != PIL_OK) return pil_wire_read_done(r);
        *tcode = e.code;
        *tdetail = e.detail;
        return PIL_E_TARGET;
    }
    return t == type ? PIL_OK : PIL_E_TYPE;
}

/* Why the link failed, in words, with the target's own reason or exit status. */
static void describe(lindy_pil_t *p, int code, int tcode, int tdetail, const char *what)
{
    if (code == PIL_E_TARGET) {
        set_err(p->err, sizeof p->err, "%s: the target refused it (%s, detail %d)", what, pil_wire_err_name(tcode), tdetail);
        return;
    }
    const int st = code == PIL_E_CHANNEL ? reap(p, 1000) : -1;
    if (code == PIL_E_CHANNEL && st >= 0)
        set_err(p->err, sizeof p->err, "%s: the target exited with status %d (see %s/pil.log)", what, st, p->dir);
    else if (code == PIL_E_TIMEOUT)
        set_err(p->err, sizeof p->err, "%s: no reply from the target within %d ms", what,
                p->active ? LINDY_PIL_STEP_TIMEOUT_MS : LINDY_PIL_OPEN_TIMEOUT_MS);
    else
        set_err(p->err, sizeof p->err, "%s: reply %s", what, pil_wire_err_name(code));
}

//---------------------------------------------------------------- open

static void model_message(pil_wire_model_t *wm, const lindy_robot_params_t *params, const lindy_cycle_model_t *cm,
                          const lindy_traj_spec_t *traj)
{
    memset(wm, 0, sizeof *wm);
    snprintf(wm->robot, sizeof wm->robot, "%s", params->name);
    wm->params_digest = pil_wire_params_digest(params);
    wm->cam = cm->cam->p;
    wm->traj = *traj;
    wm->edge = cm->edge;
    wm->roi = cm->roi;
    wm->obs = cm->obs;
    wm->ctc = cm->ctc;
    wm->es_edges = cm->es_edges;
    wm->acquisition = cm->acquisition;
    wm->gate_px = cm->gate_px;
    wm->regrab = cm->regrab;
    wm->ee_window = cm->ee_window;
    wm->sm = cm->sm;
    wm->period_us = cm->period_us;
    wm->lead_us = cm->lead_us;
    wm->exposure_us = cm->exposure_us;
    wm->duration_us = cm->duration_us;
    wm->settle_s = cm->settle_s;
    wm->hold_s = cm->hold_s;
    wm->approach_min_s = cm->approach_min_s;
    wm->approach_accel = cm->approach_accel;
}

int lindy_pil_known(const char *target) { return target && strcmp(target, "cortex-m7") == 0; }

static int start(lindy_pil_t *p, const char *target, char *err, size_t errsz)
{
    char elf[1100], markers[1100], plugin[1100], win[96], append[64];
    if (!lindy_pil_known(target)) return set_err(err, errsz, "--pil '%s': unknown target (known: cortex-m7)", target), -1;
    p->target = "cortex-m7";
    p->board = "mps2-an500";
    if (find_files(target, elf, markers, plugin, sizeof elf)) return set_err(err, errsz, "cannot locate lindy-ctl"), -1;
    if (access(elf, R_OK) || access(plugin, R_OK) || read_markers(markers, win, sizeof win))
        return set_err(err, errsz, "%s, its pil.markers or %s missing: build them with make pil", elf, plugin), -1;
    parse_inject(p, append, sizeof append);
    char plug[2400];
    snprintf(plug, sizeof plug, "%s,%s,counts=%s/pil_icount.bin", plugin, win, p->dir);
    char *argv[24] = { "qemu-system-arm", "-M", (char *)p->board, "-display", "none", "-nodefaults", "-net", "none",
                       "-semihosting-config", "enable=on,target=native", "-kernel", elf, "-plugin", plug, NULL };
    int na = 14;
    if (append[0]) { argv[na++] = "-append"; argv[na++] = append; }
    argv[na] = NULL;
    int to[2], from[2];
    if (pipe2(to, O_CLOEXEC) || pipe2(from, O_CLOEXEC)) return set_err(err, errsz, "pipe: %s", strerror(errno)), -1;
    p->qemu = spawn_qemu(p, argv, to[0], from[1]);
    close(to[0]);
    close(from[1]);
    p->to_fd = to[1];
    p->from_fd = from[0];
    if (p->qemu < 0) return set_err(err, errsz, "cannot start qemu-system-arm: %s", strerror(errno)), -1;
    fcntl(p->to_fd, F_SETFL, O_NONBLOCK);
    fcntl(p->from_fd, F_SETFL, O_NONBLOCK);
    /* a target that has gone must be an error of the write, not the end of lindy-ctl */
    signal(SIGPIPE, SIG_IGN);
    return 0;
}

int lindy_pil_open(lindy_pil_t *p, const char *target, const char *out_dir, const lindy_robot_params_t *params,
                   const lindy_cycle_model_t *cm, const lindy_traj_spec_t *traj, char *err, size_t errsz)
{
    memset(p, 0, sizeof *p);
    p->qemu = -1;
    p->to_fd = p->from_fd = -1;
    p->bye_cycles = p->stack_used = -1;
    p->target_exit = -1;
    p->err_cycle = -1;
    p->d.first_diff_cycle = p->d.tau_max_cycle = -1;
    p->t_open_s = now_s();
    if (out_dir) {
        mkdir(out_dir, 0777);
        snprintf(p->dir, sizeof p->dir, "%s", out_dir);
    } else {
        snprintf(p->dir, sizeof p->dir, "/tmp/lindy-pil-XXXXXX");
        if (!mkdtemp(p->dir)) return set_err(err, errsz, "mkdtemp: %s", strerror(errno)), -1;
        p->tmp_dir = 1;
    }
    if (start(p, target, err, errsz)) return stop_qemu(p), -1;
    pil_wire_model_t wm;
    model_message(&wm, params, cm, traj);
    if (p->inject_kind == INJ_HOST_DIGEST) wm.params_digest ^= 1;
    pil_wr_t w;
    pil_wire_begin(&w, p->tx, sizeof p->tx);
    pil_io_t io = { &w, NULL };
    pil_wire_io_model(&io, &wm);
    int rc = send_frame(p, &w, PIL_MSG_MODEL), tcode = 0, tdetail = 0;
    pil_rd_t r;
    if (rc == PIL_OK) rc = receive(p, PIL_MSG_MODEL_ACK, LINDY_PIL_OPEN_TIMEOUT_MS, &r, &tcode, &tdetail);
    if (rc == PIL_OK) {
        pil_io_t in = { NULL, &r };
        pil_wire_io_ack(&in, &p->ack);
        rc = pil_wire_read_done(&r);
    }
    if (rc != PIL_OK) {
        describe(p, rc, tcode, tdetail, "the model");
        set_err(err, errsz, "%s", p->err);
        return stop_qemu(p), -1;
    }
    if (p->ack.status == PIL_E_ROBOT) {
        set_err(err, errsz, "the target refused the parameter set: host '%s' digest %016llx, image '%s' digest %016llx",
                wm.robot, (unsigned long long)wm.params_digest, p->ack.robot, (unsigned long long)p->ack.params_digest);
        return stop_qemu(p), -1;
    }
    if (p->ack.status != PIL_OK) {
        set_err(err, errsz, "the target refused the model: %s (core status %s)", pil_wire_err_name(p->ack.status),
                lindy_status_name(p->ack.detail));
        return stop_qemu(p), -1;
    }
    /* the model the two libms made: the same inputs, newlib's and glibc's roundings */
    for (int i = 0; i < LINDY_CAMERA_UNDIST_TERMS; i++)
        p->undist_diff = fmax(p->undist_diff, fabs((double)p->ack.undist[i] - (double)cm->cam->undist[i]));
    p->traj_end_diff_s = fabs((double)p->ack.traj_end_s - (double)lindy_traj_duration(cm->traj));
    lindy_real_t x0[4], v0[4], a0[4];
    lindy_traj_eval(cm->traj, 0, x0, v0, a0);
    for (int i = 0; i < 4; i++) p->start_pose_diff = fmax(p->start_pose_diff, fabs((double)p->ack.start_pose[i] - (double)x0[i]));
    p->last_state = LINDY_SM_BOOT;
    p->active = 1;
    return 0;
}

//---------------------------------------------------------------- one cycle

/* The app's calls on the shadow's supervisor since the last step, as events for the target.
 * lindy_sm_booted keeps no time, so the boot is replayed at 0, as lindy-ctl calls it. */
static void app_events(lindy_pil_t *p, const lindy_cycle_t *sh, pil_wire_step_t *s, int64_t t_us)
{
    if (p->last_state == LINDY_SM_BOOT && sh->sm.state == LINDY_SM_INIT) s->events |= PIL_EV_BOOTED;
    for (int c = LINDY_CAUSE_NONE + 1; c < LINDY_CAUSE_COUNT; c++) {
        if (sh->sm.causes[c] == p->last_causes[c]) continue;
        s->events |= PIL_EV_RAISE;
        s->raise_cause = c;
        const int latched = sh->sm.fault.cause == (lindy_sm_cause_t)c;
        s->raise_detail = latched ? sh->sm.fault.detail : 0;
        s->raise_t_us = latched ? sh->sm.fault.t_us : t_us;
        break;
    }
}

static void remember(lindy_pil_t *p, const lindy_cycle_t *sh)
{
    p->last_state = sh->sm.state;
    memcpy(p->last_causes, sh->sm.causes, sizeof p->last_causes);
}

/* From the failed cycle on: the shadow's outputs with zero torque. Its supervisor is stopped
 * once, so that it disables the drives after its stop window and ends SAFE as after any
 * stop; the torque set-points are zero from the first cycle, braking included. */
static void torque_off(lindy_cycle_t *sh, const lindy_cycle_in_t *in, lindy_cycle_out_t *out, int first)
{
    if (first) lindy_sm_raise(&sh->sm, LINDY_CAUSE_OPERATOR, 0, in->t_us);
    for (int i = 0; i < LINDY_NQ_MAX; i++) out->tau[i] = 0;
    out->state = sh->sm.state;
}

static int fail(lindy_pil_t *p, int code, int tcode, int tdetail, long k, lindy_cycle_t *sh,
                const lindy_cycle_in_t *in, lindy_cycle_out_t *out)
{
    char what[48];
    snprintf(what, sizeof what, "cycle %ld", k);
    describe(p, code, tcode, tdetail, what);
    p->err_code = code;
    p->err_cycle = k;
    p->errors[code]++;
    p->failed = 1;
    stop_qemu(p);
    torque_off(sh, in, out, 1);
    return LINDY_PIL_FAILED;
}

int lindy_pil_step(lindy_pil_t *p, const lindy_cycle_model_t *cm, lindy_cycle_t *shadow, const lindy_cycle_in_t *in,
                   lindy_cycle_out_t *out)
{
    const long k = shadow->k;
    if (p->failed) {
        lindy_cycle_step(cm, shadow, in, out);
        torque_off(shadow, in, out, 0);
        return LINDY_PIL_DOWN;
    }
    pil_wire_step_t s;
    memset(&s, 0, sizeof s);
    s.in = *in;
    app_events(p, shadow, &s, in->t_us);
    pil_wr_t w;
    pil_wire_begin(&w, p->tx, sizeof p->tx);
    pil_io_t io = { &w, NULL };
    pil_wire_io_step(&io, &s);
    const int sent = send_frame(p, &w, PIL_MSG_STEP);
    /* the shadow runs while the target computes */
    lindy_cycle_out_t so;
    lindy_cycle_step(cm, shadow, in, &so);
    *out = so;
    remember(p, shadow);
    if (sent != PIL_OK) return fail(p, sent, 0, 0, k, shadow, in, out);
    pil_rd_t r;
    int tcode = 0, tdetail = 0;
    int rc = receive(p, PIL_MSG_OUT, LINDY_PIL_STEP_TIMEOUT_MS, &r, &tcode, &tdetail);
    pil_wire_out_t to;
    memset(&to, 0, sizeof to);
    if (rc == PIL_OK) {
        pil_io_t in_io = { NULL, &r };
        pil_wire_io_out(&in_io, &to);
        rc = pil_wire_read_done(&r);
    }
    if (rc == PIL_OK && to.k != k) rc = PIL_E_CYCLE;
    if (rc != PIL_OK) return fail(p, rc, tcode, tdetail, k, shadow, in, out);
    lindy_pil_compare(&p->d, k, &to.out, &so);
    *out = to.out;
    /* the target has no clock: the stage times are the shadow's, on the host */
    memcpy(out->stage_us, so.stage_us, sizeof out->stage_us);
    return LINDY_PIL_OK;
}

//---------------------------------------------------------------- the end

void lindy_pil_finish(lindy_pil_t *p)
{
    if (!p->active) return;
    if (!p->failed && p->qemu > 0) {
        pil_wr_t w;
        pil_wire_begin(&w, p->tx, sizeof p->tx);
        int rc = send_frame(p, &w, PIL_MSG_QUIT), tcode = 0, tdetail = 0;
        pil_rd_t r;
        if (rc == PIL_OK) rc = receive(p, PIL_MSG_BYE, LINDY_PIL_STEP_TIMEOUT_MS, &r, &tcode, &tdetail);
        pil_wire_bye_t b = { 0, 0 };
        if (rc == PIL_OK) {
            pil_io_t io = { NULL, &r };
            pil_wire_io_bye(&io, &b);
            rc = pil_wire_read_done(&r);
        }
        if (rc == PIL_OK) {
            p->bye_cycles = b.cycles;
            p->stack_used = (long)b.stack_used;
        } else {
            /* the run is over: a bad goodbye is reported, it stops nothing */
            describe(p, rc, tcode, tdetail, "the end of the run");
            p->err_code = rc;
            p->errors[rc]++;
        }
        reap(p, 5000);
    }
    stop_qemu(p);
    char path[1100];
    snprintf(path, sizeof path, "%s/pil_icount.bin", p->dir);
    p->windows = lindy_pil_read_counts(path, &p->instr_max, &p->instr_p50);
    if (p->tmp_dir && !p->failed) {
        unlink(path);
        snprintf(path, sizeof path, "%s/pil.log", p->dir);
        unlink(path);
        rmdir(p->dir);
    }
    p->wall_s = now_s() - p->t_open_s;
}
