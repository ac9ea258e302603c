/* lindy-ctl's application state and the parts of the app shared between
 * tools/lindy_ctl.c (options, set-up, boot, the run, the report),
 * tools/ctl/ctl_cycle.c (one 2 ms cycle, fault records) and
 * tools/ctl/ctl_rx.c (the LCM messages besides the frames, checked). */
#ifndef LINDY_TOOLS_CTL_APP_H
#define LINDY_TOOLS_CTL_APP_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "conf/conf_set.h"
#include "ctl_clock.h"
#include "ctl_config.h"
#include "ctl_drives.h"
#include "ctl_events.h"
#include "ctl_vision.h"
#include "cycle/cycle.h"
#include "lcm_link.h"
#include "../pil/pil_host.h"

#define LOCKSTEP_WAIT_MS 3000 /* wall wait for a lockstep answer: the plant may be slow (sanitizers) */
#define MAX_FAULTS 16
#define LOCKSTEP_FIRST_TPDO2_MS 300 /* generous: a VM under TCG runs 25 times slower */
#define LOCKSTEP_GRACE_MS 50
/* Real time: the TPDOs are waited for until the SYNC + REALTIME_TPDO_BY_US, and the frame until
 * the SYNC + REALTIME_FRAME_BY_US; what is not in by then is stale for this cycle. The law,
 * the telemetry and the sends take under 0.1 ms (p99), so the set-points still go out before
 * the next SYNC. Shorter waits cost accuracy on a shared host: at 1.0 / 1.6 ms the emulated
 * drives' answers (up to 1.1 ms after the SYNC there) were missed often enough to take the
 * observer from 10 to 73 um RMS on the thesis circle. */
#define REALTIME_TPDO_BY_US 1800
#define REALTIME_FRAME_BY_US 1850
/* A frame is due two periods after its request plus the exposure and transfer: a request
 * older than four periods has been lost (counted as a driver timeout). */
#define FRAME_TIMEOUT_US (4 * LINDY_PERIOD_US)
/* Lockstep: once an answer has been missing for two cycles in a row (a silent bus or camera,
 * injected or real), the next waits are short; the first miss still waits the long way, so
 * that a merely slow plant never turns into a lost frame. */
#define LOCKSTEP_SHORT_WAIT_MS 20
#define LOCKSTEP_FRAME_WAIT_MS 1000 /* a frame takes the plant about 1 ms to render */
/* Lockstep: the plant answers every SYNC with its TPDOs and that period's ground truth, even
 * on a silent bus (the SYNC still advances it). A cycle with neither is one the plant did not
 * answer; after the first such cycle the waits are short (a plant that merely took long has
 * answered by then), and after PLANT_SILENT_CYCLES in a row the plant is gone (exited,
 * killed): the run ends with a named fault instead of LOCKSTEP_WAIT_MS a cycle for ever. */
#define PLANT_SILENT_CYCLES 10
/* INIT (power stages being enabled, the observer's first estimate) ends within this many
 * cycles or the run stops (cause boot); lindy-run sizes the plant's run to outlast it. */
#define LINDY_CTL_INIT_MAX_CYCLES 2500
/* After SIGINT or SIGTERM the robot is stopped (cause operator) and the drives disabled,
 * within this many cycles; a second signal ends the process at once. */
#define SIGNAL_STOP_CYCLES 150

typedef struct {
    const char *scenario, *bus, *lcm_url, *out, *calibration, *params;
    const char *pil;                  /* --pil TARGET, NULL without */
    int realtime, quiet, cpu;
    const char *sets[LINDY_CFG_SET_MAX]; /* --set SECTION.KEY=VALUE, applied to the scenario's text in order */
    int nsets;
} options_t;

/** The payload estimate's mass kept per READY or RUN cycle for ctl.json's summary (131 s). */
#define LINDY_CTL_PEST_LOG 65536

typedef struct {
    char kind[32], cause[96];
    double t_s, reaction_ms;
    long cycle;
} fault_rec_t;

