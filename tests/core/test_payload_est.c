/* Tests of the on-line payload estimate (core/dyn/payload_est): the payload's
 * regressor columns, convergence on the IDM's own residual (a model carrying
 * the payload against the nominal one) exact and with torque noise, the
 * tracking of a payload change (the bound: 0.5 s, 250 updates at
 * 500 Hz), the covariance bound on a hold, the innovation gate, refusals,
 * and no allocation. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "../../core/dyn/idm.h"
#include "../../core/dyn/payload_est.h"
#include "../../core/dyn/regressor.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

static lindy_model_t g_nom, g_pay;
static lindy_kin_t g_k;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_regr_layout_t g_lay;
static lindy_regr_t g_reg;
static int g_col[LINDY_PEST_NP];

/* The payload the plant's scenarios put on: 1 kg, 3 cm below the tool's mass centre, 1e-3 kg m^2. */
static void setup_models(lindy_real_t kg, lindy_real_t izz, lindy_real_t z)
{
    assert_int_equal(lindy_model_init(&g_nom, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_model_init(&g_pay, &lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(lindy_model_set_payload(&g_pay, kg, izz, z), LINDY_OK);
    assert_int_equal(lindy_regr_layout(&g_nom, &g_lay), LINDY_OK);
    assert_int_equal(lindy_pest_columns(&g_lay, g_col), LINDY_OK);
}

/* theta of the payload model: its pi's payload columns. */
static void true_theta(lindy_real_t theta[LINDY_PEST_NP])
{
    static lindy_real_t pi[LINDY_REGR_MAX_NP];
    lindy_regr_layout_t lay;
    assert_int_equal(lindy_regr_layout(&g_pay, &lay), LINDY_OK);
    assert_int_equal(lindy_regr_pack(&g_pay, &lay, pi), LINDY_OK);
    for (int k = 0; k < LINDY_PEST_NP; k++) theta[k] = pi[g_col[k]];
}

/* One measurement: a random state, Y there (nominal model), and r = Gamma(payload) - Gamma(nominal) + noise. */
static void measure(test_rng_t *rng, const lindy_model_t *truth, double noise_nm, lindy_real_t r[LINDY_NQ_MAX])
{
    lindy_real_t x[4], xd[4], xdd[4], tau_nom[LINDY_NQ_MAX];
    test_random_pose(rng, &g_nom, 0.05, x);
    test_random_rates(rng, 1.5, 30, xd, xdd);
    assert_int_equal(lindy_kin_state(&g_nom, x, xd, xdd, &g_k), LINDY_OK);
    assert_int_equal(lindy_regressor(&g_nom, &g_k, &g_lay, &g_reg), LINDY_OK);
    assert_int_equal(lindy_idm(&g_nom, &g_k, &g_idm, &g_work), LINDY_OK);
    memcpy(tau_nom, g_idm.tau, sizeof tau_nom);
    assert_int_equal(lindy_kin_state(truth, x, xd, xdd, &g_k), LINDY_OK);
    assert_int_equal(lindy_idm(truth, &g_k, &g_idm, &g_work), LINDY_OK);
    for (int i = 0; i < g_nom.nleg; i++) r[i] = g_idm.tau[i] - tau_nom[i] + (lindy_real_t)test_rng_uniform(rng, -noise_nm, noise_nm);
}

static void test_columns(void **state)
{
    (void)state;
    setup_models(1.0, 1e-3, -0.03);
    const char *want[LINDY_PEST_NP] = { "payload.M", "payload.IZZ" };
    for (int k = 0; k < LINDY_PEST_NP; k++) {
        char name[LINDY_REGR_NAME_LEN];
        assert_int_equal(lindy_regr_par_name(&g_lay, g_col[k], name, sizeof name), LINDY_OK);
        assert_string_equal(name, want[k]);
    }
    lindy_regr_layout_t none = g_lay;
    for (int j = 0; j < none.np; j++)
        if (none.par[j].owner == LINDY_PAR_PAYLOAD) none.par[j].owner = LINDY_PAR_BODY;
    int col[LINDY_PEST_NP];
    assert_int_equal(lindy_pest_columns(&none, col), LINDY_ERR_ARG);
    /* payload.MZ, left out: its column is zero at any state (the tool only translates and turns about z_e),
     * while the two kept are not */
    int mz = -1;
    for (int j = 0; j < g_lay.np; j++)
        if (g_lay.par[j].owner == LINDY_PAR_PAYLOAD && g_lay.par[j].kind == LINDY_PAR_MZ) mz = j;
    assert_true(mz >= 0);
    test_rng_t rng;
    test_rng_seed(&rng, 30);
    double mz_max = 0, kept_min[LINDY_PEST_NP] = { 1e300, 1e300 };
    for (int n = 0; n < 50; n++) {
        lindy_real_t x[4], xd[4], xdd[4];
        test_random_pose(&rng, &g_nom, 0.05, x);
        test_random_rates(&rng, 1.5, 30, xd, xdd);
        assert_int_equal(lindy_kin_state(&g_nom, x, xd, xdd, &g_k), LINDY_OK);
        assert_int_equal(lindy_regressor(&g_nom, &g_k, &g_lay, &g_reg), LINDY_OK);
        double kept[LINDY_PEST_NP] = { 0, 0 };
        for (int i = 0; i < g_nom.nleg; i++) {
            mz_max = fmax(mz_max, fabs((double)g_reg.y[g_lay.np * i + mz]));
            for (int k = 0; k < LINDY_PEST_NP; k++) kept[k] = fmax(kept[k], fabs((double)g_reg.y[g_lay.np * i + g_col[k]]));
        }
        for (int k = 0; k < LINDY_PEST_NP; k++) kept_min[k] = fmin(kept_min[k], kept[k]);
    }
    printf("payload_est: over 50 states, |Y| of payload.MZ at most %.3g; of payload.M, payload.IZZ at least %.3g, %.3g\n", mz_max,
           kept_min[0], kept_min[1]);
    assert_true(mz_max < TOL(1e-9, 1e-3));
    assert_true(kept_min[0] > 0.1 && kept_min[1] > 1e-3);
}

/* Exact residuals: the payload of the IDM back, to rounding, in a few updates. */
static void test_exact(void **state)
{
    (void)state;
    setup_models(1.0, 1e-3, -0.03);
    lindy_real_t theta[LINDY_PEST_NP];
    true_theta(theta);
    lindy_pest_opts_t o;
    lindy_pest_defaults(&o);
    o.lambda = 1;
    o.sigma_nm = 1e-3;
    o.gate_k = 0;
    static lindy_pest_t e;
    assert_int_equal(lindy_pest_init(&e, &o, NULL), LINDY_OK);
    test_rng_t rng;
    test_rng_seed(&rng, 31);
    for (int n = 0; n < 40; n++) {
        lindy_real_t r[LINDY_NQ_MAX];
        measure(&rng, &g_pay, 0, r);
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg));
        assert_int_equal(rc, LINDY_OK);
    }
    printf("payload_est: exact, 40 updates: M %.9f (true %.9f) IZZ %.6e (%.6e)\n", (double)e.theta[0], (double)theta[0],
           (double)e.theta[1], (double)theta[1]);
    assert_true(fabs((double)(e.theta[0] - theta[0])) < TOL(1e-6, 2e-3));
    assert_true(fabs((double)(e.theta[1] - theta[1])) < TOL(1e-7, 2e-4));
    assert_int_equal(e.rows_taken, 40 * g_nom.nleg);
}

/* +-0.05 Nm on every torque (the drives' resolution order), defaults; then the payload changes from 0.5 kg to
 * 1.5 kg: within 250 updates (0.5 s at 500 Hz) the mass is back within 0.1 kg. */
static void test_noise_and_change(void **state)
{
    (void)state;
    setup_models(0.5, 1e-3, -0.03);
    lindy_pest_opts_t o;
    lindy_pest_defaults(&o);
    static lindy_pest_t e;
    assert_int_equal(lindy_pest_init(&e, &o, NULL), LINDY_OK);
    test_rng_t rng;
    test_rng_seed(&rng, 32);
    lindy_real_t r[LINDY_NQ_MAX], theta[LINDY_PEST_NP];
    true_theta(theta);
    for (int n = 0; n < 500; n++) {
        measure(&rng, &g_pay, 0.05, r);
        assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_OK);
    }
    const double err_a = fabs((double)(e.theta[0] - theta[0]));
    assert_int_equal(lindy_model_set_payload(&g_pay, 1.5, 1e-3, -0.03), LINDY_OK);
    true_theta(theta);
    int settled = -1;
    double worst_after = 0;
    for (int n = 0; n < 500; n++) {
        measure(&rng, &g_pay, 0.05, r);
        assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_OK);
        const double err = fabs((double)(e.theta[0] - theta[0]));
        if (settled < 0 && err < 0.1) settled = n + 1;
        if (settled >= 0) worst_after = fmax(worst_after, err);
    }
    printf("payload_est: +-0.05 Nm: 0.5 kg within %.4f kg after 500 updates; 0.5 -> 1.5 kg: within 0.1 kg after %d updates, "
           "then at most %.4f kg off; %ld rows gated, %ld resets\n",
           err_a, settled, worst_after, e.rows_gated, e.resets);
    assert_int_equal(e.resets, 1);
    /* measured 1e-4 kg, 6 updates (the change detected after reset_after = 5), 0.003 kg: bounds at about twice */
    assert_true(err_a < TOL(3e-4, 0.02));
    assert_true(settled > 0 && settled <= 12);
    assert_true(worst_after < TOL(0.006, 0.1));
}

