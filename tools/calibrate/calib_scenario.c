/* The scenario lindy-calibrate is given (calib_scenario.h). */
#define _GNU_SOURCE
#include "calib_scenario.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib_estimate.h"
#include "conf/conf_ini.h"
#include "conf/conf_set.h"
#include "conf/conf_text.h"

/* The [noise] keys of the believed camera's error, with sim/plant_config.c's ranges. */
typedef struct {
    const char *key;
    double max;
    size_t off;
} calib_key_t;
static const calib_key_t k_calib_keys[] = {
    { "calib_rot_deg", 180, offsetof(lindy_cam_calib_err_t, rot_deg) },
    { "calib_pos_m", 10, offsetof(lindy_cam_calib_err_t, pos_m) },
    { "calib_focal_frac", 0.5, offsetof(lindy_cam_calib_err_t, focal_frac) },
    { "calib_center_px", 1000, offsetof(lindy_cam_calib_err_t, center_px) },
    { "calib_k1", 1, offsetof(lindy_cam_calib_err_t, k1) },
};

/* [calibration] intrinsics: auto, none, all, or a comma list of focal (fx, fy), center (cx, cy), k1. */
static int parse_intrinsics(const char *value, unsigned *bits, int *autom, char *err, size_t errsz)
{
    static const struct { const char *name; unsigned bits; } names[] = {
        { "focal", LINDY_CALIB_FREE_FOCAL }, { "center", LINDY_CALIB_FREE_PP }, { "k1", LINDY_CALIB_FREE_K1 },
    };
    *autom = !strcmp(value, "auto");
    if (!strcmp(value, "none") || !strcmp(value, "all") || *autom) {
        *bits = value[0] == 'n' ? 0u : LINDY_CALIB_INTR_ALL;
        return 0;
    }
    char buf[LINDY_INI_VALUE_MAX + 1];
    snprintf(buf, sizeof buf, "%s", value);
    unsigned out = 0;
    for (char *save = NULL, *t = strtok_r(buf, ", ", &save); t; t = strtok_r(NULL, ", ", &save)) {
        size_t i = 0;
        while (i < sizeof names / sizeof names[0] && strcmp(t, names[i].name)) i++;
        if (i == sizeof names / sizeof names[0]) {
            out = 0; /* an unknown name: refused below */
            break;
        }
        out |= names[i].bits;
    }
    if (!out)
        return lindy_cfg_fail(err, errsz, "[calibration] intrinsics = '%s': expected auto, none, all, or a list of focal, center, k1", value);
    *bits = out;
    return 0;
}

static int on_section(void *user, const char *section, int line, char *err, size_t errsz)
{
    lindy_calib_scen_t *s = user;
    (void)line;
    snprintf(s->section, sizeof s->section, "%s", section);
    if (!strcmp(section, "calibration") || !strcmp(section, "scenario") || !strcmp(section, "trajectory") ||
        !strcmp(section, "controller") || !strcmp(section, "observer")) {
        s->in_copy = 0;
        return 0;
    }
    if (!lindy_cfg_section_owner(section))
        return lindy_cfg_fail(err, errsz, "unknown section [%s] (known: calibration, %s)", section, LINDY_CFG_SECTIONS);
    s->in_copy = 1;
    return lindy_cfg_text_add_section(s->copy, s->cap, section) ? lindy_cfg_fail(err, errsz, "too long") : 0;
}

