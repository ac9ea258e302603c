/* lindy-plant: the plant process. Steps the MuJoCo mechanism one 2 ms
 * control period at a time (torques held over the period) and publishes the
 * ground truth of every period on LCM.
 *
 * Per period k (t_k = k * 2 ms):
 *   1. the source gives the torques of the period: over LCM the plant
 *      publishes sim_tick_t k and takes the torques of the sim_ack_t k
 *      (lockstep), or of the latest ack (realtime); playback computes them
 *      in-process from the state at t_k, the stub from ground truth k-1.
 *      With source can the emulated drives (sim/drive_bus.h) give them: in
 *      lockstep and sync the plant serves the bus (SDO, NMT) without advancing
 *      until the master's SYNC k, whose TPDOs carry the state at t_k (in
 *      sync mode, once the master has been silent for SYNC_LOST_MS, the
 *      periods run by the plant's own clock until a SYNC comes again); in
 *      realtime it takes what the bus has at t_k. The drive torques are then
 *      evaluated at every physics step, since the drives' torque lag
 *      (0.2 ms) is shorter than the period;
 *   2. ground truth k: the state at t_k with those torques acting, published
 *      on LCM and, with --log, appended to the log (u32 LE length + the
 *      encoded bytes, so that two runs compare with cmp);
 *   3. period / dt physics steps.
 * With the camera on (--camera on), ROI requests are taken whenever LCM is
 * handled: during the tick/ack wait (lcm source) or once at the start of the
 * period (other sources), so a request arrives at plant time t_k; only in
 * lockstep does the plant wait for a request it expects. The camera
 * is ticked at the period start and after every physics step, and publishes
 * each frame on LINDY_ROI_FRAME at the first step at or after its exposure
 * end plus transfer time (sim/camera_link.h), all in sim time.
 * The scenario's [fault.N] are injected by sim/faults.h on the drives (at the
 * period start), the bus, the joint torques, the platform (at every physics
 * step) and the camera link; their counters end the summary.
 * Options and the scenario file: sim/plant_config.h, `lindy-plant --help`.
 * Exit status: 0 run completed (or stopped by SIGINT/SIGTERM), 1 bad usage
 * or config, 2 runtime failure (plant error, ack or SYNC timeout, LCM or CAN
 * failure).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "camera_link.h"
#include "cli.h"
#include "drive_bus.h"
#include "ee_sensor.h"
#include "faults.h"
#include "lcm_link.h"
#include "plant.h"
#include "plant_config.h"
#include "plant_rx.h"
#include "plant_truth.h"
#include "playback.h"
#include "rt_sched.h"
#include "stub_ctl.h"
#include "traj_source.h"

#include "plant_run.h"

static lindy_plant_run_t g_run;
static lindy_drive_bus_t g_bus;
static lindy_faults_t g_faults;          /* the scenario's [fault.N]; none until setup() */
static char g_log_stdio[1 << 16];
static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static void install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal; /* no SA_RESTART: waits return early and see g_stop */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int failf(lindy_plant_run_t *r, const char *what, const char *detail)
{
    snprintf(r->err, sizeof r->err, "%s: %s", what, detail);
    return -1;
}

//---------------------------------------------------------------- sources

/* Checked whole before any of it is used (sim/plant_rx.h); a refused ack does not answer the tick. */
static lindy_lcm_reject_t ack_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    const lindy_plant_run_t *r = user;
    return lindy_plant_rx_check_ack(msg, r->ack_expect, r->ack_got, r->nleg);
}

/* Ack handler: the torques of the awaited seq are the test hook that drives
 * the plant until the emulated CAN drives exist (sim_ack_t.lcm). */
static void on_ack(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_plant_run_t *r = user;
    const lindy_sim_ack_t *a = sub->dst;
    r->ack_got = 1;
    if (!a->tau_valid) {
        memset(r->tau, 0, sizeof r->tau);
        r->st.ack_no_tau++;
        return;
    }
    for (int i = 0; i < r->nleg; i++) r->tau[i] = a->tau_cmd[i];
}

