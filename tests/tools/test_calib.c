/* tools/calibrate: the camera-robot calibration estimator (thesis 4.1.3) on
 * synthetic images of the Quattro's rods.
 *
 * Poses are drawn in the Quattro's workspace box, the rods placed by
 * core/kin, their contours (the lines of the cylinder touched by the
 * interpretation planes 1.97-1.98) sampled and projected through the TRUE
 * camera (the parameter set's, with its distortion), optionally jittered
 * perpendicular to the contour (the thesis's image noise, 3.2.3.3, as the
 * plant's camera renders it), and the measured normal fitted to the points
 * undistorted by the believed camera, as edge_fit.h does. The estimator
 * starts from a perturbed camera and must find the true one.
 */
#define _GNU_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "lindy_vec.h"
#include "robot/model.h"
#include "vision/camera.h"
#include "vision/edge_kin.h"
#include "camera/camera_model.h"
#include "camera/render.h"
#include "vision/edge_fit.h"
#include "../../tools/calibrate/calib_c2f.h"
#include "../../tools/calibrate/calib_la.h"
#include "../../tools/calibrate/calib_linear.h"
#include "../../tools/calibrate/calib_refine.h"
#include "../../tools/calibrate/calib_select.h"

#define DEG (M_PI / 180.0)
#define NPTS 16 /* contour points sampled per edge */

static lindy_model_t g_m;
static lindy_calib_set_t g_set, g_set2;
static lindy_calib_work_t g_work;

static uint64_t g_rng = 0x2545F4914F6CDD1DULL;
static void seed(uint64_t s) { g_rng = s ? s : 1; }
static double uniform(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (double)(g_rng >> 11) / 9007199254740992.0;
}
static double sym(void) { return 2.0 * uniform() - 1.0; }

static void unit_random(double v[3])
{
    double n;
    do {
        v[0] = sym();
        v[1] = sym();
        v[2] = sym();
        n = lindy_v3_norm(v);
    } while (n < 0.1 || n > 1.0);
    lindy_v3_scl(v, v, 1.0 / n);
}

static const lindy_camera_params_t *truth(void) { return &lindy_params_quattro.camera; }

/* True camera turned by rot_deg about a random axis of its own frame and moved by pos_m in a random direction. */
static void perturb(const lindy_camera_params_t *c, double rot_deg, double pos_m, lindy_camera_params_t *out)
{
    double axis[3], w[3], e[9], d[3];
    *out = *c;
    unit_random(axis);
    lindy_v3_scl(w, axis, rot_deg * DEG);
    lindy_calib_rot_exp(e, w);
    lindy_mat_mul(out->rot, c->rot, e, 3, 3, 3);
    unit_random(d);
    lindy_v3_addscl(out->pos_m, d, pos_m);
}

static double rot_err_deg(const double a[9], const double b[9]) { return lindy_calib_rot_angle(a, b) / DEG; }
static double pos_err_m(const double a[3], const double b[3])
{
    double d[3];
    lindy_v3_sub(d, a, b);
    return lindy_v3_norm(d);
}

/* The camera model of camera.h, without the core's fitted inverse: the truth projects exactly. */
static int project(const lindy_camera_params_t *c, const double p_cam[3], double uv[2])
{
    if (!(p_cam[2] > 1e-3)) return -1;
    const double x = p_cam[0] / p_cam[2], y = p_cam[1] / p_cam[2], r2 = x * x + y * y;
    const double s = 1.0 + r2 * (c->k1 + c->k2 * r2);
    uv[0] = c->fx * x * s + c->cx;
    uv[1] = c->fy * y * s + c->cy;
    return 0;
}

static void to_cam(const lindy_camera_params_t *c, const double p[3], double out[3])
{
    double d[3];
    lindy_v3_sub(d, p, c->pos_m);
    lindy_m3_tmulv(out, c->rot, d);
}

/* Weighted total-least-squares line through undistorted points: ^c n of
 * (1.92), oriented like ref (which only gives the side, as edge_fit's polarity does). */
static void fit_normal(const lindy_camera_t *cam, const lindy_calib_edge_t *e, const double ref[3], double n[3])
{
    double mx = 0, my = 0, sw = 0, sxx = 0, sxy = 0, syy = 0, xy[LINDY_CALIB_MAX_POINTS][2];
    for (int i = 0; i < e->npoints; i++) {
        lindy_camera_pixel_to_norm(cam, e->uv[i][0], e->uv[i][1], xy[i]);
        mx += e->w[i] * xy[i][0];
        my += e->w[i] * xy[i][1];
        sw += e->w[i];
    }
    mx /= sw;
    my /= sw;
    for (int i = 0; i < e->npoints; i++) {
        const double dx = xy[i][0] - mx, dy = xy[i][1] - my;
        sxx += e->w[i] * dx * dx;
        sxy += e->w[i] * dx * dy;
        syy += e->w[i] * dy * dy;
    }
    /* normal = eigenvector of the smaller eigenvalue of the 2 x 2 scatter */
    const double th = 0.5 * atan2(2.0 * sxy, sxx - syy);
    const double a = -sin(th), b = cos(th), c = -(a * mx + b * my);
    const double len = sqrt(a * a + b * b + c * c), sg = (a * ref[0] + b * ref[1] + c * ref[2]) < 0 ? -1.0 : 1.0;
    n[0] = sg * a / len;
    n[1] = sg * b / len;
    n[2] = sg * c / len;
}

typedef struct {
    double noise_px;     /* uniform jitter perpendicular to the contour */
    int exact_normals;   /* n from the true geometry instead of the fitted line */
    double outlier_frac; /* share of points moved 15-40 px off their contour */
} synth_t;

