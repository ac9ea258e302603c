/* Tests of core/la against references computed here in long double.
 *
 * The same program is linked with either backend (lindy_la_backend() says
 * which). Both are held to the same independent references, which is what
 * makes the two backends agree to the stated tolerance. The LA_RESULT lines
 * (hex floats of fixed seeded problems) let a script diff them bit for bit.
 *
 * Test matrices are A = U diag(s) V^T with orthonormal U, V and prescribed
 * singular values, so their condition number is known.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "la/la.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

#define MAXR LINDY_LA_MAX_ROWS
#define MAXC LINDY_LA_MAX_COLS
#define MAXA (LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS)
#define SENTINEL 12345.678

typedef long double ld;

/** A cmocka test case; the state pointer is not used by these tests. */
#define TEST_CASE(name) static void name(void **state __attribute__((unused)))

/** Runs one core call under the allocation check and asserts its status. */
#define EXPECT(status, call)                 \
    do {                                     \
        int st_;                             \
        LINDY_ASSERT_NO_ALLOC(st_ = (call)); \
        assert_int_equal(st_, (status));     \
    } while (0)

static lindy_la_work_t g_w;
static double g_A[MAXA * MAXC], g_b[MAXA], g_x[MAXC], g_xref[MAXC];
static ld g_U[MAXA * (MAXC + 1)], g_V[MAXC * MAXC], g_Q[MAXA * (MAXC + 1)];

//---------------------------------- long double references ---------------------

/**
 * Modified Gram-Schmidt on the columns of the row-major m x c matrix M:
 * M <- Q, and R (c x c, upper) if given, with M = Q R.
 */
static void mgs(ld *M, int m, int c, ld *R)
{
    for (int k = 0; k < c; k++) {
        for (int j = 0; j < k; j++) {
            ld d = 0;
            for (int i = 0; i < m; i++) d += M[i * c + j] * M[i * c + k];
            for (int i = 0; i < m; i++) M[i * c + k] -= d * M[i * c + j];
            if (R) R[j * c + k] = d;
        }
        ld s = 0;
        for (int i = 0; i < m; i++) s += M[i * c + k] * M[i * c + k];
        s = sqrtl(s);
        if (R) R[k * c + k] = s;
        for (int i = 0; i < m && s > 0; i++) M[i * c + k] /= s;
    }
}

static void random_orthonormal(test_rng_t *r, ld *M, int m, int n)
{
    for (int i = 0; i < m * n; i++) M[i] = test_rng_uniform(r, -1.0, 1.0);
    mgs(M, m, n, NULL);
    mgs(M, m, n, NULL); /* the second pass restores orthogonality to rounding */
}

/**
 * A = U diag(s) V^T with s from 1 down to 1/cond, x_true uniform, and
 * b = A x_true + eta ||A x_true|| u with u a unit vector orthogonal to
 * range(A) (column n of the orthonormalised U when m > n).
 */
static void make_problem(test_rng_t *r, int m, int n, double cond, double eta, double *A, double *b)
{
    const int c = m > n ? n + 1 : n;
    ld s[MAXC], xt[MAXC], ax[MAXA], na = 0;
    random_orthonormal(r, g_U, m, c);
    random_orthonormal(r, g_V, n, n);
    for (int k = 0; k < n; k++) s[k] = n > 1 ? powl((ld)cond, -(ld)k / (ld)(n - 1)) : 1.0L;
    for (int j = 0; j < n; j++) xt[j] = test_rng_uniform(r, -1.0, 1.0);
    for (int i = 0; i < m; i++) {
        ax[i] = 0;
        for (int j = 0; j < n; j++) {
            ld a = 0;
            for (int k = 0; k < n; k++) a += g_U[i * c + k] * s[k] * g_V[j * n + k];
            A[i * n + j] = (double)a;
            ax[i] += (ld)A[i * n + j] * xt[j];
        }
        na += ax[i] * ax[i];
    }
    const ld f = c > n ? (ld)eta * sqrtl(na) : 0;
    for (int i = 0; i < m; i++) b[i] = (double)(ax[i] + (c > n ? f * g_U[i * c + n] : 0));
}

