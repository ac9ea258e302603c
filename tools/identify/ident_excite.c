/* lindy-identify's excitation (ident_excite.h). */
#include "ident_excite.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_text.h"
#include "conf/conf_traj.h"
#include "dyn/idm.h"
#include "kin/kin.h"
#include "traj/traj.h"

#define SAMPLE_S 0.01

void ident_excite_defaults(ident_excite_opts_t *o)
{
    o->candidates = 8;
    o->points = 24;
    o->box_frac = 0.7;
    o->theta_frac = 0.6;
    o->speed_mps = 1.5;
    o->accel_mps2 = 25;
    o->jerk_mps3 = 1500;
    o->theta_speed_radps = 6;
    o->theta_accel_radps2 = 80;
    o->theta_jerk_radps3 = 4000;
    o->torque_frac = 0.6;
}

int ident_excite_set(ident_excite_opts_t *o, const char *key, const char *value, char *err, size_t errsz)
{
    static const struct {
        const char *key;
        size_t off;
        double lo, hi;
        int integer;
    } k[] = {
        { "candidates", offsetof(ident_excite_opts_t, candidates), 1, IDENT_EXCITE_MAX_CAND, 1 },
        { "points", offsetof(ident_excite_opts_t, points), 3, LINDY_TRAJ_MAX_WAYPOINTS, 1 },
        { "box_frac", offsetof(ident_excite_opts_t, box_frac), 0.05, 1, 0 },
        { "theta_frac", offsetof(ident_excite_opts_t, theta_frac), 0, 1, 0 },
        { "speed_mps", offsetof(ident_excite_opts_t, speed_mps), 0.01, 5, 0 },
        { "accel_mps2", offsetof(ident_excite_opts_t, accel_mps2), 0.1, 100, 0 },
        { "jerk_mps3", offsetof(ident_excite_opts_t, jerk_mps3), 1, 1e5, 0 },
        { "theta_speed_radps", offsetof(ident_excite_opts_t, theta_speed_radps), 0.01, 50, 0 },
        { "theta_accel_radps2", offsetof(ident_excite_opts_t, theta_accel_radps2), 0.1, 1000, 0 },
        { "theta_jerk_radps3", offsetof(ident_excite_opts_t, theta_jerk_radps3), 1, 1e6, 0 },
        { "torque_frac", offsetof(ident_excite_opts_t, torque_frac), 0.05, 1, 0 },
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
        if (strcmp(key, k[i].key)) continue;
        double v;
        if (lindy_cfg_number(value, &v) || !(v >= k[i].lo && v <= k[i].hi) || (k[i].integer && v != floor(v)))
            return lindy_cfg_fail(err, errsz, "[identification] %s = '%s': expected %s in [%g, %g]", key, value,
                                  k[i].integer ? "an integer" : "a number", k[i].lo, k[i].hi);
        if (k[i].integer) *(int *)((char *)o + k[i].off) = (int)v;
        else *(double *)((char *)o + k[i].off) = v;
        return 0;
    }
    return 1;
}