/* Measures one pose's edges through the true camera. 0 when every edge is seen with >= 6 points. */
static int measure_pose(const lindy_camera_t *believed, const synth_t *sy, lindy_calib_pose_t *p, int *n_outliers)
{
    const lindy_camera_params_t *c = truth();
    for (int j = 0; j < p->nedge; j++) {
        lindy_calib_edge_t *e = &p->edge[j];
        double xc[3], ac[3], bc[3], nn[2][3];
        lindy_m3_tmulv(xc, c->rot, e->x_o);
        to_cam(c, e->a_o, ac);
        to_cam(c, e->b_o, bc);
        if (lindy_edge_normals(xc, bc, e->radius_m, nn) != LINDY_OK) return -1;
        const double *nt = nn[e->side];
        e->npoints = 0;
        for (int i = 0; i < NPTS; i++) {
            const double s = 0.05 + 0.9 * i / (NPTS - 1.0);
            double q[3], q2[3], uv[2], uv2[2];
            for (int k = 0; k < 3; k++) {
                q[k] = ac[k] + s * (bc[k] - ac[k]) + e->radius_m * nt[k]; /* on the contour generator */
                q2[k] = q[k] + 1e-3 * (bc[k] - ac[k]);
            }
            if (project(c, q, uv) || project(c, q2, uv2)) continue;
            if (uv[0] < 2 || uv[1] < 2 || uv[0] > c->width_px - 3 || uv[1] > c->height_px - 3) continue;
            double t[2] = { uv2[0] - uv[0], uv2[1] - uv[1] };
            const double tl = hypot(t[0], t[1]);
            const double perp[2] = { -t[1] / tl, t[0] / tl };
            double off = sy->noise_px * sym();
            if (sy->outlier_frac > 0 && uniform() < sy->outlier_frac) {
                off = (15.0 + 25.0 * uniform()) * (uniform() < 0.5 ? -1.0 : 1.0);
                if (n_outliers) (*n_outliers)++;
            }
            e->uv[e->npoints][0] = uv[0] + off * perp[0];
            e->uv[e->npoints][1] = uv[1] + off * perp[1];
            e->w[e->npoints] = 1.0;
            e->npoints++;
        }
        if (e->npoints < 6) return -1;
        e->found = 1;
        if (sy->exact_normals) memcpy(e->n, nt, sizeof e->n);
        else fit_normal(believed, e, nt, e->n);
    }
    return 0;
}

/* Random pose in the workspace box, shrunk by 10 % so that the legs stay clear of their limits. */
static void random_pose(double pose[LINDY_NPOSE])
{
    const lindy_robot_params_t *p = &lindy_params_quattro;
    for (int i = 0; i < LINDY_NPOSE; i++) {
        const double mid = 0.5 * (p->work_min[i] + p->work_max[i]), half = 0.45 * (p->work_max[i] - p->work_min[i]);
        pose[i] = mid + half * sym();
    }
}

/* n poses whose 16 edges are all seen; z_fixed NaN for free heights. */
static void make_set(lindy_calib_set_t *s, int n, const synth_t *sy, double z_fixed, int *n_outliers)
{
    lindy_camera_t believed;
    assert_int_equal(lindy_camera_init(&believed, truth()), LINDY_OK);
    s->npose = 0;
    if (n_outliers) *n_outliers = 0;
    for (int tries = 0; s->npose < n && tries < 100 * n; tries++) {
        double pose[LINDY_NPOSE];
        random_pose(pose);
        if (!isnan(z_fixed)) pose[2] = z_fixed;
        lindy_calib_pose_t *p = &s->pose[s->npose];
        if (lindy_calib_pose_geometry(&g_m, pose, p) != LINDY_OK) continue;
        int outl = 0;
        if (measure_pose(&believed, sy, p, &outl) != 0) continue;
        if (n_outliers) *n_outliers += outl;
        s->npose++;
    }
    assert_int_equal(s->npose, n);
}

static int setup(void **state)
{
    (void)state;
    return lindy_model_init(&g_m, &lindy_params_quattro, NULL) == LINDY_OK ? 0 : -1;
}

//---------------------------------- linear solution (4.1)-(4.8) ----------------

static void test_linear_exact(void **state)
{
    (void)state;
    seed(11);
    const synth_t sy = { 0.0, 1, 0.0 };
    make_set(&g_set, 25, &sy, NAN, NULL);
    for (int pts = 0; pts < 2; pts++) {
        lindy_calib_linear_opts_t o;
        lindy_calib_linear_defaults(&o);
        o.points = (lindy_calib_points_t)pts;
        lindy_calib_linear_t lin;
        assert_int_equal(lindy_calib_linear(&g_set, &o, &lin), LINDY_OK);
        const double er = rot_err_deg(lin.rot, truth()->rot) * DEG, ep = pos_err_m(lin.pos_m, truth()->pos_m);
        printf("calib: linear, exact edges, 25 poses, points %s: rows %d, cond %.4g (sv %.4g .. %.4g), "
               "rotation error %.3g rad, position error %.3g m, D of (4.7) %.15f %.15f %.15f, rmse (4.1) %.3g m\n",
               pts ? "A+B" : "B", lin.nrows, lin.cond, lin.sv[0], lin.sv[LINDY_CALIB_NX - 1], er, ep, lin.rot_sv[0],
               lin.rot_sv[1], lin.rot_sv[2], lin.rmse_m);
        assert_int_equal(lin.nrows, 25 * 16 * (pts ? 2 : 1));
        assert_true(er < 1e-9);
        assert_true(ep < 1e-9);
        assert_true(lin.rmse_m < 1e-12);
        assert_true(isfinite(lin.cond) && lin.cond > 1.0);
        for (int k = 0; k < 3; k++) assert_true(fabs(lin.rot_sv[k] - 1.0) < 1e-9);
    }
}

static void test_linear_noisy(void **state)
{
    (void)state;
    seed(12);
    const synth_t sy = { 1.0, 0, 0.0 };
    make_set(&g_set, 25, &sy, NAN, NULL);
    lindy_calib_linear_opts_t o;
    lindy_calib_linear_defaults(&o);
    lindy_calib_linear_t lin;
    assert_int_equal(lindy_calib_linear(&g_set, &o, &lin), LINDY_OK);
    const double er = rot_err_deg(lin.rot, truth()->rot), ep = pos_err_m(lin.pos_m, truth()->pos_m);
    printf("calib: linear, +-1 px, 25 poses: cond %.4g, rotation error %.4f deg, position error %.3f mm, "
           "D of (4.7) %.5f %.5f %.5f, rmse (4.1) at x %.3g m, at the rotation %.3g m\n",
           lin.cond, er, 1e3 * ep, lin.rot_sv[0], lin.rot_sv[1], lin.rot_sv[2], lin.rmse_x_m, lin.rmse_m);
    assert_true(er < 1.0);
    assert_true(ep < 0.02);
    /* (4.8) made it a rotation: R^T R = I, det R = 1 */
    const double *q = lin.rot;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const double d = q[i] * q[j] + q[3 + i] * q[3 + j] + q[6 + i] * q[6 + j];
            assert_true(fabs(d - (i == j)) < 1e-12);
        }
    const double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) + q[2] * (q[3] * q[7] - q[4] * q[6]);
    assert_true(fabs(det - 1.0) < 1e-12);
    /* noise leaves the 3 x 3 part visibly non-orthogonal: (4.7)-(4.8) have work to do */
    assert_true(fabs(lin.rot_sv[0] - lin.rot_sv[2]) > 1e-6);
}