/**
 * Full-rank least squares by MGS on [A b] (Bjorck): the last column of R
 * holds Q^T b above the diagonal and min ||A x - b|| on it.
 */
static ld ref_lstsq(const double *A, const double *b, int m, int n, double *x)
{
    const int c = n + 1;
    static ld R[(MAXC + 1) * (MAXC + 1)];
    ld xl[MAXC];
    for (int i = 0; i < m; i++) {
        for (int j = 0; j < n; j++) g_Q[i * c + j] = A[i * n + j];
        g_Q[i * c + n] = b[i];
    }
    mgs(g_Q, m, c, R);
    for (int k = n - 1; k >= 0; k--) {
        ld t = R[k * c + n];
        for (int j = k + 1; j < n; j++) t -= R[k * c + j] * xl[j];
        xl[k] = t / R[k * c + k];
        x[k] = (double)xl[k];
    }
    return R[n * c + n];
}

/** (A^T A + mu^2 I) x = A^T b by Cholesky in long double. */
static void ref_dls(const double *A, const double *b, int m, int n, double mu, double *x)
{
    ld M[MAXC * MAXC], y[MAXC];
    for (int j = 0; j < n; j++) {
        for (int k = 0; k < n; k++) {
            ld d = (j == k) ? (ld)mu * mu : 0;
            for (int i = 0; i < m; i++) d += (ld)A[i * n + j] * A[i * n + k];
            M[j * n + k] = d;
        }
        y[j] = 0;
        for (int i = 0; i < m; i++) y[j] += (ld)A[i * n + j] * b[i];
    }
    for (int k = 0; k < n; k++) {
        for (int j = 0; j < k; j++) M[k * n + k] -= M[k * n + j] * M[k * n + j];
        M[k * n + k] = sqrtl(M[k * n + k]);
        for (int i = k + 1; i < n; i++) {
            for (int j = 0; j < k; j++) M[i * n + k] -= M[i * n + j] * M[k * n + j];
            M[i * n + k] /= M[k * n + k];
        }
    }
    for (int k = 0; k < n; k++) {
        for (int j = 0; j < k; j++) y[k] -= M[k * n + j] * y[j];
        y[k] /= M[k * n + k];
    }
    for (int k = n - 1; k >= 0; k--) {
        for (int j = k + 1; j < n; j++) y[k] -= M[j * n + k] * y[j];
        y[k] /= M[k * n + k];
        x[k] = (double)y[k];
    }
}

static ld resid_ld(const double *A, const double *b, int m, int n, const double *x)
{
    ld s = 0;
    for (int i = 0; i < m; i++) {
        ld r = -(ld)b[i];
        for (int j = 0; j < n; j++) r += (ld)A[i * n + j] * x[j];
        s += r * r;
    }
    return sqrtl(s);
}

/** ||A^T (A x - b)|| relative to its natural scale ||A||_F (||A||_F ||x|| + ||b||). */
static double optimality(const double *A, const double *b, int m, int n, const double *x)
{
    ld g2 = 0, fa = 0;
    for (int j = 0; j < n; j++) {
        ld g = 0;
        for (int i = 0; i < m; i++) {
            ld r = -(ld)b[i];
            for (int k = 0; k < n; k++) r += (ld)A[i * n + k] * x[k];
            g += (ld)A[i * n + j] * r;
            fa += (ld)A[i * n + j] * A[i * n + j];
        }
        g2 += g * g;
    }
    fa = sqrtl(fa);
    return (double)(sqrtl(g2) / (fa * (fa * test_norm(x, n) + test_norm(b, m))));
}

static int count_zeros(const double *x, int n)
{
    int z = 0;
    for (int j = 0; j < n; j++) z += x[j] == 0.0;
    return z;
}

static void fill(double *v, int n, double value) { for (int i = 0; i < n; i++) v[i] = value; }
static void assert_untouched(const double *x, int n) { for (int j = 0; j < n; j++) assert_true(x[j] == SENTINEL); }
static void assert_all_finite(const double *x, int n) { for (int j = 0; j < n; j++) assert_true(isfinite(x[j])); }

/** One hex-float line per fixed seeded problem, for a script that diffs backends. */
static void print_result(const char *kind, int m, int n, const double *x)
{
    printf("LA_RESULT %s_%dx%d", kind, m, n);
    for (int j = 0; j < n; j++) printf(" %a", x[j]);
    printf("\n");
}

