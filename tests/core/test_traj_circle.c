/* Tests of core/traj/circle: the thesis circle and half-circle motions
 * (thesis 3.3.4 and 3.2.3.3: 0.2 m diameter, 2 m/s, 4 G, planes XY XZ YZ).
 *
 * Geometry is checked on the arcs (radius, plane, start and end points),
 * limits on a dense time grid, derivatives by central differences away from
 * the switching instants, and continuity of position, velocity and
 * acceleration across them. The same source runs with lindy_real_t = float;
 * TOL(dbl, flt) picks the tolerance of the build.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "traj/circle.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#ifdef LINDY_REAL_FLOAT
#define TOL(dbl, flt) (flt)
#else
#define TOL(dbl, flt) (dbl)
#endif

#define TEST_PI 3.14159265358979323846
#define THESIS_A 39.24
#define THESIS_V 2.0
#define THESIS_R 0.1
#define MAX_SWITCH 128

typedef lindy_real_t real;

static lindy_traj_circle_t g_c, g_c2;

/** Thesis 3.3.4: 0.2 m diameter, 2 m/s, 4 G, planes XY XZ YZ, no rotation, no offset. */
static lindy_traj_circle_cfg_t thesis_cfg(int kind)
{
    return (lindy_traj_circle_cfg_t){ .kind = kind, .size_m = (real)0.2, .nplane = 3,
                                      .plane = { LINDY_TRAJ_PLANE_XY, LINDY_TRAJ_PLANE_XZ, LINDY_TRAJ_PLANE_YZ },
                                      .peak_speed_mps = (real)THESIS_V, .peak_accel_mps2 = (real)THESIS_A,
                                      .repeat = 1 };
}

static void make(lindy_traj_circle_t *c, const lindy_traj_circle_cfg_t *cfg)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_init(c, cfg));
    assert_int_equal(rc, LINDY_OK);
}

static void at(const lindy_traj_circle_t *c, double t, double x[4], double v[4], double a[4])
{
    real xr[4], vr[4], ar[4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(xr, vr, ar, c, (real)t));
    assert_int_equal(rc, LINDY_OK);
    for (int i = 0; i < 4; i++) {
        x[i] = (double)xr[i];
        v[i] = (double)vr[i];
        a[i] = (double)ar[i];
    }
}

static double duration(const lindy_traj_circle_t *c)
{
    double d;
    LINDY_ASSERT_NO_ALLOC(d = (double)lindy_traj_circle_duration(c));
    return d;
}

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) fail_msg("got %.12g, want %.12g (tol %.3g)", got, want, tol);
}

/** Start and end time of pass segment i of a motion played once. */
static void seg_window(const lindy_traj_circle_t *c, int i, double *t0, double *t1)
{
    *t0 = (double)c->approach.prof.t_end_s + (double)c->pass[i].t_start_s;
    *t1 = *t0 + (double)c->pass[i].prof.t_end_s;
}

static int add_seg_switches(double *ts, int n, const lindy_traj_circle_seg_t *s, double t0)
{
    const lindy_traj_cosramp_t *p = &s->prof;
    double tr = (double)p->t_ramp_s, te = (double)p->t_end_s;
    double add[4] = { t0, t0 + tr, t0 + te - tr, t0 + te };
    for (int k = 0; k < 4 && n < MAX_SWITCH; k++) ts[n++] = add[k];
    return n;
}

/** Every instant where a segment or one of its ramps starts or ends. */
static int switches(const lindy_traj_circle_t *c, double *ts)
{
    int n = add_seg_switches(ts, 0, &c->approach, 0);
    double period = (double)c->t_pass_s + (double)c->wrap.prof.t_end_s;
    for (int p = 0; p < c->repeat; p++) {
        double t_pass = (double)c->approach.prof.t_end_s + p * period;
        for (int i = 0; i < c->nseg; i++)
            n = add_seg_switches(ts, n, &c->pass[i], t_pass + (double)c->pass[i].t_start_s);
        const lindy_traj_circle_seg_t *after = p + 1 < c->repeat ? &c->wrap : &c->ret;
        n = add_seg_switches(ts, n, after, t_pass + (double)c->t_pass_s);
    }
    return n;
}

