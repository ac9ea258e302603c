/* Circle and half-circle test motions (thesis 3.2.3.3 and 3.3.4).
 *
 * Acceleration bound on an arc of radius r. On a ramp put q = (1 - cos x) / 2
 * with x = pi t / T, so q runs over [0, 1]. Then s-dot = V q and
 * s-ddot = alpha A sin x = 2 alpha A sqrt(q (1 - q)) with alpha = pi V / (2 T A),
 * and the total acceleration relative to A = peak_accel is
 *     f(q) = (a / A)^2 = 4 alpha^2 q (1 - q) + beta^2 q^4,  beta = V^2 / (r A).
 * For a given V, alpha is the largest value with f(q_i) <= 1 - m on the grid
 * q_i = i / N. Since alpha, beta <= 1, |f''| = |12 beta^2 q^2 - 8 alpha^2| <= 12,
 * so between two grid points f exceeds the larger of its end values by at most
 * 12 (1 / N)^2 / 8 = m, and f <= 1 on the whole ramp; at cruise f = beta^2,
 * which the cap V^2 <= (1 - m) r A keeps below 1 - m as well. The ramp's
 * tangential acceleration fades as its speed reaches V, so V can sit at the
 * centripetal cap: for the thesis case alpha = 0.9501 at V = 1.98089 m/s.
 * V is then the value on a grid up to the cap that gives the shortest arc
 * L / V + T (the top of the grid for the thesis case).
 */
#include "circle.h"

#include "../lindy_vec.h"

#define PI_R LINDY_R(3.14159265358979323846)
#define QGRID 256 /* N above, even so that q = 1/2 is on the grid */
#define VGRID 32  /* cruise speeds tried on an arc */

/** m above: the grid's allowance for f between its points. */
static real_t grid_margin(void) { return LINDY_R(1.5) / ((real_t)QGRID * (real_t)QGRID); }

//---------------------------------- arc law -------------------------------------

/** Largest alpha with f(q_i) <= 1 - m on the grid for this beta (0 if none). */
static real_t arc_alpha(real_t beta)
{
    real_t lim = 1 - grid_margin(), best = 1;
    for (int i = 1; i < QGRID; i++) {
        real_t q = (real_t)i / (real_t)QGRID, q2 = q * q;
        real_t h = (lim - beta * beta * q2 * q2) / (4 * q * (1 - q));
        if (h < best) best = h;
    }
    return best > 0 ? LINDY_SQRT(best) : 0;
}

/** Shortest arc of length len and radius r within vmax and amax. */
static int arc_plan(lindy_traj_cosramp_t *p, real_t r, real_t len, real_t vmax, real_t amax)
{
    real_t lim = 1 - grid_margin(), root = LINDY_SQRT(r * amax);
    real_t vcap = LINDY_SQRT(lim) * root;
    if (!(vcap <= vmax)) vcap = vmax;
    real_t best_t = 0, best_v = 0, best_ramp = 0;
    for (int j = 1; j <= VGRID; j++) {
        real_t v = vcap * ((real_t)j / (real_t)VGRID), w = v / root;
        real_t beta = w * w > lim ? lim : w * w;
        real_t alpha = arc_alpha(beta);
        if (!(alpha > 0)) continue;
        real_t ramp = PI_R * v / (2 * alpha * amax);
        if (!(v * ramp <= len)) continue; /* the ramps alone would overshoot the arc */
        real_t dur = len / v + ramp;
        if (lindy_isfinite(dur) && (best_v == 0 || dur < best_t)) {
            best_t = dur;
            best_v = v;
            best_ramp = ramp;
        }
    }
    if (!(best_v > 0) || !lindy_isfinite(best_ramp)) return LINDY_ERR_ARG;
    lindy_traj_cosramp_set(p, len, best_v, best_ramp);
    return LINDY_OK;
}

//---------------------------------- geometry ------------------------------------