//---------------------------------- well-conditioned problems ------------------

TEST_CASE(test_lstsq_well_conditioned)
{
    /* Up to the capacity: the observer's largest stacked system is MAXR x 8. */
    const int sizes[][2] = {{4, 4}, {6, 4}, {12, 6}, {40, 8}, {MAXR, 8}, {MAXR, MAXC}};
    test_rng_t r;
    test_rng_seed(&r, 0x1A5EED);
    for (int s = 0; s < 6; s++) {
        const int m = sizes[s][0], n = sizes[s][1];
        double worst = 0.0, worst_opt = 0.0;
        for (int trial = 0; trial < 5; trial++) {
            make_problem(&r, m, n, 1e3, 1e-3, g_A, g_b);
            ld rmin = ref_lstsq(g_A, g_b, m, n, g_xref);
            lindy_la_info_t info;
            EXPECT(LINDY_OK, lindy_la_lstsq(g_x, g_A, g_b, m, n, 0.0, &g_w, &info));
            assert_int_equal(info.rank, n);
            assert_true(info.rdiag_max >= info.rdiag_min && info.rdiag_min > 0.0);
            assert_true(fabs(info.resid - (double)rmin) <= 1e-12 * test_norm(g_b, m));
            double e = test_rel_err(g_x, g_xref, n, 1e-300), o = optimality(g_A, g_b, m, n, g_x);
            assert_true(e <= 1e-12);
            assert_true(o <= 1e-14);
            if (trial == 0) print_result("lstsq", m, n, g_x);
            if (e > worst) worst = e;
            if (o > worst_opt) worst_opt = o;
        }
        printf("LA_ERR %s lstsq %dx%d cond 1e3: max rel err %.3g, max optimality %.3g\n",
               lindy_la_backend(), m, n, worst, worst_opt);
    }
}

TEST_CASE(test_solve_well_conditioned)
{
    test_rng_t r;
    test_rng_seed(&r, 0x50175EED);
    for (int n = 1; n <= MAXC; n++) {
        make_problem(&r, n, n, 1e3, 0.0, g_A, g_b);
        (void)ref_lstsq(g_A, g_b, n, n, g_xref);
        lindy_la_info_t info;
        EXPECT(LINDY_OK, lindy_la_solve(g_x, g_A, g_b, n, -1.0, &g_w, &info));
        assert_int_equal(info.rank, n);
        assert_true(test_rel_err(g_x, g_xref, n, 1e-300) <= 1e-12);
        assert_true(info.resid <= 1e-13 * test_norm(g_b, n));
    }
}

/* Power-of-two pre-scaling must keep huge and tiny finite inputs finite and
 * accurate; long double holds the squares the references need. */
TEST_CASE(test_lstsq_extreme_scales)
{
    const double scales[][2] = {{1e300, 1e300}, {1e-300, 1e-300}, {1e200, 1e100}, {1e-200, 1e-150}};
    static double As[12 * 6], bs[12];
    test_rng_t r;
    test_rng_seed(&r, 0x5CA1E);
    make_problem(&r, 12, 6, 10.0, 0.1, g_A, g_b);
    for (int t = 0; t < 4; t++) {
        for (int i = 0; i < 72; i++) As[i] = g_A[i] * scales[t][0];
        for (int i = 0; i < 12; i++) bs[i] = g_b[i] * scales[t][1];
        (void)ref_lstsq(As, bs, 12, 6, g_xref);
        lindy_la_info_t info;
        EXPECT(LINDY_OK, lindy_la_lstsq(g_x, As, bs, 12, 6, 0.0, &g_w, &info));
        assert_all_finite(g_x, 6);
        assert_true(test_rel_err(g_x, g_xref, 6, 1e-300) <= 1e-12);
        assert_true(isfinite(info.resid) && isfinite(info.rdiag_max) && info.rdiag_min > 0.0);
        /* test_norm would overflow here; the residual is about 0.1 ||b||. */
        const ld rr = resid_ld(As, bs, 12, 6, g_x);
        assert_true(fabsl((ld)info.resid - rr) <= 1e-12L * rr);
    }
}

