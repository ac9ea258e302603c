/* The plant process's state (sim/lindy_plant.c), shared with its report
 * (sim/plant_report.c): one struct, owned by the process's main. */
#ifndef LINDY_SIM_PLANT_RUN_H
#define LINDY_SIM_PLANT_RUN_H

#include <stdint.h>
#include <stdio.h>

#include "camera_link.h"
#include "drive_bus.h"
#include "faults.h"
#include "lcm_link.h"
#include "plant.h"
#include "plant_config.h"
#include "playback.h"
#include "stub_ctl.h"
#include "traj/traj_se3.h"
#include "traj_source.h"

#define NLEG LINDY_MAX_LEGS
/* A lost tick would otherwise cost the whole ack timeout: while waiting the
 * plant sends the same tick again at this wall-clock interval. */
#define TICK_RESEND_MS 250

typedef struct {
    long periods, steps;
    double sim_s, wall_s, viol_max_m;
    uint64_t ack_no_tau;     /* acks with tau_valid = 0: zero torque */
    uint64_t ack_timeouts;   /* lockstep waits that ran out */
    uint64_t ack_missed;     /* realtime periods without the previous tick's ack */
    uint64_t tick_resends;
    uint64_t rt_overruns;    /* realtime periods that ended after their deadline */
    double rt_late_max_s;
    uint64_t sync_timeouts;  /* lockstep waits for a SYNC that ran out */
    uint64_t sync_missed;    /* realtime periods without a SYNC */
    uint64_t sync_lost_periods; /* sync mode: periods run by the plant's clock, the master silent */
} lindy_plant_run_stats_t;

typedef struct {
    lindy_plant_config_t cfg;
    lindy_plant_t *pl;
    lindy_lcm_link_t link;
    lindy_lcm_sub_t ack_sub;
    lindy_sim_ack_t ack;            /* last decoded ack */
    int64_t ack_expect;             /* seq the plant waits for */
    int ack_got;
    double tau[NLEG];               /* torques of the current period, Nm */
    int nleg, sub_steps;
    FILE *log;
    lindy_playback_t pb;            /* playback source */
    lindy_stub_ctl_t stub;          /* in-process stub controller */
    lindy_traj_source_t src;
    lindy_traj_se3_t se3;           /* playback of a free rotation (free_rot) */
    int free_rot;                   /* 1: the platform turns freely (Gough-Stewart), the wire's pose [E, log R] */
    lindy_plant_state_t last;       /* ground truth of the last period */
    lindy_drive_bus_t *bus;         /* source can; NULL otherwise */
    lindy_camlink_t *cam;           /* NULL when the camera is off */
    lindy_lcm_sub_t roi_sub;
    lindy_roi_request_t roi_req;    /* last decoded request */
    int cam_rc;                     /* first failed frame publish, 0 while none */
    int brake_on[NLEG];             /* holding brakes (source can) */
    double brake_q[NLEG];
    double sync_wall_s;             /* sync mode: wall time of the last SYNC */
    double free_wall_s;             /* sync mode: wall start of the period run without a SYNC */
    int free_run;                   /* sync mode: 1 while the master is silent (free_run_due()) */
    int64_t roi_last_sent_us;       /* timestamp_us of the newest request accepted, -1 before the first */
    int64_t roi_last_seq;           /* seq of the newest request accepted, 0 before the first */
    uint64_t roi_waits, roi_wait_timeouts;
    int64_t roi_client_off_us;      /* the camera client's time behind the plant's (new_client()), 0 for the first */
    uint64_t roi_client_restarts;   /* clients that started again */
    lindy_plant_run_stats_t st;
    char err[512];
} lindy_plant_run_t;

/** Inputs the plant refused since its start: the acks' and the ROI requests' (ground truth's rejected_inputs). */
uint64_t lindy_plant_rejected_inputs(const lindy_plant_run_t *r);

/** The plant's record, its last line in the log (lindy-run copies it into metrics.json). */
void lindy_plant_print_record(const lindy_plant_run_t *r);

/** The end-of-run summary on stderr, then the record. */
void lindy_plant_summary(const lindy_plant_run_t *r, const lindy_faults_t *faults, const char *outcome);

#endif /* LINDY_SIM_PLANT_RUN_H */
