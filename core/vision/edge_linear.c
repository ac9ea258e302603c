/* The linear edge observer of Lemma 2 (edge_linear.h). */
#include "vision/edge_linear.h"

#include <string.h>

#include "lindy_vec.h"

#define NR (2 * LINDY_EDGE_LINEAR_MAX) /* rows: two edges per pair */
#define GN_STEPS 2

/* The leg-end geometry of one rod: B_ij = E + cos(theta) a + sin(theta) b + d (edge_linear.h). */
typedef struct {
    real_t a[3], b[3], d[3];
} rod_geom_t;

static int geom(const lindy_model_t *m, int leg, int rod, rod_geom_t *g)
{
    if (leg < 0 || leg >= m->p.nleg || (rod != 0 && rod != 1)) return LINDY_ERR_ARG;
    const lindy_leg_params_t *l = &m->p.leg[leg];
    real_t ye0[3];
    lindy_v3_cross(ye0, m->p.ze, m->p.xe0);
    for (int c = 0; c < 3; c++) {
        g->a[c] = l->attach_rot_m[0] * m->p.xe0[c] + l->attach_rot_m[1] * ye0[c];
        g->b[c] = l->attach_rot_m[0] * ye0[c] - l->attach_rot_m[1] * m->p.xe0[c];
        /* the parallelogram's rods either side of B along z_pi (rod.h) */
        g->d[c] = l->attach_fix_m[c] + (rod ? LINDY_R(0.5) : LINDY_R(-0.5)) * l->rod_spacing_m * l->axis[c];
    }
    return LINDY_OK;
}

/* m = R n: the camera-frame normal in base axes, so that n^T p_c = m^T (p_o - o). */
static void base_normal(const lindy_camera_t *cam, const real_t n[3], real_t mo[3])
{
    const real_t *R = cam->p.rot;
    for (int k = 0; k < 3; k++) mo[k] = R[k * 3 + 0] * n[0] + R[k * 3 + 1] * n[1] + R[k * 3 + 2] * n[2];
}

/* The rows of a solve: one per edge, two per pair. */
typedef struct {
    int n;                          /* rows */
    real_t mo[NR][3];               /* the edge's normal in base axes */
    rod_geom_t g[NR];               /* its rod's leg-end geometry */
    real_t r[NR];                   /* its rod's radius */
    const lindy_edge_pair_t *src[NR];
    int side[NR];
} rows_t;

/* Checks the pairs and fills the base-frame normals and the geometry of each row. */
static int rows_of(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_pair_t *e, int n, rows_t *rw)
{
    real_t(*mo)[3] = rw->mo;
    rod_geom_t *g = rw->g;
    real_t *r = rw->r;
    const lindy_edge_pair_t **src = rw->src;
    int *side = rw->side;
    if (n < 1 || n > LINDY_EDGE_LINEAR_MAX) return LINDY_ERR_ARG;
    unsigned legs = 0;
    for (int i = 0; i < n; i++) {
        rod_geom_t gi;
        if (geom(m, e[i].leg, e[i].rod, &gi) != LINDY_OK) return LINDY_ERR_ARG;
        if (!lindy_allfinite(&e[i].n[0][0], 6)) return LINDY_ERR_NONFINITE;
        legs |= 1u << e[i].leg;
        for (int s = 0; s < 2; s++) {
            const int k = 2 * i + s;
            base_normal(cam, e[i].n[s], mo[k]);
            g[k] = gi;
            r[k] = m->p.leg[e[i].leg].rod_radius_m;
            src[k] = &e[i];
            side[k] = s;
        }
    }
    rw->n = 2 * n;
    int nlegs = 0;
    for (unsigned b = legs; b; b &= b - 1) nlegs++;
    return nlegs >= 3 ? LINDY_OK : LINDY_ERR_RANK;
}

static void set_info(lindy_edge_linear_info_t *info, int rows, const lindy_la_info_t *li, const real_t *res)
{
    if (!info) return;
    info->rows = rows;
    info->cond = li->rdiag_min > 0 ? li->rdiag_max / li->rdiag_min : (real_t)1e300;
    real_t s = 0;
    for (int k = 0; k < rows; k++) s += res[k] * res[k];
    info->resid_m = LINDY_SQRT(s / (real_t)rows);
}

/* The rows' residuals m^T (B_ij - o) + r at pose [E, theta]: zero on exact edges (3.92). */
static void residuals(const lindy_camera_t *cam, const rows_t *rw, const real_t x[LINDY_NPOSE], real_t res[NR])
{
    const real_t c = LINDY_COS(x[3]), s = LINDY_SIN(x[3]);
    for (int k = 0; k < rw->n; k++) {
        const rod_geom_t *g = &rw->g[k];
        real_t bo[3];
        for (int j = 0; j < 3; j++) bo[j] = x[j] + c * g->a[j] + s * g->b[j] + g->d[j] - cam->p.pos_m[j];
        res[k] = lindy_v3_dot(rw->mo[k], bo) + rw->r[k];
    }
}

