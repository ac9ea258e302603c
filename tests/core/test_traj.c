/* Tests of core/traj: rest-to-rest profiles, polyline paths and the thesis
 * square (thesis 4.1.4).
 *
 * The profile is checked against its closed form (duration, peak velocity,
 * peak acceleration), for continuity of s and s-dot across the switching
 * instants, and by central differences inside each phase, where the pieces
 * are polynomials of degree <= 2 and the differences are exact up to
 * rounding. The same source runs with lindy_real_t = float; TOL(dbl, flt)
 * picks the tolerance of the build.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "traj/profile.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#ifdef LINDY_REAL_FLOAT
#define TOL(dbl, flt) (flt)
#else
#define TOL(dbl, flt) (dbl)
#endif

#define TEST_PI 3.14159265358979323846

typedef lindy_real_t real;

/** x as the build stores it, for comparisons that must be exact. */
#define RD(x) ((double)(real)(x))

static lindy_traj_path_t g_path;

static double sva_at(const lindy_traj_profile_t *p, double t, int k)
{
    real sva[3];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_eval(sva, p, (real)t));
    assert_int_equal(rc, LINDY_OK);
    return (double)sva[k];
}

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) fail_msg("got %.12g, want %.12g (tol %.3g)", got, want, tol);
}

static void make_profile(lindy_traj_profile_t *p, double dist, double vmax, double amax)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(p, (real)dist, (real)vmax, (real)amax));
    assert_int_equal(rc, LINDY_OK);
}

/** Largest |s-dot| and |s-ddot| on a grid of n + 1 instants over [0, T]. */
static void profile_peaks(const lindy_traj_profile_t *p, int n, double *vpk, double *apk)
{
    double T = (double)lindy_traj_profile_duration(p);
    *vpk = 0;
    *apk = 0;
    for (int i = 0; i <= n; i++) {
        double t = T * i / n;
        double v = fabs(sva_at(p, t, 1)), a = fabs(sva_at(p, t, 2));
        if (v > *vpk) *vpk = v;
        if (a > *apk) *apk = a;
    }
}

//---------------------------------- closed form --------------------------------

static void test_profile_trapezoid(void **state)
{
    (void)state;
    lindy_traj_profile_t p;
    /* D >= vmax^2 / amax = 0.0625: ramps of vmax / amax = 0.25 s, flat (D - 0.0625) / 0.25 = 0.07 s */
    make_profile(&p, 0.08, 0.25, 1.0);
    assert_close(p.t_ramp_s, 0.25, TOL(1e-15, 1e-7));
    assert_close(p.t_flat_s, 0.07, TOL(1e-15, 1e-7));
    assert_close(lindy_traj_profile_duration(&p), 0.57, TOL(1e-15, 1e-6));
    assert_close(p.vpeak, 0.25, 0);

    double vpk, apk;
    profile_peaks(&p, 5700, &vpk, &apk);
    assert_close(vpk, 0.25, TOL(1e-15, 1e-7));
    assert_close(apk, 1.0, 0);
    assert_close(sva_at(&p, 0.57, 0), RD(0.08), 0);
    assert_close(sva_at(&p, 0.285, 0), 0.04, TOL(1e-15, 1e-7)); /* symmetric about the middle */
    assert_close(sva_at(&p, 0.1, 0), 0.005, TOL(1e-15, 1e-8));  /* amax t^2 / 2 */
    assert_close(sva_at(&p, 0.3, 1), 0.25, 0);
    assert_close(sva_at(&p, 0.4, 2), -1.0, 0);
}

static void test_profile_triangle(void **state)
{
    (void)state;
    lindy_traj_profile_t p;
    /* D < vmax^2 / amax: peak sqrt(D amax) = 0.2 < vmax at sqrt(D / amax) = 0.2 s */
    make_profile(&p, 0.04, 0.25, 1.0);
    assert_close(p.vpeak, 0.2, TOL(1e-15, 1e-7));
    assert_close(p.t_flat_s, 0.0, 0);
    assert_close(lindy_traj_profile_duration(&p), 0.4, TOL(1e-15, 1e-7));

    double vpk, apk;
    profile_peaks(&p, 4000, &vpk, &apk);
    assert_close(vpk, 0.2, TOL(1e-14, 1e-6));
    assert_true(vpk <= 0.25);
    assert_close(apk, 1.0, 0);
    assert_close(sva_at(&p, 0.2, 0), 0.02, TOL(1e-15, 1e-8));
    assert_close(sva_at(&p, 0.4, 0), RD(0.04), 0);

    /* exactly at the trapezoid boundary the flat phase vanishes */
    make_profile(&p, 0.0625, 0.25, 1.0);
    assert_close(p.t_flat_s, 0.0, TOL(1e-15, 1e-7));
    assert_close(p.vpeak, 0.25, TOL(1e-15, 1e-7));
}