//---------------------------------- refinement ---------------------------------

static void report_refine(const char *what, const lindy_calib_refine_t *r, double er, double ep)
{
    double worst = 0;
    for (int p = 0; p < g_set.npose; p++) worst = fmax(worst, r->pose[p].rms);
    printf("calib: refine, %s: %d iterations, %d passes, rms %.3f px -> %.4f px (worst pose %.4f px), "
           "%d of %d kept, scale %.3f, error %.5f deg %.4f mm, sigma rot %.2g rad pos %.2g m, rmse (4.1) %.3g m\n",
           what, r->iterations, r->passes, r->rms_start, r->rms, worst, r->ninliers, r->nresid, r->scale, er, 1e3 * ep,
           r->sigma[0], r->sigma[3], r->constraint_rmse_m);
}

static void test_refine_bad_start(void **state)
{
    (void)state;
    seed(21);
    const synth_t sy = { 1.0, 0, 0.0 };
    make_set(&g_set, 25, &sy, NAN, NULL);
    lindy_camera_params_t start;
    perturb(truth(), 3.0, 0.010, &start);
    printf("calib: start %.3f deg, %.2f mm off\n", rot_err_deg(start.rot, truth()->rot), 1e3 * pos_err_m(start.pos_m, truth()->pos_m));
    lindy_calib_refine_opts_t o;
    lindy_calib_refine_defaults(&o);
    lindy_calib_refine_t r;
    assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &r), LINDY_OK);
    const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
    report_refine("3 deg / 10 mm start, +-1 px, 25 poses", &r, er, ep);
    assert_true(er < 0.05);
    assert_true(ep < 0.0005);
    /* uniform +-1 px has rms 1 / sqrt(3) = 0.577 px */
    assert_true(r.rms > 0.5 && r.rms < 0.65);
    assert_true(r.rms_start > 10.0);
    assert_int_equal(r.nfree, 6);
    /* the parameter vector: the rotation from the start (3 deg back), then the camera's own numbers */
    assert_true(fabs(lindy_v3_norm(r.p + LINDY_CALIB_P_ROT) / DEG - rot_err_deg(start.rot, r.cam.rot)) < 1e-9);
    assert_true(fabs(lindy_v3_norm(r.p + LINDY_CALIB_P_ROT) / DEG - 3.0) < 0.05);
    assert_true(pos_err_m(r.p + LINDY_CALIB_P_POS, r.cam.pos_m) == 0 && r.p[LINDY_CALIB_P_FX] == truth()->fx);
    assert_true(r.sigma[LINDY_CALIB_P_ROT] > 0 && r.sigma[LINDY_CALIB_P_FX] == 0);
    for (int p = 0; p < g_set.npose; p++) {
        assert_true(r.pose[p].nresid > 0);
        assert_true(r.pose[p].rms < 0.8);
        assert_true(r.pose[p].max_abs <= 3.0 * r.scale + 1e-12);
    }

    /* The same data from the linear solution, as the thesis chains them. */
    lindy_calib_linear_opts_t lo;
    lindy_calib_linear_defaults(&lo);
    lindy_calib_linear_t lin;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_OK);
    lindy_camera_params_t ls = *truth();
    memcpy(ls.rot, lin.rot, sizeof ls.rot);
    memcpy(ls.pos_m, lin.pos_m, sizeof ls.pos_m);
    lindy_calib_refine_t r2;
    assert_int_equal(lindy_calib_refine(&g_set, &ls, &o, &g_work, &r2), LINDY_OK);
    const double er2 = rot_err_deg(r2.cam.rot, truth()->rot), ep2 = pos_err_m(r2.cam.pos_m, truth()->pos_m);
    printf("calib: linear start %.4f deg %.3f mm\n", rot_err_deg(lin.rot, truth()->rot), 1e3 * pos_err_m(lin.pos_m, truth()->pos_m));
    report_refine("from the linear solution", &r2, er2, ep2);
    assert_true(er2 < 0.05 && ep2 < 0.0005);
    /* both starts reach the same minimum */
    assert_true(rot_err_deg(r.cam.rot, r2.cam.rot) < 1e-6 && pos_err_m(r.cam.pos_m, r2.cam.pos_m) < 1e-8);
}

/* The camera error the scenarios inject ([noise] calib_rot_deg, calib_pos_m,
 * sim/camera/camera_model.h), on fresh pose sets: every seed within the goal. */
static void test_refine_believed(void **state)
{
    (void)state;
    const synth_t sy = { 1.0, 0, 0.0 };
    double worst_r = 0, worst_p = 0;
    int worst_it = 0;
    for (uint64_t sd = 1; sd <= 8; sd++) {
        seed(100 + sd);
        make_set(&g_set, 25, &sy, NAN, NULL);
        lindy_camera_params_t start;
        lindy_cam_believed(truth(), &(lindy_cam_calib_err_t){ 3.0, 0.010, 0, 0, 0 }, sd, &start);
        lindy_calib_refine_opts_t o;
        lindy_calib_refine_defaults(&o);
        lindy_calib_refine_t r;
        assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &r), LINDY_OK);
        const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
        worst_r = fmax(worst_r, er);
        worst_p = fmax(worst_p, ep);
        worst_it = r.iterations > worst_it ? r.iterations : worst_it;
        assert_true(er < 0.05 && ep < 0.0005);
    }
    printf("calib: lindy_cam_believed 3 deg / 10 mm, seeds 1-8, 25 poses, +-1 px: worst %.5f deg, %.4f mm, at most %d iterations\n",
           worst_r, 1e3 * worst_p, worst_it);
    /* how far off a start may be: larger errors on one set */
    seed(121);
    make_set(&g_set, 25, &sy, NAN, NULL);
    const double amp[][2] = { { 10.0, 0.05 }, { 20.0, 0.1 }, { 30.0, 0.2 } };
    for (size_t a = 0; a < sizeof amp / sizeof amp[0]; a++) {
        lindy_camera_params_t start;
        lindy_cam_believed(truth(), &(lindy_cam_calib_err_t){ amp[a][0], amp[a][1], 0, 0, 0 }, 7, &start);
        lindy_calib_refine_opts_t o;
        lindy_calib_refine_defaults(&o);
        lindy_calib_refine_t r;
        const int rc = lindy_calib_refine(&g_set, &start, &o, &g_work, &r);
        const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
        printf("calib: start %.0f deg / %.0f mm: %s, %d iterations, error %.5f deg %.4f mm, rms %.3f px\n", amp[a][0],
               1e3 * amp[a][1], lindy_calib_status_name(rc), r.iterations, er, 1e3 * ep, r.rms);
        if (a == 0) assert_true(rc == LINDY_OK && er < 0.05 && ep < 0.0005);
    }
}

