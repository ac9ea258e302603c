/* lindy-run's report of a run: DIR/metrics.json and the summary on stdout.
 * The verdict (exit code and reason) is decided before either is written,
 * from the processes' own records, and both say it. */
#ifndef LINDY_TOOLS_RUN_REPORT_H
#define LINDY_TOOLS_RUN_REPORT_H

#include <stdint.h>

#include "run_json.h"
#include "run_metrics.h"
#include "run_supervise.h"
#include "run_preflight.h"

/** metrics.json's schema_version: 2 added schema_version, lindy_version, git and units (1 had none). */
#define LINDY_RUN_METRICS_SCHEMA 2

typedef struct {
    const char *name;              /**< the scenario file's base name */
    const char *scenario_name;     /**< its [scenario] name */
    const char *scenario_file;
    const char *dir, *bus, *pil;   /**< pil NULL without */
    const char *lcm_url;           /**< the run's LCM URL, as handed to both processes */
    unsigned long long seed;
    int realtime, plots;
    const lindy_run_metrics_t *m;
    uint64_t hash;
    long lost_gt, lost_tel;
    int plant_exit, ctl_exit;
    const lindy_preflight_t *preflight;
    const char *ctl;               /**< DIR/ctl.json, NULL when missing or not valid JSON */
    const char *plant_record;      /**< the plant's record (JSON), NULL when missing or not valid */
    const char *final_state;       /**< the controller's record's, "none" without one */
    long run_cycles;               /**< the controller's cycles in RUN, -1 without a record */
    int restarts;                  /**< controller crashes lindy-run restarted from (--restart-ctl) */
    const lindy_run_restart_t *restart_at;
    lindy_json_counts_t rejected;  /**< every process's refusals, summed */
    lindy_json_counts_t rejected_by[3]; /**< lindy-run's, lindy-ctl's, lindy-plant's */
    /* the whole-system log (run_canlog.h, run_mcap.h) */
    long long epoch_us;            /**< the wall clock (us since the epoch) that the log's event times add to the sim us */
    const char *can_json;          /**< the "can" object (lindy_run_canlog_json()), NULL: no tap */
    long can_frames, can_lost;
    const char *can_log;           /**< DIR/can.log, NULL when not written */
    const char *mcap, *mcap_why;   /**< lindy_run_mcap_name(), and its line */
    /* the verdict */
    int exit_code;
    const char *outcome;           /**< completed, failed, stalled, interrupted */
    char reason[512];
} lindy_run_report_t;

/** DIR/metrics.json. 0, or -1 with the reason on stderr. */
int lindy_run_write_metrics(const lindy_run_report_t *rp);

/** The summary lines on stdout, the verdict last. */
void lindy_run_print_summary(const lindy_run_report_t *rp);

#endif
