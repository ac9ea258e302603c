/* lindy core linear algebra: Eigen 3.4 backend of la.h.
 *
 * Same contract and same steps as la_ref.c (power-of-two scaling, pivoted
 * Householder QR, basic solution from the leading rank x rank block of R),
 * but the factorisation is Eigen's ColPivHouseholderQR, so the two backends
 * check each other. The decomposition runs in place on an Eigen::Ref to the
 * caller's lindy_la_work_t, so the matrix and right-hand side live in the
 * workspace; every other Eigen object has a fixed maximum size, which keeps
 * Eigen off the heap. The QR object itself (pivot and coefficient vectors,
 * under 1 KiB) is on the stack. Eigen's solve() is not used because it
 * copies the right-hand side into a stack temporary of the maximum row count.
 */
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/QR>

extern "C" {
#include "la.h"
}

namespace {

typedef lindy_real_t Real;

const int kMaxRows = LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS; /* rows of [A; mu I] */
const int kMaxCols = LINDY_LA_MAX_COLS;

typedef Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxRows, kMaxCols> WorkMat;
typedef Eigen::Matrix<Real, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRows, 1> WorkVec;
typedef Eigen::Matrix<Real, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxCols, 1> ColVec;
typedef Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxRows, kMaxCols> InMat;
typedef Eigen::Map<const InMat> InMap;
typedef Eigen::Map<const WorkVec> InVecMap;
/* The QR sees the workspace through a Ref whose row count has no
 * compile-time maximum. With a fixed maximum Eigen would size the temporaries
 * of every reflector update by the full row capacity (two such vectors in one
 * frame); without it they are sized by the actual rows and put on the stack
 * (la_eigen_config.h). The column maximum stays fixed, which
 * keeps the pivot and coefficient vectors of the QR object off the heap. */
typedef Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, Eigen::Dynamic, kMaxCols> QrMat;
typedef Eigen::Ref<QrMat> QrRef;
typedef Eigen::ColPivHouseholderQR<QrRef> Qr;

#ifdef LINDY_REAL_FLOAT
const Real kScaleStep = 65536.0f; /* 2^16: a few hundred squares of 2^16 stay far below FLT_MAX */
const int kScaleMaxSteps = 7;     /* 2^(16*7) is the largest step power below FLT_MAX */
#else
const Real kScaleStep = 18446744073709551616.0; /* 2^64 */
const int kScaleMaxSteps = 15;                  /* 2^(64*15) is the largest below DBL_MAX */
#endif

/* Offsets into lindy_la_work_t.aux, as in la_ref.c. */
const int kAuxXs = LINDY_LA_MAX_COLS;
const int kAuxX = 2 * LINDY_LA_MAX_COLS;

/** One problem [A; mu I] x = [b; 0] as seen by the shared solve path. */
struct Prob {
    InMap A;
    InVecMap b;
    int m;     /* rows of A */
    int rows;  /* rows factorised: m, or m + n when damped */
    int n;
    Real mu;   /* damping; used only when rows > m */
    Real pa;   /* power-of-two scale of the matrix */
    Real pb;   /* power-of-two scale of b */