static void test_refine_exact(void **state)
{
    (void)state;
    seed(22);
    const synth_t sy = { 0.0, 1, 0.0 };
    make_set(&g_set, 10, &sy, NAN, NULL);
    lindy_camera_params_t start;
    perturb(truth(), 3.0, 0.010, &start);
    lindy_calib_refine_opts_t o;
    lindy_calib_refine_defaults(&o);
    lindy_calib_refine_t r;
    assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &r), LINDY_OK);
    const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
    report_refine("exact edges, 10 poses", &r, er, ep);
    assert_true(er * DEG < 1e-9 && ep < 1e-9);
    assert_true(r.rms < 1e-6);
    assert_int_equal(r.ninliers, r.nresid);
}

static void test_refine_outliers(void **state)
{
    (void)state;
    seed(31);
    int nout = 0;
    const synth_t sy = { 1.0, 0, 0.05 };
    make_set(&g_set, 25, &sy, NAN, &nout);
    lindy_camera_params_t start;
    perturb(truth(), 3.0, 0.010, &start);
    lindy_calib_refine_opts_t o;
    lindy_calib_refine_defaults(&o);
    lindy_calib_refine_t r;
    assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &r), LINDY_OK);
    const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
    report_refine("5 % outliers 15-40 px, +-1 px", &r, er, ep);
    printf("calib: %d outliers injected, %d residuals dropped\n", nout, r.nresid - r.ninliers);
    assert_true(er < 0.05 && ep < 0.0005);
    /* every injected outlier (>= 15 px) is dropped, and few good points with it */
    int missed = 0, dropped_good = 0, off = 0;
    for (int p = 0; p < g_set.npose; p++)
        for (int j = 0; j < g_set.pose[p].nedge; j++) {
            const lindy_calib_edge_t *e = &g_set.pose[p].edge[j];
            for (int i = 0; i < e->npoints; i++, off++) {
                const int bad = fabs(g_work.res[off]) > 10.0;
                if (bad && g_work.keep[off]) missed++;
                if (!bad && !g_work.keep[off]) dropped_good++;
            }
        }
    printf("calib: outliers kept %d, good points dropped %d\n", missed, dropped_good);
    assert_int_equal(missed, 0);
    assert_true(r.nresid - r.ninliers >= nout);
    assert_true(dropped_good < r.nresid / 100);
    assert_true(r.rms < 0.65);

    /* Without the robust weights the same data pull the camera off: the test above can fail. */
    o.huber_k = 0;
    o.trim_k = 0;
    lindy_calib_refine_t rp;
    assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &rp), LINDY_OK);
    const double erp = rot_err_deg(rp.cam.rot, truth()->rot), epp = pos_err_m(rp.cam.pos_m, truth()->pos_m);
    report_refine("same, plain least squares", &rp, erp, epp);
    assert_true(rp.rms > 3.0);
    assert_int_equal(rp.ninliers, rp.nresid);
}

static void test_refine_intrinsics(void **state)
{
    (void)state;
    seed(41);
    const synth_t sy = { 1.0, 0, 0.0 };
    make_set(&g_set, 40, &sy, NAN, NULL);
    lindy_camera_params_t start;
    perturb(truth(), 1.0, 0.005, &start);
    start.fx += 6.0;
    start.fy -= 4.0;
    start.cx += 3.0;
    start.cy -= 2.0;
    start.k1 += 0.01;
    lindy_calib_refine_opts_t o;
    lindy_calib_refine_defaults(&o);
    lindy_calib_refine_t ext, full;
    /* Extrinsics only: the wrong intrinsics leave a visible residual and a biased pose. */
    assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &ext), LINDY_OK);
    o.free_intr = LINDY_CALIB_FREE_FOCAL | LINDY_CALIB_FREE_PP | LINDY_CALIB_FREE_K1;
    assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &full), LINDY_OK);
    const lindy_camera_params_t *t = truth();
    const double er = rot_err_deg(full.cam.rot, t->rot), ep = pos_err_m(full.cam.pos_m, t->pos_m);
    report_refine("intrinsics wrong, extrinsics only", &ext, rot_err_deg(ext.cam.rot, t->rot), pos_err_m(ext.cam.pos_m, t->pos_m));
    report_refine("fx fy cx cy k1 free, 40 poses", &full, er, ep);
    printf("calib: intrinsics errors fx %.3f fy %.3f cx %.3f cy %.3f px, k1 %.2e (sigma %.2g %.2g %.2g %.2g px, %.2g)\n",
           full.cam.fx - t->fx, full.cam.fy - t->fy, full.cam.cx - t->cx, full.cam.cy - t->cy, full.cam.k1 - t->k1,
           full.sigma[LINDY_CALIB_P_FX], full.sigma[LINDY_CALIB_P_FY], full.sigma[LINDY_CALIB_P_CX],
           full.sigma[LINDY_CALIB_P_CY], full.sigma[LINDY_CALIB_P_K1]);
    assert_int_equal(full.nfree, 11);
    assert_true(full.rms < 0.65);
    assert_true(ext.rms > full.rms + 0.05);
    assert_true(fabs(full.cam.fx - t->fx) < 1.0 && fabs(full.cam.fy - t->fy) < 1.0);
    assert_true(fabs(full.cam.cx - t->cx) < 1.0 && fabs(full.cam.cy - t->cy) < 1.0);
    assert_true(fabs(full.cam.k1 - t->k1) < 2e-3);
    assert_true(er < 0.1 && ep < 0.002);
    assert_true(full.sigma[LINDY_CALIB_P_FX] > 0 && full.sigma[LINDY_CALIB_P_K2] == 0);
}

