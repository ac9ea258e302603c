/* The real-time pre-flight check of lindy-run --realtime: about a second of
 * the controller's own wake-up pattern (SCHED_FIFO, mlockall, its CPU, 2 ms
 * absolute sleeps) in a child process, before the plant and the controller
 * start, and a verdict on whether this host can hold a 2 ms cycle: the
 * SYNC intervals those wake-ups would give go through the supervisor of
 * core/ctrl/safety.h (README "Real time") holding a robot in READY, so the
 * verdict is its rules':
 *   - a SYNC interval over late_gap_s is a late cycle (counted);
 *   - the extra delay beyond lateness_allow_s a cycle, accumulated, must
 *     stay under lateness_budget_s, or a run would stop on lateness;
 *   - a single wake-up later than setpoint_age_max_s - period (the drives'
 *     RPDO timer less the period) is a stall that stops the robot.
 */
#ifndef LINDY_TOOLS_RUN_PREFLIGHT_H
#define LINDY_TOOLS_RUN_PREFLIGHT_H

#include <stddef.h>

#include "ctrl/safety.h"

typedef struct {
    int ok;                      /**< 1: measured */
    int cycles;
    double p50_us, p99_us, max_us;
    int late;                    /**< wake-ups that would make a late cycle */
    int stalls;                  /**< wake-ups that would stop the robot */
    double bucket_max;           /**< the lateness bucket's highest level, as a fraction of the budget */
    /* can_hold: 1 when the supervisor did not stop */
    int can_hold;                /**< 1: the host holds a 2 ms cycle by the rules */
    char rt[256];                /**< what the scheduler granted */
    char verdict[256];
} lindy_preflight_t;

/** Measures `cycles` periods of so->period_s on cpu (-1: any) at SCHED_FIFO prio and judges
 *  them by the rules of so. Returns 0, or -1 when the child could not run (pf->verdict says why). */
int lindy_preflight_run(lindy_preflight_t *pf, int cycles, int cpu, int prio, const lindy_sm_opts_t *so);

/** The block for metrics.json: "preflight": {...} without a trailing comma. */
void lindy_preflight_json(const lindy_preflight_t *pf, char *out, size_t outsz);

#endif
