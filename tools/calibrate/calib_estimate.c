/* lindy-calibrate's estimate from a set of poses (calib_estimate.h). */
#include "calib_estimate.h"

#include <math.h>
#include <string.h>

#include "lindy_vec.h"
#include "vision/edge_kin.h"

static lindy_calib_work_t g_work;     /* the refinement's scratch */
static lindy_calib_refine_t g_ref2;   /* the second start's refinement */


double lindy_calib_rot_err_deg(const lindy_real_t a[9], const lindy_real_t b[9]) { return (double)lindy_calib_rot_angle(a, b) / LINDY_CALIB_RAD_PER_DEG; }
double lindy_calib_pos_err_m(const lindy_real_t a[3], const lindy_real_t b[3])
{
    lindy_real_t d[3];
    lindy_v3_sub(d, a, b);
    return (double)lindy_v3_norm(d);
}

/* The largest of |fx - fx*|, |fy - fy*|, and the principal point's distance to the truth's, px. */
double lindy_calib_focal_err_px(const lindy_camera_params_t *a, const lindy_camera_params_t *b)
{
    return fmax(fabs((double)(a->fx - b->fx)), fabs((double)(a->fy - b->fy)));
}
double lindy_calib_center_err_px(const lindy_camera_params_t *a, const lindy_camera_params_t *b)
{
    return hypot((double)(a->cx - b->cx), (double)(a->cy - b->cy));
}

/* [calibration] intrinsics as written. */
const char *lindy_calib_intr_name(unsigned bits)
{
    static const char *names[8] = { "none", "focal", "center", "focal,center", "k1", "focal,k1", "center,k1", "all" };
    return names[bits & 7u];
}

/* The linear solution, then the refinement from it and from `prior`; the one of lower rms is kept. */
static void estimate_from(const lindy_calib_set_t *s, const lindy_camera_params_t *prior, unsigned free_intr, lindy_calib_refine_t *buf,
                     lindy_calib_est_t *e)
{
    lindy_calib_linear_opts_t lo;
    lindy_calib_linear_defaults(&lo);
    e->rc_lin = lindy_calib_linear(s, &lo, &e->lin);
    lindy_calib_refine_opts_t ro;
    lindy_calib_refine_defaults(&ro);
    ro.free_intr = free_intr;
    e->ref = buf;
    e->rc_ref = lindy_calib_refine(s, prior, &ro, &g_work, buf);
    e->start = "prior";
    if (e->rc_lin == LINDY_OK) {
        lindy_camera_params_t ls = *prior;
        memcpy(ls.rot, e->lin.rot, sizeof ls.rot);
        memcpy(ls.pos_m, e->lin.pos_m, sizeof ls.pos_m);
        const int rc = lindy_calib_refine(s, &ls, &ro, &g_work, &g_ref2);
        if ((rc == LINDY_OK || rc == LINDY_ERR_NOT_CONVERGED) &&
            (!(e->rc_ref == LINDY_OK || e->rc_ref == LINDY_ERR_NOT_CONVERGED) || g_ref2.rms < buf->rms)) {
            *buf = g_ref2;
            e->rc_ref = rc;
            e->start = "linear";
        }
    }
    if (e->rc_ref == LINDY_OK || e->rc_ref == LINDY_ERR_NOT_CONVERGED) e->cam = buf->cam;
    e->free_intr = free_intr;
    e->intr_z = NAN;
}

int lindy_calib_est_ok(const lindy_calib_est_t *e) { return e->rc_ref == LINDY_OK || e->rc_ref == LINDY_ERR_NOT_CONVERGED; }