//---------------------------------- damped least squares -----------------------

static void check_dls(int m, int n, double mu, const double *A, const double *b)
{
    lindy_la_info_t info;
    ref_dls(A, b, m, n, mu, g_xref);
    EXPECT(LINDY_OK, lindy_la_dls(g_x, A, b, m, n, mu, &g_w, &info));
    assert_int_equal(info.rank, n);
    assert_true(test_rel_err(g_x, g_xref, n, 1e-300) <= 1e-12);
    ld rr = resid_ld(A, b, m, n, g_x), xx = (ld)test_norm(g_x, n) * mu;
    double raug = (double)sqrtl(rr * rr + xx * xx);
    assert_true(fabs(info.resid - raug) <= 1e-12 * (raug + test_norm(b, m)));
}

TEST_CASE(test_dls_matches_normal_equations)
{
    const int sizes[][2] = {{6, 4}, {40, 8}, {MAXR, MAXC}, {3, 8}, {1, MAXC}};
    const double mus[] = {1e-3, 0.05, 1.0};
    test_rng_t r;
    test_rng_seed(&r, 0xD15EED);
    for (int s = 0; s < 5; s++) {
        const int m = sizes[s][0], n = sizes[s][1];
        for (int k = 0; k < 3; k++) {
            if (m >= n) {
                make_problem(&r, m, n, 1e3, 0.1, g_A, g_b);
            } else {
                for (int i = 0; i < m * n; i++) g_A[i] = test_rng_uniform(&r, -1.0, 1.0);
                for (int i = 0; i < m; i++) g_b[i] = test_rng_uniform(&r, -1.0, 1.0);
            }
            check_dls(m, n, mus[k], g_A, g_b);
            if (k == 1) print_result("dls", m, n, g_x);
        }
    }
}

TEST_CASE(test_dls_capacity_edges)
{
    test_rng_t r;
    test_rng_seed(&r, 0xED6E);
    /* m = 0: the minimiser of mu^2 ||x||^2 is x = 0. */
    fill(g_x, 4, SENTINEL);
    EXPECT(LINDY_OK, lindy_la_dls(g_x, g_A, g_b, 0, 4, 0.5, &g_w, NULL));
    for (int j = 0; j < 4; j++) assert_true(g_x[j] == 0.0);
    /* The augmented system may use every row of the workspace. */
    for (int i = 0; i < MAXA - 1; i++) {
        g_A[i] = test_rng_uniform(&r, -1.0, 1.0);
        g_b[i] = test_rng_uniform(&r, -1.0, 1.0);
    }
    check_dls(MAXA - 1, 1, 0.3, g_A, g_b);
}

TEST_CASE(test_dls_small_mu_approaches_lstsq)
{
    test_rng_t r;
    test_rng_seed(&r, 0x3000);
    make_problem(&r, 12, 6, 10.0, 0.1, g_A, g_b);
    double xls[6];
    EXPECT(LINDY_OK, lindy_la_lstsq(xls, g_A, g_b, 12, 6, 0.0, &g_w, NULL));
    double prev = INFINITY;
    for (double mu = 1e-1; mu >= 1e-9; mu *= 1e-2) {
        EXPECT(LINDY_OK, lindy_la_dls(g_x, g_A, g_b, 12, 6, mu, &g_w, NULL));
        double e = test_rel_err(g_x, xls, 6, 1e-300);
        assert_true(e < prev);
        prev = e;
    }
    assert_true(prev <= 1e-12);
    /* mu = 0 is plain least squares. */
    EXPECT(LINDY_OK, lindy_la_dls(g_x, g_A, g_b, 12, 6, 0.0, &g_w, NULL));
    assert_true(test_rel_err(g_x, xls, 6, 1e-300) <= 1e-13);
}

static void make_duplicate_column(test_rng_t *r, int m, int n, int src, int dst)
{
    for (int i = 0; i < m * n; i++) g_A[i] = test_rng_uniform(r, -1.0, 1.0);
    for (int i = 0; i < m; i++) {
        g_A[i * n + dst] = g_A[i * n + src];
        g_b[i] = test_rng_uniform(r, -1.0, 1.0);
    }
}

