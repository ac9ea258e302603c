/* Tests of the cycle's payload estimate stage (core/cycle/cycle_payload.h) on
 * a synthetic robot: the encoders of an exact motion (the IKM of a known pose
 * trajectory), and commands that are the torques of the robot carrying the
 * payload (lindy_idm of a model with it) at the middle of the period each
 * acts over, D = 1.1 periods after its cycle:
 *   - the tent weights of D (they sum to 1; D = 1.1: 0.405, 0.59, 0.005);
 *   - at a hold the mass back from gravity alone with every row taken, and
 *     nothing taken with the default qd_min;
 *   - on a 4 Hz, 10 mm motion (2.5 m/s^2 along x and z) the mass within
 *     1 % (measured 0.07 %), where a delay taken 1.5 periods wrong is 5
 *     times worse at least (measured 29: 1.9 %);
 *   - what stops an update: a stale encoder (three fresh samples again), a
 *     command that did not act as sent, update 0; options refused;
 *   - no allocation.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "../../core/cycle/cycle_payload.h"
#include "../../core/dyn/idm.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

#define T_S LINDY_R(0.002)

static lindy_model_t g_nom, g_pay;
static lindy_scratch_t g_s;
static lindy_cycle_pest_t g_p;
static lindy_kin_t g_k;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;

static void setup_models(lindy_real_t kg)
{
    assert_int_equal(lindy_model_init(&g_nom, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_model_init(&g_pay, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_model_set_payload(&g_pay, kg, 0, 0), LINDY_OK);
}

/* The pose of the motion at t: amp along x and z at freq_hz about home. */
static void pose_at(double t, double amp, double freq_hz, lindy_real_t x[4], lindy_real_t xd[4], lindy_real_t xdd[4])
{
    const double w = 2 * 3.14159265358979323846 * freq_hz;
    for (int i = 0; i < 4; i++) {
        x[i] = g_nom.p.home[i];
        xd[i] = xdd[i] = 0;
    }
    for (int i = 0; i < 3; i += 2) {
        x[i] += (lindy_real_t)(amp * sin(w * t));
        xd[i] = (lindy_real_t)(amp * w * cos(w * t));
        xdd[i] = (lindy_real_t)(-amp * w * w * sin(w * t));
    }
}

/* The payload-carrying robot's torques at t. */
static void torque_at(double t, double amp, double freq_hz, lindy_real_t tau[LINDY_NQ_MAX])
{
    lindy_real_t x[4], xd[4], xdd[4];
    pose_at(t, amp, freq_hz, x, xd, xdd);
    assert_int_equal(lindy_kin_state(&g_pay, x, xd, xdd, &g_k), LINDY_OK);
    assert_int_equal(lindy_idm(&g_pay, &g_k, &g_idm, &g_work), LINDY_OK);
    memcpy(tau, g_idm.tau, sizeof g_idm.tau);
}

/* n cycles of the motion from cycle k0: each the encoders at t_k, then the command of cycle k,
 * the torque at the middle of [t_k + d T, t_k+1 + d T). Returns the updates taken. */
static int run_cycles(long k0, int n, double amp, double freq_hz, double d, const lindy_cycle_pest_opts_t *o)
{
    int updates = 0;
    for (long k = k0; k < k0 + n; k++) {
        const double t = (double)k * (double)T_S;
        lindy_real_t x[4], xd[4], xdd[4], tau[LINDY_NQ_MAX];
        pose_at(t, amp, freq_hz, x, xd, xdd);
        assert_int_equal(lindy_kin_ikm(&g_nom, x, &g_k), LINDY_OK);
        updates += lindy_cycle_pest_step(&g_p, o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, NULL, T_S, 1);
        torque_at(t + (d + 0.5) * (double)T_S, amp, freq_hz, tau);
        lindy_cycle_pest_command(&g_p, tau, 1);
    }
    return updates;
}

static void opts(lindy_cycle_pest_opts_t *o, double delay)
{
    lindy_cycle_pest_defaults(o);
    o->on = 1;
    o->delay_periods = (lindy_real_t)delay;
    o->est.sigma_nm = LINDY_R(0.01);
    o->est.gate_k = 0; /* no gate: the wrong delay's residual is to be fitted, not refused */
    o->qd_min = 0;     /* every row, the hold's too (the model has no dry friction) */
}

static void test_weights(void **state)
{
    (void)state;
    setup_models(0.8);
    lindy_cycle_pest_opts_t o;
    const double ds[] = { 0, 0.5, 1.1, 2.0, 3.7 };
    for (size_t n = 0; n < sizeof ds / sizeof ds[0]; n++) {
        opts(&o, ds[n]);
        assert_int_equal(lindy_cycle_pest_init(&g_p, &o, &g_nom), LINDY_OK);
        double sum = 0;
        for (int j = 0; j < LINDY_CYCLE_PEST_CMDS; j++) sum += (double)g_p.w[j];
        assert_true(fabs(sum - 1) < 1e-12);
    }
    opts(&o, 1.1);
    assert_int_equal(lindy_cycle_pest_init(&g_p, &o, &g_nom), LINDY_OK);
    assert_true(fabs((double)g_p.w[0]) < 1e-15);
    assert_true(fabs((double)g_p.w[1] - 0.405) < 1e-12 && fabs((double)g_p.w[2] - 0.59) < 1e-12 &&
                fabs((double)g_p.w[3] - 0.005) < 1e-12);
    /* refused */
    o.delay_periods = LINDY_CYCLE_PEST_DELAY_MAX + LINDY_R(0.1);
    assert_int_equal(lindy_cycle_pest_check(&o), LINDY_ERR_ARG);
    assert_int_equal(lindy_cycle_pest_init(&g_p, &o, &g_nom), LINDY_ERR_ARG);
    opts(&o, 1.1);
    o.delay_periods = (lindy_real_t)NAN;
    assert_int_equal(lindy_cycle_pest_check(&o), LINDY_ERR_ARG);
    opts(&o, 1.1);
    o.use_izz = 2;
    assert_int_equal(lindy_cycle_pest_check(&o), LINDY_ERR_ARG);
    opts(&o, 1.1);
    o.est.lambda = LINDY_R(0.5);
    assert_int_equal(lindy_cycle_pest_check(&o), LINDY_ERR_ARG);
    opts(&o, 1.1);
    o.qd_min = -1;
    assert_int_equal(lindy_cycle_pest_check(&o), LINDY_ERR_ARG);
    o.on = 0; /* options of an estimate that is off are not looked at */
    assert_int_equal(lindy_cycle_pest_check(&o), LINDY_OK);
}

