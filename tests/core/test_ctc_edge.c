/* Tests of core/ctrl/ctc_edge.c (edge space: N, its derivatives, L_n, the ES law) and ctc_dirs.c's direction blocks. */
#include <math.h>
#include <string.h>

#include "ctrl/ctc.h"
#include "lindy_vec.h"
#include "ctc_util.h"

static lindy_model_t g_m;
static lindy_camera_t g_cam;
static lindy_kin_t g_k, g_kp, g_km, g_pk;
static lindy_la_work_t g_w;
static lindy_ctc_edges_t g_e, g_ep, g_em, g_e0;

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

//---------------------------------- differential models ---------------------------

/* State at X + s h X-dot (+ h^2/2 X-ddot) with velocity X-dot (+ s h X-ddot), s = -1, 0, 1. */
static void state_along(const lindy_ctc_ref_t *r, double h, int s, int accel, lindy_kin_t *k)
{
    real x[4], xd[4];
    const real zero[4] = { 0, 0, 0, 0 };
    for (int j = 0; j < 4; j++) {
        x[j] = (real)(r->x[j] + s * h * r->xd[j] + (accel ? 0.5 * h * h * r->xdd[j] : 0));
        xd[j] = (real)(r->xd[j] + (accel ? s * h * r->xdd[j] : 0));
    }
    CALL_OK(lindy_kin_state(&g_m, x, xd, accel ? r->xdd : zero, k));
}

/* Direction blocks (3.113) of a state, X (which = 0), X-dot or X-ddot, in camera axes when cam. */
static void dirs_of(const lindy_kin_t *k, int which, int cam, double out[27])
{
    real d[3][27];
    CALL_OK(lindy_ctc_dirs_get(&g_m, k, d[0], d[1], d[2]));
    for (int b = 0; b < 9; b++) {
        real c[3];
        if (cam) lindy_camera_dir_to_camera(&g_cam, d[which] + 3 * b, c);
        else memcpy(c, d[which] + 3 * b, sizeof c);
        to_d(out + 3 * b, c, 3);
    }
}

/* (f(k+) - f(k-)) / 2h for n values */
static void cdiff(const real *p, const real *m, double h, int n, double *out)
{
    for (int i = 0; i < n; i++) out[i] = ((double)p[i] - m[i]) / (2 * h);
}

static void test_bs_directions_fd(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 21);
    const double h = 1e-6;
    double worst_v = 0, worst_a = 0;
    for (int trial = 0; trial < 20; trial++) {
        lindy_ctc_ref_t r;
        random_state(&rng, &g_m, &r);
        double d[3][27], p[2][27], m[2][27], fd[27];
        state_along(&r, 0, 0, 1, &g_k);
        state_along(&r, h, 1, 1, &g_kp);
        state_along(&r, h, -1, 1, &g_km);
        for (int o = 0; o < 3; o++) dirs_of(&g_k, o, 0, d[o]);
        for (int o = 0; o < 2; o++) {
            dirs_of(&g_kp, o, 0, p[o]);
            dirs_of(&g_km, o, 0, m[o]);
            for (int i = 0; i < 27; i++) fd[i] = (p[o][i] - m[o][i]) / (2 * h);
            if (o == 0) worst_v = dmax(worst_v, test_rel_err(d[1], fd, 27, 1e-3));
            else worst_a = dmax(worst_a, test_rel_err(d[2], fd, 27, 1e-3));
        }
    }
    print_message("BS: X-dot vs central difference %.2e, X-ddot %.2e\n", worst_v, worst_a);
    assert_true(worst_v < 1e-6);
    assert_true(worst_a < 1e-6);
}

/* The rod whose edges stand for each leg: the thesis's rod 0 unless a test names the other. */
static int g_rods[4];

static void edges_of(const lindy_kin_t *k, lindy_ctc_edges_t *e)
{
    CALL_OK(lindy_ctc_edges_of(&g_m, &g_cam, k, g_rods, e, &g_w));
    for (int l = 0; l < 4; l++) assert_int_equal(e->rod[l], g_rods[l]);
}

/* r (27) = L_n v (24), through the factored form */
static void ln_times(const lindy_ctc_edges_t *e, const double *v, double *r)
{
    real vr[24], rr[27];
    for (int j = 0; j < 24; j++) vr[j] = (real)v[j];
    CALL_OK(lindy_ctc_edges_ln_mulv(e, vr, rr));
    for (int i = 0; i < 27; i++) r[i] = rr[i];
}