    Prob(const Real *A_, const Real *b_, int m_, int rows_, int n_, Real mu_)
        : A(A_, m_, n_), b(b_, m_), m(m_), rows(rows_), n(n_), mu(mu_), pa(1), pb(1) {}
    bool damped() const { return rows > m; }
};

//---------------------------------- scalar helpers -----------------------------

inline Real la_sqrt(Real v)
{
#ifdef LINDY_REAL_FLOAT
    return sqrtf(v);
#else
    return sqrt(v);
#endif
}

template <typename Derived>
Real max_abs(const Eigen::MatrixBase<Derived> &v)
{
    return v.size() == 0 ? Real(0) : v.cwiseAbs().maxCoeff();
}

/** Power of two p with s * p inside [1/STEP, STEP) where representable. */
Real pow2_scale(Real s)
{
    const Real inv = Real(1) / kScaleStep;
    Real p = Real(1);
    if (s == Real(0)) return p;
    for (int i = 0; i < kScaleMaxSteps && s * p >= kScaleStep; i++) p *= inv;
    for (int i = 0; i < kScaleMaxSteps && s * p < inv; i++) p *= kScaleStep;
    return p;
}

//---------------------------------- solve path ---------------------------------

/** Copies pa [A; mu I] into w->qr (column-major) and pb [b; 0] into w->rhs. */
void load(lindy_la_work_t *w, const Prob &p)
{
    Eigen::Map<WorkMat> q(w->qr, p.rows, p.n);
    Eigen::Map<WorkVec> c(w->rhs, p.rows);
    q.topRows(p.m) = p.A * p.pa;
    c.head(p.m) = p.b * p.pb;
    if (p.damped()) {
        q.bottomRows(p.n).setZero();
        q.bottomRows(p.n).diagonal().setConstant(p.mu * p.pa);
        c.tail(p.n).setZero();
    }
}

/* The steps after the factorisation are noinline so that their locals are
 * not part of run()'s frame, which is live throughout the QR. */

/** rhs <- Q^T rhs for the first rank reflectors (the rest do not reach x). */
__attribute__((noinline)) void apply_qt(lindy_la_work_t *w, const Qr &qr, int rows, int rank)
{
    Eigen::Map<WorkVec> c(w->rhs, rows);
    Real scratch = Real(0);
    for (int k = 0; k < rank; k++) {
        c.tail(rows - k).applyHouseholderOnTheLeft(qr.matrixQR().col(k).tail(rows - k - 1),
                                                   qr.hCoeffs().coeff(k), &scratch);
    }
}

/** Basic solution of R z = Q^T b, scattered through P into aux[Xs]. */
__attribute__((noinline)) void back_subst(lindy_la_work_t *w, const Qr &qr, int rows, int n, int rank)
{
    Eigen::Map<WorkVec> z(w->rhs, rows);
    Real *xs = w->aux + kAuxXs;
    if (rank > 0) {
        qr.matrixQR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>().solveInPlace(z.head(rank));
    }
    const auto &perm = qr.colsPermutation().indices();
    for (int k = 0; k < n; k++) {
        w->perm[k] = perm.coeff(k);
        xs[perm.coeff(k)] = k < rank ? z.coeff(k) : Real(0);
    }
}

/** aux[X] <- unscaled solution; false if it overflowed the scalar type. */
bool unscale(lindy_la_work_t *w, const Prob &p)
{
    Eigen::Map<const ColVec> xs(w->aux + kAuxXs, p.n);
    Eigen::Map<ColVec> x(w->aux + kAuxX, p.n);
    x = xs * p.pa / p.pb;
    return x.allFinite();
}

/** ||[A; mu I] x - [b; 0]||, evaluated on the scaled system so it cannot overflow. */
Real resid(const lindy_la_work_t *w, const Prob &p)
{
    Eigen::Map<const ColVec> xs(w->aux + kAuxXs, p.n);
    Real ss = Real(0);
    for (int i = 0; i < p.m; i++) {
        const Real r = (p.A.row(i) * p.pa).dot(xs.transpose()) - p.b.coeff(i) * p.pb;
        ss += r * r;
    }
    if (p.damped()) ss += (xs * (p.mu * p.pa)).squaredNorm();
    return la_sqrt(ss) / p.pb;
}

__attribute__((noinline)) void fill_info(const lindy_la_work_t *w, const Qr &qr, const Prob &p, int rank, lindy_la_info_t *info)
{
    const auto rdiag = qr.matrixQR().diagonal().head(p.n).cwiseAbs();
    info->rank = rank;
    /* R of the scaled matrix is pa times R of the caller's matrix. */
    info->rdiag_max = rdiag.coeff(0) / p.pa;
    info->rdiag_min = rdiag.minCoeff() / p.pa;
    info->resid = resid(w, p);
}

/**
 * Shared path after validation: scale, factorise, solve, write x.
 * deficient is the status returned when rank < n.
 */
int run(Real *x, Prob &p, Real rcond, lindy_la_work_t *w, lindy_la_info_t *info, int deficient)
{
    Real amax = max_abs(p.A);
    if (p.damped() && p.mu > amax) amax = p.mu;
    p.pa = pow2_scale(amax);
    p.pb = pow2_scale(max_abs(p.b));
    if (rcond <= Real(0)) rcond = lindy_la_default_rcond(p.n);

    load(w, p);
    Eigen::Map<WorkMat> q(w->qr, p.rows, p.n);
    Qr qr(q);
    /* Eigen counts |R_kk| > rcond * max_k |R_kk|; pivoting makes that
     * maximum |R_00|, the reference la.h uses. */
    qr.setThreshold(rcond);
    const int rank = static_cast<int>(qr.rank());
    apply_qt(w, qr, p.rows, rank);
    back_subst(w, qr, p.rows, p.n, rank);
    if (!unscale(w, p)) return LINDY_ERR_NONFINITE;

    Eigen::Map<ColVec>(x, p.n) = Eigen::Map<const ColVec>(w->aux + kAuxX, p.n);
    if (info != NULL) fill_info(w, qr, p, rank, info);
    return rank < p.n ? deficient : LINDY_OK;
}

//---------------------------------- validation ---------------------------------

bool ptrs_ok(const Real *x, const Real *A, const Real *b, const lindy_la_work_t *w)
{
    return x != NULL && A != NULL && b != NULL && w != NULL;
}

int check_inputs(const Prob &p)
{
    return (p.A.allFinite() && p.b.allFinite()) ? LINDY_OK : LINDY_ERR_NONFINITE;
}

} // namespace

