/* The scenario trajectory dispatcher (see traj.h). */
#include "traj.h"

#include "../lindy_vec.h"

#define PI_R LINDY_R(3.14159265358979323846)
#define STR_(x) #x
#define STR(x) STR_(x)

_Static_assert(5 * LINDY_TRAJ_SQUARE_MAX_PLANES + 1 <= LINDY_TRAJ_MAX_CORNERS,
               "the squares of one pass and the closing corner must fit one polyline path");
_Static_assert(LINDY_TRAJ_MAX_REPEAT <= LINDY_TRAJ_CIRCLE_MAX_REPEAT &&
                   LINDY_TRAJ_MAX_REPEAT <= LINDY_TRAJ_LISSAJOUS_MAX_REPEAT &&
                   LINDY_TRAJ_MAX_REPEAT <= LINDY_TRAJ_WAYPOINTS_MAX_REPEAT,
               "every type must accept the repeat the dispatcher accepts");

static int fail(const char **why, const char *reason)
{
    if (why) *why = reason;
    return LINDY_ERR_ARG;
}

//---------------------------------- names and defaults --------------------------

const char *lindy_traj_type_name(int type)
{
    switch (type) {
    case LINDY_TRAJ_TYPE_CIRCLE: return "circle";
    case LINDY_TRAJ_TYPE_HALFCIRCLE: return "halfcircle";
    case LINDY_TRAJ_TYPE_SQUARE: return "square";
    case LINDY_TRAJ_TYPE_LISSAJOUS: return "lissajous";
    case LINDY_TRAJ_TYPE_WAYPOINTS: return "waypoints";
    case LINDY_TRAJ_TYPE_HOLD: return "hold";
    default: return "unknown";
    }
}

int lindy_traj_type_from_name(const char *name)
{
    if (!name) return -1;
    for (int i = LINDY_TRAJ_TYPE_CIRCLE; i <= LINDY_TRAJ_TYPE_HOLD; i++)
        if (!strcmp(name, lindy_traj_type_name(i))) return i;
    return -1;
}

const char *lindy_traj_plane_name(int plane)
{
    switch (plane) {
    case LINDY_TRAJ_PLANE_XY: return "xy";
    case LINDY_TRAJ_PLANE_XZ: return "xz";
    case LINDY_TRAJ_PLANE_YZ: return "yz";
    default: return "unknown";
    }
}

int lindy_traj_plane_from_name(const char *name)
{
    if (!name) return -1;
    for (int i = LINDY_TRAJ_PLANE_XY; i <= LINDY_TRAJ_PLANE_YZ; i++)
        if (!strcmp(name, lindy_traj_plane_name(i))) return i;
    return -1;
}

void lindy_traj_spec_defaults(lindy_traj_spec_t *spec)
{
    if (!spec) return;
    memset(spec, 0, sizeof *spec);
    spec->type = LINDY_TRAJ_TYPE_CIRCLE;
    spec->size_m = LINDY_R(0.2);
    spec->nplane = 3;
    spec->plane[0] = LINDY_TRAJ_PLANE_XY;
    spec->plane[1] = LINDY_TRAJ_PLANE_XZ;
    spec->plane[2] = LINDY_TRAJ_PLANE_YZ;
    spec->peak_speed_mps = LINDY_R(2.0);
    spec->peak_accel_mps2 = LINDY_R(39.24);
    spec->freq_ratio[0] = 1;
    spec->freq_ratio[1] = 2;
    spec->repeat = 1;
    spec->jerk_mps3 = LINDY_R(3924.0);
    spec->theta_speed_radps = LINDY_R(10.0);
    spec->theta_accel_radps2 = LINDY_R(200.0);
    spec->theta_jerk_radps3 = LINDY_R(20000.0);
}

//---------------------------------- validation ----------------------------------

static int bad_limit(real_t v) { return !lindy_isfinite(v) || !(v > 0); }

static const char *check_reals(const lindy_traj_spec_t *s)
{
    if (!lindy_isfinite(s->size_m)) return "size_m: not finite";
    if (!(s->size_m > 0)) return "size_m: must be > 0";
    if (!lindy_isfinite(s->rotate_x_deg)) return "rotate_x_deg: not finite";
    if (!lindy_allfinite(s->offset_m, 3)) return "offset_m: not finite";
    if (!lindy_isfinite(s->theta_amp_rad)) return "theta_amp_rad: not finite";
    if (bad_limit(s->peak_speed_mps)) return "peak_speed_mps: must be finite and > 0";
    if (bad_limit(s->peak_accel_mps2)) return "peak_accel_mps2: must be finite and > 0";
    if (bad_limit(s->jerk_mps3)) return "jerk_mps3: must be finite and > 0";
    if (bad_limit(s->theta_speed_radps)) return "theta_speed_radps: must be finite and > 0";
    if (bad_limit(s->theta_accel_radps2)) return "theta_accel_radps2: must be finite and > 0";
    if (bad_limit(s->theta_jerk_radps3)) return "theta_jerk_radps3: must be finite and > 0";
    if (!lindy_isfinite(s->hold_s) || !(s->hold_s >= 0)) return "hold_s: must be finite and >= 0";
    return NULL;
}