/* Largest distance of the refined intrinsics from the believed ones in their standard deviations. */
static double intr_z(const lindy_calib_refine_t *r, const lindy_camera_params_t *believed)
{
    const struct { int idx; lindy_real_t est, was; } v[] = {
        { LINDY_CALIB_P_FX, r->cam.fx, believed->fx }, { LINDY_CALIB_P_FY, r->cam.fy, believed->fy },
        { LINDY_CALIB_P_CX, r->cam.cx, believed->cx }, { LINDY_CALIB_P_CY, r->cam.cy, believed->cy },
        { LINDY_CALIB_P_K1, r->cam.k1, believed->k1 },
    };
    double z = 0;
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (r->sigma[v[i].idx] > 0) z = fmax(z, fabs((double)(v[i].est - v[i].was)) / (double)r->sigma[v[i].idx]);
    return z;
}

/* estimate() with the scenario's [calibration] intrinsics; auto: all refined, then the extrinsics alone when no
 * intrinsic moved INTR_AUTO_SIGMAS from the believed camera. */
void lindy_calib_estimate(const lindy_calib_set_t *s, const lindy_camera_params_t *prior, const lindy_camera_params_t *believed,
                          unsigned free_intr, int intr_auto, lindy_calib_refine_t *buf, lindy_calib_est_t *e)
{
    estimate_from(s, prior, free_intr, buf, e);
    if (!intr_auto || !lindy_calib_est_ok(e)) return;
    const double z = intr_z(buf, believed);
    if (z < LINDY_CALIB_AUTO_SIGMAS) {
        lindy_camera_params_t ext = *prior; /* the believed intrinsics, the prior's mounting */
        ext.fx = believed->fx, ext.fy = believed->fy, ext.cx = believed->cx, ext.cy = believed->cy, ext.k1 = believed->k1;
        estimate_from(s, &ext, 0, buf, e);
    }
    e->intr_z = z;
}

/* The image residuals of one hold's edges for the robot at pose x seen through cam: per contour point, its pixel
 * distance (fx times the normalized one) to the contour the rods at x would give. The points' undistorted
 * coordinates are xy (precomputed). Returns the residuals written. */
#define HOLD_RESID_MAX (2 * LINDY_CALIB_MAX_EDGES * LINDY_CALIB_MAX_POINTS)
static int hold_residuals(const lindy_model_t *m, const lindy_calib_set_t *s, const lindy_calib_hold_t *h, const lindy_camera_t *cam,
                          const lindy_real_t x[LINDY_NPOSE], const lindy_real_t (*xy)[2], double *res)
{
    lindy_calib_pose_t geo;
    if (lindy_calib_pose_geometry(m, x, &geo) != LINDY_OK) return -1;
    int n = 0;
    for (int k = 0; k < 2; k++) {
        if (h->entry[k] < 0) continue;
        const lindy_calib_pose_t *ps = &s->pose[h->entry[k]];
        for (int j = 0; j < ps->nedge; j++) {
            const lindy_calib_edge_t *e = &ps->edge[j];
            if (!e->found) continue;
            lindy_real_t xc[3], bc[3], nn[2][3];
            lindy_camera_dir_to_camera(cam, geo.edge[j].x_o, xc);
            lindy_camera_to_camera(cam, geo.edge[j].b_o, bc);
            if (lindy_edge_normals(xc, bc, geo.edge[j].radius_m, nn) != LINDY_OK) return -1;
            const lindy_real_t *q = nn[e->side];
            const double sc = cam->p.fx / hypot(q[0], q[1]);
            for (int i = 0; i < e->npoints; i++, n++)
                res[n] = e->w[i] > 0 ? sqrt(e->w[i]) * sc * (q[0] * xy[n][0] + q[1] * xy[n][1] + q[2]) : 0.0;
        }
    }
    return n;
}

/* The position E that best explains one hold's edges through cam, Gauss-Newton from x0 (the robot's position as
 * a vision-only observer believing in cam would estimate it). theta stays the encoders': with it free, the fit
 * through a camera 1 deg off turned the nacelle by 0.42-0.75 rad to absorb the camera's error, which (4.9)'s
 * rigid offset cannot describe. 0, or -1 when it fails. */
