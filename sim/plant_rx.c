/* The plant's LCM receive checks and its record; see plant_rx.h. */
#include "plant_rx.h"

#include <math.h>

#include "lindy_types.h"

lindy_lcm_reject_t lindy_plant_rx_check_ack(const lindy_sim_ack_t *a, int64_t expect, int got, int nleg)
{
    if (a->seq != expect) return LINDY_LCM_REJ_SEQ;
    if (got) return LINDY_LCM_REJ_DUPLICATE;
    if (a->timestamp_us != a->seq * LINDY_PERIOD_US) return LINDY_LCM_REJ_TIMESTAMP;
    if (a->tau_valid != 0 && a->tau_valid != 1) return LINDY_LCM_REJ_RANGE;
    for (int i = 0; i < LINDY_WIRE_NUM_MOTORS; i++) {
        if (!isfinite(a->tau_cmd[i])) return LINDY_LCM_REJ_NONFINITE;
        /* beyond the robot's motors, or without tau_valid, a torque is the sender's zero */
        const int unused = i >= nleg || !a->tau_valid;
        if (fabs(a->tau_cmd[i]) > PLANT_RX_TAU_MAX_NM || (unused && a->tau_cmd[i] != 0)) return LINDY_LCM_REJ_RANGE;
    }
    return LINDY_LCM_REJ_NONE;
}

lindy_lcm_reject_t lindy_plant_rx_check_roi(const lindy_roi_request_t *q, int64_t last_seq, int64_t last_us, int64_t now_us)
{
    if (q->seq <= 0 || q->seq > last_seq + PLANT_RX_ROI_SEQ_WINDOW) return LINDY_LCM_REJ_SEQ;
    if (q->seq <= last_seq) return LINDY_LCM_REJ_DUPLICATE;
    if (q->timestamp_us < 0 || q->timestamp_us < last_us || q->timestamp_us > now_us + 2 * LINDY_PERIOD_US ||
        q->timestamp_us % LINDY_PERIOD_US != 0)
        return LINDY_LCM_REJ_TIMESTAMP;
    return LINDY_LCM_REJ_NONE;
}

static void channel(FILE *f, const char *name, const lindy_lcm_rx_stats_t *s, int *first)
{
    if (!s) return;
    char js[256];
    if (lindy_lcm_rejected_json(s, js, sizeof js) < 0) snprintf(js, sizeof js, "{}");
    fprintf(f, "%s\"%s\": %s", *first ? "" : ", ", name, js);
    *first = 0;
}

void lindy_plant_rx_record(FILE *f, long periods, const lindy_lcm_rx_stats_t *ack, const lindy_lcm_rx_stats_t *roi)
{
    int first = 1;
    fprintf(f, PLANT_RX_RECORD_PREFIX "{\"periods\": %ld, \"rejected\": {", periods);
    channel(f, LINDY_LCM_CH_SIM_ACK, ack, &first);
    channel(f, LINDY_LCM_CH_ROI_REQUEST, roi, &first);
    fprintf(f, "}}\n");
}