int lindy_edge_linear_pose(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_pair_t *e, int n,
                           lindy_la_work_t *w, lindy_real_t x[LINDY_NPOSE], lindy_edge_linear_info_t *info)
{
    if (!m || !cam || !e || !w || !x) return LINDY_ERR_ARG;
    rows_t rw;
    real_t res[NR];
    int rc = rows_of(m, cam, e, n, &rw);
    if (rc != LINDY_OK) return rc;
    const int rows = rw.n;
    const real_t(*mo)[3] = rw.mo;
    const rod_geom_t *g = rw.g;
    /* (3.97): [m^T, m^T a, m^T b] u = -r - m^T (d - o), u = [E, cos, sin] */
    real_t A[NR * 5], b[NR], u[5];
    for (int k = 0; k < rows; k++) {
        for (int j = 0; j < 3; j++) A[k * 5 + j] = mo[k][j];
        A[k * 5 + 3] = lindy_v3_dot(mo[k], g[k].a);
        A[k * 5 + 4] = lindy_v3_dot(mo[k], g[k].b);
        real_t dmo[3];
        lindy_v3_sub(dmo, g[k].d, cam->p.pos_m);
        b[k] = -rw.r[k] - lindy_v3_dot(mo[k], dmo);
    }
    lindy_la_info_t li;
    rc = lindy_la_lstsq(u, A, b, rows, 5, 0, w, &li); /* (3.98) */
    if (rc != LINDY_OK) return rc;
    lindy_real_t xs[LINDY_NPOSE] = { u[0], u[1], u[2], LINDY_ATAN2(u[4], u[3]) };
    const lindy_la_info_t li_lin = li;
    /* on the unit circle: Gauss-Newton on [E, theta], the rows linearised about the estimate */
    for (int it = 0; it < GN_STEPS; it++) {
        const real_t c = LINDY_COS(xs[3]), s = LINDY_SIN(xs[3]);
        real_t J[NR * 4], dx[4];
        residuals(cam, &rw, xs, res);
        for (int k = 0; k < rows; k++) {
            for (int j = 0; j < 3; j++) J[k * 4 + j] = mo[k][j];
            J[k * 4 + 3] = -s * A[k * 5 + 3] + c * A[k * 5 + 4];
            res[k] = -res[k];
        }
        rc = lindy_la_lstsq(dx, J, res, rows, 4, 0, w, &li);
        if (rc != LINDY_OK) return rc;
        for (int j = 0; j < 4; j++) xs[j] += dx[j];
    }
    if (!lindy_allfinite(xs, LINDY_NPOSE)) return LINDY_ERR_NONFINITE;
    residuals(cam, &rw, xs, res);
    set_info(info, rows, &li_lin, res);
    memcpy(x, xs, sizeof xs);
    return LINDY_OK;
}

int lindy_edge_linear_rate(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_edge_pair_t *e, int n,
                           const lindy_real_t x[LINDY_NPOSE], lindy_la_work_t *w, lindy_real_t xd[LINDY_NPOSE],
                           lindy_edge_linear_info_t *info)
{
    if (!m || !cam || !e || !w || !x || !xd) return LINDY_ERR_ARG;
    rows_t rw;
    real_t res[NR];
    int rc = rows_of(m, cam, e, n, &rw);
    if (rc != LINDY_OK) return rc;
    const real_t(*mo)[3] = rw.mo;
    const rod_geom_t *g = rw.g;
    for (int i = 0; i < n; i++)
        if (!lindy_allfinite(&e[i].nd[0][0], 6)) return LINDY_ERR_NONFINITE;
    const int rows = rw.n;
    const real_t c = LINDY_COS(x[3]), s = LINDY_SIN(x[3]);
    /* (3.99): m^T (E-dot + theta-dot dB/dtheta) = -n-dot^T B_c */
    real_t A[NR * 4], b[NR], v[4];
    for (int k = 0; k < rows; k++) {
        real_t bo[3], bc[3], dbt[3];
        for (int j = 0; j < 3; j++) {
            bo[j] = x[j] + c * g[k].a[j] + s * g[k].b[j] + g[k].d[j];
            dbt[j] = -s * g[k].a[j] + c * g[k].b[j];
        }
        lindy_camera_to_camera(cam, bo, bc);
        for (int j = 0; j < 3; j++) A[k * 4 + j] = mo[k][j];
        A[k * 4 + 3] = lindy_v3_dot(mo[k], dbt);
        b[k] = -lindy_v3_dot(rw.src[k]->nd[rw.side[k]], bc);
    }
    lindy_la_info_t li;
    rc = lindy_la_lstsq(v, A, b, rows, 4, 0, w, &li);
    if (rc != LINDY_OK) return rc;
    if (!lindy_allfinite(v, 4)) return LINDY_ERR_NONFINITE;
    for (int k = 0; k < rows; k++) {
        real_t t = -b[k];
        for (int j = 0; j < 4; j++) t += A[k * 4 + j] * v[j];
        res[k] = t;
    }
    set_info(info, rows, &li, res);
    memcpy(xd, v, sizeof v);
    return LINDY_OK;
}
