/* Tests of core/ctrl/ctc.c: the versatile computed-torque control law on the
 * Quattro in its five control spaces, its saturation and its options.
 *
 * The laws are checked against computations done here from the kinematics
 * and the IDM (not from the controller's own intermediate values): at the
 * reference every space gives the IDM torques of the reference state; the
 * pseudo-controls of LCS, JOINT and BS follow their equations; and on a
 * plant whose dynamics are the IDM's own (forward dynamics by differencing
 * the IDM in the acceleration, RK4) every space pulls a perturbed start onto
 * a moving reference like the error dynamics (3.66). The differential models
 * of BS and ES are tested in test_ctc_edge.c.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>
#include <time.h>

#include "ctrl/ctc.h"
#include "vision/observer.h"
#include "vision/rod.h"
#include "ctc_util.h"

static lindy_model_t g_m, g_delta;
static lindy_camera_t g_cam;
static lindy_ctc_t g_c;
static lindy_scratch_t g_scratch;
static lindy_kin_t g_k, g_kp, g_pk;
static lindy_idm_t g_idm;
static lindy_la_work_t g_w;
static lindy_ctc_edges_t g_e;

static const lindy_ctc_space_t k_spaces[LINDY_CTC_NSPACES] = { LINDY_CTC_LCS, LINDY_CTC_BS, LINDY_CTC_ES, LINDY_CTC_EE,
                                                              LINDY_CTC_JOINT };

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    if (lindy_model_init(&g_delta, &lindy_params_delta, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

static void init_space(const lindy_model_t *m, lindy_ctc_space_t s, double omega, double zeta)
{
    lindy_ctc_opts_t o;
    LINDY_ASSERT_NO_ALLOC(lindy_ctc_defaults(&o));
    o.space = s;
    o.omega_radps = (real)omega;
    o.zeta = (real)zeta;
    CALL_OK(lindy_ctc_init(&g_c, m, &g_cam, &o, &g_scratch));
}

static int step(const lindy_ctc_ref_t *r, const lindy_ctc_meas_t *ms, lindy_ctc_out_t *out)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_ctc_step(&g_c, r, ms, out));
    return rc;
}

/* IDM torques of a state, computed directly. */
static void idm_of(const lindy_model_t *m, const real *x, const real *xd, const real *xdd, double tau[4])
{
    CALL_OK(lindy_kin_state(m, x, xd, xdd, &g_k));
    CALL_OK(lindy_idm(m, &g_k, &g_idm, &g_w));
    to_d(tau, g_idm.tau, 4);
}

/* Measured state of a true motion: pose, velocity and the encoders. */
static void measure(const lindy_model_t *m, const real *x, const real *xd, lindy_ctc_meas_t *ms)
{
    const real zero[4] = { 0, 0, 0, 0 };
    memset(ms, 0, sizeof *ms);
    CALL_OK(lindy_kin_state(m, x, xd, zero, &g_pk));
    memcpy(ms->x, x, sizeof ms->x);
    memcpy(ms->xd, xd, sizeof ms->xd);
    memcpy(ms->q, g_pk.q, sizeof ms->q);
    memcpy(ms->qd, g_pk.qd, sizeof ms->qd);
}

static double min_cond(const lindy_kin_t *k)
{
    double c = 1;
    for (int i = 0; i < 4; i++) c = fmin(c, k->joint_cond[i]);
    return c;
}

//---------------------------------- at the reference ------------------------------

