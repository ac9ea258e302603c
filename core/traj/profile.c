/* Rest-to-rest profiles, polyline paths and the thesis square (thesis 4.1.4). */
#include "profile.h"

#include "../lindy_vec.h"

//---------------------------------- 1-D profile ---------------------------------

static int check_limits(real_t vmax, real_t amax)
{
    if (!lindy_isfinite(vmax) || !lindy_isfinite(amax)) return LINDY_ERR_NONFINITE;
    if (!(vmax > 0) || !(amax > 0)) return LINDY_ERR_ARG;
    return LINDY_OK;
}

int lindy_traj_profile_init(lindy_traj_profile_t *p, real_t dist, real_t vmax, real_t amax)
{
    if (!p) return LINDY_ERR_ARG;
    if (!lindy_isfinite(dist)) return LINDY_ERR_NONFINITE;
    int rc = check_limits(vmax, amax);
    if (rc) return rc;
    if (dist < 0) return LINDY_ERR_ARG;

    /* The ramps alone cover vmax^2 / amax; written as vmax (vmax / amax) so
     * that a large vmax overflows towards the triangle, not to NaN. */
    real_t vpeak = vmax, t_flat = 0;
    if (dist >= vmax * (vmax / amax)) t_flat = dist / vmax - vmax / amax;
    else vpeak = LINDY_SQRT(dist * amax);
    real_t t_ramp = vpeak / amax;
    real_t t_end = 2 * t_ramp + t_flat;
    if (!lindy_isfinite(t_end)) return LINDY_ERR_ARG;

    p->dist_m = dist;
    p->amax = amax;
    p->vpeak = vpeak;
    p->t_ramp_s = t_ramp;
    p->t_flat_s = t_flat;
    p->t_end_s = t_end;
    return LINDY_OK;
}

static void set3(real_t r[3], real_t a, real_t b, real_t c)
{
    r[0] = a; r[1] = b; r[2] = c;
}

int lindy_traj_profile_eval(real_t sva[3], const lindy_traj_profile_t *p, real_t t)
{
    if (!sva || !p) return LINDY_ERR_ARG;
    if (isnan(t)) return LINDY_ERR_NONFINITE;
    real_t a = p->amax, tr = p->t_ramp_s, t_dec = p->t_ramp_s + p->t_flat_s;
    if (t < 0) {
        set3(sva, 0, 0, 0);
    } else if (t >= p->t_end_s) {
        set3(sva, p->dist_m, 0, 0);
    } else if (t < tr) {
        set3(sva, a * t * t / 2, a * t, a);
    } else if (t < t_dec) {
        set3(sva, a * tr * tr / 2 + p->vpeak * (t - tr), p->vpeak, 0);
    } else {
        /* measured back from the end so that s reaches dist exactly */
        real_t left = p->t_end_s - t;
        set3(sva, p->dist_m - a * left * left / 2, a * left, -a);
    }
    return LINDY_OK;
}

real_t lindy_traj_profile_duration(const lindy_traj_profile_t *p) { return p ? p->t_end_s : 0; }

//---------------------------------- half-cosine law ------------------------------

#define PI_R LINDY_R(3.14159265358979323846)

void lindy_traj_cosramp_set(lindy_traj_cosramp_t *p, real_t dist, real_t v, real_t t_ramp)
{
    p->dist_m = dist;
    p->v_mps = v;
    p->t_ramp_s = t_ramp;
    real_t flat = v > 0 ? dist / v - t_ramp : 0;
    p->t_flat_s = flat > 0 ? flat : 0;
    p->t_end_s = 2 * t_ramp + p->t_flat_s;
}

int lindy_traj_cosramp_init(lindy_traj_cosramp_t *p, real_t dist, real_t vmax, real_t amax)
{
    if (!p) return LINDY_ERR_ARG;
    if (!lindy_isfinite(dist)) return LINDY_ERR_NONFINITE;
    int rc = check_limits(vmax, amax);
    if (rc) return rc;
    if (dist < 0) return LINDY_ERR_ARG;
    if (dist == 0) {
        lindy_traj_cosramp_set(p, 0, 0, 0);
        return LINDY_OK;
    }
    /* the two ramps alone cover V T = pi V^2 / (2 amax); the peak acceleration
     * pi V / (2 T) equals amax */
    real_t v = LINDY_SQRT(2 * amax * dist / PI_R);
    if (!(v <= vmax)) v = vmax;
    real_t t_ramp = PI_R * v / (2 * amax);
    if (!lindy_isfinite(t_ramp) || !lindy_isfinite(dist / v)) return LINDY_ERR_ARG;
    lindy_traj_cosramp_set(p, dist, v, t_ramp);
    return LINDY_OK;
}

void lindy_traj_cosramp_eval(real_t sva[3], const lindy_traj_cosramp_t *p, real_t t)
{
    real_t v = p->v_mps, tr = p->t_ramp_s;
    if (t < 0 || p->t_end_s <= 0) {
        set3(sva, t < 0 ? 0 : p->dist_m, 0, 0);
    } else if (t >= p->t_end_s) {
        set3(sva, p->dist_m, 0, 0);
    } else if (t < tr) {
        real_t x = PI_R * t / tr;
        set3(sva, v / 2 * (t - tr / PI_R * LINDY_SIN(x)), v / 2 * (1 - LINDY_COS(x)), PI_R * v / (2 * tr) * LINDY_SIN(x));
    } else if (t < tr + p->t_flat_s) {
        set3(sva, v * tr / 2 + v * (t - tr), v, 0);
    } else {
        /* measured back from the end so that s reaches dist exactly */
        real_t left = p->t_end_s - t, x = PI_R * left / tr;
        set3(sva, p->dist_m - v / 2 * (left - tr / PI_R * LINDY_SIN(x)), v / 2 * (1 - LINDY_COS(x)),
             -PI_R * v / (2 * tr) * LINDY_SIN(x));
    }
}

