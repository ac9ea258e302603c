/* The [fault.N] sections of a scenario (see fault_spec.h). */
#include "fault_spec.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_text.h"

static const char *const g_kinds[LINDY_FAULT_NKINDS] = {
    "drive_fault",    "can_drop",          "bus_silence",         "camera_blackout", "occlusion", "frame_corrupt",
    "nan_torque",     "encoder_glitch",    "torque_saturation",   "tracking_divergence", "occluder",
    "payload_change",
};
static const char *const g_keys[LINDY_FAULT_NKEYS] = { "kind",      "at_s",       "duration_s", "target",
                                                       "rate",      "magnitude",  "limit_frac", "force_n",
                                                       "direction", "mass_kg",   "izz_kgm2" };
#define KINDS_TEXT                                                                                                     \
    "drive_fault | can_drop | bus_silence | camera_blackout | occlusion | frame_corrupt | nan_torque | "              \
    "encoder_glitch | torque_saturation | tracking_divergence | occluder | payload_change"
#define KEYS_TEXT "kind, at_s, duration_s, target, rate, magnitude, limit_frac, force_n, direction, mass_kg, izz_kgm2"
#define DIRECTIONS_TEXT "+x, -x, +y, -y, +z, -z"

/* The keys only some kinds take, with the kinds that take them (bits of lindy_fault_kind_t)
 * and the phrase that names those kinds in a refusal. */
#define KIND_BIT(k) (1u << (k))
static const struct {
    int key;
    unsigned kinds;
    const char *which;
} g_key_kinds[] = {
    { LINDY_FAULT_KEY_RATE, KIND_BIT(LINDY_FAULT_CAN_DROP) | KIND_BIT(LINDY_FAULT_FRAME_CORRUPT),
      "can_drop and frame_corrupt only" },
    { LINDY_FAULT_KEY_MAGNITUDE, KIND_BIT(LINDY_FAULT_ENCODER_GLITCH), "encoder_glitch only" },
    { LINDY_FAULT_KEY_LIMIT_FRAC, KIND_BIT(LINDY_FAULT_TORQUE_SATURATION), "torque_saturation only" },
    { LINDY_FAULT_KEY_FORCE, KIND_BIT(LINDY_FAULT_TRACKING_DIVERGENCE), "tracking_divergence only" },
    { LINDY_FAULT_KEY_DIRECTION, KIND_BIT(LINDY_FAULT_TRACKING_DIVERGENCE), "tracking_divergence only" },
    { LINDY_FAULT_KEY_MASS, KIND_BIT(LINDY_FAULT_PAYLOAD_CHANGE), "payload_change only" },
    { LINDY_FAULT_KEY_IZZ, KIND_BIT(LINDY_FAULT_PAYLOAD_CHANGE), "payload_change only" },
};

/* The keys a kind cannot do without: no default would say what the scenario means. */
static const struct {
    int kind, key;
} g_required[] = {
    { LINDY_FAULT_ENCODER_GLITCH, LINDY_FAULT_KEY_MAGNITUDE },
    { LINDY_FAULT_TORQUE_SATURATION, LINDY_FAULT_KEY_LIMIT_FRAC },
    { LINDY_FAULT_TRACKING_DIVERGENCE, LINDY_FAULT_KEY_FORCE },
    { LINDY_FAULT_PAYLOAD_CHANGE, LINDY_FAULT_KEY_MASS },
};

/* Decimal digits only, 1..max_digits of them, no leading zero unless the value is 0. */
static int parse_uint(const char *s, size_t max_digits, int *out)
{
    size_t n = strlen(s);
    if (n == 0 || n > max_digits || (n > 1 && s[0] == '0')) return -1;
    for (size_t i = 0; i < n; i++)
        if (!isdigit((unsigned char)s[i])) return -1;
    *out = atoi(s);
    return 0;
}

const char *lindy_fault_kind_name(int kind) { return kind >= 0 && kind < LINDY_FAULT_NKINDS ? g_kinds[kind] : "?"; }

