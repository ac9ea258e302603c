/* lindy-run's report; see run_report.h. */
#include "run_report.h"

#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ctrl/safety.h"
#include "run_ctl_json.h"

static const char *const k_procs[3] = { "lindy-run", "lindy-ctl", "lindy-plant" };

/* A value of the controller's record (an array or object), when it is sound JSON by itself. */
static const char *ctl_block(const char *ctl, const char *key, char *out, size_t outsz, const char *dflt)
{
    const char *v = lindy_run_json_value(ctl, key, out, outsz, NULL);
    return v && (v[0] == '[' || v[0] == '{') && lindy_json_valid(v) ? v : dflt;
}

static void head(FILE *f, const lindy_run_report_t *rp)
{
    char bus[256];
    /* what wrote the file and in which units: the tracking block gives angles in degrees (it is
     * read beside the thesis's tables), every other block in radians */
    fprintf(f, "{\n  \"schema_version\": %d, \"lindy_version\": \"%s\", \"git\": ", LINDY_RUN_METRICS_SCHEMA,
            lindy_cli_version());
    lindy_json_string(f, lindy_cli_git_id());
    fputs(",\n  \"units\": {\"length\": \"m\", \"angle\": \"rad, but deg in tracking (the keys say _deg)\", "
          "\"time\": \"s, or the key's _us / _ms\", \"torque\": \"Nm\", \"image\": \"px\"},\n  \"scenario\": ", f);
    lindy_json_string(f, rp->name);
    fputs(", \"scenario_name\": ", f);
    lindy_json_string(f, rp->scenario_name);
    fputs(", \"scenario_file\": ", f);
    lindy_json_string(f, rp->scenario_file);
    fprintf(f, ",\n  \"mode\": \"%s\", \"bus\": ", rp->realtime ? "realtime" : "lockstep");
    lindy_json_string(f, lindy_run_json_value(rp->ctl, "bus", bus, sizeof bus, rp->bus));
    fprintf(f, ", \"seed\": %llu,\n  \"verdict\": {\"exit\": %d, \"outcome\": ", rp->seed, rp->exit_code);
    lindy_json_string(f, rp->outcome);
    fputs(", \"reason\": ", f);
    lindy_json_string(f, rp->reason);
    static char buf[32768];
    fprintf(f, "},\n  \"faults\": %s,\n", ctl_block(rp->ctl, "faults", buf, sizeof buf, "[]"));
    fprintf(f, "  \"events\": %s,\n  \"rejected\": ", ctl_block(rp->ctl, "events", buf, sizeof buf, "[]"));
    lindy_json_counts_write(f, &rp->rejected);
    fputs(", \"rejected_by\": {", f);
    for (int i = 0; i < 3; i++) {
        fprintf(f, "%s\"%s\": ", i ? ", " : "", k_procs[i]);
        lindy_json_counts_write(f, &rp->rejected_by[i]);
    }
    const lindy_run_metrics_t *m = rp->m;
    fprintf(f, "},\n  \"cycles\": %ld, \"run_cycles\": %ld, \"controller_run_cycles\": %ld, \"deadline_misses\": %ld, "
               "\"final_state\": ", m->cycles, m->run_cycles, rp->run_cycles, m->deadline_misses);
    lindy_json_string(f, rp->final_state);
    fputs(",\n", f);
}

