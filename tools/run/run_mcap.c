/* lindy-run's DIR/run.mcap; see run_mcap.h. */
#define _GNU_SOURCE
#include "run_mcap.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

/* tools/lcmlog_to_mcap.py's exit status when its Python lacks the mcap or lcm package */
#define CONVERTER_NO_PACKAGES 3

/* s as one single-quoted shell word: each ' becomes '\''. 0, or -1 when it does not fit. */
static int quote(char *out, size_t cap, const char *s)
{
    size_t n = 0;
    if (cap < 3) return -1;
    out[n++] = '\'';
    for (const char *p = s; *p; p++) {
        if (n + 6 >= cap) return -1;
        if (*p == '\'') { memcpy(out + n, "'\\''", 4); n += 4; }
        else out[n++] = *p;
    }
    out[n++] = '\'';
    out[n] = 0;
    return 0;
}

const char *lindy_run_mcap_name(lindy_run_mcap_t s)
{
    return s == LINDY_RUN_MCAP_WRITTEN ? "written" : s == LINDY_RUN_MCAP_SKIPPED ? "skipped" : "failed";
}

lindy_run_mcap_t lindy_run_mcap(const char *bin_dir, const char *dir, int enabled, int quiet, char *why, size_t whysz)
{
    if (!enabled) {
        snprintf(why, whysz, "run.mcap not written: --no-plots (convert later: tools/lcmlog_to_mcap.py %s/run.lcmlog)", dir);
        return LINDY_RUN_MCAP_SKIPPED;
    }
    /* the build tree's venv and types (build/bin/..), else an installed lindy's types
     * (PREFIX/share/lindy/python) with the python3 on PATH, which must have mcap and lcm */
    char py[1200], types[1200], script[1200];
    snprintf(py, sizeof py, "%s/../venv/bin/python", bin_dir);
    snprintf(types, sizeof types, "%s/../gen/python", bin_dir);
    const int tree = access(types, R_OK) == 0;
    if (!tree) snprintf(types, sizeof types, "%s/../share/lindy/python", bin_dir);
    if (tree && access(py, X_OK)) {
        snprintf(why, whysz, "run.mcap not written: no Python venv at %s (make it with tools/vm/venv_setup.sh)", py);
        return LINDY_RUN_MCAP_SKIPPED;
    }
    if (!tree) snprintf(py, sizeof py, "python3");
    if (access(types, R_OK)) {
        snprintf(why, whysz, "run.mcap not written: no Python LCM types at %s (make build makes them)", types);
        return LINDY_RUN_MCAP_SKIPPED;
    }
    if (lindy_cli_script_path(bin_dir, "lcmlog_to_mcap.py", script, (int)sizeof script)) {
        snprintf(why, whysz, "run.mcap not written: %s not found", script);
        return LINDY_RUN_MCAP_SKIPPED;
    }
    char in[1100], out[1100], qpy[2500], qscript[2500], qin[2300], qout[2300], qtypes[2500], cmd[12500];
    snprintf(in, sizeof in, "%s/run.lcmlog", dir);
    snprintf(out, sizeof out, "%s/run.mcap", dir);
    if (quote(qpy, sizeof qpy, py) || quote(qscript, sizeof qscript, script) || quote(qin, sizeof qin, in) ||
        quote(qout, sizeof qout, out) || quote(qtypes, sizeof qtypes, types)) {
        snprintf(why, whysz, "run.mcap not written: a path is too long");
        return LINDY_RUN_MCAP_FAILED;
    }
    snprintf(cmd, sizeof cmd, "%s %s %s -o %s --types %s%s", qpy, qscript, qin, qout, qtypes, quiet ? " --quiet" : "");
    const int st = system(cmd);
    if (st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0) {
        snprintf(why, whysz, "%s written", out);
        return LINDY_RUN_MCAP_WRITTEN;
    }
    if (st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == CONVERTER_NO_PACKAGES) {
        snprintf(why, whysz, "run.mcap not written: %s lacks the mcap or lcm package (tools/vm/venv_setup.sh)", py);
        return LINDY_RUN_MCAP_SKIPPED;
    }
    snprintf(why, whysz, "run.mcap not written: %s failed (status %d)", script, st);
    return LINDY_RUN_MCAP_FAILED;
}
