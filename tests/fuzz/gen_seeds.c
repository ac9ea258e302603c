/* Writes the seed corpora of the lcm and pil_wire targets (make fuzz-seeds;
 * the output is kept in tests/fuzz/corpus/): real encoded messages, made
 * with the generated LCM encoders and the PIL wire encoder from the values
 * a run has (the quattro's camera and home, the demo circle, the camera
 * driver's pending windows of fuzz_lcm.c), in the input formats of the two
 * harnesses.
 *
 *   gen-seeds DIR     writes DIR/lcm/NAME and DIR/pil_wire/NAME
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "lcm_link.h"
#include "pil/pil_wire.h"
#include "robot/robot_params.h"
#include "traj/traj.h"

static const char *g_dir;
static uint8_t g_buf[128 * 1024];
static size_t g_n;

static void put(const void *p, size_t n)
{
    if (g_n + n > sizeof g_buf) abort();
    memcpy(g_buf + g_n, p, n);
    g_n += n;
}

static void flush(const char *target, const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", g_dir, target);
    mkdir(path, 0777);
    snprintf(path, sizeof path, "%s/%s/%s", g_dir, target, name);
    FILE *f = fopen(path, "wb");
    if (f == NULL || fwrite(g_buf, 1, g_n, f) != g_n || fclose(f) != 0) {
        perror(path);
        exit(1);
    }
    g_n = 0;
}

/* One message of fuzz_lcm.c's input: sel | len u16 | payload. */
static void lcm_msg(int sel, const uint8_t *p, int n)
{
    const uint8_t h[3] = { (uint8_t)sel, (uint8_t)n, (uint8_t)(n >> 8) };
    if (n < 0) abort();
    put(h, 3);
    put(p, (size_t)n);
}

enum { T_GT, T_TICK, T_ACK, T_REQ, T_FRAME, T_TEL, T_RIG };

