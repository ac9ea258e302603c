/* Tests of core/traj/traj: the scenario trajectory built from a parsed
 * [trajectory] section (DESIGN.md section 5).
 *
 * Every type runs through the same sampled check, every 0.1 ms: speed and
 * acceleration (and, for waypoints, the jerk by differences) within the
 * spec's limits, derivatives by central differences away from the instants
 * where a segment or ramp starts or ends, and rest on the expected start and
 * end poses, computed here from the spec. circle, halfcircle and the thesis
 * square must equal home + the direct circle.h / profile.h evaluation bit for
 * bit; rotation and offset must act as a rigid motion about home + offset for
 * every type; bad specs must be rejected with a reason naming the key.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "traj/traj.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define TEST_PI 3.14159265358979323846
#define H 1e-4       /* sampling step, s */
#define LIM_TOL 1e-9 /* relative allowance on every limit */
#define FD_TOL 1e-5  /* central differences, relative to the limit of the component */
#define MAX_SW 2048

typedef lindy_real_t real;

static const real k_home[4] = { 0, 0, (real)-0.8903, (real)0.1 }; /* Quattro home, a turned tool */
static lindy_traj_t g_t, g_t2;
static lindy_traj_spec_t g_s;

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) fail_msg("got %.15g, want %.15g (tol %.3g)", got, want, tol);
}

static void init_ok(lindy_traj_t *t, const lindy_traj_spec_t *s)
{
    int rc;
    const char *why = NULL;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_init(t, s, k_home, &why));
    if (rc != LINDY_OK) fail_msg("init of %s failed: %s", lindy_traj_type_name(s->type), why ? why : "(none)");
    assert_string_equal(why, "ok");
}

static void ev(const lindy_traj_t *t, double time, double x[4], double v[4], double a[4])
{
    real xr[4], vr[4], ar[4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(t, (real)time, xr, vr, ar));
    assert_int_equal(rc, LINDY_OK);
    for (int k = 0; k < 4; k++) {
        x[k] = (double)xr[k];
        v[k] = (double)vr[k];
        a[k] = (double)ar[k];
    }
}

static double dur(const lindy_traj_t *t)
{
    double d;
    LINDY_ASSERT_NO_ALLOC(d = (double)lindy_traj_duration(t));
    return d;
}

/** A spec of each type, as a scenario would write it. */
static lindy_traj_spec_t spec_of(int type)
{
    lindy_traj_spec_t s;
    LINDY_ASSERT_NO_ALLOC(lindy_traj_spec_defaults(&s));
    s.type = type;
    s.offset_m[0] = (real)0.01;
    s.offset_m[2] = (real)-0.02;
    if (type == LINDY_TRAJ_TYPE_CIRCLE || type == LINDY_TRAJ_TYPE_HALFCIRCLE) s.theta_amp_rad = (real)0.3;
    if (type == LINDY_TRAJ_TYPE_SQUARE) { /* thesis 4.1.4 */
        s.size_m = (real)0.08;
        s.nplane = 1;
        s.rotate_x_deg = 60;
        s.peak_speed_mps = (real)0.25;
        s.peak_accel_mps2 = 1;
    }
    if (type == LINDY_TRAJ_TYPE_LISSAJOUS) {
        s.theta_amp_rad = (real)0.3;
        s.rotate_x_deg = 20;
        s.repeat = 2;
    }
    if (type == LINDY_TRAJ_TYPE_WAYPOINTS) {
        const double w[5][4] = { { 0, 0, 0, 0 },
                                 { 0.1, 0, 0, 0 },
                                 { 0.1, 0, 0, 0.4 },
                                 { 0.05, 0.05, -0.1, -0.2 },
                                 { 0, 0.02, 0, 0 } };
        s.nwaypoint = 5;
        for (int i = 0; i < 5; i++) for (int k = 0; k < 4; k++) s.waypoint[i][k] = (real)w[i][k];
        s.rotate_x_deg = -30;
        s.repeat = 2;
    }
    if (type == LINDY_TRAJ_TYPE_HOLD) s.hold_s = (real)0.5;
    return s;
}