static int near_switch(const double *ts, int n, double t, double h)
{
    for (int k = 0; k < n; k++) if (fabs(t - ts[k]) <= h) return 1;
    return 0;
}

static void assert_at_rest(const lindy_traj_circle_t *c, double t, const double centre[3])
{
    double x[4], v[4], a[4];
    at(c, t, x, v, a);
    for (int j = 0; j < 3; j++) assert_close(x[j], centre[j], 0);
    assert_close(x[3], 0, 0);
    assert_close(test_norm(v, 4), 0, 0);
    assert_close(test_norm(a, 4), 0, 0);
}

//---------------------------------- thesis motions -----------------------------

static void test_thesis_rest_and_duration(void **state)
{
    (void)state;
    const double centre[3] = { 0, 0, 0 }, want[2] = { 1.6055, 1.1297 };
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        make(&g_c, &cfg);
        double T = duration(&g_c);
        assert_close(T, want[kind], 1e-4);
        assert_at_rest(&g_c, -1, centre);
        assert_at_rest(&g_c, 0, centre);
        assert_at_rest(&g_c, T, centre);
        assert_at_rest(&g_c, T + 1, centre);
        assert_at_rest(&g_c, (double)INFINITY, centre);
        assert_at_rest(&g_c, -(double)INFINITY, centre);
        /* just after the start and just before the end it is moving, but barely */
        double x[4], v[4], a[4];
        at(&g_c, 1e-3, x, v, a);
        assert_true(test_norm(v, 3) > 0 && test_norm(x, 3) < 1e-5);
        at(&g_c, T - 1e-3, x, v, a);
        assert_true(test_norm(v, 3) > 0 && test_norm(x, 3) < 1e-5);
        /* the documented arc law: cruise at the centripetal cap, ramps of 83.46 ms */
        assert_close((double)g_c.pass[0].prof.v_mps, 1.98089, 1e-5);
        assert_close((double)g_c.pass[0].prof.t_ramp_s, 0.08346, 1e-5);
        assert_close((double)g_c.pass[0].prof.t_end_s, kind ? 0.24206 : 0.40065, 1e-5);
    }
}

static void test_thesis_arcs_on_planes(void **state)
{
    (void)state;
    /* arc starts and ends documented in circle.h, unit vectors along x, y, z */
    const double start[2][3][3] = { { { 1, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } },
                                    { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 } } };
    const int normal_axis[3] = { 2, 1, 0 }; /* xy, xz, yz */
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        make(&g_c, &cfg);
        assert_int_equal(g_c.nseg, 5);
        for (int arc = 0; arc < 3; arc++) {
            double t0, t1, x[4], v[4], a[4];
            seg_window(&g_c, 2 * arc, &t0, &t1);
            int n = 2000;
            /* open interval: in float the end instants round into the neighbours */
            for (int i = 1; i < n; i++) {
                at(&g_c, t0 + (t1 - t0) * i / n, x, v, a);
                assert_close(test_norm(x, 3), THESIS_R, TOL(1e-12, 1e-6));
                assert_close(x[normal_axis[arc]], 0, TOL(1e-12, 1e-6));
                assert_close(v[normal_axis[arc]], 0, TOL(1e-12, 1e-6));
                assert_close(a[normal_axis[arc]], 0, TOL(1e-12, 1e-5));
            }
            double end_sign = kind ? -1 : 1;
            at(&g_c, t0, x, v, a);
            for (int j = 0; j < 3; j++) assert_close(x[j], THESIS_R * start[kind][arc][j], TOL(1e-15, 1e-7));
            at(&g_c, t1, x, v, a);
            for (int j = 0; j < 3; j++)
                assert_close(x[j], end_sign * THESIS_R * start[kind][arc][j], TOL(1e-15, 1e-6));
            /* the profile is symmetric in time, so the middle instant is half-way round */
            at(&g_c, (t0 + t1) / 2, x, v, a);
            double want = kind ? 0 : -THESIS_R; /* quarter k + 1 for a half, k + 2 for a full turn */
            double along = x[0] * start[kind][arc][0] + x[1] * start[kind][arc][1] + x[2] * start[kind][arc][2];
            assert_close(along, want, TOL(1e-14, 1e-6));
        }
        /* xy and xz share their start: no straight join between them */
        assert_close((double)g_c.pass[1].prof.t_end_s, 0, 0);
        assert_true(g_c.pass[3].prof.t_end_s > 0);
    }
}

