/* One virtual-visual-servoing step of a freely turning platform (vvs_se3.h). */
#include "vvs_se3.h"

#include "kin/pose_se3.h"
#include "la/qr_stream.h"
#include "lindy_vec.h"
#include "vision/edge_kin.h"
#include "vision/vvs_rows.h"

#if LINDY_WITH_FREE_ROTATION

_Static_assert(LINDY_VVS_SE3_MAX_ROWS <= LINDY_LA_MAX_ROWS, "VVS on SE(3) exceeds LINDY_LA_MAX_ROWS");

/* The 3 x 3 triangle U of a side's weighted contour points, U^T U = sum w p p^T (3.15)-(3.16). */
static int side_triangle(const lindy_edge_side_t *sd, real_t u[9])
{
    lindy_qrs_t q;
    if (lindy_qrs_reset(&q, 3) != LINDY_OK) return 0;
    int used = 0;
    for (int i = 0; i < sd->npoints; i++) {
        if (!(sd->weight[i] > 0)) continue;
        const real_t p[3] = { sd->xy[i][0], sd->xy[i][1], 1 };
        lindy_qrs_add(&q, p, 0, LINDY_SQRT(sd->weight[i]));
        used++;
    }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) u[r * 3 + c] = c >= r ? q.r[r][c] : 0;
    return used;
}

int lindy_vvs_se3_step(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_result_t *fits,
                       const lindy_vvs_se3_opts_t *o, lindy_kin_t *k, lindy_vvs_se3_work_t *w, lindy_real_t e[3],
                       lindy_real_t rot[9], lindy_vvs_se3_info_t *info)
{
    if (m == NULL || cam == NULL || fits == NULL || o == NULL || k == NULL || w == NULL || e == NULL || rot == NULL)
        return LINDY_ERR_ARG;
    if (!LINDY_FREE_ROT(m) || !(o->gain > 0 && o->gain <= 1) || !(o->damping >= 0)) return LINDY_ERR_ARG;
    static const real_t zero[LINDY_NPOSE6] = { 0, 0, 0, 0, 0, 0 };
    int rc = lindy_kin_ikm_se3(m, e, rot, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(m, zero, k);
    if (rc != LINDY_OK) return rc;
    int rows = 0;
    real_t ss = 0;
    for (int i = 0; i < m->nleg; i++) {
        const lindy_ke_desc_t *pd = &m->ke[m->leg_ke[i][1]];
        lindy_edge_kin_t ek;
        rc = lindy_edge_kin_cols(cam, k->ke[m->leg_ke[i][1]].x, k->b[i], m->p.leg[i].rod_radius_m,
                                 k->comp[pd->comp_x].m6, k->lb6[i], LINDY_NPOSE6, &ek);
        if (rc != LINDY_OK) return rc;
        for (int s = 0; s < 2; s++) {
            const lindy_edge_side_t *sd = &fits[i].side[s];
            real_t u[9];
            if (!sd->found || side_triangle(sd, u) == 0) continue;
            /* rows U M_s and errors U n_s: the side's (3.12)-(3.13) with the same least squares */
            for (int r = 0; r < 3; r++, rows++) {
                real_t *row = w->a + rows * LINDY_NPOSE6;
                for (int c = 0; c < LINDY_NPOSE6; c++) {
                    row[c] = 0;
                    for (int j = 0; j < 3; j++) row[c] += u[r * 3 + j] * ek.mn[s][j * LINDY_NPOSE6 + c];
                }
                const real_t err = lindy_v3_dot(u + r * 3, ek.n[s]);
                w->b[rows] = -err;
                ss += err * err;
            }
        }
    }
    if (rows < LINDY_NPOSE6) return LINDY_ERR_RANK;
    real_t z[LINDY_NPOSE6];
    const real_t mu = o->damping * lindy_vvs_max_col_norm(w->a, rows, LINDY_NPOSE6);
    rc = lindy_la_dls(z, w->a, w->b, rows, LINDY_NPOSE6, mu, &w->la, NULL);
    if (rc != LINDY_OK) return rc;
    for (int j = 0; j < LINDY_NPOSE6; j++) z[j] *= o->gain;
    lindy_se3_advance(e, rot, z, NULL, 1, e, rot);
    if (info) {
        info->nrows = rows;
        info->resid = LINDY_SQRT(ss / (real_t)rows);
        info->step_m = lindy_v3_norm(z);
        info->step_rad = lindy_v3_norm(z + 3);
    }
    return LINDY_OK;
}

#endif /* LINDY_WITH_FREE_ROTATION */
