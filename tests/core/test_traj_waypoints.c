/* Tests of core/traj/waypoints: the double-S law and jerk-limited 4-D
 * waypoint paths.
 *
 * The law is held against closed forms worked out by hand for each of its
 * three cases, against its own derivatives by central differences, against
 * its limits on random inputs, and for scale invariance (the path plans every
 * segment over s in [0, 1] with scaled limits, which must give the duration
 * of the segment planned over its own length). Paths are sampled every
 * 0.1 ms: limits (speed, acceleration, jerk by differences, for E and theta),
 * derivatives by central differences away from the switching instants, the
 * pose on the straight 4-D line of each segment, rest on every listed point,
 * and the repeat.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "traj/waypoints.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define TEST_PI 3.14159265358979323846
#define H 1e-4            /* sampling step, s */
#define MAX_SW 1024
#define LIM_TOL 1e-9      /* relative allowance on every limit */
#define FD_TOL 1e-5       /* central differences, relative to the limit of the component */

typedef lindy_real_t real;

static lindy_traj_waypoints_t g_w;

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) fail_msg("got %.15g, want %.15g (tol %.3g)", got, want, tol);
}

//---------------------------------- double-S law ---------------------------------

static void make_law(lindy_traj_scurve_t *p, double d, double v, double a, double j)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_scurve_init(p, (real)d, (real)v, (real)a, (real)j));
    assert_int_equal(rc, LINDY_OK);
}

static void law_at(const lindy_traj_scurve_t *p, double t, double o[4])
{
    real r[4];
    LINDY_ASSERT_NO_ALLOC(lindy_traj_scurve_eval(r, p, (real)t));
    for (int k = 0; k < 4; k++) o[k] = (double)r[k];
}

/** The 8 switching instants of a law starting at t0. */
static int law_switches(const lindy_traj_scurve_t *p, double t0, double *ts, int n)
{
    double tj = p->t_jerk_s, ta = p->t_acc_s, te = p->t_end_s;
    double add[8] = { 0, tj, ta - tj, ta, te - ta, te - ta + tj, te - tj, te };
    for (int k = 0; k < 8 && n < MAX_SW; k++) ts[n++] = t0 + add[k];
    return n;
}

static int near_any(const double *ts, int n, double t, double h)
{
    for (int k = 0; k < n; k++) if (fabs(t - ts[k]) <= h) return 1;
    return 0;
}

/** Peaks, end values, differences and continuity of a law, sampled every step. */
static void check_law(const lindy_traj_scurve_t *p, double d, double v, double a, double j, double step, double h)
{
    double T = p->t_end_s, o[4], op[4], om[4], vp = 0, ap = 0, jp = 0, prev[4];
    double ts[8];
    int ns = law_switches(p, 0, ts, 0), n = (int)(T / step) + 1, checked = 0;
    law_at(p, 0, prev);
    for (int i = 0; i <= n; i++) {
        double t = i * step;
        law_at(p, t, o);
        if (fabs(o[1]) > vp) vp = fabs(o[1]);
        if (fabs(o[2]) > ap) ap = fabs(o[2]);
        if (fabs(o[3]) > jp) jp = fabs(o[3]);
        if (fabs(o[2] - prev[2]) > j * step * (1 + LIM_TOL) + 1e-12) fail_msg("s-ddot jumps at t=%g", t);
        if (fabs(o[1] - prev[1]) > a * step * (1 + LIM_TOL) + 1e-12) fail_msg("s-dot jumps at t=%g", t);
        memcpy(prev, o, sizeof o);
        if (t <= 0 || t >= T || near_any(ts, ns, t, 1.01 * h)) continue;
        law_at(p, t + h, op);
        law_at(p, t - h, om);
        for (int k = 0; k < 3; k++) {
            double fd = (op[k] - om[k]) / (2 * h), scale = k == 0 ? v : k == 1 ? a : j;
            if (fabs(fd - o[k + 1]) > FD_TOL * scale)
                fail_msg("derivative %d at t=%g: %.12g vs difference %.12g", k + 1, t, o[k + 1], fd);
        }
        checked++;
    }
    assert_true(checked > n / 2);
    assert_true(vp <= v * (1 + LIM_TOL));
    assert_true(ap <= a * (1 + LIM_TOL));
    assert_true(jp <= j * (1 + LIM_TOL));
    law_at(p, T, o);
    assert_close(o[0], d, 1e-15 * fmax(1, d));
    for (int k = 1; k < 4; k++) assert_close(o[k], 0, 0);
    law_at(p, T / 2, o);
    assert_close(o[0], d / 2, 1e-12 * fmax(1, d)); /* symmetric about the middle */
    law_at(p, -1, o);
    for (int k = 0; k < 4; k++) assert_close(o[k], 0, 0);
    law_at(p, T + 1, o);
    assert_close(o[0], d, 0);
}