/* A hold excites the payload's mass through gravity only: the covariance stays bounded, the estimate finite. */
static void test_hold_no_windup(void **state)
{
    (void)state;
    setup_models(1.0, 1e-3, -0.03);
    lindy_pest_opts_t o;
    lindy_pest_defaults(&o);
    static lindy_pest_t e;
    assert_int_equal(lindy_pest_init(&e, &o, NULL), LINDY_OK);
    const lindy_real_t zero[4] = { 0 };
    assert_int_equal(lindy_kin_state(&g_nom, g_nom.p.home, zero, zero, &g_k), LINDY_OK);
    assert_int_equal(lindy_regressor(&g_nom, &g_k, &g_lay, &g_reg), LINDY_OK);
    lindy_real_t r[LINDY_NQ_MAX] = { 0 };
    for (int n = 0; n < 20000; n++) assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_OK);
    const double tr = (double)(e.p[0] + e.p[3]);
    printf("payload_est: 20000 updates at a hold: covariance trace %.4g (bound %.4g)\n", tr, (double)o.p_max);
    assert_true(tr <= (double)o.p_max * 1.0001);
    for (int k = 0; k < LINDY_PEST_NP; k++) assert_true(isfinite((double)e.theta[k]));
}

/* A 100 Nm spike on one row is over the gate and not taken; a NaN refuses the update whole. */
static void test_gate_and_refusals(void **state)
{
    (void)state;
    setup_models(1.0, 1e-3, -0.03);
    lindy_pest_opts_t o;
    lindy_pest_defaults(&o);
    static lindy_pest_t e;
    assert_int_equal(lindy_pest_init(&e, &o, NULL), LINDY_OK);
    test_rng_t rng;
    test_rng_seed(&rng, 33);
    lindy_real_t r[LINDY_NQ_MAX];
    for (int n = 0; n < 300; n++) {
        measure(&rng, &g_pay, 0.05, r);
        assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_OK);
    }
    lindy_real_t before[LINDY_PEST_NP];
    memcpy(before, e.theta, sizeof before);
    const long gated = e.rows_gated;
    measure(&rng, &g_pay, 0.05, r);
    r[2] += 100;
    assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_OK);
    assert_int_equal(e.rows_gated, gated + 1);
    assert_true(fabs((double)(e.theta[0] - before[0])) < 0.01);
    assert_int_equal(e.resets, 0); /* one spike is no change */
    r[1] = NAN;
    memcpy(before, e.theta, sizeof before);
    assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_ERR_NONFINITE);
    assert_int_equal(e.rejected, 1);
    assert_memory_equal(before, e.theta, sizeof before);
    /* arguments and options */
    const int bad_col[LINDY_PEST_NP] = { 0, g_lay.np };
    assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, bad_col, r, g_nom.nleg), LINDY_ERR_ARG);
    assert_int_equal(lindy_pest_update(&e, g_reg.y, g_lay.np, g_col, r, 0), LINDY_ERR_ARG);
    assert_int_equal(lindy_pest_update(NULL, g_reg.y, g_lay.np, g_col, r, g_nom.nleg), LINDY_ERR_ARG);
    lindy_pest_opts_t b = o;
    b.lambda = 0.5;
    assert_int_equal(lindy_pest_check_opts(&b), LINDY_ERR_ARG);
    b = o;
    b.sigma_nm = 0;
    assert_int_equal(lindy_pest_check_opts(&b), LINDY_ERR_ARG);
    b = o;
    b.p_max = o.p0;
    assert_int_equal(lindy_pest_init(&e, &b, NULL), LINDY_ERR_ARG);
    const lindy_real_t nan3[LINDY_PEST_NP] = { NAN, 0 };
    assert_int_equal(lindy_pest_init(&e, &o, nan3), LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_columns),
        cmocka_unit_test(test_exact),
        cmocka_unit_test(test_noise_and_change),
        cmocka_unit_test(test_hold_no_windup),
        cmocka_unit_test(test_gate_and_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