static void test_profile_zero_and_clamp(void **state)
{
    (void)state;
    lindy_traj_profile_t p;
    make_profile(&p, 0.0, 0.25, 1.0);
    assert_close(lindy_traj_profile_duration(&p), 0.0, 0);
    for (int k = 0; k < 3; k++) assert_close(sva_at(&p, 0.0, k), 0.0, 0);
    for (int k = 0; k < 3; k++) assert_close(sva_at(&p, 1.0, k), 0.0, 0);

    make_profile(&p, 0.3, 0.5, 2.0);
    double T = (double)lindy_traj_profile_duration(&p);
    assert_close(sva_at(&p, -1.0, 0), 0.0, 0);
    assert_close(sva_at(&p, -1.0, 1), 0.0, 0);
    assert_close(sva_at(&p, -1.0, 2), 0.0, 0);
    assert_close(sva_at(&p, T + 1.0, 0), RD(0.3), 0);
    assert_close(sva_at(&p, T + 1.0, 1), 0.0, 0);
    assert_close(sva_at(&p, T + 1.0, 2), 0.0, 0);
    assert_close(sva_at(&p, (double)INFINITY, 0), RD(0.3), 0);
    assert_close(sva_at(&p, -(double)INFINITY, 0), 0.0, 0);
    assert_close(sva_at(&p, 0.0, 2), 2.0, 0); /* each phase includes its start */
}

//---------------------------------- continuity ---------------------------------

/** s and s-dot across each switching instant, and a Lipschitz bound on a fine grid. */
static void check_continuity(const lindy_traj_profile_t *p)
{
    double sw[4] = { 0, p->t_ramp_s, p->t_ramp_s + p->t_flat_s, p->t_end_s };
    double e = TOL(1e-9, 1e-5), v = p->vpeak, a = p->amax;
    /* rounding of s and of the instants, scaled by the size of the motion */
    double tol_s = TOL(1e-15, 4e-7) * fmax(1.0, p->dist_m), tol_v = TOL(1e-14, 4e-6) * fmax(1.0, a);
    for (int i = 0; i < 4; i++) {
        double ds = fabs(sva_at(p, sw[i] + e, 0) - sva_at(p, sw[i] - e, 0));
        double dv = fabs(sva_at(p, sw[i] + e, 1) - sva_at(p, sw[i] - e, 1));
        if (ds > 2 * e * v + tol_s) fail_msg("s jumps by %g at switch %d", ds, i);
        if (dv > 2 * e * a + tol_v) fail_msg("s-dot jumps by %g at switch %d", dv, i);
    }
    int n = 20000;
    double h = p->t_end_s / n;
    for (int i = 0; i < n; i++) {
        double t = h * i;
        double ds = fabs(sva_at(p, t + h, 0) - sva_at(p, t, 0));
        double dv = fabs(sva_at(p, t + h, 1) - sva_at(p, t, 1));
        if (ds > v * h * (1 + 1e-6) + tol_s) fail_msg("s not %g-Lipschitz at t=%g: %g", v, t, ds);
        if (dv > a * h * (1 + 1e-6) + tol_v) fail_msg("s-dot not %g-Lipschitz at t=%g: %g", a, t, dv);
    }
}

static void test_profile_continuity(void **state)
{
    (void)state;
    lindy_traj_profile_t p;
    make_profile(&p, 0.08, 0.25, 1.0);
    check_continuity(&p);
    make_profile(&p, 0.04, 0.25, 1.0);
    check_continuity(&p);
    make_profile(&p, 1.7, 2.0, 39.24);
    check_continuity(&p);
}

//---------------------------------- finite differences -------------------------

static int near_switch(const lindy_traj_profile_t *p, double t, double h)
{
    double sw[4] = { 0, p->t_ramp_s, p->t_ramp_s + p->t_flat_s, p->t_end_s };
    for (int i = 0; i < 4; i++) if (fabs(t - sw[i]) <= 2 * h) return 1;
    return 0;
}

