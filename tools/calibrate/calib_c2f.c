/* Coarse-to-fine calibration, thesis (4.9)-(4.11) (calib_c2f.h). */
#include "calib_c2f.h"

#include <math.h>
#include <string.h>

#include "calib_la.h"
#include "lindy_vec.h"

static void centroid(const lindy_real_t *p, int m, lindy_real_t c[3])
{
    lindy_v3_set(c, 0, 0, 0);
    for (int i = 0; i < m; i++) lindy_v3_add(c, c, p + 3 * i);
    lindy_v3_scl(c, c, LINDY_R(1.0) / (lindy_real_t)m);
}

int lindy_calib_c2f_offset(const lindy_real_t *est, const lindy_real_t *done, int m, lindy_calib_c2f_t *out)
{
    if (est == NULL || done == NULL || out == NULL || m > 1000000) return LINDY_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (m < 3) return LINDY_CALIB_ERR_FEW_POSES;
    if (!lindy_allfinite(est, 3 * m) || !lindy_allfinite(done, 3 * m)) return LINDY_ERR_NONFINITE;
    lindy_real_t ce[3], cd[3], h[9] = { 0 }, s[9] = { 0 };
    centroid(est, m, ce);
    centroid(done, m, cd);
    for (int i = 0; i < m; i++) {
        lindy_real_t a[3], b[3];
        lindy_v3_sub(a, est + 3 * i, ce);
        lindy_v3_sub(b, done + 3 * i, cd);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) {
                h[r * 3 + c] += b[r] * a[c]; /* sum P* P^T: tr(dR^T H) is what (4.10) maximises */
                s[r * 3 + c] += a[r] * a[c];
            }
    }
    lindy_real_t sv[3];
    lindy_calib_svd(s, 3, sv, NULL);
    if (!(sv[1] > LINDY_R(1e-18) * sv[0]) || !(sv[0] > LINDY_R(0.0))) return LINDY_CALIB_ERR_COLLINEAR;
    lindy_calib_nearest_rot(out->drot, h, NULL);
    lindy_real_t rc[3];
    lindy_m3_mulv(rc, out->drot, ce);
    lindy_v3_sub(out->dt_m, cd, rc);
    const lindy_real_t eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    out->angle_rad = lindy_calib_rot_angle(eye, out->drot);
    lindy_real_t sum = 0;
    for (int i = 0; i < m; i++) {
        lindy_real_t q[3], d[3];
        lindy_m3_mulv(q, out->drot, est + 3 * i);
        lindy_v3_add(q, q, out->dt_m);
        lindy_v3_sub(d, done + 3 * i, q);
        sum += lindy_v3_dot(d, d);
    }
    out->rms_m = (lindy_real_t)sqrt(sum / m);
    out->npoints = m;
    return LINDY_OK;
}

void lindy_calib_c2f_update(const lindy_camera_params_t *coarse, const lindy_calib_c2f_t *off, lindy_camera_params_t *fine)
{
    lindy_real_t rot[9], pos[3];
    lindy_mat_mul(rot, off->drot, coarse->rot, 3, 3, 3); /* R = dR R^ */
    lindy_m3_mulv(pos, off->drot, coarse->pos_m);        /* pos = dR pos^ + dt */
    lindy_v3_add(pos, pos, off->dt_m);
    if (fine != coarse) *fine = *coarse;
    memcpy(fine->rot, rot, sizeof rot);
    memcpy(fine->pos_m, pos, sizeof pos);
}
