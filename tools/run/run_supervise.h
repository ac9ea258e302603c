/* lindy-run's supervision of a run: it records while both processes live
 * and never waits without a bound.
 *   - lindy-ctl ends: its last messages are let in (CTL_LAST_S), then the
 *     plant is stopped; the normal end.
 *   - lindy-plant ends first (killed, failed, or its run over before the
 *     controller's): named at once, and the controller is stopped.
 *   - a stall: no new ground truth or telemetry for STALL_S of wall time
 *     while both live (no first message within START_S of the start, for the
 *     boot), or either process stopped (SIGSTOP) for STALL_S. The one that
 *     stalled is named: stopped, or busy without progress, or else, from the
 *     lockstep order (the controller publishes cycle k, then sends SYNC k+1,
 *     the plant answers it with period k+1's truth), the one whose turn it
 *     is. Both are stopped.
 *   - SIGINT or SIGTERM to lindy-run: "interrupted", both stopped.
 *   - with restarts_max > 0 (lindy-run --restart-ctl): lindy-ctl killed by a
 *     signal lindy-run did not send (a crash, kill -9) while the plant runs
 *     is a controller crash: noted (restart[]), the recording told
 *     (lindy_run_rec_restart()), and the controller started again
 *     (restart()), at most restarts_max times; the run goes on.
 * Stopping: SIGTERM to the controller first (it stops the robot, disables
 * the drives and writes its record), SIGTERM to the plant after it, SIGKILL
 * to what is left after their bounds; a stopped (SIGSTOPped) process is
 * killed at once. The children are in a process group of their own and die
 * with lindy-run whatever kills it (run_proc.h). */
#ifndef LINDY_TOOLS_RUN_SUPERVISE_H
#define LINDY_TOOLS_RUN_SUPERVISE_H

#include <signal.h>

#include "lcm_link.h"
#include "run_proc.h"
#include "run_record.h"

#define LINDY_RUN_STALL_S 1.5   /**< the longest genuine silence in lockstep is one frame wait, 1 s */
#define LINDY_RUN_START_S 60.0  /**< set-up and boot (lindy-ctl gives its boot 30 s of wall time) */

typedef enum {
    LINDY_RUN_END_CTL = 0,      /**< lindy-ctl ended (the normal end, whatever its exit status) */
    LINDY_RUN_END_PLANT,        /**< lindy-plant ended while lindy-ctl ran */
    LINDY_RUN_END_STALL,        /**< a process stalled (reason names it) */
    LINDY_RUN_END_SIGNAL,       /**< lindy-run was interrupted */
} lindy_run_end_t;

#define LINDY_RUN_RESTARTS_MAX 3

/** A controller crash lindy-run restarted from. */
typedef struct {
    int signal;                   /**< the signal that ended it */
    double wall_s;                /**< wall seconds from the start of the supervision */
    long long last_cycle;         /**< the newest telemetry recorded before it (-1 none) */
} lindy_run_restart_t;

typedef struct {
    lindy_run_child_t plant, ctl;
    lindy_lcm_link_t *link;
    lindy_run_rec_t *rec;
    volatile sig_atomic_t *stop;  /**< set by lindy-run's SIGINT/SIGTERM handler: the signal's number */
    void (*progress)(void *user, double wall_s); /**< called about 4 times a second, may be NULL */
    void *user;
    int restarts_max;             /**< 0: a crash of the controller ends the run */
    int (*restart)(void *user);   /**< starts lindy-ctl again into ctl: 0, or -1 */
    int restarts;
    lindy_run_restart_t restart_at[LINDY_RUN_RESTARTS_MAX];
    /* the outcome */
    lindy_run_end_t end;
    char reason[400];
} lindy_run_super_t;

/** Records until the run ends, then stops both children; s->end and s->reason say how it ended. */
void lindy_run_supervise(lindy_run_super_t *s);

#endif
