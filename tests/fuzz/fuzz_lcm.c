/* libFuzzer harness: every LCM message on its way in, on both sides of the
 * link, through the link's real receive path: a memq:// link
 * (hal/lcm_link.h) subscribed to all seven channels, so that each message is
 * dispatched by liblcm into lcm_link.c's per-type decode, its size check
 * and its sequence counters, then into the receivers' validation where it
 * is a public function:
 *   roi_frame_t  lindy_roicam_accept() (hal/camera/roi_camera.h), with four
 *                requests pending, as the controller's camera driver has
 *   rig_io_t,    lindy-ctl's own subscriptions with their checks
 *   ground_truth_t (lindy_ctl_rx_subscribe(), tools/ctl/ctl_app.h) on the same link,
 *                as in a lockstep run at cycle 0
 *   the others   decode and sequence counting only: their handlers
 *                (ground_truth_t and ctl_telemetry_t in lindy-run,
 *                roi_request_t and sim_ack_t in lindy-plant, sim_tick_t and
 *                ground_truth_t in lindy-ctl and lindy-stub-ctl) are static
 *                in the tools' mains
 *
 * An input is a sequence of messages, each
 *   sel u8 | len u16 LE | len payload bytes
 * where sel % 7 picks the channel, bit 7 pads the payload with zeros to the
 * type's encoded size and bit 6 writes the type's fingerprint over its
 * first 8 bytes (so that the fuzzer also reaches the fields behind both).
 * Every counter and the camera driver start afresh with each input.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "camera/roi_camera.h"
#include "ctl/ctl_app.h"
#include "fuzz_in.h"
#include "lcm_link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

enum { T_GT, T_TICK, T_ACK, T_REQ, T_FRAME, T_TEL, T_RIG, T_N };

static const char *const k_channel[T_N] = {
    LINDY_LCM_CH_GROUND_TRUTH, LINDY_LCM_CH_SIM_TICK, LINDY_LCM_CH_SIM_ACK, LINDY_LCM_CH_ROI_REQUEST,
    LINDY_LCM_CH_ROI_FRAME,    LINDY_LCM_CH_CTL_TELEMETRY, LINDY_LCM_CH_RIG_IO,
};
static const int k_size[T_N] = {
    LINDY_LCM_SIZE_GROUND_TRUTH, LINDY_LCM_SIZE_SIM_TICK, LINDY_LCM_SIZE_SIM_ACK, LINDY_LCM_SIZE_ROI_REQUEST,
    LINDY_LCM_SIZE_ROI_FRAME,    LINDY_LCM_SIZE_CTL_TELEMETRY, LINDY_LCM_SIZE_RIG_IO,
};

static lindy_lcm_link_t g_link;
static lindy_lcm_sub_t g_sub[T_N];
static int64_t g_hash[T_N];
static lindy_ground_truth_t g_gt;
static lindy_sim_tick_t g_tick;
static lindy_sim_ack_t g_ack;
static lindy_roi_request_t g_req;
static lindy_roi_frame_t g_frame;
static lindy_ctl_telemetry_t g_tel;
static lindy_rig_io_t g_rig;
static lindy_roicam_t g_cam;
static app_t g_app;
static int64_t g_now_us;
static uint8_t g_buf[LINDY_LCM_SIZE_ROI_FRAME];

static void on_frame(const lindy_lcm_sub_t *sub, void *user)
{
    (void)user;
    const lindy_roicam_frame_t *out = NULL;
    const lindy_roicam_status_t st = lindy_roicam_accept(&g_cam, g_now_us, sub->dst, &out);
    /* the driver's contract: a frame slot exactly when accepted, inside the sensor */
    if ((st == LINDY_ROICAM_ACCEPTED) != (out != NULL)) abort();
    if (out != NULL && (out->w < 1 || out->h < 1 || out->w > LINDY_ROICAM_MAX_SIDE || out->h > LINDY_ROICAM_MAX_SIDE))
        abort();
}