/** home + offset + R_x(rot) p for a spec, theta at home + p[3]. */
static void place(double r[4], const lindy_traj_spec_t *s, const double p[4])
{
    double rot = (double)s->rotate_x_deg * TEST_PI / 180, c = cos(rot), sn = sin(rot);
    r[0] = (double)k_home[0] + (double)s->offset_m[0] + p[0];
    r[1] = (double)k_home[1] + (double)s->offset_m[1] + c * p[1] - sn * p[2];
    r[2] = (double)k_home[2] + (double)s->offset_m[2] + sn * p[1] + c * p[2];
    r[3] = (double)k_home[3] + p[3];
}

/** Start and end poses the spec asks for (traj.h). */
static void expected_ends(const lindy_traj_spec_t *s, double start[4], double end[4])
{
    double p0[4] = { 0, 0, 0, 0 }, p1[4] = { 0, 0, 0, 0 };
    if (s->type == LINDY_TRAJ_TYPE_SQUARE) {
        p0[0] = p1[0] = -(double)s->size_m / 2; /* corner (-h, -h) of the xy square */
        p0[1] = p1[1] = -(double)s->size_m / 2;
    }
    if (s->type == LINDY_TRAJ_TYPE_WAYPOINTS)
        for (int k = 0; k < 4; k++) {
            p0[k] = (double)s->waypoint[0][k];
            p1[k] = (double)s->waypoint[s->nwaypoint - 1][k];
        }
    place(start, s, p0);
    place(end, s, p1);
}

//---------------------------------- joints --------------------------------------

static int add4(double *ts, int n, double t0, double tr, double te)
{
    double add[4] = { t0, t0 + tr, t0 + te - tr, t0 + te };
    for (int k = 0; k < 4 && n < MAX_SW; k++) ts[n++] = add[k];
    return n;
}

static int add_law(double *ts, int n, const lindy_traj_scurve_t *p, double t0)
{
    double tj = p->t_jerk_s, ta = p->t_acc_s, te = p->t_end_s;
    double add[8] = { 0, tj, ta - tj, ta, te - ta, te - ta + tj, te - tj, te };
    for (int k = 0; k < 8 && n < MAX_SW; k++) ts[n++] = t0 + add[k];
    return n;
}

/** Instants where a segment or a ramp of the planned motion starts or ends. */
static int joints(const lindy_traj_t *t, double *ts)
{
    int n = 0;
    if (t->type == LINDY_TRAJ_TYPE_CIRCLE || t->type == LINDY_TRAJ_TYPE_HALFCIRCLE) {
        const lindy_traj_circle_t *c = &t->u.circle;
        n = add4(ts, n, 0, c->approach.prof.t_ramp_s, c->approach.prof.t_end_s);
        double period = c->t_pass_s + c->wrap.prof.t_end_s;
        for (int p = 0; p < c->repeat; p++) {
            double tp = c->approach.prof.t_end_s + p * period;
            for (int i = 0; i < c->nseg; i++)
                n = add4(ts, n, tp + c->pass[i].t_start_s, c->pass[i].prof.t_ramp_s, c->pass[i].prof.t_end_s);
            const lindy_traj_cosramp_t *after = p + 1 < c->repeat ? &c->wrap.prof : &c->ret.prof;
            n = add4(ts, n, tp + c->t_pass_s, after->t_ramp_s, after->t_end_s);
        }
    } else if (t->type == LINDY_TRAJ_TYPE_SQUARE) {
        const lindy_traj_path_t *q = &t->u.square;
        for (int p = 0; p < t->repeat; p++)
            for (int i = 0; i + 1 < q->npoint; i++)
                n = add4(ts, n, p * q->t_end_s + q->t_start_s[i], q->cseg[i].t_ramp_s, q->cseg[i].t_end_s);
    } else if (t->type == LINDY_TRAJ_TYPE_LISSAJOUS) {
        n = add4(ts, n, 0, t->u.lissajous.t_ramp_s, t->u.lissajous.t_end_s);
    } else if (t->type == LINDY_TRAJ_TYPE_WAYPOINTS) {
        const lindy_traj_waypoints_t *w = &t->u.waypoints;
        double cycle = w->t_pass_s + w->ret.law.t_end_s;
        for (int p = 0; p < w->repeat; p++) {
            for (int i = 0; i < w->nseg; i++) n = add_law(ts, n, &w->seg[i].law, p * cycle + w->seg[i].t_start_s);
            n = add_law(ts, n, &w->ret.law, p * cycle + w->t_pass_s);
        }
    }
    return n;
}

//---------------------------------- the sampled check ---------------------------