static void test_es_edge_models_fd(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 8);
    const double h = 1e-6;
    double w_jn = 0, w_ln = 0, w_ln_fd = 0, w_ndd = 0, w_ldot = 0, w_xa = 0;
    for (int trial = 0; trial < 20; trial++) {
        lindy_ctc_ref_t r;
        random_state(&rng, &g_m, &r);
        /* every combination of the legs' rods: the models hold for either rod of a parallelogram */
        for (int l = 0; l < 4; l++) g_rods[l] = (trial >> l) & 1;
        state_along(&r, 0, 0, 1, &g_k);
        edges_of(&g_k, &g_e);
        /* J_N and L_n along the velocity, positions only */
        state_along(&r, h, 1, 0, &g_kp);
        state_along(&r, h, -1, 0, &g_km);
        edges_of(&g_kp, &g_ep);
        edges_of(&g_km, &g_em);
        double fn[24], nd[24], dp[27], dm[27], fx[27], lx[27], mxv[27] = { 0 };
        cdiff(g_ep.n, g_em.n, h, 24, fn);
        w_jn = dmax(w_jn, rel(g_e.nd, fn, 24, 1e-6));
        dirs_of(&g_kp, 0, 1, dp);
        dirs_of(&g_km, 0, 1, dm);
        for (int i = 0; i < 27; i++) {
            fx[i] = (dp[i] - dm[i]) / (2 * h);
            for (int j = 0; j < 4; j++) mxv[i] += (double)g_e.mx[i * 4 + j] * r.xd[j];
        }
        /* L_n maps the edge velocity, analytic or differenced, to the direction velocity */
        ln_times(&g_e, fn, lx);
        w_ln_fd = dmax(w_ln_fd, test_rel_err(lx, fx, 27, 1e-3));
        to_d(nd, g_e.nd, 24);
        ln_times(&g_e, nd, lx);
        w_ln = dmax(w_ln, test_rel_err(lx, mxv, 27, 1e-3));
        /* L_n-dot N-dot by a central difference of L_n, against M_X-dot X-dot - L_n J_N-dot X-dot
         * at zero pose acceleration */
        double xdd0[27], ld_fd[27], ld_an[27], ndd0[24];
        state_along(&r, 0, 0, 0, &g_pk);
        edges_of(&g_pk, &g_e0);
        dirs_of(&g_pk, 2, 1, xdd0);
        to_d(ndd0, g_e0.ndd, 24);
        ln_times(&g_e0, ndd0, ld_an);
        double lp[27], lm[27];
        ln_times(&g_ep, nd, lp);
        ln_times(&g_em, nd, lm);
        for (int i = 0; i < 27; i++) {
            ld_an[i] = xdd0[i] - ld_an[i];
            ld_fd[i] = (lp[i] - lm[i]) / (2 * h);
        }
        w_ldot = dmax(w_ldot, test_rel_err(ld_an, ld_fd, 27, 1e-2));
        /* N-ddot against the difference of N-dot along the accelerated motion */
        state_along(&r, h, 1, 1, &g_kp);
        state_along(&r, h, -1, 1, &g_km);
        edges_of(&g_kp, &g_ep);
        edges_of(&g_km, &g_em);
        cdiff(g_ep.nd, g_em.nd, h, 24, fn);
        w_ndd = dmax(w_ndd, rel(g_e.ndd, fn, 24, 1e-6));
        /* (3.82): the lower leg's direction is the cross product of its edges' planes */
        double xc[27];
        dirs_of(&g_k, 0, 1, xc);
        for (int l = 0; l < 4; l++) {
            real cr[3];
            lindy_v3_cross(cr, g_e.nc[2 * l], g_e.nc[2 * l + 1]);
            for (int i = 0; i < 3; i++) w_xa = dmax(w_xa, fabs(cr[i] / lindy_v3_norm(cr) - xc[3 * (4 + l) + i]));
        }
    }
    memset(g_rods, 0, sizeof g_rods);
    print_message("ES (both rods): J_N vs difference %.2e; L_n N-dot vs M_X X-dot %.2e, vs difference %.2e; N-ddot %.2e; "
                  "L_n-dot N-dot %.2e; x_a from the edges %.2e\n",
                  w_jn, w_ln, w_ln_fd, w_ndd, w_ldot, w_xa);
    assert_true(w_jn < 1e-6);
    assert_true(w_ln < 1e-9);
    assert_true(w_ln_fd < 1e-6);
    assert_true(w_ndd < 1e-6);
    assert_true(w_ldot < 1e-6);
    assert_true(w_xa < 1e-12);
}

/* What the law keeps of the reference is its N, N-dot and N-ddot as they are: at the
 * reference itself the error terms vanish and omega is N*-ddot. A reference below order 2
 * or of another robot is refused. */