static void lcm_seeds(void)
{
    static uint8_t b[LINDY_LCM_SIZE_ROI_FRAME];
    static lindy_roi_frame_t fr;
    int n;
    /* a frame for each pending window of fuzz_lcm.c, in order; then one twice; then an error frame */
    static const int win[4][4] = { { 100, 200, 48, 48 }, { 500, 300, 32, 64 }, { 0, 0, 128, 128 }, { 976, 976, 48, 48 } };
    for (int k = 0; k < 4; k++) {
        memset(&fr, 0, sizeof fr);
        fr.timestamp_us = 1000900 + 2000 * k;
        fr.seq = k + 1;
        fr.exposure_start_us = 1000100;
        fr.exposure_end_us = 1000600;
        fr.x = (int16_t)win[k][0];
        fr.y = (int16_t)win[k][1];
        fr.w = (int16_t)win[k][2];
        fr.h = (int16_t)win[k][3];
        for (int i = 0; i < fr.w * fr.h; i++) fr.pixels[i] = (uint8_t)(i % 251);
        n = lindy_roi_frame_t_encode(b, 0, sizeof b, &fr);
        lcm_msg(T_FRAME, b, n);
        if (k == 1) lcm_msg(T_FRAME, b, n);
    }
    flush("lcm", "frames-4-pending");
    memset(&fr, 0, sizeof fr);
    fr.seq = 2;
    fr.status = -1;
    fr.error_count = 1;
    n = lindy_roi_frame_t_encode(b, 0, sizeof b, &fr);
    lcm_msg(T_FRAME, b, n);
    flush("lcm", "frame-error");

    lindy_rig_io_t rig;
    memset(&rig, 0, sizeof rig);
    for (int k = 0; k < 3; k++) {
        rig.timestamp_us = 2000 * k;
        rig.seq = k;
        rig.ee_valid = (int8_t)(k & 1);
        rig.ee_t_us = rig.timestamp_us;
        rig.ee_pose[2] = -0.89;
        rig.nan_mask = k == 2 ? 4 : 0;
        n = lindy_rig_io_t_encode(b, 0, sizeof b, &rig);
        lcm_msg(T_RIG, b, n);
    }
    flush("lcm", "rig-io-3");

    lindy_ground_truth_t gt;
    memset(&gt, 0, sizeof gt);
    lindy_ctl_telemetry_t tel;
    memset(&tel, 0, sizeof tel);
    lindy_sim_tick_t tick;
    memset(&tick, 0, sizeof tick);
    lindy_sim_ack_t ack;
    memset(&ack, 0, sizeof ack);
    lindy_roi_request_t rq;
    memset(&rq, 0, sizeof rq);
    for (int k = 0; k < 3; k++) {
        gt.timestamp_us = tel.timestamp_us = tick.timestamp_us = 2000 * k;
        gt.seq = tel.seq = tick.seq = ack.seq = rq.seq = k + (k == 2); /* a gap of one at the end */
        tel.state = 3;
        tel.pose_ref[2] = tel.pose_est[2] = -0.89;
        rq.x = 100;
        rq.y = 200;
        rq.w = rq.h = 48;
        rq.exposure_us = 500;
        n = lindy_ground_truth_t_encode(b, 0, sizeof b, &gt);
        lcm_msg(T_GT, b, n);
        n = lindy_ctl_telemetry_t_encode(b, 0, sizeof b, &tel);
        lcm_msg(T_TEL, b, n);
        n = lindy_sim_tick_t_encode(b, 0, sizeof b, &tick);
        lcm_msg(T_TICK, b, n);
        n = lindy_sim_ack_t_encode(b, 0, sizeof b, &ack);
        lcm_msg(T_ACK, b, n);
        n = lindy_roi_request_t_encode(b, 0, sizeof b, &rq);
        lcm_msg(T_REQ, b, n);
    }
    flush("lcm", "every-type-3");

    /* a Gough-Stewart period: the truth of six motors and a turned platform [E, log R], an ack of
     * six forces; then rig samples lindy-ctl refuses, a pose turned about y (not a four-axis
     * robot's, hal/wire_pose.h) and a NaN line for motor 6 (beyond its four motors) */
    memset(&gt, 0, sizeof gt);
    gt.timestamp_us = 2000;
    gt.seq = 1;
    gt.n_legs = 6;
    gt.pose[2] = 0.5;
    gt.pose[3] = 0.05, gt.pose[4] = -0.03, gt.pose[5] = 0.02;
    gt.pose_vel[3] = 0.5;
    for (int i = 0; i < 6; i++) {
        gt.q[i] = 0.566;
        gt.tau_applied[i] = 18.35;
        gt.x_p[3 * i + 2] = gt.x_a[3 * i + 2] = 1;
    }
    gt.x_e[0] = 1;
    n = lindy_ground_truth_t_encode(b, 0, sizeof b, &gt);
    lcm_msg(T_GT, b, n);
    memset(&ack, 0, sizeof ack);
    ack.timestamp_us = 2000;
    ack.seq = 1;
    ack.tau_valid = 1;
    for (int i = 0; i < 6; i++) ack.tau_cmd[i] = 18.35;
    n = lindy_sim_ack_t_encode(b, 0, sizeof b, &ack);
    lcm_msg(T_ACK, b, n);
    memset(&rig, 0, sizeof rig);
    for (int k = 0; k < 2; k++) {
        rig.timestamp_us = 2000 * k;
        rig.seq = k;
        rig.ee_valid = 1;
        rig.ee_t_us = rig.timestamp_us;
        rig.ee_pose[2] = -0.89;
        rig.ee_pose[4] = k == 0 ? 0.1 : 0;
        rig.nan_mask = k == 1 ? 32 : 0;
        n = lindy_rig_io_t_encode(b, 0, sizeof b, &rig);
        lcm_msg(T_RIG, b, n);
    }
    flush("lcm", "six-motors-turned");
}