static void check_motion(const lindy_traj_t *t, const lindy_traj_spec_t *s)
{
    double ts[MAX_SW];
    int ns = joints(t, ts), jerk_limited = s->type == LINDY_TRAJ_TYPE_WAYPOINTS;
    const double lim[6] = { (double)s->peak_speed_mps,    (double)s->peak_accel_mps2,    (double)s->jerk_mps3,
                            (double)s->theta_speed_radps, (double)s->theta_accel_radps2, (double)s->theta_jerk_radps3 };
    double T = dur(t), x[4], v[4], a[4], xp[4], vp[4], ap[4], xm[4], vm[4], am[4], peak[6] = { 0 }, fd[2] = { 0, 0 };
    int n = (int)(T / H) + 100, checked = 0;
    for (int i = -100; i <= n; i++) {
        double time = i * H, jk[4];
        ev(t, time, x, v, a);
        ev(t, time + H, xp, vp, ap);
        ev(t, time - H, xm, vm, am);
        for (int k = 0; k < 4; k++) jk[k] = (ap[k] - am[k]) / (2 * H);
        double mag[6] = { test_norm(v, 3), test_norm(a, 3), test_norm(jk, 3), fabs(v[3]), fabs(a[3]), fabs(jk[3]) };
        for (int k = 0; k < 6; k++) {
            peak[k] = fmax(peak[k], mag[k]);
            if ((k % 3 != 2 || jerk_limited) && !(mag[k] <= lim[k] * (1 + LIM_TOL)))
                fail_msg("%s t=%g: limit %d exceeded: %.15g > %g", lindy_traj_type_name(s->type), time, k, mag[k],
                         lim[k]);
        }
        int near = 0;
        for (int k = 0; k < ns && !near; k++) near = fabs(time - ts[k]) <= 1.01 * H;
        if (near || time <= 0 || time >= T) continue;
        for (int k = 0; k < 4; k++) {
            double sv = k < 3 ? lim[0] : lim[3], sa = k < 3 ? lim[1] : lim[4];
            fd[0] = fmax(fd[0], fabs((xp[k] - xm[k]) / (2 * H) - v[k]) / sv);
            fd[1] = fmax(fd[1], fabs((vp[k] - vm[k]) / (2 * H) - a[k]) / sa);
        }
        checked++;
    }
    print_message("%-10s T %.6f s: peaks |v| %.9g |a| %.9g |j| %.6g theta %.6g %.6g %.6g; fd rel %.2g %.2g\n",
                  lindy_traj_type_name(s->type), T, peak[0], peak[1], peak[2], peak[3], peak[4], peak[5], fd[0], fd[1]);
    if (!(fd[0] <= FD_TOL && fd[1] <= FD_TOL)) fail_msg("derivatives off their differences: %g %g", fd[0], fd[1]);
    if (T > 0) assert_true(checked > (int)(T / H) / 2);

    double start[4], end[4];
    expected_ends(s, start, end);
    const double at[4] = { -1, 0, T, T + 1 };
    for (int i = 0; i < 4; i++) {
        ev(t, at[i], x, v, a);
        if (test_maxabs_diff(x, i < 2 ? start : end, 4) > 1e-12)
            fail_msg("%s: not on the expected %s pose at t=%g", lindy_traj_type_name(s->type),
                     i < 2 ? "start" : "end", at[i]);
        assert_true(test_norm(v, 4) <= 1e-12 && test_norm(a, 4) <= 1e-9);
    }
}

static void test_every_type(void **state)
{
    (void)state;
    for (int type = LINDY_TRAJ_TYPE_CIRCLE; type <= LINDY_TRAJ_TYPE_HOLD; type++) {
        g_s = spec_of(type);
        init_ok(&g_t, &g_s);
        check_motion(&g_t, &g_s);
    }
    /* the hold lasts hold_s, on home + offset */
    g_s = spec_of(LINDY_TRAJ_TYPE_HOLD);
    init_ok(&g_t, &g_s);
    assert_close(dur(&g_t), 0.5, 0);
    g_s.hold_s = 0;
    init_ok(&g_t, &g_s);
    assert_close(dur(&g_t), 0, 0);
}

//---------------------------------- the existing motions, bit for bit -----------

static void assert_same(const lindy_traj_t *t, double time, const real p[4], const real v[4], const real a[4])
{
    real x[4], xd[4], xdd[4], want[4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(t, (real)time, x, xd, xdd));
    assert_int_equal(rc, LINDY_OK);
    for (int k = 0; k < 4; k++) want[k] = k_home[k] + p[k];
    if (memcmp(x, want, sizeof x) || memcmp(xd, v, sizeof xd) || memcmp(xdd, a, sizeof xdd))
        fail_msg("t=%g: dispatcher differs from the direct evaluation", time);
}