static void test_reference_gives_idm_torques(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 11);
    double worst[LINDY_CTC_NSPACES] = { 0 }, worst_acc = 0, worst_meas_edges = 0;
    for (int trial = 0; trial < 20; trial++) {
        lindy_ctc_ref_t r;
        lindy_ctc_meas_t ms;
        lindy_ctc_out_t out;
        random_state(&rng, &g_m, &r);
        double tau[4], lcs[4], xdd[4];
        idm_of(&g_m, r.x, r.xd, r.xdd, tau);
        to_d(xdd, r.xdd, 4);
        measure(&g_m, r.x, r.xd, &ms);
        for (int s = 0; s < LINDY_CTC_NSPACES; s++) {
            init_space(&g_m, k_spaces[s], 60, 1);
            assert_int_equal(step(&r, &ms, &out), LINDY_OK);
            assert_true(out.err_norm < 1e-12);
            worst[s] = dmax(worst[s], rel(out.tau_idm, tau, 4, 1.0));
            worst_acc = dmax(worst_acc, rel(out.pose_acc, xdd, 4, 1.0));
            if (s == 0) to_d(lcs, out.tau_idm, 4);
            else assert_true(rel(out.tau_idm, lcs, 4, 1.0) < 1e-9); /* the spaces agree */
            if (k_spaces[s] != LINDY_CTC_ES) continue;
            /* measured edges of any scale and sign, with a varying scale, give the same torques */
            CALL_OK(lindy_ctc_edges(&g_m, &g_cam, &g_pk, &g_e, &g_w));
            ms.have_edges = 1;
            for (int ed = 0; ed < LINDY_CTC_NEDGE; ed++) {
                const double sc = test_rng_uniform(&rng, 0.5, 3.0) * (ed % 3 == 0 ? -1 : 1);
                const double scd = test_rng_uniform(&rng, -2.0, 2.0);
                for (int i = 3 * ed; i < 3 * ed + 3; i++) {
                    ms.edges[i] = (real)(sc * g_e.n[i]);
                    ms.edges_d[i] = (real)(sc * g_e.nd[i] + scd * g_e.n[i]);
                }
            }
            assert_int_equal(step(&r, &ms, &out), LINDY_OK);
            worst_meas_edges = dmax(worst_meas_edges, rel(out.tau_idm, tau, 4, 1.0));
            ms.have_edges = 0;
        }
    }
    for (int s = 0; s < LINDY_CTC_NSPACES; s++) {
        print_message("%-5s at the reference: |tau - IDM| / |IDM| worst %.2e\n", lindy_ctc_space_name(k_spaces[s]),
                      worst[s]);
        assert_true(worst[s] < 1e-9);
    }
    print_message("pose acceleration at the reference, worst relative %.2e; ES with rescaled measured edges %.2e\n",
                  worst_acc, worst_meas_edges);
    assert_true(worst_acc < 1e-9);
    assert_true(worst_meas_edges < 1e-9);
}

//---------------------------------- the pseudo-controls ---------------------------