/* Hand-worked cases (the closed form of waypoints.c, numbers chosen to come out round):
 * 1a. D=1 V=1 A=2 J=10: A/J = 0.2 <= V/A = 0.5, t_j = 0.2, t_a = 0.7; D >= V t_a: t_flat = 0.3.
 * 1b. D=1 V=0.5 A=2 J=4: V/A = 0.25 < A/J = 0.5, t_j = sqrt(V/J), t_a = 2 t_j, a_p = sqrt(V J) = sqrt 2.
 * 2.  D=0.3 V=1 A=2 J=10: D < 0.7, D >= 2 A t_j^2 = 0.16, t_a = (0.2 + sqrt(0.04 + 0.6)) / 2 = 0.5.
 * 3.  D=0.02 V=1 A=2 J=10: D < 0.16, t_j = cbrt(0.02 / 20) = 0.1, t_a = 0.2. */
static void test_scurve_closed_forms(void **state)
{
    (void)state;
    lindy_traj_scurve_t p;
    make_law(&p, 1, 1, 2, 10);
    assert_close(p.t_jerk_s, 0.2, 1e-15);
    assert_close(p.t_acc_s, 0.7, 1e-15);
    assert_close(p.t_flat_s, 0.3, 1e-14);
    assert_close(p.t_end_s, 1.7, 1e-14);
    assert_close(p.v_peak, 1, 1e-15);
    assert_close(p.a_peak, 2, 1e-15);
    check_law(&p, 1, 1, 2, 10, 1e-4, H);

    make_law(&p, 1, 0.5, 2, 4);
    double tj = sqrt(0.5 / 4);
    assert_close(p.t_jerk_s, tj, 1e-15);
    assert_close(p.t_acc_s, 2 * tj, 1e-15);
    assert_close(p.a_peak, sqrt(2.0), 1e-15);
    assert_close(p.v_peak, 0.5, 1e-15);
    assert_close(p.t_end_s, 2 * (2 * tj) + (1 / 0.5 - 2 * tj), 1e-14);
    check_law(&p, 1, 0.5, 2, 4, 1e-4, H);

    make_law(&p, 0.3, 1, 2, 10);
    assert_close(p.t_jerk_s, 0.2, 1e-15);
    assert_close(p.t_acc_s, 0.5, 1e-15);
    assert_close(p.t_flat_s, 0, 0);
    assert_close(p.t_end_s, 1.0, 1e-15);
    assert_close(p.v_peak, 0.6, 1e-15);
    check_law(&p, 0.3, 1, 2, 10, 1e-4, H);

    make_law(&p, 0.02, 1, 2, 10);
    assert_close(p.t_jerk_s, 0.1, 1e-15);
    assert_close(p.t_acc_s, 0.2, 1e-15);
    assert_close(p.t_end_s, 0.4, 1e-15);
    assert_close(p.a_peak, 1, 1e-14);
    assert_close(p.v_peak, 0.1, 1e-15);
    check_law(&p, 0.02, 1, 2, 10, 1e-4, H);
}

