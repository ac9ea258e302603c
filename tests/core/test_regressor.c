/* Tests of the IDM regressor (core/dyn/regressor) and the column-pivoted QR
 * (core/la/qr_pivot): Y pi against lindy_idm on random states, each parameter
 * perturbed through the model's own parameter set, the QR on matrices of
 * known rank, the base parameters of both robots, and identification of the
 * base parameters from noise-free synthetic torques. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "../../core/dyn/idm.h"
#include "../../core/dyn/regressor.h"
#include "../../core/la/qr_pivot.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

#define MAX_STATES 120
#define MAX_ROWS (MAX_STATES * LINDY_NQ_MAX)

static lindy_model_t g_model, g_model2;
static lindy_kin_t g_k, g_k2;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;
static lindy_regr_layout_t g_lay;
static lindy_regr_t g_reg;
static lindy_regr_base_t g_base;
static lindy_real_t g_w[MAX_ROWS * LINDY_REGR_MAX_NP], g_w0[MAX_ROWS * LINDY_REGR_MAX_NP];
static lindy_real_t g_tau[MAX_ROWS];

/* The payload every test sets once, so that its three parameters are not zero. */
#define PAYLOAD_KG 1.5
#define PAYLOAD_IZZ 2e-3
#define PAYLOAD_Z (-0.03)

static void load(lindy_model_t *m, const lindy_robot_params_t *p, int payload)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(m, p, NULL));
    assert_int_equal(rc, LINDY_OK);
    if (payload) assert_int_equal(lindy_model_set_payload(m, PAYLOAD_KG, PAYLOAD_IZZ, PAYLOAD_Z), LINDY_OK);
}

static void random_state(test_rng_t *rng, const lindy_model_t *m, lindy_real_t x[4], lindy_real_t xd[4],
                         lindy_real_t xdd[4])
{
    test_random_pose(rng, m, 0.05, x);
    test_random_rates(rng, 1.5, 30, xd, xdd);
}

static void kin_at(const lindy_model_t *m, const lindy_real_t *x, const lindy_real_t *xd, const lindy_real_t *xdd,
                   lindy_kin_t *k)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_state(m, x, xd, xdd, k));
    assert_int_equal(rc, LINDY_OK);
}

static void regressor_at(const lindy_model_t *m, const lindy_kin_t *k)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_regressor(m, k, &g_lay, &g_reg));
    assert_int_equal(rc, LINDY_OK);
}

/* Gamma = Y pi, nq values */
static void y_times(const lindy_real_t *y, int nq, int np, const lindy_real_t *pi, double *out)
{
    for (int i = 0; i < nq; i++) {
        double s = 0;
        for (int j = 0; j < np; j++) s += (double)y[i * np + j] * pi[j];
        out[i] = s;
    }
}

static double vmaxabs(const double *a, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++) m = fmax(m, fabs(a[i]));
    return m;
}

static void print_layout(const lindy_regr_layout_t *l, const lindy_real_t *pi, const char *robot)
{
    print_message("%s: %d parameters\n", robot, l->np);
    for (int j = 0; j < l->np; j++) {
        char name[LINDY_REGR_NAME_LEN];
        assert_int_equal(lindy_regr_par_name(l, j, name, sizeof name), LINDY_OK);
        print_message("  pi[%2d] %-20s %.6g\n", j, name, (double)pi[j]);
    }
}

//---------------------------------------------------------------- Y pi against the IDM