static void test_lcs_joint_bs_laws(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 5);
    const double w = 45, z = 0.7, kp = w * w, kd = 2 * z * w;
    double worst_lcs = 0, worst_tau = 0, worst_joint = 0, worst_bs = 0;
    for (int trial = 0; trial < 10; trial++) {
        lindy_ctc_ref_t r;
        lindy_ctc_meas_t ms;
        lindy_ctc_out_t out, ee;
        random_state(&rng, &g_m, &r);
        real x[4], xd[4], wr[4];
        double want[27], tau[4];
        for (int j = 0; j < 4; j++) {
            x[j] = r.x[j] + (real)test_rng_uniform(&rng, -0.004, 0.004) * (j == 3 ? 5 : 1);
            xd[j] = r.xd[j] + (real)test_rng_uniform(&rng, -0.1, 0.1);
        }
        measure(&g_m, x, xd, &ms);
        /* LCS: omega = X*-ddot + Kp e + Kd e-dot, and the IDM at (X, X-dot, omega) */
        init_space(&g_m, LINDY_CTC_LCS, w, z);
        assert_int_equal(step(&r, &ms, &out), LINDY_OK);
        for (int j = 0; j < 4; j++) {
            want[j] = (double)r.xdd[j] + kp * ((double)r.x[j] - x[j]) + kd * ((double)r.xd[j] - xd[j]);
            wr[j] = (real)want[j];
        }
        worst_lcs = dmax(worst_lcs, rel(out.pose_acc, want, 4, 1.0));
        idm_of(&g_m, x, xd, wr, tau);
        worst_tau = dmax(worst_tau, rel(out.tau_idm, tau, 4, 1.0));
        /* EE is the LCS law */
        init_space(&g_m, LINDY_CTC_EE, w, z);
        assert_int_equal(step(&r, &ms, &ee), LINDY_OK);
        assert_memory_equal(ee.tau_idm, out.tau_idm, sizeof ee.tau_idm);
        /* JOINT: the commanded pose acceleration gives q-ddot = q*-ddot + Kp e_q + Kd e_q-dot, with
         * encoders that disagree slightly with the pose */
        for (int i = 0; i < 4; i++) {
            ms.q[i] += (real)test_rng_uniform(&rng, -1e-3, 1e-3);
            ms.qd[i] += (real)test_rng_uniform(&rng, -1e-2, 1e-2);
        }
        init_space(&g_m, LINDY_CTC_JOINT, w, z);
        assert_int_equal(step(&r, &ms, &out), LINDY_OK);
        CALL_OK(lindy_kin_state(&g_m, r.x, r.xd, r.xdd, &g_kp));
        CALL_OK(lindy_kin_state(&g_m, x, xd, out.pose_acc, &g_k));
        for (int i = 0; i < 4; i++)
            want[i] = (double)g_kp.qdd[i] + kp * ((double)g_kp.q[i] - ms.q[i]) + kd * ((double)g_kp.qd[i] - ms.qd[i]);
        worst_joint = dmax(worst_joint, rel(g_k.qdd, want, 4, 1.0));
        /* BS: omega over the 27 directions, gathered here from the elements */
        init_space(&g_m, LINDY_CTC_BS, w, z);
        assert_int_equal(step(&r, &ms, &out), LINDY_OK);
        assert_int_equal(out.ncv, 27);
        CALL_OK(lindy_kin_state(&g_m, x, xd, r.xdd, &g_k));
        for (int b = 0; b < 9; b++) {
            const int e = b < 4 ? g_m.leg_ke[b][0] : (b < 8 ? g_m.leg_ke[b - 4][1] : g_m.tool_ke);
            const lindy_ke_state_t *pr = &g_kp.ke[e], *pc = &g_k.ke[e];
            for (int i = 0; i < 3; i++)
                want[3 * b + i] = (double)pr->xdd[i] + kp * ((double)pr->x[i] - pc->x[i]) + kd * ((double)pr->xd[i] - pc->xd[i]);
        }
        worst_bs = dmax(worst_bs, rel(out.omega, want, 27, 1.0));
    }
    print_message("LCS omega worst %.2e, its IDM torques %.2e; JOINT q-ddot %.2e; BS omega %.2e\n", worst_lcs, worst_tau,
                  worst_joint, worst_bs);
    assert_true(worst_lcs < 1e-12);
    assert_true(worst_tau < 1e-12);
    assert_true(worst_joint < 1e-9);
    assert_true(worst_bs < 1e-12);
}

//---------------------------------- closed loop -----------------------------------

/* Forward dynamics of the IDM itself: Gamma = H X4-ddot + c is affine in the
 * acceleration, so c = IDM(X, X-dot, 0) and the columns of H are differences. */
static void plant_accel(const double x[4], const double v[4], const real tau[4], double a[4])
{
    real xr[4], vr[4], e[4] = { 0, 0, 0, 0 }, h[16], c[4], rhs[4], ar[4];
    for (int j = 0; j < 4; j++) {
        xr[j] = (real)x[j];
        vr[j] = (real)v[j];
    }
    CALL_OK(lindy_kin_state(&g_m, xr, vr, e, &g_pk));
    CALL_OK(lindy_idm(&g_m, &g_pk, &g_idm, &g_w));
    memcpy(c, g_idm.tau, sizeof c);
    for (int j = 0; j < 4; j++) {
        e[j] = 1;
        CALL_OK(lindy_kin_dkm2(&g_m, e, &g_pk));
        CALL_OK(lindy_idm(&g_m, &g_pk, &g_idm, &g_w));
        for (int i = 0; i < 4; i++) h[i * 4 + j] = g_idm.tau[i] - c[i];
        e[j] = 0;
    }
    for (int i = 0; i < 4; i++) rhs[i] = tau[i] - c[i];
    CALL_OK(lindy_la_solve(ar, h, rhs, 4, 0, &g_w, NULL));
    to_d(a, ar, 4);
}