static void check_fd(const lindy_traj_profile_t *p, test_rng_t *r)
{
    double h = TOL(1e-5, 2e-3);
    int checked = 0;
    for (int i = 0; i < 400; i++) {
        double t = test_rng_uniform(r, 0.0, p->t_end_s);
        if (near_switch(p, t, h)) continue;
        double v_fd = (sva_at(p, t + h, 0) - sva_at(p, t - h, 0)) / (2 * h);
        double a_fd = (sva_at(p, t + h, 1) - sva_at(p, t - h, 1)) / (2 * h);
        double v = sva_at(p, t, 1), a = sva_at(p, t, 2);
        if (fabs(v_fd - v) > TOL(1e-9, 2e-4)) fail_msg("s-dot %g vs difference %g at t=%g", v, v_fd, t);
        if (fabs(a_fd - a) > TOL(1e-7, 2e-3) * p->amax) fail_msg("s-ddot %g vs difference %g at t=%g", a, a_fd, t);
        checked++;
    }
    assert_true(checked > 300);
}

static void test_profile_finite_differences(void **state)
{
    (void)state;
    test_rng_t r;
    test_rng_seed(&r, 41);
    lindy_traj_profile_t p;
    make_profile(&p, 0.08, 0.25, 1.0);
    check_fd(&p, &r);
    make_profile(&p, 0.04, 0.25, 1.0);
    check_fd(&p, &r);
    make_profile(&p, 0.5, 1.5, 10.0);
    check_fd(&p, &r);
}

//---------------------------------- paths --------------------------------------

static void path_at(const lindy_traj_path_t *path, double t, double pos[3], double vel[3], double acc[3])
{
    real p[3], v[3], a[3];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(p, v, a, path, (real)t));
    assert_int_equal(rc, LINDY_OK);
    for (int i = 0; i < 3; i++) {
        pos[i] = p[i];
        vel[i] = v[i];
        acc[i] = a[i];
    }
}

static double dist3(const double a[3], const double b[3])
{
    double d[3] = { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
    return test_norm(d, 3);
}

static void test_path_polyline(void **state)
{
    (void)state;
    /* a repeated corner gives an empty segment, which the path must pass over */
    const real pts[3 * 5] = { 0, 0, 0,  (real)0.1, 0, 0,  (real)0.1, 0, 0,  (real)0.1, (real)0.2, 0,  0, 0, (real)0.05 };
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, 5, (real)0.5, (real)4.0));
    assert_int_equal(rc, LINDY_OK);
    double T = 0;
    for (int i = 0; i < 4; i++) T += g_path.seg[i].t_end_s;
    assert_close(lindy_traj_path_duration(&g_path), T, TOL(1e-15, 1e-6));
    assert_close(g_path.seg[1].t_end_s, 0, 0);

    double p[3], v[3], a[3], q[3], w[3];
    for (int i = 0; i < 5; i++) {
        double t = i < 4 ? g_path.t_start_s[i] : T;
        double want[3] = { pts[3 * i], pts[3 * i + 1], pts[3 * i + 2] };
        path_at(&g_path, t, p, v, a);
        assert_close(dist3(p, want), 0, TOL(1e-15, 1e-7));
        assert_close(test_norm(v, 3), 0, 0); /* at rest on every corner */
    }
    int n = 20000;
    double h = T / n;
    for (int i = 0; i < n; i++) {
        path_at(&g_path, h * i, p, v, a);
        path_at(&g_path, h * (i + 1), q, w, a);
        if (dist3(p, q) > 0.5 * h * (1 + 1e-6) + TOL(1e-15, 1e-7)) fail_msg("position jumps at t=%g", h * i);
        if (dist3(v, w) > 4.0 * h * (1 + 1e-6) + TOL(1e-15, 1e-6)) fail_msg("velocity jumps at t=%g", h * i);
    }
    path_at(&g_path, -1.0, p, v, a);
    assert_close(test_norm(p, 3), 0, 0);
    path_at(&g_path, T + 1.0, p, v, a);
    assert_close(p[2], RD(0.05), 0);
    assert_close(test_norm(a, 3), 0, 0);

    real pos[3];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(pos, NULL, NULL, &g_path, (real)0.1));
    assert_int_equal(rc, LINDY_OK);
}

/* The half-cosine square: same corners and bounds, and the acceleration is
 * continuous (no jump at any switch), which the trapezoid square lacks. */