static void test_bit_exact(void **state)
{
    (void)state;
    for (int variant = 0; variant < 4; variant++) {
        int type = variant % 2 ? LINDY_TRAJ_TYPE_HALFCIRCLE : LINDY_TRAJ_TYPE_CIRCLE;
        g_s = spec_of(type);
        if (variant >= 2) { /* the thesis motion itself: centred on home, no tool rotation */
            memset(g_s.offset_m, 0, sizeof g_s.offset_m);
            g_s.theta_amp_rad = 0;
        } else {
            g_s.rotate_x_deg = 35;
            g_s.repeat = 2;
        }
        init_ok(&g_t, &g_s);
        /* as sim/traj_source.c configures the thesis circles, with this variant's options */
        lindy_traj_circle_cfg_t cfg = {
            .kind = type == LINDY_TRAJ_TYPE_HALFCIRCLE ? LINDY_TRAJ_CIRCLE_HALF : LINDY_TRAJ_CIRCLE_FULL,
            .size_m = (real)0.2,
            .nplane = 3,
            .plane = { LINDY_TRAJ_PLANE_XY, LINDY_TRAJ_PLANE_XZ, LINDY_TRAJ_PLANE_YZ },
            .rotate_x_deg = g_s.rotate_x_deg,
            .offset_m = { g_s.offset_m[0], g_s.offset_m[1], g_s.offset_m[2] },
            .peak_speed_mps = (real)2.0,
            .peak_accel_mps2 = (real)(4 * 9.81),
            .theta_amp_rad = g_s.theta_amp_rad,
            .repeat = g_s.repeat,
        };
        static lindy_traj_circle_t c;
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_init(&c, &cfg));
        assert_int_equal(rc, LINDY_OK);
        assert_true(dur(&g_t) == (double)lindy_traj_circle_duration(&c));
        for (int i = -10; i * H <= dur(&g_t) + 0.01; i++) {
            real p[4], v[4], a[4];
            LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_circle_eval(p, v, a, &c, (real)(i * H)));
            assert_int_equal(rc, LINDY_OK);
            assert_same(&g_t, i * H, p, v, a);
        }
    }
    /* the thesis square as sim/traj_source.c plays it: half-cosine sides */
    g_s = spec_of(LINDY_TRAJ_TYPE_SQUARE);
    memset(g_s.offset_m, 0, sizeof g_s.offset_m);
    init_ok(&g_t, &g_s);
    static lindy_traj_path_t q;
    const real centre[3] = { 0, 0, 0 };
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_square_shaped(&q, (real)0.08, (real)0.25, (real)1.0, (real)60.0, centre,
                                                        LINDY_TRAJ_COSINE));
    assert_int_equal(rc, LINDY_OK);
    assert_true(dur(&g_t) == (double)lindy_traj_path_duration(&q));
    for (int i = -10; i * H <= dur(&g_t) + 0.01; i++) {
        real p[4] = { 0, 0, 0, 0 }, v[4] = { 0, 0, 0, 0 }, a[4] = { 0, 0, 0, 0 };
        LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_path_eval(p, v, a, &q, (real)(i * H)));
        assert_int_equal(rc, LINDY_OK);
        assert_same(&g_t, i * H, p, v, a);
    }
}

//---------------------------------- rotation, offset, repeat --------------------