/* One RK4 step of dt with the torque held. */
static void plant_step(double x[4], double v[4], const real tau[4], double dt)
{
    double kx[4][4], kv[4][4], xs[4], vs[4];
    const double cf[4] = { 0, 0.5, 0.5, 1 };
    for (int s = 0; s < 4; s++) {
        for (int j = 0; j < 4; j++) {
            xs[j] = x[j] + (s ? cf[s] * dt * kx[s - 1][j] : 0);
            vs[j] = v[j] + (s ? cf[s] * dt * kv[s - 1][j] : 0);
        }
        memcpy(kx[s], vs, sizeof vs);
        plant_accel(xs, vs, tau, kv[s]);
    }
    for (int j = 0; j < 4; j++) {
        x[j] += dt / 6 * (kx[0][j] + 2 * kx[1][j] + 2 * kx[2][j] + kx[3][j]);
        v[j] += dt / 6 * (kv[0][j] + 2 * kv[1][j] + 2 * kv[2][j] + kv[3][j]);
    }
}

/* Reference: a smooth 3-D motion with rotation around home. */
static void reference_at(double t, lindy_ctc_ref_t *r)
{
    static const double amp[4] = { 0.03, 0.02, 0.015, 0.15 }, f[4] = { 1.5, 2.0, 2.5, 1.0 }, ph[4] = { 0, 0.5, 1, 2 };
    for (int j = 0; j < 4; j++) {
        const double om = 2 * 3.14159265358979323846 * f[j], a = om * t + ph[j];
        r->x[j] = (real)(g_m.p.home[j] + amp[j] * sin(a));
        r->xd[j] = (real)(amp[j] * om * cos(a));
        r->xdd[j] = (real)(-amp[j] * om * om * sin(a));
    }
}

static void test_closed_loop_error_decay(void **state)
{
    (void)state;
    const double w = 60, dt = 0.002, off[4] = { 0.003, -0.002, 0.002, 0.02 }, e0p = test_norm(off, 3);
    const int ncycle = 50;
    for (int s = 0; s < LINDY_CTC_NSPACES; s++) {
        init_space(&g_m, k_spaces[s], w, 1);
        lindy_ctc_ref_t r;
        lindy_ctc_meas_t ms;
        lindy_ctc_out_t out;
        reference_at(0, &r);
        double x[4], v[4], worst_env = 0, ep = 0;
        long sat = 0;
        for (int j = 0; j < 4; j++) {
            x[j] = r.x[j] + off[j];
            v[j] = r.xd[j];
        }
        for (int k = 0; k < ncycle; k++) {
            const double t = k * dt;
            real xr[4], vr[4];
            for (int j = 0; j < 4; j++) {
                xr[j] = (real)x[j];
                vr[j] = (real)v[j];
            }
            reference_at(t, &r);
            measure(&g_m, xr, vr, &ms);
            assert_int_equal(step(&r, &ms, &out), LINDY_OK);
            sat += out.nsaturated;
            /* the error stays under the envelope of (3.66), e0 (1 + w t) e^-wt, up to the lag of the held torque */
            worst_env = dmax(worst_env, out.pos_err_m / e0p - (1 + w * t) * exp(-w * t));
            for (int sub = 0; sub < 2; sub++) plant_step(x, v, out.tau, dt / 2);
        }
        reference_at(ncycle * dt, &r);
        for (int j = 0; j < 3; j++) ep += (x[j] - r.x[j]) * (x[j] - r.x[j]);
        ep = sqrt(ep) / e0p;
        const double et = fabs(x[3] - r.x[3]) / fabs(off[3]), te = ncycle * dt, env = (1 + w * te) * exp(-w * te);
        print_message("%-5s closed loop: after %.2f s position error %.2f %% of the start, theta %.2f %% "
                      "((3.66): %.2f %%), worst excess over the envelope %.2f %%, %ld saturations\n",
                      lindy_ctc_space_name(k_spaces[s]), te, 100 * ep, 100 * et, 100 * env, 100 * worst_env, sat);
        assert_int_equal(sat, 0);
        assert_true(ep < 0.04 && et < 0.04);
        assert_true(worst_env < 0.01);
    }
}

