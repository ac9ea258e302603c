/* Dynamic parameter files (conf_params.h). */
#include "conf/conf_params.h"

#include <math.h>
#include <string.h>

#include "conf/conf_ini.h"
#include "conf/conf_text.h"

typedef struct {
    const lindy_model_t *m;
    const char *robot;
    lindy_regr_layout_t lay;
    char name[LINDY_REGR_MAX_NP][LINDY_REGR_NAME_LEN];
    lindy_real_t pi[LINDY_REGR_MAX_NP];
    int seen[LINDY_REGR_MAX_NP];
    int robot_seen;
    char section[LINDY_INI_NAME_MAX + 1];
} ctx_t;

/* Section and key of a parameter's name: "leg1.upper.M" is [leg1] upper.M. */
static void split(const char *name, char *sec, size_t secsz, const char **key)
{
    const char *dot = strchr(name, '.');
    const size_t n = dot ? (size_t)(dot - name) : 0;
    snprintf(sec, secsz, "%.*s", (int)n, name);
    *key = dot ? dot + 1 : name;
}

/* Kinds whose value cannot be negative: every one but the first moments. */
static int nonneg(lindy_par_kind_t k) { return k != LINDY_PAR_MX && k != LINDY_PAR_MZ; }

static int known_section(const ctx_t *x, const char *sec)
{
    if (!strcmp(sec, "params")) return 1;
    for (int j = 0; j < x->lay.np; j++) {
        char s[LINDY_REGR_NAME_LEN];
        const char *k;
        split(x->name[j], s, sizeof s, &k);
        if (!strcmp(s, sec)) return 1;
    }
    return 0;
}

static int on_section(void *user, const char *sec, int line, char *err, size_t errsz)
{
    ctx_t *x = user;
    (void)line;
    if (!known_section(x, sec))
        return lindy_cfg_fail(err, errsz, "[%s]: unknown section (a parameter file has [params] and the owners of the robot's "
                                          "parameters: [leg1] .. [tool], [payload])", sec);
    snprintf(x->section, sizeof x->section, "%s", sec);
    return 0;
}

static int on_key(void *user, const char *sec, const char *key, const char *v, int line, char *err, size_t errsz)
{
    ctx_t *x = user;
    (void)line;
    if (!strcmp(sec, "params")) {
        if (strcmp(key, "robot")) return lindy_cfg_fail(err, errsz, "[params] %s: unknown key (known: robot)", key);
        if (x->robot_seen) return lindy_cfg_fail(err, errsz, "[params] robot: given twice");
        if (strcmp(v, x->robot))
            return lindy_cfg_fail(err, errsz, "[params] robot = '%s': the parameters are for another robot than '%s'", v, x->robot);
        x->robot_seen = 1;
        return 0;
    }
    for (int j = 0; j < x->lay.np; j++) {
        char s[LINDY_REGR_NAME_LEN];
        const char *k;
        split(x->name[j], s, sizeof s, &k);
        if (strcmp(s, sec) || strcmp(k, key)) continue;
        if (x->seen[j]) return lindy_cfg_fail(err, errsz, "[%s] %s: given twice", sec, key);
        double d;
        if (lindy_cfg_number(v, &d) || !isfinite(d))
            return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected a finite number", sec, key, v);
        if ((nonneg(x->lay.par[j].kind) && d < 0) || fabs(d) > LINDY_CONF_PARAMS_ABS_MAX)
            return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected a number in [%g, %g]", sec, key, v,
                                  nonneg(x->lay.par[j].kind) ? 0.0 : -LINDY_CONF_PARAMS_ABS_MAX, LINDY_CONF_PARAMS_ABS_MAX);
        x->pi[j] = (lindy_real_t)d;
        x->seen[j] = 1;
        return 0;
    }
    return lindy_cfg_fail(err, errsz, "[%s] %s: unknown key (not a parameter of robot '%s')", sec, key, x->robot);
}

