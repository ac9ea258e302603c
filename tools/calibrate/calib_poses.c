/* The calibration poses and the motion that visits them (calib_poses.h). */
#include "calib_poses.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "calib_select.h"
#include "conf/conf_text.h"
#include "lindy_vec.h"
#include "traj/waypoints.h"
#include "vision/edge_kin.h"

_Static_assert(2 * LINDY_CALIB_PLAN_MAX_POSES <= LINDY_TRAJ_MAX_WAYPOINTS, "two waypoints a pose");

void lindy_calib_plan_defaults(lindy_calib_plan_opts_t *o)
{
    o->npose = 12;
    o->ncand = 48;
    o->box_frac = 0.8;
    o->hold_s = 0.3;
    o->speed_mps = 0.5;
    o->accel_mps2 = 5.0;
    o->jerk_mps3 = 100.0;
    o->margin_px = 24.0;
}

static int in_range(double v, double lo, double hi, int lo_open) { return (lo_open ? v > lo : v >= lo) && v <= hi; }

int lindy_calib_plan_check(const lindy_calib_plan_opts_t *o, char *err, size_t errsz)
{
    if (o->npose < LINDY_CALIB_MIN_POSES || o->npose > LINDY_CALIB_PLAN_MAX_POSES)
        return lindy_cfg_fail(err, errsz,
                              "[calibration] poses = %d: expected %d .. %d (fewer poses cannot fix the 12 unknowns of the "
                              "linear calibration (4.4); more do not fit the motion's %d waypoints)",
                              o->npose, LINDY_CALIB_MIN_POSES, LINDY_CALIB_PLAN_MAX_POSES, LINDY_TRAJ_MAX_WAYPOINTS);
    if (o->ncand < o->npose || o->ncand > LINDY_CALIB_MAX_CAND)
        return lindy_cfg_fail(err, errsz, "[calibration] candidates = %d: expected poses (%d) .. %d", o->ncand, o->npose,
                              LINDY_CALIB_MAX_CAND);
    if (!in_range(o->box_frac, 0, 1, 1)) return lindy_cfg_fail(err, errsz, "[calibration] box_frac = %g: expected (0, 1]", o->box_frac);
    if (!in_range(o->hold_s, 0.1, 5, 0)) return lindy_cfg_fail(err, errsz, "[calibration] hold_s = %g: expected [0.1, 5]", o->hold_s);
    if (!in_range(o->speed_mps, 0, 2, 1)) return lindy_cfg_fail(err, errsz, "[calibration] speed_mps = %g: expected (0, 2]", o->speed_mps);
    if (!in_range(o->accel_mps2, 0, 40, 1))
        return lindy_cfg_fail(err, errsz, "[calibration] accel_mps2 = %g: expected (0, 40]", o->accel_mps2);
    if (!in_range(o->jerk_mps3, 0, 4000, 1))
        return lindy_cfg_fail(err, errsz, "[calibration] jerk_mps3 = %g: expected (0, 4000]", o->jerk_mps3);
    if (!in_range(o->margin_px, 0, 200, 0))
        return lindy_cfg_fail(err, errsz, "[calibration] margin_px = %g: expected [0, 200]", o->margin_px);
    return 0;
}

int lindy_calib_plan_set(lindy_calib_plan_opts_t *o, const char *key, const char *value, char *err, size_t errsz)
{
    double v;
    if (lindy_cfg_number(value, &v)) return lindy_cfg_fail(err, errsz, "[calibration] %s = '%s': not a number", key, value);
    if (!strcmp(key, "poses") || !strcmp(key, "candidates")) {
        if (v != floor(v) || fabs(v) > 1e6) return lindy_cfg_fail(err, errsz, "[calibration] %s = '%s': not an integer", key, value);
        *(!strcmp(key, "poses") ? &o->npose : &o->ncand) = (int)v;
        return 0;
    }
    static const char *const names[] = { "box_frac", "hold_s", "speed_mps", "accel_mps2", "jerk_mps3", "margin_px" };
    double *const dst[] = { &o->box_frac, &o->hold_s, &o->speed_mps, &o->accel_mps2, &o->jerk_mps3, &o->margin_px };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (!strcmp(key, names[i])) {
            *dst[i] = v;
            return 0;
        }
    return lindy_cfg_fail(err, errsz,
                          "[calibration] unknown key '%s' (known: poses, candidates, box_frac, hold_s, speed_mps, accel_mps2, "
                          "jerk_mps3, margin_px, and lindy-calibrate's intrinsics)",
                          key);
}