/* x_B - home - o = R_x(rot) (x_A - home) with A unrotated around home, B turned and moved. */
static void test_rotate_and_offset(void **state)
{
    (void)state;
    const int types[5] = { LINDY_TRAJ_TYPE_CIRCLE, LINDY_TRAJ_TYPE_SQUARE, LINDY_TRAJ_TYPE_LISSAJOUS,
                           LINDY_TRAJ_TYPE_WAYPOINTS, LINDY_TRAJ_TYPE_HOLD };
    const double off[3] = { 0.02, -0.03, 0.04 }, rot = 35;
    for (int i = 0; i < 5; i++) {
        lindy_traj_spec_t a = spec_of(types[i]), b;
        memset(a.offset_m, 0, sizeof a.offset_m);
        a.rotate_x_deg = 0;
        a.repeat = 1;
        if (types[i] == LINDY_TRAJ_TYPE_SQUARE) { /* several planes: the general corner layout */
            a.nplane = 3;
            a.plane[0] = LINDY_TRAJ_PLANE_XZ;
            a.plane[1] = LINDY_TRAJ_PLANE_YZ;
            a.plane[2] = LINDY_TRAJ_PLANE_XY;
        }
        b = a;
        b.rotate_x_deg = (real)rot;
        for (int k = 0; k < 3; k++) b.offset_m[k] = (real)off[k];
        init_ok(&g_t, &a);
        init_ok(&g_t2, &b);
        double T = dur(&g_t), c = cos(rot * TEST_PI / 180), s = sin(rot * TEST_PI / 180);
        assert_close(dur(&g_t2), T, 1e-12 * fmax(T, 1));
        for (int j = -5; j <= 2005; j++) {
            double t = T * j / 2000 + (types[i] == LINDY_TRAJ_TYPE_HOLD ? 0.001 * j : 0);
            double xa[4], va[4], aa[4], xb[4], vb[4], ab[4];
            ev(&g_t, t, xa, va, aa);
            ev(&g_t2, t, xb, vb, ab);
            for (int k = 0; k < 3; k++) xa[k] -= (double)k_home[k];
            const double *in[3] = { xa, va, aa }, *out[3] = { xb, vb, ab };
            for (int q = 0; q < 3; q++) {
                double want[4] = { in[q][0], c * in[q][1] - s * in[q][2], s * in[q][1] + c * in[q][2], in[q][3] };
                if (q == 0) for (int k = 0; k < 3; k++) want[k] += (double)k_home[k] + off[k];
                double tol = q == 0 ? 1e-12 : q == 1 ? 1e-10 : 1e-8;
                if (test_maxabs_diff(out[q], want, 4) > tol)
                    fail_msg("%s t=%g: derivative %d off the rigid motion by %g", lindy_traj_type_name(types[i]), t, q,
                             test_maxabs_diff(out[q], want, 4));
            }
        }
    }
}

static void test_square_planes_and_repeat(void **state)
{
    (void)state;
    g_s = spec_of(LINDY_TRAJ_TYPE_SQUARE);
    g_s.nplane = 3; /* xy xz yz */
    g_s.plane[0] = LINDY_TRAJ_PLANE_XY;
    g_s.plane[1] = LINDY_TRAJ_PLANE_XZ;
    g_s.plane[2] = LINDY_TRAJ_PLANE_YZ;
    g_s.repeat = 2;
    init_ok(&g_t, &g_s);
    const lindy_traj_path_t *q = &g_t.u.square;
    assert_int_equal(q->npoint, 16);
    const double uv[5][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 }, { -1, -1 } };
    const int axes[3][2] = { { 0, 1 }, { 0, 2 }, { 1, 2 } };
    double h = (double)g_s.size_m / 2, x[4], v[4], a[4], want[4];
    for (int i = 0; i < 16; i++) {
        double p[4] = { 0, 0, 0, 0 };
        if (i < 15) {
            p[axes[i / 5][0]] = h * uv[i % 5][0];
            p[axes[i / 5][1]] = h * uv[i % 5][1];
        } else {
            p[0] = p[1] = -h; /* closed: back on the first corner */
        }
        place(want, &g_s, p);
        ev(&g_t, i < 15 ? q->t_start_s[i] : q->t_end_s, x, v, a);
        if (test_maxabs_diff(x, want, 4) > 1e-15) fail_msg("corner %d off by %g", i, test_maxabs_diff(x, want, 4));
        assert_true(test_norm(v, 4) <= 1e-15);
    }
    double P = q->t_end_s, y[4], w[4], b[4];
    assert_close(dur(&g_t), 2 * P, 1e-15);
    for (int i = 0; i <= 3000; i++) {
        double t = P * i / 3000;
        ev(&g_t, t, x, v, a);
        ev(&g_t, t + P, y, w, b);
        assert_true(test_maxabs_diff(x, y, 4) <= 1e-12 && test_maxabs_diff(v, w, 4) <= 1e-10);
    }
    check_motion(&g_t, &g_s);
}

//---------------------------------- names and defaults --------------------------

