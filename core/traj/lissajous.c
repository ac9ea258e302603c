/* Lissajous test motion (see lissajous.h for the curve, the rate and the ramps).
 *
 * Time law. With q(t) = (1 - cos(pi t / T)) / 2 on the ramp-up,
 *     phi-dot = w q,  phi = w (t - T / pi sin(pi t / T)) / 2,  phi-ddot = w pi / (2 T) sin(pi t / T),
 * and on the path E(phi(t)):
 *     E-dot = E' phi-dot,  E-ddot = E'' phi-dot^2 + E' phi-ddot,
 *     E-dddot = E''' phi-dot^3 + 3 E'' phi-dot phi-ddot + E' phi-dddot,
 * with ' = d/dphi. |E^(n)'| <= B_n = A sqrt(a^(2n) + b^(2n)), |phi-dot| <= w,
 * |phi-ddot| <= w pi / (2 T), |phi-dddot| <= w pi^2 / (2 T^2); these bound the
 * jerk used as the allowance between the checked instants of a ramp.
 */
#include "lissajous.h"

#include "../lindy_vec.h"

#define PI_R LINDY_R(3.14159265358979323846)
#define PHASE_GRID 512  /* phases per turn of the faster axis for G1, G2 */
#define RAMP_GRID 1024  /* instants checked on a ramp per turn of the faster axis */
#define W_STEPS 64      /* rates tried, w_max (64 - j) / 64 */
#define MAX_QUARTERS 8  /* k of the longest ramp tried */
#define STR_(x) #x
#define STR(x) STR_(x)

/** Relative margin below the limits (lissajous.h), so that rounding cannot cross them. */
static real_t margin(void) { return LINDY_R(1e-5); }

static int fail(const char **why, const char *reason)
{
    if (why) *why = reason;
    return LINDY_ERR_ARG;
}

//---------------------------------- curve ---------------------------------------

/** Planar curve [A sin(a phi), A sin(b phi)] and its first two phase derivatives. */
static void curve(real_t p[2], real_t d1[2], real_t d2[2], const lindy_traj_lissajous_t *l, real_t phi)
{
    real_t amp = l->amp_m, fa = (real_t)l->a, fb = (real_t)l->b;
    real_t sa = LINDY_SIN(fa * phi), ca = LINDY_COS(fa * phi), sb = LINDY_SIN(fb * phi), cb = LINDY_COS(fb * phi);
    p[0] = amp * sa;
    p[1] = amp * sb;
    d1[0] = amp * fa * ca;
    d1[1] = amp * fb * cb;
    d2[0] = -amp * fa * fa * sa;
    d2[1] = -amp * fb * fb * sb;
}

/** B_n = A sqrt(a^(2n) + b^(2n)) >= |d^n E / dphi^n| at every phase. */
static real_t deriv_bound(const lindy_traj_lissajous_t *l, int n)
{
    real_t pa = 1, pb = 1;
    for (int i = 0; i < n; i++) {
        pa *= (real_t)l->a;
        pb *= (real_t)l->b;
    }
    return l->amp_m * LINDY_SQRT(pa * pa + pb * pb);
}

/**
 * G1 >= max |E'| and G2 >= max |E''| over a turn. The squared norms
 * g1 = |E'|^2 and g2 = |E''|^2 are smooth with |g1''| <= 2 (B2^2 + B1 B3) and
 * |g2''| <= 2 (B3^2 + B2 B4); between grid points h apart such a function
 * rises at most h^2 / 8 times that bound above the larger end value.
 */