static void open_link(void)
{
    char err[256];
    if (lindy_lcm_open(&g_link, "memq://", err, sizeof err) != LINDY_LCM_OK) abort();
    int rc = 0;
    rc |= lindy_lcm_subscribe_ground_truth(&g_link, &g_sub[T_GT], NULL, &g_gt, NULL, NULL);
    rc |= lindy_lcm_subscribe_sim_tick(&g_link, &g_sub[T_TICK], NULL, &g_tick, NULL, NULL);
    rc |= lindy_lcm_subscribe_sim_ack(&g_link, &g_sub[T_ACK], NULL, &g_ack, NULL, NULL);
    rc |= lindy_lcm_subscribe_roi_request(&g_link, &g_sub[T_REQ], NULL, &g_req, NULL, NULL);
    rc |= lindy_lcm_subscribe_roi_frame(&g_link, &g_sub[T_FRAME], NULL, &g_frame, on_frame, NULL);
    rc |= lindy_lcm_subscribe_ctl_telemetry(&g_link, &g_sub[T_TEL], NULL, &g_tel, NULL, NULL);
    rc |= lindy_lcm_subscribe_rig_io(&g_link, &g_sub[T_RIG], NULL, &g_rig, NULL, NULL);
    if (rc != 0) abort();
    /* the controller's own receivers, with their checks, on a link of its own on the same bus; the
     * checks judge a message against the robot lindy-ctl drives (the quattro's, its default) */
    g_app.p = &lindy_params_quattro;
    if (lindy_model_init(&g_app.model, g_app.p, NULL) != LINDY_OK) abort();
    if (lindy_lcm_open(&g_app.link, "memq://", err, sizeof err) != LINDY_LCM_OK || lindy_ctl_rx_subscribe(&g_app) != 0)
        abort();
    g_hash[T_GT] = __lindy_ground_truth_t_get_hash();
    g_hash[T_TICK] = __lindy_sim_tick_t_get_hash();
    g_hash[T_ACK] = __lindy_sim_ack_t_get_hash();
    g_hash[T_REQ] = __lindy_roi_request_t_get_hash();
    g_hash[T_FRAME] = __lindy_roi_frame_t_get_hash();
    g_hash[T_TEL] = __lindy_ctl_telemetry_t_get_hash();
    g_hash[T_RIG] = __lindy_rig_io_t_get_hash();
}

/* The controller's camera driver as at a cycle: four windows requested (tags 0..3). */
static void reset_receivers(void)
{
    for (int t = 0; t < T_N; t++) lindy_lcm_rx_reset(&g_sub[t].stats);
    g_now_us = 1000000;
    if (lindy_roicam_init(&g_cam, 1024, 1024, 8000) != 0) abort();
    lindy_roi_request_t rq;
    static const int win[4][4] = { { 100, 200, 48, 48 }, { 500, 300, 32, 64 }, { 0, 0, 128, 128 }, { 976, 976, 48, 48 } };
    for (int k = 0; k < 4; k++)
        if (lindy_roicam_request(&g_cam, g_now_us, win[k][0], win[k][1], win[k][2], win[k][3], 0, 500, k, &rq) <= 0)
            abort();
    g_app.rig_seq = -1;
    g_app.gt_seq = -1;
    g_app.rig_fresh = 0;
    lindy_lcm_rx_reset(&g_app.rig_sub.stats);
    lindy_lcm_rx_reset(&g_app.gt_sub.stats);
    memset(&g_app.rig, 0, sizeof g_app.rig);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_link.lcm == NULL) open_link();
    reset_receivers();
    fz_in_t in = { data, size };
    for (int k = 0; k < 64 && fz_left(&in) > 0; k++) {
        const uint8_t sel = fz_u8(&in);
        const int t = sel % T_N;
        size_t len = fz_u16(&in);
        if (len > sizeof g_buf) len = sizeof g_buf;
        if (len > fz_left(&in)) len = fz_left(&in);
        fz_bytes(&in, g_buf, len);
        if ((sel & 0x80u) && len < (size_t)k_size[t]) {
            memset(g_buf + len, 0, (size_t)k_size[t] - len);
            len = (size_t)k_size[t];
        }
        if ((sel & 0x40u) && len >= 8)
            for (int i = 0; i < 8; i++) g_buf[i] = (uint8_t)((uint64_t)g_hash[t] >> (56 - 8 * i));
        if (lcm_publish(g_link.lcm, k_channel[t], g_buf, (unsigned)len) != 0) abort();
        if (lindy_lcm_handle(&g_link, 0) < 0) abort();
        if (t == T_RIG || t == T_GT) {
            /* memq is per link: the controller's receivers get the same bytes on theirs */
            if (lcm_publish(g_app.link.lcm, k_channel[t], g_buf, (unsigned)len) != 0) abort();
            if (lindy_lcm_handle(&g_app.link, 0) < 0) abort();
        }
        g_now_us += 2000;
        (void)lindy_roicam_expire(&g_cam, g_now_us);
    }
    return 0;
}
