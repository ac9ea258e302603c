/* Jerk-limited waypoint paths (see waypoints.h).
 *
 * Double-S closed form, rest to rest over D with limits V, A, J. The
 * acceleration half lasts t_a: a jerk phase of t_j = a_p / J, a_p held for
 * t_a - 2 t_j, a jerk phase back to 0; it ends at v_p = a_p (t_a - t_j) and,
 * being symmetric about its middle, covers v_p t_a / 2. The deceleration
 * mirrors it, so D = v_p t_a + v_p t_flat. Three cases:
 *  1. V is reached. If V / A >= A / J, A is reached too (t_j = A / J,
 *     t_a = t_j + V / A); otherwise the acceleration peaks at sqrt(V J)
 *     (t_j = sqrt(V / J), t_a = 2 t_j). Valid when D >= V t_a; then
 *     t_flat = D / v_p - t_a.
 *  2. V is not reached but A is: t_flat = 0 and D = A (t_a - t_j) t_a with
 *     t_j = A / J, so t_a = (t_j + sqrt(t_j^2 + 4 D / A)) / 2. Valid when
 *     t_a >= 2 t_j, i.e. D >= 2 A t_j^2, and only if V / A >= A / J (else
 *     reaching A would already exceed V).
 *  3. Neither: t_a = 2 t_j and D = 2 J t_j^3, t_j = cbrt(D / (2 J)).
 * In cases 2 and 3 D < V t_a of case 1, which keeps v_p < V and a_p < A.
 * Comparisons are written as ratios (V / A against A / J, D against
 * 2 A t_j t_j) so that the huge normalised limits of a very short segment
 * cannot overflow.
 */
#include "waypoints.h"

#include "../lindy_vec.h"

#ifdef LINDY_REAL_FLOAT
#define CBRT_R cbrtf
#else
#define CBRT_R cbrt
#endif

#define PI_R LINDY_R(3.14159265358979323846)
#define STR_(x) #x
#define STR(x) STR_(x)

/** Limits are planned this far below the given values (see waypoints.h). */
static real_t limit_scale(void) { return 1 - 8 * LINDY_REAL_EPS; }

//---------------------------------- double-S law ---------------------------------

int lindy_traj_scurve_init(lindy_traj_scurve_t *p, real_t dist, real_t vmax, real_t amax, real_t jmax)
{
    if (!p) return LINDY_ERR_ARG;
    if (!lindy_isfinite(dist) || !lindy_isfinite(vmax) || !lindy_isfinite(amax) || !lindy_isfinite(jmax))
        return LINDY_ERR_NONFINITE;
    if (!(dist >= 0) || !(vmax > 0) || !(amax > 0) || !(jmax > 0)) return LINDY_ERR_ARG;
    lindy_traj_scurve_t s = { dist, jmax, 0, 0, 0, 0, 0, 0 };
    if (dist > 0) {
        int reach_a = vmax / amax >= amax / jmax;
        real_t tj = reach_a ? amax / jmax : LINDY_SQRT(vmax / jmax);
        real_t ta = reach_a ? tj + vmax / amax : 2 * tj;
        real_t tv = 0;
        if (dist >= vmax * ta) { /* case 1 */
            real_t vp = jmax * tj * (ta - tj);
            tv = dist / vp - ta;
            if (!(tv > 0)) tv = 0;
        } else {
            tj = amax / jmax;
            if (reach_a && dist >= 2 * amax * tj * tj) { /* case 2 */
                ta = (tj + LINDY_SQRT(tj * tj + 4 * (dist / amax))) / 2;
            } else { /* case 3 */
                tj = CBRT_R(dist / (2 * jmax));
                ta = 2 * tj;
            }
        }
        s.t_jerk_s = tj;
        s.t_acc_s = ta;
        s.t_flat_s = tv;
        s.a_peak = jmax * tj;
        s.v_peak = s.a_peak * (ta - tj);
        s.t_end_s = 2 * ta + tv;
        if (!lindy_isfinite(s.t_end_s) || !lindy_isfinite(s.v_peak) || !(s.t_end_s > 0)) return LINDY_ERR_ARG;
    }
    *p = s;
    return LINDY_OK;
}

