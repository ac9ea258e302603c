/* lindy core linear algebra: plain C11 reference backend of la.h.
 *
 * One path serves all three solvers: the (possibly damped) system is copied
 * into the workspace in column-major order, factorised by Householder QR with
 * column pivoting, A P = Q R, and solved from R by back substitution on the
 * leading rank x rank block (basic solution). The normal equations are never
 * formed, so the conditioning seen by the solver is cond(A), not cond(A)^2.
 *
 * The input is scaled by powers of two before factorising. Power-of-two
 * scaling is exact, so results are unchanged for ordinary data, while the
 * sums of squares inside the reflectors cannot overflow for huge entries
 * (or underflow for tiny ones); a solver that may be handed any finite
 * input must not return NaN.
 *
 * Arithmetic is restricted to + - * / sqrt fabs, evaluated in a fixed order,
 * so the results are reproducible on targets without FMA.
 */
#include "la.h"

#include "../lindy_vec.h"

#ifdef LINDY_REAL_FLOAT
#define LA_SCALE_STEP 65536.0f /* 2^16: 288 squares of 2^16 stay far below FLT_MAX */
#define LA_SCALE_MAX_STEPS 7   /* 2^(16*7) is the largest step power below FLT_MAX */
#else
#define LA_SCALE_STEP 18446744073709551616.0 /* 2^64 */
#define LA_SCALE_MAX_STEPS 15                /* 2^(64*15) is the largest below DBL_MAX */
#endif

/* Offsets into lindy_la_work_t.aux (4 * LINDY_LA_MAX_COLS entries). */
#define LA_AUX_TAU 0
#define LA_AUX_XS (LINDY_LA_MAX_COLS)
#define LA_AUX_X (2 * LINDY_LA_MAX_COLS)
#define LA_AUX_NORM (3 * LINDY_LA_MAX_COLS)

/** One problem [A; mu I] x = [b; 0] as seen by the shared solve path. */
typedef struct {
    const lindy_real_t *A; /* m x n row-major */
    const lindy_real_t *b; /* m */
    int m;                 /* rows of A */
    int rows;              /* rows factorised: m, or m + n when damped */
    int n;
    lindy_real_t mu;       /* damping; used only when rows > m */
    lindy_real_t pa, pb;   /* power-of-two scales of the matrix and of b */
} la_prob_t;

//---------------------------------- scalar helpers -----------------------------

static lindy_real_t la_max_abs(const lindy_real_t *v, int count)
{
    lindy_real_t s = LINDY_R(0.0);
    for (int i = 0; i < count; i++) {
        lindy_real_t a = LINDY_FABS(v[i]);
        if (a > s) s = a;
    }
    return s;
}

/** Power of two p with s * p inside [1/STEP, STEP) where representable. */
static lindy_real_t la_pow2_scale(lindy_real_t s)
{
    const lindy_real_t step = LA_SCALE_STEP;
    const lindy_real_t inv = LINDY_R(1.0) / LA_SCALE_STEP;
    lindy_real_t p = LINDY_R(1.0);
    if (s == LINDY_R(0.0)) return p;
    for (int i = 0; i < LA_SCALE_MAX_STEPS && s * p >= step; i++) p *= inv;
    for (int i = 0; i < LA_SCALE_MAX_STEPS && s * p < inv; i++) p *= step;
    return p;
}

//---------------------------------- factorisation ------------------------------

/** Copies p->pa * [A; mu I] column-major into w->qr and p->pb * [b; 0] into w->rhs. */
static void la_load(lindy_la_work_t *w, const la_prob_t *p)
{
    const int rows = p->rows, n = p->n;
    for (int j = 0; j < n; j++) {
        lindy_real_t *col = w->qr + j * rows;
        for (int i = 0; i < p->m; i++) col[i] = p->A[i * n + j] * p->pa;
        for (int i = p->m; i < rows; i++) col[i] = LINDY_R(0.0);
        if (rows > p->m) col[p->m + j] = p->mu * p->pa;
        w->perm[j] = j;
    }
    for (int i = 0; i < p->m; i++) w->rhs[i] = p->b[i] * p->pb;
    for (int i = p->m; i < rows; i++) w->rhs[i] = LINDY_R(0.0);
}