static void test_es_reference_part(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 9);
    lindy_ctc_ref_t r;
    random_state(&rng, &g_m, &r);
    state_along(&r, 0, 0, 1, &g_k);
    edges_of(&g_k, &g_e);
    static lindy_ctc_edge_ref_t er;
    CALL_OK(lindy_ctc_edge_ref_of(&g_e, &er));
    assert_int_equal(er.nleg, g_e.nleg);
    assert_int_equal(er.order, 2);
    assert_memory_equal(er.n, g_e.n, sizeof er.n);
    assert_memory_equal(er.nd, g_e.nd, sizeof er.nd);
    assert_memory_equal(er.ndd, g_e.ndd, sizeof er.ndd);
    CALL(lindy_ctc_edge_ref_of(NULL, &er), LINDY_ERR_ARG);
    CALL(lindy_ctc_edge_ref_of(&g_e, NULL), LINDY_ERR_ARG);
    real omega[24], u[27], xdd0[27] = { 0 };
    CALL_OK(lindy_ctc_edge_law(&g_cam, &er, &g_e, NULL, NULL, xdd0, 3600, 120, omega, u));
    assert_memory_equal(omega, g_e.ndd, sizeof omega);
    er.order = 1;
    CALL(lindy_ctc_edge_law(&g_cam, &er, &g_e, NULL, NULL, xdd0, 3600, 120, omega, u), LINDY_ERR_ARG);
    er.order = 2;
    er.nleg = 3;
    CALL(lindy_ctc_edge_law(&g_cam, &er, &g_e, NULL, NULL, xdd0, 3600, 120, omega, u), LINDY_ERR_ARG);
}

/* The offset of measured lines (lindy_ctc_edge_offset): the virtual pixel line plus the offset
 * is the measured line in the scale and sign of N, whichever sign the fit gave; a normal that is
 * not unit, a non-finite one, NULL, and a rod other than 0 or 1 are refused. */
static void test_es_edge_offset(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 10);
    double worst = 0;
    for (int trial = 0; trial < 20; trial++) {
        lindy_ctc_ref_t r;
        random_state(&rng, &g_m, &r);
        for (int l = 0; l < 4; l++) g_rods[l] = (trial + l) & 1;
        state_along(&r, 0, 0, 1, &g_k);
        edges_of(&g_k, &g_e);
        const int leg = trial % 4;
        real virt[2][3], meas[2][3], off[6];
        for (int s = 0; s < 2; s++) {
            /* a line a few pixels off, with the fit's sign either way */
            real v[3];
            for (int i = 0; i < 3; i++) {
                virt[s][i] = g_e.nc[2 * leg + s][i];
                v[i] = virt[s][i] + (real)test_rng_uniform(&rng, -3e-3, 3e-3);
            }
            const real sg = trial % 3 == s ? -1 : 1;
            for (int i = 0; i < 3; i++) meas[s][i] = sg * v[i] / lindy_v3_norm(v);
        }
        CALL_OK(lindy_ctc_edge_offset(&g_cam, (const real(*)[3])virt, (const real(*)[3])meas, off));
        for (int s = 0; s < 2; s++) {
            /* K^-T of the sign-aligned measured normal, by the camera's own inverse */
            const real sg = lindy_v3_dot(meas[s], virt[s]) < 0 ? -1 : 1;
            const double px[3] = { sg * meas[s][0] / g_cam.p.fx, sg * meas[s][1] / g_cam.p.fy,
                                   sg * meas[s][2] - g_cam.p.cx * sg * meas[s][0] / g_cam.p.fx -
                                       g_cam.p.cy * sg * meas[s][1] / g_cam.p.fy };
            for (int i = 0; i < 3; i++)
                worst = dmax(worst, fabs((double)g_e.n[6 * leg + 3 * s + i] + (double)off[3 * s + i] - px[i]) /
                                        fabs(px[2]));
        }
    }
    memset(g_rods, 0, sizeof g_rods);
    print_message("ES: virtual edge + offset vs the measured pixel line, worst %.2e\n", worst);
    assert_true(worst < 1e-12);
    real virt[2][3] = { { 1, 0, 0 }, { 0, 1, 0 } }, meas[2][3] = { { 1, 0, 0 }, { 0, 1.01f, 0 } }, off[6];
    CALL(lindy_ctc_edge_offset(&g_cam, (const real(*)[3])virt, (const real(*)[3])meas, off), LINDY_ERR_SINGULAR);
    meas[1][1] = (real)NAN;
    CALL(lindy_ctc_edge_offset(&g_cam, (const real(*)[3])virt, (const real(*)[3])meas, off), LINDY_ERR_NONFINITE);
    CALL(lindy_ctc_edge_offset(NULL, (const real(*)[3])virt, (const real(*)[3])meas, off), LINDY_ERR_ARG);
    const int bad_rods[4] = { 0, 2, 0, 0 };
    CALL(lindy_ctc_edges_of(&g_m, &g_cam, &g_k, bad_rods, &g_e, &g_w), LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bs_directions_fd),
        cmocka_unit_test(test_es_edge_models_fd),
        cmocka_unit_test(test_es_reference_part),
        cmocka_unit_test(test_es_edge_offset),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