static double log_uniform(test_rng_t *r, double lo, double hi) { return exp(test_rng_uniform(r, log(lo), log(hi))); }

/* Random laws: limits kept, one of them active (the law is as fast as its case
 * allows), and the same durations when all inputs are scaled together. */
static void test_scurve_random(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 7);
    for (int c = 0; c < 60; c++) {
        double d = log_uniform(&r, 1e-4, 2), v = log_uniform(&r, 0.05, 5), a = log_uniform(&r, 0.5, 100);
        double j = log_uniform(&r, 10, 1e4), k = log_uniform(&r, 1e-3, 1e3);
        lindy_traj_scurve_t p, q;
        make_law(&p, d, v, a, j);
        /* a step whose difference error h^2 J / 6 stays well within FD_TOL V */
        double h = fmin(fmin(H, p.t_end_s / 1000), 0.5 * sqrt(6 * FD_TOL * v / j));
        check_law(&p, d, v, a, j, p.t_end_s / 4000, h);
        int v_on = fabs(p.v_peak - v) <= 1e-12 * v && p.t_flat_s >= 0;
        int a_on = fabs(p.a_peak - a) <= 1e-12 * a && p.t_flat_s == 0;
        int j_only = p.t_flat_s == 0 && fabs(p.t_acc_s - 2 * p.t_jerk_s) <= 1e-12 * p.t_acc_s;
        if (!v_on && !a_on && !j_only)
            fail_msg("case %d: no limit is active (v %g/%g a %g/%g)", c, p.v_peak, v, p.a_peak, a);
        make_law(&q, d * k, v * k, a * k, j * k);
        assert_close(q.t_end_s, p.t_end_s, 1e-12 * p.t_end_s);
    }
}

static void test_scurve_zero_and_bad(void **state)
{
    (void)state;
    lindy_traj_scurve_t p, keep;
    double o[4];
    make_law(&p, 0, 1, 1, 1);
    assert_close(p.t_end_s, 0, 0);
    law_at(&p, 0.5, o);
    for (int k = 0; k < 4; k++) assert_close(o[k], 0, 0);
    make_law(&p, 0.1, 1, 1, 1);
    keep = p;
    const real nan = (real)NAN, inf = (real)INFINITY;
    int rc;
    const real bad[][4] = { { nan, 1, 1, 1 }, { 1, inf, 1, 1 }, { 1, 1, nan, 1 }, { 1, 1, 1, inf } };
    for (int i = 0; i < 4; i++) {
        LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_scurve_init(&p, bad[i][0], bad[i][1], bad[i][2], bad[i][3]));
        assert_int_equal(rc, LINDY_ERR_NONFINITE);
    }
    const real neg[][4] = { { -0.1f, 1, 1, 1 }, { 1, 0, 1, 1 }, { 1, 1, -1, 1 }, { 1, 1, 1, 0 } };
    for (int i = 0; i < 4; i++) {
        LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_scurve_init(&p, neg[i][0], neg[i][1], neg[i][2], neg[i][3]));
        assert_int_equal(rc, LINDY_ERR_ARG);
    }
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_scurve_init(NULL, 1, 1, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    /* a duration that overflows */
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_scurve_init(&p, (real)1e300, (real)1e-300, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_memory_equal(&p, &keep, sizeof p);
}

//---------------------------------- paths ---------------------------------------

/* Offsets from c: translation only, a repeated point, theta only, both, and a
 * last point away from the first so that repeat needs a return segment. */
static const double k_pts[6][4] = { { 0, 0, 0, 0 },          { 0.1, 0, 0, 0 },  { 0.1, 0, 0, 0 },
                                    { 0.1, 0, 0, 0.5 },      { 0.1, 0.05, -0.05, 0.2 }, { 0, 0.02, 0, 0.1 } };
#define ROT_DEG 30.0
static const double k_off[3] = { 0.01, -0.02, 0.03 };

static lindy_traj_waypoints_cfg_t path_cfg(int repeat)
{
    lindy_traj_waypoints_cfg_t c;
    memset(&c, 0, sizeof c);
    c.npoint = 6;
    for (int i = 0; i < 6; i++) for (int k = 0; k < 4; k++) c.point[i][k] = (real)k_pts[i][k];
    c.rotate_x_deg = (real)ROT_DEG;
    for (int k = 0; k < 3; k++) c.offset_m[k] = (real)k_off[k];
    c.peak_speed_mps = 2;
    c.peak_accel_mps2 = (real)39.24;
    c.jerk_mps3 = 3924;
    c.theta_speed_radps = 10;
    c.theta_accel_radps2 = 200;
    c.theta_jerk_radps3 = 20000;
    c.repeat = repeat;
    return c;
}

/** Point i as the test places it: c + R_x(30 deg) p, theta unchanged. */
static void placed(double r[4], int i)
{
    double a = ROT_DEG * TEST_PI / 180, c = cos(a), s = sin(a);
    const double *p = k_pts[i];
    r[0] = k_off[0] + p[0];
    r[1] = k_off[1] + c * p[1] - s * p[2];
    r[2] = k_off[2] + s * p[1] + c * p[2];
    r[3] = p[3];
}

static void make_path(const lindy_traj_waypoints_cfg_t *c)
{
    int rc;
    const char *why = NULL;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_init(&g_w, c, &why));
    if (rc != LINDY_OK) fail_msg("init failed: %s", why ? why : "(none)");
    assert_string_equal(why, "ok");
}