static void test_thesis_limits(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        make(&g_c, &cfg);
        double T = duration(&g_c), vpk = 0, apk = 0, x[4], v[4], a[4];
        long n = (long)(T / 1e-5) + 1;
        for (long i = 0; i <= n; i++) {
            at(&g_c, T * (double)i / (double)n, x, v, a);
            double sv = test_norm(v, 3), sa = test_norm(a, 3);
            if (sv > vpk) vpk = sv;
            if (sa > apk) apk = sa;
            assert_close(x[3], 0, 0);
        }
        assert_true(vpk <= THESIS_V);
        assert_true(apk <= THESIS_A * (1 + TOL(0, 2e-6)));
        /* and the acceleration limit is used: the centripetal cap sqrt(A r) */
        assert_true(vpk >= sqrt(THESIS_A * THESIS_R) * (1 - 1e-4));
        assert_true(apk >= THESIS_A * (1 - 1e-4));
    }
}

static void test_other_limits(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 7);
    for (int c = 0; c < 24; c++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(c & 1);
        cfg.size_m = (real)test_rng_uniform(&rng, 0.01, 1.0);
        cfg.peak_speed_mps = (real)test_rng_uniform(&rng, 0.05, 4.0);
        cfg.peak_accel_mps2 = (real)test_rng_uniform(&rng, 0.5, 80.0);
        cfg.nplane = 1 + c % 3;
        double vmax = (double)cfg.peak_speed_mps, amax = (double)cfg.peak_accel_mps2;
        make(&g_c, &cfg);
        double T = duration(&g_c), x[4], v[4], a[4];
        for (int i = 0; i <= 20000; i++) {
            at(&g_c, T * i / 20000, x, v, a);
            if (!(test_norm(v, 3) <= vmax * (1 + TOL(0, 2e-6))) || !(test_norm(a, 3) <= amax * (1 + TOL(0, 2e-6))))
                fail_msg("case %d t %g: speed %.12g (max %g), accel %.12g (max %g)", c, T * i / 20000,
                         test_norm(v, 3), vmax, test_norm(a, 3), amax);
        }
    }
}

//---------------------------------- derivatives and continuity -------------------

static void check_derivatives(const lindy_traj_circle_t *c)
{
    double ts[MAX_SWITCH];
    int ns = switches(c, ts);
    double T = duration(c), h = TOL(1e-6, 2e-4);
    double xp[4], vp[4], ap[4], xm[4], vm[4], am[4], x[4], v[4], a[4];
    int checked = 0;
    for (int i = 1; i < 4000; i++) {
        double t = T * i / 4000;
        if (near_switch(ts, ns, t, 2 * h)) continue;
        double tp = (double)(real)(t + h), tm = (double)(real)(t - h);
        at(c, tp, xp, vp, ap);
        at(c, tm, xm, vm, am);
        at(c, t, x, v, a);
        for (int j = 0; j < 4; j++) {
            double fv = (xp[j] - xm[j]) / (tp - tm), fa = (vp[j] - vm[j]) / (tp - tm);
            if (fabs(fv - v[j]) > TOL(1e-6, 2e-3) || fabs(fa - a[j]) > TOL(1e-4, 5e-2))
                fail_msg("t %.9g comp %d: vel %.9g vs diff %.9g, acc %.9g vs diff %.9g", t, j, v[j], fv, a[j], fa);
        }
        checked++;
    }
    assert_true(checked > 3500);
}

static void test_finite_differences(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        cfg.theta_amp_rad = (real)0.3;
        make(&g_c, &cfg);
        check_derivatives(&g_c);
    }
}

