/* Tests of the plant's end-effector sensor (sim/ee_sensor.h), the sample the rig's signals
 * (rig_io_t) carry:
 *   - latency: the sample delivered at a period is the newest at least the latency old, its
 *     stamp its own instant (the age is the latency rounded up to whole periods), none before
 *     the first is that old;
 *   - noise: uniform within its half-widths, of standard deviation a / sqrt 3, independent of
 *     the latency (a sample's draw is its own), reproduced by the seed and changed by another;
 *   - the configuration's bounds, periods out of order refused.
 * It measures the pose only: the sample has no velocity to test. */
#define _DEFAULT_SOURCE
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "ee_sensor.h"
#include "kin/pose_se3.h"
#include "wire_pose.h"

#define T_US 2000

static const double k_home[4] = { 0.0, 0.0, -0.85, 0.0 };

/* The true pose of period k: a slow ramp, so that a sample's period shows in its pose. */
static void truth(int64_t k, double p[4])
{
    for (int i = 0; i < 4; i++) p[i] = k_home[i] + 1e-3 * (double)k * (i + 1);
}

/* A sample's pose as X4: a four-axis sample carries r_x = r_y = 0 exactly. */
static void x4(const lindy_ee_sample_t *e, double out[4]) { assert_int_equal(lindy_wire_to_x4(e->pose, out), 0); }

static void test_latency(void **state)
{
    (void)state;
    const double lat_s[5] = { 0.0, 0.001, 0.004, 0.005, 0.02 };
    const int64_t age_us[5] = { 0, 2000, 4000, 6000, 20000 };
    for (int c = 0; c < 5; c++) {
        lindy_ee_sensor_t s;
        assert_int_equal(lindy_ee_sensor_init(&s, 0, 0, lat_s[c], 1), 0);
        int first = -1;
        for (int64_t k = 0; k < 40; k++) {
            double p[4];
            truth(k, p);
            lindy_ee_sample_t e;
            const int got = lindy_ee_sensor_step(&s, k, k * T_US, p, &e);
            assert_true(got == 0 || got == 1);
            if (!got) {
                assert_int_equal(first, -1);
                continue;
            }
            if (first < 0) first = (int)k;
            assert_int_equal(k * T_US - e.t_us, age_us[c]);
            assert_int_equal(e.seq * T_US, e.t_us);
            double want[4];
            truth(e.seq, want);
            double got_x[4];
            x4(&e, got_x);
            for (int i = 0; i < 4; i++) assert_true(got_x[i] == want[i]); /* no noise: the pose of its instant */
        }
        assert_int_equal(first, age_us[c] / T_US);
    }
}

static void test_noise(void **state)
{
    (void)state;
    const double a_m = 1e-4, a_deg = 0.01, a_rad = a_deg * M_PI / 180.0;
    const int n = 20000;
    lindy_ee_sensor_t s0, s4, s9;
    assert_int_equal(lindy_ee_sensor_init(&s0, a_m, a_deg, 0.0, 7), 0);
    assert_int_equal(lindy_ee_sensor_init(&s4, a_m, a_deg, 0.004, 7), 0);
    assert_int_equal(lindy_ee_sensor_init(&s9, a_m, a_deg, 0.0, 8), 0);
    /* the noise of sample j at latency 0 and 4 ms: the same draw, delivered two periods apart */
    static double n0[20000][4];
    double s2[4] = { 0, 0, 0, 0 }, mx[4] = { 0, 0, 0, 0 };
    int same_seed_other = 0;
    for (int64_t k = 0; k < n; k++) {
        double p[4];
        truth(k, p);
        lindy_ee_sample_t e0, e4, e9;
        assert_int_equal(lindy_ee_sensor_step(&s0, k, k * T_US, p, &e0), 1);
        const int got4 = lindy_ee_sensor_step(&s4, k, k * T_US, p, &e4);
        assert_int_equal(lindy_ee_sensor_step(&s9, k, k * T_US, p, &e9), 1);
        double x0[4], x4s[4], x9[4];
        x4(&e0, x0);
        x4(&e9, x9);
        if (got4) x4(&e4, x4s);
        for (int i = 0; i < 4; i++) {
            n0[k][i] = x0[i] - p[i];
            s2[i] += n0[k][i] * n0[k][i];
            mx[i] = fmax(mx[i], fabs(n0[k][i]));
            same_seed_other += x9[i] == x0[i];
        }
        if (got4)
            for (int i = 0; i < 4; i++) {
                double pj[4];
                truth(e4.seq, pj);
                assert_true(fabs((x4s[i] - pj[i]) - n0[e4.seq][i]) < 1e-15);
            }
    }
    for (int i = 0; i < 4; i++) {
        const double a = i < 3 ? a_m : a_rad, sd = sqrt(s2[i] / n);
        assert_true(mx[i] <= a);
        assert_true(mx[i] > 0.99 * a);
        assert_true(fabs(sd / (a / sqrt(3.0)) - 1) < 0.03);
    }
    print_message("end-effector noise: std %.1f um (uniform +-100 um: %.1f), max %.1f um; theta std %.5f deg\n",
                  1e6 * sqrt(s2[0] / n), 1e6 * a_m / sqrt(3.0), 1e6 * mx[0], sqrt(s2[3] / n) * 180 / M_PI);
    assert_int_equal(same_seed_other, 0);
    /* the same seed again: the same samples */
    assert_int_equal(lindy_ee_sensor_init(&s0, a_m, a_deg, 0.0, 7), 0);
    for (int64_t k = 0; k < 10; k++) {
        double p[4];
        truth(k, p);
        lindy_ee_sample_t e;
        assert_int_equal(lindy_ee_sensor_step(&s0, k, k * T_US, p, &e), 1);
        double xe[4];
        x4(&e, xe);
        for (int i = 0; i < 4; i++) assert_true(xe[i] - p[i] == n0[k][i]);
    }
}

