/* The plant process's summary and record (plant_run.h). */
#include "plant_run.h"

#include "plant_rx.h"

uint64_t lindy_plant_rejected_inputs(const lindy_plant_run_t *r)
{
    return lindy_lcm_rejected_total(&r->ack_sub.stats) + lindy_lcm_rejected_total(&r->roi_sub.stats);
}

/* The plant's record, its last line in the log (lindy-run copies it into metrics.json). */
void lindy_plant_print_record(const lindy_plant_run_t *r)
{
    lindy_plant_rx_record(stderr, r->st.periods, r->cfg.source == LINDY_PLANT_SRC_LCM ? &r->ack_sub.stats : NULL,
                          r->cam ? &r->roi_sub.stats : NULL);
}

void lindy_plant_summary(const lindy_plant_run_t *r, const lindy_faults_t *faults, const char *outcome)
{
    const lindy_plant_run_stats_t *s = &r->st;
    const lindy_lcm_rx_stats_t *a = &r->ack_sub.stats;
    fprintf(stderr,
            "lindy-plant summary (%s)\n"
            "  mode %s, source %s, seed %llu, dt %g s, period %g s\n"
            "  steps %ld, periods %ld, sim time %.4f s, wall time %.4f s, real-time factor %.2f\n"
            "  max loop violation %.3g m\n"
            "  rejected inputs %llu (acks: stale/duplicate seq %llu, non-finite torque %llu, other %llu; ROI requests %llu), "
            "acks without torque %llu\n"
            "  ack timeouts %llu, tick resends %llu, realtime missed acks %llu\n"
            "  realtime overruns %llu, worst lateness %.3f ms\n"
            "  LCM ack rx: received %llu, gaps %llu (lost %llu), duplicates %llu, out of order %llu, decode errors %llu\n",
            outcome, lindy_plant_mode_name(r->cfg.mode), lindy_plant_src_name(r->cfg.source),
            (unsigned long long)r->cfg.noise.seed, r->cfg.dt_s, LINDY_PERIOD_S, s->steps, s->periods, s->sim_s,
            s->wall_s, s->wall_s > 0 ? s->sim_s / s->wall_s : 0.0, s->viol_max_m,
            (unsigned long long)lindy_plant_rejected_inputs(r),
            (unsigned long long)(a->rejected[LINDY_LCM_REJ_SEQ] + a->rejected[LINDY_LCM_REJ_DUPLICATE]),
            (unsigned long long)a->rejected[LINDY_LCM_REJ_NONFINITE],
            (unsigned long long)(lindy_lcm_rejected_total(a) - a->rejected[LINDY_LCM_REJ_SEQ] -
                                 a->rejected[LINDY_LCM_REJ_DUPLICATE] - a->rejected[LINDY_LCM_REJ_NONFINITE]),
            (unsigned long long)lindy_lcm_rejected_total(&r->roi_sub.stats), (unsigned long long)s->ack_no_tau,
            (unsigned long long)s->ack_timeouts, (unsigned long long)s->tick_resends,
            (unsigned long long)s->ack_missed, (unsigned long long)s->rt_overruns, 1e3 * s->rt_late_max_s,
            (unsigned long long)a->received, (unsigned long long)a->gaps, (unsigned long long)a->lost,
            (unsigned long long)a->duplicates, (unsigned long long)a->out_of_order,
            (unsigned long long)a->decode_errors);
    if (r->bus) {
        const lindy_drive_bus_t *b = r->bus;
        fprintf(stderr,
                "  CAN %s: rx %llu, tx %llu (failed %llu), dropped %llu, rx errors %llu, SYNCs %llu, "
                "fault-dropped rx %llu, tx %llu\n"
                "  SYNC timeouts %llu, realtime periods without SYNC %llu, sync-mode periods run with the master "
                "silent %llu, bus load last %.1f %%, max %.1f %%\n",
                lindy_can_name(b->can), (unsigned long long)b->st.rx, (unsigned long long)b->st.tx,
                (unsigned long long)b->st.tx_failed, (unsigned long long)b->st.rx_dropped,
                (unsigned long long)b->st.rx_errors, (unsigned long long)b->st.syncs,
                (unsigned long long)b->st.rx_filtered, (unsigned long long)b->st.tx_filtered,
                (unsigned long long)s->sync_timeouts, (unsigned long long)s->sync_missed,
                (unsigned long long)s->sync_lost_periods, 100.0 * b->load_last,
                100.0 * b->load_max);
        lindy_drive_bus_print(b, stderr);
    }
    lindy_faults_print(faults, stderr);
    if (!r->cam) {
        lindy_plant_print_record(r);
        return;
    }
    const lindy_camlink_stats_t *c = lindy_camlink_stats(r->cam);
    const lindy_lcm_rx_stats_t *q = &r->roi_sub.stats;
    fprintf(stderr,
            "  camera: requests %llu, frames %llu, rejected %llu (off-sensor %llu, oversize %llu, malformed %llu, "
            "late %llu, busy %llu, render %llu), pending %d\n"
            "  LCM request rx: received %llu, gaps %llu (lost %llu), duplicates %llu, out of order %llu, "
            "decode errors %llu; lockstep waits for a request %llu (timed out %llu); clients started again %llu "
            "(the last %.3f s behind)\n",
            (unsigned long long)c->requests, (unsigned long long)c->frames, (unsigned long long)c->rejected,
            (unsigned long long)c->by_status[1], (unsigned long long)c->by_status[2],
            (unsigned long long)c->by_status[3], (unsigned long long)c->by_status[4],
            (unsigned long long)c->by_status[5], (unsigned long long)c->by_status[6], lindy_camlink_pending(r->cam),
            (unsigned long long)q->received, (unsigned long long)q->gaps, (unsigned long long)q->lost,
            (unsigned long long)q->duplicates, (unsigned long long)q->out_of_order,
            (unsigned long long)q->decode_errors, (unsigned long long)r->roi_waits,
            (unsigned long long)r->roi_wait_timeouts, (unsigned long long)r->roi_client_restarts,
            1e-6 * (double)r->roi_client_off_us);
    lindy_plant_print_record(r);
}