static void test_continuity(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        cfg.theta_amp_rad = (real)0.3;
        make(&g_c, &cfg);
        double ts[MAX_SWITCH];
        int ns = switches(&g_c, ts);
        assert_int_equal(ns, 4 * 7);
        double e = TOL(1e-9, 1e-5), xp[4], vp[4], ap[4], xm[4], vm[4], am[4];
        for (int k = 0; k < ns; k++) {
            at(&g_c, ts[k] + e, xp, vp, ap);
            at(&g_c, ts[k] - e, xm, vm, am);
            double dx = test_maxabs_diff(xp, xm, 4), dv = test_maxabs_diff(vp, vm, 4), da = test_maxabs_diff(ap, am, 4);
            if (dx > TOL(1e-8, 1e-4) || dv > TOL(1e-6, 2e-3) || da > TOL(1e-4, 0.5))
                fail_msg("switch %d at %.9g: jumps pos %.3g vel %.3g acc %.3g", k, ts[k], dx, dv, da);
            if (k % 4 == 0 || k % 4 == 3) { /* segment ends: at rest */
                double x[4], v[4], a[4];
                at(&g_c, ts[k], x, v, a);
                assert_true(test_norm(v, 4) <= TOL(1e-12, 1e-5));
            }
        }
    }
}

//---------------------------------- options -------------------------------------

static void test_rotate_and_offset(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        cfg.theta_amp_rad = (real)0.2;
        make(&g_c, &cfg);
        cfg.rotate_x_deg = 60;
        cfg.offset_m[0] = (real)0.01;
        cfg.offset_m[1] = (real)-0.02;
        cfg.offset_m[2] = (real)-0.05;
        make(&g_c2, &cfg);
        double T = duration(&g_c);
        assert_close(duration(&g_c2), T, 0);
        const double off[3] = { 0.01, -0.02, -0.05 };
        double cr = cos(TEST_PI / 3), sr = sin(TEST_PI / 3);
        assert_at_rest(&g_c2, 0, (const double[3]){ (double)cfg.offset_m[0], (double)cfg.offset_m[1],
                                                     (double)cfg.offset_m[2] });
        for (int i = 0; i <= 3000; i++) {
            double t = T * i / 3000, x[4], v[4], a[4], y[4], w[4], b[4];
            at(&g_c, t, x, v, a);
            at(&g_c2, t, y, w, b);
            const double *in[3] = { x, v, a }, *out[3] = { y, w, b };
            for (int q = 0; q < 3; q++) {
                double want[4] = { in[q][0], cr * in[q][1] - sr * in[q][2], sr * in[q][1] + cr * in[q][2], in[q][3] };
                if (q == 0) for (int j = 0; j < 3; j++) want[j] += off[j];
                double tol = q == 0 ? TOL(1e-14, 1e-6) : q == 1 ? TOL(1e-13, 1e-5) : TOL(1e-11, 1e-4);
                if (test_maxabs_diff(out[q], want, 4) > tol)
                    fail_msg("t %g derivative %d off by %.3g", t, q, test_maxabs_diff(out[q], want, 4));
            }
        }
    }
}

static void test_theta(void **state)
{
    (void)state;
    const double amp = 0.3;
    for (int kind = 0; kind < 2; kind++) {
        lindy_traj_circle_cfg_t cfg = thesis_cfg(kind);
        cfg.theta_amp_rad = (real)amp;
        make(&g_c, &cfg);
        double V = (double)g_c.pass[0].prof.v_mps, T = duration(&g_c), peak = 0, x[4], v[4], a[4];
        for (int i = 0; i <= 20000; i++) {
            double t = T * i / 20000;
            at(&g_c, t, x, v, a);
            if (fabs(x[3]) > peak) peak = fabs(x[3]);
            assert_true(fabs(v[3]) <= amp * V / THESIS_R * (1 + TOL(1e-12, 1e-5)));
            assert_true(fabs(a[3]) <= amp * THESIS_A / THESIS_R * (1 + TOL(1e-12, 1e-5)));
            /* theta = amp sin(phi), sin(phi) the component along the start tangent b */
            double want = 0;
            for (int s = 0; s < g_c.nseg; s += 2) {
                double t0, t1;
                seg_window(&g_c, s, &t0, &t1);
                if (t > t0 && t < t1) {
                    const real *bb = g_c.pass[s].b;
                    want = amp * (x[0] * (double)bb[0] + x[1] * (double)bb[1] + x[2] * (double)bb[2]) / THESIS_R;
                }
            }
            assert_close(x[3], want, TOL(1e-12, 1e-5));
        }
        assert_close(peak, amp, 1e-5);
        assert_true(peak <= amp * (1 + TOL(1e-15, 1e-6)));
    }
}

