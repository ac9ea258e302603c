/* Small fixed-size vector and matrix helpers used across the core.
 * Output first, sizes in the signature (MuJoCo's mju_ style). 3x3 and
 * other matrices are row-major. Everything is static inline so that the
 * helpers cost nothing and add no symbols to the core archive.
 */
#ifndef LINDY_VEC_H
#define LINDY_VEC_H

#include <math.h>
#include <string.h>

#include "lindy_types.h"

#ifdef LINDY_REAL_FLOAT
#define LINDY_SQRT sqrtf
#define LINDY_FABS fabsf
#define LINDY_SIN sinf
#define LINDY_COS cosf
#define LINDY_ATAN2 atan2f
#define LINDY_ACOS acosf
#else
#define LINDY_SQRT sqrt
#define LINDY_FABS fabs
#define LINDY_SIN sin
#define LINDY_COS cos
#define LINDY_ATAN2 atan2
#define LINDY_ACOS acos
#endif

typedef lindy_real_t real_t;

static inline int lindy_isfinite(real_t v) { return isfinite(v) ? 1 : 0; }
static inline int lindy_allfinite(const real_t *v, int n)
{
    for (int i = 0; i < n; i++) if (!isfinite(v[i])) return 0;
    return 1;
}

static inline void lindy_zero(real_t *r, int n) { memset(r, 0, (size_t)n * sizeof(real_t)); }
static inline void lindy_copy(real_t *r, const real_t *a, int n) { memcpy(r, a, (size_t)n * sizeof(real_t)); }

static inline void lindy_v3_set(real_t r[3], real_t x, real_t y, real_t z) { r[0] = x; r[1] = y; r[2] = z; }
static inline void lindy_v3_add(real_t r[3], const real_t a[3], const real_t b[3])
{ r[0] = a[0] + b[0]; r[1] = a[1] + b[1]; r[2] = a[2] + b[2]; }
static inline void lindy_v3_sub(real_t r[3], const real_t a[3], const real_t b[3])
{ r[0] = a[0] - b[0]; r[1] = a[1] - b[1]; r[2] = a[2] - b[2]; }
static inline void lindy_v3_scl(real_t r[3], const real_t a[3], real_t s)
{ r[0] = a[0] * s; r[1] = a[1] * s; r[2] = a[2] * s; }
/** r += s a */
static inline void lindy_v3_addscl(real_t r[3], const real_t a[3], real_t s)
{ r[0] += a[0] * s; r[1] += a[1] * s; r[2] += a[2] * s; }
static inline real_t lindy_v3_dot(const real_t a[3], const real_t b[3])
{ return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline real_t lindy_v3_norm(const real_t a[3]) { return LINDY_SQRT(lindy_v3_dot(a, a)); }
/** r = a x b (thesis (2.7)-(2.8)); r may alias neither input. */
static inline void lindy_v3_cross(real_t r[3], const real_t a[3], const real_t b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}
/** r += a x b */
static inline void lindy_v3_addcross(real_t r[3], const real_t a[3], const real_t b[3])
{
    r[0] += a[1] * b[2] - a[2] * b[1];
    r[1] += a[2] * b[0] - a[0] * b[2];
    r[2] += a[0] * b[1] - a[1] * b[0];
}

/** [a]x, the skew matrix of (2.10). */
static inline void lindy_m3_skew(real_t r[9], const real_t a[3])
{
    r[0] = 0;     r[1] = -a[2]; r[2] = a[1];
    r[3] = a[2];  r[4] = 0;     r[5] = -a[0];
    r[6] = -a[1]; r[7] = a[0];  r[8] = 0;
}
static inline void lindy_m3_eye(real_t r[9], real_t s)
{
    memset(r, 0, 9 * sizeof(real_t));
    r[0] = r[4] = r[8] = s;
}
/** r = M v (3x3) */
static inline void lindy_m3_mulv(real_t r[3], const real_t m[9], const real_t v[3])
{
    r[0] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
    r[1] = m[3] * v[0] + m[4] * v[1] + m[5] * v[2];
    r[2] = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
}
/** r = A B (3x3); r must not alias A or B */
static inline void lindy_m3_mul(real_t r[9], const real_t a[9], const real_t b[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
}
/** r = M^T v (3x3) */
static inline void lindy_m3_tmulv(real_t r[3], const real_t m[9], const real_t v[3])
{
    r[0] = m[0] * v[0] + m[3] * v[1] + m[6] * v[2];
    r[1] = m[1] * v[0] + m[4] * v[1] + m[7] * v[2];
    r[2] = m[2] * v[0] + m[5] * v[1] + m[8] * v[2];
}

/** r (nc) = v^T M for a 3 x nc matrix M */
static inline void lindy_v3_tmulm(real_t *r, const real_t v[3], const real_t *mat, int nc)
{
    for (int j = 0; j < nc; j++) r[j] = v[0] * mat[j] + v[1] * mat[nc + j] + v[2] * mat[2 * nc + j];
}
/** res (nr) = mat (nr x nc) vec (nc) */
static inline void lindy_mat_mulv(real_t *res, const real_t *mat, const real_t *vec, int nr, int nc)
{
    for (int i = 0; i < nr; i++) {
        real_t s = 0;
        for (int j = 0; j < nc; j++) s += mat[i * nc + j] * vec[j];
        res[i] = s;
    }
}
/** res (nc) += mat^T (nc x nr) vec (nr) */
static inline void lindy_mat_addtmulv(real_t *res, const real_t *mat, const real_t *vec, int nr, int nc)
{
    for (int i = 0; i < nr; i++)
        for (int j = 0; j < nc; j++) res[j] += mat[i * nc + j] * vec[i];
}
/** res (n x p) = a (n x m) b (m x p) */
static inline void lindy_mat_mul(real_t *res, const real_t *a, const real_t *b, int n, int m, int p)
{
    for (int i = 0; i < n; i++)
        for (int k = 0; k < p; k++) {
            real_t s = 0;
            for (int j = 0; j < m; j++) s += a[i * m + j] * b[j * p + k];
            res[i * p + k] = s;
        }
}
/** res (n x p) += a (n x m) b (m x p) */
static inline void lindy_mat_addmul(real_t *res, const real_t *a, const real_t *b, int n, int m, int p)
{
    for (int i = 0; i < n; i++)
        for (int k = 0; k < p; k++) {
            real_t s = 0;
            for (int j = 0; j < m; j++) s += a[i * m + j] * b[j * p + k];
            res[i * p + k] += s;
        }
}

#endif /* LINDY_VEC_H */