static const char *check_lists(const lindy_traj_spec_t *s)
{
    if (s->nplane < 1) return "planes: none listed";
    if (s->nplane > LINDY_TRAJ_MAX_PLANES) return "planes: more than " STR(LINDY_TRAJ_MAX_PLANES);
    for (int i = 0; i < s->nplane; i++)
        if (s->plane[i] < LINDY_TRAJ_PLANE_XY || s->plane[i] > LINDY_TRAJ_PLANE_YZ) return "planes: unknown plane code";
    for (int i = 0; i < 2; i++)
        if (s->freq_ratio[i] < 1 || s->freq_ratio[i] > LINDY_TRAJ_LISSAJOUS_MAX_FREQ)
            return "freq_ratio: each term must be 1.." STR(LINDY_TRAJ_LISSAJOUS_MAX_FREQ);
    if (s->nwaypoint < 0) return "waypoints: negative count";
    if (s->nwaypoint > LINDY_TRAJ_MAX_WAYPOINTS) return "waypoints: more than " STR(LINDY_TRAJ_MAX_WAYPOINTS);
    for (int i = 0; i < s->nwaypoint; i++)
        if (!lindy_allfinite(s->waypoint[i], 4)) return "waypoints: a value is not finite";
    if (s->repeat < 1 || s->repeat > LINDY_TRAJ_MAX_REPEAT) return "repeat: must be 1.." STR(LINDY_TRAJ_MAX_REPEAT);
    return NULL;
}

static const char *check_spec(const lindy_traj_spec_t *s)
{
    if (s->type < LINDY_TRAJ_TYPE_CIRCLE || s->type > LINDY_TRAJ_TYPE_HOLD) return "type: unknown";
    const char *r = check_reals(s);
    if (!r) r = check_lists(s);
    if (r) return r;
    if (s->type == LINDY_TRAJ_TYPE_WAYPOINTS && s->nwaypoint < 2) return "waypoints: fewer than 2";
    if (s->type == LINDY_TRAJ_TYPE_SQUARE && s->nplane > LINDY_TRAJ_SQUARE_MAX_PLANES)
        return "planes: at most " STR(LINDY_TRAJ_SQUARE_MAX_PLANES) " for square";
    return NULL;
}

//---------------------------------- planning ------------------------------------

static int plan_circle(lindy_traj_t *tr, const lindy_traj_spec_t *s, const char **why)
{
    lindy_traj_circle_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.kind = s->type == LINDY_TRAJ_TYPE_HALFCIRCLE ? LINDY_TRAJ_CIRCLE_HALF : LINDY_TRAJ_CIRCLE_FULL;
    cfg.size_m = s->size_m;
    cfg.nplane = s->nplane;
    for (int i = 0; i < s->nplane; i++) cfg.plane[i] = s->plane[i];
    cfg.rotate_x_deg = s->rotate_x_deg;
    lindy_copy(cfg.offset_m, s->offset_m, 3);
    cfg.peak_speed_mps = s->peak_speed_mps;
    cfg.peak_accel_mps2 = s->peak_accel_mps2;
    cfg.theta_amp_rad = s->theta_amp_rad;
    cfg.repeat = s->repeat;
    if (lindy_traj_circle_init(&tr->u.circle, &cfg) != LINDY_OK)
        return fail(why, "circle: cannot be planned within the limits");
    /* the tool rotation bounds of circle.h against the theta limits */
    real_t amp = LINDY_FABS(s->theta_amp_rad), r = s->size_m / 2, v = tr->u.circle.pass[0].prof.v_mps;
    if (amp * v / r > s->theta_speed_radps)
        return fail(why, "theta_amp_rad: the circle turns faster than theta_speed_radps");
    if (amp * s->peak_accel_mps2 / r > s->theta_accel_radps2)
        return fail(why, "theta_amp_rad: the circle turns faster than theta_accel_radps2 allows");
    tr->t_end_s = lindy_traj_circle_duration(&tr->u.circle);
    return LINDY_OK;
}