/* Inputs refused on LCM so far, every channel and reason. */
static int publish_tick(lindy_plant_run_t *r, long k)
{
    lindy_sim_tick_t t = { .timestamp_us = (int64_t)k * LINDY_PERIOD_US, .seq = k, .period_us = LINDY_PERIOD_US };
    int rc = lindy_lcm_publish_sim_tick(&r->link, NULL, &t);
    return rc ? failf(r, "publish tick", lindy_lcm_strerror(rc)) : 0;
}

/* Lockstep: tick k out, then wait (bounded, wall clock) for ack k. */
static int lcm_lockstep(lindy_plant_run_t *r, long k)
{
    r->ack_expect = k;
    r->ack_got = 0;
    if (publish_tick(r, k)) return -1;
    double start = mono_s(), resend = start + 1e-3 * TICK_RESEND_MS;
    while (!r->ack_got && !g_stop) {
        double now = mono_s();
        if (now - start >= r->cfg.ack_timeout_s) {
            r->st.ack_timeouts++;
            snprintf(r->err, sizeof r->err, "no ack for tick %ld within %g s (is the controller running on %s?)", k,
                     r->cfg.ack_timeout_s, r->cfg.lcm_url);
            return -1;
        }
        if (now >= resend) {
            if (publish_tick(r, k)) return -1;
            r->st.tick_resends++;
            resend = now + 1e-3 * TICK_RESEND_MS;
        }
        double wait = fmin(resend, start + r->cfg.ack_timeout_s) - now;
        int rc = lindy_lcm_handle(&r->link, (int)ceil(wait * 1e3));
        if (rc < 0 && !g_stop) return failf(r, "LCM receive", lindy_lcm_strerror(rc));
    }
    return 0;
}

/* Realtime: the plant does not wait; the ack of tick k-1, if it came during
 * the last period, sets the torques of period k. */
static int lcm_realtime(lindy_plant_run_t *r, long k)
{
    r->ack_expect = k - 1;
    r->ack_got = 0;
    int rc = lindy_lcm_handle(&r->link, 0);
    if (rc < 0 && !g_stop) return failf(r, "LCM receive", lindy_lcm_strerror(rc));
    if (k > 0 && !r->ack_got) r->st.ack_missed++;
    return publish_tick(r, k);
}

static int sample_now(lindy_plant_run_t *r, lindy_plant_state_t *s)
{
    return lindy_plant_sample(r->pl, r->tau, s) ? failf(r, "plant", "evaluation failed") : 0;
}

/* A free rotation (the Gough-Stewart) plays the SE(3) circle (sim/traj_se3.h), the others their X4 motion. */
static int playback_torque(lindy_plant_run_t *r, double t)
{
    lindy_plant_state_t s;
    double x[4], xd[4], xdd[4];
    if (sample_now(r, &s)) return -1;
    int rc;
    if (r->free_rot) {
        double rot[9], tw[6], twd[6];
        lindy_traj_se3_eval(&r->se3, t, x, rot, tw, twd);
        rc = lindy_playback_torque_se3(&r->pb, x, rot, tw, twd, s.q, s.qd, r->tau);
    } else {
        lindy_traj_source_eval(&r->src, t, x, xd, xdd);
        rc = lindy_playback_torque(&r->pb, x, xd, xdd, s.q, s.qd, r->tau);
    }
    return rc == LINDY_OK ? 0 : failf(r, "playback", lindy_status_name(rc));
}

/* Stub controller: core IDM gravity compensation at the measured pose plus
 * joint PD toward the home angles. It measures what lindy-stub-ctl measures,
 * the ground truth of the previous period (home at rest before the first),
 * so that both give the same torques and the same log: the in-process stub
 * is the LCM run without the LCM round trips. */
static int stub_torque(lindy_plant_run_t *r, long k)
{
    static const double rest[NLEG] = { 0 };
    const double *pose = k > 0 ? r->last.pose : r->stub.home, *q = k > 0 ? r->last.q : r->stub.q_home;
    const double *qd = k > 0 ? r->last.qd : rest;
    int rc = lindy_stub_ctl_torque(&r->stub, pose, q, qd, r->tau);
    return rc == LINDY_OK ? 0 : failf(r, "stub controller", lindy_status_name(rc));
}

static int64_t period_start_us(long k) { return (int64_t)k * LINDY_PERIOD_US; }

