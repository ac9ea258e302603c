/* Footprint image: the firmware's core and nothing else. The cycle model and
 * state live in static storage as on the target (port_fw.h), the ROI in the
 * buffer the camera driver would fill, a cycle's inputs and outputs on the
 * stack of the loop that steps it, as in lindy-ctl; the HAL's inputs are
 * volatile so that the compiler keeps the whole cycle. Its sections are the
 * footprint report. */
#include <string.h>

#include "port_cases.h"
#include "port_target.h"

static port_fw_t g_fw;
static uint8_t g_roi_pixels[48 * 48];                 /* camera driver's DMA target */
static volatile lindy_real_t g_encoders[LINDY_NQ_MAX]; /* CAN driver's last TPDOs */
static volatile int g_drive_status, g_frame_cycle;
static volatile int64_t g_t_us;

void port_emit_scaled(int c, const lindy_real_t *v, int n, double unit)
{
    (void)c;
    (void)v;
    (void)n;
    (void)unit;
}
void port_cycle_begin(void) {}
void port_cycle_end(void) {}

int main(void)
{
    port_fw_opts_t o;
    port_fw_defaults(&o);
    if (port_fw_init(&g_fw, &o, NULL) != LINDY_OK || lindy_cycle_booted(&g_fw.cy, 0) != LINDY_OK) return 1;
    for (int k = 0; k < 2; k++) {
        lindy_cycle_in_t in;
        lindy_cycle_out_t out;
        memset(&in, 0, sizeof in);
        in.t_us = g_t_us;
        for (int i = 0; i < LINDY_NQ_MAX; i++) in.q[i] = g_encoders[i];
        in.all_seen = 1;
        in.drives_enabled = g_drive_status;
        in.drives_off = !g_drive_status;
        in.sync_gap_us = in.setpoint_age_us = o.period_us;
        in.frame[0].present = 1;
        in.frame[0].cycle = g_frame_cycle;
        in.frame[0].pixels = g_roi_pixels;
        in.frame[0].w = in.frame[0].h = 48;
        (void)lindy_cycle_step(&g_fw.cm, &g_fw.cy, &in, &out);
    }
    return 0;
}