/* Max relative |Y pi - Gamma_IDM| over n random states of the current model. */
static double regressor_vs_idm(const lindy_model_t *m, test_rng_t *rng, int n, double *abs_err)
{
    lindy_real_t pi[LINDY_REGR_MAX_NP];
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_regr_pack(m, &g_lay, pi), LINDY_OK));
    double worst = 0, worst_abs = 0;
    for (int s = 0; s < n; s++) {
        lindy_real_t x[4], xd[4], xdd[4];
        random_state(rng, m, x, xd, xdd);
        kin_at(m, x, xd, xdd, &g_k);
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(m, &g_k, &g_idm, &g_work));
        assert_int_equal(rc, LINDY_OK);
        regressor_at(m, &g_k);
        double yp[LINDY_NQ_MAX], tau[LINDY_NQ_MAX];
        y_times(g_reg.y, m->nleg, g_lay.np, pi, yp);
        for (int i = 0; i < m->nleg; i++) tau[i] = g_idm.tau[i];
        const double scale = vmaxabs(tau, m->nleg);
        assert_true(scale > 0);
        /* the regressor's A is the IDM's (2.174), built from the same projection */
        for (int r = 0; r < m->npose * m->nleg; r++)
            assert_true(fabs(g_reg.a[r] - g_idm.a[r]) <= 1e-14 * (1 + fabs(g_idm.a[r])));
        double e = test_maxabs_diff(yp, tau, m->nleg);
        worst_abs = fmax(worst_abs, e);
        worst = fmax(worst, e / scale);
    }
    *abs_err = worst_abs;
    return worst;
}

static void test_regressor_matches_idm(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 11);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        for (int payload = 0; payload < 2; payload++) {
            load(&g_model, test_robots[r], payload);
            LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK));
            if (payload == 0) {
                lindy_real_t pi[LINDY_REGR_MAX_NP];
                assert_int_equal(lindy_regr_pack(&g_model, &g_lay, pi), LINDY_OK);
                print_layout(&g_lay, pi, g_model.p.name);
            }
            double abs_err, rel = regressor_vs_idm(&g_model, &rng, 150, &abs_err);
            print_message("%s%s: |Y pi - Gamma_IDM| over 150 random states: max %.3g Nm, %.3g relative\n",
                          g_model.p.name, payload ? " + payload" : "", abs_err, rel);
            assert_true(rel < 1e-12);
        }
    }
}

/* The regressor must see every modelled effort: a model with one parameter
 * changed and the nominal pi disagree unless that parameter's column is zero. */
static void test_regressor_detects_a_wrong_pi(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 12);
    load(&g_model, &lindy_params_quattro, 1);
    assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK);
    lindy_real_t pi[LINDY_REGR_MAX_NP];
    assert_int_equal(lindy_regr_pack(&g_model, &g_lay, pi), LINDY_OK);
    lindy_real_t x[4], xd[4], xdd[4];
    random_state(&rng, &g_model, x, xd, xdd);
    kin_at(&g_model, x, xd, xdd, &g_k);
    assert_int_equal(lindy_idm(&g_model, &g_k, &g_idm, &g_work), LINDY_OK);
    regressor_at(&g_model, &g_k);
    /* the actuator's rotor inertia enters Gamma_i as IA q-ddot_i alone */
    for (int j = 0; j < g_lay.np; j++)
        if (g_lay.par[j].owner == LINDY_PAR_ACT && g_lay.par[j].kind == LINDY_PAR_IA)
            for (int i = 0; i < g_model.nleg; i++) {
                double want = i == g_lay.par[j].leg ? g_k.qdd[i] : 0;
                assert_true(fabs(g_reg.y[i * g_lay.np + j] - want) <= 1e-12 * (1 + fabs(want)));
            }
    /* doubling the upper arm's first moment changes the torque by its column */
    int jmx = -1;
    for (int j = 0; j < g_lay.np; j++)
        if (g_lay.par[j].owner == LINDY_PAR_BODY && g_lay.par[j].kind == LINDY_PAR_MX && jmx < 0) jmx = j;
    assert_true(jmx >= 0);
    pi[jmx] *= 2;
    double yp[LINDY_NQ_MAX], tau[LINDY_NQ_MAX];
    y_times(g_reg.y, g_model.nleg, g_lay.np, pi, yp);
    for (int i = 0; i < g_model.nleg; i++) tau[i] = g_idm.tau[i];
    assert_true(test_maxabs_diff(yp, tau, g_model.nleg) > 1e-3 * vmaxabs(tau, g_model.nleg));
}

