/* Image edges of a cylindrical element and their differential kinematics (edge_kin.h). */
#include "edge_kin.h"

#include <math.h>

#include "lindy_vec.h"

int lindy_edge_normals(const lindy_real_t x[3], const lindy_real_t b[3], lindy_real_t r, lindy_real_t n[2][3])
{
    for (int i = 0; i < 3; i++)
        if (!isfinite(x[i]) || !isfinite(b[i])) return LINDY_ERR_NONFINITE;
    if (!isfinite(r)) return LINDY_ERR_NONFINITE;
    if (!(r > LINDY_R(0.0)) || (lindy_real_t)fabs(lindy_v3_dot(x, x) - LINDY_R(1.0)) > LINDY_R(1e-6)) return LINDY_ERR_ARG;
    /* n_x = B x x / |B x x| (1.84), |B x x| = d_x. */
    lindy_real_t nx[3], xn[3];
    lindy_v3_cross(nx, b, x);
    const lindy_real_t dx = (lindy_real_t)sqrt(lindy_v3_dot(nx, nx));
    if (!(dx > r)) return LINDY_ERR_SINGULAR;
    for (int i = 0; i < 3; i++) nx[i] /= dx;
    lindy_v3_cross(xn, x, nx);
    const lindy_real_t cphi = (lindy_real_t)sqrt(dx * dx - r * r) / dx, sphi = r / dx;
    for (int i = 0; i < 3; i++) {
        n[0][i] = -cphi * nx[i] - sphi * xn[i]; /* (1.97) */
        n[1][i] = cphi * nx[i] - sphi * xn[i];  /* (1.98) */
    }
    return LINDY_OK;
}

/* M_s of one side, column by column: n-dot = alpha x + beta (x x n) (3.3)
 * with alpha from (3.5) and beta from (3.7), for each unit pose velocity (3.9). */
static int side_map(const lindy_real_t x[3], const lindy_real_t b[3], const lindy_real_t n[3], const lindy_real_t *mx_c,
                    const lindy_real_t *lb_c, int nc, lindy_real_t *ms)
{
    lindy_real_t xn[3];
    lindy_v3_cross(xn, x, n);
    const lindy_real_t den = lindy_v3_dot(b, xn);
    if (!((lindy_real_t)fabs(den) > LINDY_REAL_EPS * (lindy_real_t)sqrt(lindy_v3_dot(b, b)))) return LINDY_ERR_SINGULAR;
    const lindy_real_t bx = lindy_v3_dot(b, x);
    for (int k = 0; k < nc; k++) {
        const lindy_real_t xd[3] = { mx_c[k], mx_c[nc + k], mx_c[2 * nc + k] };
        const lindy_real_t bd[3] = { lb_c[k], lb_c[nc + k], lb_c[2 * nc + k] };
        const lindy_real_t nxd = lindy_v3_dot(n, xd);
        const lindy_real_t alpha = -nxd;                              /* (3.5) */
        const lindy_real_t beta = (-lindy_v3_dot(n, bd) + bx * nxd) / den;   /* (3.7) */
        for (int i = 0; i < 3; i++) ms[i * nc + k] = alpha * x[i] + beta * xn[i];
    }
    return LINDY_OK;
}

int lindy_edge_kin(const lindy_camera_t *cam, const lindy_real_t x_o[3], const lindy_real_t b_o[3], lindy_real_t r,
                   const lindy_real_t mx[3 * LINDY_NPOSE], const lindy_real_t lb[3 * LINDY_NPOSE], lindy_edge_kin_t *out)
{
    return lindy_edge_kin_cols(cam, x_o, b_o, r, mx, lb, LINDY_NPOSE, out);
}

int lindy_edge_kin_cols(const lindy_camera_t *cam, const lindy_real_t x_o[3], const lindy_real_t b_o[3], lindy_real_t r,
                        const lindy_real_t *mx, const lindy_real_t *lb, int nc, lindy_edge_kin_t *out)
{
    if (cam == NULL || x_o == NULL || b_o == NULL || mx == NULL || lb == NULL || out == NULL) return LINDY_ERR_ARG;
    if (nc < 1 || nc > LINDY_NDOF_MAX) return LINDY_ERR_ARG;
    for (int i = 0; i < 3 * nc; i++)
        if (!isfinite(mx[i]) || !isfinite(lb[i])) return LINDY_ERR_NONFINITE;
    lindy_camera_dir_to_camera(cam, x_o, out->x);
    lindy_camera_to_camera(cam, b_o, out->b);
    const int rc = lindy_edge_normals(out->x, out->b, r, out->n);
    if (rc != LINDY_OK) return rc;
    lindy_real_t nx[3];
    lindy_v3_cross(nx, out->b, out->x);
    out->dist_m = (lindy_real_t)sqrt(lindy_v3_dot(nx, nx));
    /* The camera is fixed to the base: velocities turn with R^T like the vectors. */
    lindy_real_t mx_c[3 * LINDY_NDOF_MAX], lb_c[3 * LINDY_NDOF_MAX];
    for (int k = 0; k < nc; k++) {
        const lindy_real_t vx[3] = { mx[k], mx[nc + k], mx[2 * nc + k] };
        const lindy_real_t vb[3] = { lb[k], lb[nc + k], lb[2 * nc + k] };
        lindy_real_t cx[3], cb[3];
        lindy_camera_dir_to_camera(cam, vx, cx);
        lindy_camera_dir_to_camera(cam, vb, cb);
        for (int i = 0; i < 3; i++) {
            mx_c[i * nc + k] = cx[i];
            lb_c[i * nc + k] = cb[i];
        }
    }
    for (int s = 0; s < 2; s++) {
        const int rs = side_map(out->x, out->b, out->n[s], mx_c, lb_c, nc, out->mn[s]);
        if (rs != LINDY_OK) return rs;
    }
    return LINDY_OK;
}