static void set4(real_t r[4], real_t a, real_t b, real_t c, real_t d)
{
    r[0] = a; r[1] = b; r[2] = c; r[3] = d;
}

/** The acceleration half at u in [0, t_acc]: s, s-dot, s-ddot, s-dddot. */
static void accel_half(real_t o[4], const lindy_traj_scurve_t *p, real_t u)
{
    real_t j = p->jerk, tj = p->t_jerk_s, ta = p->t_acc_s, ap = p->a_peak, vp = p->v_peak;
    if (u < tj) {
        set4(o, j * u * u * u / 6, j * u * u / 2, j * u, j);
    } else if (u < ta - tj) {
        set4(o, ap / 2 * (u * u - tj * u + tj * tj / 3), ap * (u - tj / 2), ap, 0);
    } else {
        real_t r = ta - u; /* from the end of the half, so that v_p is met exactly */
        set4(o, vp * ta / 2 - vp * r + j * r * r * r / 6, vp - j * r * r / 2, j * r, -j);
    }
}

/**
 * The law at t. In the deceleration half o[0] is the distance left to D and
 * the result is 1, so that a path can measure it back from its end point;
 * otherwise o[0] is s and the result 0.
 */
static int law_eval(real_t o[4], const lindy_traj_scurve_t *p, real_t t)
{
    real_t ta = p->t_acc_s;
    if (!(t > 0)) {
        set4(o, 0, 0, 0, 0);
        return 0;
    }
    if (t >= p->t_end_s) {
        set4(o, 0, 0, 0, 0);
        return 1;
    }
    if (t < ta) {
        accel_half(o, p, t);
        return 0;
    }
    if (t < ta + p->t_flat_s) {
        set4(o, p->v_peak * ta / 2 + p->v_peak * (t - ta), p->v_peak, 0, 0);
        return 0;
    }
    accel_half(o, p, p->t_end_s - t);
    o[2] = -o[2]; /* time reversal: s-dot and s-dddot keep their sign */
    return 1;
}

void lindy_traj_scurve_eval(real_t sva[4], const lindy_traj_scurve_t *p, real_t t)
{
    real_t o[4];
    if (law_eval(o, p, t)) o[0] = p->dist - o[0];
    lindy_copy(sva, o, 4);
}

//---------------------------------- planning ------------------------------------

static int fail(const char **why, const char *reason)
{
    if (why) *why = reason;
    return LINDY_ERR_ARG;
}

static const char *check_limits(const lindy_traj_waypoints_cfg_t *cfg)
{
    const real_t lim[6] = { cfg->peak_speed_mps,    cfg->peak_accel_mps2,    cfg->jerk_mps3,
                            cfg->theta_speed_radps, cfg->theta_accel_radps2, cfg->theta_jerk_radps3 };
    if (!lindy_allfinite(lim, 6)) return "waypoints: a speed, acceleration or jerk limit is not finite";
    if (!(cfg->peak_speed_mps > 0)) return "peak_speed_mps: must be > 0";
    if (!(cfg->peak_accel_mps2 > 0)) return "peak_accel_mps2: must be > 0";
    if (!(cfg->jerk_mps3 > 0)) return "jerk_mps3: must be > 0";
    if (!(cfg->theta_speed_radps > 0)) return "theta_speed_radps: must be > 0";
    if (!(cfg->theta_accel_radps2 > 0)) return "theta_accel_radps2: must be > 0";
    if (!(cfg->theta_jerk_radps3 > 0)) return "theta_jerk_radps3: must be > 0";
    return NULL;
}