static void blocks(FILE *f, const lindy_run_report_t *rp, lindy_json_nonfinite_t *nf)
{
    const lindy_run_metrics_t *m = rp->m;
    fputs("  \"observer\": {", f);
    lindy_json_field(f, nf, 1, "observer.pos_rmse_m", "%.6g", m->obs_pos_rmse_m);
    lindy_json_field(f, nf, 0, "observer.pos_hausdorff_m", "%.6g", m->obs_pos_hausdorff_m);
    lindy_json_field(f, nf, 0, "observer.rot_rmse_rad", "%.6g", m->obs_rot_rmse_rad);
    lindy_json_field(f, nf, 0, "observer.rot_hausdorff_rad", "%.6g", m->obs_rot_hausdorff_rad);
    lindy_json_field(f, nf, 0, "observer.vel_rmse_mps", "%.6g", m->obs_vel_rmse_mps);
    lindy_json_field(f, nf, 0, "observer.angvel_rmse_radps", "%.6g", m->obs_angvel_rmse_radps);
    fprintf(f, ", \"samples\": %d},\n  \"tracking\": {", m->obs_n);
    lindy_json_field(f, nf, 1, "tracking.pos_err_mean_m", "%.6g", m->pos_err_mean_m);
    lindy_json_field(f, nf, 0, "tracking.pos_err_std_m", "%.6g", m->pos_err_std_m);
    lindy_json_field(f, nf, 0, "tracking.pos_err_max_m", "%.6g", m->pos_err_max_m);
    lindy_json_field(f, nf, 0, "tracking.rot_err_mean_deg", "%.6g", m->rot_err_mean_deg);
    lindy_json_field(f, nf, 0, "tracking.rot_err_std_deg", "%.6g", m->rot_err_std_deg);
    lindy_json_field(f, nf, 0, "tracking.rot_err_max_deg", "%.6g", m->rot_err_max_deg);
    fputs("},\n  \"idm\": {\"nrmse\": [", f);
    for (int i = 0; i < m->motors; i++) {
        char name[32];
        snprintf(name, sizeof name, "idm.nrmse[%d]", i);
        if (i) fputs(", ", f);
        lindy_json_number(f, nf, name, "%.6g", m->idm_nrmse[i]);
    }
    fputs("]", f);
    lindy_json_field(f, nf, 0, "idm.nrmse_max", "%.6g", m->idm_nrmse_max);
    fputs("},\n  \"torque\": {\"max_abs_nm\": [", f);
    for (int i = 0; i < m->motors; i++) {
        char name[32];
        snprintf(name, sizeof name, "torque.max_abs_nm[%d]", i);
        if (i) fputs(", ", f);
        lindy_json_number(f, nf, name, "%.6g", m->tau_max_abs_nm[i]);
    }
    fprintf(f, "], \"saturated_cycles\": %ld},\n  \"timing\": {", m->saturated_cycles);
    lindy_json_field(f, nf, 1, "timing.core_us_p50", "%.2f", m->core_us_p50);
    lindy_json_field(f, nf, 0, "timing.core_us_p99", "%.2f", m->core_us_p99);
    lindy_json_field(f, nf, 0, "timing.core_us_max", "%.2f", m->core_us_max);
    lindy_json_field(f, nf, 0, "timing.wake_jitter_us_p50", "%.2f", m->wake_us_p50);
    lindy_json_field(f, nf, 0, "timing.wake_jitter_us_p99", "%.2f", m->wake_us_p99);
    lindy_json_field(f, nf, 0, "timing.wake_jitter_us_max", "%.2f", m->wake_us_max);
    lindy_json_field(f, nf, 0, "timing.edgefit_us_p50", "%.2f", m->edgefit_us_p50);
    lindy_json_field(f, nf, 0, "timing.vvs_us_p50", "%.2f", m->vvs_us_p50);
    lindy_json_field(f, nf, 0, "timing.ctc_us_p50", "%.2f", m->ctc_us_p50);
    fputs("},\n  ", f);
    lindy_json_field(f, nf, 1, "roi_pred_err_px_max", "%.4f", m->roi_pred_err_px_max);
    fprintf(f, ", \"tracking_losses\": %ld, \"rois\": %ld,\n", m->tracking_losses, m->rois);
}