static void wp_at(double t, double x[4], double v[4], double a[4])
{
    real xr[4], vr[4], ar[4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_eval(xr, vr, ar, &g_w, (real)t));
    assert_int_equal(rc, LINDY_OK);
    for (int k = 0; k < 4; k++) {
        x[k] = (double)xr[k];
        v[k] = (double)vr[k];
        a[k] = (double)ar[k];
    }
}

/** The test's own list of segments played (indices into k_pts), and the count. */
static int played(int repeat, int from[], int to[])
{
    static const int f1[4] = { 0, 1, 3, 4 }, t1[4] = { 1, 3, 4, 5 }; /* 1 -> 2 is empty */
    int n = 0;
    for (int p = 0; p < repeat; p++) {
        if (p > 0) { from[n] = 5; to[n] = 0; n++; }
        for (int i = 0; i < 4; i++) { from[n] = f1[i]; to[n] = t1[i]; n++; }
    }
    return n;
}

/** Start times of the played segments, from the plan (each segment's switches checked separately). */
static int played_laws(const lindy_traj_scurve_t **law, double *t0)
{
    int n = 0;
    double t = 0, cycle = g_w.t_pass_s + g_w.ret.law.t_end_s;
    for (int p = 0; p < g_w.repeat; p++) {
        if (p > 0) { law[n] = &g_w.ret.law; t0[n++] = t - g_w.ret.law.t_end_s; }
        for (int i = 0; i < g_w.nseg; i++) { law[n] = &g_w.seg[i].law; t0[n++] = t + g_w.seg[i].t_start_s; }
        t += cycle;
    }
    return n;
}