/* Each motor's holding brake (a servo axis of a robot that must not fall when its drive
 * is off): engaged while the drive is not in operation enabled, quick stop active or fault
 * reaction active, where it produces no torque, released when it produces torque again.
 * It holds the joint where it engaged, as a stiff damped spring that cannot exceed the
 * brake's torque. */
#define BRAKE_K 2.0e4   /* Nm/rad */
#define BRAKE_D 400.0   /* Nm s/rad */
#define BRAKE_MAX 200.0 /* Nm, joint side */
static void can_torque(lindy_plant_run_t *r, int64_t t_us)
{
    double q[NLEG], qd[NLEG];
    lindy_plant_joints(r->pl, q, qd);
    for (int i = 0; i < r->nleg; i++) {
        const lindy_co_402_state_t st = r->bus->drv[i].state;
        const int powered = st == LINDY_CO_402_OPERATION_ENABLED || st == LINDY_CO_402_QUICK_STOP_ACTIVE ||
                            st == LINDY_CO_402_FAULT_REACTION_ACTIVE;
        if (powered) {
            r->brake_on[i] = 0;
            /* what reaches the joint: a torque_saturation fault caps it where the drive applies it */
            r->tau[i] = lindy_faults_torque(&g_faults, &r->bus->drv[i], lindy_drive_bus_torque(r->bus, i, t_us), t_us);
            continue;
        }
        if (!r->brake_on[i]) {
            r->brake_on[i] = 1;
            r->brake_q[i] = q[i];
        }
        double tb = -BRAKE_K * (q[i] - r->brake_q[i]) - BRAKE_D * qd[i];
        if (tb > BRAKE_MAX) tb = BRAKE_MAX;
        if (tb < -BRAKE_MAX) tb = -BRAKE_MAX;
        r->tau[i] = tb;
    }
}

/* Sync mode: a master silent for this long (wall time since its last SYNC, well above the
 * host's 2.5-4 ms wake-up spikes) is gone or stalled. The mechanism does not wait for it: the
 * plant runs on by its own clock, first catching up the periods it stood still, so that the
 * drives' own timers (RPDO event timer, heartbeat consumer) see the silence as real drives do. */
#define SYNC_LOST_MS 10.0

/* When the sync-mode plant runs period k without a SYNC (0 while it waits for one): once the
 * master has been silent for SYNC_LOST_MS, each period on the grid of its last SYNC. */
static double free_run_due(const lindy_plant_run_t *r)
{
    if (r->cfg.mode != LINDY_PLANT_SYNC || r->bus->st.syncs == 0) return 0.0;
    return r->free_run ? r->free_wall_s + LINDY_PERIOD_S : r->sync_wall_s + 1e-3 * SYNC_LOST_MS;
}

/* The SYNC is the lockstep tick: the plant answers SDO and NMT while it
 * waits, so the master's set-up happens at a standing plant. */
static int can_source(lindy_plant_run_t *r, long k)
{
    lindy_plant_state_t s;
    if (sample_now(r, &s)) return -1;
    int64_t now = period_start_us(k);
    lindy_faults_drives(&g_faults, r->bus->drv, r->bus->n, now);
    if (lindy_drive_bus_tick(r->bus, now, s.q, s.qd)) return failf(r, "drive bus", "tick failed");
    const double start = mono_s();
    for (;;) {
        int rc = lindy_drive_bus_poll(r->bus, now, s.q, s.qd);
        if (rc < 0) return failf(r, "drive bus", "poll failed");
        if (rc == 1) {
            r->sync_wall_s = mono_s();
            r->free_run = 0;
            break;
        }
        if (g_stop) break;
        if (r->cfg.mode == LINDY_PLANT_REALTIME) {
            if (k > 0) r->st.sync_missed++;
            break;
        }
        const double t = mono_s(), due = free_run_due(r);
        if (due > 0 && t >= due) {
            r->free_wall_s = r->free_run ? due : r->sync_wall_s + LINDY_PERIOD_S;
            r->free_run = 1;
            r->st.sync_lost_periods++;
            break;
        }
        /* the bound runs from the last SYNC once there was one: periods run without it do not extend it */
        const double left = r->cfg.ack_timeout_s - (t - (due > 0 ? r->sync_wall_s : start));
        if (left <= 0) {
            r->st.sync_timeouts++;
            snprintf(r->err, sizeof r->err, "no SYNC for period %ld within %g s (is a CiA 402 master on %s?)", k,
                     r->cfg.ack_timeout_s, lindy_can_name(r->bus->can));
            return -1;
        }
        const double wait = due > 0 && due - t < left ? due - t : left;
        struct pollfd pfd = { .fd = lindy_drive_bus_fd(r->bus), .events = POLLIN };
        const struct timespec ts = { (time_t)wait, (long)((wait - floor(wait)) * 1e9) };
        if (ppoll(&pfd, 1, &ts, NULL) < 0 && errno != EINTR) return failf(r, "CAN poll", strerror(errno));
    }
    can_torque(r, now);
    return 0;
}