/** In-plane axes (u, v) of a plane as axis indices 0 = x, 1 = y, 2 = z. */
static void plane_axes(int plane, int *u, int *v)
{
    *u = plane == LINDY_TRAJ_PLANE_YZ ? 1 : 0;
    *v = plane == LINDY_TRAJ_PLANE_XY ? 1 : 2;
}

/** Axis point of quarter k of a plane: axis index and sign. */
static void quarter_point(int plane, int k, int *axis, int *sign)
{
    int u, v;
    plane_axes(plane, &u, &v);
    *axis = (k & 1) ? v : u;
    *sign = k < 2 ? 1 : -1;
}

static int on_plane(int plane, int axis)
{
    int u, v;
    plane_axes(plane, &u, &v);
    return axis == u || axis == v;
}

/**
 * Start quarter of an arc, by the rule in circle.h. from_axis < 0 stands for
 * the centre; next < 0 for no next arc. Distances between axis points come in
 * three sizes: 0 (same point), r sqrt 2 (other axis), 2 r (opposite point).
 */
static int pick_quarter(int plane, int from_axis, int from_sign, int next)
{
    int best_k = 0, best_score = 1 << 20;
    for (int k = 0; k < 4; k++) {
        int axis, sign;
        quarter_point(plane, k, &axis, &sign);
        int dist = from_axis < 0 || axis != from_axis ? 1 : (sign == from_sign ? 0 : 2);
        /* a full or a half arc ends on the axis it started on */
        int miss = next >= 0 && !on_plane(next, axis);
        int score = 2 * dist + miss;
        if (score < best_score) {
            best_score = score;
            best_k = k;
        }
    }
    return best_k;
}

/** Unit axis vector sign e_axis turned by the rotation about x (cos cr, sin sr). */
static void axis_rotated(real_t r[3], int axis, int sign, real_t cr, real_t sr)
{
    real_t e[3] = { 0, 0, 0 };
    e[axis] = (real_t)sign;
    lindy_v3_set(r, e[0], cr * e[1] - sr * e[2], sr * e[1] + cr * e[2]);
}

static void line_seg(lindy_traj_circle_seg_t *s, const real_t from[3], const real_t to[3], real_t vmax, real_t amax)
{
    real_t d[3];
    lindy_v3_sub(d, to, from);
    real_t len = lindy_v3_norm(d);
    s->is_arc = 0;
    lindy_copy(s->p0, from, 3);
    lindy_v3_scl(s->a, d, len > 0 ? 1 / len : 0);
    lindy_zero(s->b, 3);
    s->radius_m = 0;
    s->t_start_s = 0;
    /* vmax and amax were validated by the caller; len >= 0 */
    (void)lindy_traj_cosramp_init(&s->prof, len, vmax, amax);
}

//---------------------------------- init ----------------------------------------

static int check_cfg(const lindy_traj_circle_cfg_t *cfg)
{
    if (!lindy_isfinite(cfg->size_m) || !lindy_isfinite(cfg->rotate_x_deg) || !lindy_allfinite(cfg->offset_m, 3) ||
        !lindy_isfinite(cfg->peak_speed_mps) || !lindy_isfinite(cfg->peak_accel_mps2) ||
        !lindy_isfinite(cfg->theta_amp_rad))
        return LINDY_ERR_NONFINITE;
    if (cfg->kind != LINDY_TRAJ_CIRCLE_FULL && cfg->kind != LINDY_TRAJ_CIRCLE_HALF) return LINDY_ERR_ARG;
    if (!(cfg->size_m > 0) || !(cfg->peak_speed_mps > 0) || !(cfg->peak_accel_mps2 > 0)) return LINDY_ERR_ARG;
    if (cfg->nplane < 1) return LINDY_ERR_ARG;
    if (cfg->nplane > LINDY_TRAJ_CIRCLE_MAX_PLANES) return LINDY_ERR_CAPACITY;
    for (int i = 0; i < cfg->nplane; i++)
        if (cfg->plane[i] != LINDY_TRAJ_PLANE_XY && cfg->plane[i] != LINDY_TRAJ_PLANE_XZ &&
            cfg->plane[i] != LINDY_TRAJ_PLANE_YZ)
            return LINDY_ERR_ARG;
    if (cfg->repeat < 1) return LINDY_ERR_ARG;
    if (cfg->repeat > LINDY_TRAJ_CIRCLE_MAX_REPEAT) return LINDY_ERR_CAPACITY;
    return LINDY_OK;
}