static void test_hold(void **state)
{
    (void)state;
    setup_models(0.8);
    lindy_cycle_pest_opts_t o;
    opts(&o, 1.1);
    assert_int_equal(lindy_cycle_pest_init(&g_p, &o, &g_nom), LINDY_OK);
    const int up = run_cycles(0, 200, 0, 1, 1.1, &o);
    printf("cycle_payload: hold, %d updates: M %.6f kg (0.8), IZZ %.3g\n", up, (double)g_p.est.theta[0], (double)g_p.est.theta[1]);
    /* the first three cycles fill the poses, the first four the commands under the tent */
    assert_int_equal(up, 200 - 4);
    assert_true(fabs((double)g_p.est.theta[0] - 0.8) < 1e-6);
    /* with the default qd_min every motor is too slow at a hold: no row taken, counted */
    lindy_cycle_pest_opts_t d;
    lindy_cycle_pest_defaults(&d);
    d.on = 1;
    assert_true(d.qd_min > 0);
    assert_int_equal(lindy_cycle_pest_init(&g_p, &d, &g_nom), LINDY_OK);
    assert_int_equal(run_cycles(0, 50, 0, 1, 1.1, &d), 0);
    assert_int_equal(g_p.slow, 50 - 4);
    assert_true(g_p.est.theta[0] == 0);
}

static void test_motion(void **state)
{
    (void)state;
    setup_models(0.8);
    lindy_cycle_pest_opts_t o;
    double err[2];
    const double est_d[2] = { 1.1, 2.6 };
    for (int n = 0; n < 2; n++) {
        opts(&o, est_d[n]);
        assert_int_equal(lindy_cycle_pest_init(&g_p, &o, &g_nom), LINDY_OK);
        LINDY_ASSERT_NO_ALLOC(run_cycles(0, 500, 0.01, 4, 1.1, &o));
        err[n] = fabs((double)g_p.est.theta[0] - 0.8) / 0.8;
        printf("cycle_payload: 4 Hz, 10 mm, commands 1.1 periods late, estimator's delay %.1f: M %.5f kg (%.3f %%), IZZ %.3g\n",
               est_d[n], (double)g_p.est.theta[0], 100 * err[n], (double)g_p.est.theta[1]);
    }
    assert_true(err[0] < 0.01);
    assert_true(err[1] > 5 * err[0] && err[1] > 0.01);
}

static void test_breaks(void **state)
{
    (void)state;
    setup_models(0.8);
    lindy_cycle_pest_opts_t o;
    opts(&o, 1.1);
    assert_int_equal(lindy_cycle_pest_init(&g_p, &o, &g_nom), LINDY_OK);
    run_cycles(0, 20, 0, 1, 1.1, &o);
    const long u0 = g_p.est.updates;
    lindy_real_t x[4], xd[4], xdd[4], tau[LINDY_NQ_MAX];
    pose_at(0, 0, 1, x, xd, xdd);
    assert_int_equal(lindy_kin_ikm(&g_nom, x, &g_k), LINDY_OK);
    torque_at(0, 0, 1, tau);
    /* a stale encoder: no update, and none until three fresh samples are in */
    assert_int_equal(lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 1, g_nom.p.home, NULL, T_S, 1), 0);
    lindy_cycle_pest_command(&g_p, tau, 1);
    for (int i = 0; i < 2; i++) {
        assert_int_equal(lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, NULL, T_S, 1), 0);
        lindy_cycle_pest_command(&g_p, tau, 1);
    }
    assert_int_equal(lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, NULL, T_S, 1), 1);
    /* a command that did not act as sent: none while the tent covers it (cycles k - 2 .. k - 4) */
    lindy_cycle_pest_command(&g_p, tau, 0);
    int taken = 0;
    for (int i = 0; i < 5; i++) {
        taken += lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, NULL, T_S, 1);
        lindy_cycle_pest_command(&g_p, tau, 1);
    }
    assert_int_equal(taken, 2);
    /* update 0 (not READY or RUN, drives off): nothing taken */
    assert_int_equal(lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, NULL, T_S, 0), 0);
    assert_int_equal(g_p.est.updates, u0 + 3);
    /* instrument 1 needs the reference */
    o.instrument = 1;
    assert_int_equal(lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, NULL, T_S, 1), 0);
    lindy_ctc_ref_t ref;
    memset(&ref, 0, sizeof ref);
    memcpy(ref.x, x, sizeof ref.x);
    assert_int_equal(lindy_cycle_pest_step(&g_p, &o, &g_nom, &g_s, g_k.q, 0, g_nom.p.home, &ref, T_S, 1), 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weights),
        cmocka_unit_test(test_hold),
        cmocka_unit_test(test_motion),
        cmocka_unit_test(test_breaks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
