/* lindy-run's children; see run_proc.h. */
#define _GNU_SOURCE
#include "run_proc.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

double lindy_run_mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int lindy_run_spawn(lindy_run_child_t *c, const char *name, const char *path, char *const argv[], const char *log_path,
                    const char *preload, pid_t pgid)
{
    memset(c, 0, sizeof *c);
    c->name = name;
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        /* The group first, so that lindy-run can signal the whole of it; then the death signal,
         * and a check that the parent did not die before it was set (the signal would never
         * come). A group that has gone (its leader reaped) leaves the child a group of its own. */
        if (setpgid(0, pgid) != 0) setpgid(0, 0);
        if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent) _exit(127);
        /* lindy-run's handlers are its own: the child starts with the defaults */
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        signal(SIGPIPE, SIG_DFL);
        const int fd = open(log_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd >= 0) dup2(fd, 2);
        if (preload) setenv("LD_PRELOAD", preload, 1);
        execv(path, argv);
        fprintf(stderr, "exec %s: %s\n", path, strerror(errno));
        _exit(127);
    }
    /* set from both sides: whichever runs first, the group is in place before either goes on */
    if (setpgid(pid, pgid) != 0 && pgid != 0) setpgid(pid, 0);
    c->pid = pid;
    c->pgid = getpgid(pid) > 0 ? getpgid(pid) : pid;
    return 0;
}

int lindy_run_reap(lindy_run_child_t *c)
{
    if (c->done || c->pid <= 0) return 1;
    int st;
    if (waitpid(c->pid, &st, WNOHANG) != c->pid) return 0;
    c->done = 1;
    c->status = st;
    c->done_s = lindy_run_mono_s();
    return 1;
}

lindy_run_procstat_t lindy_run_procstat(const lindy_run_child_t *c)
{
    lindy_run_procstat_t s = { '?', 0 };
    if (c->done || c->pid <= 0) return s;
    char path[64], buf[1024];
    snprintf(path, sizeof path, "/proc/%d/stat", (int)c->pid);
    FILE *f = fopen(path, "r");
    if (!f) return s;
    const size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    /* after the command name's closing parenthesis: state, then 10 fields to utime, stime */
    const char *p = strrchr(buf, ')');
    unsigned long ut = 0, st = 0;
    char state = '?';
    if (p && sscanf(p + 1, " %c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu", &state, &ut, &st) == 3) {
        const long hz = sysconf(_SC_CLK_TCK);
        s.state = state;
        s.cpu_s = (double)(ut + st) / (double)(hz > 0 ? hz : 100);
    }
    return s;
}

int lindy_run_stop(lindy_run_child_t *c, int sig, double wait_s, void (*idle)(void *), void *user)
{
    if (lindy_run_reap(c)) return 1;
    kill(c->pid, sig);
    const double end = lindy_run_mono_s() + wait_s;
    while (lindy_run_mono_s() < end) {
        if (lindy_run_reap(c)) return 1;
        if (idle) idle(user);
        else usleep(5000);
    }
    return lindy_run_reap(c);
}

void lindy_run_kill(lindy_run_child_t *c)
{
    if (c->pid <= 0 || lindy_run_reap(c)) return;
    /* the group too, while the child holds its number: whatever it started (PIL's emulator)
     * must not outlive the run */
    if (c->pgid > 1 && c->pgid != getpgrp()) kill(-c->pgid, SIGKILL);
    kill(c->pid, SIGKILL);
    int st;
    if (waitpid(c->pid, &st, 0) == c->pid) {
        c->done = 1;
        c->status = st;
        c->done_s = lindy_run_mono_s();
    }
}

int lindy_run_exit_code(int status)
{
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

const char *lindy_run_how_ended(const lindy_run_child_t *c, char *out, size_t outsz)
{
    if (!c->done) snprintf(out, outsz, "is still running");
    else if (WIFSIGNALED(c->status))
        snprintf(out, outsz, "was killed by signal %d (%s)", WTERMSIG(c->status), strsignal(WTERMSIG(c->status)));
    else snprintf(out, outsz, "exited with %d", WEXITSTATUS(c->status));
    return out;
}
