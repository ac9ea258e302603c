/* The OpenCV reference for the edge-fit benchmark: Canny edges, each edge
 * pixel given to the nearer predicted contour within the search range, and
 * cv::fitLine (Huber) per side. Window coordinates. */
#ifndef LINDY_BENCH_OPENCV_REF_H
#define LINDY_BENCH_OPENCV_REF_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Runs OpenCV's functions on the calling thread, as the core fit runs. */
void lindy_bench_opencv_single_thread(void);

/**
 * pred[s] = (a, b, c), a u + b v + c = 0 in window pixels. lines[s] =
 * (vx, vy, x0, y0) as cv::fitLine gives it. Returns the number of sides
 * fitted (0..2), -1 on an OpenCV error.
 */
int lindy_bench_opencv_fit(const uint8_t *pixels, int w, int h, const double pred[2][3], double range_px,
                           double lines[2][4]);

#ifdef __cplusplus
}
#endif

#endif