static uint64_t g_rng;
static double uniform01(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (double)(g_rng >> 11) / 9007199254740992.0;
}

/* Whether p images inside the sensor by at least margin px. */
static int sees(const lindy_camera_t *cam, const lindy_real_t p[3], double margin)
{
    lindy_real_t uv[2];
    if (lindy_camera_project(cam, p, uv) != LINDY_OK) return 0;
    return uv[0] >= margin && uv[1] >= margin && uv[0] <= cam->p.width_px - 1 - margin && uv[1] <= cam->p.height_px - 1 - margin;
}

/* The believed camera's normals as the pose's measurements, so that calib_select judges the geometry before any
 * image exists. 0, or -1 when a rod end images outside the margin or a rod has no image line. */
static int predict_pose(const lindy_camera_t *cam, double margin, lindy_calib_pose_t *ps)
{
    for (int j = 0; j < ps->nedge; j++) {
        lindy_calib_edge_t *e = &ps->edge[j];
        /* the elbow ends image far outside a base camera's sensor: the leg end and a stretch of the rod above it must be in */
        lindy_real_t up[3];
        for (int k = 0; k < 3; k++) up[k] = e->b_o[k] + LINDY_CALIB_SEEN_FRAC * (e->a_o[k] - e->b_o[k]);
        if (!sees(cam, e->b_o, margin) || !sees(cam, up, margin)) return -1;
        lindy_real_t xc[3], bc[3], n[2][3];
        lindy_camera_dir_to_camera(cam, e->x_o, xc);
        lindy_camera_to_camera(cam, e->b_o, bc);
        if (lindy_edge_normals(xc, bc, e->radius_m, n) != LINDY_OK) return -1;
        memcpy(e->n, n[e->side], sizeof e->n);
        e->found = 1;
    }
    return 0;
}

/* Nearest-neighbour tour from home: short moves, so a short run. */
static void order_tour(const lindy_robot_params_t *p, lindy_calib_plan_t *out)
{
    lindy_real_t at[3] = { p->home[0], p->home[1], p->home[2] };
    for (int i = 0; i < out->nchosen; i++) {
        int best = i;
        double bd = INFINITY;
        for (int k = i; k < out->nchosen; k++) {
            lindy_real_t d[3];
            lindy_v3_sub(d, out->pose[k], at);
            if (lindy_v3_norm(d) < bd) bd = lindy_v3_norm(d), best = k;
        }
        lindy_real_t tmp[LINDY_NPOSE];
        memcpy(tmp, out->pose[i], sizeof tmp);
        memcpy(out->pose[i], out->pose[best], sizeof tmp);
        memcpy(out->pose[best], tmp, sizeof tmp);
        memcpy(at, out->pose[i], sizeof at);
    }
}