int lindy_traj_circle_init(lindy_traj_circle_t *c, const lindy_traj_circle_cfg_t *cfg)
{
    if (!c) return LINDY_ERR_ARG;
    c->nseg = 0; /* unusable until the whole motion is planned */
    if (!cfg) return LINDY_ERR_ARG;
    int rc = check_cfg(cfg);
    if (rc) return rc;

    int n = cfg->nplane, half = cfg->kind == LINDY_TRAJ_CIRCLE_HALF;
    /* speeds and the lines' acceleration keep the arcs' margin m, so that
     * rounding cannot lift a sample above a peak */
    real_t r = cfg->size_m / 2, amax = cfg->peak_accel_mps2;
    real_t vmax = cfg->peak_speed_mps * (1 - grid_margin()), aline = amax * (1 - grid_margin());
    lindy_traj_cosramp_t arc;
    rc = arc_plan(&arc, r, r * (half ? PI_R : 2 * PI_R), vmax, amax);
    if (rc) return rc;

    real_t rot = cfg->rotate_x_deg * (PI_R / 180), cr = LINDY_COS(rot), sr = LINDY_SIN(rot);
    const real_t *ctr = cfg->offset_m;
    real_t here[3], first[3], t = 0;
    int from_axis = -1, from_sign = 0;
    lindy_copy(here, ctr, 3);
    for (int i = 0; i < n; i++) {
        int next = i + 1 < n ? cfg->plane[i + 1] : (cfg->repeat > 1 ? cfg->plane[0] : -1);
        int k = pick_quarter(cfg->plane[i], from_axis, from_sign, next), axis, sign, axis_b, sign_b;
        quarter_point(cfg->plane[i], k, &axis, &sign);
        quarter_point(cfg->plane[i], (k + 1) & 3, &axis_b, &sign_b);
        lindy_traj_circle_seg_t *s = &c->pass[2 * i];
        s->is_arc = 1;
        lindy_copy(s->p0, ctr, 3);
        axis_rotated(s->a, axis, sign, cr, sr);
        axis_rotated(s->b, axis_b, sign_b, cr, sr);
        s->radius_m = r;
        s->prof = arc;
        real_t start[3];
        lindy_copy(start, ctr, 3);
        lindy_v3_addscl(start, s->a, r);
        lindy_traj_circle_seg_t *join = i == 0 ? &c->approach : &c->pass[2 * i - 1];
        line_seg(join, here, start, vmax, aline);
        join->t_start_s = t;
        if (i > 0) t += join->prof.t_end_s;
        s->t_start_s = t;
        t += arc.t_end_s;
        if (i == 0) lindy_copy(first, start, 3);
        /* the end, on the same axis: the start again, or its opposite */
        lindy_copy(here, ctr, 3);
        lindy_v3_addscl(here, s->a, half ? -r : r);
        from_axis = axis;
        from_sign = half ? -sign : sign;
    }
    c->approach.t_start_s = 0;
    line_seg(&c->wrap, here, first, vmax, aline);
    line_seg(&c->ret, here, ctr, vmax, aline);

    real_t t_end = c->approach.prof.t_end_s + cfg->repeat * t + (cfg->repeat - 1) * c->wrap.prof.t_end_s +
                   c->ret.prof.t_end_s;
    if (!lindy_isfinite(t_end)) return LINDY_ERR_ARG;
    c->repeat = cfg->repeat;
    c->theta_amp_rad = cfg->theta_amp_rad;
    lindy_copy(c->centre, ctr, 3);
    c->t_pass_s = t;
    c->t_end_s = t_end;
    c->nseg = 2 * n - 1;
    return LINDY_OK;
}

