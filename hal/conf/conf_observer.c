/* The [observer] section (conf_observer.h). */
#include "conf/conf_observer.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_text.h"

void lindy_conf_observer_defaults(lindy_conf_observer_t *o)
{
    memset(o, 0, sizeof *o);
    lindy_obs_defaults(&o->obs);
    /* The best measured configuration (README, "The firmware app"): the encoders fused, and the
     * image rows weighted for the +-2 px contour noise of the measured cases (uniform +-2 px is
     * 1.15 px rms). A clean image's contours are better than that (the edge fit's 0.3 px); the
     * scenarios that mean vision only on clean images say fusion = none, image_sigma_px = 0.3. */
    o->obs.fusion = 1;
    o->obs.image_sigma_px = LINDY_R(1.2);
    /* An occluder's border taken for a side is dropped at 2 px (cycle.h): no measured case without an
     * occluder changes, and the occluder crossing's worst observer error goes from 1.74 mm to
     * 0.25 mm (README, "Occlusion"). */
    o->gate_px = 2;
    lindy_edge_defaults(&o->edge);
    lindy_roipred_defaults(&o->roi);
    o->exposure_us = 500;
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
    { "window", 1, LINDY_OBS_MAX_WINDOW, 1 },  { "damping", 0, 1e6, 0 },            { "gain", 1e-6, 1, 0 },
    { "image_sigma_px", 1e-6, 100, 0 },       { "encoder_sigma_rad", 1e-12, 0.1, 0 }, { "model_sigma_rad", 0, 0.1, 0 },
    { "roi_px", 8, 128, 1 },                  { "exposure_us", 1, LINDY_PERIOD_US - 1, 1 },    { "div_resid_px", 1e-6, 1000, 0 },
    { "div_count", 1, 100000, 1 },            { "accel_noise_mps2", 1e-6, 1e4, 0 },  { "accel_noise_radps2", 1e-6, 1e5, 0 },
    { "jerk_noise_mps3", 1e-6, 1e7, 0 },       { "jerk_noise_radps3", 1e-6, 1e8, 0 },
    { "gate_px", 0, 100, 0 },
};
/* exposure_us: every ROI is exposed within its 2 ms cycle, so a longer one is refused where it
 * is read, at its line, rather than by lindy_conf_observer_check() without one. */
#define NNUM (int)(sizeof g_num / sizeof g_num[0])

static void set_num(lindy_conf_observer_t *o, const char *key, double d)
{
    if (!strcmp(key, "window")) { o->obs.window = (int)d; o->window_set = 1; }
    else if (!strcmp(key, "damping")) o->obs.damping = (lindy_real_t)d;
    else if (!strcmp(key, "gain")) o->obs.gain = (lindy_real_t)d;
    else if (!strcmp(key, "image_sigma_px")) o->obs.image_sigma_px = (lindy_real_t)d;
    else if (!strcmp(key, "encoder_sigma_rad")) { o->obs.encoder_sigma_rad = (lindy_real_t)d; o->encoder_sigma_set = 1; }
    else if (!strcmp(key, "model_sigma_rad")) o->obs.model_sigma_rad = (lindy_real_t)d;
    else if (!strcmp(key, "roi_px")) o->roi.roi_w = o->roi.roi_h = (int)d;
    else if (!strcmp(key, "exposure_us")) o->exposure_us = (int)d;
    else if (!strcmp(key, "div_resid_px")) o->obs.div_resid_px = (lindy_real_t)d;
    else if (!strcmp(key, "div_count")) o->obs.div_count = (int)d;
    else if (!strcmp(key, "accel_noise_mps2")) o->obs.accel_noise[0] = (lindy_real_t)d;
    else if (!strcmp(key, "accel_noise_radps2")) o->obs.accel_noise[1] = (lindy_real_t)d;
    else if (!strcmp(key, "jerk_noise_mps3")) o->obs.jerk_noise[0] = (lindy_real_t)d;
    else if (!strcmp(key, "jerk_noise_radps3")) o->obs.jerk_noise[1] = (lindy_real_t)d;
    else if (!strcmp(key, "gate_px")) o->gate_px = d;
}

