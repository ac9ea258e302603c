/* The calibration's data: rods at known poses and their measured edges (calib_set.h). */
#include "calib_set.h"

#include <math.h>
#include <string.h>

#include "calib_la.h"
#include "lindy_vec.h"
#include "vision/rod.h"

const char *lindy_calib_status_name(int status)
{
    switch (status) {
    case LINDY_CALIB_ERR_FEW_POSES: return "few-poses";
    case LINDY_CALIB_ERR_IDENTICAL: return "identical-poses";
    case LINDY_CALIB_ERR_COPLANAR: return "coplanar-points";
    case LINDY_CALIB_ERR_RANK: return "rank-deficient-set";
    case LINDY_CALIB_ERR_COLLINEAR: return "collinear-points";
    default: return lindy_status_name(status);
    }
}

int lindy_calib_pose_geometry(const lindy_model_t *m, const lindy_real_t pose[LINDY_NPOSE], lindy_calib_pose_t *out)
{
    if (m == NULL || pose == NULL || out == NULL) return LINDY_ERR_ARG;
    lindy_kin_t k;
    const int rc = lindy_kin_ikm(m, pose, &k);
    if (rc != LINDY_OK) return rc;
    memset(out, 0, sizeof *out);
    memcpy(out->pose, pose, sizeof out->pose);
    for (int leg = 0; leg < m->nleg; leg++)
        for (int rod = 0; rod < lindy_rod_count(m, leg); rod++) {
            lindy_real_t a[3], b[3];
            lindy_rod_points(m, &k, leg, rod, a, b);
            for (int side = 0; side < 2; side++) {
                lindy_calib_edge_t *e = &out->edge[out->nedge++];
                e->leg = leg;
                e->rod = rod;
                e->side = side;
                memcpy(e->x_o, k.ke[m->leg_ke[leg][1]].x, sizeof e->x_o);
                memcpy(e->a_o, a, sizeof e->a_o);
                memcpy(e->b_o, b, sizeof e->b_o);
                e->radius_m = m->p.leg[leg].rod_radius_m;
            }
        }
    return LINDY_OK;
}

int lindy_calib_edge_from_fit(lindy_calib_edge_t *e, const lindy_edge_side_t *side)
{
    _Static_assert(LINDY_CALIB_MAX_POINTS >= LINDY_EDGE_MAX_POINTS, "an edge holds every point edge_fit keeps");
    if (e == NULL || side == NULL || side->npoints < 0 || side->npoints > LINDY_EDGE_MAX_POINTS) return LINDY_ERR_ARG;
    e->found = side->found ? 1 : 0;
    e->npoints = side->found ? side->npoints : 0;
    memcpy(e->n, side->n, sizeof e->n);
    for (int i = 0; i < e->npoints; i++) {
        e->uv[i][0] = side->uv[i][0];
        e->uv[i][1] = side->uv[i][1];
        e->w[i] = side->weight[i];
    }
    return LINDY_OK;
}

int lindy_calib_points_per_edge(lindy_calib_points_t pts) { return pts == LINDY_CALIB_POINTS_AB ? 2 : 1; }

const lindy_real_t *lindy_calib_axis_point(const lindy_calib_edge_t *e, int k) { return k == 0 ? e->b_o : e->a_o; }

static int edge_valid(const lindy_calib_edge_t *e)
{
    const lindy_real_t *v[] = { e->x_o, e->a_o, e->b_o, e->n };
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!lindy_allfinite(v[i], 3)) return LINDY_ERR_NONFINITE;
    if (!isfinite(e->radius_m)) return LINDY_ERR_NONFINITE;
    if (e->npoints < 0 || e->npoints > LINDY_CALIB_MAX_POINTS || !(e->radius_m > LINDY_R(0.0))) return LINDY_ERR_ARG;
    if ((lindy_real_t)fabs(lindy_v3_dot(e->n, e->n) - LINDY_R(1.0)) > LINDY_R(1e-6)) return LINDY_ERR_ARG;
    for (int i = 0; i < e->npoints; i++)
        if (!isfinite(e->uv[i][0]) || !isfinite(e->uv[i][1]) || !isfinite(e->w[i])) return LINDY_ERR_NONFINITE;
    return LINDY_OK;
}