int lindy_run_write_metrics(const lindy_run_report_t *rp)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/metrics.json", rp->dir);
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "lindy-run: cannot write %s: %s\n", path, strerror(errno)); return -1; }
    lindy_json_nonfinite_t nf;
    memset(&nf, 0, sizeof nf);
    head(f, rp);
    blocks(f, rp, &nf);
    fprintf(f, "  \"telemetry_hash\": \"%016llx\", \"lost_messages\": {\"ground_truth\": %ld, \"telemetry\": %ld}, "
               "\"cycle_offset\": %d,\n", (unsigned long long)rp->hash, rp->lost_gt, rp->lost_tel, rp->m->offset);
    fprintf(f, "  \"processes\": {\"plant_exit\": %d, \"ctl_exit\": %d},\n  \"restarts\": [", rp->plant_exit, rp->ctl_exit);
    for (int i = 0; i < rp->restarts; i++)
        fprintf(f, "%s{\"signal\": %d, \"wall_s\": %.3f, \"last_cycle\": %lld}", i ? ", " : "", rp->restart_at[i].signal,
                rp->restart_at[i].wall_s, rp->restart_at[i].last_cycle);
    fputs("],\n", f);
    fprintf(f, "  \"log\": {\"epoch_us\": %lld, \"can\": %s, \"can_log\": %s, \"mcap\": ", rp->epoch_us,
            rp->can_json ? rp->can_json : "null", rp->can_log ? "\"can.log\"" : "null");
    lindy_json_string(f, rp->mcap ? rp->mcap : "skipped");
    fputs(", \"mcap_note\": ", f);
    lindy_json_string(f, rp->mcap_why ? rp->mcap_why : "");
    fputs("},\n", f);
    char pre[512], wrap[520];
    lindy_preflight_json(rp->preflight, pre, sizeof pre);
    snprintf(wrap, sizeof wrap, "{%s}", pre);
    fprintf(f, "  %s,\n", lindy_json_valid(wrap) ? pre : "\"preflight\": null");
    static char pil[4096];
    if (rp->ctl && lindy_run_json_value(rp->ctl, "pil", pil, sizeof pil, NULL))
        fprintf(f, "  \"pil\": %s,\n", lindy_json_valid(pil) ? pil : "null");
    fputs("  \"plant\": ", f);
    fputs(rp->plant_record ? rp->plant_record : "null", f);
    fputs(",\n  \"nonfinite\": ", f);
    lindy_json_nonfinite_list(f, &nf);
    /* the controller's own record, verbatim: it was checked to be sound JSON */
    fprintf(f, ",\n  \"controller\": %s\n}\n", rp->ctl ? rp->ctl : "null");
    if (fclose(f)) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return -1; }
    return 0;
}

//---------------------------------------------------------------- summary

static void summary_pil(const lindy_run_report_t *rp)
{
    char err[400];
    static char pil[4096];
    const char *b = lindy_run_json_value(rp->ctl, "pil", pil, sizeof pil, "");
    printf("  PIL %s: %.0f cycles on the target, instructions per cycle p50 %.0f, max %.0f; against the host: "
           "torque %.3g Nm, pose %.3g m %.3g rad, %.0f cycles in other states%s%s\n",
           rp->pil, lindy_run_json_number(b, "cycles"), lindy_run_json_number(b, "instr_per_cycle_p50"),
           lindy_run_json_number(b, "instr_per_cycle_max"), lindy_run_json_number(b, "tau_diff_max_nm"),
           lindy_run_json_number(b, "pose_diff_max_m"), lindy_run_json_number(b, "pose_diff_max_rad"),
           lindy_run_json_number(b, "state_diff_cycles"), strstr(b, "\"failed\": true") ? "; FAILED: " : "",
           strstr(b, "\"failed\": true") ? lindy_run_json_value(b, "error", err, sizeof err, "?") : "");
}

static void summary_realtime(const lindy_run_report_t *rp)
{
    const char *ctl = rp->ctl;
    printf("  real time: late cycles %.0f with torque, %.0f without (SYNC interval > %.1f ms), longest %.2f ms; "
           "set-point age max %.2f ms (limit %.1f ms); %.0f periods skipped\n",
           lindy_run_json_number(ctl, "late_cycles_torque"), lindy_run_json_number(ctl, "late_cycles_idle"),
           lindy_run_json_number(ctl, "late_gap_ms"), lindy_run_json_number(ctl, "sync_gap_max_ms"),
           lindy_run_json_number(ctl, "setpoint_age_max_ms"), lindy_run_json_number(ctl, "setpoint_age_limit_ms"),
           lindy_run_json_number(ctl, "skipped_periods"));
    const lindy_preflight_t *p = rp->preflight;
    if (p->ok)
        printf("  pre-flight wake-up p50 %.0f, p99 %.0f, max %.0f us: %s\n", p->p50_us, p->p99_us, p->max_us,
               p->can_hold ? "holds a 2 ms cycle" : "CANNOT hold a 2 ms cycle");
}