//---------------------------------------------------------------- each parameter perturbed

static void test_regressor_perturbed_parameters(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 13);
    for (int r = 0; r < TEST_NROBOTS; r++) {
        load(&g_model, test_robots[r], 1);
        assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK);
        lindy_real_t pi[LINDY_REGR_MAX_NP];
        assert_int_equal(lindy_regr_pack(&g_model, &g_lay, pi), LINDY_OK);
        double worst = 0, worst_trip = 0;
        int moved = 0;
        for (int j = 0; j < g_lay.np; j++) {
            lindy_real_t pj[LINDY_REGR_MAX_NP];
            memcpy(pj, pi, sizeof pj);
            pj[j] += pi[j] != 0 ? (lindy_real_t)(0.05 * fabs(pi[j])) : (lindy_real_t)1e-3;
            /* the same change made to the model's own parameters */
            lindy_robot_params_t p;
            lindy_regr_payload_t pl;
            int rc;
            LINDY_ASSERT_NO_ALLOC(rc = lindy_regr_unpack(&g_model, &g_lay, pj, &p, &pl));
            assert_int_equal(rc, LINDY_OK);
            assert_int_equal(lindy_model_init(&g_model2, &p, NULL), LINDY_OK);
            assert_int_equal(lindy_model_set_payload(&g_model2, pl.mass_kg, pl.izz_kgm2, pl.com_z_m), LINDY_OK);
            lindy_real_t back[LINDY_REGR_MAX_NP];
            assert_int_equal(lindy_regr_pack(&g_model2, &g_lay, back), LINDY_OK);
            for (int i = 0; i < g_lay.np; i++)
                worst_trip = fmax(worst_trip, fabs(back[i] - pj[i]) / (fabs(pj[i]) + 1e-300));
            int changed = 0;
            for (int s = 0; s < 4; s++) {
                lindy_real_t x[4], xd[4], xdd[4];
                random_state(&rng, &g_model, x, xd, xdd);
                kin_at(&g_model, x, xd, xdd, &g_k);
                regressor_at(&g_model, &g_k); /* the nominal model's Y */
                kin_at(&g_model2, x, xd, xdd, &g_k2);
                assert_int_equal(lindy_idm(&g_model2, &g_k2, &g_idm, &g_work), LINDY_OK);
                double yp[LINDY_NQ_MAX], y0[LINDY_NQ_MAX], tau[LINDY_NQ_MAX];
                y_times(g_reg.y, g_model.nleg, g_lay.np, pj, yp);
                y_times(g_reg.y, g_model.nleg, g_lay.np, pi, y0);
                for (int i = 0; i < g_model.nleg; i++) tau[i] = g_idm.tau[i];
                const double scale = vmaxabs(tau, g_model.nleg);
                worst = fmax(worst, test_maxabs_diff(yp, tau, g_model.nleg) / scale);
                changed |= test_maxabs_diff(yp, y0, g_model.nleg) > 1e-9 * scale;
            }
            moved += changed;
        }
        print_message("%s: each of %d parameters perturbed in the model's parameter set: |Y pi' - Gamma_IDM'| max "
                      "%.3g relative, pack(unpack(pi')) within %.3g relative, %d of them change the torque\n",
                      g_model.p.name, g_lay.np, worst, worst_trip, moved);
        assert_true(worst < 1e-12);
        assert_true(worst_trip < 1e-12);
        assert_true(moved > 0 && moved < g_lay.np); /* some parameters never do work (e.g. the arm's mass) */
    }
}

/* lindy_regressor_columns: the columns asked for, bit for bit those of the whole Y, on both
 * robots at random states; bad columns refused. */
