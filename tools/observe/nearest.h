/* Exact nearest-neighbour queries on a fixed set of 3-D points, for the
 * Hausdorff distances of observe_metrics.c (thesis 3.56-3.57): a k-d tree
 * built once (O(n log n)), each query O(log n) on paths like the robot's,
 * where the full scan is O(n) per query and O(n^2) per run (4.5 minutes for
 * the 300,000 cycles of the soak).
 *
 * A query answers exactly what the full scan in index order answers: the
 * smallest distance as observe_metrics.c computes it, and on a tie the
 * smallest index. Tools-side code: the tree is allocated.
 */
#ifndef LINDY_TOOLS_OBSERVE_NEAREST_H
#define LINDY_TOOLS_OBSERVE_NEAREST_H

typedef struct {
    const double *pts;  /**< point i at pts + i * stride (x, y, z), not owned */
    int stride;         /**< doubles between consecutive points, >= 3 */
    int n;
    int *idx;           /**< the points' indices in tree order (median of each range at its middle) */
    unsigned char *axis; /**< per tree node: its splitting axis */
} lindy_nearest_t;

/** Builds the tree of n points (n >= 1). 0, or -1 (no memory; t is then empty). */
int lindy_nearest_build(lindy_nearest_t *t, const double *pts, int stride, int n);

/** The index of the point nearest q (ties: the smallest index); *d its distance. */
int lindy_nearest_query(const lindy_nearest_t *t, const double q[3], double *d);

void lindy_nearest_free(lindy_nearest_t *t);

/** The distance both use, sqrt of the sum of the squared differences. */
double lindy_nearest_dist(const double a[3], const double b[3]);

#endif