static void phase_peaks(const lindy_traj_lissajous_t *l, const real_t bnd[5], real_t *g1, real_t *g2)
{
    int n = PHASE_GRID * (l->a > l->b ? l->a : l->b);
    real_t h = 2 * PI_R / (real_t)n, m1 = 0, m2 = 0;
    for (int i = 0; i < n; i++) {
        real_t p[2], d1[2], d2[2];
        curve(p, d1, d2, l, h * (real_t)i);
        real_t s1 = d1[0] * d1[0] + d1[1] * d1[1], s2 = d2[0] * d2[0] + d2[1] * d2[1];
        if (s1 > m1) m1 = s1;
        if (s2 > m2) m2 = s2;
    }
    m1 = LINDY_SQRT(m1 + h * h / 4 * (bnd[2] * bnd[2] + bnd[1] * bnd[3]));
    m2 = LINDY_SQRT(m2 + h * h / 4 * (bnd[3] * bnd[3] + bnd[2] * bnd[4]));
    *g1 = m1 < bnd[1] ? m1 : bnd[1];
    *g2 = m2 < bnd[2] ? m2 : bnd[2];
}

/** Pose, velocity and acceleration relative to home at phase ph[0] with
 *  rate ph[1] and its derivative ph[2]. */
static void pose_at(real_t x[4], real_t v[4], real_t a[4], const lindy_traj_lissajous_t *l, const real_t ph[3])
{
    real_t p[2], d1[2], d2[2], w2 = ph[1] * ph[1];
    curve(p, d1, d2, l, ph[0]);
    real_t pv[2] = { d1[0] * ph[1], d1[1] * ph[1] };
    real_t pa[2] = { d2[0] * w2 + d1[0] * ph[2], d2[1] * w2 + d1[1] * ph[2] };
    real_t cr = l->cos_rot, sr = l->sin_rot;
    const real_t *c = l->centre;
    /* R_x(rot) [u, v, 0] = [u, cos v, sin v] */
    lindy_v3_set(x, c[0] + p[0], c[1] + cr * p[1], c[2] + sr * p[1]);
    lindy_v3_set(v, pv[0], cr * pv[1], sr * pv[1]);
    lindy_v3_set(a, pa[0], cr * pa[1], sr * pa[1]);
    real_t st = LINDY_SIN(ph[0]), ct = LINDY_COS(ph[0]), amp = l->theta_amp_rad;
    x[3] = amp * st;
    v[3] = amp * ct * ph[1];
    a[3] = amp * (ct * ph[2] - st * w2);
}

//---------------------------------- time law ------------------------------------

/** Phase, rate and rate derivative on the ramp-up of duration T to rate w, at t in [0, T]. */
static void ramp_phase(real_t ph[3], real_t w, real_t T, real_t t)
{
    real_t x = PI_R * t / T, sx = LINDY_SIN(x);
    ph[0] = w / 2 * (t - T / PI_R * sx);
    ph[1] = w / 2 * (1 - LINDY_COS(x));
    ph[2] = w * PI_R / (2 * T) * sx;
}

/** 1 when the ramp of k quarter turns to rate w keeps both acceleration limits. */
static int ramp_fits(const lindy_traj_lissajous_t *l, const lindy_traj_lissajous_cfg_t *cfg, const real_t bnd[5],
                     real_t w, int k)
{
    int n = RAMP_GRID * (l->a > l->b ? l->a : l->b);
    real_t T = (real_t)k * PI_R / w, dt = T / (real_t)n;
    real_t rd = w * PI_R / (2 * T), rdd = w * PI_R * PI_R / (2 * T * T); /* bounds on phi-ddot, phi-dddot */
    real_t jerk = bnd[3] * w * w * w + 3 * bnd[2] * w * rd + bnd[1] * rdd;
    real_t tjerk = LINDY_FABS(l->theta_amp_rad) * (w * w * w + 3 * w * rd + rdd);
    real_t alim = cfg->peak_accel_mps2 * (1 - margin()) - jerk * dt / 2;
    real_t tlim = cfg->theta_accel_radps2 * (1 - margin()) - tjerk * dt / 2;
    if (!(alim > 0) || !(tlim > 0)) return 0;
    for (int i = 0; i <= n; i++) {
        real_t ph[3], x[4], v[4], a[4];
        ramp_phase(ph, w, T, dt * (real_t)i);
        pose_at(x, v, a, l, ph);
        if (!(lindy_v3_norm(a) <= alim) || !(LINDY_FABS(a[3]) <= tlim)) return 0;
    }
    return 1;
}