/** In-plane axes (u, v) of a plane as indices 0 = x, 1 = y, 2 = z (as circle.h). */
static void plane_axes(int plane, int *u, int *v)
{
    *u = plane == LINDY_TRAJ_PLANE_YZ ? 1 : 0;
    *v = plane == LINDY_TRAJ_PLANE_XY ? 1 : 2;
}

/** Corners of one pass over several planes, each square as lindy_traj_square() lays it out. */
static int square_corners(real_t *pts, const lindy_traj_spec_t *s)
{
    const real_t uv[5][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 }, { -1, -1 } };
    real_t rot = s->rotate_x_deg * (PI_R / 180), cr = LINDY_COS(rot), sr = LINDY_SIN(rot), h = s->size_m / 2;
    const real_t *c = s->offset_m;
    int n = 0;
    for (int i = 0; i < s->nplane; i++) {
        int iu, iv;
        plane_axes(s->plane[i], &iu, &iv);
        for (int k = 0; k < 5; k++, n++) {
            real_t p[3] = { 0, 0, 0 };
            p[iu] = h * uv[k][0];
            p[iv] = h * uv[k][1];
            lindy_v3_set(pts + 3 * n, c[0] + p[0], c[1] + (cr * p[1] - sr * p[2]), c[2] + (sr * p[1] + cr * p[2]));
        }
    }
    lindy_copy(pts + 3 * n, pts, 3); /* back to the first corner: every pass is closed */
    return n + 1;
}

static int plan_square(lindy_traj_t *tr, const lindy_traj_spec_t *s, const char **why)
{
    int rc;
    if (s->nplane == 1 && s->plane[0] == LINDY_TRAJ_PLANE_XY) {
        /* the thesis square itself, exactly as profile.h and sim/traj_source.c build it */
        rc = lindy_traj_square_shaped(&tr->u.square, s->size_m, s->peak_speed_mps, s->peak_accel_mps2, s->rotate_x_deg,
                                      s->offset_m, LINDY_TRAJ_COSINE);
    } else {
        real_t pts[3 * LINDY_TRAJ_MAX_CORNERS];
        int n = square_corners(pts, s);
        rc = lindy_traj_path_init_shaped(&tr->u.square, pts, n, s->peak_speed_mps, s->peak_accel_mps2,
                                         LINDY_TRAJ_COSINE);
    }
    if (rc) return fail(why, "square: cannot be planned within the limits");
    real_t t_end = (real_t)s->repeat * lindy_traj_path_duration(&tr->u.square);
    if (!lindy_isfinite(t_end)) return fail(why, "square: duration overflows");
    tr->repeat = s->repeat;
    tr->t_end_s = t_end;
    return LINDY_OK;
}

static int plan_lissajous(lindy_traj_t *tr, const lindy_traj_spec_t *s, const char **why)
{
    lindy_traj_lissajous_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.size_m = s->size_m;
    cfg.freq_ratio[0] = s->freq_ratio[0];
    cfg.freq_ratio[1] = s->freq_ratio[1];
    cfg.rotate_x_deg = s->rotate_x_deg;
    lindy_copy(cfg.offset_m, s->offset_m, 3);
    cfg.peak_speed_mps = s->peak_speed_mps;
    cfg.peak_accel_mps2 = s->peak_accel_mps2;
    cfg.theta_amp_rad = s->theta_amp_rad;
    cfg.theta_speed_radps = s->theta_speed_radps;
    cfg.theta_accel_radps2 = s->theta_accel_radps2;
    cfg.repeat = s->repeat;
    int rc = lindy_traj_lissajous_init(&tr->u.lissajous, &cfg, why);
    if (rc) return rc;
    tr->t_end_s = lindy_traj_lissajous_duration(&tr->u.lissajous);
    return LINDY_OK;
}

static int plan_waypoints(lindy_traj_t *tr, const lindy_traj_spec_t *s, const char **why)
{
    lindy_traj_waypoints_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.npoint = s->nwaypoint;
    for (int i = 0; i < s->nwaypoint; i++) lindy_copy(cfg.point[i], s->waypoint[i], 4);
    cfg.rotate_x_deg = s->rotate_x_deg;
    lindy_copy(cfg.offset_m, s->offset_m, 3);
    cfg.peak_speed_mps = s->peak_speed_mps;
    cfg.peak_accel_mps2 = s->peak_accel_mps2;
    cfg.jerk_mps3 = s->jerk_mps3;
    cfg.theta_speed_radps = s->theta_speed_radps;
    cfg.theta_accel_radps2 = s->theta_accel_radps2;
    cfg.theta_jerk_radps3 = s->theta_jerk_radps3;
    cfg.repeat = s->repeat;
    int rc = lindy_traj_waypoints_init(&tr->u.waypoints, &cfg, why);
    if (rc) return rc;
    tr->t_end_s = lindy_traj_waypoints_duration(&tr->u.waypoints);
    return LINDY_OK;
}