static void test_path_structure(void **state)
{
    (void)state;
    lindy_traj_waypoints_cfg_t c = path_cfg(2);
    make_path(&c);
    assert_int_equal(g_w.nseg, 4); /* the repeated point is skipped */
    double p1[4], p3[4], p4[4], p0[4];
    placed(p0, 0);
    placed(p1, 1);
    placed(p3, 3);
    placed(p4, 4);
    /* translation only: the law over its own length; theta only: over its angle */
    double len = 0.1, dth = 0.5;
    lindy_traj_scurve_t ref, ref2;
    make_law(&ref, len, 2, 39.24, 3924);
    assert_close(g_w.seg[0].law.t_end_s, ref.t_end_s, 1e-12 * ref.t_end_s);
    make_law(&ref, dth, 10, 200, 20000);
    assert_close(g_w.seg[1].law.t_end_s, ref.t_end_s, 1e-12 * ref.t_end_s);
    /* both: at least as slow as each part alone */
    double d[4];
    for (int k = 0; k < 4; k++) d[k] = p4[k] - p3[k];
    make_law(&ref, test_norm(d, 3), 2, 39.24, 3924);
    make_law(&ref2, fabs(d[3]), 10, 200, 20000);
    assert_true(g_w.seg[2].law.t_end_s >= fmax(ref.t_end_s, ref2.t_end_s) * (1 - 1e-12));
    double sum = 0;
    for (int i = 0; i < 4; i++) sum += g_w.seg[i].law.t_end_s;
    assert_close(g_w.t_pass_s, sum, 1e-15);
    assert_true(g_w.ret.law.t_end_s > 0);
    assert_close(lindy_traj_waypoints_duration(&g_w), 2 * sum + g_w.ret.law.t_end_s, 1e-14);

    /* the second pass is the first, one pass and the return later */
    double cycle = g_w.t_pass_s + g_w.ret.law.t_end_s, x[4], v[4], a[4], y[4], w[4], b[4];
    for (int i = 0; i <= 2000; i++) {
        double t = g_w.t_pass_s * i / 2000;
        wp_at(t, x, v, a);
        wp_at(t + cycle, y, w, b);
        assert_true(test_maxabs_diff(x, y, 4) <= 1e-12);
        assert_true(test_maxabs_diff(v, w, 4) <= 1e-9);
    }
    /* rest on the first and the last point outside the motion */
    double p5[4];
    placed(p5, 5);
    double T = lindy_traj_waypoints_duration(&g_w);
    const double tt[4] = { -1, 0, T, T + 1 };
    for (int i = 0; i < 4; i++) {
        wp_at(tt[i], x, v, a);
        assert_true(test_maxabs_diff(x, i < 2 ? p0 : p5, 4) <= 1e-15);
        assert_true(test_norm(v, 4) == 0 && test_norm(a, 4) == 0);
    }
    real xr[4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_eval(xr, NULL, NULL, &g_w, (real)INFINITY));
    assert_int_equal(rc, LINDY_OK);
    assert_close(xr[3], p5[3], 0);
}