const char *lindy_fault_key_name(int key) { return key >= 0 && key < LINDY_FAULT_NKEYS ? g_keys[key] : "?"; }

int lindy_fault_key_index(const char *key)
{
    for (int i = 0; key && i < LINDY_FAULT_NKEYS; i++)
        if (!strcmp(key, g_keys[i])) return i;
    return -1;
}

int lindy_fault_section_number(const char *s)
{
    if (!s) return 0;
    if (!strcmp(s, "fault")) return -1;
    if (strncmp(s, "fault.", 6) != 0) return 0;
    int v;
    if (parse_uint(s + 6, 6, &v) != 0 || v < 1 || v > LINDY_FAULT_NUMBER_MAX) return -1;
    return v;
}

void lindy_fault_spec_init(lindy_fault_spec_t *f, int number)
{
    memset(f, 0, sizeof *f);
    f->number = number;
    f->kind = -1;
    f->rate = 1.0;
    f->axis = 0;
    f->sign = 1;
}

void lindy_fault_direction(const lindy_fault_spec_t *f, double dir[3])
{
    dir[0] = dir[1] = dir[2] = 0.0;
    if (f && f->axis >= 0 && f->axis < 3) dir[f->axis] = f->sign < 0 ? -1.0 : 1.0;
}

lindy_fault_spec_t *lindy_fault_find(const lindy_fault_spec_t *tab, int n, int number)
{
    for (int i = 0; tab && i < n && i < LINDY_FAULT_MAX; i++)
        if (tab[i].number == number) return (lindy_fault_spec_t *)&tab[i];
    return NULL;
}

static int set_value(lindy_fault_spec_t *f, int k, const char *v, char *err, size_t errsz)
{
    const int n = f->number;
    double x = 0;
    int i;
    switch (k) {
    case LINDY_FAULT_KEY_KIND:
        for (i = 0; i < LINDY_FAULT_NKINDS && strcmp(v, g_kinds[i]); i++) {
        }
        if (i == LINDY_FAULT_NKINDS) return lindy_cfg_fail(err, errsz, "[fault.%d] kind = '%s': expected one of " KINDS_TEXT, n, v);
        f->kind = i;
        return 0;
    case LINDY_FAULT_KEY_TARGET:
        if (parse_uint(v, 2, &i) != 0 || i > LINDY_FAULT_TARGET_MAX)
            return lindy_cfg_fail(err, errsz, "[fault.%d] target = '%s': expected an integer in [0, %d] (drive node or leg, 0 = all)",
                                  n, v, LINDY_FAULT_TARGET_MAX);
        f->target = i;
        return 0;
    case LINDY_FAULT_KEY_RATE:
        if (lindy_cfg_number(v, &x) != 0 || x < 0 || x > 1)
            return lindy_cfg_fail(err, errsz, "[fault.%d] rate = '%s': expected a probability in [0, 1]", n, v);
        f->rate = x;
        return 0;
    case LINDY_FAULT_KEY_MAGNITUDE:
        if (lindy_cfg_number(v, &x) != 0 || x == 0 || fabs(x) > LINDY_FAULT_MAGNITUDE_MAX_DEG)
            return lindy_cfg_fail(err, errsz, "[fault.%d] magnitude = '%s': expected nonzero joint degrees in [-%g, %g]", n,
                                  v, LINDY_FAULT_MAGNITUDE_MAX_DEG, LINDY_FAULT_MAGNITUDE_MAX_DEG);
        f->magnitude_deg = x;
        return 0;
    case LINDY_FAULT_KEY_LIMIT_FRAC:
        if (lindy_cfg_number(v, &x) != 0 || !(x > 0) || x > 1)
            return lindy_cfg_fail(err, errsz, "[fault.%d] limit_frac = '%s': expected a fraction of the peak torque in (0, 1]",
                                  n, v);
        f->limit_frac = x;
        return 0;
    case LINDY_FAULT_KEY_FORCE:
        if (lindy_cfg_number(v, &x) != 0 || !(x > 0) || x > LINDY_FAULT_FORCE_MAX_N)
            return lindy_cfg_fail(err, errsz, "[fault.%d] force_n = '%s': expected newtons in (0, %g]", n, v,
                                  LINDY_FAULT_FORCE_MAX_N);
        f->force_n = x;
        return 0;
    case LINDY_FAULT_KEY_MASS:
        if (lindy_cfg_number(v, &x) != 0 || x < 0 || x > LINDY_FAULT_PAYLOAD_MAX_KG)
            return lindy_cfg_fail(err, errsz, "[fault.%d] mass_kg = '%s': expected the payload's mass in [0, %g] kg", n, v,
                                  LINDY_FAULT_PAYLOAD_MAX_KG);
        f->mass_kg = x;
        return 0;
    case LINDY_FAULT_KEY_IZZ:
        if (lindy_cfg_number(v, &x) != 0 || x < 0 || x > LINDY_FAULT_PAYLOAD_IZZ_MAX)
            return lindy_cfg_fail(err, errsz, "[fault.%d] izz_kgm2 = '%s': expected the payload's inertia about z_e in [0, %g] kg m^2",
                                  n, v, LINDY_FAULT_PAYLOAD_IZZ_MAX);
        f->izz_kgm2 = x;
        return 0;
    case LINDY_FAULT_KEY_DIRECTION:
        if (strlen(v) != 2 || (v[0] != '+' && v[0] != '-') || v[1] < 'x' || v[1] > 'z')
            return lindy_cfg_fail(err, errsz, "[fault.%d] direction = '%s': expected one of " DIRECTIONS_TEXT " (base frame)",
                                  n, v);
        f->axis = v[1] - 'x';
        f->sign = v[0] == '-' ? -1 : 1;
        return 0;
    default:
        if (lindy_cfg_number(v, &x) != 0 || x < 0 || x > 86400)
            return lindy_cfg_fail(err, errsz, "[fault.%d] %s = '%s': expected seconds in [0, 86400]", n, g_keys[k], v);
        if (k == LINDY_FAULT_KEY_AT) f->at_s = x;
        else f->duration_s = x;
        return 0;
    }
}

