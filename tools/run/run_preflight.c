/* The real-time pre-flight check; see run_preflight.h. */
#define _GNU_SOURCE
#include "run_preflight.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "rt_sched.h"

#define PREFLIGHT_MAX 5000

typedef struct {
    int n;
    float late_us[PREFLIGHT_MAX];
    char rt[256];
} sample_t;

static int64_t mono_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000LL + t.tv_nsec;
}

/* In the child: the controller's own wake-up loop, absolute deadlines on a grid that moves
 * after a wake-up more than a period late (tools/ctl/ctl_clock.h). */
static void measure(sample_t *s, int cycles, int period_us, int cpu, int prio)
{
    lindy_rt_t rt;
    lindy_rt_setup(&rt, prio, cpu, s->rt, sizeof s->rt);
    const int64_t period = (int64_t)period_us * 1000;
    int64_t dl = mono_ns() + period;
    for (s->n = 0; s->n < cycles; s->n++, dl += period) {
        const struct timespec ts = { (time_t)(dl / 1000000000LL), (long)(dl % 1000000000LL) };
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
        }
        const int64_t late = mono_ns() - dl;
        s->late_us[s->n] = (float)(late > 0 ? 1e-3 * (double)late : 0.0);
        if (late > period) dl += late;
    }
}

static int cmp_float(const void *a, const void *b)
{
    const float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static int write_all(int fd, const void *p, size_t n)
{
    const char *c = p;
    while (n > 0) {
        const ssize_t w = write(fd, c, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        c += w;
        n -= (size_t)w;
    }
    return 0;
}

static int read_all(int fd, void *p, size_t n)
{
    char *c = p;
    while (n > 0) {
        const ssize_t r = read(fd, c, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return -1;
        c += r;
        n -= (size_t)r;
    }
    return 0;
}

int lindy_preflight_run(lindy_preflight_t *pf, int cycles, int cpu, int prio, const lindy_sm_opts_t *so)
{
    memset(pf, 0, sizeof *pf);
    const int period_us = (int)lround(1e6 * (double)so->period_s);
    if (cycles < 10 || cycles > PREFLIGHT_MAX || lindy_sm_check_opts(so) != LINDY_OK) {
        snprintf(pf->verdict, sizeof pf->verdict, "pre-flight: bad arguments");
        return -1;
    }
    static sample_t s;
    int fd[2];
    if (pipe(fd)) {
        snprintf(pf->verdict, sizeof pf->verdict, "pre-flight: pipe: %s", strerror(errno));
        return -1;
    }
    fflush(NULL);
    const pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        snprintf(pf->verdict, sizeof pf->verdict, "pre-flight: fork: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        close(fd[0]);
        measure(&s, cycles, period_us, cpu, prio);
        _exit(write_all(fd[1], &s, sizeof s) ? 1 : 0);
    }
    close(fd[1]);
    const int got = read_all(fd[0], &s, sizeof s);
    close(fd[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (got || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || s.n != cycles) {
        snprintf(pf->verdict, sizeof pf->verdict, "pre-flight: the measuring process failed");
        return -1;
    }
    pf->ok = 1;
    pf->cycles = s.n;
    snprintf(pf->rt, sizeof pf->rt, "%s", s.rt);
    /* The supervisor itself judges the wake-ups, holding a robot in READY: the SYNC interval of
     * cycle k is a period plus its wake-up latency less the previous cycle's (unless the grid
     * moved), and the set-point goes out about as late as the SYNC. */
    lindy_sm_t sm;
    if (lindy_sm_init(&sm, so) != LINDY_OK || lindy_sm_booted(&sm, 0) != LINDY_OK) {
        snprintf(pf->verdict, sizeof pf->verdict, "pre-flight: the supervisor refused its options");
        return -1;
    }
    lindy_sm_input_t in;
    memset(&in, 0, sizeof in);
    in.drives_enabled = in.camera_ok = in.have_pose = 1;
    for (int i = 0; i < 4; i++) in.pose[i] = LINDY_R(0.5) * (so->work_min[i] + so->work_max[i]);
    in.sync_gap_us = in.setpoint_age_us = period_us;
    lindy_sm_step(&sm, &in);
    const int64_t limit_us = (int64_t)(1e6 * (double)so->setpoint_age_max_s);
    double prev = 0;
    for (int i = 0; i < s.n; i++) {
        const double w = s.late_us[i];
        in.t_us = (int64_t)(i + 1) * period_us;
        in.sync_gap_us = in.setpoint_age_us = (int64_t)llround(period_us + w - prev);
        pf->stalls += in.setpoint_age_us >= limit_us;
        lindy_sm_step(&sm, &in);
        prev = w > period_us ? 0 : w;
    }
    pf->late = (int)sm.late_cycles;
    pf->bucket_max = (double)sm.late_level_max_us / (1e6 * (double)so->lateness_budget_s);
    const double stall_us = 1e6 * (double)so->setpoint_age_max_s - period_us;
    qsort(s.late_us, (size_t)s.n, sizeof s.late_us[0], cmp_float);
    pf->p50_us = s.late_us[s.n / 2];
    pf->p99_us = s.late_us[(int)((long)s.n * 99 / 100)];
    pf->max_us = s.late_us[s.n - 1];
    pf->can_hold = sm.fault.cause == LINDY_CAUSE_NONE;
    if (pf->can_hold)
        snprintf(pf->verdict, sizeof pf->verdict,
                 "this host holds a %d us cycle: %d late of %d, lateness bucket at most %.0f %% of its budget", period_us,
                 pf->late, s.n, 100 * pf->bucket_max);
    else if (sm.fault.cause == LINDY_CAUSE_DEADLINE)
        snprintf(pf->verdict, sizeof pf->verdict,
                 "this host CANNOT hold a %d us cycle: %d wake-up(s) over %.0f us, a stall the drives' RPDO timer would "
                 "not survive: such a stall stops the run",
                 period_us, pf->stalls, stall_us);
    else
        snprintf(pf->verdict, sizeof pf->verdict,
                 "this host CANNOT hold a %d us cycle: %d late of %d, lateness at %.0f %% of its budget: the run would "
                 "stop on sustained lateness",
                 period_us, pf->late, s.n, 100 * pf->bucket_max);
    return 0;
}

void lindy_preflight_json(const lindy_preflight_t *pf, char *out, size_t outsz)
{
    if (!pf->ok) {
        snprintf(out, outsz, "\"preflight\": {\"measured\": false}");
        return;
    }
    snprintf(out, outsz,
             "\"preflight\": {\"measured\": true, \"cycles\": %d, \"wake_us_p50\": %.1f, \"wake_us_p99\": %.1f, "
             "\"wake_us_max\": %.1f, \"late\": %d, \"stalls\": %d, \"lateness_bucket_max\": %.3f, \"can_hold\": %s}",
             pf->cycles, pf->p50_us, pf->p99_us, pf->max_us, pf->late, pf->stalls, pf->bucket_max,
             pf->can_hold ? "true" : "false");
}
