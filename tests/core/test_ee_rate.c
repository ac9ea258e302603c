/* Tests of core/cycle/ee_rate.c: the end-effector sensor's velocity from its pose samples,
 * the least-squares line of the last n samples (ee_rate.h). The slope is the velocity at the
 * samples' mean instant for a motion of constant acceleration, whatever the stamps; its noise
 * is the documented sigma sqrt(12 / (n (n^2 - 1))) / T; repeated and older samples are
 * ignored, a dropout restarts the window, and nothing allocates. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cycle/ee_rate.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

typedef lindy_real_t real;

static lindy_ee_rate_t g_r;

/* A motion of constant acceleration: x(t) = x0 + v0 t + a t^2 / 2 per axis, t in s. */
static const double k_x0[4] = { 0.01, -0.02, -0.85, 0.1 }, k_v0[4] = { 1.2, -0.7, 0.4, 3.0 },
                    k_a[4] = { 30.0, -15.0, 8.0, 90.0 };

static void pose_at(double t, real x[4])
{
    for (int i = 0; i < 4; i++) x[i] = (real)(k_x0[i] + k_v0[i] * t + 0.5 * k_a[i] * t * t);
}

static int push(int64_t t_us, const real x[4])
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_ee_rate_push(&g_r, t_us, x));
    return rc;
}

/* Evenly spaced stamps: the slope is the velocity at the stamps' mean, so the filter's delay
 * behind its newest sample is (n - 1) T / 2; jittered ones: the same plus the stamps' skewness
 * term (ee_rate.h). */
static void test_slope_at_the_mean_instant(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 5);
    double worst = 0;
    for (int n = 2; n <= LINDY_EE_RATE_MAX; n++) {
        for (int jitter = 0; jitter < 2; jitter++) {
            assert_int_equal(lindy_ee_rate_init(&g_r, n, 100000), LINDY_OK);
            int64_t t = 1000000, ts[LINDY_EE_RATE_MAX + 5];
            for (int k = 0; k < n + 5; k++) {
                real x[4];
                t += 2000 + (jitter ? (int64_t)test_rng_uniform(&rng, -300, 300) : 0);
                ts[k] = t;
                pose_at(1e-6 * (double)t, x);
                assert_int_equal(push(t, x), 1);
            }
            /* for uneven stamps the line's slope is off the velocity at the mean by the stamps'
             * skewness: (a / 2) sum (t - mean)^3 / sum (t - mean)^2 */
            double mean = 0, s2 = 0, s3 = 0;
            for (int k = 5; k < n + 5; k++) mean += 1e-6 * (double)ts[k] / n;
            for (int k = 5; k < n + 5; k++) {
                const double d = 1e-6 * (double)ts[k] - mean;
                s2 += d * d;
                s3 += d * d * d;
            }
            real v[4];
            int64_t tc;
            LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_ee_rate_get(&g_r, v, &tc), LINDY_OK));
            assert_true(llabs(tc - llround(1e6 * mean)) <= 1);
            if (!jitter) assert_true(llabs(t - tc - (int64_t)(n - 1) * 1000) <= 1);
            for (int i = 0; i < 4; i++) {
                const double want = k_v0[i] + k_a[i] * mean + 0.5 * k_a[i] * s3 / s2;
                worst = fmax(worst, fabs((double)v[i] - want) / fabs(want));
            }
        }
    }
    print_message("velocity at the window's mean instant, n = 2 .. %d, even and jittered stamps: worst relative %.2e\n",
                  LINDY_EE_RATE_MAX, worst);
    assert_true(worst < (sizeof(real) == 4 ? 2e-3 : 1e-9));
}

/* Noise: the slope's standard deviation for independent uniform pose noise of half-width a
 * at 500 Hz is (a / sqrt 3) sqrt(12 / (n (n^2 - 1))) / T; measured over 20,000 windows within
 * 5 %, so a filter twice as noisy (or half) fails. */
static void test_noise_as_documented(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 6);
    const double a = 1e-4, T = 0.002;
    const int ns[3] = { 4, 6, 8 };
    for (int c = 0; c < 3; c++) {
        const int n = ns[c];
        assert_int_equal(lindy_ee_rate_init(&g_r, n, 100000), LINDY_OK);
        double s2 = 0;
        int m = 0;
        int64_t t = 0;
        for (int k = 0; k < 20000 + n; k++) {
            real x[4] = { 0, 0, 0, 0 };
            t += 2000;
            x[0] = (real)(0.3 + test_rng_uniform(&rng, -a, a));
            assert_int_equal(push(t, x), 1);
            real v[4];
            int64_t tc;
            if (k >= n && lindy_ee_rate_get(&g_r, v, &tc) == LINDY_OK) {
                s2 += (double)v[0] * (double)v[0];
                m++;
            }
        }
        const double got = sqrt(s2 / m), want = a / sqrt(3.0) * sqrt(12.0 / (n * (n * n - 1.0))) / T;
        print_message("n = %d: velocity noise %.2f mm/s, documented %.2f mm/s\n", n, 1e3 * got, 1e3 * want);
        assert_true(fabs(got / want - 1) < 0.05);
    }
}

/* A repeated or older sample is ignored (the rig's message held over a missed period), a
 * sample after a dropout longer than max_gap_us restarts the window, a NaN is refused and
 * not taken, one sample gives no velocity, and the arguments are checked. */
static void test_samples_and_arguments(void **state)
{
    (void)state;
    real x[4], v[4];
    int64_t tc, tl;
    assert_int_equal(lindy_ee_rate_init(&g_r, 4, 5000), LINDY_OK);
    pose_at(0.002, x);
    assert_int_equal(push(2000, x), 1);
    assert_int_equal(lindy_ee_rate_get(&g_r, v, &tc), LINDY_ERR_ARG);
    assert_int_equal(push(2000, x), 0);
    assert_int_equal(push(1000, x), 0);
    pose_at(0.004, x);
    assert_int_equal(push(4000, x), 1);
    assert_int_equal(g_r.count, 2);
    assert_int_equal(lindy_ee_rate_get(&g_r, v, &tc), LINDY_OK);
    assert_int_equal(tc, 3000);
    x[2] = (real)NAN;
    assert_int_equal(push(6000, x), LINDY_ERR_NONFINITE);
    assert_int_equal(g_r.count, 2);
    pose_at(0.0101, x);
    assert_int_equal(push(10100, x), 1); /* 6.1 ms after the last: a new window */
    assert_int_equal(g_r.count, 1);
    assert_int_equal(lindy_ee_rate_last(&g_r, &tl, v), LINDY_OK);
    assert_int_equal(tl, 10100);
    assert_memory_equal(v, x, sizeof x);
    assert_int_equal(lindy_ee_rate_get(&g_r, v, &tc), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_init(&g_r, 1, 5000), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_init(&g_r, LINDY_EE_RATE_MAX + 1, 5000), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_init(&g_r, 4, 0), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_init(NULL, 4, 5000), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_push(NULL, 0, x), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_get(&g_r, NULL, &tc), LINDY_ERR_ARG);
    assert_int_equal(lindy_ee_rate_last(&g_r, NULL, v), LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slope_at_the_mean_instant),
        cmocka_unit_test(test_noise_as_documented),
        cmocka_unit_test(test_samples_and_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