static int source_torque(lindy_plant_run_t *r, long k)
{
    switch (r->cfg.source) {
    case LINDY_PLANT_SRC_PLAYBACK: return playback_torque(r, (double)k * LINDY_PERIOD_S);
    case LINDY_PLANT_SRC_STUB: return stub_torque(r, k);
    case LINDY_PLANT_SRC_CAN: return can_source(r, k);
    case LINDY_PLANT_SRC_LCM: break;
    }
    return r->cfg.mode == LINDY_PLANT_LOCKSTEP ? lcm_lockstep(r, k) : lcm_realtime(r, k);
}

//---------------------------------------------------------------- camera

static lindy_roi_frame_t g_frame_client; /* a frame in its client's time (roi_client_off_us) */

static int on_cam_frame(const lindy_roi_frame_t *f, void *user)
{
    lindy_plant_run_t *r = user;
    if (!(f = lindy_faults_camera_out(&g_faults, f))) return 0;
    if (r->roi_client_off_us) {
        g_frame_client = *f;
        g_frame_client.timestamp_us -= r->roi_client_off_us;
        if (g_frame_client.exposure_end_us) {
            g_frame_client.exposure_start_us -= r->roi_client_off_us;
            g_frame_client.exposure_end_us -= r->roi_client_off_us;
        }
        f = &g_frame_client;
    }
    int rc = lindy_lcm_publish_roi_frame(&r->link, NULL, f);
    if (rc && !r->cam_rc) {
        r->cam_rc = rc;
        failf(r, "publish ROI frame", lindy_lcm_strerror(rc));
    }
    return rc ? -1 : 0;
}

/* A client that starts again (a restarted controller) counts its requests from seq 1 and its time
 * from 0, as a frame grabber's driver after a reboot does: the camera then takes its requests in
 * its time, offset by the plant time of its first request on the period grid (roi_client_off_us:
 * a request stamped with cycle k's time comes before the SYNC of k + 1, cam_receive()), and stamps
 * its frames back in it. Only seq 1 after others opens a new client; a forged one costs
 * the genuine client its next frames at most, as any forged request can. */
static int new_client(const lindy_plant_run_t *r, const lindy_roi_request_t *q)
{
    return q->seq == 1 && r->roi_last_seq > 0;
}

static int64_t client_offset(const lindy_plant_run_t *r, const lindy_roi_request_t *q)
{
    const int64_t d = lindy_camlink_now_us(r->cam) - LINDY_PERIOD_US - q->timestamp_us;
    return d > 0 ? d / LINDY_PERIOD_US * LINDY_PERIOD_US : 0;
}

/* A forged request must neither take a camera slot nor end the lockstep wait for the
 * controller's request (cam_receive): its seq and time are checked first (sim/plant_rx.h). */
static lindy_lcm_reject_t roi_check(const lindy_lcm_sub_t *sub, const void *msg, void *user)
{
    (void)sub;
    const lindy_plant_run_t *r = user;
    const lindy_roi_request_t *q = msg;
    const int64_t now = lindy_camlink_now_us(r->cam);
    if (new_client(r, q)) return lindy_plant_rx_check_roi(q, 0, -1, now - client_offset(r, q));
    return lindy_plant_rx_check_roi(q, r->roi_last_seq, r->roi_last_sent_us, now - r->roi_client_off_us);
}