static const char *check_cfg(const lindy_traj_waypoints_cfg_t *cfg)
{
    if (cfg->npoint < 2) return "waypoints: fewer than 2";
    if (cfg->npoint > LINDY_TRAJ_MAX_WAYPOINTS) return "waypoints: more than " STR(LINDY_TRAJ_MAX_WAYPOINTS);
    for (int i = 0; i < cfg->npoint; i++)
        if (!lindy_allfinite(cfg->point[i], 4)) return "waypoints: a value is not finite";
    if (!lindy_isfinite(cfg->rotate_x_deg)) return "rotate_x_deg: not finite";
    if (!lindy_allfinite(cfg->offset_m, 3)) return "offset_m: not finite";
    const char *r = check_limits(cfg);
    if (r) return r;
    if (cfg->repeat < 1) return "repeat: must be >= 1";
    if (cfg->repeat > LINDY_TRAJ_WAYPOINTS_MAX_REPEAT) return "repeat: more than " STR(LINDY_TRAJ_WAYPOINTS_MAX_REPEAT);
    return NULL;
}

/** min(lim_e / len_e, lim_th / len_th) over the axes that move (len > 0). */
static real_t seg_limit(real_t lim_e, real_t len_e, real_t lim_th, real_t len_th)
{
    real_t s = limit_scale(), r = len_e > 0 ? s * lim_e / len_e : -1;
    if (len_th > 0) {
        real_t rt = s * lim_th / len_th;
        if (r < 0 || rt < r) r = rt;
    }
    return r;
}

/** Plans the segment from -> to; *empty = 1 (and LINDY_OK) when it has zero length. */
static int seg_plan(lindy_traj_wp_seg_t *s, const real_t from[4], const real_t to[4],
                    const lindy_traj_waypoints_cfg_t *cfg, int *empty)
{
    real_t d[4];
    for (int k = 0; k < 4; k++) d[k] = to[k] - from[k];
    real_t le = lindy_v3_norm(d), lt = LINDY_FABS(d[3]);
    *empty = !(le > 0) && !(lt > 0);
    if (*empty) return LINDY_OK;
    real_t v = seg_limit(cfg->peak_speed_mps, le, cfg->theta_speed_radps, lt);
    real_t a = seg_limit(cfg->peak_accel_mps2, le, cfg->theta_accel_radps2, lt);
    real_t j = seg_limit(cfg->jerk_mps3, le, cfg->theta_jerk_radps3, lt);
    int rc = lindy_traj_scurve_init(&s->law, 1, v, a, j);
    if (rc) return rc;
    lindy_copy(s->p0, from, 4);
    lindy_copy(s->p1, to, 4);
    lindy_copy(s->d, d, 4);
    s->t_start_s = 0;
    return LINDY_OK;
}

/** Point i turned about x through c = offset: c + R_x(rot) p, theta unchanged. */
static void place(real_t r[4], const lindy_traj_waypoints_cfg_t *cfg, int i, real_t cr, real_t sr)
{
    const real_t *p = cfg->point[i], *c = cfg->offset_m;
    lindy_v3_set(r, c[0] + p[0], c[1] + (cr * p[1] - sr * p[2]), c[2] + (sr * p[1] + cr * p[2]));
    r[3] = p[3];
}