int lindy_conf_observer_set(lindy_conf_observer_t *o, const char *key, const char *v, char *err, size_t errsz)
{
    int ch;
    if (!strcmp(key, "evolution")) {
        if (parse_choice(v, "const_vel", "const_accel", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] evolution = '%s': expected const_vel or const_accel", v);
        o->obs.evolution = ch ? LINDY_OBS_CONST_ACCEL : LINDY_OBS_CONST_VEL;
        return 0;
    }
    if (!strcmp(key, "fusion")) {
        if (parse_choice(v, "none", "encoders", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] fusion = '%s': expected none or encoders", v);
        o->obs.fusion = ch;
        return 0;
    }
    if (!strcmp(key, "velocity")) {
        if (parse_choice(v, "filter", "thesis", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] velocity = '%s': expected filter or thesis", v);
        o->obs.velocity = ch ? LINDY_OBS_VEL_THESIS : LINDY_OBS_VEL_FILTER;
        return 0;
    }
    if (!strcmp(key, "timestamps")) {
        if (parse_choice(v, "nominal", "exposure", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] timestamps = '%s': expected exposure or nominal", v);
        o->obs.exposure_time = ch;
        return 0;
    }
    if (!strcmp(key, "acquisition")) {
        if (parse_choice(v, "sequential", "simultaneous", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] acquisition = '%s': expected sequential or simultaneous", v);
        o->simultaneous = ch;
        /* one update per exposure, on its windows (one per leg of a four-axis robot: the
         * observer's robots); the window of ROIs then spans two exposures (README,
         * "Simultaneous acquisition") unless given */
        o->obs.rois_per_update = ch ? LINDY_CTL_NQ : 1;
        lindy_obs_opts_t d;
        lindy_obs_defaults(&d);
        if (!o->window_set) o->obs.window = ch ? 2 * LINDY_CTL_NQ : d.window;
        return 0;
    }
    if (!strcmp(key, "roi_schedule")) {
        if (parse_choice(v, "fixed", "alternate", &ch))
            return lindy_cfg_fail(err, errsz, "[observer] roi_schedule = '%s': expected alternate or fixed", v);
        o->roi.schedule = ch ? LINDY_ROIPRED_ALTERNATE : LINDY_ROIPRED_FIXED;
        return 0;
    }
    if (!strcmp(key, "accel_prior") || !strcmp(key, "robust") || !strcmp(key, "regrab")) {
        if (parse_choice(v, "off", "on", &ch)) return lindy_cfg_fail(err, errsz, "[observer] %s = '%s': expected on or off", key, v);
        if (!strcmp(key, "accel_prior")) o->obs.accel_prior = ch;
        else if (!strcmp(key, "regrab")) o->regrab = ch;
        else o->edge.robust = ch ? LINDY_EDGE_ROBUST_TUKEY : LINDY_EDGE_ROBUST_NONE;
        return 0;
    }
    for (int i = 0; i < NNUM; i++) {
        if (strcmp(key, g_num[i].key)) continue;
        double d;
        if (parse_num(v, g_num[i].lo, g_num[i].hi, &d) || (g_num[i].integer && d != floor(d)))
            return lindy_cfg_fail(err, errsz, "[observer] %s = '%s': expected %s in [%g, %g]", key, v,
                                  g_num[i].integer ? "an integer" : "a number", g_num[i].lo, g_num[i].hi);
        set_num(o, key, d);
        return 0;
    }
    return lindy_cfg_fail(err, errsz,
                          "[observer] %s: unknown key (known: acquisition, window, evolution, fusion, damping, gain, velocity, timestamps, "
                          "accel_prior, robust, regrab, gate_px, roi_schedule, image_sigma_px, encoder_sigma_rad, model_sigma_rad, roi_px, "
                          "exposure_us, div_resid_px, div_count, accel_noise_mps2, accel_noise_radps2, jerk_noise_mps3, jerk_noise_radps3)",
                          key);
}

int lindy_conf_observer_check(const lindy_conf_observer_t *o, char *err, size_t errsz)
{
    if (o->obs.window < o->obs.rois_per_update)
        return lindy_cfg_fail(err, errsz, "[observer] window = %d: simultaneous acquisition needs at least %d (one exposure's windows)",
                              o->obs.window, o->obs.rois_per_update);
    if (lindy_obs_check_opts(&o->obs) != LINDY_OK) return lindy_cfg_fail(err, errsz, "[observer]: options out of range");
    if (lindy_edge_check_opts(&o->edge) != LINDY_OK)
        return lindy_cfg_fail(err, errsz, "[observer]: edge-fit options out of range");
    if (o->exposure_us < 1 || o->exposure_us >= LINDY_PERIOD_US)
        return lindy_cfg_fail(err, errsz, "[observer] exposure_us = %d: must be shorter than the 2 ms cycle", o->exposure_us);
    return 0;
}

void lindy_conf_observer_to_cycle(const lindy_conf_observer_t *o, const lindy_robot_params_t *p, lindy_cycle_model_t *cm)
{
    cm->edge = o->edge;
    cm->roi = o->roi;
    cm->obs = o->obs;
    cm->acquisition = o->simultaneous ? LINDY_CYCLE_SIMULTANEOUS : LINDY_CYCLE_SEQUENTIAL;
    cm->gate_px = (lindy_real_t)o->gate_px;
    cm->regrab = o->regrab;
    cm->exposure_us = o->exposure_us;
    if (!o->encoder_sigma_set) {
        const double counts = (double)p->leg[0].act.encoder_counts * (double)p->leg[0].act.gear_ratio;
        cm->obs.encoder_sigma_rad = (lindy_real_t)(2 * 3.14159265358979323846 / counts / sqrt(12.0));
    }
}