static void test_refine_constraint(void **state)
{
    (void)state;
    seed(51);
    const synth_t sy = { 1.0, 0, 0.0 };
    make_set(&g_set, 25, &sy, NAN, NULL);
    lindy_calib_linear_opts_t lo;
    lindy_calib_linear_defaults(&lo);
    lindy_calib_linear_t lin;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_OK);
    lindy_camera_params_t ls = *truth();
    memcpy(ls.rot, lin.rot, sizeof ls.rot);
    memcpy(ls.pos_m, lin.pos_m, sizeof ls.pos_m);
    lindy_calib_refine_opts_t o;
    lindy_calib_refine_defaults(&o);
    o.resid = LINDY_CALIB_RES_CONSTRAINT;
    o.min_scale = 1e-5;
    lindy_calib_refine_t r;
    assert_int_equal(lindy_calib_refine(&g_set, &ls, &o, &g_work, &r), LINDY_OK);
    const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
    printf("calib: Table 4.1 analogue, +-1 px, 25 poses: rmse (4.1) linear %.3g m, non-linear %.3g m; "
           "linear %.4f deg %.3f mm, non-linear (4.2) %.4f deg %.3f mm, geodesic difference %.4g rad, %.3g m apart\n",
           lin.rmse_m, r.constraint_rmse_m, rot_err_deg(lin.rot, truth()->rot), 1e3 * pos_err_m(lin.pos_m, truth()->pos_m), er,
           1e3 * ep, lindy_calib_rot_angle(lin.rot, r.cam.rot), pos_err_m(lin.pos_m, r.cam.pos_m));
    assert_true(r.constraint_rmse_m <= lin.rmse_m);
    assert_true(er < 0.5 && ep < 0.01);
    o.free_intr = LINDY_CALIB_FREE_K1;
    assert_int_equal(lindy_calib_refine(&g_set, &ls, &o, &g_work, &r), LINDY_ERR_ARG);
}

//---------------------------------- on rendered images -------------------------

#define RROI 128 /* the renderer's largest window: a long stretch of each rod */
static uint8_t g_pix[RROI * RROI];

/* Every rod edge of pose p measured by lindy_edge_fit on the plant camera's
 * rendering of the true scene, predicted 1.5 px outward of the truth (the
 * search itself is the calibration tool's concern). Returns the number of
 * edges found. */
static int render_pose(lindy_cam_renderer_t *rr, const lindy_camera_t *tc, lindy_calib_pose_t *p, uint64_t key)
{
    static lindy_cam_snapshot_t snap;
    memset(&snap, 0, sizeof snap);
    for (int j = 0; j < p->nedge; j += 2) {
        lindy_cam_body_t *b = &snap.body[snap.nbody++];
        memcpy(b->p0, p->edge[j].a_o, sizeof b->p0);
        memcpy(b->p1, p->edge[j].b_o, sizeof b->p1);
        b->radius = p->edge[j].radius_m;
    }
    lindy_edge_opts_t eo;
    lindy_edge_defaults(&eo);
    int found = 0;
    for (int j = 0; j < p->nedge; j += 2) {
        lindy_calib_edge_t *e = &p->edge[j];
        double n[2][3], xc[3], bc[3];
        lindy_camera_dir_to_camera(tc, e->x_o, xc);
        lindy_camera_to_camera(tc, e->b_o, bc);
        if (lindy_edge_normals(xc, bc, e->radius_m, n) != LINDY_OK) continue;
        /* the window about the visible point of the rod nearest 60 % of the way from A */
        lindy_cam_window_t w = { 0, 0, RROI, RROI };
        int placed = 0;
        for (int k = 0; k < 9 && !placed; k++) {
            const double f = 0.6 + 0.05 * ((k + 1) / 2) * (k % 2 ? 1 : -1);
            double q[3], uv[2];
            for (int c = 0; c < 3; c++) q[c] = e->a_o[c] + f * (e->b_o[c] - e->a_o[c]);
            if (lindy_camera_project(tc, q, uv) != LINDY_OK) continue;
            w.x = (int)lround(uv[0]) - RROI / 2;
            w.y = (int)lround(uv[1]) - RROI / 2;
            placed = w.x >= 0 && w.y >= 0 && w.x + RROI <= tc->p.width_px && w.y + RROI <= tc->p.height_px;
        }
        if (!placed) continue;
        assert_int_equal(lindy_cam_render_roi(rr, &w, 0.0, 5e-4, &snap, 1, key * 64 + (uint64_t)j, g_pix), LINDY_CAM_OK);
        double pred[2][3];
        const double cu = w.x + 0.5 * (RROI - 1), cv = w.y + 0.5 * (RROI - 1);
        int ok = 1;
        for (int sd = 0; sd < 2 && ok; sd++) {
            ok = lindy_camera_plane_to_pixel_line(tc, n[sd], cu, cv, 20, pred[sd]) == LINDY_OK;
            pred[sd][2] -= 1.5;
        }
        if (!ok) continue;
        const lindy_roi_t roi = { g_pix, w.x, w.y, RROI, RROI };
        lindy_edge_result_t res;
        assert_int_equal(lindy_edge_fit(tc, &roi, (const double(*)[3])pred, &eo, &res), LINDY_OK);
        for (int sd = 0; sd < 2; sd++) {
            assert_int_equal(p->edge[j + sd].side, sd);
            assert_int_equal(lindy_calib_edge_from_fit(&p->edge[j + sd], &res.side[sd]), LINDY_OK);
            found += p->edge[j + sd].found;
        }
    }
    return found;
}