/** Moves the trailing column of largest remaining norm to position k. */
static void la_pivot(lindy_la_work_t *w, int rows, int n, int k)
{
    lindy_real_t *norm = w->aux + LA_AUX_NORM;
    int best = k;
    /* Norms are recomputed at every step rather than downdated: n is small,
     * and recomputing avoids the cancellation that downdating has to detect. */
    for (int j = k; j < n; j++) {
        const lindy_real_t *col = w->qr + j * rows;
        lindy_real_t s = LINDY_R(0.0);
        for (int i = k; i < rows; i++) s += col[i] * col[i];
        norm[j] = s;
        if (s > norm[best]) best = j;
    }
    if (best == k) return;
    lindy_real_t *a = w->qr + k * rows, *c = w->qr + best * rows;
    for (int i = 0; i < rows; i++) {
        lindy_real_t t = a[i];
        a[i] = c[i];
        c[i] = t;
    }
    int t = w->perm[k];
    w->perm[k] = w->perm[best];
    w->perm[best] = t;
}

/**
 * Turns v[0..len) into a Householder reflector H = I - tau u u^T with
 * u = [1; v[1..len)] and H v = beta e1; stores beta in v[0] and returns tau.
 * beta takes the sign opposite to v[0] so that alpha - beta does not cancel.
 */
static lindy_real_t la_householder(lindy_real_t *v, int len)
{
    const lindy_real_t alpha = v[0];
    lindy_real_t tail = LINDY_R(0.0);
    for (int i = 1; i < len; i++) tail += v[i] * v[i];
    if (tail == LINDY_R(0.0)) return LINDY_R(0.0);
    lindy_real_t beta = LINDY_SQRT(alpha * alpha + tail);
    if (alpha >= LINDY_R(0.0)) beta = -beta;
    const lindy_real_t d = alpha - beta;
    for (int i = 1; i < len; i++) v[i] = v[i] / d;
    v[0] = beta;
    return (beta - alpha) / beta;
}

/** y[0..len) <- (I - tau u u^T) y with u = [1; v[1..len)]. */
static void la_reflect(const lindy_real_t *v, lindy_real_t tau, lindy_real_t *y, int len)
{
    if (tau == LINDY_R(0.0)) return;
    lindy_real_t s = y[0];
    for (int i = 1; i < len; i++) s += v[i] * y[i];
    s *= tau;
    y[0] -= s;
    for (int i = 1; i < len; i++) y[i] -= s * v[i];
}

/** In-place A P = Q R of the rows x n matrix in w->qr; tau in aux, P in perm. */
static void la_factor(lindy_la_work_t *w, int rows, int n)
{
    lindy_real_t *tau = w->aux + LA_AUX_TAU;
    for (int k = 0; k < n; k++) {
        la_pivot(w, rows, n, k);
        lindy_real_t *vk = w->qr + k * rows + k;
        tau[k] = la_householder(vk, rows - k);
        for (int j = k + 1; j < n; j++) la_reflect(vk, tau[k], w->qr + j * rows + k, rows - k);
    }
}

//---------------------------------- solution -----------------------------------

static lindy_real_t la_rdiag(const lindy_la_work_t *w, int rows, int k)
{
    return LINDY_FABS(w->qr[k * rows + k]);
}

/**
 * Leading number of pivots with |R_kk| > rcond |R_00|. Pivoting keeps |R_kk|
 * non-increasing, so this is the count la.h specifies, and the basic
 * solution can use the leading rank x rank block of R.
 */