static int names(ctx_t *x)
{
    if (lindy_regr_layout(x->m, &x->lay) != LINDY_OK) return -1;
    for (int j = 0; j < x->lay.np; j++)
        if (lindy_regr_par_name(&x->lay, j, x->name[j], LINDY_REGR_NAME_LEN) != LINDY_OK) return -1;
    return 0;
}

int lindy_conf_params_load(const lindy_model_t *m, const char *robot, const char *path, lindy_robot_params_t *p,
                           lindy_regr_payload_t *payload, char *err, size_t errsz)
{
    static char buf[LINDY_CFG_FILE_MAX + 2];
    static ctx_t x;
    if (!m || !robot || !path || !p || !payload) return lindy_cfg_fail(err, errsz, "parameter file: bad argument");
    memset(&x, 0, sizeof x);
    x.m = m;
    x.robot = robot;
    if (names(&x)) return lindy_cfg_fail(err, errsz, "%s: robot '%s' has no parameter layout", path, robot);
    if (lindy_cfg_read_file(path, buf, err, errsz)) return -1;
    static const lindy_ini_handler_t h = { on_section, on_key };
    if (lindy_ini_parse(buf, path, &h, &x, err, errsz)) return -1;
    if (!x.robot_seen) return lindy_cfg_fail(err, errsz, "%s: [params] robot: missing", path);
    for (int j = 0; j < x.lay.np; j++)
        if (!x.seen[j]) {
            char s[LINDY_REGR_NAME_LEN];
            const char *k;
            split(x.name[j], s, sizeof s, &k);
            return lindy_cfg_fail(err, errsz, "%s: [%s] %s: missing (every parameter of the robot is required, %d in all)", path, s,
                                  k, x.lay.np);
        }
    if (lindy_regr_unpack(m, &x.lay, x.pi, p, payload) != LINDY_OK)
        return lindy_cfg_fail(err, errsz, "%s: the parameters are not those of a physical robot of this geometry (a mass centre "
                                          "off its element, or a negative central moment of inertia)", path);
    static lindy_model_t check;
    char why[256];
    return lindy_conf_params_model(&check, p, payload, why, sizeof why) ? lindy_cfg_fail(err, errsz, "%s: %s", path, why) : 0;
}

int lindy_conf_params_model(lindy_model_t *out, const lindy_robot_params_t *p, const lindy_regr_payload_t *payload,
                            char *err, size_t errsz)
{
    lindy_model_err_t me;
    if (lindy_model_init(out, p, &me) != LINDY_OK) return lindy_cfg_fail(err, errsz, "the model refuses the parameters: %s", me.what);
    if (payload->mass_kg > 0 &&
        lindy_model_set_payload(out, payload->mass_kg, payload->izz_kgm2, payload->com_z_m) != LINDY_OK)
        return lindy_cfg_fail(err, errsz, "the model refuses the payload (%g kg)", (double)payload->mass_kg);
    return 0;
}

int lindy_conf_params_write(FILE *f, const lindy_model_t *m, const char *robot, const lindy_real_t *pi, const char *comment)
{
    static ctx_t x;
    if (!f || !m || !robot || !pi) return -1;
    memset(&x, 0, sizeof x);
    x.m = m;
    if (names(&x)) return -1;
    int bad = 0;
    if (comment) bad |= fprintf(f, "; %s\n", comment) < 0;
    bad |= fprintf(f, "[params]\nrobot = %s\n", robot) < 0;
    char cur[LINDY_REGR_NAME_LEN] = "";
    for (int j = 0; j < x.lay.np; j++) {
        char s[LINDY_REGR_NAME_LEN];
        const char *k;
        split(x.name[j], s, sizeof s, &k);
        if (strcmp(s, cur)) {
            bad |= fprintf(f, "\n[%s]\n", s) < 0;
            snprintf(cur, sizeof cur, "%s", s);
        }
        bad |= fprintf(f, "%s = %.17g\n", k, (double)pi[j]) < 0;
    }
    return bad ? -1 : 0;
}
