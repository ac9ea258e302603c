/* lindy-observe configuration; see observe_config.h. */
#include "observe_config.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config_text.h"

void lindy_observe_config_defaults(lindy_observe_config_t *c)
{
    memset(c, 0, sizeof *c);
    lindy_plant_config_defaults(&c->plant);
    c->plant.source = LINDY_PLANT_SRC_PLAYBACK;
    c->plant.camera = 1;
    lindy_obs_defaults(&c->obs);
    /* The best measured configuration (README, "The firmware app"): the encoders fused, and the
     * image rows weighted for the +-2 px contour noise of the measured cases (uniform +-2 px is
     * 1.15 px rms). A clean image's contours are better than that (the edge fit's 0.3 px); the
     * scenarios that mean vision only on clean images say fusion = none, image_sigma_px = 0.3. */
    c->obs.fusion = 1;
    c->obs.image_sigma_px = LINDY_R(1.2);
    lindy_edge_defaults(&c->edge);
    lindy_roipred_defaults(&c->roi);
    c->exposure_us = 500;
}

static int parse_num(const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    const double d = strtod(v, &end);
    while (*end == ' ' || *end == '\t') end++;
    if (end == v || *end || errno || !isfinite(d) || d < lo || d > hi) return -1;
    *out = d;
    return 0;
}

static int parse_choice(const char *v, const char *a, const char *b, int *out)
{
    if (!strcmp(v, a)) *out = 0;
    else if (!strcmp(v, b)) *out = 1;
    else return -1;
    return 0;
}

typedef struct {
    const char *key;
    double lo, hi;
    int integer;
} num_key_t;

static const num_key_t g_num[] = {
    { "window", 1, LINDY_OBS_MAX_WINDOW, 1 },  { "damping", 0, 1e6, 0 },          
    { "image_sigma_px", 1e-6, 100, 0 },       { "encoder_sigma_rad", 1e-12, 0.1, 0 }, { "model_sigma_rad", 0, 0.1, 0 },
    { "roi_px", 8, 128, 1 },                  { "exposure_us", 1, 20000, 1 },     { "div_resid_px", 1e-6, 1000, 0 },
    { "div_count", 1, 100000, 1 },            { "accel_noise_mps2", 1e-6, 1e4, 0 },  { "accel_noise_radps2", 1e-6, 1e5, 0 },
    { "jerk_noise_mps3", 1e-6, 1e7, 0 },       { "jerk_noise_radps3", 1e-6, 1e8, 0 },
};
#define NNUM (int)(sizeof g_num / sizeof g_num[0])

static void set_num(lindy_observe_config_t *c, const char *key, double d)
{
    if (!strcmp(key, "window")) c->obs.window = (int)d;
    else if (!strcmp(key, "damping")) c->obs.damping = (lindy_real_t)d;
    else if (!strcmp(key, "image_sigma_px")) c->obs.image_sigma_px = (lindy_real_t)d;
    else if (!strcmp(key, "encoder_sigma_rad")) { c->obs.encoder_sigma_rad = (lindy_real_t)d; c->encoder_sigma_set = 1; }
    else if (!strcmp(key, "model_sigma_rad")) c->obs.model_sigma_rad = (lindy_real_t)d;
    else if (!strcmp(key, "roi_px")) c->roi.roi_w = c->roi.roi_h = (int)d;
    else if (!strcmp(key, "exposure_us")) c->exposure_us = (int)d;
    else if (!strcmp(key, "div_resid_px")) c->obs.div_resid_px = (lindy_real_t)d;
    else if (!strcmp(key, "div_count")) c->obs.div_count = (int)d;
    else if (!strcmp(key, "accel_noise_mps2")) c->obs.accel_noise[0] = (lindy_real_t)d;
    else if (!strcmp(key, "accel_noise_radps2")) c->obs.accel_noise[1] = (lindy_real_t)d;
    else if (!strcmp(key, "jerk_noise_mps3")) c->obs.jerk_noise[0] = (lindy_real_t)d;
    else if (!strcmp(key, "jerk_noise_radps3")) c->obs.jerk_noise[1] = (lindy_real_t)d;
}