#define NFIT 3
static int vision_pose(const lindy_model_t *m, const lindy_calib_set_t *s, const lindy_calib_hold_t *h, const lindy_camera_t *cam,
                       const lindy_real_t x0[LINDY_NPOSE], lindy_real_t x[LINDY_NPOSE])
{
    static lindy_real_t xy[HOLD_RESID_MAX][2];
    static double r0[HOLD_RESID_MAX], r1[HOLD_RESID_MAX], jac[LINDY_NPOSE][HOLD_RESID_MAX];
    int n = 0;
    for (int k = 0; k < 2; k++) {
        if (h->entry[k] < 0) continue;
        const lindy_calib_pose_t *ps = &s->pose[h->entry[k]];
        for (int j = 0; j < ps->nedge; j++)
            for (int i = 0; ps->edge[j].found && i < ps->edge[j].npoints; i++, n++)
                lindy_camera_pixel_to_norm(cam, ps->edge[j].uv[i][0], ps->edge[j].uv[i][1], xy[n]);
    }
    if (n < 8) return -1;
    memcpy(x, x0, sizeof(lindy_real_t) * LINDY_NPOSE);
    for (int it = 0; it < 20; it++) {
        if (hold_residuals(m, s, h, cam, x, (const lindy_real_t(*)[2])xy, r0) != n) return -1;
        for (int c = 0; c < NFIT; c++) {
            lindy_real_t xp[LINDY_NPOSE];
            memcpy(xp, x, sizeof xp);
            xp[c] += (lindy_real_t)1e-6;
            if (hold_residuals(m, s, h, cam, xp, (const lindy_real_t(*)[2])xy, r1) != n) return -1;
            for (int i = 0; i < n; i++) jac[c][i] = (r1[i] - r0[i]) / 1e-6;
        }
        lindy_real_t hm[NFIT * NFIT] = { 0 }, g[NFIT] = { 0 }, dx[NFIT];
        for (int a = 0; a < NFIT; a++) {
            for (int i = 0; i < n; i++) g[a] -= (lindy_real_t)(jac[a][i] * r0[i]);
            for (int b = 0; b < NFIT; b++)
                for (int i = 0; i < n; i++) hm[a * NFIT + b] += (lindy_real_t)(jac[a][i] * jac[b][i]);
        }
        if (lindy_calib_chol_solve(hm, g, NFIT, dx) != LINDY_OK) return -1;
        double step = 0;
        for (int c = 0; c < NFIT; c++) {
            x[c] += dx[c];
            step = fmax(step, fabs((double)dx[c]));
        }
        if (step < 1e-10) break;
    }
    return 0;
}

/* The coarse-to-fine correction (4.9)-(4.11) of the believed camera: per hold, the pose the edges give through
 * the believed camera (what a vision-only observer believing in it would estimate) against the encoders' forward
 * kinematics (the performed pose), the offset between the two point sets (4.10), the camera corrected (4.11). */
int lindy_calib_coarse_to_fine(const lindy_model_t *m, const lindy_calib_set_t *s, const lindy_calib_collect_t *col,
                               const lindy_camera_params_t *believed, lindy_calib_c2f_t *off, lindy_camera_params_t *fine)
{
    double est[3 * LINDY_CALIB_PLAN_MAX_POSES], done[3 * LINDY_CALIB_PLAN_MAX_POSES];
    lindy_camera_t cam;
    if (lindy_camera_init(&cam, believed) != LINDY_OK) return LINDY_ERR_ARG;
    int n = 0;
    for (int i = 0; i < col->nplanned; i++) {
        const lindy_calib_hold_t *h = &col->hold[i];
        lindy_real_t x[LINDY_NPOSE];
        if (!h->reached || vision_pose(m, s, h, &cam, h->pose, x)) continue;
        for (int c = 0; c < 3; c++) {
            est[3 * n + c] = x[c];
            done[3 * n + c] = h->pose[c];
        }
        n++;
    }
    const int rc = lindy_calib_c2f_offset(est, done, n, off);
    if (rc == LINDY_OK) lindy_calib_c2f_update(believed, off, fine);
    return rc;
}