/* Every 0.1 ms over two passes: limits, differences, straight 4-D lines, rest on every point. */
static void test_path_sampled(void **state)
{
    (void)state;
    lindy_traj_waypoints_cfg_t c = path_cfg(2);
    make_path(&c);
    int from[16], to[16], nplay = played(2, from, to);
    const lindy_traj_scurve_t *law[16];
    double t0[16], ts[MAX_SW];
    int nl = played_laws(law, t0), ns = 0;
    assert_int_equal(nl, nplay);
    for (int i = 0; i < nl; i++) ns = law_switches(law[i], t0[i], ts, ns);

    const double vlim[3] = { 2, 39.24, 3924 }, tlim[3] = { 10, 200, 20000 };
    double T = lindy_traj_waypoints_duration(&g_w), x[4], v[4], a[4], xp[4], vp[4], ap[4], xm[4], vm[4], am[4];
    double peak[6] = { 0 }, fd_err[2] = { 0, 0 };
    int n = (int)(T / H) + 2, seg = 0, checked = 0;
    for (int i = 0; i <= n; i++) {
        double t = i * H;
        wp_at(t, x, v, a);
        wp_at(t + H, xp, vp, ap);
        wp_at(t - H, xm, vm, am);
        double jk[4];
        for (int k = 0; k < 4; k++) jk[k] = (ap[k] - am[k]) / (2 * H);
        double mag[6] = { test_norm(v, 3), test_norm(a, 3), test_norm(jk, 3), fabs(v[3]), fabs(a[3]), fabs(jk[3]) };
        for (int k = 0; k < 6; k++) {
            double lim = k < 3 ? vlim[k] : tlim[k - 3];
            if (mag[k] > peak[k]) peak[k] = mag[k];
            if (!(mag[k] <= lim * (1 + LIM_TOL)))
                fail_msg("t=%g: limit %d exceeded: %.15g > %g", t, k, mag[k], lim);
        }
        /* on the straight line of the segment playing */
        while (seg + 1 < nl && t >= t0[seg + 1]) seg++;
        double P[4], Q[4], dd[4], rel[4];
        placed(P, from[seg]);
        placed(Q, to[seg]);
        for (int k = 0; k < 4; k++) { dd[k] = Q[k] - P[k]; rel[k] = x[k] - P[k]; }
        double dn = test_norm(dd, 4), s = 0;
        for (int k = 0; k < 4; k++) s += rel[k] * dd[k] / (dn * dn);
        if (t > T) s = 1;
        for (int k = 0; k < 4; k++)
            if (fabs(rel[k] - s * dd[k]) > 1e-12)
                fail_msg("t=%g off the line of segment %d by %g", t, seg, rel[k] - s * dd[k]);
        if (s < -1e-12 || s > 1 + 1e-12) fail_msg("t=%g beyond segment %d: s=%g", t, seg, s);
        if (t <= 0 || t >= T || near_any(ts, ns, t, 1.01 * H)) continue;
        for (int k = 0; k < 4; k++) {
            double sv = k < 3 ? vlim[0] : tlim[0], sa = k < 3 ? vlim[1] : tlim[1];
            double ev = fabs((xp[k] - xm[k]) / (2 * H) - v[k]) / sv, ea = fabs((vp[k] - vm[k]) / (2 * H) - a[k]) / sa;
            if (ev > fd_err[0]) fd_err[0] = ev;
            if (ea > fd_err[1]) fd_err[1] = ea;
        }
        checked++;
    }
    print_message("waypoints: peaks |v| %.12g |a| %.12g |j| %.9g, theta %.9g %.9g %.9g; fd rel %.2g %.2g (%d)\n",
                  peak[0], peak[1], peak[2], peak[3], peak[4], peak[5], fd_err[0], fd_err[1], checked);
    assert_true(fd_err[0] <= FD_TOL && fd_err[1] <= FD_TOL);
    assert_true(checked > n / 2);
    /* the limits are used: acceleration and jerk on the 0.1 m side, theta ones on the turn */
    assert_true(peak[1] >= 39.24 * (1 - 1e-6) && peak[2] >= 3924 * (1 - 1e-6));
    assert_true(peak[4] >= 200 * (1 - 1e-6) && peak[5] >= 20000 * (1 - 1e-6));

    /* at rest on every point at the end of its segment */
    for (int i = 0; i < nl; i++) {
        double Q[4];
        placed(Q, to[i]);
        wp_at(t0[i] + law[i]->t_end_s, x, v, a);
        assert_true(test_maxabs_diff(x, Q, 4) <= 1e-15);
        assert_true(test_norm(v, 4) <= 1e-12 && test_norm(a, 4) <= 1e-9);
    }
}

static void test_path_closed_list(void **state)
{
    (void)state;
    lindy_traj_waypoints_cfg_t c = path_cfg(3);
    c.npoint = 4; /* 0, 1, 1, 3 ... made closed below */
    for (int k = 0; k < 4; k++) c.point[3][k] = c.point[0][k];
    make_path(&c);
    assert_int_equal(g_w.nseg, 2);
    assert_close(g_w.ret.law.t_end_s, 0, 0);
    assert_close(lindy_traj_waypoints_duration(&g_w), 3 * g_w.t_pass_s, 1e-15);
    double x[4], v[4], a[4], p0[4];
    placed(p0, 0);
    for (int p = 0; p <= 3; p++) {
        wp_at(p * g_w.t_pass_s, x, v, a);
        assert_true(test_maxabs_diff(x, p0, 4) <= 1e-15);
        assert_true(test_norm(v, 4) <= 1e-12);
    }
}