static void test_regressor_columns(void **state)
{
    (void)state;
    static lindy_regr_t some;
    for (int r = 0; r < 2; r++) {
        load(&g_model, r ? &lindy_params_delta : &lindy_params_quattro, 1);
        assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK);
        const int np = g_lay.np, cols[3] = { np - 1, 0, np / 2 };
        test_rng_t rng;
        test_rng_seed(&rng, 77 + (uint64_t)r);
        for (int n = 0; n < 20; n++) {
            lindy_real_t x[4], xd[4], xdd[4];
            random_state(&rng, &g_model, x, xd, xdd);
            kin_at(&g_model, x, xd, xdd, &g_k);
            regressor_at(&g_model, &g_k);
            int rc;
            LINDY_ASSERT_NO_ALLOC(rc = lindy_regressor_columns(&g_model, &g_k, &g_lay, cols, 3, &some));
            assert_int_equal(rc, LINDY_OK);
            for (int i = 0; i < g_model.nleg; i++)
                for (int c = 0; c < 3; c++) assert_memory_equal(&some.y[i * np + cols[c]], &g_reg.y[i * np + cols[c]], sizeof some.y[0]);
        }
        const int bad[2] = { 0, np };
        assert_int_equal(lindy_regressor_columns(&g_model, &g_k, &g_lay, bad, 2, &some), LINDY_ERR_ARG);
        assert_int_equal(lindy_regressor_columns(&g_model, &g_k, &g_lay, cols, 0, &some), LINDY_ERR_ARG);
        assert_int_equal(lindy_regressor_columns(&g_model, &g_k, &g_lay, NULL, 1, &some), LINDY_ERR_ARG);
    }
}

static void test_regressor_errors(void **state)
{
    (void)state;
    load(&g_model, &lindy_params_quattro, 0);
    assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK);
    assert_int_equal(lindy_regr_layout(NULL, &g_lay), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_ikm(&g_model, g_model.p.home, &g_k), LINDY_OK);
    assert_int_equal(lindy_regressor(&g_model, &g_k, &g_lay, &g_reg), LINDY_ERR_ARG); /* no accelerations */
    char name[LINDY_REGR_NAME_LEN];
    assert_int_equal(lindy_regr_par_name(&g_lay, g_lay.np, name, sizeof name), LINDY_ERR_ARG);
    assert_int_equal(lindy_regr_par_name(&g_lay, 0, name, sizeof name), LINDY_OK);
    assert_string_equal(name, "leg1.upper.M");
    assert_int_equal(lindy_regr_par_name(&g_lay, g_lay.np - 1, name, sizeof name), LINDY_OK);
    assert_string_equal(name, "payload.IZZ");
    /* a layout built for another robot is refused */
    lindy_regr_layout_t other;
    load(&g_model2, &lindy_params_delta, 0);
    assert_int_equal(lindy_regr_layout(&g_model2, &other), LINDY_OK);
    lindy_real_t pi[LINDY_REGR_MAX_NP];
    assert_int_equal(lindy_regr_pack(&g_model, &other, pi), LINDY_ERR_ARG);
    /* a tool mass centre off the spin axis is not representable */
    lindy_robot_params_t p = lindy_params_quattro;
    p.tool_com_m[0] = 0.01;
    assert_int_equal(lindy_model_init(&g_model2, &p, NULL), LINDY_OK);
    assert_int_equal(lindy_regr_layout(&g_model2, &other), LINDY_ERR_ARG);
    /* a singular A zeroes Y, as the IDM zeroes Gamma */
    static const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    kin_at(&g_model, g_model.p.home, zero, zero, &g_k);
    const lindy_ke_desc_t *act = &g_model.ke[g_model.act_ke[0]];
    memset(g_k.comp[act->comp_x].m4, 0, sizeof g_k.comp[act->comp_x].m4);
    assert_int_equal(lindy_regressor(&g_model, &g_k, &g_lay, &g_reg), LINDY_ERR_SINGULAR);
    for (int i = 0; i < g_model.nleg * g_lay.np; i++) assert_true(g_reg.y[i] == 0);
    /* unpack refuses a first moment without mass */
    assert_int_equal(lindy_regr_pack(&g_model, &g_lay, pi), LINDY_OK);
    lindy_regr_payload_t pl;
    pi[g_lay.np - 3] = 0; /* payload.M = 0 with payload.MZ != 0 */
    pi[g_lay.np - 2] = 0.1;
    assert_int_equal(lindy_regr_unpack(&g_model, &g_lay, pi, &p, &pl), LINDY_ERR_ARG);
}

