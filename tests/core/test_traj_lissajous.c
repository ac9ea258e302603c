/* Tests of core/traj/lissajous: the Lissajous test motion.
 *
 * The pose is held against the curve of lissajous.h with the phase law of
 * its ramps, written again here; the limits are checked every 0.1 ms over
 * the whole motion for configurations where the speed, the acceleration or
 * the tool rotation binds; the rate is compared with the largest steady rate
 * found independently on a grid 100 times finer than the planner's;
 * derivatives by central differences away from the four instants where the
 * ramps start and end; rest at the centre and continuity at both ends; the
 * repeat, the reduced ratio and the rejected inputs.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "traj/lissajous.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define TEST_PI 3.14159265358979323846
#define H 1e-4       /* sampling step, s */
#define LIM_TOL 1e-9 /* relative allowance on every limit */
#define FD_TOL 1e-5  /* central differences, relative to the limit of the component */

typedef lindy_real_t real;

static lindy_traj_lissajous_t g_l, g_l2;

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) fail_msg("got %.15g, want %.15g (tol %.3g)", got, want, tol);
}

static lindy_traj_lissajous_cfg_t base_cfg(void)
{
    return (lindy_traj_lissajous_cfg_t){ .size_m = (real)0.2, .freq_ratio = { 1, 2 }, .peak_speed_mps = 2,
                                         .peak_accel_mps2 = (real)39.24, .theta_speed_radps = 10,
                                         .theta_accel_radps2 = 200, .repeat = 1 };
}

static void make(lindy_traj_lissajous_t *l, const lindy_traj_lissajous_cfg_t *c)
{
    int rc;
    const char *why = NULL;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_init(l, c, &why));
    if (rc != LINDY_OK) fail_msg("init failed: %s", why ? why : "(none)");
    assert_string_equal(why, "ok");
}

static void at(const lindy_traj_lissajous_t *l, double t, double x[4], double v[4], double a[4])
{
    real xr[4], vr[4], ar[4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_eval(xr, vr, ar, l, (real)t));
    assert_int_equal(rc, LINDY_OK);
    for (int k = 0; k < 4; k++) {
        x[k] = (double)xr[k];
        v[k] = (double)vr[k];
        a[k] = (double)ar[k];
    }
}

static double duration(const lindy_traj_lissajous_t *l)
{
    double d;
    LINDY_ASSERT_NO_ALLOC(d = (double)lindy_traj_lissajous_duration(l));
    return d;
}

/** Phase at t by the law of lissajous.h: ramp-up, whole periods at w, ramp-down to k pi. */
static double phase_law(const lindy_traj_lissajous_t *l, double t)
{
    double w = l->w_radps, T = l->t_ramp_s, te = l->t_end_s, k = l->ramp_quarters;
    if (t <= 0) return 0;
    if (t >= te) return k * TEST_PI;
    if (t < T) return w / 2 * (t - T / TEST_PI * sin(TEST_PI * t / T));
    if (t > te - T) {
        double s = te - t;
        return k * TEST_PI - w / 2 * (s - T / TEST_PI * sin(TEST_PI * s / T));
    }
    return k * TEST_PI / 2 + w * (t - T);
}

/** The curve at phase phi: c + R_x(rot) [A sin(a phi), A sin(b phi), 0], theta_amp sin(phi). */
static void curve_at(const lindy_traj_lissajous_cfg_t *c, int a, int b, double phi, double x[4])
{
    double rot = (double)c->rotate_x_deg * TEST_PI / 180, A = (double)c->size_m / 2;
    double u = A * sin(a * phi), v = A * sin(b * phi);
    x[0] = (double)c->offset_m[0] + u;
    x[1] = (double)c->offset_m[1] + cos(rot) * v;
    x[2] = (double)c->offset_m[2] + sin(rot) * v;
    x[3] = (double)c->theta_amp_rad * sin(phi);
}

/** Largest steady rate, found on a grid of n phases (no allowance: a tight estimate). */
static double steady_rate(const lindy_traj_lissajous_cfg_t *c, int a, int b, int n)
{
    double A = (double)c->size_m / 2, g1 = 0, g2 = 0;
    for (int i = 0; i < n; i++) {
        double p = 2 * TEST_PI * i / n;
        g1 = fmax(g1, hypot(A * a * cos(a * p), A * b * cos(b * p)));
        g2 = fmax(g2, hypot(A * a * a * sin(a * p), A * b * b * sin(b * p)));
    }
    double w = fmin((double)c->peak_speed_mps / g1, sqrt((double)c->peak_accel_mps2 / g2));
    double amp = fabs((double)c->theta_amp_rad);
    if (amp > 0) w = fmin(w, fmin((double)c->theta_speed_radps / amp, sqrt((double)c->theta_accel_radps2 / amp)));
    return w;
}

