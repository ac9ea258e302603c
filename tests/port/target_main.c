/* Target checker of the golden vectors: runs port_cases.c on the target and
 * compares every emitted vector with the host reference (port_expected.h).
 *
 * Tolerances, per vector v against the reference r, with
 * err = max_i |v_i - r_i| / max(max_i |r_i|, unit) (the vector's relative
 * error in the infinity norm, so that components near zero are judged on the
 * scale of their quantity; unit, passed with the vector by port_cases.c, is
 * that scale where the whole vector can be near zero: 1 m/s for a velocity
 * that is noise at rest, 1 px for an image error of a fraction of a pixel):
 * - double, cases of correctly rounded operations only (PORT_CASE_EXACT):
 *   bit-identical;
 * - the others (IKM and everything downstream of it calls sin, cos, atan2,
 *   acos, which newlib and glibc round differently): err <= 1e-12 in double
 *   and 1e-5 in float, or, where one-ulp libm differences alone come near
 *   that, a bound measured per case: gen_expected.c runs the cases a second
 *   time on the host with every sin, cos, atan2, acos and cbrt result moved
 *   by one ulp (newlib and glibc differ by about that) and takes 4 times the
 *   largest relative error this causes (port_tolerance, port_ulp_spread).
 *   In float the observer's least-squares step and its velocity over the
 *   2 ms window amplify an ulp to about 1e-4, and the closed-loop cycle (the
 *   law's prior feeds the observer, the observer the law and the next ROI)
 *   to about 1e-3, so the VVS and cycle cases get bounds near 3e-4 and 4e-3;
 *   in double the cycle's torques, the law's gains (Kp = 3600 s^-2) on an
 *   estimate a few ulps off, reach 2e-12, so its bound is near 8e-12.
 * Prints one line per case and "port: N passed, M failed"; the exit status
 * is the number of failed cases (QEMU passes it on). */
#include <math.h>
#include <string.h>

#include "port_cases.h"
#include "port_expected.h"
#include "port_target.h"


static const char *const k_names[PORT_NCASES] = { "ikm", "fkm", "dkm", "idm", "edge_fit", "vvs", "ctc", "cycle" };

typedef struct {
    long vectors, values, identical, bad;
    double max_err;
} case_stat_t;

static case_stat_t g_stat[PORT_NCASES];
static int g_next, g_structure_bad;
static port_fw_t g_fw;
static uint32_t g_sp_begin, g_cycle_stack, g_prog_stack;
static long g_cycles;

static lindy_real_t expected_value(int i)
{
    const uint64_t u = port_expected_bits[i];
    lindy_real_t r;
#ifdef LINDY_REAL_FLOAT
    const uint32_t w = (uint32_t)u;
    memcpy(&r, &w, sizeof r);
#else
    memcpy(&r, &u, sizeof r);
#endif
    return r;
}

/* The first vector of a case that fails, element by element, for diagnosis. */
static void report_first(int c, const port_expect_t *e, const lindy_real_t *v, int n)
{
    port_puts("  first failing vector of ");
    port_puts(k_names[c]);
    port_puts(" (#");
    port_put_int(g_next - 1);
    port_puts("):");
    for (int i = 0; i < n && i < 8; i++) {
        port_puts(" ");
        port_put_sci((double)v[i]);
        port_puts("/");
        port_put_sci((double)expected_value(e->off + i));
    }
    port_puts(" (target/host)\n");
}

void port_emit_scaled(int c, const lindy_real_t *v, int n, double unit)
{
    if (c < 0 || c >= PORT_NCASES) return;
    case_stat_t *s = &g_stat[c];
    s->vectors++;
    if (g_next >= port_nexpected || port_expected[g_next].c != c || port_expected[g_next].n != n) {
        /* Different control flow from the host: every later vector is out of step. */
        g_structure_bad = 1;
        s->bad++;
        return;
    }
    const port_expect_t *e = &port_expected[g_next++];
    double scale = unit, diff = 0;
    int same = 1;
    for (int i = 0; i < n; i++) {
        const lindy_real_t r = expected_value(e->off + i);
        same &= memcmp(&r, &v[i], sizeof r) == 0;
        const double d = fabs((double)v[i] - (double)r);
        if (!(d <= diff)) diff = d; /* NaN propagates as a failure */
        if (fabs((double)r) > scale) scale = fabs((double)r);
    }
    s->values += n;
    if (same) {
        s->identical++;
        return;
    }
    const double err = scale > 0 ? diff / scale : INFINITY;
    if (!(err <= s->max_err)) s->max_err = err;
    int ok = err <= port_tolerance[c];
#ifndef LINDY_REAL_FLOAT
    if (PORT_CASE_EXACT(c)) ok = 0;
#endif
    if (!ok && s->bad++ == 0) report_first(c, e, v, n);
}

void port_cycle_begin(void)
{
    const uint32_t used = port_stack_used();
    if (used > g_prog_stack) g_prog_stack = used;
    g_sp_begin = port_sp();
    port_stack_paint();
    port_icount_start();
}

void port_cycle_end(void)
{
    port_icount_stop();
    extern uint32_t __stack_top;
    const uint32_t depth = port_stack_used() - (uint32_t)((uintptr_t)&__stack_top - g_sp_begin);
    if (depth > g_cycle_stack) g_cycle_stack = depth;
    g_cycles++;
}


int main(void)
{
    port_puts("port: reference ");
    port_puts(port_expected_build);
    port_puts(", target " PORT_TARGET_NAME "\n");
    /* The empty window: the plugin's first count is the markers' own cost. */
    port_icount_start();
    port_icount_stop();
    const int ran = port_run_cases(&g_fw);
    int failed = 0, passed = 0;
    for (int c = 0; c < PORT_NCASES; c++) {
        const case_stat_t *s = &g_stat[c];
        const int ok = ran == PORT_NCASES && s->bad == 0 && s->vectors > 0;
        port_puts(ok ? "  ok   " : "  FAIL ");
        port_puts(k_names[c]);
        port_puts(": vectors ");
        port_put_int(s->vectors);
        port_puts(", values ");
        port_put_int(s->values);
        port_puts(", bit-identical vectors ");
        port_put_int(s->identical);
        port_puts(", max rel err ");
        port_put_sci(s->max_err);
        port_puts(" (host one-ulp spread ");
        port_put_sci(port_ulp_spread[c]);
        port_puts(", tolerance ");
        port_put_sci(port_tolerance[c]);
        port_puts("), over tolerance ");
        port_put_int(s->bad);
        port_puts("\n");
        ok ? passed++ : failed++;
    }
    if (g_structure_bad || g_next != port_nexpected) {
        port_puts("  FAIL the target emitted ");
        port_put_int(g_next);
        port_puts(" of ");
        port_put_int(port_nexpected);
        port_puts(" reference vectors in step\n");
        failed++;
    }
    const uint32_t used = port_stack_used();
    if (used > g_prog_stack) g_prog_stack = used;
    port_puts("port-stack: cycle ");
    port_put_int((long)g_cycle_stack);
    port_puts(" B over ");
    port_put_int(g_cycles);
    port_puts(" cycles, program ");
    port_put_int((long)g_prog_stack);
    port_puts(" B\n");
    port_puts("port: ");
    port_put_int(passed);
    port_puts(" passed, ");
    port_put_int(failed);
    port_puts(" failed\n");
    return failed;
}
