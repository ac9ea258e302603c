/* The binaries' --version and their scripts; see cli.h. */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "lindy_version.h"

const char *lindy_cli_version(void) { return LINDY_VERSION; }

const char *lindy_cli_git_id(void) { return LINDY_GIT_ID; }

void lindy_cli_print_version(const char *name)
{
    printf("%s %s (git %s)\n", name, LINDY_VERSION, LINDY_GIT_ID);
    fflush(stdout);
}

int lindy_cli_exe_dir(char *dir, int cap)
{
    if (!dir || cap < 2) return -1;
    const ssize_t n = readlink("/proc/self/exe", dir, (size_t)cap - 1);
    if (n <= 0 || n >= cap - 1) return -1;
    dir[n] = 0;
    char *slash = strrchr(dir, '/');
    if (!slash) return -1;
    *slash = 0;
    return 0;
}

int lindy_cli_script_path(const char *exe_dir, const char *name, char *out, int cap)
{
    static const char *const where[2] = { "%s/../../tools/%s", "%s/../share/lindy/%s" };
    for (int i = 0; i < 2; i++) {
        const int n = snprintf(out, (size_t)cap, where[i], exe_dir, name);
        if (n < 0 || n >= cap) return -1;
        if (access(out, R_OK) == 0) return 0;
    }
    snprintf(out, (size_t)cap, where[0], exe_dir, name);
    return -1;
}
