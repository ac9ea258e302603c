/* The [trajectory] section (see conf_traj.h). */
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#include "conf/conf_traj.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_text.h"
#include "ctrl/safety.h"
#include "kin/kin.h"

#define KNOWN_KEYS                                                                                                  \
    "type, size_m, planes, rotate_x_deg, offset_m, peak_speed_mps, peak_accel_mps2, theta_amp_rad, freq_ratio, "   \
    "waypoints, repeat, jerk_mps3, theta_speed_radps, theta_accel_radps2, theta_jerk_radps3, hold_s"

static const char *const k_keys[LINDY_TRAJ_CONFIG_NKEYS] = {
    "type",      "size_m", "planes",    "rotate_x_deg",      "offset_m",           "peak_speed_mps",    "peak_accel_mps2",
    "theta_amp_rad", "freq_ratio", "waypoints", "repeat", "jerk_mps3", "theta_speed_radps", "theta_accel_radps2",
    "theta_jerk_radps3", "hold_s",
};

/* The keys that take one number, and where each goes. */
static lindy_real_t *num_field(lindy_traj_spec_t *t, const char *key)
{
    if (!strcmp(key, "size_m")) return &t->size_m;
    if (!strcmp(key, "rotate_x_deg")) return &t->rotate_x_deg;
    if (!strcmp(key, "peak_speed_mps")) return &t->peak_speed_mps;
    if (!strcmp(key, "peak_accel_mps2")) return &t->peak_accel_mps2;
    if (!strcmp(key, "theta_amp_rad")) return &t->theta_amp_rad;
    if (!strcmp(key, "jerk_mps3")) return &t->jerk_mps3;
    if (!strcmp(key, "theta_speed_radps")) return &t->theta_speed_radps;
    if (!strcmp(key, "theta_accel_radps2")) return &t->theta_accel_radps2;
    if (!strcmp(key, "theta_jerk_radps3")) return &t->theta_jerk_radps3;
    if (!strcmp(key, "hold_s")) return &t->hold_s;
    return NULL;
}

static int key_index(const char *key)
{
    for (int i = 0; key && i < LINDY_TRAJ_CONFIG_NKEYS; i++)
        if (!strcmp(key, k_keys[i])) return i;
    return -1;
}

int lindy_traj_config_key_known(const char *key) { return key_index(key) >= 0; }

void lindy_traj_lines_note(lindy_traj_lines_t *l, const char *key, int line)
{
    const int i = key_index(key);
    if (l && i >= 0) l->key[i] = line;
}

int lindy_traj_lines_find(const lindy_traj_lines_t *l, const char *why)
{
    if (!l) return 0;
    for (int i = 0; why && i < LINDY_TRAJ_CONFIG_NKEYS; i++) {
        const size_t n = strlen(k_keys[i]);
        if (l->key[i] && !strncmp(why, k_keys[i], n) && why[n] == ':') return l->key[i];
    }
    return l->header;
}

/* The box the safety monitor holds the pose estimate in (core/ctrl/safety.h): the parameter
 * set's, widened by the default workspace_margin_m, on theta by margin / 0.1 m rad. A reference
 * outside it would have the robot stopped as soon as it followed. */
static void supervised_box(const lindy_model_t *m, lindy_real_t lo[4], lindy_real_t hi[4])
{
    lindy_sm_opts_t so;
    lindy_sm_defaults(&so);
    for (int i = 0; i < 4; i++) {
        const lindy_real_t margin = i == 3 ? so.workspace_margin_m / LINDY_R(0.1) : so.workspace_margin_m;
        lo[i] = m->p.work_min[i] - margin;
        hi[i] = m->p.work_max[i] + margin;
    }
}