//---------------------------------- saturation ------------------------------------

static void test_saturation(void **state)
{
    (void)state;
    lindy_ctc_opts_t o;
    LINDY_ASSERT_NO_ALLOC(lindy_ctc_defaults(&o));
    o.torque_scale = (real)0.5;
    o.torque_limit_nm[2] = 10;
    CALL_OK(lindy_ctc_init(&g_c, &g_m, &g_cam, &o, &g_scratch));
    const lindy_actuator_params_t *act = &g_m.p.leg[0].act;
    const double half = 0.5 * (double)act->peak_torque_nm * act->gear_ratio, lim[4] = { half, half, 10, half };
    for (int i = 0; i < 4; i++) assert_true(fabs(g_c.tau_max[i] - lim[i]) < 1e-12);
    lindy_ctc_ref_t r;
    lindy_ctc_meas_t ms;
    lindy_ctc_out_t out;
    reference_at(0.1, &r);
    /* errors growing to a huge one: each motor either passes unchanged or sits exactly on its limit */
    int mixed = 0, nsat = 0;
    long steps_sat = 0;
    for (int f = 1; f <= 20; f++) {
        const real g = (real)(f / 20.0);
        const real x[4] = { r.x[0] + g * (real)0.06, r.x[1] - g * (real)0.04, r.x[2] + g * (real)0.05,
                            r.x[3] - g * (real)0.3 };
        const real xd[4] = { g, -g, g, 2 * g };
        measure(&g_m, x, xd, &ms);
        assert_int_equal(step(&r, &ms, &out), LINDY_OK);
        nsat = 0;
        for (int i = 0; i < 4; i++) {
            const int over = fabs((double)out.tau_idm[i]) > lim[i];
            assert_true(fabs((double)out.tau[i]) <= lim[i]);
            assert_int_equal(out.saturated[i], over);
            if (over) assert_true((double)out.tau[i] == (out.tau_idm[i] > 0 ? lim[i] : -lim[i]));
            else assert_true(out.tau[i] == out.tau_idm[i]);
            nsat += over;
        }
        assert_int_equal(out.nsaturated, nsat);
        mixed += nsat > 0 && nsat < 4;
        steps_sat += nsat > 0;
    }
    for (int i = 0; i < 4; i++)
        print_message("huge error, motor %d: IDM %.1f Nm, applied %.1f Nm, limit %.1f Nm%s\n", i, (double)out.tau_idm[i],
                      (double)out.tau[i], lim[i], out.saturated[i] ? " (saturated)" : "");
    assert_int_equal(nsat, 4);
    assert_true(mixed > 0);
    assert_int_equal(g_c.saturated_steps, steps_sat);
    /* at the reference nothing saturates */
    measure(&g_m, r.x, r.xd, &ms);
    assert_int_equal(step(&r, &ms, &out), LINDY_OK);
    assert_int_equal(out.nsaturated, 0);
    assert_int_equal(g_c.saturated_steps, steps_sat);
}

//---------------------------------- bad input -------------------------------------

static void assert_refused(const lindy_ctc_ref_t *r, const lindy_ctc_meas_t *ms, int code)
{
    lindy_ctc_out_t out;
    memset(&out, 0x5a, sizeof out);
    assert_int_equal(step(r, ms, &out), code);
    assert_int_equal(out.status, code);
    for (int i = 0; i < 4; i++) assert_true(out.tau[i] == 0 && out.tau_idm[i] == 0 && out.saturated[i] == 0);
}

