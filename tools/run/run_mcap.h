/* lindy-run's DIR/run.mcap: the run log converted for Foxglove by
 * tools/lcmlog_to_mcap.py, run with the build's Python venv (build/venv, made
 * by tools/vm/venv_setup.sh with the PyPI packages mcap and lcm of
 * tools/vm/requirements.txt) on the Python LCM types the build generates
 * (build/gen/python); an installed lindy (make install) uses its
 * share/lindy/python types and the python3 on PATH. The converter is
 * skipped, and the summary's line says why, with --no-plots, or when the
 * venv, its packages, the types or the script are missing; a converter
 * that ran and failed is reported as failed. */
#ifndef LINDY_TOOLS_RUN_MCAP_H
#define LINDY_TOOLS_RUN_MCAP_H

#include <stddef.h>

typedef enum {
    LINDY_RUN_MCAP_WRITTEN = 0,
    LINDY_RUN_MCAP_SKIPPED,      /**< not asked for (--no-plots) or not possible here: why says which */
    LINDY_RUN_MCAP_FAILED,       /**< the converter ran and failed */
} lindy_run_mcap_t;

/** Converts DIR/run.lcmlog into DIR/run.mcap when enabled; bin_dir is lindy-run's own folder.
 *  why gets one line for the summary and metrics.json. */
lindy_run_mcap_t lindy_run_mcap(const char *bin_dir, const char *dir, int enabled, int quiet, char *why, size_t whysz);

/** "written", "skipped", "failed". */
const char *lindy_run_mcap_name(lindy_run_mcap_t s);

#endif
