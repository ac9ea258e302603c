/* lindy-run's supervision; see run_supervise.h. */
#define _GNU_SOURCE
#include "run_supervise.h"

#include <stdio.h>
#include <string.h>
#include <sys/wait.h>

#define CTL_LAST_S 0.3     /* its last telemetry, in flight when it exits */
#define CTL_STOP_S 2.5     /* SIGTERM: the robot's stop (some 10 ms of cycles), the drives' disable, its record */
#define PLANT_STOP_S 1.0
#define SAMPLE_S 0.1       /* /proc is read at most this often */

typedef struct {
    double t, cpu_ctl, cpu_plant; /* at the last progress */
    double plant_stopped_s, ctl_stopped_s; /* since when each has been in state T, 0 when not */
    double last_sample;
} watch_t;

static void handle(void *user)
{
    lindy_run_super_t *s = user;
    lindy_lcm_handle(s->link, 5);
}

static int stopped(char state) { return state == 'T' || state == 't'; }

/* Samples both processes; 1 when one of them has been stopped (SIGSTOP) for the stall bound. */
static int sample(lindy_run_super_t *s, watch_t *w, double now)
{
    if (now - w->last_sample < SAMPLE_S) return 0;
    w->last_sample = now;
    const lindy_run_procstat_t c = lindy_run_procstat(&s->ctl), p = lindy_run_procstat(&s->plant);
    w->ctl_stopped_s = stopped(c.state) ? (w->ctl_stopped_s > 0 ? w->ctl_stopped_s : now) : 0;
    w->plant_stopped_s = stopped(p.state) ? (w->plant_stopped_s > 0 ? w->plant_stopped_s : now) : 0;
    if (s->rec->progress_s > w->t) {
        w->t = now;
        w->cpu_ctl = c.cpu_s;
        w->cpu_plant = p.cpu_s;
    }
    return (w->ctl_stopped_s > 0 && now - w->ctl_stopped_s > LINDY_RUN_STALL_S) ||
           (w->plant_stopped_s > 0 && now - w->plant_stopped_s > LINDY_RUN_STALL_S);
}

/* Which process stalled, and why that one: s->reason; returns it. */
static lindy_run_child_t *name_stalled(lindy_run_super_t *s, const watch_t *w, double now, double silent_s)
{
    const lindy_run_procstat_t c = lindy_run_procstat(&s->ctl), p = lindy_run_procstat(&s->plant);
    const lindy_run_rec_t *r = s->rec;
    const double span = now - w->t > 0.1 ? now - w->t : 0.1;
    const double busy_c = (c.cpu_s - w->cpu_ctl) / span, busy_p = (p.cpu_s - w->cpu_plant) / span;
    lindy_run_child_t *who;
    char why[240];
    if (stopped(c.state) || stopped(p.state)) {
        who = stopped(c.state) ? &s->ctl : &s->plant;
        snprintf(why, sizeof why, "stopped (state T: SIGSTOP or a debugger)%s",
                 stopped(c.state) && stopped(p.state) ? "; lindy-plant is stopped too" : "");
    } else if (busy_c > 0.5 || busy_p > 0.5) {
        who = busy_c >= busy_p ? &s->ctl : &s->plant;
        snprintf(why, sizeof why, "busy without progress (%.0f %% of a CPU)", 100 * (busy_c >= busy_p ? busy_c : busy_p));
    } else if (r->gt_newest > r->tel_newest) {
        who = &s->ctl;
        snprintf(why, sizeof why, "the plant answered period %lld, the controller published nothing for it",
                 (long long)r->gt_newest);
    } else {
        who = &s->plant;
        snprintf(why, sizeof why, "the controller published cycle %lld; the plant's answer to the next SYNC never came",
                 (long long)r->tel_newest);
    }
    if (silent_s > 0)
        snprintf(s->reason, sizeof s->reason, "%s stalled: no new telemetry or ground truth for %.1f s of wall time; %s",
                 who->name, silent_s, why);
    else
        snprintf(s->reason, sizeof s->reason, "%s stalled: %s", who->name, why);
    return who;
}