static void test_square_cosine(void **state)
{
    (void)state;
    const real centre[3] = { 0, 0, 0 };
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square_shaped(&g_path, (real)0.08, (real)0.25, (real)1.0, (real)60.0, centre,
                                                        LINDY_TRAJ_COSINE));
    assert_int_equal(rc, LINDY_OK);
    double T = lindy_traj_path_duration(&g_path), p[3], v[3], a[3], q[3], w[3], b[3], vmax = 0, amax = 0, ajump = 0;
    /* each side: ramps of T = pi V / (2 amax) covering V T; a 0.08 m side is too short
     * for 0.25 m/s, so V = sqrt(2 amax d / pi) and there is no cruise */
    double pi = 3.14159265358979323846, vs = fmin(0.25, sqrt(2 * 0.08 / pi)), tr = pi * vs / 2;
    double side = 2 * tr + fmax(0, 0.08 / vs - tr);
    assert_close(T, 4 * side, TOL(1e-12, 1e-5));
    int n = 40000;
    double h = T / n;
    for (int i = 0; i < n; i++) {
        path_at(&g_path, h * i, p, v, a);
        path_at(&g_path, h * (i + 1), q, w, b);
        if (test_norm(v, 3) > vmax) vmax = test_norm(v, 3);
        if (test_norm(a, 3) > amax) amax = test_norm(a, 3);
        double da[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
        if (test_norm(da, 3) > ajump) ajump = test_norm(da, 3);
    }
    assert_true(vmax <= 0.25 * (1 + TOL(1e-12, 1e-6)));
    assert_true(amax <= 1.0 * (1 + TOL(1e-12, 1e-6)));
    assert_true(amax > 0.99);
    assert_true(vmax > vs * (1 - 1e-6));
    /* continuous acceleration: per step at most the jerk bound pi amax / T_ramp times h */
    assert_true(ajump <= pi / tr * h * 1.01 + TOL(1e-12, 1e-5));
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init_shaped(&g_path, (real[]){ 0, 0, 0, 1, 0, 0 }, 2, 1, 1, (lindy_traj_shape_t)7));
    assert_int_equal(rc, LINDY_ERR_ARG);
}

static void make_thesis_square(const real centre[3])
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, (real)0.25, (real)1.0, (real)60.0, centre));
    assert_int_equal(rc, LINDY_OK);
}

static void test_square_geometry(void **state)
{
    (void)state;
    const real centre[3] = { (real)0.01, (real)-0.02, (real)-0.89 };
    make_thesis_square(centre);
    assert_int_equal(g_path.npoint, 5);
    assert_close(lindy_traj_path_duration(&g_path), 4 * 0.57, TOL(1e-14, 4e-6));

    double c[5][3], v[3], a[3];
    for (int i = 0; i < 5; i++) {
        double t = i < 4 ? g_path.t_start_s[i] : g_path.t_end_s;
        path_at(&g_path, t, c[i], v, a);
    }
    double start[3], end[3];
    path_at(&g_path, 0.0, start, v, a);
    path_at(&g_path, g_path.t_end_s + 0.5, end, v, a);
    assert_close(dist3(start, end), 0, 0); /* closed: back on the start corner */
    for (int i = 0; i < 4; i++) assert_close(dist3(c[i], c[i + 1]), 0.08, TOL(1e-15, 1e-7));
    assert_close(dist3(c[0], c[2]), 0.08 * sqrt(2.0), TOL(1e-15, 1e-7));

    /* plane through the centre with normal R_x(60 deg) z */
    double n[3] = { 0, -sin(TEST_PI / 3), cos(TEST_PI / 3) };
    double cc[3] = { centre[0], centre[1], centre[2] };
    double mid[3] = { 0, 0, 0 };
    for (int i = 0; i < 4; i++) for (int k = 0; k < 3; k++) mid[k] += c[i][k] / 4;
    assert_close(dist3(mid, cc), 0, TOL(1e-15, 1e-7));
    int steps = 2280;
    for (int i = 0; i <= steps; i++) {
        double p[3], d[3];
        path_at(&g_path, g_path.t_end_s * i / steps, p, v, a);
        for (int k = 0; k < 3; k++) d[k] = p[k] - cc[k];
        double off = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        double vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
        double an = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
        if (fabs(off) > TOL(1e-15, 1e-7) || fabs(vn) > TOL(1e-15, 1e-6) || fabs(an) > TOL(1e-15, 1e-6))
            fail_msg("out of the 60 deg plane at step %d: %g %g %g", i, off, vn, an);
    }
    /* it crosses all three axes of the motion space (thesis 4.1.4) */
    assert_close(fabs(c[2][2] - c[0][2]), 0.08 * sin(TEST_PI / 3), TOL(1e-15, 1e-7));
    assert_close(fabs(c[2][1] - c[0][1]), 0.08 * cos(TEST_PI / 3), TOL(1e-15, 1e-7));
    assert_close(fabs(c[1][0] - c[0][0]), 0.08, TOL(1e-15, 1e-7));
}