static void test_rendered(void **state)
{
    (void)state;
    lindy_camera_t tc;
    assert_int_equal(lindy_camera_init(&tc, truth()), LINDY_OK);
    for (int jitter = 0; jitter < 2; jitter++) {
        lindy_cam_render_opts_t ro;
        lindy_cam_render_defaults(&ro);
        ro.image_px = jitter ? 1.0 : 0.0;
        lindy_cam_renderer_t *rr = lindy_cam_renderer_create(truth(), &ro);
        assert_non_null(rr);
        seed(131);
        g_set.npose = 0;
        int edges = 0;
        while (g_set.npose < 20) {
            double pose[LINDY_NPOSE];
            random_pose(pose);
            lindy_calib_pose_t *p = &g_set.pose[g_set.npose];
            if (lindy_calib_pose_geometry(&g_m, pose, p) != LINDY_OK) continue;
            const int f = render_pose(rr, &tc, p, (uint64_t)g_set.npose);
            if (f < 12) continue;
            edges += f;
            g_set.npose++;
        }
        lindy_cam_renderer_destroy(rr);
        lindy_calib_linear_opts_t lo;
        lindy_calib_linear_defaults(&lo);
        lindy_calib_linear_t lin;
        assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_OK);
        lindy_camera_params_t start;
        lindy_cam_believed(truth(), &(lindy_cam_calib_err_t){ 3.0, 0.010, 0, 0, 0 }, 3, &start);
        lindy_calib_refine_opts_t o;
        lindy_calib_refine_defaults(&o);
        lindy_calib_refine_t r;
        assert_int_equal(lindy_calib_refine(&g_set, &start, &o, &g_work, &r), LINDY_OK);
        const double el = rot_err_deg(lin.rot, truth()->rot), epl = pos_err_m(lin.pos_m, truth()->pos_m);
        const double er = rot_err_deg(r.cam.rot, truth()->rot), ep = pos_err_m(r.cam.pos_m, truth()->pos_m);
        printf("calib: rendered rods, edge_fit, image_px %g, 20 poses, %d edges: linear cond %.4g, %.4f deg %.3f mm; "
               "refined from 3 deg / 10 mm: %d iterations, rms %.3f px, %d of %d kept, %.5f deg %.4f mm\n",
               ro.image_px, edges, lin.cond, el, 1e3 * epl, r.iterations, r.rms, r.ninliers, r.nresid, er, 1e3 * ep);
        assert_true(er < 0.05 && ep < 0.0005);
        assert_true(el < 0.5 && epl < 0.005);
    }
}

//---------------------------------- refusals -----------------------------------

static void test_bad_input(void **state)
{
    (void)state;
    seed(61);
    const synth_t sy = { 0.0, 1, 0.0 };
    lindy_calib_linear_opts_t lo;
    lindy_calib_linear_defaults(&lo);
    lindy_calib_linear_t lin;
    lindy_calib_refine_opts_t ro;
    lindy_calib_refine_defaults(&ro);
    lindy_calib_refine_t rr;

    make_set(&g_set, 2, &sy, NAN, NULL);
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_CALIB_ERR_FEW_POSES);
    assert_int_equal(lindy_calib_refine(&g_set, truth(), &ro, &g_work, &rr), LINDY_CALIB_ERR_FEW_POSES);

    /* one image five times */
    make_set(&g_set, 1, &sy, NAN, NULL);
    for (int p = 1; p < 5; p++) g_set.pose[p] = g_set.pose[0];
    g_set.npose = 5;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_CALIB_ERR_IDENTICAL);
    /* two distinct among five: still too few */
    make_set(&g_set2, 1, &sy, NAN, NULL);
    g_set.pose[4] = g_set2.pose[0];
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_CALIB_ERR_FEW_POSES);

    /* every pose at one height: the B points of the nacelle all lie in one plane */
    make_set(&g_set, 12, &sy, -0.89, NULL);
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_CALIB_ERR_COPLANAR);
    assert_string_equal(lindy_calib_status_name(LINDY_CALIB_ERR_COPLANAR), "coplanar-points");
    /* the elbow ends A are off that plane, and with them the same set is solvable */
    lo.points = LINDY_CALIB_POINTS_AB;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_OK);
    printf("calib: one height, points A+B: cond %.4g, error %.3g rad %.3g m\n", lin.cond,
           rot_err_deg(lin.rot, truth()->rot) * DEG, pos_err_m(lin.pos_m, truth()->pos_m));
    assert_true(rot_err_deg(lin.rot, truth()->rot) * DEG < 1e-9 && pos_err_m(lin.pos_m, truth()->pos_m) < 1e-9);
    lo.points = LINDY_CALIB_POINTS_B;

    /* non-coplanar points, but every edge with the same normal: rank 4 */
    make_set(&g_set, 6, &sy, NAN, NULL);
    for (int p = 0; p < g_set.npose; p++)
        for (int j = 0; j < g_set.pose[p].nedge; j++) memcpy(g_set.pose[p].edge[j].n, g_set.pose[0].edge[0].n, sizeof(double) * 3);
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_CALIB_ERR_RANK);
    printf("calib: one normal for all edges: sv %.3g .. %.3g, cond %.3g\n", lin.sv[0], lin.sv[11], lin.cond);
    assert_true(lin.sv[4] < 1e-9 * lin.sv[0]);

    /* malformed */
    make_set(&g_set, 5, &sy, NAN, NULL);
    assert_int_equal(lindy_calib_linear(NULL, &lo, &lin), LINDY_ERR_ARG);
    assert_int_equal(lindy_calib_linear(&g_set, &lo, NULL), LINDY_ERR_ARG);
    g_set.pose[2].edge[3].n[0] += 0.1;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_ERR_ARG);
    g_set.pose[2].edge[3].n[0] = NAN;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_ERR_NONFINITE);
    g_set.pose[2].edge[3].found = 0; /* an edge not seen is skipped */
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_OK);
    g_set.npose = LINDY_CALIB_MAX_POSES + 1;
    assert_int_equal(lindy_calib_linear(&g_set, &lo, &lin), LINDY_ERR_ARG);
    g_set.npose = 5;
    ro.max_iter = 0;
    assert_int_equal(lindy_calib_refine(&g_set, truth(), &ro, &g_work, &rr), LINDY_ERR_ARG);
    lindy_calib_refine_defaults(&ro);
    lindy_camera_params_t bad = *truth();
    bad.fx = NAN;
    assert_int_equal(lindy_calib_refine(&g_set, &bad, &ro, &g_work, &rr), LINDY_ERR_NONFINITE);
    /* no residual with weight: nothing fixes the camera */
    memcpy(&g_set2, &g_set, sizeof g_set);
    for (int p = 0; p < g_set2.npose; p++)
        for (int j = 0; j < g_set2.pose[p].nedge; j++)
            for (int i = 0; i < g_set2.pose[p].edge[j].npoints; i++) g_set2.pose[p].edge[j].w[i] = 0;
    assert_int_equal(lindy_calib_refine(&g_set2, truth(), &ro, &g_work, &rr), LINDY_ERR_SINGULAR);
    assert_int_equal(lindy_calib_refine(&g_set, truth(), &ro, &g_work, &rr), LINDY_OK);
    /* a start that puts the optical centre on a rod's axis */
    bad = *truth();
    memcpy(bad.pos_m, g_set.pose[0].edge[0].b_o, sizeof bad.pos_m);
    assert_int_equal(lindy_calib_refine(&g_set, &bad, &ro, &g_work, &rr), LINDY_ERR_SINGULAR);
}

//---------------------------------- pose selection -----------------------------