int lindy_calib_plan_poses(const lindy_model_t *m, const lindy_robot_params_t *p, const lindy_camera_t *believed,
                           const lindy_calib_plan_opts_t *o, uint64_t seed, lindy_calib_set_t *cand, lindy_calib_plan_t *out,
                           char *err, size_t errsz)
{
    memset(out, 0, sizeof *out);
    g_rng = seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL;
    if (!g_rng) g_rng = 1;
    cand->npose = 0;
    for (int tries = 0; cand->npose < o->ncand && tries < 50 * o->ncand; tries++) {
        lindy_real_t pose[LINDY_NPOSE] = { 0 };
        for (int i = 0; i < 3; i++) {
            const double mid = 0.5 * (p->work_min[i] + p->work_max[i]), half = 0.5 * o->box_frac * (p->work_max[i] - p->work_min[i]);
            pose[i] = (lindy_real_t)(mid + half * (2.0 * uniform01() - 1.0));
        }
        lindy_calib_pose_t *ps = &cand->pose[cand->npose];
        if (lindy_calib_pose_geometry(m, pose, ps) != LINDY_OK) {
            out->unreachable++;
            continue;
        }
        if (predict_pose(believed, o->margin_px, ps)) {
            out->unseen++;
            continue;
        }
        cand->npose++;
    }
    out->ncand = cand->npose;
    if (cand->npose < o->npose)
        return lindy_cfg_fail(err, errsz,
                              "only %d of the %d candidate poses are reachable and seen whole by the camera (%d unreachable, %d "
                              "imaging outside the sensor): fewer than the %d poses asked",
                              cand->npose, o->ncand, out->unreachable, out->unseen, o->npose);
    lindy_calib_selection_t sel;
    const int rc = lindy_calib_select(cand, o->npose, LINDY_CALIB_POINTS_B, 1e-9, &sel);
    if (rc != LINDY_OK)
        return lindy_cfg_fail(err, errsz, "choosing %d of %d candidate poses: %s (%s)", o->npose, cand->npose, lindy_calib_status_name(rc),
                              rc == LINDY_CALIB_ERR_IDENTICAL || rc == LINDY_CALIB_ERR_FEW_POSES
                                  ? "the candidates are not distinct poses: widen [calibration] box_frac"
                                  : "the candidates do not fix the camera: a degenerate set");
    out->nchosen = sel.n;
    out->cond = sel.cond[sel.n - 1];
    for (int i = 0; i < sel.n; i++) memcpy(out->pose[i], cand->pose[sel.idx[i]].pose, sizeof out->pose[i]);
    order_tour(p, out);
    return 0;
}

int lindy_calib_plan_trajectory(const lindy_calib_plan_t *plan, const lindy_robot_params_t *p, const lindy_calib_plan_opts_t *o,
                                char *buf, size_t bufsz)
{
    /* the double-S law's jerk-only case: four phases of t_j, distance 2 J t_j^3, peak speed J t_j^2 and acceleration J t_j;
     * the speed and acceleration limits sit above the peaks so that the jerk decides */
    const double d = LINDY_CALIB_HOLD_DTHETA_RAD, tj = 0.25 * o->hold_s, jt = d / (2.0 * tj * tj * tj);
    size_t n = 0;
    int w = snprintf(buf, bufsz,
                     "[trajectory]\ntype = waypoints\npeak_speed_mps = %.17g\npeak_accel_mps2 = %.17g\njerk_mps3 = %.17g\n"
                     "theta_speed_radps = %.17g\ntheta_accel_radps2 = %.17g\ntheta_jerk_radps3 = %.17g\nwaypoints = ",
                     o->speed_mps, o->accel_mps2, o->jerk_mps3, 1.5 * jt * tj * tj, 1.5 * jt * tj, jt);
    if (w < 0 || (size_t)w >= bufsz) return -1;
    n = (size_t)w;
    for (int i = 0; i < plan->nchosen; i++)
        for (int h = 0; h < 2; h++) {
            /* arrival and hold alternate theta between 0 and the hold's turn, so that no two points repeat */
            const double th = ((i + h) % 2) ? d : 0.0;
            w = snprintf(buf + n, bufsz - n, "%s%.9f %.9f %.9f %.9g", n > 0 && (i || h) ? ";" : "", plan->pose[i][0] - p->home[0],
                         plan->pose[i][1] - p->home[1], plan->pose[i][2] - p->home[2], th);
            if (w < 0 || (size_t)w >= bufsz - n) return -1;
            n += (size_t)w;
        }
    w = snprintf(buf + n, bufsz - n, "\n");
    if (w < 0 || (size_t)w >= bufsz - n) return -1;
    return 0;
}