int lindy_traj_init(lindy_traj_t *traj, const lindy_traj_spec_t *spec, const real_t home[4], const char **why)
{
    if (!traj) return fail(why, "trajectory: NULL argument");
    traj->type = -1; /* unusable until the whole motion is planned */
    if (!spec || !home) return fail(why, "trajectory: NULL argument");
    if (!lindy_allfinite(home, 4)) return fail(why, "home pose: not finite");
    const char *reason = check_spec(spec);
    if (reason) return fail(why, reason);

    lindy_copy(traj->home, home, 4);
    lindy_copy(traj->hold, spec->offset_m, 3);
    traj->repeat = spec->repeat;
    traj->t_end_s = 0;
    int rc = LINDY_OK;
    switch (spec->type) {
    case LINDY_TRAJ_TYPE_CIRCLE:
    case LINDY_TRAJ_TYPE_HALFCIRCLE: rc = plan_circle(traj, spec, why); break;
    case LINDY_TRAJ_TYPE_SQUARE: rc = plan_square(traj, spec, why); break;
    case LINDY_TRAJ_TYPE_LISSAJOUS: rc = plan_lissajous(traj, spec, why); break;
    case LINDY_TRAJ_TYPE_WAYPOINTS: rc = plan_waypoints(traj, spec, why); break;
    default: traj->t_end_s = spec->hold_s; break; /* hold */
    }
    if (rc) return rc;
    traj->type = spec->type;
    if (why) *why = "ok";
    return LINDY_OK;
}

//---------------------------------- eval ----------------------------------------

/** The closed square path played repeat times. */
static int square_eval(real_t p[4], real_t v[4], real_t a[4], const lindy_traj_t *tr, real_t t)
{
    real_t period = lindy_traj_path_duration(&tr->u.square), u = t;
    if (tr->repeat > 1 && t >= period && t < tr->t_end_s) {
        int k = (int)(t / period); /* t < t_end, so k stays within about repeat */
        if (k > tr->repeat - 1) k = tr->repeat - 1;
        u = t - (real_t)k * period;
        if (u < 0 && k > 0) u += period;
    }
    p[3] = v[3] = a[3] = 0;
    return lindy_traj_path_eval(p, v, a, &tr->u.square, u);
}

int lindy_traj_eval(const lindy_traj_t *traj, real_t t, real_t x[4], real_t xd[4], real_t xdd[4])
{
    if (!traj || !x) return LINDY_ERR_ARG;
    if (traj->type < LINDY_TRAJ_TYPE_CIRCLE || traj->type > LINDY_TRAJ_TYPE_HOLD) return LINDY_ERR_ARG;
    if (isnan(t)) return LINDY_ERR_NONFINITE;

    real_t p[4] = { 0, 0, 0, 0 }, v[4] = { 0, 0, 0, 0 }, a[4] = { 0, 0, 0, 0 };
    int rc = LINDY_OK;
    switch (traj->type) {
    case LINDY_TRAJ_TYPE_CIRCLE:
    case LINDY_TRAJ_TYPE_HALFCIRCLE: rc = lindy_traj_circle_eval(p, v, a, &traj->u.circle, t); break;
    case LINDY_TRAJ_TYPE_SQUARE: rc = square_eval(p, v, a, traj, t); break;
    case LINDY_TRAJ_TYPE_LISSAJOUS: rc = lindy_traj_lissajous_eval(p, v, a, &traj->u.lissajous, t); break;
    case LINDY_TRAJ_TYPE_WAYPOINTS: rc = lindy_traj_waypoints_eval(p, v, a, &traj->u.waypoints, t); break;
    default: lindy_copy(p, traj->hold, 3); break; /* hold */
    }
    if (rc) return rc;
    for (int j = 0; j < 4; j++) x[j] = traj->home[j] + p[j];
    if (xd) lindy_copy(xd, v, 4);
    if (xdd) lindy_copy(xdd, a, 4);
    return LINDY_OK;
}

real_t lindy_traj_duration(const lindy_traj_t *traj)
{
    if (!traj || traj->type < LINDY_TRAJ_TYPE_CIRCLE || traj->type > LINDY_TRAJ_TYPE_HOLD) return 0;
    return traj->t_end_s;
}