static void test_square_limits(void **state)
{
    (void)state;
    const real centre[3] = { 0, 0, (real)-0.8903 };
    make_thesis_square(centre);
    double vmax = 0, amax = 0;
    int steps = 22800;
    for (int i = 0; i <= steps; i++) {
        double p[3], v[3], a[3];
        path_at(&g_path, g_path.t_end_s * i / steps, p, v, a);
        double sv = test_norm(v, 3), sa = test_norm(a, 3);
        if (sv > vmax) vmax = sv;
        if (sa > amax) amax = sa;
    }
    assert_true(vmax <= 0.25 + TOL(1e-12, 1e-7));
    assert_true(amax <= 1.0 + TOL(1e-12, 1e-6));
    /* and the limits are used, not undershot */
    assert_true(vmax >= 0.25 - TOL(1e-12, 1e-6));
    assert_true(amax >= 1.0 - TOL(1e-12, 1e-6));
}

//---------------------------------- bad inputs ---------------------------------

static void test_profile_bad_inputs(void **state)
{
    (void)state;
    lindy_traj_profile_t p, keep;
    make_profile(&p, 0.1, 1.0, 1.0);
    keep = p;
    const real nan = (real)NAN, inf = (real)INFINITY;
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, nan, 1, 1));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, nan, 1));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, 1, nan));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, inf, 1, 1));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, inf, 1));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, -0.25f, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, 0, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, 1, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, 1, 1, -1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(&p, -0.01f, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_init(NULL, 1, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_memory_equal(&p, &keep, sizeof p); /* rejected calls leave the profile alone */

    real sva[3];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_eval(sva, &p, nan));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_eval(NULL, &p, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_profile_eval(sva, NULL, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(lindy_traj_profile_duration(NULL), 0, 0);
}

static void test_path_bad_inputs(void **state)
{
    (void)state;
    real pts[3 * (LINDY_TRAJ_MAX_CORNERS + 1)];
    for (int i = 0; i < 3 * (LINDY_TRAJ_MAX_CORNERS + 1); i++) pts[i] = (real)(0.01 * i);
    const real nan = (real)NAN, centre[3] = { 0, 0, -1 };
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, LINDY_TRAJ_MAX_CORNERS, 1, 1));
    assert_int_equal(rc, LINDY_OK);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, LINDY_TRAJ_MAX_CORNERS + 1, 1, 1));
    assert_int_equal(rc, LINDY_ERR_CAPACITY);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, 1, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, NULL, 3, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(NULL, pts, 3, 1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, 3, -1, 1));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, 3, 1, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    pts[4] = nan;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_init(&g_path, pts, 3, 1, 1));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);

    /* a rejected path cannot be evaluated */
    real p[3];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(p, NULL, NULL, &g_path, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(lindy_traj_path_duration(NULL), 0, 0);

    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, (real)0.25, 1, 60, centre));
    assert_int_equal(rc, LINDY_OK);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(p, NULL, NULL, &g_path, nan));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(NULL, NULL, NULL, &g_path, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, nan, (real)0.25, 1, 60, centre));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, (real)0.25, 1, nan, centre));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, nan, 1, 60, centre));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, 0, (real)0.25, 1, 60, centre));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, (real)-0.25, 1, 60, centre));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, (real)0.25, 0, 60, centre));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square(&g_path, (real)0.08, (real)0.25, 1, 60, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(p, NULL, NULL, &g_path, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_profile_trapezoid),
        cmocka_unit_test(test_profile_triangle),
        cmocka_unit_test(test_profile_zero_and_clamp),
        cmocka_unit_test(test_profile_continuity),
        cmocka_unit_test(test_profile_finite_differences),
        cmocka_unit_test(test_path_polyline),
        cmocka_unit_test(test_square_geometry), cmocka_unit_test(test_square_cosine),
        cmocka_unit_test(test_square_limits),
        cmocka_unit_test(test_profile_bad_inputs),
        cmocka_unit_test(test_path_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
