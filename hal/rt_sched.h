/* Real-time scheduling of a process (DESIGN §4): what the controller and the
 * plant ask of the host before a real-time run.
 *
 * lindy_rt_setup() asks for SCHED_FIFO at a priority, mlockall (current and
 * future pages) and, when cpu >= 0, affinity to that CPU; then it touches a
 * stack reserve and the given buffers, so that their page faults happen here
 * and not in the first cycles. Each request may be refused (an unprivileged
 * user, a container): the run still works, with more jitter, and msg says in
 * one line what was obtained and why not.
 */
#ifndef LINDY_HAL_RT_SCHED_H
#define LINDY_HAL_RT_SCHED_H

#include <stddef.h>

#define LINDY_RT_STACK_RESERVE (256 * 1024) /**< bytes of stack touched at set-up */

typedef struct {
    int fifo, locked, pinned;   /**< what was obtained */
    int ncpu;                   /**< CPUs online */
} lindy_rt_t;

/** SCHED_FIFO at prio (0: leave the policy), mlockall, affinity to cpu (-1: none); a summary in msg. */
void lindy_rt_setup(lindy_rt_t *rt, int prio, int cpu, char *msg, size_t msgsz);

/** Writes to every page of [p, p + n): first touch before the cycle starts. */
void lindy_rt_prefault(void *p, size_t n);

#endif
