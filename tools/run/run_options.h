/* lindy-run's command line (README "lindy-run"; the convention of "Versions
 * and exit codes"): the options, and the checks made before anything starts
 * (a bus or LCM URL the processes would refuse, a --calibration file that
 * does not load, --pil with an unknown target or in real time), each bad
 * usage, exit 1, with the reason on stderr.
 */
#ifndef LINDY_TOOLS_RUN_OPTIONS_H
#define LINDY_TOOLS_RUN_OPTIONS_H

#include "conf/conf_set.h"

/* The longest --out: its files' paths (DIR/metrics.json, ...) must fit the path buffers. */
#define LINDY_RUN_OUT_MAX 1000

typedef struct {
    const char *scenario, *bus, *out;
    const char *lcm_url;       /* --lcm-url URL, NULL: the run's own */
    const char *pil;           /* --pil TARGET, NULL without */
    const char *calibration;   /* --calibration FILE, NULL: the scenario's believed camera */
    const char *params;        /* --params FILE, NULL: the controller's IDM on the nominal parameters */
    int realtime, quiet, plots, restart_ctl, video, can_to_lcm;
    long long seed;            /* -1: the scenario's */
    const char *sets[LINDY_CFG_SET_MAX]; /* --set SECTION.KEY=VALUE, in order */
    int nsets;
} lindy_run_options_t;

/** Parses the command line into o: 0, or 1 (bad usage, the reason printed). --help and --version print and exit 0. */
int lindy_run_parse_args(int argc, char **argv, lindy_run_options_t *o);

#endif /* LINDY_TOOLS_RUN_OPTIONS_H */