static int la_rank(const lindy_la_work_t *w, int rows, int n, lindy_real_t rcond)
{
    const lindy_real_t thr = rcond * la_rdiag(w, rows, 0);
    int r = 0;
    while (r < n && la_rdiag(w, rows, r) > thr) r++;
    return r;
}

/** rhs <- Q^T rhs for the first rank reflectors (the rest do not reach x). */
static void la_apply_qt(lindy_la_work_t *w, int rows, int rank)
{
    const lindy_real_t *tau = w->aux + LA_AUX_TAU;
    for (int k = 0; k < rank; k++) la_reflect(w->qr + k * rows + k, tau[k], w->rhs + k, rows - k);
}

/** Basic solution of R z = Q^T b, scattered through P into aux[XS]. */
static void la_back_subst(lindy_la_work_t *w, int rows, int n, int rank)
{
    lindy_real_t *z = w->rhs;
    lindy_real_t *xs = w->aux + LA_AUX_XS;
    for (int k = rank - 1; k >= 0; k--) {
        lindy_real_t s = z[k];
        for (int j = k + 1; j < rank; j++) s -= w->qr[j * rows + k] * z[j];
        z[k] = s / w->qr[k * rows + k];
    }
    for (int k = 0; k < n; k++) xs[w->perm[k]] = k < rank ? z[k] : LINDY_R(0.0);
}

/** aux[X] <- unscaled solution; 0 if it overflowed the scalar type. */
static int la_unscale(lindy_la_work_t *w, const la_prob_t *p)
{
    const lindy_real_t *xs = w->aux + LA_AUX_XS;
    lindy_real_t *x = w->aux + LA_AUX_X;
    for (int j = 0; j < p->n; j++) x[j] = xs[j] * p->pa / p->pb;
    return lindy_allfinite(x, p->n);
}

/** ||[A; mu I] x - [b; 0]||, evaluated on the scaled system so it cannot overflow. */
static lindy_real_t la_resid(const lindy_la_work_t *w, const la_prob_t *p)
{
    const lindy_real_t *xs = w->aux + LA_AUX_XS;
    const int n = p->n;
    lindy_real_t ss = LINDY_R(0.0);
    for (int i = 0; i < p->m; i++) {
        lindy_real_t r = -(p->b[i] * p->pb);
        for (int j = 0; j < n; j++) r += (p->A[i * n + j] * p->pa) * xs[j];
        ss += r * r;
    }
    if (p->rows > p->m) {
        for (int j = 0; j < n; j++) {
            lindy_real_t r = (p->mu * p->pa) * xs[j];
            ss += r * r;
        }
    }
    return LINDY_SQRT(ss) / p->pb;
}

static void la_fill_info(const lindy_la_work_t *w, const la_prob_t *p, int rank, lindy_la_info_t *info)
{
    lindy_real_t dmin = la_rdiag(w, p->rows, 0);
    for (int k = 1; k < p->n; k++) {
        lindy_real_t d = la_rdiag(w, p->rows, k);
        if (d < dmin) dmin = d;
    }
    info->rank = rank;
    /* R of the scaled matrix is pa times R of the caller's matrix. */
    info->rdiag_max = la_rdiag(w, p->rows, 0) / p->pa;
    info->rdiag_min = dmin / p->pa;
    info->resid = la_resid(w, p);
}

/**
 * Shared path after validation: scale, factorise, solve, write x.
 * deficient is the status returned when rank < n.
 */
static int la_run(lindy_real_t *x, la_prob_t *p, lindy_real_t rcond, lindy_la_work_t *w,
                  lindy_la_info_t *info, int deficient)
{
    lindy_real_t amax = la_max_abs(p->A, p->m * p->n);
    if (p->rows > p->m && p->mu > amax) amax = p->mu;
    p->pa = la_pow2_scale(amax);
    p->pb = la_pow2_scale(la_max_abs(p->b, p->m));
    if (rcond <= LINDY_R(0.0)) rcond = lindy_la_default_rcond(p->n);

    la_load(w, p);
    la_factor(w, p->rows, p->n);
    const int rank = la_rank(w, p->rows, p->n, rcond);
    la_apply_qt(w, p->rows, rank);
    la_back_subst(w, p->rows, p->n, rank);
    if (!la_unscale(w, p)) return LINDY_ERR_NONFINITE;

    for (int j = 0; j < p->n; j++) x[j] = w->aux[LA_AUX_X + j];
    if (info != NULL) la_fill_info(w, p, rank, info);
    return rank < p->n ? deficient : LINDY_OK;
}

