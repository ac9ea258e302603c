/* Growable arrays; see run_grow.h. */
#include "run_grow.h"

#include <stdlib.h>

int lindy_run_grow(void **p, long *cap, long need, size_t elem)
{
    if (need <= *cap) return 0;
    long nc = *cap ? *cap * 2 : 4096;
    while (nc < need) nc *= 2;
    void *q = realloc(*p, (size_t)nc * elem);
    if (!q) return -1;
    *p = q;
    *cap = nc;
    return 0;
}