//---------------------------------------------------------------- pivoted QR on known ranks

/* W = U V^T (m x n) of rank r, with columns scaled over 6 decades. */
static void low_rank(test_rng_t *rng, int m, int n, int r, lindy_real_t *w)
{
    static double u[200 * 40], v[40 * 40];
    for (int i = 0; i < m * r; i++) u[i] = test_rng_uniform(rng, -1, 1);
    for (int i = 0; i < n * r; i++) v[i] = test_rng_uniform(rng, -1, 1);
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int k = 0; k < r; k++) s += u[i * r + k] * v[j * r + k];
            w[i * n + j] = (lindy_real_t)(s * pow(10.0, -6.0 * j / n));
        }
}

static void test_qr_pivot_known_rank(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 21);
    static const int cases[][3] = { { 60, 20, 7 }, { 60, 20, 20 }, { 25, 20, 1 }, { 200, 40, 33 } };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const int m = cases[c][0], n = cases[c][1], r = cases[c][2];
        low_rank(&rng, m, n, r, g_w0);
        memcpy(g_w, g_w0, sizeof(lindy_real_t) * (size_t)(m * n));
        lindy_real_t tau[40], work[40];
        int perm[40], rank = -1, rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_qrp_factor(g_w, m, n, n, tau, perm, work, 1e-10, &rank));
        assert_int_equal(rc, LINDY_OK);
        assert_int_equal(rank, r);
        /* pivots are a permutation and |R_kk| does not increase */
        int seen[40] = { 0 };
        for (int j = 0; j < n; j++) seen[perm[j]]++;
        for (int j = 0; j < n; j++) assert_int_equal(seen[j], 1);
        for (int j = 1; j < n; j++) assert_true(fabs(g_w[j * n + j]) <= fabs(g_w[(j - 1) * n + j - 1]) * (1 + 1e-12));
        /* Q R reproduces W P column by column */
        double err = 0, scale = 0;
        for (int j = 0; j < n; j++) {
            lindy_real_t col[200];
            for (int i = 0; i < m; i++) col[i] = i <= j ? g_w[i * n + j] : 0;
            lindy_qrp_q_mulv(g_w, m, n, n, tau, col);
            for (int i = 0; i < m; i++) {
                err = fmax(err, fabs(col[i] - g_w0[i * n + perm[j]]));
                scale = fmax(scale, fabs(g_w0[i * n + perm[j]]));
            }
        }
        assert_true(err < 1e-13 * scale);
        /* the dependent columns are the combinations K of the base ones */
        static lindy_real_t k[40 * 40];
        lindy_qrp_dependent(g_w, n, n, rank, k, n);
        double kerr = 0;
        for (int d = 0; d < n - rank; d++)
            for (int i = 0; i < m; i++) {
                double s = 0;
                for (int b = 0; b < rank; b++) s += g_w0[i * n + perm[b]] * k[b * n + d];
                kerr = fmax(kerr, fabs(s - g_w0[i * n + perm[rank + d]]));
            }
        assert_true(kerr < 1e-9 * scale);
        /* a consistent right-hand side is solved exactly on the base columns */
        lindy_real_t x0[40], x[40], b[200];
        for (int j = 0; j < n; j++) x0[j] = (lindy_real_t)test_rng_uniform(&rng, -1, 1);
        for (int i = 0; i < m; i++) {
            double s = 0;
            for (int j = 0; j < n; j++) s += g_w0[i * n + j] * x0[j];
            b[i] = (lindy_real_t)s;
        }
        double res = lindy_qrp_solve(g_w, m, n, n, tau, perm, rank, b, x);
        /* b now holds Q^T b: the residual of x is recomputed from W and x0 */
        double bn = 0, rn = 0;
        for (int i = 0; i < m; i++) {
            double s = 0, t = 0;
            for (int j = 0; j < n; j++) {
                s += g_w0[i * n + j] * x[j];
                t += g_w0[i * n + j] * x0[j];
            }
            bn = fmax(bn, fabs(t));
            rn = fmax(rn, fabs(s - t));
        }
        assert_true(rn < 1e-9 * bn);
        assert_true(res < 1e-9 * bn);
        for (int d = rank; d < n; d++) assert_true(x[perm[d]] == 0);
        print_message("qr_pivot %dx%d rank %d: found %d, |QR - WP| %.2g, |W_d - W_b K| %.2g, residual %.2g (of %.2g)\n",
                      m, n, r, rank, err, kerr, rn, bn);
    }
    /* arguments and non-finite input */
    lindy_real_t tau[4], work[4], a[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, (lindy_real_t)NAN };
    int perm[4], rank;
    assert_int_equal(lindy_qrp_factor(a, 4, 4, 4, tau, perm, work, 1e-10, &rank), LINDY_ERR_NONFINITE);
    assert_int_equal(lindy_qrp_factor(a, 4, 4, 3, tau, perm, work, 1e-10, &rank), LINDY_ERR_ARG);
    assert_int_equal(lindy_qrp_factor(a, 4, 4, 4, tau, perm, work, 0, &rank), LINDY_ERR_ARG);
}