//---------------------------------- shape ---------------------------------------

static void test_curve_and_phase_law(void **state)
{
    (void)state;
    lindy_traj_lissajous_cfg_t c = base_cfg();
    c.freq_ratio[0] = 3;
    c.freq_ratio[1] = 2;
    c.rotate_x_deg = 25;
    c.offset_m[0] = (real)0.01;
    c.offset_m[1] = (real)0.02;
    c.offset_m[2] = (real)-0.03;
    c.theta_amp_rad = (real)0.3;
    c.repeat = 2;
    make(&g_l, &c);
    double w = g_l.w_radps, T = g_l.t_ramp_s;
    assert_int_equal(g_l.a, 3);
    assert_int_equal(g_l.b, 2);
    assert_close(T, g_l.ramp_quarters * TEST_PI / w, 1e-14);
    assert_close(g_l.t_period_s, 2 * TEST_PI / w, 1e-14);
    assert_close(duration(&g_l), 2 * T + 2 * g_l.t_period_s, 1e-13);
    double te = duration(&g_l), x[4], v[4], a[4], want[4];
    for (int i = -10; i <= 10010; i++) {
        double t = te * i / 10000;
        at(&g_l, t, x, v, a);
        curve_at(&c, 3, 2, phase_law(&g_l, t), want);
        if (test_maxabs_diff(x, want, 4) > 1e-12)
            fail_msg("t=%g: pose off the curve by %g", t, test_maxabs_diff(x, want, 4));
    }
}

static void test_rest_at_centre(void **state)
{
    (void)state;
    lindy_traj_lissajous_cfg_t c = base_cfg();
    c.offset_m[2] = (real)0.05;
    c.rotate_x_deg = 60;
    c.theta_amp_rad = (real)-0.4;
    make(&g_l, &c);
    double te = duration(&g_l), x[4], v[4], a[4];
    const double centre[4] = { 0, 0, 0.05, 0 };
    const double ts[5] = { -1, 0, te, te + 1, (double)INFINITY };
    for (int i = 0; i < 5; i++) {
        at(&g_l, ts[i], x, v, a);
        assert_true(test_maxabs_diff(x, centre, 4) == 0);
        assert_true(test_norm(v, 4) == 0 && test_norm(a, 4) == 0);
    }
    /* continuous at both ends: the first and last steps move the velocity by at
     * most peak_accel h and the acceleration by a small amount */
    const double near[2] = { H, te - H };
    for (int i = 0; i < 2; i++) {
        at(&g_l, near[i], x, v, a);
        assert_true(test_norm(v, 3) <= 39.24 * H);
        assert_true(test_norm(a, 3) <= 0.01 * 39.24);
        assert_true(test_maxabs_diff(x, centre, 3) <= 2.0 * H);
    }
}

//---------------------------------- limits and rate -----------------------------

/* Samples every 0.1 ms: limits, differences away from the ramp ends, continuity. */
static void check_sampled(const lindy_traj_lissajous_t *l, const lindy_traj_lissajous_cfg_t *c, double peak[4],
                          double fd_err[2])
{
    const double lim[4] = { (double)c->peak_speed_mps, (double)c->peak_accel_mps2, (double)c->theta_speed_radps,
                            (double)c->theta_accel_radps2 };
    double te = duration(l), T = l->t_ramp_s, joints[4] = { 0, T, te - T, te };
    double x[4], v[4], a[4], xp[4], vp[4], ap[4], xm[4], vm[4], am[4], pk[4] = { 0, 0, 0, 0 };
    int n = (int)(te / H) + 2;
    fd_err[0] = fd_err[1] = 0;
    for (int i = 0; i <= n; i++) {
        double t = i * H;
        at(l, t, x, v, a);
        at(l, t + H, xp, vp, ap);
        at(l, t - H, xm, vm, am);
        double mag[4] = { test_norm(v, 3), test_norm(a, 3), fabs(v[3]), fabs(a[3]) };
        for (int k = 0; k < 4; k++) {
            pk[k] = fmax(pk[k], mag[k]);
            if (!(mag[k] <= lim[k] * (1 + LIM_TOL)))
                fail_msg("t=%g: limit %d exceeded: %.15g > %g", t, k, mag[k], lim[k]);
        }
        double dv[4];
        for (int k = 0; k < 4; k++) dv[k] = vp[k] - v[k];
        if (test_norm(dv, 3) > lim[1] * H * (1 + LIM_TOL)) fail_msg("t=%g: velocity jumps", t);
        int near = 0;
        for (int k = 0; k < 4; k++) near |= fabs(t - joints[k]) <= 1.01 * H;
        if (near || t <= 0 || t >= te) continue;
        for (int k = 0; k < 4; k++) {
            double sv = k < 3 ? lim[0] : lim[2], sa = k < 3 ? lim[1] : lim[3];
            fd_err[0] = fmax(fd_err[0], fabs((xp[k] - xm[k]) / (2 * H) - v[k]) / sv);
            fd_err[1] = fmax(fd_err[1], fabs((vp[k] - vm[k]) / (2 * H) - a[k]) / sa);
        }
    }
    memcpy(peak, pk, sizeof pk);
    assert_true(fd_err[0] <= FD_TOL && fd_err[1] <= FD_TOL);
}