static void test_defaults_and_names(void **state)
{
    (void)state;
    lindy_traj_spec_t s;
    memset(&s, 0x5a, sizeof s);
    LINDY_ASSERT_NO_ALLOC(lindy_traj_spec_defaults(&s));
    assert_int_equal(s.type, LINDY_TRAJ_TYPE_CIRCLE);
    assert_close(s.size_m, 0.2, 1e-7);
    assert_int_equal(s.nplane, 3);
    assert_int_equal(s.plane[0], LINDY_TRAJ_PLANE_XY);
    assert_int_equal(s.plane[1], LINDY_TRAJ_PLANE_XZ);
    assert_int_equal(s.plane[2], LINDY_TRAJ_PLANE_YZ);
    assert_close(s.rotate_x_deg, 0, 0);
    for (int k = 0; k < 3; k++) assert_close(s.offset_m[k], 0, 0);
    assert_close(s.peak_speed_mps, 2.0, 0);
    assert_close(s.peak_accel_mps2, 39.24, 1e-6);
    assert_close(s.theta_amp_rad, 0, 0);
    assert_int_equal(s.freq_ratio[0], 1);
    assert_int_equal(s.freq_ratio[1], 2);
    assert_int_equal(s.nwaypoint, 0);
    assert_int_equal(s.repeat, 1);
    assert_close(s.jerk_mps3, 39.24 / 0.01, 1e-3); /* peak acceleration in 10 ms */
    assert_close(s.theta_speed_radps, 10, 0);
    assert_close(s.theta_accel_radps2, 200, 0);
    assert_close(s.theta_jerk_radps3, 200 / 0.01, 1e-3);
    assert_close(s.hold_s, 0, 0);
    init_ok(&g_t, &s); /* the defaults are a valid spec: the thesis circle */
    LINDY_ASSERT_NO_ALLOC(lindy_traj_spec_defaults(NULL));

    const char *types[6] = { "circle", "halfcircle", "square", "lissajous", "waypoints", "hold" };
    for (int i = 0; i < 6; i++) {
        int code;
        LINDY_ASSERT_NO_ALLOC(code = lindy_traj_type_from_name(types[i]));
        assert_int_equal(code, i);
        assert_string_equal(lindy_traj_type_name(code), types[i]);
    }
    const char *planes[3] = { "xy", "xz", "yz" };
    for (int i = 0; i < 3; i++) {
        assert_int_equal(lindy_traj_plane_from_name(planes[i]), i);
        assert_string_equal(lindy_traj_plane_name(i), planes[i]);
    }
    const char *bad[] = { "Circle", "", "circles", "zx", "unknown", "hold " };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(lindy_traj_type_from_name(bad[i]), -1);
        assert_int_equal(lindy_traj_plane_from_name(bad[i]), -1);
    }
    assert_int_equal(lindy_traj_type_from_name(NULL), -1);
    assert_int_equal(lindy_traj_plane_from_name(NULL), -1);
    assert_string_equal(lindy_traj_type_name(6), "unknown");
    assert_string_equal(lindy_traj_type_name(-1), "unknown");
    assert_string_equal(lindy_traj_plane_name(3), "unknown");
}

//---------------------------------- bad specs ----------------------------------

static void expect_bad(const lindy_traj_spec_t *s, const real *home, const char *prefix)
{
    int rc;
    const char *why = NULL;
    init_ok(&g_t2, &g_s); /* a usable trajectory, to see the rejection mark it unusable */
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_init(&g_t2, s, home, &why));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_non_null(why);
    if (strncmp(why, prefix, strlen(prefix)) != 0) fail_msg("reason '%s' does not start with '%s'", why, prefix);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(&g_t2, 0, x, NULL, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_close(dur(&g_t2), 0, 0);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_init(&g_t2, s, home, NULL)); /* why is optional */
    assert_int_equal(rc, LINDY_ERR_ARG);
}