//---------------------------------------------------------------- base parameters

#define BASE_RCOND 1e-9

/* Stacks the nominal Y of n random states into g_w (rows 4 n), and the IDM
 * torques of model `truth` (same geometry) at the same states into g_tau. */
static int stack(const lindy_model_t *m, const lindy_model_t *truth, test_rng_t *rng, int n)
{
    const int np = g_lay.np, nq = m->nleg;
    for (int s = 0; s < n; s++) {
        lindy_real_t x[4], xd[4], xdd[4];
        random_state(rng, m, x, xd, xdd);
        kin_at(m, x, xd, xdd, &g_k);
        regressor_at(m, &g_k);
        memcpy(&g_w[(size_t)s * nq * np], g_reg.y, sizeof(lindy_real_t) * (size_t)(nq * np));
        if (truth) {
            kin_at(truth, x, xd, xdd, &g_k2);
            assert_int_equal(lindy_idm(truth, &g_k2, &g_idm, &g_work), LINDY_OK);
            for (int i = 0; i < nq; i++) g_tau[s * nq + i] = g_idm.tau[i];
        }
    }
    return n * nq;
}

static void print_base(const lindy_regr_base_t *b)
{
    char line[1400];
    int at = 0;
    for (int j = 0; j < b->np && at < (int)sizeof line - 40; j++) {
        char name[LINDY_REGR_NAME_LEN];
        lindy_regr_par_name(&g_lay, j, name, sizeof name);
        if (!b->is_base[j]) at += snprintf(line + at, sizeof line - (size_t)at, " %s", name);
    }
    print_message("  not base (zero or dependent):%s\n", line);
    at = 0;
    for (int j = 0; j < b->rank && at < (int)sizeof line - 40; j++) {
        char name[LINDY_REGR_NAME_LEN];
        lindy_regr_par_name(&g_lay, b->perm[j], name, sizeof name);
        at += snprintf(line + at, sizeof line - (size_t)at, " %s", name);
    }
    print_message("  base, in pivot order:%s\n", line);
}

