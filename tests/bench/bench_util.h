/* Timing helpers shared by the benchmark programs. */
#ifndef LINDY_BENCH_UTIL_H
#define LINDY_BENCH_UTIL_H

#include <time.h>

/** Monotonic clock in ns. */
static inline double bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/** qsort comparator for doubles, ascending. */
static inline int bench_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#endif