static double uni(uint64_t *s, double lo, double hi)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return lo + (hi - lo) * (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

/* The spec of a text of key = value lines, through the scenario reader's own keys. 0, or -1 with why. */
static int spec_of(const char *text, lindy_traj_spec_t *spec, char *why, size_t whysz)
{
    lindy_traj_spec_defaults(spec);
    char line[IDENT_TRAJ_TEXT_MAX];
    const char *q = text;
    while (*q) {
        const char *nl = strchr(q, '\n');
        const size_t n = nl ? (size_t)(nl - q) : strlen(q);
        if (n >= sizeof line) return lindy_cfg_fail(why, whysz, "a line too long");
        memcpy(line, q, n);
        line[n] = 0;
        q += n + (nl ? 1 : 0);
        char *eq = strstr(line, " = ");
        if (!eq) continue;
        *eq = 0;
        if (lindy_traj_config_set(spec, line, eq + 3, why, whysz)) return -1;
    }
    return 0;
}

int ident_excite_score(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
                       const char *traj, double torque_frac, ident_cand_t *c)
{
    static lindy_traj_t t;
    static lindy_kin_t k;
    static lindy_regr_t r;
    static lindy_idm_t idm;
    static lindy_la_work_t w;
    lindy_traj_spec_t spec;
    c->cond = HUGE_VAL;
    c->torque_frac = 0;
    c->duration_s = 0;
    c->why[0] = 0;
    if (spec_of(traj, &spec, c->why, sizeof c->why)) return -1;
    const char *why = NULL;
    if (lindy_traj_init(&t, &spec, m->p.home, &why) != LINDY_OK)
        return lindy_cfg_fail(c->why, sizeof c->why, "the planner refuses it: %s", why ? why : "?");
    if (lindy_traj_config_check_motion(&t, m, c->why, sizeof c->why)) return -1;
    c->duration_s = (double)lindy_traj_duration(&t);
    const int ns = (int)(c->duration_s / SAMPLE_S) + 1, np = l->np, nq = m->nleg;
    ident_stack_t s = { ns * nq, np, nq, NULL, NULL, NULL };
    s.y = malloc(sizeof *s.y * (size_t)s.rows * (size_t)np);
    s.tau = calloc((size_t)s.rows, sizeof *s.tau);
    s.motor = malloc(sizeof *s.motor * (size_t)s.rows);
    int rc = (s.y && s.tau && s.motor) ? 0 : lindy_cfg_fail(c->why, sizeof c->why, "out of memory");
    for (int i = 0; rc == 0 && i < ns; i++) {
        lindy_real_t x[4], xd[4], xdd[4];
        if (lindy_traj_eval(&t, (lindy_real_t)(i * SAMPLE_S), x, xd, xdd) != LINDY_OK || lindy_kin_state(m, x, xd, xdd, &k) != LINDY_OK ||
            lindy_regressor(m, &k, l, &r) != LINDY_OK || lindy_idm(m, &k, &idm, &w) != LINDY_OK) {
            rc = lindy_cfg_fail(c->why, sizeof c->why, "the model fails at t = %.3f s", i * SAMPLE_S);
            break;
        }
        for (int q = 0; q < nq; q++) {
            memcpy(&s.y[(size_t)(i * nq + q) * (size_t)np], &r.y[q * np], sizeof(double) * (size_t)np);
            s.motor[i * nq + q] = q;
            const double peak = (double)m->p.leg[q].act.peak_torque_nm * (double)m->p.leg[q].act.gear_ratio;
            c->torque_frac = fmax(c->torque_frac, fabs((double)idm.tau[q]) / peak);
        }
    }
    if (rc == 0 && c->torque_frac > torque_frac)
        rc = lindy_cfg_fail(c->why, sizeof c->why, "the nominal torques reach %.2f of the drives' peak (limit %.2f)", c->torque_frac,
                            torque_frac);
    if (rc == 0) {
        int rank = 0;
        if (ident_condition(&s, bs, &rank, &c->cond)) rc = lindy_cfg_fail(c->why, sizeof c->why, "the condition number failed");
        else if (rank < bs->rank)
            rc = lindy_cfg_fail(c->why, sizeof c->why, "degenerate: %d of %d base parameters excited", rank, bs->rank);
    }
    free(s.y);
    free(s.tau);
    free(s.motor);
    if (rc) c->cond = HUGE_VAL;
    return rc;
}

int ident_excite_choose(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_regr_base_t *bs,
                        const ident_excite_opts_t *o, uint64_t seed, ident_excite_t *e, char *err, size_t errsz)
{
    memset(e, 0, sizeof *e);
    e->chosen = -1;
    e->ncand = o->candidates;
    uint64_t s = (seed ^ 0x1de47ULL) * 0x9E3779B97F4A7C15ULL + 1;
    static char text[IDENT_TRAJ_TEXT_MAX];
    for (int c = 0; c < o->candidates; c++) {
        char pts[IDENT_TRAJ_TEXT_MAX - 512] = "";
        size_t at = 0;
        for (int i = 0; i < o->points; i++) {
            double v[4];
            for (int j = 0; j < 4; j++) {
                const double lo = m->p.work_min[j], hi = m->p.work_max[j], mid = 0.5 * (lo + hi);
                const double half = 0.5 * (hi - lo) * (j == 3 ? o->theta_frac : o->box_frac);
                /* offsets from home, as the waypoints path takes them; theta about its own home value */
                v[j] = uni(&s, mid - half, mid + half) - (double)m->p.home[j];
            }
            at += (size_t)snprintf(pts + at, sizeof pts - at, "%s%.4f %.4f %.4f %.4f", i ? "; " : "", v[0], v[1], v[2], v[3]);
        }
        snprintf(text, sizeof text,
                 "type = waypoints\nwaypoints = %s\npeak_speed_mps = %g\npeak_accel_mps2 = %g\njerk_mps3 = %g\n"
                 "theta_speed_radps = %g\ntheta_accel_radps2 = %g\ntheta_jerk_radps3 = %g\n",
                 pts, o->speed_mps, o->accel_mps2, o->jerk_mps3, o->theta_speed_radps, o->theta_accel_radps2, o->theta_jerk_radps3);
        ident_cand_t *cd = &e->cand[c];
        if (ident_excite_score(m, l, bs, text, o->torque_frac, cd)) continue;
        if (e->chosen < 0 || cd->cond < e->cand[e->chosen].cond) {
            e->chosen = c;
            snprintf(e->traj, sizeof e->traj, "%s", text);
        }
    }
    if (e->chosen < 0)
        return lindy_cfg_fail(err, errsz, "none of the %d excitation candidates is usable (the first: %s)", o->candidates, e->cand[0].why);
    return 0;
}
