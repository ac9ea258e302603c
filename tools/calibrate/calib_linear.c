/* The linear calibration from the leg edges, thesis (4.1)-(4.8) (calib_linear.h). */
#include "calib_linear.h"

#include <math.h>
#include <string.h>

#include "calib_la.h"
#include "lindy_vec.h"

void lindy_calib_linear_defaults(lindy_calib_linear_opts_t *o)
{
    o->points = LINDY_CALIB_POINTS_B;
    o->rcond = LINDY_R(1e-9);
}

/* A_ij = n^T [B^T 0 0 e_1; 0 B^T 0 e_2; 0 0 B^T e_3] (4.4). */
void lindy_calib_linear_row(const lindy_calib_edge_t *e, const lindy_real_t p[3], lindy_real_t a[LINDY_CALIB_NX],
                            lindy_real_t *b)
{
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < 3; i++) a[3 * k + i] = e->n[k] * p[i];
        a[9 + k] = e->n[k];
    }
    *b = -e->radius_m;
}

void lindy_calib_linear_fold_pose(const lindy_calib_pose_t *p, lindy_calib_points_t pts, lindy_calib_qr_t *q)
{
    const int per = lindy_calib_points_per_edge(pts);
    for (int j = 0; j < p->nedge; j++)
        for (int k = 0; k < per && p->edge[j].found; k++) {
            lindy_real_t a[LINDY_CALIB_NX], b;
            lindy_calib_linear_row(&p->edge[j], lindy_calib_axis_point(&p->edge[j], k), a, &b);
            lindy_calib_qr_add(q, a, b, LINDY_R(1.0));
        }
}

/* ^ct_o with the rotation fixed: n^T t = -r - n^T ^cR_o B, three unknowns. */
static int solve_translation(const lindy_calib_set_t *s, int per, const lindy_real_t cro[9], lindy_real_t t[3])
{
    lindy_calib_qr_t q;
    (void)lindy_calib_qr_reset(&q, 3);
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            for (int k = 0; k < per && e->found; k++) {
                lindy_real_t rb[3];
                lindy_m3_mulv(rb, cro, lindy_calib_axis_point(e, k));
                lindy_calib_qr_add(&q, e->n, -e->radius_m - lindy_v3_dot(e->n, rb), LINDY_R(1.0));
            }
        }
    return lindy_calib_qr_solve(&q, LINDY_R(1e-12), t);
}

int lindy_calib_linear(const lindy_calib_set_t *s, const lindy_calib_linear_opts_t *o, lindy_calib_linear_t *out)
{
    if (s == NULL || o == NULL || out == NULL || !(o->rcond >= LINDY_R(0.0) && o->rcond < LINDY_R(1.0)))
        return LINDY_ERR_ARG;
    memset(out, 0, sizeof *out);
    const int rc = lindy_calib_check_set(s, o->points);
    if (rc != LINDY_OK) return rc;
    const int per = lindy_calib_points_per_edge(o->points);

    lindy_calib_qr_t q;
    (void)lindy_calib_qr_reset(&q, LINDY_CALIB_NX);
    for (int p = 0; p < s->npose; p++) lindy_calib_linear_fold_pose(&s->pose[p], o->points, &q);
    out->nrows = q.rows;
    if (q.rows < LINDY_CALIB_NX) return LINDY_CALIB_ERR_RANK;
    /* A = Q R: A's singular values are R's. */
    lindy_real_t r[LINDY_CALIB_NX * LINDY_CALIB_NX];
    lindy_calib_qr_rmat(&q, r);
    lindy_calib_svd(r, LINDY_CALIB_NX, out->sv, NULL);
    out->cond = lindy_calib_cond(out->sv, LINDY_CALIB_NX);
    if (!(out->sv[LINDY_CALIB_NX - 1] >= o->rcond * out->sv[0])) return LINDY_CALIB_ERR_RANK;
    if (lindy_calib_qr_solve(&q, LINDY_R(0.0), out->x) != LINDY_OK) return LINDY_CALIB_ERR_RANK;
    out->rmse_x_m = (lindy_real_t)sqrt(q.resid2 / q.rows);

    /* (4.7)-(4.8): ^cR_o = U V^T, the rotation nearest the linear 3 x 3. */
    lindy_real_t cro[9], t[3];
    lindy_calib_nearest_rot(cro, out->x, out->rot_sv);
    if (solve_translation(s, per, cro, t) != LINDY_OK) return LINDY_CALIB_ERR_RANK;
    /* R = ^cR_o^T, pos = -R ^ct_o */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) out->rot[i * 3 + j] = cro[j * 3 + i];
    lindy_m3_mulv(out->pos_m, out->rot, t);
    lindy_v3_scl(out->pos_m, out->pos_m, LINDY_R(-1.0));
    out->rmse_m = lindy_calib_constraint_rmse(s, o->points, out->rot, out->pos_m);
    return LINDY_OK;
}

lindy_real_t lindy_calib_constraint_rmse(const lindy_calib_set_t *s, lindy_calib_points_t pts, const lindy_real_t rot[9],
                                         const lindy_real_t pos_m[3])
{
    const int per = lindy_calib_points_per_edge(pts);
    lindy_real_t sum = 0;
    long cnt = 0;
    for (int p = 0; p < s->npose; p++)
        for (int j = 0; j < s->pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &s->pose[p].edge[j];
            for (int k = 0; k < per && e->found; k++) {
                lindy_real_t d[3], c[3];
                lindy_v3_sub(d, lindy_calib_axis_point(e, k), pos_m);
                lindy_m3_tmulv(c, rot, d);
                const lindy_real_t res = lindy_v3_dot(e->n, c) + e->radius_m;
                sum += res * res;
                cnt++;
            }
        }
    return cnt ? (lindy_real_t)sqrt(sum / (lindy_real_t)cnt) : LINDY_R(0.0);
}
