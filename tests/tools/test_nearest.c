/* tools/observe/nearest.h against the full scan it replaces: the same index and distance for
 * every query (ties to the earliest), on random clouds, on a repeated path with repeated
 * points, and on degenerate sets; and lindy_observe_metrics()'s Hausdorff figures (3.56-3.57)
 * equal to the full scan's to the bit. */
#define _GNU_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "../../tools/observe/nearest.h"
#include "../../tools/observe/observe_metrics.h"

static uint64_t g_rng = 0x2545F4914F6CDD1DULL;
static double uniform(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (double)(g_rng >> 11) / 9007199254740992.0;
}

static int scan(const double *p, int n, const double q[3], double *d)
{
    int best = -1;
    double bd = INFINITY;
    for (int j = 0; j < n; j++) {
        const double e = lindy_nearest_dist(q, p + 3 * j);
        if (e < bd) {
            bd = e;
            best = j;
        }
    }
    *d = bd;
    return best;
}

static void check_all(const double *p, int n, const double *qs, int nq)
{
    lindy_nearest_t t;
    assert_int_equal(lindy_nearest_build(&t, p, 3, n), 0);
    for (int i = 0; i < nq; i++) {
        double d1, d2;
        const int a = lindy_nearest_query(&t, qs + 3 * i, &d1), b = scan(p, n, qs + 3 * i, &d2);
        if (a != b || d1 != d2) fail_msg("query %d: tree %d (%.17g), scan %d (%.17g)", i, a, d1, b, d2);
    }
    lindy_nearest_free(&t);
}

static void test_random_cloud(void **state)
{
    (void)state;
    enum { N = 3000, Q = 2000 };
    static double p[3 * N], q[3 * Q];
    for (int i = 0; i < 3 * N; i++) p[i] = uniform() - 0.5;
    for (int i = 0; i < 3 * Q; i++) q[i] = 1.2 * (uniform() - 0.5);
    check_all(p, N, q, Q);
    check_all(p, 1, q, Q);
    check_all(p, 2, q, Q);
}

/* The robot's case: a circle flown many times, samples on a grid of the phase (so many points
 * coincide exactly), queried at the points themselves and beside them. */
static void test_repeated_path(void **state)
{
    (void)state;
    enum { PASS = 40, PER = 100, N = PASS * PER };
    static double p[3 * N], q[3 * N];
    for (int k = 0; k < PASS; k++)
        for (int i = 0; i < PER; i++) {
            const double a = 2 * M_PI * (double)((i * 7 + k) % PER) / PER;
            p[3 * (k * PER + i)] = 0.1 * cos(a);
            p[3 * (k * PER + i) + 1] = 0.1 * sin(a);
            p[3 * (k * PER + i) + 2] = k % 3 ? 0.0 : 1e-4 * (double)(k % 5);
        }
    for (int i = 0; i < 3 * N; i++) q[i] = p[i] + (i % 2 ? 2e-5 * (uniform() - 0.5) : 0.0);
    check_all(p, N, q, N);
    check_all(p, N, p, N);
}

static void test_degenerate(void **state)
{
    (void)state;
    enum { N = 500 };
    static double p[3 * N], q[3 * 50];
    for (int i = 0; i < N; i++) p[3 * i] = p[3 * i + 1] = p[3 * i + 2] = 0.25; /* one point, 500 times */
    for (int i = 0; i < 3 * 50; i++) q[i] = uniform();
    check_all(p, N, q, 50);
    for (int i = 0; i < N; i++) {
        p[3 * i] = (double)(i % 10) * 1e-3; /* a line of repeated points */
        p[3 * i + 1] = p[3 * i + 2] = 0;
    }
    check_all(p, N, q, 50);
    lindy_nearest_t t;
    assert_int_equal(lindy_nearest_build(&t, p, 2, N), -1); /* a stride below 3 is refused */
    assert_int_equal(lindy_nearest_build(&t, p, 3, 0), -1);
}

/* The Hausdorff figures of the metrics, to the bit, against the full scan written out here. */
static void test_metrics_hausdorff(void **state)
{
    (void)state;
    enum { N = 1500 };
    static lindy_observe_sample_t s[N];
    memset(s, 0, sizeof s);
    for (int i = 0; i < N; i++) {
        const double a = 6 * M_PI * i / N;
        s[i].t_s = 0.002 * i;
        s[i].tru[0] = 0.1 * cos(a), s[i].tru[1] = 0.1 * sin(a), s[i].tru[2] = 0.02 * sin(3 * a), s[i].tru[3] = 0.1 * a;
        for (int k = 0; k < 4; k++) s[i].est[k] = s[i].tru[k] + 1e-4 * (uniform() - 0.5);
    }
    const int i0 = 100;
    double h[2] = { 0, 0 }, th[2] = { 0, 0 };
    for (int dir = 0; dir < 2; dir++)
        for (int i = i0; i < N; i++) {
            const double *a = dir ? s[i].tru : s[i].est;
            double best = INFINITY;
            int bj = i;
            for (int j = i0; j < N; j++) {
                const double d = lindy_nearest_dist(a, dir ? s[j].est : s[j].tru);
                if (d < best) { best = d; bj = j; }
            }
            if (best > h[dir]) h[dir] = best;
            const double dt = fabs((dir ? s[i].tru[3] : s[i].est[3]) - (dir ? s[bj].est[3] : s[bj].tru[3]));
            if (dt > th[dir]) th[dir] = dt;
        }
    lindy_observe_metrics_t m;
    lindy_observe_metrics(s, N, s[i0].t_s, &m);
    assert_int_equal(m.n, N - i0);
    assert_true(m.pos_hausdorff_m == fmax(h[0], h[1]));
    assert_true(m.rot_hausdorff_rad == fmax(th[0], th[1]));
    assert_true(m.pos_hausdorff_m > 0 && m.pos_hausdorff_m < 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_cloud),
        cmocka_unit_test(test_repeated_path),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_metrics_hausdorff),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