/* Why pose x is not one the robot can take, or NULL; *axis is the box's coordinate at fault, or -1. */
static const char *unreachable(const lindy_model_t *m, const lindy_real_t lo[4], const lindy_real_t hi[4],
                               const lindy_real_t x[4], int *axis)
{
    static lindy_kin_t k; /* large; read before any cycle runs */
    *axis = -1;
    for (int i = 0; i < 4; i++)
        if (!(x[i] >= lo[i] && x[i] <= hi[i])) {
            *axis = i;
            return "outside the supervised workspace box";
        }
    const int rc = lindy_kin_ikm(m, x, &k);
    if (rc == LINDY_OK) return NULL;
    return rc == LINDY_ERR_SINGULAR ? "a leg is singular there (IKM)" : "a leg cannot reach it (IKM)";
}

int lindy_traj_config_check_motion(const lindy_traj_t *t, const lindy_model_t *m, char *err, size_t errsz)
{
    static const char axis_name[4][6] = { "x", "y", "z", "theta" };
    if (!t || !m) return lindy_cfg_fail(err, errsz, "nothing planned");
    const double t_end = (double)lindy_traj_duration(t);
    if (!isfinite(t_end) || t_end < 0) return lindy_cfg_fail(err, errsz, "the motion's duration is not finite");
    if (t_end > LINDY_CFG_RUN_MAX_S)
        return lindy_cfg_fail(err, errsz, "the motion lasts %.6g s, longer than the longest run (%g s)", t_end, LINDY_CFG_RUN_MAX_S);
    lindy_real_t lo[4], hi[4];
    supervised_box(m, lo, hi);
    const long n = (long)ceil(t_end / LINDY_PERIOD_S);
    for (long i = 0; i <= n; i++) {
        const double ts = i < n ? (double)i * LINDY_PERIOD_S : t_end;
        lindy_real_t x[4];
        int axis;
        if (lindy_traj_eval(t, (lindy_real_t)ts, x, NULL, NULL) != LINDY_OK)
            return lindy_cfg_fail(err, errsz, "cannot be evaluated at t = %.3f s of the motion", ts);
        const char *why = unreachable(m, lo, hi, x, &axis);
        if (!why) continue;
        char box[96] = "";
        if (axis >= 0)
            snprintf(box, sizeof box, ": %s not in [%g, %g] (%s's box and the monitor's margin)", axis_name[axis],
                     (double)lo[axis], (double)hi[axis], m->p.name);
        return lindy_cfg_fail(err, errsz,
                              "leaves the workspace at t = %.3f s of the motion: pose x y z theta = %.4g %.4g "
                              "%.4g %.4g (m, rad), %s%s",
                              ts, (double)x[0], (double)x[1], (double)x[2], (double)x[3], why, box);
    }
    return 0;
}

/* Up to n numbers separated by blanks (and ';' when semis): the count read, -1 on junk or more than n. */
static int parse_list(const char *v, double *out, int n, int semis)
{
    int k = 0;
    const char *p = v;
    for (;;) {
        while (*p == ' ' || *p == '\t' || (semis && *p == ';')) p++;
        if (!*p) return k;
        if (k == n) return -1;
        char *end;
        errno = 0;
        const double d = strtod(p, &end);
        if (end == p || errno || !isfinite(d)) return -1;
        out[k++] = d;
        p = end;
        if (*p && *p != ' ' && *p != '\t' && !(semis && *p == ';')) return -1;
    }
}