static void test_bad_options(void **state)
{
    (void)state;
    lindy_ctc_opts_t d, o[16];
    LINDY_ASSERT_NO_ALLOC(lindy_ctc_defaults(&d));
    CALL_OK(lindy_ctc_check_opts(&d));
    assert_true(d.space == LINDY_CTC_LCS && d.omega_radps == 60 && d.zeta == 1 && d.torque_scale == 1);
    CALL(lindy_ctc_check_opts(NULL), LINDY_ERR_ARG);
    int n = 0;
    for (int i = 0; i < 16; i++) o[i] = d;
    o[n++].omega_radps = 0;
    o[n++].omega_radps = -1;
    o[n++].omega_radps = (real)NAN;
    o[n++].omega_radps = (real)INFINITY;
    o[n++].omega_radps = (real)1e5;
    o[n++].zeta = 0;
    o[n++].zeta = (real)NAN;
    o[n++].torque_scale = 0;
    o[n++].torque_scale = (real)1.5;
    o[n++].torque_limit_nm[1] = -1;
    o[n++].torque_limit_nm[3] = (real)NAN;
    o[n++].min_joint_cond = 1;
    o[n++].min_joint_cond = -1;
    o[n++].space = (lindy_ctc_space_t)7;
    for (int i = 0; i < n; i++) {
        CALL(lindy_ctc_check_opts(&o[i]), LINDY_ERR_ARG);
        CALL(lindy_ctc_init(&g_c, &g_m, &g_cam, &o[i], &g_scratch), LINDY_ERR_ARG);
    }
    /* init: NULLs, a limit above the drive's peak, ES without a camera, BS/ES on the Delta's screw leg */
    CALL(lindy_ctc_init(NULL, &g_m, &g_cam, &d, &g_scratch), LINDY_ERR_ARG);
    CALL(lindy_ctc_init(&g_c, NULL, &g_cam, &d, &g_scratch), LINDY_ERR_ARG);
    CALL(lindy_ctc_init(&g_c, &g_m, &g_cam, &d, NULL), LINDY_ERR_ARG);
    o[0] = d;
    o[0].torque_limit_nm[0] = 100;
    CALL(lindy_ctc_init(&g_c, &g_m, &g_cam, &o[0], &g_scratch), LINDY_ERR_ARG);
    o[0] = d;
    o[0].space = LINDY_CTC_ES;
    CALL(lindy_ctc_init(&g_c, &g_m, NULL, &o[0], &g_scratch), LINDY_ERR_ARG);
    CALL(lindy_ctc_init(&g_c, &g_delta, &g_cam, &o[0], &g_scratch), LINDY_ERR_ARG);
    o[0].space = LINDY_CTC_BS;
    CALL(lindy_ctc_init(&g_c, &g_delta, &g_cam, &o[0], &g_scratch), LINDY_ERR_ARG);
    CALL_OK(lindy_ctc_init(&g_c, &g_m, NULL, NULL, &g_scratch)); /* defaults, no camera needed */
    assert_int_equal(g_c.o.space, LINDY_CTC_LCS);
    /* space names of the [controller] key */
    lindy_ctc_space_t p;
    for (int sp = 0; sp < LINDY_CTC_NSPACES; sp++) {
        CALL_OK(lindy_ctc_space_parse(lindy_ctc_space_name(sp), &p));
        assert_int_equal((int)p, sp);
    }
    CALL(lindy_ctc_space_parse("LCS", &p), LINDY_ERR_ARG);
    CALL(lindy_ctc_space_parse(NULL, &p), LINDY_ERR_ARG);
    assert_string_equal(lindy_ctc_space_name(9), "unknown");
}