//---------------------------------- polyline path -------------------------------

int lindy_traj_path_init(lindy_traj_path_t *path, const real_t *points, int npoint, real_t vmax, real_t amax)
{
    return lindy_traj_path_init_shaped(path, points, npoint, vmax, amax, LINDY_TRAJ_TRAPEZOID);
}

int lindy_traj_path_init_shaped(lindy_traj_path_t *path, const real_t *points, int npoint, real_t vmax, real_t amax,
                                lindy_traj_shape_t shape)
{
    if (!path) return LINDY_ERR_ARG;
    path->npoint = 0; /* unusable until every segment is accepted */
    if (!points || npoint < 2 || (shape != LINDY_TRAJ_TRAPEZOID && shape != LINDY_TRAJ_COSINE)) return LINDY_ERR_ARG;
    if (npoint > LINDY_TRAJ_MAX_CORNERS) return LINDY_ERR_CAPACITY;
    if (!lindy_allfinite(points, 3 * npoint)) return LINDY_ERR_NONFINITE;
    int rc = check_limits(vmax, amax);
    if (rc) return rc;

    real_t t = 0;
    for (int i = 0; i + 1 < npoint; i++) {
        real_t d[3];
        lindy_v3_sub(d, points + 3 * (i + 1), points + 3 * i);
        real_t len = lindy_v3_norm(d);
        if (shape == LINDY_TRAJ_COSINE) rc = lindy_traj_cosramp_init(&path->cseg[i], len, vmax, amax);
        else rc = lindy_traj_profile_init(&path->seg[i], len, vmax, amax);
        if (rc) return rc;
        lindy_v3_scl(path->dir + 3 * i, d, len > 0 ? 1 / len : 0);
        path->t_start_s[i] = t;
        t += shape == LINDY_TRAJ_COSINE ? path->cseg[i].t_end_s : path->seg[i].t_end_s;
    }
    lindy_copy(path->point, points, 3 * npoint);
    path->shape = shape;
    path->npoint = npoint;
    path->t_end_s = t;
    return LINDY_OK;
}

/** Last segment that has started at t (segments of zero duration are passed over). */
static int find_segment(const lindy_traj_path_t *path, real_t t)
{
    int i = 0;
    while (i + 2 < path->npoint && t >= path->t_start_s[i + 1]) i++;
    return i;
}

int lindy_traj_path_eval(real_t pos[3], real_t vel[3], real_t acc[3], const lindy_traj_path_t *path, real_t t)
{
    if (!pos || !path) return LINDY_ERR_ARG;
    if (path->npoint < 2 || path->npoint > LINDY_TRAJ_MAX_CORNERS) return LINDY_ERR_ARG;
    if (isnan(t)) return LINDY_ERR_NONFINITE;

    real_t sva[3] = { 0, 0, 0 };
    if (t >= path->t_end_s) {
        lindy_copy(pos, path->point + 3 * (path->npoint - 1), 3);
    } else {
        int i = find_segment(path, t);
        if (path->shape == LINDY_TRAJ_COSINE) lindy_traj_cosramp_eval(sva, &path->cseg[i], t - path->t_start_s[i]);
        else lindy_traj_profile_eval(sva, &path->seg[i], t - path->t_start_s[i]);
        lindy_copy(pos, path->point + 3 * i, 3);
        lindy_v3_addscl(pos, path->dir + 3 * i, sva[0]);
        if (vel) lindy_v3_scl(vel, path->dir + 3 * i, sva[1]);
        if (acc) lindy_v3_scl(acc, path->dir + 3 * i, sva[2]);
        return LINDY_OK;
    }
    if (vel) lindy_zero(vel, 3);
    if (acc) lindy_zero(acc, 3);
    return LINDY_OK;
}

real_t lindy_traj_path_duration(const lindy_traj_path_t *path) { return path ? path->t_end_s : 0; }

//---------------------------------- thesis square -------------------------------

int lindy_traj_square(lindy_traj_path_t *path, real_t side, real_t vmax, real_t amax, real_t rot_x_deg,
                      const real_t centre[3])
{
    return lindy_traj_square_shaped(path, side, vmax, amax, rot_x_deg, centre, LINDY_TRAJ_TRAPEZOID);
}

int lindy_traj_square_shaped(lindy_traj_path_t *path, real_t side, real_t vmax, real_t amax, real_t rot_x_deg,
                             const real_t centre[3], lindy_traj_shape_t shape)
{
    if (!path) return LINDY_ERR_ARG;
    path->npoint = 0;
    if (!centre) return LINDY_ERR_ARG;
    if (!lindy_isfinite(side) || !lindy_isfinite(rot_x_deg) || !lindy_allfinite(centre, 3)) return LINDY_ERR_NONFINITE;
    int rc = check_limits(vmax, amax);
    if (rc) return rc;
    if (!(side > 0)) return LINDY_ERR_ARG;

    /* thesis 4.1.4: the xy-plane square turned about x so that it spans all three axes */
    const real_t uv[5][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 }, { -1, -1 } };
    real_t rot = rot_x_deg * (LINDY_R(3.14159265358979323846) / 180);
    real_t c = LINDY_COS(rot), s = LINDY_SIN(rot), h = side / 2;
    real_t pts[3 * 5];
    for (int i = 0; i < 5; i++) {
        real_t u = h * uv[i][0], v = h * uv[i][1];
        lindy_v3_set(pts + 3 * i, centre[0] + u, centre[1] + c * v, centre[2] + s * v);
    }
    return lindy_traj_path_init_shaped(path, pts, 5, vmax, amax, shape);
}