//---------------------------------- validation ---------------------------------

static int la_check_ptrs(const lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b,
                         const lindy_la_work_t *w)
{
    return x != NULL && A != NULL && b != NULL && w != NULL;
}

static int la_check_inputs(const la_prob_t *p)
{
    if (!lindy_allfinite(p->A, p->m * p->n) || !lindy_allfinite(p->b, p->m)) return LINDY_ERR_NONFINITE;
    return LINDY_OK;
}

//---------------------------------- public API ---------------------------------

lindy_real_t lindy_la_default_rcond(int n)
{
    return (lindy_real_t)(n > 1 ? n : 1) * LINDY_REAL_EPS;
}

const char *lindy_la_backend(void)
{
    return "ref";
}

/* Also the solver of the IDM least squares A Gamma = -b, thesis (2.114): QR
 * keeps its accuracy where (A^T A)^-1 A^T would lose half the digits. */
int lindy_la_lstsq(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int m, int n,
                   lindy_real_t rcond, lindy_la_work_t *w, lindy_la_info_t *info)
{
    if (!la_check_ptrs(x, A, b, w) || n < 1 || m < n) return LINDY_ERR_ARG;
    if (n > LINDY_LA_MAX_COLS || m > LINDY_LA_MAX_ROWS || !isfinite(rcond)) return LINDY_ERR_ARG;
    la_prob_t p = {A, b, m, m, n, LINDY_R(0.0), LINDY_R(1.0), LINDY_R(1.0)};
    int st = la_check_inputs(&p);
    if (st != LINDY_OK) return st;
    return la_run(x, &p, rcond, w, info, LINDY_ERR_RANK);
}

/* Damped least squares, thesis (3.31)-(3.32): the minimiser of
 * ||A x - b||^2 + mu^2 ||x||^2 is the least-squares solution of the stacked
 * system [A; mu I] x = [b; 0], solved here by QR instead of through
 * (A^T A + mu^2 I)^-1 A^T b, whose conditioning would be squared. */
int lindy_la_dls(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int m, int n,
                 lindy_real_t mu, lindy_la_work_t *w, lindy_la_info_t *info)
{
    if (!la_check_ptrs(x, A, b, w) || n < 1 || m < 0 || n > LINDY_LA_MAX_COLS) return LINDY_ERR_ARG;
    if (m > LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS - n) return LINDY_ERR_ARG;
    if (!isfinite(mu) || mu < LINDY_R(0.0)) return LINDY_ERR_ARG;
    la_prob_t p = {A, b, m, m + n, n, mu, LINDY_R(1.0), LINDY_R(1.0)};
    int st = la_check_inputs(&p);
    if (st != LINDY_OK) return st;
    return la_run(x, &p, LINDY_R(0.0), w, info, LINDY_ERR_RANK);
}

int lindy_la_solve(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int n,
                   lindy_real_t rcond, lindy_la_work_t *w, lindy_la_info_t *info)
{
    if (!la_check_ptrs(x, A, b, w) || n < 1 || n > LINDY_LA_MAX_COLS || !isfinite(rcond)) return LINDY_ERR_ARG;
    la_prob_t p = {A, b, n, n, n, LINDY_R(0.0), LINDY_R(1.0), LINDY_R(1.0)};
    int st = la_check_inputs(&p);
    if (st != LINDY_OK) return st;
    return la_run(x, &p, rcond, w, info, LINDY_ERR_SINGULAR);
}
