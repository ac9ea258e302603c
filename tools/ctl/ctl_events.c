/* What a run rode through; see ctl_events.h. */
#include "ctl_events.h"

#include <string.h>

static const char *const k_names[LINDY_CTL_EV_COUNT] = {
    "degraded", "stale_tpdo", "frame_missed", "frame_refused", "camera_error", "rig_rejected", "ground_truth_rejected",
};

void lindy_ctl_events_init(lindy_ctl_events_t *e, int64_t period_us)
{
    memset(e, 0, sizeof *e);
    for (int k = 0; k < LINDY_CTL_EV_COUNT; k++) e->open[k] = -1;
    e->period_us = period_us > 0 ? period_us : 1;
}

/* The degraded state is held cycle after cycle: a cycle out of it ends its episode. Missed
 * samples and refused messages come when they come (a lossy bus, a flood): a pause shorter
 * than the gap does not, or a long run's scattered losses would fill the table. */
static int64_t gap_us(const lindy_ctl_events_t *e, int kind)
{
    return kind == LINDY_CTL_EV_DEGRADED ? 0 : LINDY_CTL_EVENT_GAP_US - e->period_us;
}

void lindy_ctl_events_note(lindy_ctl_events_t *e, int kind, int64_t t_us, long count)
{
    if (kind < 0 || kind >= LINDY_CTL_EV_COUNT || count <= 0) return;
    const int i = e->open[kind];
    if (i >= 0 && t_us >= e->ev[i].start_us && t_us <= e->ev[i].end_us + gap_us(e, kind)) {
        e->ev[i].end_us = t_us + e->period_us;
        e->ev[i].count += count;
        return;
    }
    if (e->n == LINDY_CTL_EVENTS_MAX) {
        e->dropped++;
        e->open[kind] = -1;
        return;
    }
    e->ev[e->n] = (lindy_ctl_event_t){ kind, t_us, t_us + e->period_us, count };
    e->open[kind] = e->n++;
}

const char *lindy_ctl_event_name(int kind)
{
    return kind >= 0 && kind < LINDY_CTL_EV_COUNT ? k_names[kind] : "unknown";
}

void lindy_ctl_events_json(const lindy_ctl_events_t *e, FILE *f)
{
    fputc('[', f);
    for (int i = 0; i < e->n; i++) {
        const lindy_ctl_event_t *v = &e->ev[i];
        fprintf(f, "%s{\"kind\": \"%s\", \"start_s\": %.4f, \"end_s\": %.4f, \"count\": %ld}", i ? ", " : "",
                lindy_ctl_event_name(v->kind), 1e-6 * (double)v->start_us, 1e-6 * (double)v->end_us, v->count);
    }
    fputc(']', f);
}