static void test_base_parameters(void **state)
{
    (void)state;
    /* The counts measured when the regressor was written (README, "The IDM as a
     * regressor"): a change of the models' structure shows here first. */
    static const int expect_rank[TEST_NROBOTS] = { 42, 36 };
    for (int r = 0; r < TEST_NROBOTS; r++) {
        load(&g_model, test_robots[r], 1);
        assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK);
        const int np = g_lay.np;
        int ranks[3];
        static const int nstates[3] = { 60, 90, 120 };
        for (int t = 0; t < 3; t++) {
            test_rng_t rng;
            test_rng_seed(&rng, 31 + (uint64_t)t);
            int rows = stack(&g_model, NULL, &rng, nstates[t]), rc;
            LINDY_ASSERT_NO_ALLOC(rc = lindy_regr_base(g_w, rows, np, BASE_RCOND, &g_base));
            assert_int_equal(rc, LINDY_OK);
            ranks[t] = g_base.rank;
            const double kept = g_base.rdiag[g_base.rank - 1];
            const double dropped = g_base.rank < np ? g_base.rdiag[g_base.rank] : 0;
            print_message("%s: %d states, %d x %d: rank %d of %d; smallest kept |R_kk|/|R_00| %.3g, "
                          "largest dropped %.3g\n",
                          g_model.p.name, nstates[t], rows, np, g_base.rank, np, kept, dropped);
            /* a structural rank: a wide gap on both sides of the threshold */
            assert_true(kept > 1e3 * BASE_RCOND);
            assert_true(dropped < 1e-3 * BASE_RCOND);
            if (t == 0) print_base(&g_base);
        }
        assert_int_equal(ranks[0], ranks[1]);
        assert_int_equal(ranks[0], ranks[2]);
        assert_int_equal(ranks[0], expect_rank[r]);
        /* Y_b beta = Y pi on fresh states: the dependent columns' combinations */
        lindy_real_t pi[LINDY_REGR_MAX_NP], beta[LINDY_REGR_MAX_NP];
        assert_int_equal(lindy_regr_pack(&g_model, &g_lay, pi), LINDY_OK);
        lindy_regr_beta(&g_base, pi, beta);
        test_rng_t rng;
        test_rng_seed(&rng, 99);
        double worst = 0;
        for (int s = 0; s < 50; s++) {
            lindy_real_t x[4], xd[4], xdd[4];
            random_state(&rng, &g_model, x, xd, xdd);
            kin_at(&g_model, x, xd, xdd, &g_k);
            regressor_at(&g_model, &g_k);
            double yp[LINDY_NQ_MAX], yb[LINDY_NQ_MAX];
            y_times(g_reg.y, g_model.nleg, np, pi, yp);
            for (int i = 0; i < g_model.nleg; i++) {
                double sum = 0;
                for (int b = 0; b < g_base.rank; b++) sum += (double)g_reg.y[i * np + g_base.perm[b]] * beta[b];
                yb[i] = sum;
            }
            worst = fmax(worst, test_maxabs_diff(yb, yp, g_model.nleg) / vmaxabs(yp, g_model.nleg));
        }
        print_message("%s: |Y_b beta - Y pi| on 50 fresh states: %.3g relative\n", g_model.p.name, worst);
        assert_true(worst < 1e-10);
    }
}

//---------------------------------------------------------------- identification

/* A robot whose dynamic parameters differ from the nominal ones by up to
 * 20 %, mass centres included: the truth the identification must find. */
