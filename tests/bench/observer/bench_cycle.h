/* ctl.cycle entry of bench-observer: the core compute of one controller cycle. */
#ifndef LINDY_BENCH_CYCLE_H
#define LINDY_BENCH_CYCLE_H
#include "vision/camera.h"
#include "vision/edge_fit.h"

/** One rendered ROI of rod 0 of `leg` with its predicted contour lines. */
typedef struct {
    const lindy_roi_t *roi;
    lindy_real_t pred[2][3];
    int leg;
} lindy_bench_cycle_roi_t;

/**
 * Times `calls` cycles of the firmware's core compute, as lindy-ctl runs it:
 * the edge fit of one 48 x 48 ROI, the observer's push and update (filter,
 * K = 4, encoder fusion) and one LCS-CTC step with the IDM. ns is sorted on
 * return; prints the entry. 0 or -1.
 */
int lindy_bench_cycle(const lindy_camera_t *cam, const lindy_bench_cycle_roi_t *rois, int nroi, double *ns, int calls);
#endif
