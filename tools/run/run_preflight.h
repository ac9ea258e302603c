/* The real-time pre-flight check of lindy-run --realtime: about a second of
 * the controller's own wake-up pattern (SCHED_FIFO, mlockall, its CPU, 2 ms
 * absolute sleeps) in a child process, before the plant and the controller
 * start, and a verdict on whether this host can hold a 2 ms cycle by the
 * rules of core/ctrl/safety.h (README "Real time"):
 *   - a wake-up later than the late threshold (the set-point held for more
 *     than late_hold_s) makes a late cycle; if more than one cycle in
 *     late_per_cycles is late, the sustained-lateness rule would stop a run;
 *   - a single wake-up later than hold_max_s - period (the drives' RPDO
 *     timer less the period) is a stall that stops the robot.
 */
#ifndef LINDY_TOOLS_RUN_PREFLIGHT_H
#define LINDY_TOOLS_RUN_PREFLIGHT_H

#include <stddef.h>

typedef struct {
    int ok;                      /**< 1: measured */
    int cycles;
    double p50_us, p99_us, max_us;
    int late;                    /**< wake-ups that would make a late cycle */
    int stalls;                  /**< wake-ups that would stop the robot */
    int can_hold;                /**< 1: the host holds a 2 ms cycle by the rules */
    char rt[256];                /**< what the scheduler granted */
    char verdict[256];
} lindy_preflight_t;

/** Measures `cycles` periods of period_us on cpu (-1: any) at SCHED_FIFO prio. The late
 *  threshold and the stall threshold are wake-up latencies in us; late_per_cycles as in
 *  lindy_sm_opts_t. Returns 0, or -1 when the child could not run (pf->verdict says why). */
int lindy_preflight_run(lindy_preflight_t *pf, int cycles, int period_us, int cpu, int prio, double late_us,
                        double stall_us, int late_per_cycles);

/** The block for metrics.json: "preflight": {...} without a trailing comma. */
void lindy_preflight_json(const lindy_preflight_t *pf, char *out, size_t outsz);

#endif