static void test_bad_specs(void **state)
{
    (void)state;
    const real nan = (real)NAN, inf = (real)INFINITY;
    g_s = spec_of(LINDY_TRAJ_TYPE_CIRCLE);
    lindy_traj_spec_t c, wp = spec_of(LINDY_TRAJ_TYPE_WAYPOINTS), base = g_s;
#define BAD(from, stmt, prefix) do { c = (from); stmt; expect_bad(&c, k_home, prefix); } while (0)
    BAD(wp, c.nwaypoint = 1, "waypoints: fewer than 2");
    BAD(wp, c.nwaypoint = 0, "waypoints: fewer than 2");
    BAD(wp, c.nwaypoint = LINDY_TRAJ_MAX_WAYPOINTS + 1, "waypoints: more than 32");
    BAD(base, c.nwaypoint = LINDY_TRAJ_MAX_WAYPOINTS + 1, "waypoints: more than 32");
    BAD(wp, c.nwaypoint = -1, "waypoints: negative count");
    BAD(wp, c.waypoint[3][2] = nan, "waypoints: a value is not finite");
    BAD(wp, for (int i = 1; i < 5; i++) memcpy(c.waypoint[i], c.waypoint[0], sizeof c.waypoint[0]),
        "waypoints: all points coincide");
    BAD(base, c.size_m = nan, "size_m: not finite");
    BAD(base, c.size_m = 0, "size_m: must be > 0");
    BAD(base, c.size_m = (real)-0.2, "size_m: must be > 0");
    BAD(base, c.offset_m[1] = nan, "offset_m");
    BAD(base, c.rotate_x_deg = inf, "rotate_x_deg");
    BAD(base, c.theta_amp_rad = nan, "theta_amp_rad");
    BAD(base, c.peak_speed_mps = -2, "peak_speed_mps");
    BAD(base, c.peak_speed_mps = nan, "peak_speed_mps");
    BAD(base, c.peak_accel_mps2 = 0, "peak_accel_mps2");
    BAD(wp, c.jerk_mps3 = -1, "jerk_mps3");
    BAD(base, c.theta_speed_radps = 0, "theta_speed_radps");
    BAD(base, c.theta_accel_radps2 = inf, "theta_accel_radps2");
    BAD(base, c.theta_jerk_radps3 = -5, "theta_jerk_radps3");
    BAD(base, c.hold_s = -1, "hold_s");
    BAD(base, c.hold_s = nan, "hold_s");
    BAD(base, c.plane[1] = 7, "planes: unknown plane code");
    BAD(base, c.plane[2] = -1, "planes: unknown plane code");
    /* checked whatever the type */
    BAD(spec_of(LINDY_TRAJ_TYPE_LISSAJOUS), c.plane[0] = 9, "planes: unknown plane code");
    BAD(base, c.nplane = 0, "planes: none listed");
    BAD(base, c.nplane = LINDY_TRAJ_MAX_PLANES + 1, "planes: more than 6");
    BAD(spec_of(LINDY_TRAJ_TYPE_SQUARE), c.nplane = 4, "planes: at most 3 for square");
    BAD(base, c.type = 6, "type: unknown");
    BAD(base, c.type = -1, "type: unknown");
    BAD(base, c.freq_ratio[0] = 0, "freq_ratio");
    BAD(base, c.freq_ratio[1] = 17, "freq_ratio");
    BAD(base, c.repeat = 0, "repeat");
    BAD(base, c.repeat = LINDY_TRAJ_MAX_REPEAT + 1, "repeat");
    /* circle.h: |theta-dot| <= 1.0 * 1.98 / 0.1 = 19.8 rad/s > 10 */
    BAD(base, c.theta_amp_rad = 1, "theta_amp_rad: the circle turns faster than theta_speed_radps");
    BAD(base, (c.theta_amp_rad = (real)0.3, c.theta_accel_radps2 = 100), "theta_amp_rad");
#undef BAD
    real home[4] = { 0, 0, (real)-0.89, 0 };
    home[2] = nan;
    expect_bad(&base, home, "home pose: not finite");
    expect_bad(&base, NULL, "trajectory: NULL argument");
    expect_bad(NULL, k_home, "trajectory: NULL argument");
    int rc;
    const char *why = NULL;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_init(NULL, &base, k_home, &why));
    assert_int_equal(rc, LINDY_ERR_ARG);
    assert_string_equal(why, "trajectory: NULL argument");

    init_ok(&g_t, &base);
    real x[4];
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(&g_t, nan, x, NULL, NULL));
    assert_int_equal(rc, LINDY_ERR_NONFINITE);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(&g_t, 0, NULL, NULL, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(NULL, 0, x, NULL, NULL));
    assert_int_equal(rc, LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_traj_eval(&g_t, (real)INFINITY, x, NULL, NULL));
    assert_int_equal(rc, LINDY_OK);
    assert_close(dur(NULL), 0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_and_names), cmocka_unit_test(test_every_type),
        cmocka_unit_test(test_bit_exact),          cmocka_unit_test(test_rotate_and_offset),
        cmocka_unit_test(test_square_planes_and_repeat), cmocka_unit_test(test_bad_specs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