static void expect_bad(const lindy_traj_waypoints_cfg_t *c, const char *prefix)
{
    int rc;
    const char *why = NULL;
    lindy_traj_waypoints_cfg_t ok = path_cfg(1);
    make_path(&ok);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_init(&g_w, c, &why));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_non_null(why);
    if (strncmp(why, prefix, strlen(prefix)) != 0) fail_msg("reason '%s' does not start with '%s'", why, prefix);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_eval(x, NULL, NULL, &g_w, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(lindy_traj_waypoints_duration(&g_w), 0, 0);
}

static void test_path_bad(void **state)
{
    (void)state;
    lindy_traj_waypoints_cfg_t ok = path_cfg(1), c;
    const real nan = (real)NAN, inf = (real)INFINITY;
#define BAD(stmt, prefix) do { c = ok; stmt; expect_bad(&c, prefix); } while (0)
    BAD(c.npoint = 1, "waypoints: fewer than 2");
    BAD(c.npoint = 0, "waypoints: fewer than 2");
    BAD(c.npoint = LINDY_TRAJ_MAX_WAYPOINTS + 1, "waypoints: more than 32");
    BAD(c.point[2][1] = nan, "waypoints: a value is not finite");
    BAD(c.point[5][3] = inf, "waypoints: a value is not finite");
    BAD(c.rotate_x_deg = nan, "rotate_x_deg");
    BAD(c.offset_m[1] = inf, "offset_m");
    BAD(c.peak_speed_mps = -2, "peak_speed_mps");
    BAD(c.peak_accel_mps2 = 0, "peak_accel_mps2");
    BAD(c.jerk_mps3 = nan, "waypoints: a speed");
    BAD(c.theta_speed_radps = 0, "theta_speed_radps");
    BAD(c.theta_accel_radps2 = -1, "theta_accel_radps2");
    BAD(c.theta_jerk_radps3 = 0, "theta_jerk_radps3");
    BAD(c.repeat = 0, "repeat");
    BAD(c.repeat = LINDY_TRAJ_WAYPOINTS_MAX_REPEAT + 1, "repeat");
    BAD(for (int i = 1; i < 6; i++) memcpy(c.point[i], c.point[0], sizeof c.point[0]),
        "waypoints: all points coincide");
#undef BAD
    /* the full capacity is accepted: a zig-zag of 32 points */
    c = ok;
    c.npoint = LINDY_TRAJ_MAX_WAYPOINTS;
    for (int i = 0; i < c.npoint; i++) {
        c.point[i][0] = (real)(0.01 * i);
        c.point[i][1] = (real)(0.01 * (i % 2));
        c.point[i][2] = 0;
        c.point[i][3] = (real)(0.05 * (i % 3));
    }
    make_path(&c);
    assert_int_equal(g_w.nseg, LINDY_TRAJ_MAX_WAYPOINTS - 1);

    int rc;
    const char *why = NULL;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_init(NULL, &ok, &why));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_init(&g_w, NULL, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    make_path(&ok);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_eval(x, NULL, NULL, &g_w, nan));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_eval(NULL, NULL, NULL, &g_w, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_waypoints_eval(x, NULL, NULL, NULL, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(lindy_traj_waypoints_duration(NULL), 0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scurve_closed_forms), cmocka_unit_test(test_scurve_random),
        cmocka_unit_test(test_scurve_zero_and_bad), cmocka_unit_test(test_path_structure),
        cmocka_unit_test(test_path_sampled),        cmocka_unit_test(test_path_closed_list),
        cmocka_unit_test(test_path_bad),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