/* One key of the observer side; 1 when the key is not the observer's. */
static int set_observer_key(lindy_observe_config_t *c, const char *sec, const char *key, const char *v, char *err,
                            size_t errsz)
{
    if (!strcmp(sec, "noise")) {
        double d;
        if (!strcmp(key, "calib_rot_deg") || !strcmp(key, "calib_pos_m")) {
            if (parse_num(v, 0, strcmp(key, "calib_rot_deg") ? 10 : 180, &d))
                return lindy_cfg_fail(err, errsz, "[noise] %s = '%s': expected a number in [0, %s]", key, v,
                                      strcmp(key, "calib_rot_deg") ? "10" : "180");
            if (!strcmp(key, "calib_rot_deg")) c->calib_rot_deg = d;
            else c->calib_pos_m = d;
            return 0;
        }
        return 1;
    }
    if (!strcmp(sec, "scenario") && !strcmp(key, "name")) {
        snprintf(c->name, sizeof c->name, "%s", v);
        return 1;
    }
    if (strcmp(sec, "observer")) return 1;
    int ch;
    if (!strcmp(key, "evolution")) {
        if (parse_choice(v, "const_vel", "const_accel", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] evolution = '%s': expected const_vel or const_accel", v);
        c->obs.evolution = ch ? LINDY_OBS_CONST_ACCEL : LINDY_OBS_CONST_VEL;
        return 0;
    }
    if (!strcmp(key, "fusion")) {
        if (parse_choice(v, "none", "encoders", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] fusion = '%s': expected none or encoders", v);
        c->obs.fusion = ch;
        return 0;
    }
    if (!strcmp(key, "velocity")) {
        if (parse_choice(v, "filter", "thesis", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] velocity = '%s': expected filter or thesis", v);
        c->obs.velocity = ch ? LINDY_OBS_VEL_THESIS : LINDY_OBS_VEL_FILTER;
        return 0;
    }
    if (!strcmp(key, "timestamps")) {
        if (parse_choice(v, "nominal", "exposure", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] timestamps = '%s': expected exposure or nominal", v);
        c->obs.exposure_time = ch;
        return 0;
    }
    if (!strcmp(key, "roi_schedule")) {
        if (parse_choice(v, "fixed", "alternate", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] roi_schedule = '%s': expected alternate or fixed", v);
        c->roi.schedule = ch ? LINDY_ROIPRED_ALTERNATE : LINDY_ROIPRED_FIXED;
        return 0;
    }
    if (!strcmp(key, "accel_prior") || !strcmp(key, "robust")) {
        if (parse_choice(v, "off", "on", &ch)) return lindy_cfg_fail(err, errsz, "[observer] %s = '%s': expected on or off", key, v);
        if (!strcmp(key, "accel_prior")) c->obs.accel_prior = ch;
        else c->edge.robust = ch ? LINDY_EDGE_ROBUST_TUKEY : LINDY_EDGE_ROBUST_NONE;
        return 0;
    }
    for (int i = 0; i < NNUM; i++) {
        if (strcmp(key, g_num[i].key)) continue;
        double d;
        if (parse_num(v, g_num[i].lo, g_num[i].hi, &d) || (g_num[i].integer && d != floor(d)))
            return lindy_cfg_fail(err, errsz, "[observer] %s = '%s': expected %s in [%g, %g]", key, v,
                                  g_num[i].integer ? "an integer" : "a number", g_num[i].lo, g_num[i].hi);
        set_num(c, key, d);
        return 0;
    }
    return lindy_cfg_fail(err, errsz,
                          "[observer] %s: unknown key (known: window, evolution, fusion, damping, velocity, timestamps, "
                          "accel_prior, robust, roi_schedule, image_sigma_px, encoder_sigma_rad, model_sigma_rad, roi_px, "
                          "exposure_us, div_resid_px, div_count, accel_noise_mps2, accel_noise_radps2, jerk_noise_mps3, jerk_noise_radps3)",
                          key);
}

typedef struct {
    lindy_observe_config_t *c;
    char msg[512];
    int failed;
} ini_ctx_t;

static int on_key(void *user, const char *sec, const char *key, const char *v)
{
    ini_ctx_t *x = user;
    if (set_observer_key(x->c, sec, key, v, x->msg, sizeof x->msg) < 0) {
        x->failed = 1;
        return 0;
    }
    return 1;
}

int lindy_observe_config_load(lindy_observe_config_t *c, const char *path, char *err, size_t errsz)
{
    static char buf[LINDY_PLANT_CFG_FILE_MAX + 2];
    if (lindy_plant_config_read_file(path, buf, err, errsz)) return -1;
    if (lindy_plant_config_load_string(&c->plant, buf, path, err, errsz)) return -1;
    ini_ctx_t x = { c, "", 0 };
    const int line = ini_parse_string(buf, on_key, &x);
    if (line == 0) return 0;
    if (x.failed) return lindy_cfg_fail(err, errsz, "%s:%d: %s", path, line, x.msg);
    return lindy_cfg_fail(err, errsz, "%s:%d: syntax error", path, line);
}

int lindy_observe_config_set(lindy_observe_config_t *c, const char *assignment, char *err, size_t errsz)
{
    char sec[64], key[64];
    const char *dot = strchr(assignment, '.'), *eq = strchr(assignment, '=');
    if (!dot || !eq || dot > eq || dot - assignment >= (long)sizeof sec || eq - dot - 1 >= (long)sizeof key ||
        dot == assignment || eq == dot + 1)
        return lindy_cfg_fail(err, errsz, "--set '%s': expected section.key=value", assignment);
    memcpy(sec, assignment, (size_t)(dot - assignment));
    sec[dot - assignment] = 0;
    memcpy(key, dot + 1, (size_t)(eq - dot - 1));
    key[eq - dot - 1] = 0;
    const char *v = eq + 1;
    const int rc = set_observer_key(c, sec, key, v, err, errsz);
    if (rc <= 0) return rc;
    return lindy_plant_config_set(&c->plant, sec, key, v, err, errsz) < 0 ? -1 : 0;
}

int lindy_observe_config_check(const lindy_observe_config_t *c, char *err, size_t errsz)
{
    if (c->plant.source != LINDY_PLANT_SRC_PLAYBACK)
        return lindy_cfg_fail(err, errsz, "[plant] source = %s: lindy-observe moves the plant itself (playback only)",
                              lindy_plant_src_name(c->plant.source));
    if (c->plant.mode != LINDY_PLANT_LOCKSTEP)
        return lindy_cfg_fail(err, errsz, "[plant] mode = realtime: lindy-observe runs in lockstep only");
    if (lindy_plant_config_check(&c->plant, err, errsz)) return -1;
    if (lindy_obs_check_opts(&c->obs) != LINDY_OK) return lindy_cfg_fail(err, errsz, "[observer]: options out of range");
    if (lindy_edge_check_opts(&c->edge) != LINDY_OK)
        return lindy_cfg_fail(err, errsz, "[observer]: edge-fit options out of range");
    if (c->exposure_us >= 2000) return lindy_cfg_fail(err, errsz, "[observer] exposure_us = %d: must be shorter than the 2 ms cycle",
                                                      c->exposure_us);
    return 0;
}