static void perturbed_truth(test_rng_t *rng, const lindy_model_t *nominal, lindy_model_t *truth)
{
    lindy_real_t pi[LINDY_REGR_MAX_NP];
    assert_int_equal(lindy_regr_pack(nominal, &g_lay, pi), LINDY_OK);
    for (int j = 0; j < g_lay.np; j++) {
        const lindy_par_kind_t k = g_lay.par[j].kind;
        /* inertias about O grow with the first moments so that the central ones stay positive */
        const double f = (k == LINDY_PAR_MX || k == LINDY_PAR_MZ) ? 0.05 : 0.2;
        pi[j] *= (lindy_real_t)(1 + test_rng_uniform(rng, -f, f));
        if (k == LINDY_PAR_IYY || k == LINDY_PAR_IZZ || k == LINDY_PAR_IRR) pi[j] *= (lindy_real_t)1.1;
    }
    lindy_robot_params_t p;
    lindy_regr_payload_t pl;
    assert_int_equal(lindy_regr_unpack(nominal, &g_lay, pi, &p, &pl), LINDY_OK);
    assert_int_equal(lindy_model_init(truth, &p, NULL), LINDY_OK);
    assert_int_equal(lindy_model_set_payload(truth, pl.mass_kg, pl.izz_kgm2, pl.com_z_m), LINDY_OK);
}

static void test_identification(void **state)
{
    (void)state;
    for (int r = 0; r < TEST_NROBOTS; r++) {
        test_rng_t rng;
        test_rng_seed(&rng, 41 + (uint64_t)r);
        load(&g_model, test_robots[r], 1);
        assert_int_equal(lindy_regr_layout(&g_model, &g_lay), LINDY_OK);
        perturbed_truth(&rng, &g_model, &g_model2);
        const int np = g_lay.np, rows = stack(&g_model, &g_model2, &rng, MAX_STATES);
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_regr_base(g_w, rows, np, BASE_RCOND, &g_base));
        assert_int_equal(rc, LINDY_OK);
        /* least squares on the base columns: the basic solution of the pivoted QR */
        lindy_real_t x[LINDY_REGR_MAX_NP];
        double res = lindy_qrp_solve(g_w, rows, np, np, g_base.tau, g_base.perm, g_base.rank, g_tau, x);
        lindy_real_t pi_true[LINDY_REGR_MAX_NP], pi_nom[LINDY_REGR_MAX_NP], beta_true[LINDY_REGR_MAX_NP],
            beta_nom[LINDY_REGR_MAX_NP];
        assert_int_equal(lindy_regr_pack(&g_model2, &g_lay, pi_true), LINDY_OK);
        assert_int_equal(lindy_regr_pack(&g_model, &g_lay, pi_nom), LINDY_OK);
        lindy_regr_beta(&g_base, pi_true, beta_true);
        lindy_regr_beta(&g_base, pi_nom, beta_nom);
        double worst = 0, moved = 0;
        int wb = 0;
        for (int b = 0; b < g_base.rank; b++) {
            const double got = x[g_base.perm[b]], want = beta_true[b];
            const double e = fabs(got - want) / fmax(fabs(want), 1e-6);
            if (e > worst) {
                worst = e;
                wb = b;
            }
            moved = fmax(moved, fabs(beta_nom[b] - want) / fmax(fabs(want), 1e-6));
        }
        char name[LINDY_REGR_NAME_LEN];
        lindy_regr_par_name(&g_lay, g_base.perm[wb], name, sizeof name);
        print_message("%s: identification of %d base parameters from %d noise-free torques: max relative error "
                      "%.3g (at %s), residual %.3g Nm; the truth is %.2g away from the nominal\n",
                      g_model.p.name, g_base.rank, rows, worst, name, res, moved);
        assert_true(worst < 1e-8);
        assert_true(moved > 1e-2); /* the truth differs from the nominal model the regressor was built from */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_regressor_matches_idm),
        cmocka_unit_test(test_regressor_detects_a_wrong_pi),
        cmocka_unit_test(test_regressor_perturbed_parameters),
        cmocka_unit_test(test_regressor_columns),
        cmocka_unit_test(test_regressor_errors),
        cmocka_unit_test(test_qr_pivot_known_rank),
        cmocka_unit_test(test_base_parameters),
        cmocka_unit_test(test_identification),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    if (alloc_count_enabled()) print_message("allocation windows checked: %ld\n", alloc_count_windows());
    return rc;
}
