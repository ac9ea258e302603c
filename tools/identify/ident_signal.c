/* Zero-phase filtering and differentiation (ident_signal.h). */
#define _DEFAULT_SOURCE
#include "ident_signal.h"

#include <math.h>
#include <stdlib.h>

/* One causal pass of the biquad b, a (a[0] = 1) over y (n), started at rest on y[0]. */
static void pass(double *y, int n, const double b[3], const double a[3])
{
    /* the steady state for a constant input y[0]: the transient starts from there */
    const double g = (b[0] + b[1] + b[2]) / (1 + a[1] + a[2]);
    double x1 = y[0], x2 = y[0], y1 = g * y[0], y2 = g * y[0];
    for (int k = 0; k < n; k++) {
        const double x0 = y[k], v = b[0] * x0 + b[1] * x1 + b[2] * x2 - a[1] * y1 - a[2] * y2;
        x2 = x1;
        x1 = x0;
        y2 = y1;
        y1 = v;
        y[k] = v;
    }
}

int ident_filtfilt(double *x, int n, int stride, double cutoff_hz, double rate_hz)
{
    if (n < 4 || !(cutoff_hz > 0 && cutoff_hz < 0.5 * rate_hz)) return -1;
    /* Butterworth, bilinear with prewarping: K = tan(pi fc / fs) */
    const double kk = tan(M_PI * cutoff_hz / rate_hz), q = M_SQRT2, norm = 1 / (1 + q * kk + kk * kk);
    const double b[3] = { kk * kk * norm, 2 * kk * kk * norm, kk * kk * norm };
    const double a[3] = { 1, 2 * (kk * kk - 1) * norm, (1 - q * kk + kk * kk) * norm };
    int pad = (int)ceil(3.0 * rate_hz / cutoff_hz);
    if (pad > n - 1) pad = n - 1;
    const int m = n + 2 * pad;
    double *y = malloc(sizeof *y * (size_t)m);
    if (!y) return -1;
    /* odd reflection about the end samples keeps the signal and its slope continuous */
    for (int k = 0; k < pad; k++) {
        y[k] = 2 * x[0] - x[(size_t)(pad - k) * (size_t)stride];
        y[pad + n + k] = 2 * x[(size_t)(n - 1) * (size_t)stride] - x[(size_t)(n - 2 - k) * (size_t)stride];
    }
    for (int k = 0; k < n; k++) y[pad + k] = x[(size_t)k * (size_t)stride];
    pass(y, m, b, a);
    for (int i = 0, j = m - 1; i < j; i++, j--) {
        const double t = y[i];
        y[i] = y[j];
        y[j] = t;
    }
    pass(y, m, b, a);
    for (int k = 0; k < n; k++) x[(size_t)k * (size_t)stride] = y[m - 1 - (pad + k)];
    free(y);
    return 0;
}

void ident_diff(const double *x, int n, int stride, double h, double *d1, double *d2)
{
#define X(k) x[(size_t)(k) * (size_t)stride]
    for (int k = 0; k < n; k++) {
        const int a = k > 0 ? k - 1 : 0, c = k < n - 1 ? k + 1 : n - 1, mid = a == k ? k + 1 : c == k ? k - 1 : k;
        d1[(size_t)k * (size_t)stride] = (X(c) - X(a)) / ((c - a) * h);
        /* at the ends the second difference of the three nearest samples */
        const int lo = mid - 1 < 0 ? 0 : mid - 1, hi = lo + 2 < n ? lo + 2 : n - 1;
        d2[(size_t)k * (size_t)stride] = n >= 3 ? (X(hi) - 2 * X(lo + 1) + X(lo)) / (h * h) : 0;
    }
#undef X
}
