/* lindy-run's children (lindy-plant, lindy-ctl): started in one process
 * group of their own, each with PR_SET_PDEATHSIG so that they die with
 * lindy-run whatever kills it (kill -9 included); reaped without blocking;
 * watched through /proc (state and CPU time) to name the one that stalls;
 * stopped in order, SIGTERM first, SIGKILL to the group after a bound. */
#ifndef LINDY_TOOLS_RUN_PROC_H
#define LINDY_TOOLS_RUN_PROC_H

#include <sys/types.h>

typedef struct {
    const char *name;     /**< "lindy-plant", "lindy-ctl" */
    pid_t pid;            /**< 0 before the start */
    pid_t pgid;           /**< its process group */
    int done, status;     /**< reaped, and its wait status */
    double done_s;        /**< when it was reaped (CLOCK_MONOTONIC, s) */
} lindy_run_child_t;

/** What /proc says of a running child. */
typedef struct {
    char state;           /**< R, S, D, T (stopped), t (traced), Z, or '?' when unreadable */
    double cpu_s;         /**< user + system CPU time */
} lindy_run_procstat_t;

/**
 * Starts path with argv, stderr to log_path (truncated), LD_PRELOAD = preload when not NULL,
 * in process group pgid (0: a new group led by the child). The child gets SIGKILL when
 * lindy-run dies. Returns 0, or -1 (errno).
 */
int lindy_run_spawn(lindy_run_child_t *c, const char *name, const char *path, char *const argv[], const char *log_path,
                    const char *preload, pid_t pgid);

/** Reaps c if it has ended (no wait). 1 when it has (now or before), 0 when it runs. */
int lindy_run_reap(lindy_run_child_t *c);

/** c's state and CPU time from /proc/PID/stat; state '?' when it cannot be read. */
lindy_run_procstat_t lindy_run_procstat(const lindy_run_child_t *c);

/**
 * Sends sig to c if it has not been reaped, then waits for it to end for up to wait_s,
 * calling idle (may be NULL) between checks. Returns 1 when it has ended.
 */
int lindy_run_stop(lindy_run_child_t *c, int sig, double wait_s, void (*idle)(void *), void *user);

/** SIGKILL to c's process group (what it started too) and to c, then reaps it (blocking). */
void lindy_run_kill(lindy_run_child_t *c);

/** Exit code of a wait status: the code, or 128 + the signal. */
int lindy_run_exit_code(int status);

/** One line on how c ended: "exited with 2", "was killed by signal 9 (Killed)". */
const char *lindy_run_how_ended(const lindy_run_child_t *c, char *out, size_t outsz);

/** CLOCK_MONOTONIC in s. */
double lindy_run_mono_s(void);

#endif
