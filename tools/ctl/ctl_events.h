/* What a run of lindy-ctl rode through, for DIR/ctl.json "events" (and from
 * there metrics.json): episodes that did not stop the robot, or came before
 * the stop, so that a short camera blackout that ends READY still shows in
 * the record.
 *
 * An episode is one kind of occurrence at cycle times [start, end): the
 * cycle of its first occurrence to one period after its last. Occurrences
 * of a kind join the open episode of that kind when they follow it within
 * its gap (the next cycle for the degraded state, 50 ms for the sporadic
 * ones: stale TPDOs, missed frames, refused messages); count is the cycles
 * or the messages it holds. The table is fixed in size: episodes
 * beyond it are counted as dropped. Nothing allocates; the cycle calls
 * lindy_ctl_events_note().
 */
#ifndef LINDY_TOOLS_CTL_EVENTS_H
#define LINDY_TOOLS_CTL_EVENTS_H

#include <stdint.h>
#include <stdio.h>

typedef enum {
    LINDY_CTL_EV_DEGRADED = 0,     /**< encoder-only state (camera lost): cycles in it */
    LINDY_CTL_EV_STALE_TPDO,       /**< cycles with a drive's TPDOs missing */
    LINDY_CTL_EV_FRAME_MISSED,     /**< cycles whose awaited frame did not come */
    LINDY_CTL_EV_FRAME_REFUSED,    /**< frames the camera driver refused (malformed, unknown, ...) */
    LINDY_CTL_EV_CAMERA_ERROR,     /**< error frames: the camera refused a request */
    LINDY_CTL_EV_RIG_REJECTED,     /**< rig messages (rig_io_t) refused */
    LINDY_CTL_EV_TRUTH_REJECTED,   /**< lockstep: ground-truth messages refused */
    LINDY_CTL_EV_COUNT
} lindy_ctl_event_kind_t;

#define LINDY_CTL_EVENTS_MAX 64
#define LINDY_CTL_EVENT_GAP_US 50000 /**< sporadic occurrences this close are one episode */

typedef struct {
    int kind;                 /**< lindy_ctl_event_kind_t */
    int64_t start_us, end_us; /**< cycle time of the first occurrence, one period after the last */
    long count;
} lindy_ctl_event_t;

typedef struct {
    lindy_ctl_event_t ev[LINDY_CTL_EVENTS_MAX];
    int n;
    int open[LINDY_CTL_EV_COUNT]; /**< index of each kind's newest episode, -1 none */
    long dropped;                 /**< episodes that found the table full */
    int64_t period_us;
} lindy_ctl_events_t;

/** An empty table for cycles of period_us (> 0). */
void lindy_ctl_events_init(lindy_ctl_events_t *e, int64_t period_us);

/** count (> 0) occurrences of kind in the cycle at t_us; nothing when count <= 0. */
void lindy_ctl_events_note(lindy_ctl_events_t *e, int kind, int64_t t_us, long count);

/** Short stable name of a kind ("degraded", "stale_tpdo", ...). */
const char *lindy_ctl_event_name(int kind);

/** The table as a JSON array of {"kind", "start_s", "end_s", "count"}, in order of start. */
void lindy_ctl_events_json(const lindy_ctl_events_t *e, FILE *f);

#endif