/* Runs inside lindy_lcm_handle(): an error frame is published from here. */
static void on_roi_request(const lindy_lcm_sub_t *sub, void *user)
{
    lindy_plant_run_t *r = user;
    const lindy_roi_request_t *q = sub->dst;
    if (new_client(r, q)) {
        r->roi_client_off_us = client_offset(r, q);
        r->roi_client_restarts++;
    }
    r->roi_last_sent_us = q->timestamp_us;
    r->roi_last_seq = q->seq;
    lindy_roi_request_t in_plant = *q;
    in_plant.timestamp_us += r->roi_client_off_us;
    if (in_plant.start_us > 0) in_plant.start_us += r->roi_client_off_us;
    lindy_camlink_submit(r->cam, &in_plant, NULL);
}

static int cam_tick(lindy_plant_run_t *r)
{
    if (!r->cam) return 0;
    lindy_camlink_tick(r->cam);
    return r->cam_rc ? -1 : 0;
}

/* Requests for sources that do not handle LCM themselves. A controller that asks for a
 * window every cycle (its requests stamped with its cycle time) sent the one of cycle
 * k - 1 before the SYNC that starts period k; LCM gives no ordering against the CAN bus,
 * so in lockstep the plant waits for that request (bounded by ROI_WAIT_S) before
 * stepping, and the exposures never depend on which transport was faster. In sync mode
 * (real time) the mechanism does not wait for the camera's client: a late request is
 * exposed late, and the SYNC after it is answered on time. */
#define ROI_WAIT_S 1.0
static int cam_receive(lindy_plant_run_t *r, long k)
{
    if (!r->cam || r->cfg.source == LINDY_PLANT_SRC_LCM) return 0;
    int rc = lindy_lcm_handle(&r->link, 0);
    if (rc < 0 && !g_stop) return failf(r, "LCM receive", lindy_lcm_strerror(rc));
    if (r->cfg.mode != LINDY_PLANT_LOCKSTEP || r->roi_last_sent_us < 0 || k < 1) return 0;
    const int64_t want = period_start_us(k - 1) - r->roi_client_off_us;
    if (r->roi_last_sent_us >= want) return 0;
    r->roi_waits++;
    const double end = mono_s() + ROI_WAIT_S;
    while (r->roi_last_sent_us < want && !g_stop) {
        const double left = end - mono_s();
        if (left <= 0) {
            r->roi_wait_timeouts++;
            break;
        }
        rc = lindy_lcm_handle(&r->link, (int)ceil(left * 1e3));
        if (rc < 0 && !g_stop) return failf(r, "LCM receive", lindy_lcm_strerror(rc));
    }
    return 0;
}

static int setup_camera(lindy_plant_run_t *r, const lindy_robot_params_t *p)
{
    if (!r->cfg.camera) return 0;
    lindy_camlink_opts_t o;
    lindy_camlink_defaults(&o);
    o.transfer_us = (int64_t)llround(r->cfg.camera_transfer_us);
    o.pixel_rate_mpx_s = r->cfg.camera_pixel_rate_mpx_s;
    o.render.seed = r->cfg.noise.seed;
    o.render.image_px = r->cfg.camera_image_px;
    r->cam = lindy_camlink_create(r->pl, &p->camera, &o, on_cam_frame, r, r->err, (int)sizeof r->err);
    if (!r->cam) return -1;
    r->roi_last_sent_us = -1;
    r->roi_last_seq = 0;
    int rc = lindy_lcm_subscribe_roi_request(&r->link, &r->roi_sub, NULL, &r->roi_req, on_roi_request, r);
    if (!rc) rc = lindy_lcm_set_check(&r->roi_sub, roi_check);
    return rc ? failf(r, "LCM subscribe", lindy_lcm_strerror(rc)) : 0;
}

//---------------------------------------------------------------- loop