//---------------------------------- init ----------------------------------------

static const char *check_cfg(const lindy_traj_lissajous_cfg_t *cfg)
{
    if (!lindy_isfinite(cfg->size_m)) return "size_m: not finite";
    if (!(cfg->size_m > 0)) return "size_m: must be > 0";
    if (!lindy_isfinite(cfg->rotate_x_deg)) return "rotate_x_deg: not finite";
    if (!lindy_allfinite(cfg->offset_m, 3)) return "offset_m: not finite";
    if (!lindy_isfinite(cfg->theta_amp_rad)) return "theta_amp_rad: not finite";
    if (!lindy_isfinite(cfg->peak_speed_mps) || !(cfg->peak_speed_mps > 0))
        return "peak_speed_mps: must be finite and > 0";
    if (!lindy_isfinite(cfg->peak_accel_mps2) || !(cfg->peak_accel_mps2 > 0))
        return "peak_accel_mps2: must be finite and > 0";
    if (!lindy_isfinite(cfg->theta_speed_radps) || !(cfg->theta_speed_radps > 0))
        return "theta_speed_radps: must be finite and > 0";
    if (!lindy_isfinite(cfg->theta_accel_radps2) || !(cfg->theta_accel_radps2 > 0))
        return "theta_accel_radps2: must be finite and > 0";
    for (int i = 0; i < 2; i++)
        if (cfg->freq_ratio[i] < 1 || cfg->freq_ratio[i] > LINDY_TRAJ_LISSAJOUS_MAX_FREQ)
            return "freq_ratio: each term must be 1.." STR(LINDY_TRAJ_LISSAJOUS_MAX_FREQ);
    if (cfg->repeat < 1 || cfg->repeat > LINDY_TRAJ_LISSAJOUS_MAX_REPEAT)
        return "repeat: must be 1.." STR(LINDY_TRAJ_LISSAJOUS_MAX_REPEAT);
    return NULL;
}

static int gcd(int a, int b)
{
    while (b > 0) { /* terms <= LINDY_TRAJ_LISSAJOUS_MAX_FREQ: a few steps */
        int r = a % b;
        a = b;
        b = r;
    }
    return a;
}

/** w_max of lissajous.h; 0 when the limits give none. */
static real_t steady_rate(const lindy_traj_lissajous_t *l, const lindy_traj_lissajous_cfg_t *cfg, real_t g1, real_t g2)
{
    real_t keep = 1 - margin(), amp = LINDY_FABS(l->theta_amp_rad);
    real_t w = cfg->peak_speed_mps / g1, wa = LINDY_SQRT(cfg->peak_accel_mps2 / g2);
    if (wa < w) w = wa;
    if (amp > 0) {
        real_t wt = cfg->theta_speed_radps / amp, wta = LINDY_SQRT(cfg->theta_accel_radps2 / amp);
        if (wt < w) w = wt;
        if (wta < w) w = wta;
    }
    w *= keep;
    return lindy_isfinite(w) && w > 0 ? w : 0;
}