TEST_CASE(test_dls_rank_deficient)
{
    test_rng_t r;
    test_rng_seed(&r, 0xDEF1C1E);
    make_duplicate_column(&r, 10, 5, 1, 3);
    check_dls(10, 5, 0.1, g_A, g_b);
    assert_all_finite(g_x, 5);
    lindy_la_info_t info;
    EXPECT(LINDY_ERR_RANK, lindy_la_dls(g_x, g_A, g_b, 10, 5, 0.0, &g_w, &info));
    assert_int_equal(info.rank, 4);
    assert_all_finite(g_x, 5);
}

//---------------------------------- rank deficiency ----------------------------

/** Least-squares residual with the listed columns of g_A removed (full rank left). */
static double reduced_resid(int m, int n, const int *drop, int ndrop)
{
    static double Ar[MAXR * MAXC];
    double xr[MAXC];
    int nr = 0;
    for (int j = 0; j < n; j++) {
        int keep = 1;
        for (int d = 0; d < ndrop; d++) keep &= j != drop[d];
        if (!keep) continue;
        for (int i = 0; i < m; i++) Ar[i * (n - ndrop) + nr] = g_A[i * n + j];
        nr++;
    }
    return (double)ref_lstsq(Ar, g_b, m, nr, xr);
}

/* With a right-hand side in range(A) further components may come out exactly
 * zero, so only the dropped ones are then required (exact_zeros = 0). */
static void check_rank_deficient(int m, int n, int rank, double rmin, int expect, int exact_zeros)
{
    lindy_la_info_t info;
    fill(g_x, n, SENTINEL);
    if (expect == LINDY_ERR_SINGULAR) EXPECT(expect, lindy_la_solve(g_x, g_A, g_b, n, 0.0, &g_w, &info));
    else EXPECT(expect, lindy_la_lstsq(g_x, g_A, g_b, m, n, 0.0, &g_w, &info));
    assert_int_equal(info.rank, rank);
    assert_all_finite(g_x, n);
    if (exact_zeros) assert_int_equal(count_zeros(g_x, n), n - rank);
    else assert_true(count_zeros(g_x, n) >= n - rank);
    assert_true(info.rdiag_min <= lindy_la_default_rcond(n) * info.rdiag_max);
    if (rank == 0) assert_true(info.rdiag_max == 0.0);
    assert_true(fabs(info.resid - rmin) <= 1e-10 * (1.0 + rmin));
    assert_true(fabs((double)resid_ld(g_A, g_b, m, n, g_x) - rmin) <= 1e-10 * (1.0 + rmin));
}

TEST_CASE(test_lstsq_duplicate_column)
{
    test_rng_t r;
    test_rng_seed(&r, 0xD0B1E);
    const int drop = 3;
    make_duplicate_column(&r, 12, 5, 1, 3);
    check_rank_deficient(12, 5, 4, reduced_resid(12, 5, &drop, 1), LINDY_ERR_RANK, 1);
}

TEST_CASE(test_lstsq_zero_column)
{
    test_rng_t r;
    test_rng_seed(&r, 0x2E50);
    const int drop = 2;
    make_problem(&r, 10, 4, 10.0, 0.1, g_A, g_b);
    for (int i = 0; i < 10; i++) g_A[i * 4 + drop] = 0.0;
    check_rank_deficient(10, 4, 3, reduced_resid(10, 4, &drop, 1), LINDY_ERR_RANK, 1);
    assert_true(g_x[drop] == 0.0);
    print_result("lstsq_zero_column", 10, 4, g_x);
}

/* Six columns spanning a three-dimensional range: columns 3..5 mix 0..2. */
TEST_CASE(test_lstsq_rank_three_of_six)
{
    test_rng_t r;
    test_rng_seed(&r, 0x36);
    const int m = 9, n = 6, drop[3] = {3, 4, 5};
    for (int i = 0; i < m; i++) {
        for (int j = 0; j < 3; j++) g_A[i * n + j] = test_rng_uniform(&r, -1.0, 1.0);
        g_A[i * n + 3] = g_A[i * n + 0] + g_A[i * n + 1];
        g_A[i * n + 4] = 0.5 * g_A[i * n + 1] - 2.0 * g_A[i * n + 2];
        g_A[i * n + 5] = g_A[i * n + 0] - 0.25 * g_A[i * n + 2];
        g_b[i] = test_rng_uniform(&r, -1.0, 1.0);
    }
    check_rank_deficient(m, n, 3, reduced_resid(m, n, drop, 3), LINDY_ERR_RANK, 1);
}

