/* Small helpers shared by the cmocka tests: seeded random numbers and norms. */
#ifndef LINDY_TEST_UTIL_H
#define LINDY_TEST_UTIL_H

#include <math.h>
#include <stdint.h>

/** Deterministic xorshift64* generator; every test seeds its own. */
typedef struct { uint64_t s; } test_rng_t;

static inline void test_rng_seed(test_rng_t *r, uint64_t seed) { r->s = seed ? seed : 0x9E3779B97F4A7C15ull; }
static inline uint64_t test_rng_u64(test_rng_t *r)
{
    r->s ^= r->s >> 12; r->s ^= r->s << 25; r->s ^= r->s >> 27;
    return r->s * 2685821657736338717ull;
}
/** Uniform in [lo, hi). */
static inline double test_rng_uniform(test_rng_t *r, double lo, double hi)
{
    return lo + (hi - lo) * (double)(test_rng_u64(r) >> 11) * (1.0 / 9007199254740992.0);
}

/** Standard normal, by Box-Muller. */
static inline double test_rng_gauss(test_rng_t *r)
{
    const double u = test_rng_uniform(r, 1e-300, 1.0), v = test_rng_uniform(r, 0.0, 1.0);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/** max_i |a_i - b_i| */
static inline double test_maxabs_diff(const double *a, const double *b, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++) { double d = fabs(a[i] - b[i]); if (d > m) m = d; }
    return m;
}
static inline double test_norm(const double *a, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) s += a[i] * a[i];
    return sqrt(s);
}
/** ||a - b|| / max(||b||, floor) */
static inline double test_rel_err(const double *a, const double *b, int n, double floor)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) { double d = a[i] - b[i]; s += d * d; }
    double nb = test_norm(b, n);
    return sqrt(s) / (nb > floor ? nb : floor);
}

#endif
