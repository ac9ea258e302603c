/* Exact contour points for tests and benches: points on the image line of an
 * interpretation plane, as core/vision/edge_fit would report them. */
#ifndef LINDY_TEST_EDGE_POINTS_H
#define LINDY_TEST_EDGE_POINTS_H

#include <math.h>
#include <string.h>

#include "../../core/vision/edge_fit.h"

/**
 * Fills side sd with npts points (weight 1) on the normalized line
 * n . [x, y, 1] = 0, spaced step apart and centred on the foot of (x0, y0).
 */
static inline void test_points_on_edge(const lindy_real_t n[3], double x0, double y0, int npts, double step,
                                       lindy_edge_side_t *sd)
{
    const double ab = hypot((double)n[0], (double)n[1]);
    const double d = ((double)n[0] * x0 + (double)n[1] * y0 + (double)n[2]) / ab;
    const double fx = x0 - d * (double)n[0] / ab, fy = y0 - d * (double)n[1] / ab;
    memset(sd, 0, sizeof *sd);
    sd->found = 1;
    sd->npoints = sd->ninliers = npts;
    for (int i = 0; i < npts; i++) {
        const double t = step * (i - 0.5 * (npts - 1));
        sd->xy[i][0] = (lindy_real_t)(fx - t * (double)n[1] / ab);
        sd->xy[i][1] = (lindy_real_t)(fy + t * (double)n[0] / ab);
        sd->weight[i] = 1;
    }
}

#endif
