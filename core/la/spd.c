/* Cholesky factor, solve and inverse; see spd.h. */
#include "spd.h"

#include "lindy_vec.h"

int lindy_spd_chol(lindy_real_t *a, int n)
{
    if (n < 1 || n > LINDY_LA_MAX_COLS) return LINDY_ERR_ARG;
    for (int j = 0; j < n; j++) {
        lindy_real_t d = a[j * n + j];
        for (int k = 0; k < j; k++) d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0)) return LINDY_ERR_SINGULAR;
        const lindy_real_t ljj = LINDY_SQRT(d);
        a[j * n + j] = ljj;
        for (int i = j + 1; i < n; i++) {
            lindy_real_t s = a[i * n + j];
            for (int k = 0; k < j; k++) s -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = s / ljj;
        }
    }
    return LINDY_OK;
}

void lindy_spd_solve(const lindy_real_t *l, int n, const lindy_real_t *b, lindy_real_t *x)
{
    for (int i = 0; i < n; i++) {
        lindy_real_t s = b[i];
        for (int k = 0; k < i; k++) s -= l[i * n + k] * x[k];
        x[i] = s / l[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        lindy_real_t s = x[i];
        for (int k = i + 1; k < n; k++) s -= l[k * n + i] * x[k];
        x[i] = s / l[i * n + i];
    }
}

void lindy_spd_inverse(const lindy_real_t *l, int n, lindy_real_t *inv)
{
    lindy_real_t e[LINDY_LA_MAX_COLS], col[LINDY_LA_MAX_COLS];
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < n; i++) e[i] = i == j ? 1 : 0;
        lindy_spd_solve(l, n, e, col);
        for (int i = 0; i < n; i++) inv[i * n + j] = col[i];
    }
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            const lindy_real_t s = LINDY_R(0.5) * (inv[i * n + j] + inv[j * n + i]);
            inv[i * n + j] = inv[j * n + i] = s;
        }
}
