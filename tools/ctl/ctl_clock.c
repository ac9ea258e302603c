/* The controller's clocks; see ctl_clock.h. */
#define _GNU_SOURCE
#include "ctl_clock.h"

#include <errno.h>
#include <time.h>

#include "rt_sched.h"

int64_t lindy_clock_mono_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000LL + t.tv_nsec;
}

void lindy_clock_rt_setup(lindy_clock_t *c, int prio, int cpu, char *msg, size_t msgsz)
{
    lindy_rt_t rt;
    lindy_rt_setup(&rt, prio, cpu, msg, msgsz);
    c->fifo = rt.fifo;
    c->locked = rt.locked;
    c->pinned = rt.pinned;
}

void lindy_clock_start(lindy_clock_t *c, int64_t period_ns)
{
    c->period_ns = period_ns;
    c->skipped = 0;
    c->t0_ns = lindy_clock_mono_ns() + period_ns;
}

int64_t lindy_clock_deadline_ns(const lindy_clock_t *c, long k)
{
    return c->t0_ns + (int64_t)k * c->period_ns;
}

int64_t lindy_clock_wait_cycle(lindy_clock_t *c, long k)
{
    const int64_t dl = lindy_clock_deadline_ns(c, k);
    const struct timespec ts = { (time_t)(dl / 1000000000LL), (long)(dl % 1000000000LL) };
    int rc;
    do {
        rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    } while (rc == EINTR);
    const int64_t late = lindy_clock_mono_ns() - dl;
    if (late > c->period_ns) {
        c->skipped += (long)(late / c->period_ns);
        c->t0_ns += late;
    }
    return late > 0 ? late : 0;
}
