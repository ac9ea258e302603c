/* The free rotation's playback motion (see traj_se3.h). */
#include "traj_se3.h"

#include <math.h>
#include <string.h>

#include "robot/robot_params.h"

#if LINDY_WITH_FREE_ROTATION

#define PI 3.14159265358979323846

int lindy_traj_se3_circle(lindy_traj_se3_t *s, const double home[3], double diameter_m, double speed_mps, int laps,
                          const double amp[3])
{
    memset(s, 0, sizeof *s);
    if (!(diameter_m > 0) || !(speed_mps > 0) || laps < 1 || !isfinite(diameter_m) || !isfinite(speed_mps)) return -1;
    for (int k = 0; k < 3; k++) {
        if (!isfinite(amp[k]) || !isfinite(home[k])) return -1;
        s->home[k] = home[k];
        s->amp[k] = amp[k];
    }
    s->radius_m = diameter_m / 2;
    s->speed_mps = speed_mps;
    s->laps = laps;
    const double lap = 2 * PI * s->radius_m / speed_mps;
    /* a half-cosine ramp of length T covers half the phase of T at full speed: the two cover one lap */
    s->ramp_s = lap;
    s->cruise_s = (laps - 1) * lap;
    s->duration_s = 2 * s->ramp_s + s->cruise_s;
    return 0;
}

int lindy_traj_se3_from_spec(lindy_traj_se3_t *s, const lindy_traj_spec_t *spec, const double home[3], const char **why)
{
    *why = NULL;
    if (spec->type != LINDY_TRAJ_TYPE_CIRCLE) {
        *why = "a platform that turns freely plays type = circle only (core/traj/traj_se3.h)";
        return -1;
    }
    const double a = (double)spec->theta_amp_rad, amp[3] = { a, a, a };
    if (lindy_traj_se3_circle(s, home, (double)spec->size_m, (double)spec->peak_speed_mps, spec->repeat > 1 ? spec->repeat : 1,
                              amp) != 0) {
        *why = "the SE(3) circle cannot be planned (size_m, peak_speed_mps, theta_amp_rad)";
        return -1;
    }
    return 0;
}

/* phi and its derivatives at t along the ramp up, hold and ramp down. */
static void phase(const lindy_traj_se3_t *s, double t, double p[3])
{
    const double w = s->speed_mps / s->radius_m, tr = s->ramp_s, total = 2 * PI * s->laps;
    double u = t, sign = 1, base = 0;
    if (t <= 0) {
        p[0] = p[1] = p[2] = 0;
        return;
    }
    if (t >= s->duration_s) {
        p[0] = total, p[1] = p[2] = 0;
        return;
    }
    if (t > tr && t < tr + s->cruise_s) {
        p[0] = w * tr / 2 + w * (t - tr), p[1] = w, p[2] = 0;
        return;
    }
    if (t >= tr + s->cruise_s) u = s->duration_s - t, sign = -1, base = total;
    const double c = PI / tr;
    p[0] = base + sign * 0.5 * w * (u - sin(c * u) / c);
    p[1] = 0.5 * w * (1 - cos(c * u));
    p[2] = sign * 0.5 * w * c * sin(c * u);
}

static void cross3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

void lindy_traj_se3_eval(const lindy_traj_se3_t *s, double t, double e[3], double rot[9], double twist[6],
                         double twist_d[6])
{
    double p[3];
    phase(s, t, p);
    const double r = s->radius_m, cp = cos(p[0]), sp = sin(p[0]);
    e[0] = s->home[0] - r + r * cp;
    e[1] = s->home[1] + r * sp;
    e[2] = s->home[2];
    twist[0] = -r * sp * p[1], twist[1] = r * cp * p[1], twist[2] = 0;
    twist_d[0] = -r * sp * p[2] - r * cp * p[1] * p[1];
    twist_d[1] = r * cp * p[2] - r * sp * p[1] * p[1];
    twist_d[2] = 0;
    /* angle k (x, y, z) = amp_k sin(h phi), h = k + 1, and its time derivatives */
    double ang[3], angd[3], angdd[3];
    for (int k = 0; k < 3; k++) {
        const double h = k + 1, sh = sin(h * p[0]), ch = cos(h * p[0]);
        ang[k] = s->amp[k] * sh;
        angd[k] = s->amp[k] * h * ch * p[1];
        angdd[k] = -s->amp[k] * h * h * sh * p[1] * p[1] + s->amp[k] * h * ch * p[2];
    }
    const double c = ang[0], b = ang[1], a = ang[2];
    const double ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b), cc = cos(c), sc = sin(c);
    /* Rz(a) Ry(b) Rx(c) */
    rot[0] = ca * cb, rot[1] = ca * sb * sc - sa * cc, rot[2] = ca * sb * cc + sa * sc;
    rot[3] = sa * cb, rot[4] = sa * sb * sc + ca * cc, rot[5] = sa * sb * cc - ca * sc;
    rot[6] = -sb, rot[7] = cb * sc, rot[8] = cb * cc;
    /* the axes the three angles turn about, in the base frame */
    const double u1[3] = { 0, 0, 1 }, u2[3] = { -sa, ca, 0 }, u3[3] = { ca * cb, sa * cb, -sb };
    double w12[3], x12[3], x3[3];
    for (int k = 0; k < 3; k++) w12[k] = angd[2] * u1[k] + angd[1] * u2[k];
    cross3(x12, u1, u2); /* d(u2)/dt = a' u1 x u2 */
    cross3(x3, w12, u3); /* d(u3)/dt = (a' u1 + b' u2) x u3 */
    for (int k = 0; k < 3; k++) {
        twist[3 + k] = w12[k] + angd[0] * u3[k];
        twist_d[3 + k] = angdd[2] * u1[k] + angdd[1] * u2[k] + angd[1] * angd[2] * x12[k] + angdd[0] * u3[k] +
                         angd[0] * x3[k];
    }
}

#endif /* LINDY_WITH_FREE_ROTATION */