int lindy_fault_set(lindy_fault_spec_t *tab, int *n, int number, const char *key, const char *value, char *err,
                    size_t errsz)
{
    if (!tab || !n || !key || !value || *n < 0 || *n > LINDY_FAULT_MAX || number < 1)
        return lindy_cfg_fail(err, errsz, "[fault.%d]: bad argument", number);
    int k = lindy_fault_key_index(key);
    if (k < 0) return lindy_cfg_fail(err, errsz, "[fault.%d] %s: unknown key (known: " KEYS_TEXT ")", number, key);
    lindy_fault_spec_t *f = lindy_fault_find(tab, *n, number);
    if (!f) {
        if (*n >= LINDY_FAULT_MAX)
            return lindy_cfg_fail(err, errsz, "[fault.%d]: more than %d fault sections", number, LINDY_FAULT_MAX);
        f = &tab[(*n)++];
        lindy_fault_spec_init(f, number);
    }
    if (f->given & (1u << k)) return lindy_cfg_fail(err, errsz, "[fault.%d] %s: given twice", number, key);
    if (set_value(f, k, value, err, errsz) != 0) return -1;
    f->given |= 1u << k;
    return 0;
}

/* What a kind that takes no target acts on, for the refusal's message. */
static const char *whole_of(int kind)
{
    switch (kind) {
    case LINDY_FAULT_BUS_SILENCE: return "bus";
    case LINDY_FAULT_TRACKING_DIVERGENCE: return "platform";
    case LINDY_FAULT_OCCLUDER: return "image";
    case LINDY_FAULT_PAYLOAD_CHANGE: return "tool";
    default: return "camera link";
    }
}

