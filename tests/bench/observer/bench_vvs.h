/* observer.vvs entry of bench-observer. */
#ifndef LINDY_BENCH_VVS_H
#define LINDY_BENCH_VVS_H
#include "vision/camera.h"
/** Times calls observer steps into ns (sorted on return) and prints the entry. 0 or -1. */
int lindy_bench_vvs(const lindy_camera_t *cam, double *ns, int calls);
#endif