/* [E, R]: without noise the sample's r is log R, with it the turn from the true R is within the
 * half-width on each axis and spread as a uniform draw. */
static void test_se3(void **state)
{
    (void)state;
    const double a_m = 1e-4, a_deg = 0.01, a_rad = a_deg * M_PI / 180.0;
    lindy_ee_sensor_t clean, noisy;
    assert_int_equal(lindy_ee_sensor_init(&clean, 0, 0, 0.0, 3), 0);
    assert_int_equal(lindy_ee_sensor_init(&noisy, a_m, a_deg, 0.0, 3), 0);
    const int n = 5000;
    double s2 = 0, mx = 0, worst_clean = 0;
    for (int64_t k = 0; k < n; k++) {
        const lindy_real_t phi[3] = { 0.1 + 1e-4 * k, -0.2, 0.3 - 5e-5 * k };
        lindy_real_t R[9];
        lindy_se3_rot_exp(phi, R);
        double rd[9], e[3] = { 0.01, -0.02, -0.9 };
        for (int j = 0; j < 9; j++) rd[j] = (double)R[j];
        lindy_ee_sample_t c, m;
        assert_int_equal(lindy_ee_sensor_step_se3(&clean, k, k * T_US, e, rd, &c), 1);
        assert_int_equal(lindy_ee_sensor_step_se3(&noisy, k, k * T_US, e, rd, &m), 1);
        for (int j = 0; j < 3; j++) worst_clean = fmax(worst_clean, fabs(c.pose[3 + j] - (double)phi[j]));
        for (int j = 0; j < 3; j++) assert_true(c.pose[j] == e[j]);
        lindy_real_t rm[3] = { (lindy_real_t)m.pose[3], (lindy_real_t)m.pose[4], (lindy_real_t)m.pose[5] }, Rm[9];
        lindy_se3_rot_exp(rm, Rm);
        const double d = (double)lindy_se3_rot_dist(Rm, R);
        s2 += d * d;
        mx = fmax(mx, d);
    }
    /* the turn's angle |n|: at most a sqrt 3, rms a (three uniform components of variance a^2 / 3) */
    const double rms = sqrt(s2 / n);
    print_message("end-effector SE(3): clean |r - log R| max %.2e rad; noise turn rms %.5f deg (uniform +-%.2f deg "
                  "per axis: %.5f), max %.5f deg\n",
                  worst_clean, rms * 180 / M_PI, a_deg, a_deg, mx * 180 / M_PI);
    assert_true(worst_clean < 1e-12);
    assert_true(mx <= sqrt(3.0) * a_rad * (1 + 1e-9));
    assert_true(fabs(rms / a_rad - 1) < 0.05);
    double e[3] = { 0, 0, 0 }, rd[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    lindy_ee_sample_t c;
    assert_int_equal(lindy_ee_sensor_step_se3(&clean, n - 1, (n - 1) * T_US, e, rd, &c), -1); /* not after the last */
    assert_int_equal(lindy_ee_sensor_step_se3(&clean, n, n * T_US, e, NULL, &c), -1);
}

static void test_bad_configuration(void **state)
{
    (void)state;
    lindy_ee_sensor_t s;
    assert_int_equal(lindy_ee_sensor_init(&s, 1e-4, 0.01, -1e-3, 1), -1);
    assert_int_equal(lindy_ee_sensor_init(&s, 1e-4, 0.01, LINDY_EE_SENSOR_LATENCY_MAX_S * 1.01, 1), -1);
    assert_int_equal(lindy_ee_sensor_init(&s, -1e-4, 0.01, 0.004, 1), -1);
    assert_int_equal(lindy_ee_sensor_init(&s, 1e-4, NAN, 0.004, 1), -1);
    assert_int_equal(lindy_ee_sensor_init(NULL, 1e-4, 0.01, 0.004, 1), -1);
    assert_int_equal(lindy_ee_sensor_init(&s, 1e-4, 0.01, 0.004, 1), 0);
    double p[4];
    truth(3, p);
    lindy_ee_sample_t e;
    assert_int_equal(lindy_ee_sensor_step(&s, 3, 3 * T_US, p, &e), 0);
    assert_int_equal(lindy_ee_sensor_step(&s, 3, 3 * T_US, p, &e), -1); /* the same period again */
    assert_int_equal(lindy_ee_sensor_step(&s, 2, 4 * T_US, p, &e), -1);
    assert_int_equal(lindy_ee_sensor_step(&s, 4, 4 * T_US, NULL, &e), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_latency),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_se3),
        cmocka_unit_test(test_bad_configuration),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