static void test_repeat_and_joins(void **state)
{
    (void)state;
    /* one full circle played twice: the second pass starts where the first ended */
    lindy_traj_circle_cfg_t cfg = thesis_cfg(LINDY_TRAJ_CIRCLE_FULL);
    cfg.nplane = 1;
    make(&g_c, &cfg);
    double once = duration(&g_c);
    cfg.repeat = 2;
    make(&g_c2, &cfg);
    double arc = (double)g_c2.pass[0].prof.t_end_s, ta = (double)g_c2.approach.prof.t_end_s;
    assert_close((double)g_c2.wrap.prof.t_end_s, 0, 0);
    assert_close(duration(&g_c2), once + arc, TOL(1e-15, 1e-6));
    for (int i = 0; i <= 400; i++) {
        double t = ta + arc * i / 400, x[4], v[4], a[4], y[4], w[4], b[4];
        at(&g_c2, t, x, v, a);
        at(&g_c2, t + arc, y, w, b);
        assert_true(test_maxabs_diff(x, y, 4) <= TOL(1e-15, 1e-6));
        assert_true(test_maxabs_diff(v, w, 4) <= TOL(1e-13, 1e-4));
    }
    /* half-circles played again return along a diameter between passes */
    cfg.kind = LINDY_TRAJ_CIRCLE_HALF;
    cfg.repeat = 3;
    make(&g_c2, &cfg);
    assert_true(g_c2.wrap.prof.t_end_s > 0);
    assert_close((double)g_c2.wrap.prof.dist_m, 0.2, TOL(1e-15, 1e-7));
    double ts = ta + (double)g_c2.t_pass_s, x[4], v[4], a[4];
    at(&g_c2, ts + (double)g_c2.wrap.prof.t_end_s / 2, x, v, a);
    assert_close(test_norm(x, 3), 0, TOL(1e-15, 1e-7)); /* half-way back, through the centre */
    assert_close(duration(&g_c2), ta + 3 * (double)g_c2.t_pass_s + 2 * (double)g_c2.wrap.prof.t_end_s +
                                      (double)g_c2.ret.prof.t_end_s, TOL(1e-14, 1e-6));
    check_derivatives(&g_c2);

    /* xz then yz: the look-ahead starts xz on +z, which yz shares */
    cfg = thesis_cfg(LINDY_TRAJ_CIRCLE_FULL);
    cfg.nplane = 2;
    cfg.plane[0] = LINDY_TRAJ_PLANE_XZ;
    cfg.plane[1] = LINDY_TRAJ_PLANE_YZ;
    make(&g_c, &cfg);
    assert_close((double)g_c.pass[1].prof.t_end_s, 0, 0);
    assert_close((double)g_c.pass[0].a[2], 1, 0);
    /* a plane listed again plays again */
    cfg.nplane = 4;
    cfg.plane[0] = cfg.plane[1] = cfg.plane[2] = LINDY_TRAJ_PLANE_XY;
    cfg.plane[3] = LINDY_TRAJ_PLANE_YZ;
    make(&g_c, &cfg);
    assert_int_equal(g_c.nseg, 7);
    /* the look-ahead sees one arc ahead only: the last xy arc has no start on y left */
    assert_close((double)g_c.pass[1].prof.t_end_s + (double)g_c.pass[3].prof.t_end_s, 0, 0);
    assert_close((double)g_c.pass[5].prof.dist_m, THESIS_R * sqrt(2), TOL(1e-15, 1e-7));
    check_derivatives(&g_c);
}