static int on_key(void *user, const char *section, const char *key, const char *value, int line, char *err, size_t errsz)
{
    lindy_calib_scen_t *s = user;
    (void)line;
    double v;
    if (!strcmp(section, "calibration"))
        return !strcmp(key, "intrinsics") ? parse_intrinsics(value, &s->free_intr, &s->intr_auto, err, errsz)
                                          : lindy_calib_plan_set(&s->plan, key, value, err, errsz);
    if (!strcmp(section, "scenario")) {
        if (!strcmp(key, "name")) snprintf(s->name, sizeof s->name, "%s", value);
        else if (!strcmp(key, "robot")) snprintf(s->robot, sizeof s->robot, "%s", value);
        else if (!strcmp(key, "seed")) {
            if (lindy_cfg_number(value, &v) || v < 0 || v != floor(v) || v > 9.007199254740992e15)
                return lindy_cfg_fail(err, errsz, "[scenario] seed = '%s': expected an integer >= 0", value);
            s->seed = (uint64_t)v;
        }
        return 0; /* duration_s: the calibration's motion sets its own */
    }
    /* the keys the calibration's run needs are its own: joint space on the encoders, the largest windows, and no
     * divergence stop on windows without contours: the controller's edge fit searches +-5 px about contours
     * predicted through the uncalibrated camera, which misses most rods (2875 of 3203 cycles without a contour at
     * 1 deg / 5 mm, seed 2, whose run stopped on 10 in a row 0.2 s in), nor a camera stop after 0.2 s without a
     * usable frame (3 deg / 10 mm, seed 2, stopped 0.42 s in): the joint law runs on the encoders, and the
     * calibration's own search finds the rods in the frames */
    if (!strcmp(section, "controller"))
        return strcmp(key, "space") && strcmp(key, "degraded_max_s") && lindy_cfg_text_add_key(s->ctl, sizeof s->ctl, key, value) ? lindy_cfg_fail(err, errsz, "too long") : 0;
    if (!strcmp(section, "observer"))
        return strcmp(key, "roi_px") && strcmp(key, "fusion") && strcmp(key, "div_count") && lindy_cfg_text_add_key(s->obs, sizeof s->obs, key, value)
                   ? lindy_cfg_fail(err, errsz, "too long")
                   : 0;
    if (!s->in_copy) return 0; /* [trajectory]: the calibration's motion replaces it */
    if (!strcmp(section, "noise"))
        for (size_t i = 0; i < sizeof k_calib_keys / sizeof k_calib_keys[0]; i++) {
            const calib_key_t *k = &k_calib_keys[i];
            if (strcmp(key, k->key)) continue;
            if (lindy_cfg_number(value, &v) || !(v >= 0 && v <= k->max))
                return lindy_cfg_fail(err, errsz, "[noise] %s = '%s': expected a number in [0, %g]", key, value, k->max);
            *(double *)((char *)&s->calib + k->off) = v;
        }
    return lindy_cfg_text_add_key(s->copy, s->cap, key, value) ? lindy_cfg_fail(err, errsz, "too long") : 0;
}

int lindy_calib_scen_read(const char *path, const char *const *sets, int nsets, lindy_calib_scen_t *s, char *err, size_t errsz)
{
    static char text[LINDY_CFG_FILE_MAX + 2];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "calibration");
    snprintf(s->robot, sizeof s->robot, "quattro");
    s->seed = 1;
    lindy_calib_plan_defaults(&s->plan);
    s->free_intr = LINDY_CALIB_INTR_ALL;
    s->intr_auto = 1;
    s->cap = LINDY_CALIB_SCEN_TEXT_MAX;
    s->copy = malloc(s->cap);
    if (!s->copy) return lindy_cfg_fail(err, errsz, "out of memory");
    s->copy[0] = 0;
    char name[1100];
    if (lindy_cfg_read_with_sets(path, sets, nsets, text, name, sizeof name, err, errsz)) return -1;
    const lindy_ini_handler_t h = { on_section, on_key };
    if (lindy_ini_parse(text, name, &h, s, err, errsz)) return -1;
    char why[1024];
    if (lindy_calib_plan_check(&s->plan, why, sizeof why)) return lindy_cfg_fail(err, errsz, "%s: %s", path, why);
    return 0;
}

void lindy_calib_scen_free(lindy_calib_scen_t *s)
{
    if (!s) return;
    free(s->copy);
    s->copy = NULL;
}