TEST_CASE(test_lstsq_zero_matrix)
{
    fill(g_A, 8 * 3, 0.0);
    for (int i = 0; i < 8; i++) g_b[i] = i - 3.5;
    check_rank_deficient(8, 3, 0, test_norm(g_b, 8), LINDY_ERR_RANK, 1);
}

TEST_CASE(test_solve_singular)
{
    test_rng_t r;
    test_rng_seed(&r, 0x5146);
    const int drop = 4;
    make_duplicate_column(&r, 5, 5, 0, 4);
    check_rank_deficient(5, 5, 4, reduced_resid(5, 5, &drop, 1), LINDY_ERR_SINGULAR, 1);
    /* A consistent right-hand side is still solved exactly. */
    for (int i = 0; i < 5; i++) g_b[i] = g_A[i * 5 + 0] - 2.0 * g_A[i * 5 + 2];
    check_rank_deficient(5, 5, 4, 0.0, LINDY_ERR_SINGULAR, 0);
}

/* rcond decides the rank: singular values geometric from 1 to 1e-10. */
TEST_CASE(test_rcond_threshold)
{
    test_rng_t r;
    test_rng_seed(&r, 0x4C0D);
    make_problem(&r, 8, 4, 1e10, 0.0, g_A, g_b);
    for (int i = 0; i < 8; i++) g_b[i] = test_rng_uniform(&r, -1.0, 1.0);
    lindy_la_info_t info;
    EXPECT(LINDY_OK, lindy_la_lstsq(g_x, g_A, g_b, 8, 4, 1e-14, &g_w, &info));
    assert_int_equal(info.rank, 4);
    EXPECT(LINDY_ERR_RANK, lindy_la_lstsq(g_x, g_A, g_b, 8, 4, 1e-2, &g_w, &info));
    assert_true(info.rank >= 1 && info.rank < 4);
    assert_int_equal(count_zeros(g_x, 4), 4 - info.rank);
    assert_true(lindy_la_default_rcond(8) == 8.0 * LINDY_REAL_EPS);
}

//---------------------------------- bad inputs ---------------------------------

TEST_CASE(test_bad_arguments)
{
    double A[MAXA], b[MAXA], x[MAXC];
    const double bad[] = {NAN, INFINITY, -INFINITY};
    const int E = LINDY_ERR_ARG;
    lindy_la_work_t *w = &g_w;
    fill(A, MAXA, 1.0);
    fill(b, MAXA, 1.0);
    fill(x, MAXC, SENTINEL);
    for (int k = 0; k < 4; k++) { /* each pointer NULL in turn */
        double *xp = k == 0 ? NULL : x;
        const double *Ap = k == 1 ? NULL : A, *bp = k == 2 ? NULL : b;
        lindy_la_work_t *wp = k == 3 ? NULL : w;
        EXPECT(E, lindy_la_lstsq(xp, Ap, bp, 4, 2, 0.0, wp, NULL));
        EXPECT(E, lindy_la_dls(xp, Ap, bp, 4, 2, 0.1, wp, NULL));
        EXPECT(E, lindy_la_solve(xp, Ap, bp, 2, 0.0, wp, NULL));
    }
    for (int k = 0; k < 3; k++) { /* rcond and mu must be finite */
        EXPECT(E, lindy_la_lstsq(x, A, b, 4, 2, bad[k], w, NULL));
        EXPECT(E, lindy_la_dls(x, A, b, 4, 2, bad[k], w, NULL));
        EXPECT(E, lindy_la_solve(x, A, b, 2, bad[k], w, NULL));
    }
    EXPECT(E, lindy_la_lstsq(x, A, b, 2, 3, 0.0, w, NULL));
    EXPECT(E, lindy_la_lstsq(x, A, b, 4, 0, 0.0, w, NULL));
    EXPECT(E, lindy_la_lstsq(x, A, b, 40, MAXC + 1, 0.0, w, NULL));
    EXPECT(E, lindy_la_lstsq(x, A, b, MAXR + 1, 1, 0.0, w, NULL));
    EXPECT(E, lindy_la_dls(x, A, b, -1, 2, 0.1, w, NULL));
    EXPECT(E, lindy_la_dls(x, A, b, 4, 0, 0.1, w, NULL));
    EXPECT(E, lindy_la_dls(x, A, b, 4, MAXC + 1, 0.1, w, NULL));
    EXPECT(E, lindy_la_dls(x, A, b, MAXR + 1, MAXC, 0.1, w, NULL));
    EXPECT(E, lindy_la_dls(x, A, b, 4, 2, -0.1, w, NULL));
    EXPECT(E, lindy_la_solve(x, A, b, 0, 0.0, w, NULL));
    EXPECT(E, lindy_la_solve(x, A, b, MAXC + 1, 0.0, w, NULL));
    assert_untouched(x, MAXC);
}

