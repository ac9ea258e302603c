/* ctl.cycle entries of bench-observer: one whole controller cycle, lindy_cycle_step. */
#ifndef LINDY_BENCH_CYCLE_H
#define LINDY_BENCH_CYCLE_H
#include <stdint.h>

#include "vision/camera.h"

/** Renders the sensor window (x, y, w, h) of the scene into pixels (w x h); 0 or -1. */
typedef int (*lindy_bench_render_fn)(void *user, int x, int y, int w, int h, uint64_t seed, uint8_t *pixels);

/**
 * Times `calls` cycles of lindy_cycle_step as lindy-ctl runs it (LCS, filter observer with
 * encoder fusion, the robot holding home), each on the frames of the windows it asked for
 * two cycles before, rendered by `render` outside the timing: sequential (K = 4, ctl.cycle),
 * or simultaneous (a window per leg, K = 8, ctl.cycle_simultaneous); sequential with the
 * on-line payload estimate ([controller] payload_est = on: ctl.cycle_payload). ns is sorted on
 * return; prints the entry. 0 or -1.
 */
int lindy_bench_cycle(const lindy_camera_t *cam, lindy_bench_render_fn render, void *user, double *ns, int calls,
                      int simultaneous, int payload);
#endif
