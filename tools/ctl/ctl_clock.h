/* The controller's clocks (DESIGN §4).
 *
 * lockstep   the cycle time is the plant's: cycle k is t_k = k * 2 ms of
 *            simulated time, advanced by the controller's own SYNC k; there
 *            is no sleeping and no wake-up latency.
 * real time  CLOCK_MONOTONIC absolute deadlines t0 + k * 2 ms, slept with
 *            clock_nanosleep(TIMER_ABSTIME) so that lateness never
 *            accumulates; the wake-up latency (wake minus deadline) is
 *            measured every cycle. A wake more than one period late moves
 *            the grid instead (lindy_clock_wait_cycle): the periods missed
 *            are dropped, not caught up in a burst of SYNCs, so that after a
 *            host stall the drives see one long SYNC interval, as they would
 *            from a stalled controller, and every later cycle still has its
 *            whole period for the drives' and the camera's answers. lindy_clock_rt_setup() asks for SCHED_FIFO,
 *            mlockall and a CPU, and says in one line what it got: an
 *            unprivileged run still works, with more jitter.
 */
#ifndef LINDY_TOOLS_CTL_CLOCK_H
#define LINDY_TOOLS_CTL_CLOCK_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    int fifo, locked, pinned;   /**< what lindy_clock_rt_setup() obtained */
    int64_t t0_ns;              /**< CLOCK_MONOTONIC of cycle 0's deadline */
    int64_t period_ns;
    long skipped;               /**< periods dropped by re-anchoring the grid */
} lindy_clock_t;

/** Now, CLOCK_MONOTONIC, ns. */
int64_t lindy_clock_mono_ns(void);

/** SCHED_FIFO at priority prio, mlockall, affinity to cpu (-1: none), the stack faulted in
 *  (hal/rt_sched.h); a summary in msg. */
void lindy_clock_rt_setup(lindy_clock_t *c, int prio, int cpu, char *msg, size_t msgsz);

/** Starts the deadline grid one period from now. */
void lindy_clock_start(lindy_clock_t *c, int64_t period_ns);

/** Sleeps until the deadline of cycle k; returns the wake-up latency in ns (>= 0). When it
 *  exceeds a period the grid is moved so that cycle k's deadline is the wake-up instant. */
int64_t lindy_clock_wait_cycle(lindy_clock_t *c, long k);

/** The deadline of cycle k, CLOCK_MONOTONIC ns. */
int64_t lindy_clock_deadline_ns(const lindy_clock_t *c, long k);

#endif