static int run_period(lindy_plant_run_t *r, long k)
{
    if (source_torque(r, k) || cam_receive(r, k)) return -1;
    if (g_stop) return 0;
    if (r->cam_rc || lindy_plant_publish_truth(r, &g_faults, k) || cam_tick(r)) return -1;
    int64_t dt_us = (int64_t)llround(lindy_plant_dt(r->pl) * 1e6);
    for (int j = 0; j < r->sub_steps; j++) {
        /* mid-step: the torque lag is about one step long, so the start value would lag it by half a step */
        if (r->bus) can_torque(r, period_start_us(k) + dt_us * j + dt_us / 2);
        lindy_faults_plant(&g_faults, r->pl, period_start_us(k) + dt_us * j);
        if (lindy_plant_step(r->pl, r->tau, r->err, (int)sizeof r->err)) return -1;
        r->st.steps++;
        if (cam_tick(r)) return -1;
    }
    r->st.periods++;
    r->st.sim_s = lindy_plant_time(r->pl);
    return 0;
}

/* Realtime pacing on absolute deadlines, so that lateness does not accumulate. */
static void pace(lindy_plant_run_t *r, const struct timespec *t0, long k)
{
    long long ns = (long long)t0->tv_nsec + (long long)(k + 1) * (long long)llround(LINDY_PERIOD_S * 1e9);
    struct timespec dl = { t0->tv_sec + (time_t)(ns / 1000000000LL), (long)(ns % 1000000000LL) };
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    double late = (double)(now.tv_sec - dl.tv_sec) + 1e-9 * (double)(now.tv_nsec - dl.tv_nsec);
    if (late > 0) {
        r->st.rt_overruns++;
        if (late > r->st.rt_late_max_s) r->st.rt_late_max_s = late;
        return;
    }
    while (!g_stop && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, NULL) == EINTR) {
    }
}

static int run_loop(lindy_plant_run_t *r)
{
    long periods = (long)ceil(r->cfg.duration_s / LINDY_PERIOD_S - 1e-9);
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    double w0 = mono_s();
    int rc = 0;
    for (long k = 0; k < periods && !g_stop && rc == 0; k++) {
        rc = run_period(r, k);
        if (rc == 0 && r->cfg.mode == LINDY_PLANT_REALTIME) pace(r, &t0, k);
    }
    r->st.wall_s = mono_s() - w0;
    return rc;
}

//---------------------------------------------------------------- set-up

/* A free rotation's playback: the circle of traj_se3.h from the [trajectory] spec
 * (lindy_traj_se3_from_spec, the one lindy-ctl plans); the X4 motions have no SE(3)
 * counterpart. */
static int setup_se3_motion(lindy_plant_run_t *r, const double home[4])
{
    const char *why = NULL;
    if (lindy_traj_se3_from_spec(&r->se3, &r->cfg.traj, home, &why) != 0) return failf(r, "[trajectory]", why);
    return 0;
}

static int setup_sources(lindy_plant_run_t *r, const lindy_robot_params_t *p)
{
    double home[4] = { p->home[0], p->home[1], p->home[2], p->home[3] };
    if (lindy_playback_init(&r->pb, p, 0, 0) != LINDY_OK) return failf(r, "core model", "parameter set rejected");
    r->free_rot = LINDY_FREE_ROT(&r->pb.model);
    if (r->free_rot) {
        /* the stub's law (sim/stub_ctl.h) is an IDM at an X4 pose: a turning platform has none */
        if (r->cfg.source == LINDY_PLANT_SRC_STUB)
            return failf(r, "source stub", "a free rotation (gough_stewart) has no X4 pose for the stub's law; "
                                           "use source = can, lcm or playback");
        return r->cfg.source == LINDY_PLANT_SRC_PLAYBACK ? setup_se3_motion(r, home) : 0;
    }
    if (lindy_stub_ctl_init(&r->stub, p) != LINDY_OK) return failf(r, "core IKM", "home pose unreachable");
    const char *why = NULL;
    if (r->cfg.source == LINDY_PLANT_SRC_PLAYBACK && lindy_traj_source_init(&r->src, &r->cfg.traj, home, &why) != LINDY_OK)
        return failf(r, "[trajectory]", why ? why : "planning failed");
    return 0;
}

