/* Footprint image: the firmware's core cycle and nothing else. The state
 * lives in static storage as on the target, the ROI in the buffer the
 * camera driver would fill; the HAL inputs are volatile so that the
 * compiler keeps the whole cycle. Its sections are the footprint report. */
#include <string.h>

#include "port_cases.h"
#include "port_target.h"

static port_fw_t g_fw;
static uint8_t g_roi_pixels[48 * 48];         /* camera driver's DMA target */
static volatile lindy_real_t g_encoders[LINDY_NQ_MAX]; /* CAN driver's last PDOs */
static volatile int64_t g_t_us;

void port_emit(int c, const lindy_real_t *v, int n)
{
    (void)c;
    (void)v;
    (void)n;
}
void port_cycle_begin(void) {}
void port_cycle_end(void) {}

int main(void)
{
    lindy_real_t q[LINDY_NQ_MAX];
    for (int i = 0; i < LINDY_NQ_MAX; i++) q[i] = g_encoders[i];
    if (port_fw_init(&g_fw, q, 1) != LINDY_OK) return 1;
    port_cycle_in_t in;
    memset(&in, 0, sizeof in);
    in.roi = (lindy_roi_t){ g_roi_pixels, 0, 0, 48, 48 };
    in.pred[0][0] = in.pred[1][0] = 1;
    lindy_ctc_out_t out;
    for (int k = 0; k < 2; k++) {
        in.t_us = g_t_us;
        for (int i = 0; i < LINDY_NQ_MAX; i++) in.q[i] = g_encoders[i];
        memcpy(in.ref.x, g_fw.model.p.home, sizeof in.ref.x);
        (void)port_fw_cycle(&g_fw, &in, &out);
    }
    return 0;
}