//---------------------------------- public API ---------------------------------

extern "C" lindy_real_t lindy_la_default_rcond(int n)
{
    return static_cast<Real>(n > 1 ? n : 1) * LINDY_REAL_EPS;
}

extern "C" const char *lindy_la_backend(void)
{
    return "eigen";
}

/* Also the solver of the IDM least squares A Gamma = -b, thesis (2.114): QR
 * keeps its accuracy where (A^T A)^-1 A^T would lose half the digits. */
extern "C" int lindy_la_lstsq(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int m, int n,
                              lindy_real_t rcond, lindy_la_work_t *w, lindy_la_info_t *info)
{
    if (!ptrs_ok(x, A, b, w) || n < 1 || m < n) return LINDY_ERR_ARG;
    if (n > LINDY_LA_MAX_COLS || m > LINDY_LA_MAX_ROWS || !std::isfinite(rcond)) return LINDY_ERR_ARG;
    Prob p(A, b, m, m, n, Real(0));
    const int st = check_inputs(p);
    if (st != LINDY_OK) return st;
    return run(x, p, rcond, w, info, LINDY_ERR_RANK);
}

/* Damped least squares, thesis (3.31)-(3.32): the minimiser of
 * ||A x - b||^2 + mu^2 ||x||^2 is the least-squares solution of the stacked
 * system [A; mu I] x = [b; 0], solved here by QR instead of through
 * (A^T A + mu^2 I)^-1 A^T b, whose conditioning would be squared. */
extern "C" int lindy_la_dls(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int m, int n,
                            lindy_real_t mu, lindy_la_work_t *w, lindy_la_info_t *info)
{
    if (!ptrs_ok(x, A, b, w) || n < 1 || m < 0 || n > LINDY_LA_MAX_COLS) return LINDY_ERR_ARG;
    if (m > LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS - n) return LINDY_ERR_ARG;
    if (!std::isfinite(mu) || mu < Real(0)) return LINDY_ERR_ARG;
    Prob p(A, b, m, m + n, n, mu);
    const int st = check_inputs(p);
    if (st != LINDY_OK) return st;
    return run(x, p, Real(0), w, info, LINDY_ERR_RANK);
}

extern "C" int lindy_la_solve(lindy_real_t *x, const lindy_real_t *A, const lindy_real_t *b, int n,
                              lindy_real_t rcond, lindy_la_work_t *w, lindy_la_info_t *info)
{
    if (!ptrs_ok(x, A, b, w) || n < 1 || n > LINDY_LA_MAX_COLS || !std::isfinite(rcond)) return LINDY_ERR_ARG;
    Prob p(A, b, n, n, n, Real(0));
    const int st = check_inputs(p);
    if (st != LINDY_OK) return st;
    return run(x, p, rcond, w, info, LINDY_ERR_SINGULAR);
}