static void test_bad_input(void **state)
{
    (void)state;
    lindy_ctc_ref_t r, rb;
    lindy_ctc_meas_t ms, bad;
    lindy_ctc_out_t out;
    reference_at(0.05, &r);
    measure(&g_m, r.x, r.xd, &ms);
    init_space(&g_m, LINDY_CTC_LCS, 60, 1);
    CALL(lindy_ctc_step(&g_c, &r, &ms, NULL), LINDY_ERR_ARG);
    CALL(lindy_ctc_step(NULL, &r, &ms, &out), LINDY_ERR_ARG);
    assert_true(out.tau[0] == 0 && out.status == LINDY_ERR_ARG);
    assert_refused(NULL, &ms, LINDY_ERR_ARG);
    assert_refused(&r, NULL, LINDY_ERR_ARG);
    for (int s = 0; s < LINDY_CTC_NSPACES; s++) {
        init_space(&g_m, k_spaces[s], 60, 1);
        bad = ms;
        bad.x[1] = (real)NAN;
        assert_refused(&r, &bad, LINDY_ERR_NONFINITE);
        bad = ms;
        bad.xd[3] = (real)INFINITY;
        assert_refused(&r, &bad, LINDY_ERR_NONFINITE);
        rb = r;
        rb.xdd[0] = (real)NAN;
        assert_refused(&rb, &ms, LINDY_ERR_NONFINITE);
        /* state or reference below the reach of the legs */
        bad = ms;
        bad.x[2] = (real)-1.5;
        assert_refused(&r, &bad, LINDY_ERR_UNREACHABLE);
        rb = r;
        rb.x[2] = (real)-1.5;
        assert_refused(&rb, &ms, LINDY_ERR_UNREACHABLE);
        assert_int_equal(step(&r, &ms, &out), LINDY_OK); /* and the next good step works */
    }
    /* JOINT uses the encoders: NaN and a joint outside its range */
    init_space(&g_m, LINDY_CTC_JOINT, 60, 1);
    bad = ms;
    bad.qd[2] = (real)NAN;
    assert_refused(&r, &bad, LINDY_ERR_NONFINITE);
    bad = ms;
    bad.q[0] = g_m.p.leg[0].q_max_rad + (real)0.1;
    assert_refused(&r, &bad, LINDY_ERR_ARG);
    /* ES: measured edges flagged but not finite, or a bad flag */
    init_space(&g_m, LINDY_CTC_ES, 60, 1);
    bad = ms;
    bad.have_edges = 1;
    bad.edges[5] = (real)NAN;
    assert_refused(&r, &bad, LINDY_ERR_NONFINITE);
    bad.have_edges = 2;
    assert_refused(&r, &bad, LINDY_ERR_ARG);
    /* sequential edges: with all-legs edges too, a leg beyond the robot's, a rod other than 0 or 1,
     * a NaN offset of a measured leg (an unmeasured leg's offset is not read) */
    bad = ms;
    bad.have_edges = 1;
    bad.edge_legs = 1;
    assert_refused(&r, &bad, LINDY_ERR_ARG);
    bad = ms;
    bad.edge_legs = 1 << 4;
    assert_refused(&r, &bad, LINDY_ERR_ARG);
    bad = ms;
    bad.edge_rod[3] = 2;
    assert_refused(&r, &bad, LINDY_ERR_ARG);
    bad = ms;
    bad.edge_legs = 1 << 2;
    bad.edge_off[13] = (real)NAN;
    assert_refused(&r, &bad, LINDY_ERR_NONFINITE);
    bad.edge_legs = 1 << 1;
    assert_int_equal(step(&r, &bad, &out), LINDY_OK);
    /* near a serial singularity: the margin refuses what the kinematics still accept. Bisection
     * along -z on "reachable with |x_a . y_p| >= 0.01". */
    const real zero[4] = { 0, 0, 0, 0 };
    real xs[4];
    memcpy(xs, r.x, sizeof xs);
    double lo = r.x[2], hi = -1.5;
    for (int k = 0; k < 60; k++) {
        int rc;
        xs[2] = (real)(0.5 * (lo + hi));
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_state(&g_m, xs, zero, zero, &g_k));
        *(rc == LINDY_OK && min_cond(&g_k) >= 0.01 ? &lo : &hi) = xs[2];
    }
    xs[2] = (real)lo;
    CALL_OK(lindy_kin_state(&g_m, xs, zero, zero, &g_k));
    print_message("stretched legs at z = %.3f m: smallest |x_a . y_p| %.4f\n", (double)xs[2], min_cond(&g_k));
    assert_true(min_cond(&g_k) < 0.02 && min_cond(&g_k) > 1e-6);
    for (int s = 0; s < LINDY_CTC_NSPACES; s++) {
        init_space(&g_m, k_spaces[s], 60, 1);
        measure(&g_m, xs, zero, &bad);
        assert_refused(&r, &bad, LINDY_ERR_SINGULAR);
    }
    /* ES with a camera whose centre sits on the axis of leg 0's rod: no edges */
    lindy_camera_params_t cp = lindy_params_quattro.camera;
    static lindy_camera_t cam_on_rod;
    CALL_OK(lindy_kin_ikm(&g_m, r.x, &g_k));
    LINDY_ASSERT_NO_ALLOC(lindy_rod_end(&g_m, &g_k, 0, 0, cp.pos_m));
    CALL_OK(lindy_camera_init(&cam_on_rod, &cp));
    lindy_ctc_opts_t o;
    LINDY_ASSERT_NO_ALLOC(lindy_ctc_defaults(&o));
    o.space = LINDY_CTC_ES;
    CALL_OK(lindy_ctc_init(&g_c, &g_m, &cam_on_rod, &o, &g_scratch));
    assert_refused(&r, &ms, LINDY_ERR_SINGULAR);
    assert_true(g_c.errors == 1 && g_c.steps == 0);
}

