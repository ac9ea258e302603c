/* Rows of the virtual visual servoing system for one ROI (vvs_rows.h). */
#include "vvs_rows.h"

#include <math.h>

#include "lindy_vec.h"

static int rows_of(const lindy_edge_result_t *fit)
{
    int m = 0;
    for (int s = 0; s < 2; s++) {
        if (!fit->side[s].found) continue;
        for (int i = 0; i < fit->side[s].npoints; i++) m += fit->side[s].weight[i] > LINDY_R(0.0);
    }
    return m;
}

int lindy_vvs_rows(const lindy_edge_result_t *fit, const lindy_real_t n[2][3], const lindy_edge_kin_t *ek,
                   lindy_real_t dt, int ncols, lindy_real_t *e, lindy_real_t *L, int max_rows, int *nrows)
{
    if (fit == NULL || n == NULL || ek == NULL || e == NULL || L == NULL || nrows == NULL) return LINDY_ERR_ARG;
    if (ncols != LINDY_NPOSE && ncols != 2 * LINDY_NPOSE) return LINDY_ERR_ARG;
    if (*nrows < 0 || *nrows + rows_of(fit) > max_rows) return LINDY_ERR_CAPACITY;
    int r = *nrows;
    for (int s = 0; s < 2; s++) {
        const lindy_edge_side_t *sd = &fit->side[s];
        if (!sd->found) continue;
        const lindy_real_t *ms = ek->mn[s];
        for (int i = 0; i < sd->npoints; i++) {
            if (!(sd->weight[i] > LINDY_R(0.0))) continue;
            const lindy_real_t sw = (lindy_real_t)sqrt(sd->weight[i]);
            const lindy_real_t p[3] = { sw * sd->xy[i][0], sw * sd->xy[i][1], sw };
            e[r] = p[0] * n[s][0] + p[1] * n[s][1] + p[2] * n[s][2]; /* (3.12) */
            lindy_real_t *row = L + (size_t)r * (size_t)ncols;
            for (int k = 0; k < LINDY_NPOSE; k++) {
                /* p*^T M_s: the row of C* M_n (3.13), (3.27). */
                const lindy_real_t v = p[0] * ms[k] + p[1] * ms[LINDY_NPOSE + k] + p[2] * ms[2 * LINDY_NPOSE + k];
                row[k] = v;
                if (ncols == 2 * LINDY_NPOSE) row[LINDY_NPOSE + k] = LINDY_R(0.5) * dt * v; /* (3.24) */
            }
            r++;
        }
    }
    *nrows = r;
    return LINDY_OK;
}

lindy_real_t lindy_vvs_max_col_norm(const lindy_real_t *a, int rows, int ncol)
{
    lindy_real_t best = 0;
    for (int j = 0; j < ncol; j++) {
        lindy_real_t s = 0;
        for (int i = 0; i < rows; i++) s += a[i * ncol + j] * a[i * ncol + j];
        if (s > best) best = s;
    }
    return LINDY_SQRT(best);
}