/* Stops both: the controller first (it stops the robot), then the plant; `first` (a stopped
 * process, which would never handle a SIGTERM) is killed at once. */
static void stop_all(lindy_run_super_t *s, lindy_run_child_t *first)
{
    if (first) lindy_run_kill(first);
    if (!lindy_run_stop(&s->ctl, SIGTERM, CTL_STOP_S, handle, s)) lindy_run_kill(&s->ctl);
    if (!lindy_run_stop(&s->plant, SIGTERM, PLANT_STOP_S, handle, s)) lindy_run_kill(&s->plant);
    /* whatever either started */
    lindy_run_kill(&s->ctl);
    lindy_run_kill(&s->plant);
}

void lindy_run_supervise(lindy_run_super_t *s)
{
    const double t0 = lindy_run_mono_s();
    double last_progress = 0, ctl_end = -1;
    watch_t w;
    memset(&w, 0, sizeof w);
    w.t = t0;
    lindy_run_child_t *first = NULL;
    for (;;) {
        lindy_lcm_handle(s->link, 20);
        lindy_run_reap(&s->plant);
        lindy_run_reap(&s->ctl);
        const double now = lindy_run_mono_s();
        if (s->progress && now - last_progress > 0.25) {
            s->progress(s->user, now - t0);
            last_progress = now;
        }
        if (*s->stop) {
            s->end = LINDY_RUN_END_SIGNAL;
            snprintf(s->reason, sizeof s->reason, "interrupted by %s; lindy-ctl and lindy-plant were stopped",
                     *s->stop == SIGINT ? "SIGINT" : "SIGTERM");
            break;
        }
        if (s->ctl.done && WIFSIGNALED(s->ctl.status) && !s->plant.done && s->restarts < s->restarts_max &&
            s->restarts < LINDY_RUN_RESTARTS_MAX && s->restart) {
            char how[96];
            lindy_run_restart_t *c = &s->restart_at[s->restarts];
            c->signal = WTERMSIG(s->ctl.status);
            c->wall_s = now - t0;
            c->last_cycle = (long long)s->rec->tel_newest;
            fprintf(stderr, "\nlindy-run: lindy-ctl %s at %.2f s of wall time (telemetry up to cycle %lld); starting it again\n",
                    lindy_run_how_ended(&s->ctl, how, sizeof how), c->wall_s, c->last_cycle);
            s->restarts++;
            lindy_run_rec_restart(s->rec);
            if (s->restart(s->user) == 0) continue;
            snprintf(s->reason, sizeof s->reason, "lindy-ctl could not be started again after its crash");
            s->end = LINDY_RUN_END_CTL;
            break;
        }
        if (s->ctl.done) {
            if (ctl_end < 0) ctl_end = now;
            if (now - ctl_end < CTL_LAST_S) continue;
            s->end = LINDY_RUN_END_CTL;
            break;
        }
        if (s->plant.done) {
            char how[96];
            s->end = LINDY_RUN_END_PLANT;
            snprintf(s->reason, sizeof s->reason, "lindy-plant %s while lindy-ctl was running (its last cycle %lld)",
                     lindy_run_how_ended(&s->plant, how, sizeof how), (long long)s->rec->tel_newest);
            break;
        }
        const int held = sample(s, &w, now);
        const double progress = s->rec->progress_s;
        const double silent = progress > 0 ? now - progress : 0;
        if (held || silent > LINDY_RUN_STALL_S || (progress == 0 && now - t0 > LINDY_RUN_START_S)) {
            s->end = LINDY_RUN_END_STALL;
            lindy_run_child_t *who = name_stalled(s, &w, now, silent);
            if (progress == 0 && !held)
                snprintf(s->reason, sizeof s->reason, "%s stalled: no telemetry or ground truth within %.0f s of the start",
                         who->name, LINDY_RUN_START_S);
            if (stopped(lindy_run_procstat(who).state)) first = who;
            break;
        }
    }
    if (s->end != LINDY_RUN_END_CTL) fprintf(stderr, "\nlindy-run: %s\n", s->reason);
    stop_all(s, first);
}