static int setup(lindy_plant_run_t *r)
{
    const lindy_robot_params_t *p = lindy_params_find(r->cfg.robot);
    lindy_plant_mjcf_opts_t o = lindy_plant_default_opts();
    o.dt_s = r->cfg.dt_s;
    if (o.loop_tc_s < 2 * o.dt_s) o.loop_tc_s = 2 * o.dt_s;
    r->nleg = p->nleg;
    r->pl = lindy_plant_create(p, &r->cfg.noise, &o, r->err, (int)sizeof r->err);
    if (!r->pl) return -1;
    r->sub_steps = (int)lround(LINDY_PERIOD_S / lindy_plant_dt(r->pl));
    if (setup_sources(r, p)) return -1;
    char msg[256];
    int rc = lindy_lcm_open(&r->link, r->cfg.lcm_url, msg, sizeof msg);
    if (rc) return failf(r, "LCM", msg);
    if (r->cfg.source == LINDY_PLANT_SRC_LCM) {
        rc = lindy_lcm_subscribe_sim_ack(&r->link, &r->ack_sub, NULL, &r->ack, on_ack, r);
        if (!rc) rc = lindy_lcm_set_check(&r->ack_sub, ack_check);
        if (rc) return failf(r, "LCM subscribe", lindy_lcm_strerror(rc));
    }
    if (r->cfg.source == LINDY_PLANT_SRC_CAN) {
        if (lindy_drive_bus_init(&g_bus, p, r->cfg.can_bus, NULL, LINDY_PERIOD_US, r->err, sizeof r->err)) return -1;
        r->bus = &g_bus;
    }
    if (setup_camera(r, p)) return -1;
    if (lindy_faults_init(&g_faults, r->cfg.faults, r->cfg.nfaults, r->cfg.noise.seed, LINDY_PERIOD_US))
        return failf(r, "faults", "bad [fault.N] table");
    if (lindy_faults_attach(&g_faults, r->bus, r->cam)) return failf(r, "faults", "the occluder's path across the camera's image");
    if (r->cfg.log_path[0]) {
        r->log = fopen(r->cfg.log_path, "wb");
        if (!r->log) return failf(r, r->cfg.log_path, strerror(errno));
        setvbuf(r->log, g_log_stdio, _IOFBF, sizeof g_log_stdio);
    }
    return 0;
}

static int close_log(lindy_plant_run_t *r)
{
    if (!r->log) return 0;
    int bad = fclose(r->log) != 0;
    r->log = NULL;
    return bad ? failf(r, r->cfg.log_path, "write failed") : 0;
}

int main(int argc, char **argv)
{
    lindy_plant_run_t *r = &g_run;
    lindy_plant_config_defaults(&r->cfg);
    int rc = lindy_plant_config_from_args(&r->cfg, argc, argv, r->err, sizeof r->err);
    if (rc == 1) {
        lindy_plant_config_usage(stdout, argv[0]);
        return 0;
    }
    if (rc == 2) {
        lindy_cli_print_version("lindy-plant");
        return 0;
    }
    if (rc != 0) {
        fprintf(stderr, "lindy-plant: error: %s\n(try --help)\n", r->err);
        return 1;
    }
    install_signals();
    rc = setup(r);
    if (rc == 0) {
        /* after the set-up, so that the model, the camera's tables and the buffers are in memory
         * and locked before the first period */
        char rt_msg[256] = "";
        if (r->cfg.rt_prio > 0 || r->cfg.cpu >= 0) {
            lindy_rt_t rt;
            lindy_rt_setup(&rt, r->cfg.rt_prio, r->cfg.cpu, rt_msg, sizeof rt_msg);
            fprintf(stderr, "lindy-plant: %s\n", rt_msg);
        }
        if (!r->cfg.quiet)
            fprintf(stderr, "lindy-plant: %s, source %s, %g s, camera %s, LCM %s\n", lindy_plant_mode_name(r->cfg.mode),
                    lindy_plant_src_name(r->cfg.source), r->cfg.duration_s, r->cam ? "on" : "off", r->link.url);
        rc = run_loop(r);
        if (close_log(r)) rc = -1;
        lindy_plant_summary(r, &g_faults, rc ? "failed" : g_stop ? "stopped by signal" : "completed");
    }
    if (rc) fprintf(stderr, "lindy-plant: error: %s\n", r->err);
    if (r->log) fclose(r->log);
    lindy_lcm_close(&r->link);
    lindy_camlink_destroy(r->cam);
    lindy_drive_bus_close(r->bus);
    lindy_plant_destroy(r->pl);
    return rc ? 2 : 0;
}