/* What the run rode through and what was refused, one line each (only when there was some). */
static void summary_record(const lindy_run_report_t *rp)
{
    if (rp->rejected.n) {
        printf("  rejected messages:");
        for (int i = 0; i < rp->rejected.n; i++)
            printf("%s %s %s %lld", i ? "," : "", rp->rejected.e[i].channel, rp->rejected.e[i].reason,
                   rp->rejected.e[i].count);
        printf("\n");
    }
    static char ev[32768];
    const char *e = ctl_block(rp->ctl, "events", ev, sizeof ev, "[]");
    int n = 0;
    const char *p = strstr(e, "{\"kind\": ");
    for (; p && n < 8; p = strstr(p + 1, "{\"kind\": "), n++) {
        char kind[64];
        printf("%s %s %.3f-%.3f s (%.0f)", n ? "," : "  rode through:", lindy_run_json_value(p, "kind", kind, sizeof kind, "?"),
               lindy_run_json_number(p, "start_s"), lindy_run_json_number(p, "end_s"), lindy_run_json_number(p, "count"));
    }
    if (n) printf("%s (metrics.json \"events\")\n", p ? ", ..." : "");
}

void lindy_run_print_summary(const lindy_run_report_t *rp)
{
    const lindy_run_metrics_t *m = rp->m;
    printf("lindy-run %s (%s, bus %s, lcm %s, seed %llu): %ld cycles, final state %s\n", rp->name,
           rp->realtime ? "realtime" : "lockstep", rp->bus, rp->lcm_url, rp->seed, m->cycles, rp->final_state);
    if (rp->run_cycles > 0) {
        printf("  %-22s %10s %10s %10s\n", "", "mean", "std", "max");
        printf("  %-22s %10.1f %10.1f %10.1f   um\n", "tracking position", 1e6 * m->pos_err_mean_m,
               1e6 * m->pos_err_std_m, 1e6 * m->pos_err_max_m);
        printf("  %-22s %10.4f %10.4f %10.4f   deg\n", "tracking rotation", m->rot_err_mean_deg, m->rot_err_std_deg,
               m->rot_err_max_deg);
    } else {
        printf("  no cycle in RUN: no tracking measured\n");
    }
    printf("  %-22s %10s %10s %10s\n", "", "p50", "p99", "max");
    printf("  %-22s %10.1f %10.1f %10.1f   us\n", "core compute", m->core_us_p50, m->core_us_p99, m->core_us_max);
    printf("  %-22s %10.1f %10.1f %10.1f   us\n", "wake jitter", m->wake_us_p50, m->wake_us_p99, m->wake_us_max);
    if (rp->pil) summary_pil(rp);
    printf("  observer RMSE %.3f mm, %.4f rad; IDM NRMSE max %.3f; deadline misses %ld; ROIs %ld, lost %ld\n",
           1e3 * m->obs_pos_rmse_m, m->obs_rot_rmse_rad, m->idm_nrmse_max, m->deadline_misses, m->rois,
           m->tracking_losses);
    if (rp->realtime) summary_realtime(rp);
    for (int i = 0; i < rp->restarts; i++)
        printf("  restarted: lindy-ctl killed by signal %d at %.2f s of wall time after cycle %lld (metrics.json "
               "\"restarts\"; the restarted controller's log: %s/ctl-restart.log)\n",
               rp->restart_at[i].signal, rp->restart_at[i].wall_s, rp->restart_at[i].last_cycle, rp->dir);
    summary_record(rp);
    if (!strcmp(rp->final_state, "SAFE") || !strcmp(rp->final_state, "FAULT"))
        printf("  stopped (%s): %s\n", rp->final_state, lindy_run_first_fault(rp->dir));
    if (rp->can_json)
        printf("  CAN bus: %ld frames recorded (run.lcmlog LINDY_CAN_FRAME%s), %ld lost (metrics.json \"log\")\n",
               rp->can_frames, rp->can_log ? ", can.log" : "", rp->can_lost);
    else
        printf("  CAN bus: not recorded (the tap could not be opened)\n");
    printf("  %s\n", rp->mcap_why ? rp->mcap_why : "run.mcap not written");
    printf("  outputs: %s/metrics.json, %s/run.lcmlog, %s/run.csv", rp->dir, rp->dir, rp->dir);
    if (rp->can_log) printf(", %s", rp->can_log);
    if (rp->mcap && !strcmp(rp->mcap, "written")) printf(", %s/run.mcap", rp->dir);
    if (rp->plots) printf(", %s/path3d.png, errors.png, torques.png, jitter.png, roi_pred.png", rp->dir);
    printf("\n  verdict: %s (exit %d): %s\n", rp->outcome, rp->exit_code, rp->reason);
}
