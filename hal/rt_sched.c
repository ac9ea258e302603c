/* Real-time scheduling of a process; see rt_sched.h. */
#define _GNU_SOURCE
#include "rt_sched.h"

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

void lindy_rt_prefault(void *p, size_t n)
{
    volatile unsigned char *b = p;
    const long pg = sysconf(_SC_PAGESIZE);
    const size_t step = pg > 0 ? (size_t)pg : 4096;
    for (size_t i = 0; i < n; i += step) b[i] = b[i];
    if (n) b[n - 1] = b[n - 1];
}

/* The stack the cycle will use, faulted in once (mlockall keeps it). */
static void __attribute__((noinline)) touch_stack(void)
{
    volatile unsigned char reserve[LINDY_RT_STACK_RESERVE];
    memset((void *)reserve, 0, sizeof reserve);
}

void lindy_rt_setup(lindy_rt_t *rt, int prio, int cpu, char *msg, size_t msgsz)
{
    char why[3][96] = { "", "", "" };
    memset(rt, 0, sizeof *rt);
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    rt->ncpu = n > 0 ? (int)n : 1;
    if (prio > 0) {
        struct sched_param sp = { .sched_priority = prio };
        rt->fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
        if (!rt->fifo) snprintf(why[0], sizeof why[0], "SCHED_FIFO refused (%s)", strerror(errno));
    }
    rt->locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!rt->locked) snprintf(why[1], sizeof why[1], "mlockall refused (%s)", strerror(errno));
    if (cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(cpu, &set);
        rt->pinned = sched_setaffinity(0, sizeof set, &set) == 0;
        if (!rt->pinned) snprintf(why[2], sizeof why[2], "CPU %d affinity refused (%s)", cpu, strerror(errno));
    }
    touch_stack();
    char pin[32];
    if (rt->pinned) snprintf(pin, sizeof pin, "pinned to %d of %d", cpu, rt->ncpu);
    else snprintf(pin, sizeof pin, "free (%d online)", rt->ncpu);
    snprintf(msg, msgsz, "real time: SCHED_FIFO %s, mlockall %s, CPU %s%s%s%s%s%s%s",
             rt->fifo ? "on" : prio > 0 ? "off" : "not asked", rt->locked ? "on" : "off", pin, why[0][0] ? "; " : "",
             why[0], why[1][0] ? "; " : "", why[1], why[2][0] ? "; " : "", why[2]);
}