static int same_pose(const lindy_calib_pose_t *a, const lindy_calib_pose_t *b)
{
    for (int i = 0; i < LINDY_NPOSE; i++)
        if ((lindy_real_t)fabs(a->pose[i] - b->pose[i]) > LINDY_R(1e-9)) return 0;
    return 1;
}

/* sqrt of the smallest over the largest eigenvalue of the points' scatter:
 * 0 when they all lie in one plane, whatever its orientation. */
static lindy_real_t flatness(const lindy_calib_set_t *s, const int *idx, int n, int per_edge)
{
    lindy_real_t mean[3] = { 0 }, c[9] = { 0 };
    long cnt = 0;
    for (int ip = 0; ip < n; ip++)
        for (int j = 0, p = idx[ip]; j < s->pose[p].nedge; j++)
            for (int k = 0; k < per_edge && s->pose[p].edge[j].found; k++) {
                lindy_v3_add(mean, mean, lindy_calib_axis_point(&s->pose[p].edge[j], k));
                cnt++;
            }
    if (cnt < 4) return LINDY_R(0.0);
    lindy_v3_scl(mean, mean, LINDY_R(1.0) / (lindy_real_t)cnt);
    for (int ip = 0; ip < n; ip++)
        for (int j = 0, p = idx[ip]; j < s->pose[p].nedge; j++)
            for (int k = 0; k < per_edge && s->pose[p].edge[j].found; k++) {
                lindy_real_t d[3];
                lindy_v3_sub(d, lindy_calib_axis_point(&s->pose[p].edge[j], k), mean);
                for (int r = 0; r < 3; r++)
                    for (int q = 0; q < 3; q++) c[r * 3 + q] += d[r] * d[q];
            }
    lindy_real_t sv[3];
    lindy_calib_svd(c, 3, sv, NULL);
    return sv[0] > LINDY_R(0.0) ? (lindy_real_t)sqrt(sv[2] / sv[0]) : LINDY_R(0.0);
}

int lindy_calib_check_subset(const lindy_calib_set_t *s, const int *idx, int n, lindy_calib_points_t pts)
{
    if (s == NULL || idx == NULL || s->npose < 0 || s->npose > LINDY_CALIB_MAX_POSES || n < 0 || n > s->npose)
        return LINDY_ERR_ARG;
    if (pts != LINDY_CALIB_POINTS_B && pts != LINDY_CALIB_POINTS_AB) return LINDY_ERR_ARG;
    for (int ip = 0; ip < n; ip++) {
        if (idx[ip] < 0 || idx[ip] >= s->npose) return LINDY_ERR_ARG;
        const lindy_calib_pose_t *ps = &s->pose[idx[ip]];
        if (ps->nedge < 0 || ps->nedge > LINDY_CALIB_MAX_EDGES) return LINDY_ERR_ARG;
        if (!lindy_allfinite(ps->pose, LINDY_NPOSE)) return LINDY_ERR_NONFINITE;
        for (int j = 0; j < ps->nedge; j++) {
            if (!ps->edge[j].found) continue;
            const int rc = edge_valid(&ps->edge[j]);
            if (rc != LINDY_OK) return rc;
        }
    }
    if (n < LINDY_CALIB_MIN_POSES) return LINDY_CALIB_ERR_FEW_POSES;
    int distinct = 0;
    for (int ip = 0; ip < n; ip++) {
        int seen = 0;
        for (int iq = 0; iq < ip && !seen; iq++) seen = same_pose(&s->pose[idx[ip]], &s->pose[idx[iq]]);
        distinct += !seen;
    }
    if (distinct == 1) return LINDY_CALIB_ERR_IDENTICAL;
    if (distinct < LINDY_CALIB_MIN_POSES) return LINDY_CALIB_ERR_FEW_POSES;
    if (flatness(s, idx, n, lindy_calib_points_per_edge(pts)) < LINDY_R(1e-9)) return LINDY_CALIB_ERR_COPLANAR;
    return LINDY_OK;
}

int lindy_calib_check_set(const lindy_calib_set_t *s, lindy_calib_points_t pts)
{
    if (s == NULL || s->npose < 0 || s->npose > LINDY_CALIB_MAX_POSES) return LINDY_ERR_ARG;
    int idx[LINDY_CALIB_MAX_POSES];
    for (int p = 0; p < s->npose; p++) idx[p] = p;
    return lindy_calib_check_subset(s, idx, s->npose, pts);
}