int lindy_traj_waypoints_init(lindy_traj_waypoints_t *w, const lindy_traj_waypoints_cfg_t *cfg, const char **why)
{
    if (!w) return fail(why, "waypoints: NULL argument");
    w->nseg = 0; /* unusable until the whole path is planned */
    if (!cfg) return fail(why, "waypoints: NULL argument");
    const char *reason = check_cfg(cfg);
    if (reason) return fail(why, reason);

    real_t rot = cfg->rotate_x_deg * (PI_R / 180), cr = LINDY_COS(rot), sr = LINDY_SIN(rot);
    real_t here[4], next[4], t = 0;
    int n = 0, empty;
    place(here, cfg, 0, cr, sr);
    lindy_copy(w->start, here, 4);
    for (int i = 1; i < cfg->npoint; i++) {
        place(next, cfg, i, cr, sr);
        if (seg_plan(&w->seg[n], here, next, cfg, &empty)) return fail(why, "waypoints: a segment cannot be planned");
        if (!empty) {
            w->seg[n].t_start_s = t;
            t += w->seg[n].law.t_end_s;
            n++;
        }
        lindy_copy(here, next, 4);
    }
    if (n == 0) return fail(why, "waypoints: all points coincide (no motion)");
    lindy_copy(w->end, here, 4);
    if (seg_plan(&w->ret, here, w->start, cfg, &empty)) return fail(why, "waypoints: a segment cannot be planned");
    real_t t_ret = empty ? 0 : w->ret.law.t_end_s;
    if (empty) {
        lindy_copy(w->ret.p0, here, 4);
        lindy_copy(w->ret.p1, here, 4);
        lindy_zero(w->ret.d, 4);
        (void)lindy_traj_scurve_init(&w->ret.law, 0, 1, 1, 1);
    }
    w->ret.t_start_s = 0;
    real_t t_end = (real_t)cfg->repeat * t + (real_t)(cfg->repeat - 1) * t_ret;
    if (!lindy_isfinite(t_end)) return fail(why, "waypoints: duration overflows");
    w->repeat = cfg->repeat;
    w->t_pass_s = t;
    w->t_end_s = t_end;
    w->nseg = n;
    if (why) *why = "ok";
    return LINDY_OK;
}

//---------------------------------- eval ----------------------------------------

static void seg_eval(real_t x[4], real_t v[4], real_t a[4], const lindy_traj_wp_seg_t *s, real_t t)
{
    real_t o[4];
    int back = law_eval(o, &s->law, t);
    for (int k = 0; k < 4; k++) {
        x[k] = back ? s->p1[k] - o[0] * s->d[k] : s->p0[k] + o[0] * s->d[k];
        v[k] = o[1] * s->d[k];
        a[k] = o[2] * s->d[k];
    }
}

/** Segment playing at t in (0, t_end) and the time within it; NULL: at rest on the end. */
static const lindy_traj_wp_seg_t *find_seg(const lindy_traj_waypoints_t *w, real_t t, real_t *local)
{
    real_t period = w->t_pass_s + w->ret.law.t_end_s;
    int p = (int)(t / period); /* t < t_end, so p stays within about repeat */
    if (p > w->repeat - 1) p = w->repeat - 1;
    real_t u = t - (real_t)p * period;
    if (u < 0 && p > 0) {
        p--;
        u += period;
    }
    if (u >= w->t_pass_s) {
        *local = u - w->t_pass_s;
        return p < w->repeat - 1 ? &w->ret : NULL;
    }
    int i = 0;
    while (i + 1 < w->nseg && u >= w->seg[i + 1].t_start_s) i++;
    *local = u - w->seg[i].t_start_s;
    return &w->seg[i];
}

int lindy_traj_waypoints_eval(real_t pose[4], real_t vel[4], real_t acc[4], const lindy_traj_waypoints_t *w, real_t t)
{
    if (!pose || !w) return LINDY_ERR_ARG;
    if (w->nseg < 1 || w->nseg > LINDY_TRAJ_MAX_WAYPOINTS - 1) return LINDY_ERR_ARG;
    if (isnan(t)) return LINDY_ERR_NONFINITE;

    real_t x[4], v[4], a[4], local = 0;
    const lindy_traj_wp_seg_t *s = NULL;
    if (t < w->t_end_s) s = find_seg(w, t < 0 ? 0 : t, &local);
    if (s) {
        seg_eval(x, v, a, s, local);
    } else {
        lindy_copy(x, w->end, 4);
        lindy_zero(v, 4);
        lindy_zero(a, 4);
    }
    lindy_copy(pose, x, 4);
    if (vel) lindy_copy(vel, v, 4);
    if (acc) lindy_copy(acc, a, 4);
    return LINDY_OK;
}

real_t lindy_traj_waypoints_duration(const lindy_traj_waypoints_t *w) { return w && w->nseg > 0 ? w->t_end_s : 0; }