TEST_CASE(test_nonfinite_inputs)
{
    const double bad[] = {NAN, INFINITY, -INFINITY};
    double A[6 * 4], b[6], x[4];
    for (int t = 0; t < 6; t++) {
        for (int i = 0; i < 24; i++) A[i] = (i % 5 == 0) ? 2.0 : 0.25 * i;
        fill(b, 6, 1.0);
        if (t < 3) A[7] = bad[t]; else b[5] = bad[t - 3];
        fill(x, 4, SENTINEL);
        EXPECT(LINDY_ERR_NONFINITE, lindy_la_lstsq(x, A, b, 6, 4, 0.0, &g_w, NULL));
        EXPECT(LINDY_ERR_NONFINITE, lindy_la_dls(x, A, b, 6, 4, 0.1, &g_w, NULL));
        if (t < 3) A[3] = bad[t]; else b[3] = bad[t - 3]; /* inside the leading 4 x 4 */
        EXPECT(LINDY_ERR_NONFINITE, lindy_la_solve(x, A, b, 4, 0.0, &g_w, NULL));
        assert_untouched(x, 4);
    }
}

/* A finite solution that overflows the scalar type is refused, x untouched. */
TEST_CASE(test_solution_overflow)
{
    double A[4 * 4] = {0}, b[4], x[4];
    for (int i = 0; i < 4; i++) {
        A[i * 4 + i] = 1e-300;
        b[i] = 1e300;
    }
    fill(x, 4, SENTINEL);
    EXPECT(LINDY_ERR_NONFINITE, lindy_la_solve(x, A, b, 4, 0.0, &g_w, NULL));
    EXPECT(LINDY_ERR_NONFINITE, lindy_la_lstsq(x, A, b, 4, 4, 0.0, &g_w, NULL));
    EXPECT(LINDY_ERR_NONFINITE, lindy_la_dls(x, A, b, 4, 4, 1e-301, &g_w, NULL));
    assert_untouched(x, 4);
}

TEST_CASE(test_backend_name)
{
    const char *be = lindy_la_backend();
    assert_true(strcmp(be, "ref") == 0 || strcmp(be, "eigen") == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_backend_name),
        cmocka_unit_test(test_lstsq_well_conditioned),
        cmocka_unit_test(test_solve_well_conditioned),
        cmocka_unit_test(test_lstsq_extreme_scales),
        cmocka_unit_test(test_dls_matches_normal_equations),
        cmocka_unit_test(test_dls_capacity_edges),
        cmocka_unit_test(test_dls_small_mu_approaches_lstsq),
        cmocka_unit_test(test_dls_rank_deficient),
        cmocka_unit_test(test_lstsq_duplicate_column),
        cmocka_unit_test(test_lstsq_zero_column),
        cmocka_unit_test(test_lstsq_rank_three_of_six),
        cmocka_unit_test(test_lstsq_zero_matrix),
        cmocka_unit_test(test_solve_singular),
        cmocka_unit_test(test_rcond_threshold),
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_nonfinite_inputs),
        cmocka_unit_test(test_solution_overflow),
    };
    printf("LA_BACKEND %s\n", lindy_la_backend());
    return cmocka_run_group_tests(tests, NULL, NULL);
}
