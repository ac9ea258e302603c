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

lindy_real_t lindy_se3_rot_dist(const lindy_real_t ra[9], const lindy_real_t rb[9])
{
    /* trace(R_a R_b^T) = 1 + 2 cos(angle); the cross terms give sin(angle) without the acos's loss near 0 */
    real_t tr = 0, w[3] = { 0, 0, 0 };
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) tr += ra[i * 3 + k] * rb[i * 3 + k];
    for (int k = 0; k < 3; k++) {
        w[0] += ra[2 * 3 + k] * rb[1 * 3 + k] - ra[1 * 3 + k] * rb[2 * 3 + k];
        w[1] += ra[0 * 3 + k] * rb[2 * 3 + k] - ra[2 * 3 + k] * rb[0 * 3 + k];
        w[2] += ra[1 * 3 + k] * rb[0 * 3 + k] - ra[0 * 3 + k] * rb[1 * 3 + k];
    }
    return LINDY_ATAN2(LINDY_R(0.5) * lindy_v3_norm(w), LINDY_R(0.5) * (tr - 1));
}