//---------------------------------- eval ----------------------------------------

static void seg_eval(real_t x[4], real_t v[4], real_t a[4], const lindy_traj_circle_seg_t *s, real_t amp, real_t t)
{
    real_t sva[3];
    lindy_traj_cosramp_eval(sva, &s->prof, t);
    if (!s->is_arc) {
        lindy_copy(x, s->p0, 3);
        lindy_v3_addscl(x, s->a, sva[0]);
        lindy_v3_scl(v, s->a, sva[1]);
        lindy_v3_scl(a, s->a, sva[2]);
        x[3] = v[3] = a[3] = 0;
        return;
    }
    real_t r = s->radius_m, phi = sva[0] / r, cp = LINDY_COS(phi), sp = LINDY_SIN(phi);
    real_t w = sva[1] / r, wd = sva[2] / r; /* phi-dot, phi-ddot */
    real_t radial[3], tangent[3];
    lindy_v3_scl(radial, s->a, cp);
    lindy_v3_addscl(radial, s->b, sp);
    lindy_v3_scl(tangent, s->a, -sp);
    lindy_v3_addscl(tangent, s->b, cp);
    lindy_copy(x, s->p0, 3);
    lindy_v3_addscl(x, radial, r);
    lindy_v3_scl(v, tangent, sva[1]);
    lindy_v3_scl(a, tangent, sva[2]);
    lindy_v3_addscl(a, radial, -sva[1] * w);
    x[3] = amp * sp;
    v[3] = amp * cp * w;
    a[3] = amp * (cp * wd - sp * w * w);
}

/** Segment playing at t and the time within it. */
static const lindy_traj_circle_seg_t *find_seg(const lindy_traj_circle_t *c, real_t t, real_t *local)
{
    real_t tau = t - c->approach.prof.t_end_s;
    if (tau < 0) {
        *local = t;
        return &c->approach;
    }
    real_t period = c->t_pass_s + c->wrap.prof.t_end_s;
    int p = (int)(tau / period); /* tau < t_end, so p stays within about repeat */
    if (p > c->repeat - 1) p = c->repeat - 1;
    real_t u = tau - (real_t)p * period;
    if (u < 0 && p > 0) {
        p--;
        u += period;
    }
    if (u >= c->t_pass_s) {
        *local = u - c->t_pass_s;
        return p < c->repeat - 1 ? &c->wrap : &c->ret;
    }
    /* last segment that has started: joins of zero duration are passed over */
    int i = 0;
    while (i + 1 < c->nseg && u >= c->pass[i + 1].t_start_s) i++;
    *local = u - c->pass[i].t_start_s;
    return &c->pass[i];
}

int lindy_traj_circle_eval(real_t pose[4], real_t vel[4], real_t acc[4], const lindy_traj_circle_t *c, real_t t)
{
    if (!pose || !c) return LINDY_ERR_ARG;
    if (c->nseg < 1 || c->nseg > 2 * LINDY_TRAJ_CIRCLE_MAX_PLANES - 1) return LINDY_ERR_ARG;
    if (isnan(t)) return LINDY_ERR_NONFINITE;

    real_t x[4], v[4], a[4];
    if (t >= c->t_end_s) {
        lindy_copy(x, c->centre, 3);
        x[3] = 0;
        lindy_zero(v, 4);
        lindy_zero(a, 4);
    } else {
        real_t local;
        const lindy_traj_circle_seg_t *s = find_seg(c, t < 0 ? 0 : t, &local);
        seg_eval(x, v, a, s, c->theta_amp_rad, local);
    }
    lindy_copy(pose, x, 4);
    if (vel) lindy_copy(vel, v, 4);
    if (acc) lindy_copy(acc, a, 4);
    return LINDY_OK;
}

real_t lindy_traj_circle_duration(const lindy_traj_circle_t *c) { return c && c->nseg > 0 ? c->t_end_s : 0; }