static void test_limits_and_rate(void **state)
{
    (void)state;
    /* what binds: 0 speed (defaults), 1 acceleration, 2 tool speed, 3 tool acceleration */
    struct { int a, b; double v, amp, tv, ta, rot; int binds; } cases[] = {
        { 1, 2, 2, 0, 10, 200, 0, 0 },    { 1, 2, 100, 0, 10, 200, 0, 1 },   { 1, 2, 100, 1.0, 3, 50, 30, 2 },
        { 1, 2, 100, 1.0, 100, 20, 0, 3 }, { 1, 1, 100, 0, 10, 200, 0, 1 },   { 1, 3, 100, 0.2, 10, 200, 0, 1 },
        { 5, 4, 2, 0, 10, 200, -45, 0 },  { 3, 2, 100, 0, 10, 200, 90, 1 },  { 1, 16, 100, 0, 10, 200, 0, 1 },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        lindy_traj_lissajous_cfg_t c = base_cfg();
        c.freq_ratio[0] = cases[i].a;
        c.freq_ratio[1] = cases[i].b;
        c.peak_speed_mps = (real)cases[i].v;
        c.theta_amp_rad = (real)cases[i].amp;
        c.theta_speed_radps = (real)cases[i].tv;
        c.theta_accel_radps2 = (real)cases[i].ta;
        c.rotate_x_deg = (real)cases[i].rot;
        make(&g_l, &c);
        int fast = cases[i].a > cases[i].b ? cases[i].a : cases[i].b;
        double w_true = steady_rate(&c, cases[i].a, cases[i].b, 512 * 100 * fast), pk[4], fd[2];
        check_sampled(&g_l, &c, pk, fd);
        print_message("lissajous %d:%d: w %.6f (steady max %.6f, k %d), peaks |v| %.9g |a| %.9g theta %.6g %.6g, "
                      "fd rel %.2g %.2g\n",
                      cases[i].a, cases[i].b, (double)g_l.w_radps, w_true, g_l.ramp_quarters, pk[0], pk[1], pk[2],
                      pk[3], fd[0], fd[1]);
        /* never above the steady maximum, and here at the top of the rate grid */
        assert_true(g_l.w_radps <= w_true * (1 + 1e-9));
        assert_true(g_l.w_radps == g_l.w_max_radps);
        assert_true(g_l.w_max_radps >= w_true * (1 - 1e-4));
        /* so the binding limit is reached */
        const double lim[4] = { cases[i].v, 39.24, cases[i].tv, cases[i].ta };
        int k = cases[i].binds;
        if (!(pk[k] >= lim[k] * (1 - 1e-4))) fail_msg("limit %d not reached: %.9g of %g", k, pk[k], lim[k]);
        assert_true(pk[0] <= g_l.speed_bound_mps * (1 + 1e-12));
    }
}

//---------------------------------- repeat and ratio ----------------------------

