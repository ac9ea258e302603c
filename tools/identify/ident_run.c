/* lindy-identify's runs (ident_run.h). */
#define _GNU_SOURCE
#include "ident_run.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

int ident_run_hil(const char *scen, const char *run_dir, const char *params, unsigned long long seed, int quiet, const char *what)
{
    char bin_dir[1024], bin[1100], seed_s[32], log_path[1024];
    if (lindy_cli_exe_dir(bin_dir, (int)sizeof bin_dir)) return -1;
    snprintf(bin, sizeof bin, "%s/lindy-run", bin_dir);
    snprintf(seed_s, sizeof seed_s, "%llu", seed);
    snprintf(log_path, sizeof log_path, "%s.log", run_dir);
    char *argv[] = { bin, (char *)scen, "--lockstep", "--bus", "loopback", "--out", (char *)run_dir, "--seed", seed_s, "--no-plots",
                     "--quiet", params ? "--params" : NULL, (char *)params, NULL };
    if (!quiet) fprintf(stderr, "lindy-identify: lindy-run, %s ...\n", what);
    const pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        FILE *log = fopen(log_path, "w");
        if (!log || dup2(fileno(log), 1) < 0 || dup2(fileno(log), 2) < 0) _exit(127);
        execv(bin, argv);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