/* One frame of fuzz_pil_wire.c's input: a flag byte (0: the CRC as encoded) and the frame. */
static void pil_frame(pil_wr_t *w, int type, const char *name)
{
    static uint8_t fr[PIL_WIRE_MAX_MSG];
    (void)fr;
    const size_t n = pil_wire_end(w, type, 7);
    if (n == 0) abort();
    const uint8_t flag = 0;
    put(&flag, 1);
    put(w->buf, n);
    flush("pil_wire", name);
}

static void pil_seeds(void)
{
    static uint8_t tx[PIL_WIRE_MAX_MSG];
    static pil_wire_model_t wm;
    static pil_wire_step_t st;
    static uint8_t px[48 * 48];
    pil_wr_t w;
    pil_io_t io = { &w, NULL };

    memset(&wm, 0, sizeof wm);
    snprintf(wm.robot, sizeof wm.robot, "%s", lindy_params_quattro.name);
    wm.params_digest = pil_wire_params_digest(&lindy_params_quattro);
    wm.cam = lindy_params_quattro.camera;
    lindy_traj_spec_defaults(&wm.traj);
    wm.traj.type = LINDY_TRAJ_TYPE_CIRCLE;
    lindy_edge_defaults(&wm.edge);
    lindy_roipred_defaults(&wm.roi);
    lindy_obs_defaults(&wm.obs);
    lindy_ctc_defaults(&wm.ctc);
    lindy_sm_defaults(&wm.sm);
    wm.period_us = 2000;
    wm.lead_us = 3200;
    wm.exposure_us = 500;
    wm.duration_us = 10000000;
    wm.settle_s = wm.hold_s = 0.2;
    wm.approach_min_s = 0.05;
    wm.approach_accel = 5.0;
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_model(&io, &wm);
    pil_frame(&w, PIL_MSG_MODEL, "model-circle");

    memset(&st, 0, sizeof st);
    st.events = PIL_EV_BOOTED;
    st.in.t_us = 2000;
    st.in.all_seen = 1;
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_step(&io, &st);
    pil_frame(&w, PIL_MSG_STEP, "step-no-frame");
    for (size_t i = 0; i < sizeof px; i++) px[i] = (uint8_t)(i * 7);
    st.in.frame[0].present = 1;
    st.in.frame[0].pixels = px;
    st.in.frame[0].x = 100;
    st.in.frame[0].y = 200;
    st.in.frame[0].w = st.in.frame[0].h = 48;
    st.in.frame[0].exposure_start_us = 100;
    st.in.frame[0].exposure_end_us = 600;
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_step(&io, &st);
    pil_frame(&w, PIL_MSG_STEP, "step-frame-48");

    pil_wire_ack_t ack;
    memset(&ack, 0, sizeof ack);
    snprintf(ack.robot, sizeof ack.robot, "%s", lindy_params_quattro.name);
    ack.real_bytes = 8;
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_ack(&io, &ack);
    pil_frame(&w, PIL_MSG_MODEL_ACK, "model-ack");
    static pil_wire_out_t out;
    memset(&out, 0, sizeof out);
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_out(&io, &out);
    pil_frame(&w, PIL_MSG_OUT, "out");
    pil_wire_bye_t bye = { 5000, 4400 };
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_bye(&io, &bye);
    pil_frame(&w, PIL_MSG_BYE, "bye");
    pil_wire_error_t e = { PIL_E_FIELD, 3 };
    pil_wire_begin(&w, tx, sizeof tx);
    pil_wire_io_error(&io, &e);
    pil_frame(&w, PIL_MSG_ERROR, "error");
    pil_wire_begin(&w, tx, sizeof tx);
    pil_frame(&w, PIL_MSG_QUIT, "quit");
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s DIR\n", argv[0]);
        return 1;
    }
    g_dir = argv[1];
    mkdir(g_dir, 0777);
    lcm_seeds();
    pil_seeds();
    return 0;
}