static int set_planes(lindy_traj_spec_t *t, const char *v, char *err, size_t errsz)
{
    char tmp[128];
    if (strlen(v) >= sizeof tmp) return lindy_cfg_fail(err, errsz, "[trajectory] planes: longer than %d characters", (int)sizeof tmp - 1);
    snprintf(tmp, sizeof tmp, "%s", v);
    int n = 0, pl[LINDY_TRAJ_MAX_PLANES];
    char *save = NULL;
    for (char *tok = strtok_r(tmp, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        const int code = lindy_traj_plane_from_name(tok);
        if (code < 0 || n == LINDY_TRAJ_MAX_PLANES)
            return lindy_cfg_fail(err, errsz, "[trajectory] planes = '%s': expected 1 to %d of xy, xz, yz", v,
                                  LINDY_TRAJ_MAX_PLANES);
        pl[n++] = code;
    }
    if (n == 0) return lindy_cfg_fail(err, errsz, "[trajectory] planes: empty (expected 1 to %d of xy, xz, yz)", LINDY_TRAJ_MAX_PLANES);
    t->nplane = n;
    memcpy(t->plane, pl, (size_t)n * sizeof pl[0]);
    return 0;
}

static int set_integer(int *dst, const char *key, const char *v, int lo, int hi, char *err, size_t errsz)
{
    double d;
    if (lindy_cfg_number(v, &d) || d != floor(d) || d < lo || d > hi)
        return lindy_cfg_fail(err, errsz, "[trajectory] %s = '%s': expected an integer in [%d, %d]", key, v, lo, hi);
    *dst = (int)d;
    return 0;
}

int lindy_traj_config_set(lindy_traj_spec_t *t, const char *key, const char *v, char *err, size_t errsz)
{
    double d[4 * LINDY_TRAJ_MAX_WAYPOINTS + 1];
    lindy_real_t *num = num_field(t, key);
    if (num) {
        double x;
        if (lindy_cfg_number(v, &x)) return lindy_cfg_fail(err, errsz, "[trajectory] %s = '%s': expected a number", key, v);
        *num = (lindy_real_t)x;
        return 0;
    }
    if (!strcmp(key, "type")) {
        const int ty = lindy_traj_type_from_name(v);
        if (ty < 0)
            return lindy_cfg_fail(err, errsz,
                                  "[trajectory] type = '%s': expected one of circle | halfcircle | square | lissajous | "
                                  "waypoints | hold",
                                  v);
        t->type = ty;
        return 0;
    }
    if (!strcmp(key, "planes")) return set_planes(t, v, err, errsz);
    if (!strcmp(key, "offset_m")) {
        if (parse_list(v, d, 3, 0) != 3)
            return lindy_cfg_fail(err, errsz, "[trajectory] offset_m = '%s': expected three numbers 'x y z'", v);
        for (int i = 0; i < 3; i++) t->offset_m[i] = (lindy_real_t)d[i];
        return 0;
    }
    if (!strcmp(key, "freq_ratio")) {
        if (parse_list(v, d, 2, 0) != 2 || d[0] != floor(d[0]) || d[1] != floor(d[1]) || d[0] < 1 || d[1] < 1 ||
            d[0] > LINDY_TRAJ_LISSAJOUS_MAX_FREQ || d[1] > LINDY_TRAJ_LISSAJOUS_MAX_FREQ)
            return lindy_cfg_fail(err, errsz, "[trajectory] freq_ratio = '%s': expected two integers 'a b' in [1, %d]", v,
                                  LINDY_TRAJ_LISSAJOUS_MAX_FREQ);
        t->freq_ratio[0] = (int)d[0];
        t->freq_ratio[1] = (int)d[1];
        return 0;
    }
    if (!strcmp(key, "waypoints")) {
        const int n = parse_list(v, d, 4 * LINDY_TRAJ_MAX_WAYPOINTS, 1);
        if (n < 0 || n % 4 != 0)
            return lindy_cfg_fail(err, errsz,
                                  "[trajectory] waypoints: expected 'x y z th; ...' with 4 numbers per point, at most %d points",
                                  LINDY_TRAJ_MAX_WAYPOINTS);
        t->nwaypoint = n / 4;
        for (int i = 0; i < n; i++) t->waypoint[i / 4][i % 4] = (lindy_real_t)d[i];
        return 0;
    }
    if (!strcmp(key, "repeat")) return set_integer(&t->repeat, key, v, 1, LINDY_TRAJ_MAX_REPEAT, err, errsz);
    return lindy_cfg_fail(err, errsz, "[trajectory] %s: unknown key (known: " KNOWN_KEYS ")", key);
}