//---------------------------------- bad inputs ---------------------------------

static void expect_init(lindy_traj_circle_cfg_t cfg, int want)
{
    int rc;
    make(&g_c2, &(lindy_traj_circle_cfg_t){ 0, (real)0.2, 1, { 0 }, 0, { 0, 0, 0 }, 1, 1, 0, 1 });
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_init(&g_c2, &cfg));
    assert_int_equal(rc, want);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(x, NULL, NULL, &g_c2, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(duration(&g_c2), 0, 0);
}

static void test_bad_inputs(void **state)
{
    (void)state;
    const real nan = (real)NAN, inf = (real)INFINITY;
    lindy_traj_circle_cfg_t ok = thesis_cfg(LINDY_TRAJ_CIRCLE_FULL), cfg;
    int rc;
#define BAD(field, value, code) do { cfg = ok; cfg.field = (value); expect_init(cfg, (code)); } while (0)
    BAD(size_m, nan, LINDY_ERR_NONFINITE);
    BAD(size_m, inf, LINDY_ERR_NONFINITE);
    BAD(rotate_x_deg, nan, LINDY_ERR_NONFINITE);
    BAD(offset_m[2], inf, LINDY_ERR_NONFINITE);
    BAD(peak_speed_mps, nan, LINDY_ERR_NONFINITE);
    BAD(peak_accel_mps2, inf, LINDY_ERR_NONFINITE);
    BAD(theta_amp_rad, nan, LINDY_ERR_NONFINITE);
    BAD(kind, 2, LINDY_ERR_ARG);
    BAD(kind, -1, LINDY_ERR_ARG);
    BAD(size_m, 0, LINDY_ERR_ARG);
    BAD(size_m, (real)-0.2, LINDY_ERR_ARG);
    BAD(peak_speed_mps, 0, LINDY_ERR_ARG);
    BAD(peak_accel_mps2, -1, LINDY_ERR_ARG);
    BAD(nplane, 0, LINDY_ERR_ARG);
    BAD(nplane, LINDY_TRAJ_CIRCLE_MAX_PLANES + 1, LINDY_ERR_CAPACITY);
    BAD(plane[1], 3, LINDY_ERR_ARG);
    BAD(plane[2], -1, LINDY_ERR_ARG);
    BAD(repeat, 0, LINDY_ERR_ARG);
    BAD(repeat, LINDY_TRAJ_CIRCLE_MAX_REPEAT + 1, LINDY_ERR_CAPACITY);
    /* a duration that overflows the scalar type */
#undef BAD
    cfg = ok;
    cfg.size_m = (real)TOL(1e300, 1e38);
    cfg.peak_speed_mps = (real)TOL(1e-300, 1e-30);
    expect_init(cfg, LINDY_ERR_ARG);
    /* plane codes past nplane are not read */
    cfg = ok;
    cfg.nplane = 1;
    cfg.plane[1] = 99;
    make(&g_c, &cfg);

    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_init(NULL, &ok));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_init(&g_c2, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(duration(&g_c2), 0, 0);
    assert_close(duration(NULL), 0, 0);

    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(x, NULL, NULL, &g_c, nan));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(NULL, NULL, NULL, &g_c, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(x, NULL, NULL, NULL, 0));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(x, NULL, NULL, &g_c, 0.1f));
    assert_int_equal(rc, LINDY_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_thesis_rest_and_duration),
        cmocka_unit_test(test_thesis_arcs_on_planes),
        cmocka_unit_test(test_thesis_limits),
        cmocka_unit_test(test_other_limits),
        cmocka_unit_test(test_finite_differences),
        cmocka_unit_test(test_continuity),
        cmocka_unit_test(test_rotate_and_offset),
        cmocka_unit_test(test_theta),
        cmocka_unit_test(test_repeat_and_joins),
        cmocka_unit_test(test_bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