int lindy_fault_check(const lindy_fault_spec_t *f, int *key, char *err, size_t errsz)
{
    int dummy;
    if (!key) key = &dummy;
    *key = -1;
    if (!f) return lindy_cfg_fail(err, errsz, "[fault.N]: bad argument");
    const int n = f->number, kind = f->kind;
    if (!(f->given & (1u << LINDY_FAULT_KEY_KIND)) || kind < 0 || kind >= LINDY_FAULT_NKINDS)
        return lindy_cfg_fail(err, errsz, "[fault.%d]: kind missing (expected one of " KINDS_TEXT ")", n);
    if (kind == LINDY_FAULT_PAYLOAD_CHANGE && f->duration_s != 0) {
        *key = LINDY_FAULT_KEY_DURATION;
        return lindy_cfg_fail(err, errsz,
                              "[fault.%d] duration_s = %g: payload_change is a step that stays (a later payload_change "
                              "sets the next payload); only 0 is accepted",
                              n, f->duration_s);
    }
    if (kind == LINDY_FAULT_DRIVE_FAULT && f->duration_s != 0) {
        *key = LINDY_FAULT_KEY_DURATION;
        return lindy_cfg_fail(err, errsz,
                              "[fault.%d] duration_s = %g: drive_fault latches until the master resets the drive; only 0 is accepted",
                              n, f->duration_s);
    }
    const int whole = kind == LINDY_FAULT_BUS_SILENCE || kind == LINDY_FAULT_CAMERA_BLACKOUT ||
                      kind == LINDY_FAULT_FRAME_CORRUPT || kind == LINDY_FAULT_TRACKING_DIVERGENCE ||
                      kind == LINDY_FAULT_OCCLUDER || kind == LINDY_FAULT_PAYLOAD_CHANGE;
    if (whole && (f->given & (1u << LINDY_FAULT_KEY_TARGET))) {
        *key = LINDY_FAULT_KEY_TARGET;
        return lindy_cfg_fail(err, errsz, "[fault.%d] target: does not apply to %s (it acts on the whole %s)", n,
                              g_kinds[kind], whole_of(kind));
    }
    for (size_t i = 0; i < sizeof g_key_kinds / sizeof g_key_kinds[0]; i++) {
        const int k = g_key_kinds[i].key;
        if ((g_key_kinds[i].kinds & KIND_BIT(kind)) || !(f->given & (1u << k))) continue;
        *key = k;
        return lindy_cfg_fail(err, errsz, "[fault.%d] %s: applies to %s, not to %s", n, g_keys[k], g_key_kinds[i].which,
                              g_kinds[kind]);
    }
    for (size_t i = 0; i < sizeof g_required / sizeof g_required[0]; i++) {
        const int k = g_required[i].key;
        if (g_required[i].kind != kind || (f->given & (1u << k))) continue;
        *key = LINDY_FAULT_KEY_KIND;
        return lindy_cfg_fail(err, errsz, "[fault.%d] %s: %s missing (no default would say what the fault is)", n,
                              g_kinds[kind], g_keys[k]);
    }
    if (kind == LINDY_FAULT_OCCLUDER && !(f->duration_s > 0)) {
        *key = (f->given & (1u << LINDY_FAULT_KEY_DURATION)) ? LINDY_FAULT_KEY_DURATION : LINDY_FAULT_KEY_KIND;
        return lindy_cfg_fail(err, errsz,
                              "[fault.%d] duration_s = %g: the occluder crosses the image in duration_s, which must be > 0",
                              n, f->duration_s);
    }
    return 0;
}

int lindy_fault_check_run(const lindy_fault_spec_t *f, double run_s, char *err, size_t errsz)
{
    if (!f) return lindy_cfg_fail(err, errsz, "[fault.N]: bad argument");
    if (f->at_s < run_s) return 0;
    return lindy_cfg_fail(err, errsz,
                          "[fault.%d] at_s = %g: not within the run, which may end %g s after the plant's start (the "
                          "shortest run of the plan): the fault might never fire",
                          f->number, f->at_s, run_s);
}
