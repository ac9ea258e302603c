/* One-ulp perturbation of the libm functions the core calls that are not
 * correctly rounded (sin, cos, atan2, acos, cbrt; sqrt is), for the host
 * reference of the golden vectors (gen_expected.c). The host links with
 * -Wl,--wrap for each, so every call of the core goes through here; while
 * port_ulp_perturb is set, each result moves by one ulp, up or down by a
 * fixed pseudo-random sequence. Running the cases with and without it
 * measures how far a one-ulp difference of the target's libm, which newlib
 * and glibc do show, carries into every result. */
#include <math.h>
#include <stdint.h>

#include "port_cases.h"

int port_ulp_perturb;
static uint32_t g_state = 0x9e3779b9u;

static int next_up(void)
{
    g_state ^= g_state << 13;
    g_state ^= g_state >> 17;
    g_state ^= g_state << 5;
    return (int)(g_state & 1u);
}

static float nudgef(float r) { return port_ulp_perturb && isfinite(r) ? nextafterf(r, next_up() ? INFINITY : -INFINITY) : r; }
static double nudge(double r) { return port_ulp_perturb && isfinite(r) ? nextafter(r, next_up() ? INFINITY : -INFINITY) : r; }

float __real_sinf(float), __real_cosf(float), __real_atan2f(float, float), __real_acosf(float), __real_cbrtf(float);
void __real_sincosf(float, float *, float *);
double __real_sin(double), __real_cos(double), __real_atan2(double, double), __real_acos(double), __real_cbrt(double);
void __real_sincos(double, double *, double *);
float __wrap_sinf(float), __wrap_cosf(float), __wrap_atan2f(float, float), __wrap_acosf(float), __wrap_cbrtf(float);
void __wrap_sincosf(float, float *, float *);
double __wrap_sin(double), __wrap_cos(double), __wrap_atan2(double, double), __wrap_acos(double), __wrap_cbrt(double);
void __wrap_sincos(double, double *, double *);

float __wrap_sinf(float x) { return nudgef(__real_sinf(x)); }
float __wrap_cosf(float x) { return nudgef(__real_cosf(x)); }
float __wrap_atan2f(float y, float x) { return nudgef(__real_atan2f(y, x)); }
float __wrap_acosf(float x) { return nudgef(__real_acosf(x)); }
float __wrap_cbrtf(float x) { return nudgef(__real_cbrtf(x)); }
void __wrap_sincosf(float x, float *s, float *c)
{
    __real_sincosf(x, s, c);
    *s = nudgef(*s);
    *c = nudgef(*c);
}
double __wrap_sin(double x) { return nudge(__real_sin(x)); }
double __wrap_cos(double x) { return nudge(__real_cos(x)); }
double __wrap_atan2(double y, double x) { return nudge(__real_atan2(y, x)); }
double __wrap_acos(double x) { return nudge(__real_acos(x)); }
double __wrap_cbrt(double x) { return nudge(__real_cbrt(x)); }
void __wrap_sincos(double x, double *s, double *c)
{
    __real_sincos(x, s, c);
    *s = nudge(*s);
    *c = nudge(*c);
}