static void test_repeat_and_ratio(void **state)
{
    (void)state;
    lindy_traj_lissajous_cfg_t c = base_cfg();
    c.theta_amp_rad = (real)0.2;
    make(&g_l, &c);
    double once = duration(&g_l);
    c.repeat = 3;
    make(&g_l2, &c);
    double P = g_l2.t_period_s, T = g_l2.t_ramp_s;
    assert_close(g_l2.w_radps, g_l.w_radps, 0); /* the rate does not depend on repeat */
    assert_close(duration(&g_l2), once + 2 * P, 1e-13);
    double x[4], v[4], a[4], y[4], w[4], b[4];
    for (int i = 0; i <= 1000; i++) {
        double t = T + P * i / 1000;
        at(&g_l2, t, x, v, a);
        at(&g_l2, t + P, y, w, b);
        assert_true(test_maxabs_diff(x, y, 4) <= 1e-12 && test_maxabs_diff(v, w, 4) <= 1e-10);
        at(&g_l2, t + 2 * P, y, w, b);
        assert_true(test_maxabs_diff(x, y, 4) <= 1e-12 && test_maxabs_diff(a, b, 4) <= 1e-8);
    }
    /* the ramp-down of three periods is that of one, two periods later */
    for (int i = 0; i <= 200; i++) {
        double t = once - T + T * i / 200;
        at(&g_l, t, x, v, a);
        at(&g_l2, t + 2 * P, y, w, b);
        assert_true(test_maxabs_diff(x, y, 4) <= 1e-12);
    }

    /* 2:4 is the curve of 1:2, planned and played identically */
    c.repeat = 1;
    make(&g_l, &c);
    c.freq_ratio[0] = 2;
    c.freq_ratio[1] = 4;
    make(&g_l2, &c);
    assert_int_equal(g_l2.a, 1);
    assert_int_equal(g_l2.b, 2);
    for (int i = 0; i <= 1000; i++) {
        double t = duration(&g_l) * i / 1000;
        at(&g_l, t, x, v, a);
        at(&g_l2, t, y, w, b);
        assert_memory_equal(x, y, sizeof x);
        assert_memory_equal(a, b, sizeof a);
    }
}

//---------------------------------- bad inputs ---------------------------------

static void expect_bad(const lindy_traj_lissajous_cfg_t *c, const char *prefix)
{
    int rc;
    const char *why = NULL;
    lindy_traj_lissajous_cfg_t ok = base_cfg();
    make(&g_l2, &ok);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_init(&g_l2, c, &why));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_non_null(why);
    if (strncmp(why, prefix, strlen(prefix)) != 0) fail_msg("reason '%s' does not start with '%s'", why, prefix);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_eval(x, NULL, NULL, &g_l2, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(duration(&g_l2), 0, 0);
}

static void test_bad_inputs(void **state)
{
    (void)state;
    lindy_traj_lissajous_cfg_t ok = base_cfg(), c;
    const real nan = (real)NAN, inf = (real)INFINITY;
#define BAD(stmt, prefix) do { c = ok; stmt; expect_bad(&c, prefix); } while (0)
    BAD(c.size_m = 0, "size_m");
    BAD(c.size_m = -1, "size_m");
    BAD(c.size_m = nan, "size_m");
    BAD(c.rotate_x_deg = inf, "rotate_x_deg");
    BAD(c.offset_m[2] = nan, "offset_m");
    BAD(c.theta_amp_rad = nan, "theta_amp_rad");
    BAD(c.peak_speed_mps = -2, "peak_speed_mps");
    BAD(c.peak_speed_mps = nan, "peak_speed_mps");
    BAD(c.peak_accel_mps2 = 0, "peak_accel_mps2");
    BAD(c.theta_speed_radps = 0, "theta_speed_radps");
    BAD(c.theta_accel_radps2 = inf, "theta_accel_radps2");
    BAD(c.freq_ratio[0] = 0, "freq_ratio");
    BAD(c.freq_ratio[1] = LINDY_TRAJ_LISSAJOUS_MAX_FREQ + 1, "freq_ratio");
    BAD(c.repeat = 0, "repeat");
    BAD(c.repeat = LINDY_TRAJ_LISSAJOUS_MAX_REPEAT + 1, "repeat");
#undef BAD
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_init(NULL, &ok, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_init(&g_l2, NULL, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(duration(NULL), 0, 0);
    make(&g_l, &ok);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_eval(x, NULL, NULL, &g_l, nan));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_eval(NULL, NULL, NULL, &g_l, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_eval(x, NULL, NULL, NULL, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_lissajous_eval(x, NULL, NULL, &g_l, (real)0.3));
    assert_int_equal(rc, LINDY_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_curve_and_phase_law), cmocka_unit_test(test_rest_at_centre),
        cmocka_unit_test(test_limits_and_rate),     cmocka_unit_test(test_repeat_and_ratio),
        cmocka_unit_test(test_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
