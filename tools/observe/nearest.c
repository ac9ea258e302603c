/* Exact nearest neighbours through a k-d tree; see nearest.h. */
#include "nearest.h"

#include <math.h>
#include <stdlib.h>

/* A split plane is crossed only when the query is within the best distance of it. The factor
 * keeps a point that rounding puts a few ulps nearer than the plane (dist() of a point can come
 * out an ulp below its distance along one axis) from being pruned. */
#define PRUNE_SLACK (1.0 + 1e-12)

double lindy_nearest_dist(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

static const double *pt(const lindy_nearest_t *t, int i) { return t->pts + (long)i * t->stride; }

/* Order on one axis, the index breaking ties, so that the tree does not depend on the sort. */
static int before(const lindy_nearest_t *t, int a, int b, int ax)
{
    const double x = pt(t, a)[ax], y = pt(t, b)[ax];
    return x < y || (x == y && a < b);
}

static void swap(int *v, int i, int j)
{
    const int s = v[i];
    v[i] = v[j];
    v[j] = s;
}

/* Puts into v[k] the element that would be there if v[lo..hi) were sorted, the smaller ones
 * before it and the larger after (quickselect, the middle element as the pivot). */
static void select_kth(const lindy_nearest_t *t, int *v, int lo, int hi, int k, int ax)
{
    while (hi - lo > 1) {
        swap(v, (lo + hi) / 2, hi - 1);
        const int pivot = v[hi - 1];
        int s = lo;
        for (int i = lo; i < hi - 1; i++)
            if (before(t, v[i], pivot, ax)) swap(v, i, s++);
        swap(v, s, hi - 1);
        if (s == k) return;
        if (k < s) hi = s;
        else lo = s + 1;
    }
}

/* The axis along which the range spreads most. */
static int widest(const lindy_nearest_t *t, int lo, int hi)
{
    double mn[3] = { INFINITY, INFINITY, INFINITY }, mx[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (int i = lo; i < hi; i++) {
        const double *p = pt(t, t->idx[i]);
        for (int a = 0; a < 3; a++) {
            if (p[a] < mn[a]) mn[a] = p[a];
            if (p[a] > mx[a]) mx[a] = p[a];
        }
    }
    int ax = 0;
    for (int a = 1; a < 3; a++)
        if (mx[a] - mn[a] > mx[ax] - mn[ax]) ax = a;
    return ax;
}

static void build(lindy_nearest_t *t, int lo, int hi)
{
    while (hi - lo > 1) {
        const int m = (lo + hi) / 2, ax = widest(t, lo, hi);
        select_kth(t, t->idx, lo, hi, m, ax);
        t->axis[m] = (unsigned char)ax;
        build(t, lo, m);
        lo = m + 1;
    }
    if (hi - lo == 1) t->axis[lo] = 0;
}

int lindy_nearest_build(lindy_nearest_t *t, const double *pts, int stride, int n)
{
    t->pts = pts;
    t->stride = stride;
    t->n = 0;
    t->idx = n > 0 ? malloc((size_t)n * sizeof *t->idx) : NULL;
    t->axis = n > 0 ? malloc((size_t)n) : NULL;
    if (!t->idx || !t->axis || stride < 3) {
        lindy_nearest_free(t);
        return -1;
    }
    for (int i = 0; i < n; i++) t->idx[i] = i;
    t->n = n;
    build(t, 0, n);
    return 0;
}

typedef struct {
    const double *q;
    int best;
    double d;
} query_t;

static void visit(const lindy_nearest_t *t, query_t *s, int lo, int hi)
{
    while (lo < hi) {
        const int m = (lo + hi) / 2, i = t->idx[m], ax = t->axis[m];
        const double *p = pt(t, i);
        const double d = lindy_nearest_dist(s->q, p);
        if (d < s->d || (d == s->d && i < s->best)) {
            s->d = d;
            s->best = i;
        }
        const double diff = s->q[ax] - p[ax];
        /* the near side first, then the far one only if the plane is within reach */
        if (diff <= 0) {
            visit(t, s, lo, m);
            if (fabs(diff) > s->d * PRUNE_SLACK) return;
            lo = m + 1;
        } else {
            visit(t, s, m + 1, hi);
            if (fabs(diff) > s->d * PRUNE_SLACK) return;
            hi = m;
        }
    }
}

int lindy_nearest_query(const lindy_nearest_t *t, const double q[3], double *d)
{
    query_t s = { q, -1, INFINITY };
    if (t->n > 0) visit(t, &s, 0, t->n);
    if (d) *d = s.d;
    return s.best;
}

void lindy_nearest_free(lindy_nearest_t *t)
{
    free(t->idx);
    free(t->axis);
    t->idx = NULL;
    t->axis = NULL;
    t->n = 0;
}