typedef struct {
    options_t o;
    lindy_ctl_config_t cfg;
    const lindy_robot_params_t *p;
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_traj_t traj;
    lindy_traj_se3_t traj_se3;  /* a free rotation's (cycle_se3.h), in place of traj */
    lindy_cycle_model_t cm;           /* the cycle, constant after set-up */
    lindy_cycle_t cy;                 /* and its state: observer, law, supervisor, plan */
    lindy_pil_t pil;                  /* --pil: the cycle on the target, cy its shadow */
    lindy_ctl_drives_t drv;
    lindy_lcm_link_t link;
    lindy_ctl_vision_t vis;
    lindy_lcm_sub_t gt_sub;
    lindy_ground_truth_t gt;          /* lockstep: the plant's mark that a period is answered */
    int64_t gt_seq;                   /* newest accepted ground-truth period */
    lindy_lcm_sub_t rig_sub;
    lindy_rig_io_t rig_msg;           /* the receive buffer */
    lindy_rig_io_t rig;               /* the newest accepted rig message */
    int64_t rig_seq;                  /* its period, -1 before the first */
    int rig_fresh;                    /* 1: its nan_mask has not been handed to a cycle yet */
    volatile sig_atomic_t *stop;      /* the signal handler's flag: SIGINT or SIGTERM came */
    lindy_clock_t clk;
    char rt_msg[256];
    int64_t t_nmt_us;                 /* master time base (lockstep) */
    int shutdown_sent;
    lindy_ctl_telemetry_t tel;
    fault_rec_t faults[MAX_FAULTS];
    int nfaults;
    long stale_cycles, deadline_misses, ctc_errors, obs_errors;
    int64_t t_sync_ns, t_sync_prev_ns; /* real time: when this cycle's and the last SYNC went out */
    int64_t t_rpdo_ns;                /* real time: when the last set-points went out, 0 before */
    double answer_us_max;             /* real time: the slowest SYNC-to-TPDOs answer */
    long late_torque, late_idle;      /* late cycles while the drives produce torque, and not */
    long stale_idle;                  /* stale-TPDO events in INIT, counted and not a stop */
    int frame_misses;                 /* cycles in a row without the awaited frame */
    int plant_silent;                 /* lockstep: cycles in a row the plant did not answer */
    int plant_gone;                   /* 1: PLANT_SILENT_CYCLES reached, the run ends */
    long run_cycles;                  /* cycles in RUN */
    long edges_measured;              /* ... whose law (ES) took measured edges (core/cycle/cycle.h) */
    long edge_legs_measured;          /* ... and the legs with measured edges, summed over them */
    lindy_ctl_events_t ev;            /* what the run rode through */
    long refused_seen[3];             /* lindy_ctl_rx_refused() per channel at the last cycle */
    long camera_errors_seen;
    float pest_t[LINDY_CTL_PEST_LOG], pest_mass[LINDY_CTL_PEST_LOG]; /* [controller] payload_est: s, kg */
    long pest_n;
    char err[512];
} app_t;

/** The channels lindy_ctl_rx_refused() counts. */
enum { LINDY_CTL_RX_FRAME = 0, LINDY_CTL_RX_RIG, LINDY_CTL_RX_TRUTH };

/** a->err = "what: why"; returns -1. */
int lindy_ctl_fail(app_t *a, const char *what, const char *why);
/** CLOCK_MONOTONIC, us. */
double lindy_ctl_now_us(void);
/** Plant (sensor) time of cycle k: the SYNC k starts plant period k. */
int64_t lindy_ctl_sim_us(long k);
/** Keeps a fault for ctl.json and says it on stderr (unless quiet). */
void lindy_ctl_record_fault(app_t *a, const char *kind, const char *cause, int64_t t_us);
/** Records the master's fault events; 1 (and *node) when there was one. */
int lindy_ctl_drive_events(app_t *a, int64_t t_us, int *node);
/** Subscribes the rig's signals and, in lockstep, the ground truth, each with its check: a
 *  message outside its seq window, inconsistent or out of range is counted and dropped, an
 *  accepted rig message is copied and flagged. 0, or -1 with a->err. */
int lindy_ctl_rx_subscribe(app_t *a);
/** Messages of a channel (LINDY_CTL_RX_*) refused so far, for any reason. */
long lindy_ctl_rx_refused(const app_t *a, int channel);
/** ctl.json's "rejected": {channel: {reason: count}} of every LCM channel lindy-ctl takes. */
void lindy_ctl_rx_rejected_json(const app_t *a, FILE *f);
/** One 2 ms cycle (DESIGN 1). 0 or -1 with a->err. */
int lindy_ctl_cycle(app_t *a);

#endif