//---------------------------------- timing and the Delta --------------------------

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

static void test_timing_and_other_robot(void **state)
{
    (void)state;
    enum { NSTATE = 32, CALLS = 2000 };
    static lindy_ctc_ref_t refs[NSTATE];
    static lindy_ctc_meas_t meas[NSTATE];
    test_rng_t rng;
    test_rng_seed(&rng, 99);
    for (int i = 0; i < NSTATE; i++) {
        random_state(&rng, &g_m, &refs[i]);
        real x[4];
        for (int j = 0; j < 4; j++) x[j] = refs[i].x[j] + (real)test_rng_uniform(&rng, -0.002, 0.002);
        measure(&g_m, x, refs[i].xd, &meas[i]);
    }
    for (int s = 0; s < LINDY_CTC_NSPACES; s++) {
        init_space(&g_m, k_spaces[s], 60, 1);
        lindy_ctc_out_t out;
        long bad = 0;
        LINDY_ASSERT_NO_ALLOC(for (int k = 0; k < CALLS / 10; k++) bad +=
                                  lindy_ctc_step(&g_c, &refs[k % NSTATE], &meas[k % NSTATE], &out) != 0); /* warm up */
        const double t0 = now_us();
        LINDY_ASSERT_NO_ALLOC(for (int k = 0; k < CALLS; k++) bad +=
                                  lindy_ctc_step(&g_c, &refs[k % NSTATE], &meas[k % NSTATE], &out) != 0);
        const double us = (now_us() - t0) / CALLS;
        print_message("%-5s step: %.2f us per cycle (%d calls, %s LA backend)\n", lindy_ctc_space_name(k_spaces[s]), us,
                      CALLS, lindy_la_backend());
        assert_int_equal(bad, 0);
    }
    /* LCS, EE and JOINT need no direction vector: on the Delta they give its IDM at the reference */
    const lindy_ctc_space_t gen[3] = { LINDY_CTC_LCS, LINDY_CTC_EE, LINDY_CTC_JOINT };
    for (int s = 0; s < 3; s++) {
        init_space(&g_delta, gen[s], 60, 1);
        lindy_ctc_ref_t r;
        lindy_ctc_meas_t ms;
        lindy_ctc_out_t out;
        test_random_pose(&rng, &g_delta, 0.2, r.x);
        test_random_rates(&rng, 1.0, 10.0, r.xd, r.xdd);
        double tau[4], got[4];
        idm_of(&g_delta, r.x, r.xd, r.xdd, tau);
        measure(&g_delta, r.x, r.xd, &ms);
        assert_int_equal(step(&r, &ms, &out), LINDY_OK);
        for (int i = 0; i < 4; i++) got[i] = out.tau_idm[i];
        assert_true(test_rel_err(got, tau, 4, 1.0) < 1e-9);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_gives_idm_torques),
        cmocka_unit_test(test_lcs_joint_bs_laws),
        cmocka_unit_test(test_closed_loop_error_decay),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_bad_options),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_timing_and_other_robot),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
