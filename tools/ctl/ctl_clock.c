/* The controller's clocks; see ctl_clock.h. */
#define _GNU_SOURCE
#include "ctl_clock.h"

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

int64_t lindy_clock_mono_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000LL + t.tv_nsec;
}

void lindy_clock_rt_setup(lindy_clock_t *c, int prio, int cpu, char *msg, size_t msgsz)
{
    char why[3][96] = { "", "", "" };
    struct sched_param sp = { .sched_priority = prio };
    c->fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    if (!c->fifo) snprintf(why[0], sizeof why[0], "SCHED_FIFO refused (%s)", strerror(errno));
    c->locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!c->locked) snprintf(why[1], sizeof why[1], "mlockall refused (%s)", strerror(errno));
    c->pinned = 0;
    if (cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(cpu, &set);
        c->pinned = sched_setaffinity(0, sizeof set, &set) == 0;
        if (!c->pinned) snprintf(why[2], sizeof why[2], "CPU %d affinity refused (%s)", cpu, strerror(errno));
    }
    snprintf(msg, msgsz, "real time: SCHED_FIFO %s, mlockall %s, CPU %s%s%s%s%s%s%s", c->fifo ? "on" : "off",
             c->locked ? "on" : "off", c->pinned ? "pinned" : "free", why[0][0] ? "; " : "", why[0],
             why[1][0] ? "; " : "", why[1], why[2][0] ? "; " : "", why[2]);
}

void lindy_clock_start(lindy_clock_t *c, int64_t period_ns)
{
    c->period_ns = period_ns;
    c->t0_ns = lindy_clock_mono_ns() + period_ns;
}

int64_t lindy_clock_deadline_ns(const lindy_clock_t *c, long k)
{
    return c->t0_ns + (int64_t)k * c->period_ns;
}

int64_t lindy_clock_wait_cycle(const lindy_clock_t *c, long k)
{
    const int64_t dl = lindy_clock_deadline_ns(c, k);
    const struct timespec ts = { (time_t)(dl / 1000000000LL), (long)(dl % 1000000000LL) };
    int rc;
    do {
        rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    } while (rc == EINTR);
    const int64_t late = lindy_clock_mono_ns() - dl;
    return late > 0 ? late : 0;
}
