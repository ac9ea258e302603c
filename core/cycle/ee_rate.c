/* The end-effector sensor's velocity from its samples; see ee_rate.h. */
#include "ee_rate.h"

#include <math.h>
#include <string.h>

int lindy_ee_rate_init(lindy_ee_rate_t *r, int n, int64_t max_gap_us)
{
    if (r == NULL || n < 2 || n > LINDY_EE_RATE_MAX || max_gap_us <= 0) return LINDY_ERR_ARG;
    memset(r, 0, sizeof *r);
    r->n = n;
    r->max_gap_us = max_gap_us;
    return LINDY_OK;
}

static int newest(const lindy_ee_rate_t *r) { return (r->next - 1 + LINDY_EE_RATE_MAX) % LINDY_EE_RATE_MAX; }

int lindy_ee_rate_push(lindy_ee_rate_t *r, int64_t t_us, const lindy_real_t x[4])
{
    if (r == NULL || x == NULL) return LINDY_ERR_ARG;
    for (int i = 0; i < 4; i++)
        if (!isfinite(x[i])) return LINDY_ERR_NONFINITE;
    if (r->count > 0) {
        const int64_t last = r->t_us[newest(r)];
        if (t_us <= last) return 0;
        if (t_us - last > r->max_gap_us) r->count = 0;
    }
    r->t_us[r->next] = t_us;
    memcpy(r->x[r->next], x, sizeof r->x[0]);
    r->next = (r->next + 1) % LINDY_EE_RATE_MAX;
    if (r->count < r->n) r->count++;
    return 1;
}

int lindy_ee_rate_last(const lindy_ee_rate_t *r, int64_t *t_us, lindy_real_t x[4])
{
    if (r == NULL || t_us == NULL || x == NULL || r->count < 1) return LINDY_ERR_ARG;
    const int j = newest(r);
    *t_us = r->t_us[j];
    memcpy(x, r->x[j], sizeof r->x[0]);
    return LINDY_OK;
}

int lindy_ee_rate_get(const lindy_ee_rate_t *r, lindy_real_t v[4], int64_t *t_c_us)
{
    if (r == NULL || v == NULL || t_c_us == NULL || r->count < 2) return LINDY_ERR_ARG;
    /* Times and poses relative to the newest sample, so that the float build keeps the
     * differences of microseconds and micrometres. */
    const int j0 = newest(r);
    const int64_t t0 = r->t_us[j0];
    double tm = 0, xm[4] = { 0, 0, 0, 0 };
    for (int k = 0; k < r->count; k++) {
        const int j = (j0 - k + LINDY_EE_RATE_MAX) % LINDY_EE_RATE_MAX;
        tm += 1e-6 * (double)(r->t_us[j] - t0);
        for (int i = 0; i < 4; i++) xm[i] += (double)(r->x[j][i] - r->x[j0][i]);
    }
    tm /= r->count;
    for (int i = 0; i < 4; i++) xm[i] /= r->count;
    double stt = 0, stx[4] = { 0, 0, 0, 0 };
    for (int k = 0; k < r->count; k++) {
        const int j = (j0 - k + LINDY_EE_RATE_MAX) % LINDY_EE_RATE_MAX;
        const double dt = 1e-6 * (double)(r->t_us[j] - t0) - tm;
        stt += dt * dt;
        for (int i = 0; i < 4; i++) stx[i] += dt * ((double)(r->x[j][i] - r->x[j0][i]) - xm[i]);
    }
    /* stamps strictly increase (push), so two samples make stt > 0 */
    for (int i = 0; i < 4; i++) v[i] = (lindy_real_t)(stx[i] / stt);
    *t_c_us = t0 + (int64_t)llround(1e6 * tm);
    return LINDY_OK;
}
