/* Exponential map of the freely turning pose (thesis (3.42)-(3.45)). */
#include "pose_se3.h"

#include "../lindy_vec.h"

void lindy_se3_rot_exp(const lindy_real_t phi[3], lindy_real_t rot[9])
{
    const real_t th2 = lindy_v3_dot(phi, phi), th = LINDY_SQRT(th2);
    /* sin(th)/th and (1 - cos(th))/th^2; their series below 1e-4 rad, where the closed forms cancel */
    real_t a, b;
    if (th < LINDY_R(1e-4)) {
        a = 1 - th2 / 6;
        b = LINDY_R(0.5) - th2 / 24;
    } else {
        a = LINDY_SIN(th) / th;
        b = (1 - LINDY_COS(th)) / th2;
    }
    real_t k[9], k2[9];
    lindy_m3_skew(k, phi);
    lindy_m3_mul(k2, k, k);
    for (int i = 0; i < 9; i++) rot[i] = (i % 4 == 0 ? 1 : 0) + a * k[i] + b * k2[i];
}

void lindy_se3_advance(const lindy_real_t e[3], const lindy_real_t rot[9], const lindy_real_t twist[6],
                       const lindy_real_t *twist_d, lindy_real_t t, lindy_real_t e_out[3], lindy_real_t rot_out[9])
{
    real_t phi[3], d[9], r0[9];
    for (int j = 0; j < 3; j++) {
        e_out[j] = e[j] + t * twist[j] + (twist_d ? LINDY_R(0.5) * t * t * twist_d[j] : 0);
        phi[j] = t * twist[3 + j] + (twist_d ? LINDY_R(0.5) * t * t * twist_d[3 + j] : 0);
    }
    lindy_copy(r0, rot, 9);
    lindy_se3_rot_exp(phi, d);
    lindy_m3_mul(rot_out, d, r0);
}

/* M = R_a R_b^T, its trace, and w = vee(M - M^T) = 2 sin(angle) axis. */
static real_t relative(const lindy_real_t ra[9], const lindy_real_t rb[9], real_t m[9], real_t w[3])
{
    real_t tr = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            m[i * 3 + j] = 0;
            for (int k = 0; k < 3; k++) m[i * 3 + j] += ra[i * 3 + k] * rb[j * 3 + k];
        }
    tr = m[0] + m[4] + m[8];
    w[0] = m[7] - m[5];
    w[1] = m[2] - m[6];
    w[2] = m[3] - m[1];
    return tr;
}

lindy_real_t lindy_se3_rot_dist(const lindy_real_t ra[9], const lindy_real_t rb[9])
{
    /* trace = 1 + 2 cos(angle); the skew part gives sin(angle) without the acos's loss near 0 */
    real_t m[9], w[3];
    const real_t tr = relative(ra, rb, m, w);
    return LINDY_ATAN2(LINDY_R(0.5) * lindy_v3_norm(w), LINDY_R(0.5) * (tr - 1));
}

void lindy_se3_rot_log(const lindy_real_t ra[9], const lindy_real_t rb[9], lindy_real_t phi[3])
{
    real_t m[9], w[3];
    const real_t tr = relative(ra, rb, m, w);
    const real_t s = LINDY_R(0.5) * lindy_v3_norm(w), th = LINDY_ATAN2(s, LINDY_R(0.5) * (tr - 1));
    if (s > LINDY_R(1e-6) || th < LINDY_R(1.0)) {
        /* phi = th / (2 sin th) w; its series th/sin th = 1 + th^2/6 where both vanish */
        const real_t f = s > LINDY_R(1e-6) ? th / (2 * s) : LINDY_R(0.5) * (1 + th * th / 6);
        lindy_v3_scl(phi, w, f);
        return;
    }
    /* near pi the skew part vanishes: the axis is the largest column of M + I = 2 a a^T */
    int best = 0;
    real_t bn = -1;
    for (int c = 0; c < 3; c++) {
        const real_t col[3] = { m[c] + (c == 0), m[3 + c] + (c == 1), m[6 + c] + (c == 2) };
        const real_t n = lindy_v3_norm(col);
        if (n > bn) bn = n, best = c;
    }
    const real_t col[3] = { m[best] + (best == 0), m[3 + best] + (best == 1), m[6 + best] + (best == 2) };
    lindy_v3_scl(phi, col, th / bn);
    if (lindy_v3_dot(phi, w) < 0) lindy_v3_scl(phi, phi, -1);
}
