/* The growable arrays of lindy-run's recordings (run_record.c, run_roi.c) and of
 * lindy-replay's reading of them (tools/replay/replay_log.c). */
#ifndef LINDY_TOOLS_RUN_GROW_H
#define LINDY_TOOLS_RUN_GROW_H

#include <stddef.h>

/** Makes *p (of *cap elements of elem bytes) hold at least need, doubling from 4096. 0, or -1
 *  when realloc fails (*p and *cap as they were). */
int lindy_run_grow(void **p, long *cap, long need, size_t elem);

#endif