int lindy_traj_lissajous_init(lindy_traj_lissajous_t *l, const lindy_traj_lissajous_cfg_t *cfg, const char **why)
{
    if (!l) return fail(why, "lissajous: NULL argument");
    l->usable = 0; /* unusable until the whole motion is planned */
    if (!cfg) return fail(why, "lissajous: NULL argument");
    const char *reason = check_cfg(cfg);
    if (reason) return fail(why, reason);

    int g = gcd(cfg->freq_ratio[0], cfg->freq_ratio[1]);
    l->a = cfg->freq_ratio[0] / g;
    l->b = cfg->freq_ratio[1] / g;
    l->repeat = cfg->repeat;
    l->amp_m = cfg->size_m / 2;
    l->theta_amp_rad = cfg->theta_amp_rad;
    lindy_copy(l->centre, cfg->offset_m, 3);
    real_t rot = cfg->rotate_x_deg * (PI_R / 180);
    l->cos_rot = LINDY_COS(rot);
    l->sin_rot = LINDY_SIN(rot);

    const real_t bnd[5] = { 0, deriv_bound(l, 1), deriv_bound(l, 2), deriv_bound(l, 3), deriv_bound(l, 4) };
    real_t g1, g2;
    phase_peaks(l, bnd, &g1, &g2);
    real_t w_max = steady_rate(l, cfg, g1, g2), w = 0;
    if (!(w_max > 0)) return fail(why, "lissajous: the limits allow no motion");
    int k = 0;
    for (int j = 0; j < W_STEPS && k == 0; j++) {
        real_t wj = w_max * (real_t)(W_STEPS - j) / (real_t)W_STEPS;
        for (int q = 1; q <= MAX_QUARTERS && k == 0; q++)
            if (ramp_fits(l, cfg, bnd, wj, q)) {
                k = q;
                w = wj;
            }
    }
    if (k == 0) return fail(why, "lissajous: no ramp keeps the limits");

    real_t T = (real_t)k * PI_R / w, P = 2 * PI_R / w, t_end = 2 * T + (real_t)cfg->repeat * P;
    if (!lindy_isfinite(t_end)) return fail(why, "lissajous: duration overflows");
    l->ramp_quarters = k;
    l->w_radps = w;
    l->w_max_radps = w_max;
    l->speed_bound_mps = g1 * w;
    l->accel_bound_mps2 = g2 * w * w;
    l->t_ramp_s = T;
    l->t_period_s = P;
    l->t_end_s = t_end;
    l->usable = 1;
    if (why) *why = "ok";
    return LINDY_OK;
}

//---------------------------------- eval ----------------------------------------

/** Phase, rate and rate derivative at t in (0, t_end). */
static void phase_at(real_t ph[3], const lindy_traj_lissajous_t *l, real_t t)
{
    real_t T = l->t_ramp_s, w = l->w_radps, k_half_pi = (real_t)l->ramp_quarters * PI_R / 2;
    if (t < T) {
        ramp_phase(ph, w, T, t);
    } else if (t < l->t_end_s - T) {
        /* whole periods taken off, so that the phase stays within a turn */
        real_t u = t - T, P = l->t_period_s;
        int p = (int)(u / P); /* u < repeat P, so p stays within about repeat */
        if (p > l->repeat - 1) p = l->repeat - 1;
        u -= (real_t)p * P;
        if (u < 0 && p > 0) u += P;
        ph[0] = k_half_pi + w * u;
        ph[1] = w;
        ph[2] = 0;
    } else {
        /* the ramp-up backwards from phase k pi, which is on the centre */
        ramp_phase(ph, w, T, l->t_end_s - t);
        ph[0] = 2 * k_half_pi - ph[0];
        ph[2] = -ph[2];
    }
}

int lindy_traj_lissajous_eval(real_t pose[4], real_t vel[4], real_t acc[4], const lindy_traj_lissajous_t *l, real_t t)
{
    if (!pose || !l || l->usable != 1) return LINDY_ERR_ARG;
    if (isnan(t)) return LINDY_ERR_NONFINITE;

    real_t x[4], v[4], a[4];
    if (!(t > 0) || t >= l->t_end_s) {
        lindy_copy(x, l->centre, 3);
        x[3] = 0;
        lindy_zero(v, 4);
        lindy_zero(a, 4);
    } else {
        real_t ph[3];
        phase_at(ph, l, t);
        pose_at(x, v, a, l, ph);
    }
    lindy_copy(pose, x, 4);
    if (vel) lindy_copy(vel, v, 4);
    if (acc) lindy_copy(acc, a, 4);
    return LINDY_OK;
}

real_t lindy_traj_lissajous_duration(const lindy_traj_lissajous_t *l) { return l && l->usable == 1 ? l->t_end_s : 0; }