static double cond_of(const lindy_calib_set_t *s, const int *idx, int n)
{
    lindy_calib_qr_t q;
    (void)lindy_calib_qr_reset(&q, LINDY_CALIB_NX);
    for (int i = 0; i < n; i++) lindy_calib_linear_fold_pose(&s->pose[idx[i]], LINDY_CALIB_POINTS_B, &q);
    double r[LINDY_CALIB_NX * LINDY_CALIB_NX], sv[LINDY_CALIB_NX];
    lindy_calib_qr_rmat(&q, r);
    lindy_calib_svd(r, LINDY_CALIB_NX, sv, NULL);
    return lindy_calib_cond(sv, LINDY_CALIB_NX);
}

static void test_select(void **state)
{
    (void)state;
    seed(71);
    const synth_t sy = { 0.0, 1, 0.0 };
    make_set(&g_set, 48, &sy, NAN, NULL);
    /* half the candidates crowd round the home pose: a poor set to draw from blindly */
    for (int p = 0; p < 24; p++) {
        double pose[LINDY_NPOSE];
        for (int i = 0; i < LINDY_NPOSE; i++) pose[i] = lindy_params_quattro.home[i] + 0.01 * sym();
        assert_int_equal(lindy_calib_pose_geometry(&g_m, pose, &g_set.pose[p]), LINDY_OK);
        lindy_camera_t believed;
        assert_int_equal(lindy_camera_init(&believed, truth()), LINDY_OK);
        assert_int_equal(measure_pose(&believed, &sy, &g_set.pose[p], NULL), 0);
    }
    g_set.pose[30] = g_set.pose[29]; /* a repeated candidate is never taken twice */
    lindy_calib_selection_t sel;
    assert_int_equal(lindy_calib_select(&g_set, 8, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_OK);
    assert_int_equal(sel.n, 8);
    const double c_sel = sel.cond[7];
    int first[8], all[48];
    for (int i = 0; i < 8; i++) first[i] = i;
    for (int i = 0; i < 48; i++) all[i] = i;
    const double c_first = cond_of(&g_set, first, 8), c_all = cond_of(&g_set, all, 48);
    /* the best of many random 8-subsets */
    double c_rand = INFINITY;
    for (int t = 0; t < 200; t++) {
        int idx[8];
        for (int i = 0; i < 8; i++) {
            int ok;
            do {
                idx[i] = (int)(uniform() * 48);
                ok = 1;
                for (int k = 0; k < i; k++) ok &= idx[k] != idx[i];
            } while (!ok);
        }
        c_rand = fmin(c_rand, cond_of(&g_set, idx, 8));
    }
    printf("calib: select 8 of 48: cond %.4g (first 8: %.4g, best of 200 random 8: %.4g, all 48: %.4g); "
           "cond after each pick:", c_sel, c_first, c_rand, c_all);
    for (int i = 0; i < sel.n; i++) printf(" %d:%.3g(r%d)", sel.idx[i], sel.cond[i], sel.rank[i]);
    printf("\n");
    assert_true(fabs(c_sel - cond_of(&g_set, sel.idx, 8)) < 1e-6 * c_sel);
    assert_true(c_sel < c_first);
    assert_true(c_sel <= c_rand);
    int has29 = 0, has30 = 0;
    for (int i = 0; i < 8; i++) {
        has29 |= sel.idx[i] == 29;
        has30 |= sel.idx[i] == 30;
    }
    assert_false(has29 && has30);
    assert_int_equal(sel.rank[7], LINDY_CALIB_NX);
    assert_true(sel.rank[0] < LINDY_CALIB_NX); /* one image of a level nacelle fixes 9 of the 12 */

    /* refusals */
    assert_int_equal(lindy_calib_select(&g_set, 2, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_CALIB_ERR_FEW_POSES);
    assert_int_equal(lindy_calib_select(&g_set, 49, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_ERR_ARG);
    make_set(&g_set, 10, &sy, -0.85, NULL);
    assert_int_equal(lindy_calib_select(&g_set, 5, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_CALIB_ERR_COPLANAR);
    assert_int_equal(lindy_calib_select(&g_set, 5, LINDY_CALIB_POINTS_AB, 1e-9, &sel), LINDY_OK);
    make_set(&g_set, 1, &sy, NAN, NULL);
    for (int p = 1; p < 6; p++) g_set.pose[p] = g_set.pose[0];
    g_set.npose = 6;
    assert_int_equal(lindy_calib_select(&g_set, 4, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_CALIB_ERR_IDENTICAL);
    /* four candidates, two of them the same image: three distinct poses cannot make four */
    make_set(&g_set, 3, &sy, NAN, NULL);
    g_set.pose[3] = g_set.pose[0];
    g_set.npose = 4;
    assert_int_equal(lindy_calib_select(&g_set, 4, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_CALIB_ERR_FEW_POSES);
    assert_int_equal(sel.n, 3);
    assert_int_equal(lindy_calib_select(&g_set, 3, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_OK);
    /* distinct poses at different heights, but one normal for every edge: no subset has rank 12 */
    make_set(&g_set, 10, &sy, NAN, NULL);
    for (int p = 0; p < g_set.npose; p++)
        for (int j = 0; j < g_set.pose[p].nedge; j++) memcpy(g_set.pose[p].edge[j].n, g_set.pose[0].edge[0].n, sizeof(double) * 3);
    assert_int_equal(lindy_calib_select(&g_set, 5, LINDY_CALIB_POINTS_B, 1e-9, &sel), LINDY_CALIB_ERR_RANK);
    assert_int_equal(sel.n, 5);
    assert_true(sel.rank[4] < LINDY_CALIB_NX);
}

//---------------------------------- coarse to fine (4.9)-(4.11) ----------------

static void test_c2f(void **state)
{
    (void)state;
    seed(81);
    /* the thesis's reference: an 8 cm square, turned 60 deg about x (4.1.4), about the home pose */
    enum { M = 200 };
    static double done[3 * M], est[3 * M];
    const double c60 = cos(60 * DEG), s60 = sin(60 * DEG);
    for (int i = 0; i < M; i++) {
        const double t = 4.0 * i / M;
        const int side = (int)t;
        const double f = t - side;
        double u = 0, v = 0;
        switch (side) {
        case 0: u = -0.04 + 0.08 * f; v = -0.04; break;
        case 1: u = 0.04; v = -0.04 + 0.08 * f; break;
        case 2: u = 0.04 - 0.08 * f; v = 0.04; break;
        default: u = -0.04; v = 0.04 - 0.08 * f; break;
        }
        done[3 * i + 0] = u;
        done[3 * i + 1] = c60 * v;
        done[3 * i + 2] = -0.89 + s60 * v;
    }
    /* what an observer believing in the coarse camera would see: X^ = R^ R^T (X - pos) + pos^ */
    const lindy_camera_params_t *t = truth();
    lindy_camera_params_t coarse;
    perturb(t, 2.0, 0.008, &coarse);
    for (int i = 0; i < M; i++) {
        double c[3];
        to_cam(t, done + 3 * i, c);
        lindy_m3_mulv(est + 3 * i, coarse.rot, c);
        lindy_v3_add(est + 3 * i, est + 3 * i, coarse.pos_m);
    }
    lindy_calib_c2f_t off;
    assert_int_equal(lindy_calib_c2f_offset(est, done, M, &off), LINDY_OK);
    lindy_camera_params_t fine;
    lindy_calib_c2f_update(&coarse, &off, &fine);
    const double er = rot_err_deg(fine.rot, t->rot) * DEG, ep = pos_err_m(fine.pos_m, t->pos_m);
    printf("calib: coarse to fine, exact offsets: coarse %.3f deg %.2f mm, offset %.4f deg rms %.2g m, fine error %.3g rad %.3g m\n",
           rot_err_deg(coarse.rot, t->rot), 1e3 * pos_err_m(coarse.pos_m, t->pos_m), off.angle_rad / DEG, off.rms_m, er, ep);
    assert_true(er < 1e-12 && ep < 1e-12);
    assert_true(fabs(off.angle_rad / DEG - 2.0) < 1e-9);

    /* the observer's estimate is noisy (0.5 mm): the correction still reaches well below the coarse error */
    for (int i = 0; i < 3 * M; i++) est[i] += 0.0005 * sym();
    assert_int_equal(lindy_calib_c2f_offset(est, done, M, &off), LINDY_OK);
    lindy_calib_c2f_update(&coarse, &off, &fine);
    const double er2 = rot_err_deg(fine.rot, t->rot), ep2 = pos_err_m(fine.pos_m, t->pos_m);
    printf("calib: coarse to fine, +-0.5 mm estimates: fine error %.4f deg %.3f mm, rms %.3g m\n", er2, 1e3 * ep2, off.rms_m);
    assert_true(er2 < 0.2 && ep2 < 0.003);

    /* refusals: too few, and all on one line */
    assert_int_equal(lindy_calib_c2f_offset(est, done, 2, &off), LINDY_CALIB_ERR_FEW_POSES);
    for (int i = 0; i < M; i++) {
        est[3 * i + 0] = 0.001 * i;
        est[3 * i + 1] = 0.002 * i;
        est[3 * i + 2] = -0.8;
    }
    assert_int_equal(lindy_calib_c2f_offset(est, done, M, &off), LINDY_CALIB_ERR_COLLINEAR);
    est[0] = NAN;
    assert_int_equal(lindy_calib_c2f_offset(est, done, M, &off), LINDY_ERR_NONFINITE);
}

//---------------------------------- linear algebra -----------------------------

static void test_la(void **state)
{
    (void)state;
    seed(91);
    /* nearest rotation of a perturbed rotation and of a reflection */
    double r[9], w[3] = { 0.3, -0.2, 0.5 }, m[9], q[9], sv[3];
    lindy_calib_rot_exp(r, w);
    for (int i = 0; i < 9; i++) m[i] = r[i] * 1.3;
    lindy_calib_nearest_rot(q, m, sv);
    assert_true(lindy_calib_rot_angle(q, r) < 1e-14);
    assert_true(fabs(sv[0] - 1.3) < 1e-13 && fabs(sv[2] - 1.3) < 1e-13);
    for (int i = 0; i < 3; i++) m[i] = -r[i]; /* first row flipped: det < 0 */
    for (int i = 3; i < 9; i++) m[i] = r[i];
    lindy_calib_nearest_rot(q, m, NULL);
    double qtq[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) qtq[i * 3 + j] = q[i] * q[j] + q[3 + i] * q[3 + j] + q[6 + i] * q[6 + j];
    const double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) + q[2] * (q[3] * q[7] - q[4] * q[6]);
    assert_true(fabs(det - 1.0) < 1e-12);
    for (int i = 0; i < 3; i++) assert_true(fabs(qtq[i * 4] - 1.0) < 1e-12);

    /* streaming QR against a known 12-unknown solution, and the singular values of a diagonal */
    double x0[12], x[12];
    for (int k = 0; k < 12; k++) x0[k] = sym();
    lindy_calib_qr_t qr;
    assert_int_equal(lindy_calib_qr_reset(&qr, 12), LINDY_OK);
    assert_int_equal(lindy_calib_qr_reset(&qr, 13), LINDY_ERR_ARG);
    (void)lindy_calib_qr_reset(&qr, 12);
    for (int i = 0; i < 100; i++) {
        double a[12], b = 0;
        for (int k = 0; k < 12; k++) {
            a[k] = sym();
            b += a[k] * x0[k];
        }
        lindy_calib_qr_add(&qr, a, b, 1.0);
    }
    assert_int_equal(lindy_calib_qr_solve(&qr, 1e-12, x), LINDY_OK);
    for (int k = 0; k < 12; k++) assert_true(fabs(x[k] - x0[k]) < 1e-12);
    assert_true(qr.resid2 < 1e-24);
    double d[16] = { 0 }, dsv[4];
    d[0] = 1e-6, d[5] = 3, d[10] = 2, d[15] = 1e3;
    lindy_calib_svd(d, 4, dsv, NULL);
    assert_true(fabs(dsv[0] - 1e3) < 1e-10 && fabs(dsv[1] - 3) < 1e-14 && fabs(dsv[3] - 1e-6) < 1e-20);
    assert_true(fabs(lindy_calib_cond(dsv, 4) - 1e9) < 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_la),
        cmocka_unit_test(test_linear_exact),
        cmocka_unit_test(test_linear_noisy),
        cmocka_unit_test(test_refine_exact),
        cmocka_unit_test(test_refine_bad_start),
        cmocka_unit_test(test_refine_believed),
        cmocka_unit_test(test_refine_outliers),
        cmocka_unit_test(test_refine_intrinsics),
        cmocka_unit_test(test_refine_constraint),
        cmocka_unit_test(test_rendered),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_select),
        cmocka_unit_test(test_c2f),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
