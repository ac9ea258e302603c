/* Host generator of the golden-vector inputs (port_inputs.h): poses for the
 * kinematic and dynamic cases, and the lockstep run of port_lockstep.h.
 *
 * The run steps the firmware's own cycle (port_fw.c, lindy_cycle_step) on
 * the host, and gives it what its HAL would: the encoders and velocities of
 * the true pose, the drives' states, one period of SYNC gap, the torque set
 * the cycle before, and in each cycle the frame it requested two cycles
 * earlier, rendered by the plant's camera (sim/camera/render.h, blur and
 * noise on) in that window over that exposure. The robot is a kinematic
 * plant that follows the cycle's trajectory exactly: it rests at the
 * trajectory's start until the cycle starts the run, then moves along it.
 * Writes C source to the file named by argv[1]. */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "camera/render.h"
#include "kin/kin.h"
#include "port_inputs.h"
#include "port_lockstep.h"
#include "vision/rod.h"

static uint64_t bits(double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

/* The rods at the pose of instant t_s. */
static int snapshot(const lindy_model_t *m, const double pose[4], double t_s, lindy_cam_snapshot_t *s)
{
    static lindy_kin_t k;
    if (lindy_kin_ikm(m, pose, &k) != LINDY_OK) return -1;
    s->t_s = t_s;
    s->nbody = 0;
    for (int i = 0; i < m->p.nleg; i++)
        for (int r = 0; r < 2; r++) {
            lindy_cam_body_t *b = &s->body[s->nbody++];
            lindy_real_t upper[3], lower[3];
            lindy_rod_points(m, &k, i, r, upper, lower); /* the rods the observer looks for */
            for (int c = 0; c < 3; c++) {
                b->p0[c] = (double)upper[c];
                b->p1[c] = (double)lower[c];
            }
            b->radius = m->p.leg[i].rod_radius_m;
        }
    return 0;
}

static void put_vec(FILE *f, const char *name, const double *v, int n)
{
    fprintf(f, ".%s = {", name);
    for (int i = 0; i < n; i++) fprintf(f, "0x%016llxull,", (unsigned long long)bits(v[i]));
    fprintf(f, "}, ");
}

static int gen_poses(FILE *f, const lindy_model_t *m)
{
    /* Poses spread over the workspace around home, with velocities and
     * accelerations of the order of the 2 m/s circle. */
    fprintf(f, "const port_in_pose_t port_in_poses[PORT_NPOSE] = {\n");
    static lindy_kin_t k;
    for (int n = 0; n < PORT_NPOSE; n++) {
        const double a = 2 * M_PI * n / PORT_NPOSE, rr = 0.04 + 0.08 * (n % 3);
        double x[4] = { m->p.home[0] + rr * cos(a), m->p.home[1] + rr * sin(a), m->p.home[2] - 0.05 * (n % 4),
                        m->p.home[3] + 0.3 * sin(3 * a) };
        double xd[4] = { -2 * sin(a), 2 * cos(a), 0.5 * cos(2 * a), 3 * cos(3 * a) };
        double xdd[4] = { -40 * cos(a), -40 * sin(a), 10 * sin(a), -30 * sin(3 * a) };
        if (lindy_kin_ikm(m, x, &k) != LINDY_OK) {
            fprintf(stderr, "gen_inputs: pose %d unreachable\n", n);
            return -1;
        }
        fprintf(f, "{ ");
        put_vec(f, "x", x, 4);
        put_vec(f, "xd", xd, 4);
        put_vec(f, "xdd", xdd, 4);
        put_vec(f, "q", k.q, 4);
        fprintf(f, "},\n");
    }
    fprintf(f, "};\n\n");
    return 0;
}

/* The kinematic plant: at rest on the trajectory's start until the run, then on the trajectory. */
static void truth(const port_fw_t *fw, int64_t t_us, double x[4], double xd[4], double xdd[4])
{
    const double ts = fw->cy.t_run_us >= 0 ? 1e-6 * (double)(t_us - fw->cy.t_run_us) : 0.0;
    lindy_traj_eval(&fw->traj, ts, x, xd, xdd);
    if (fw->cy.t_run_us < 0)
        for (int i = 0; i < 4; i++) xd[i] = xdd[i] = 0;
}

/* The requests of the last cycles, by the cycle they are for. */
typedef struct {
    long cycle; /**< -1: none */
    int placed;
    int64_t start_us;
    lindy_roipred_t roi;
} request_t;

/* The frame of request rq, exposed from its start over exposure_us: three snapshots of the truth. */
static int render(const port_fw_t *fw, lindy_cam_renderer_t *r, const request_t *rq, long k, uint8_t *pix)
{
    const int64_t exp_us = fw->cm.exposure_us;
    lindy_cam_snapshot_t snaps[3];
    for (int s = 0; s < 3; s++) {
        const int64_t ts = rq->start_us + exp_us * s / 2;
        double x[4], xd[4], xdd[4];
        truth(fw, ts, x, xd, xdd);
        if (snapshot(&fw->model, x, 1e-6 * (double)ts, &snaps[s]) != 0) return -1;
    }
    const lindy_cam_window_t w = { rq->roi.x, rq->roi.y, rq->roi.w, rq->roi.h };
    if (w.w != PORT_ROI || w.h != PORT_ROI) return -1;
    return lindy_cam_render_roi(r, &w, 1e-6 * (double)rq->start_us, 1e-6 * (double)(rq->start_us + exp_us), snaps, 3,
                                (uint64_t)k, pix) == LINDY_CAM_OK ? 0 : -1;
}

static void put_cycle(FILE *f, const lindy_cycle_in_t *in, const double x[4], const double xd[4], const double xdd[4],
                      const request_t *rq, const uint8_t *pix)
{
    fprintf(f, "{ .t_us = %lld, .enabled = %d, ", (long long)in->t_us, in->drives_enabled);
    put_vec(f, "q", in->q, 4);
    put_vec(f, "qd", in->qd, 4);
    put_vec(f, "tau", in->tau_nm, 4);
    put_vec(f, "x", x, 4);
    put_vec(f, "xd", xd, 4);
    put_vec(f, "xdd", xdd, 4);
    if (!in->frame[0].present) {
        fprintf(f, ".frame = 0 },\n");
        return;
    }
    fprintf(f, "\n  .frame = 1, .placed = %d, .leg = %d, .rod = %d, .x0 = %d, .y0 = %d, .pred = {", rq->placed,
            rq->roi.leg, rq->roi.rod, in->frame[0].x, in->frame[0].y);
    for (int s = 0; s < 2; s++) {
        fprintf(f, "{");
        for (int i = 0; i < 3; i++) fprintf(f, "0x%016llxull,", (unsigned long long)bits(rq->roi.pred[s][i]));
        fprintf(f, "},");
    }
    fprintf(f, "},\n  .pix = {");
    for (int i = 0; i < PORT_ROI * PORT_ROI; i++) fprintf(f, "%d,%s", pix[i], i % 32 == 31 ? "\n" : "");
    fprintf(f, "}},\n");
}

/* The lockstep run; prints the states it went through. */
static int gen_cycles(FILE *f, lindy_cam_renderer_t *r)
{
    static port_fw_t fw;
    port_fw_opts_t o;
    port_lockstep_opts(&o);
    const char *why = NULL;
    if (port_fw_init(&fw, &o, &why) != LINDY_OK || lindy_cycle_booted(&fw.cy, 0) != LINDY_OK) {
        fprintf(stderr, "gen_inputs: firmware set-up: %s\n", why ? why : "?");
        return -1;
    }
    request_t req[LINDY_CYCLE_REQ_RING];
    for (int i = 0; i < LINDY_CYCLE_REQ_RING; i++) req[i].cycle = -1;
    static uint8_t pix[PORT_ROI * PORT_ROI];
    static lindy_kin_t k;
    double tau_prev[LINDY_NQ_MAX] = { 0 };
    int nstate[LINDY_SM_FAULT + 1] = { 0 }, fitted = 0;
    fprintf(f, "const port_in_cycle_t port_in_cycles[PORT_NCYCLE] = {\n");
    for (long n = 0; n < PORT_NCYCLE; n++) {
        lindy_cycle_in_t in;
        memset(&in, 0, sizeof in);
        in.t_us = n * o.period_us;
        double x[4], xd[4], xdd[4];
        truth(&fw, in.t_us, x, xd, xdd);
        if (lindy_kin_state(&fw.model, x, xd, xdd, &k) != LINDY_OK) return -1;
        memcpy(in.q, k.q, sizeof in.q);
        memcpy(in.qd, k.qd, sizeof in.qd);
        memcpy(in.tau_nm, tau_prev, sizeof in.tau_nm);
        in.all_seen = 1;
        in.drives_enabled = n >= PORT_ENABLE_CYCLE;
        in.drives_off = !in.drives_enabled;
        in.sync_gap_us = in.setpoint_age_us = o.period_us;
        const request_t *rq = &req[n % LINDY_CYCLE_REQ_RING];
        if (rq->cycle == n) {
            /* the request of cycle n - 2 asked for the exposure to start at this SYNC */
            if (rq->start_us != in.t_us || render(&fw, r, rq, n, pix) != 0) return -1;
            in.frame[0].present = 1;
            in.frame[0].cycle = n;
            in.frame[0].pixels = pix;
            in.frame[0].x = rq->roi.x;
            in.frame[0].y = rq->roi.y;
            in.frame[0].w = rq->roi.w;
            in.frame[0].h = rq->roi.h;
            in.frame[0].exposure_start_us = in.t_us;
            in.frame[0].exposure_end_us = in.t_us + o.exposure_us;
        }
        put_cycle(f, &in, x, xd, xdd, rq, pix);
        lindy_cycle_out_t out;
        if (lindy_cycle_step(&fw.cm, &fw.cy, &in, &out) != LINDY_OK) return -1;
        nstate[out.state]++;
        fitted += out.frame_fitted;
        if (out.roi_request) {
            request_t *nr = &req[(n + 2) % LINDY_CYCLE_REQ_RING];
            nr->cycle = n + 2;
            nr->placed = out.roi_placed[0];
            nr->start_us = out.roi_start_us;
            nr->roi = out.roi[0];
        }
        memcpy(tau_prev, out.tau, sizeof tau_prev);
    }
    fprintf(f, "};\n");
    printf("gen_inputs: %d cycles: INIT %d, READY %d, RUN %d, other %d; %d frames fitted; cause %s\n", PORT_NCYCLE,
           nstate[LINDY_SM_INIT], nstate[LINDY_SM_READY], nstate[LINDY_SM_RUN],
           PORT_NCYCLE - nstate[LINDY_SM_INIT] - nstate[LINDY_SM_READY] - nstate[LINDY_SM_RUN], fitted,
           lindy_sm_cause_name(fw.cy.sm.fault.cause));
    /* the recorded run must be the healthy one the cases are about */
    const int healthy = fw.cy.sm.state == LINDY_SM_RUN && fw.cy.sm.fault.cause == LINDY_CAUSE_NONE;
    if (!healthy || nstate[LINDY_SM_RUN] < PORT_NCYCLE / 2) return -1;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gen_inputs OUT.c\n");
        return 2;
    }
    static lindy_model_t m;
    if (lindy_model_init(&m, &lindy_params_quattro, NULL) != LINDY_OK) return 1;
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&m.p.camera, &ro);
    FILE *f = fopen(argv[1], "w");
    if (!r || !f) {
        fprintf(stderr, "gen_inputs: setup failed\n");
        return 1;
    }
    fprintf(f, "/* Generated by tests/port/gen_inputs.c. */\n#include \"port_inputs.h\"\n\n");
    if (gen_poses(f, &m) != 0) return 1;
    if (gen_cycles(f, r) != 0) {
        fprintf(stderr, "gen_inputs: the lockstep run failed\n");
        return 1;
    }
    lindy_cam_renderer_destroy(r);
    return fclose(f) == 0 ? 0 : 1;
}
