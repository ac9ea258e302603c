/* Configuration of the plant process (see plant_config.h). */
#define _GNU_SOURCE
#include "plant_config.h"

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_ini.h"
#include "conf/conf_set.h"
#include "conf/conf_text.h"
#include "ee_sensor.h"
#include "conf/conf_traj.h"
#include "lcm_link.h"
#include "traj/traj_se3.h"
#include "traj_source.h"

//---------------------------------------------------------------- key table

typedef enum {
    K_NUM,      /* double in [lo, hi] (lo excluded when lo_open) */
    K_SEED,     /* unsigned 64-bit integer */
    K_STR,      /* string up to LINDY_PLANT_CFG_STR */
    K_ROBOT,    /* parameter-set name */
    K_MODE,     /* lockstep | realtime | sync */
    K_SOURCE,   /* lcm | playback | stub */
    K_ONOFF,    /* off | on */
    K_NAME,     /* free text the plant does not use, at most LINDY_CFG_NAME_MAX characters */
} kind_t;

typedef struct {
    const char *section, *key;
    kind_t kind;
    double lo, hi;
    int lo_open;
    size_t off; /* offset of the field in lindy_plant_config_t (K_NUM, K_STR); 0 for a
                 * number that is only checked (offset 0 is robot, a string) */
} key_def_t;

/* The parameter sets the plant simulates: a robot joins the list once its
 * plant meets the exact IDM check (lindy-idm-check). */
#define PLANT_ROBOTS "quattro | delta | three_rrr | orthoglide | five_bar | gough_stewart"

static int plant_models(const char *name)
{
    static const char *const known[] = { "quattro", "delta", "three_rrr", "orthoglide", "five_bar", "gough_stewart" };
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
        if (!strcmp(name, known[i])) return lindy_params_find(name) != NULL;
    return 0;
}

#define CFG(f) offsetof(lindy_plant_config_t, f)

static const key_def_t g_keys[] = {
    { "scenario", "name", K_NAME, 0, 0, 0, 0 },
    { "scenario", "robot", K_ROBOT, 0, 0, 0, 0 },
    { "scenario", "duration_s", K_NUM, 0, LINDY_CFG_RUN_MAX_S, 1, CFG(duration_s) },
    { "scenario", "seed", K_SEED, 0, 0, 0, 0 },
    { "noise", "geometry_m", K_NUM, 0, 0.01, 0, CFG(noise.geometry_m) },
    { "noise", "mass_frac", K_NUM, 0, 0.99, 0, CFG(noise.mass_frac) },
    { "noise", "friction_frac", K_NUM, 0, 0.99, 0, CFG(noise.friction_frac) },
    { "noise", "rod_radius_m", K_NUM, 0, 0.005, 0, CFG(noise.rod_radius_m) },
    { "noise", "payload_kg", K_NUM, 0, 20, 0, CFG(noise.payload_kg) },
    { "noise", "payload_izz_kgm2", K_NUM, 0, 1, 0, CFG(noise.payload_izz) },
    { "noise", "payload_com_z_m", K_NUM, -0.5, 0.5, 0, CFG(noise.payload_com_z) },
    { "noise", "image_px", K_NUM, 0, 1e6, 0, CFG(camera_image_px) },
    { "noise", "calib_rot_deg", K_NUM, 0, 180, 0, CFG(calib.rot_deg) },
    { "noise", "calib_pos_m", K_NUM, 0, 10, 0, CFG(calib.pos_m) },
    { "noise", "calib_focal_frac", K_NUM, 0, 0.5, 0, CFG(calib.focal_frac) },
    { "noise", "calib_center_px", K_NUM, 0, 1000, 0, CFG(calib.center_px) },
    { "noise", "calib_k1", K_NUM, 0, 1, 0, CFG(calib.k1) },
    { "noise", "ee_noise_m", K_NUM, 0, 0.01, 0, CFG(ee_noise_m) },
    { "noise", "ee_noise_deg", K_NUM, 0, 10, 0, CFG(ee_noise_deg) },
    { "noise", "ee_latency_s", K_NUM, 0, LINDY_EE_SENSOR_LATENCY_MAX_S, 0, CFG(ee_latency_s) },
    { "plant", "dt_s", K_NUM, 0, LINDY_PERIOD_S, 1, CFG(dt_s) },
    { "plant", "mode", K_MODE, 0, 0, 0, 0 },
    { "plant", "source", K_SOURCE, 0, 0, 0, 0 },
    { "plant", "lcm_url", K_STR, 1, 0, 0, CFG(lcm_url) },
    { "plant", "log", K_STR, 0, 0, 0, CFG(log_path) },
    { "plant", "ack_timeout_s", K_NUM, 0.001, 3600, 0, CFG(ack_timeout_s) },
    { "plant", "can_bus", K_STR, 1, 0, 0, CFG(can_bus) },
    { "camera", "enabled", K_ONOFF, 0, 0, 0, 0 },
    /* the frame of a request arrives within a cycle of its exposure's end (DESIGN §1): from about
     * 6 ms on the controller has dropped the request (its ring of 4) and stops on the camera */
    { "camera", "transfer_us", K_NUM, 0, LINDY_PERIOD_US, 0, CFG(camera_transfer_us) },
    { "camera", "pixel_rate_mpx_s", K_NUM, 1, 10000, 0, CFG(camera_pixel_rate_mpx_s) },
};
#define NKEYS (sizeof g_keys / sizeof g_keys[0])

/* --duration: the plant's own run, which may outlast the scenario's (lindy-run lets the plant run
 * past the controller's plan for its boot); a day, as the plant keeps nothing of it in memory. */
static const key_def_t g_cli_duration = { "scenario", "duration_s", K_NUM, 0, LINDY_PLANT_DURATION_MAX_S, 1, CFG(duration_s) };

#define KNOWN_SECTIONS "known: " LINDY_CFG_SECTIONS

//---------------------------------------------------------------- helpers

/* Sections whose keys belong to other processes (conf/conf_text.h): skipped unread. */
static int is_foreign(const char *section)
{
    const unsigned owner = lindy_cfg_section_owner(section);
    return owner != 0 && !(owner & LINDY_CFG_OWNER_PLANT);
}

int lindy_plant_config_section_known(const char *section)
{
    if (!section) return 0;
    if (is_foreign(section) || lindy_fault_section_number(section) > 0 || !strcmp(section, "trajectory")) return 1;
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(section, g_keys[i].section)) return 1;
    return 0;
}

static int parse_seed(const char *s, uint64_t *out)
{
    if (!isdigit((unsigned char)s[0])) return -1;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end) return -1;
    *out = (uint64_t)v;
    return 0;
}

/* Index of s in the list, or -1. */
static int choice(const char *s, const char *const *list, int n)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(s, list[i])) return i;
    return -1;
}

static void known_keys(const char *section, char *out, size_t n)
{
    size_t len = 0;
    out[0] = 0;
    for (size_t i = 0; i < NKEYS && len < n; i++)
        if (!strcmp(g_keys[i].section, section))
            len += (size_t)snprintf(out + len, n - len, "%s%s", len ? ", " : "", g_keys[i].key);
}

static const key_def_t *find_key(const char *section, const char *key)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(g_keys[i].section, section) && !strcmp(g_keys[i].key, key)) return &g_keys[i];
    return NULL;
}

//---------------------------------------------------------------- one key

static int set_num(lindy_plant_config_t *c, const key_def_t *k, const char *v, char *err, size_t errsz)
{
    double x;
    int ok = lindy_cfg_number(v, &x) == 0 && (k->lo_open ? x > k->lo : x >= k->lo) && x <= k->hi;
    if (!ok)
        return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected a number in %c%g, %g]", k->section, k->key, v,
                              k->lo_open ? '(' : '[', k->lo, k->hi);
    if (k->off) *(double *)((char *)c + k->off) = x;
    return 0;
}

static int set_str(lindy_plant_config_t *c, const key_def_t *k, const char *v, char *err, size_t errsz)
{
    size_t n = strlen(v);
    if (n >= LINDY_PLANT_CFG_STR || (k->lo > 0 && n == 0))
        return lindy_cfg_fail(err, errsz, "[%s] %s: expected %s text of at most %d characters", k->section, k->key,
                              k->lo > 0 ? "non-empty" : "a", LINDY_PLANT_CFG_STR - 1);
    memcpy((char *)c + k->off, v, n + 1);
    return 0;
}

static int set_enum(lindy_plant_config_t *c, const key_def_t *k, const char *v, char *err, size_t errsz)
{
    static const char *const modes[] = { "lockstep", "realtime", "sync" }, *const srcs[] = { "lcm", "playback", "stub", "can" };
    const char *const *list = k->kind == K_MODE ? modes : srcs;
    int n = k->kind == K_MODE ? 3 : 4;
    int i = choice(v, list, n);
    if (i < 0) {
        char all[128];
        size_t len = 0;
        for (int j = 0; j < n; j++) len += (size_t)snprintf(all + len, sizeof all - len, "%s%s", j ? " | " : "", list[j]);
        return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected one of %s", k->section, k->key, v, all);
    }
    if (k->kind == K_MODE) c->mode = (lindy_plant_mode_t)i;
    else c->source = (lindy_plant_src_t)i;
    return 0;
}

static int set_value(lindy_plant_config_t *c, const key_def_t *k, const char *v, char *err, size_t errsz)
{
    switch (k->kind) {
    case K_NUM: return set_num(c, k, v, err, errsz);
    case K_STR: return set_str(c, k, v, err, errsz);
    case K_ONOFF:
        if (strcmp(v, "on") && strcmp(v, "off"))
            return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected one of off | on", k->section, k->key, v);
        c->camera = !strcmp(v, "on");
        return 0;
    case K_MODE:
    case K_SOURCE: return set_enum(c, k, v, err, errsz);
    case K_SEED:
        if (parse_seed(v, &c->noise.seed) != 0)
            return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected an integer in [0, 18446744073709551615]",
                                  k->section, k->key, v);
        return 0;
    case K_ROBOT:
        if (!plant_models(v) || strlen(v) >= sizeof c->robot)
            return lindy_cfg_fail(err, errsz, "[%s] %s = '%s': expected one of " PLANT_ROBOTS, k->section, k->key, v);
        snprintf(c->robot, sizeof c->robot, "%s", v);
        return 0;
    case K_NAME:
        if (strlen(v) > LINDY_CFG_NAME_MAX)
            return lindy_cfg_fail(err, errsz, "[%s] %s: longer than %d characters", k->section, k->key, LINDY_CFG_NAME_MAX);
        return 0;
    }
    return lindy_cfg_fail(err, errsz, "[%s] %s: internal error", k->section, k->key);
}

const lindy_fault_spec_t *lindy_plant_config_fault(const lindy_plant_config_t *c, int number)
{
    return c ? lindy_fault_find(c->faults, c->nfaults, number) : NULL;
}

int lindy_plant_config_set(lindy_plant_config_t *c, const char *section, const char *key, const char *value, char *err,
                           size_t errsz)
{
    if (!c || !section || !key || !value) return lindy_cfg_fail(err, errsz, "NULL argument");
    if (is_foreign(section)) return 1;
    int fn = lindy_fault_section_number(section);
    if (fn < 0) return lindy_cfg_fail(err, errsz, "[%s]: %s", section, LINDY_FAULT_SECTION_HELP);
    if (fn > 0) return lindy_fault_set(c->faults, &c->nfaults, fn, key, value, err, errsz);
    if (!strcmp(section, "trajectory")) return lindy_traj_config_set(&c->traj, key, value, err, errsz);
    if (!lindy_plant_config_section_known(section))
        return lindy_cfg_fail(err, errsz, "[%s]: unknown section (" KNOWN_SECTIONS ")", section);
    const key_def_t *k = find_key(section, key);
    if (!k) {
        char known[512];
        known_keys(section, known, sizeof known);
        return lindy_cfg_fail(err, errsz, "[%s] %s: unknown key (known: %s)", section, key, known);
    }
    return set_value(c, k, value, err, errsz);
}

//---------------------------------------------------------------- defaults and checks

/* Why the [trajectory] is refused, or NULL: the planner's reason (naming the key), or where the
 * planned motion leaves the robot's workspace. Planned here, for every source, so that the
 * plant refuses the files the controller refuses (tools/ctl/ctl_config.h) and never plays a
 * motion the robot cannot make. */
/* A platform that turns freely (the Gough-Stewart) has no X4 motion: its playback is the
 * SE(3) circle of the spec (lindy_traj_se3_from_spec), planned here; whether the legs reach
 * every pose of it shows at run time, as the core's IKM status of the playback. */
static const char *se3_refused(const lindy_plant_config_t *c, const lindy_robot_params_t *p)
{
    lindy_traj_se3_t s;
    const double home[3] = { p->home[0], p->home[1], p->home[2] };
    const char *why = NULL;
    return lindy_traj_se3_from_spec(&s, &c->traj, home, &why) ? why : NULL;
}

static const char *traj_refused(const lindy_plant_config_t *c)
{
    /* large; the configuration is read before any thread starts */
    static lindy_traj_t t;
    static lindy_model_t m;
    static char why_motion[448];
    /* the last verdict: the load and lindy_plant_config_check() judge the same spec, and sampling
     * an hour-long motion takes about a second */
    static lindy_traj_spec_t last_spec;
    static char last_robot[sizeof c->robot];
    static const char *last_why;
    static int have_last;
    if (have_last && !memcmp(&last_spec, &c->traj, sizeof last_spec) && !strcmp(last_robot, c->robot)) return last_why;
    const lindy_robot_params_t *p = lindy_params_find(c->robot);
    const char *why = NULL;
    if (!p) why = "the robot is unknown";
    else if (LINDY_WITH_FREE_ROTATION && p->free_rotation) why = se3_refused(c, p);
    else if (lindy_traj_init(&t, &c->traj, p->home, &why) != LINDY_OK) why = why ? why : "cannot be planned";
    else if (lindy_model_init(&m, p, NULL) != LINDY_OK) why = "the robot has no model";
    else if (lindy_traj_config_check_motion(&t, &m, why_motion, sizeof why_motion)) why = why_motion;
    else why = NULL;
    last_spec = c->traj;
    snprintf(last_robot, sizeof last_robot, "%s", c->robot);
    last_why = why;
    have_last = 1;
    return why;
}

void lindy_plant_config_defaults(lindy_plant_config_t *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->robot, sizeof c->robot, "quattro");
    c->duration_s = 3.0;
    c->noise.seed = 1;
    lindy_traj_spec_defaults(&c->traj);
    c->dt_s = 0.00025;
    c->mode = LINDY_PLANT_LOCKSTEP;
    c->source = LINDY_PLANT_SRC_LCM;
    snprintf(c->lcm_url, sizeof c->lcm_url, "%s", LINDY_LCM_URL_DEFAULT);
    c->ack_timeout_s = 5.0;
    c->cpu = -1;
    snprintf(c->can_bus, sizeof c->can_bus, "auto");
    c->camera_transfer_us = 100;
    c->camera_pixel_rate_mpx_s = 80;
    c->ee_noise_m = 1e-4;
    c->ee_noise_deg = 0.01;
    c->ee_latency_s = 0.004; /* two frames at 500 Hz: sim/ee_sensor.h */
}

/* What a platform that turns freely (the Gough-Stewart) cannot have: the stub's law, an IDM
 * at an X4 pose (sim/stub_ctl.h); an occlusion of one leg, whose camera bodies the fault
 * takes as the two rods of an RSS leg (sim/faults.c), where an S-P-S leg has one piston. */
static int free_rotation_refused(const lindy_plant_config_t *c, char *err, size_t errsz)
{
    if (c->source == LINDY_PLANT_SRC_STUB)
        return lindy_cfg_fail(err, errsz, "[plant] source = stub: robot '%s' turns freely and the stub's law takes an "
                                          "X4 pose; use source = can (a CiA 402 master), lcm or playback", c->robot);
    for (int i = 0; i < c->nfaults; i++)
        if (c->faults[i].kind == LINDY_FAULT_OCCLUSION && c->faults[i].target != 0)
            return lindy_cfg_fail(err, errsz, "[fault.%d] occlusion of leg %d: robot '%s' has one piston per leg, "
                                              "the fault covers the two rods of an RSS leg (target = 0 covers all)",
                                  c->faults[i].number, c->faults[i].target, c->robot);
    return 0;
}

int lindy_plant_config_check(const lindy_plant_config_t *c, char *err, size_t errsz)
{
    if (!plant_models(c->robot))
        return lindy_cfg_fail(err, errsz, "[scenario] robot = '%s': the plant models only: " PLANT_ROBOTS, c->robot);
    const char *why = traj_refused(c);
    if (why) return lindy_cfg_fail(err, errsz, "[trajectory]: %s", why);
    double n = round(LINDY_PERIOD_S / c->dt_s);
    if (n < 1 || fabs(n * c->dt_s - LINDY_PERIOD_S) > 1e-12)
        return lindy_cfg_fail(err, errsz, "[plant] dt_s = %g: must divide the control period %g s", c->dt_s, LINDY_PERIOD_S);
    if (c->mode == LINDY_PLANT_SYNC && c->source != LINDY_PLANT_SRC_CAN)
        return lindy_cfg_fail(err, errsz, "[plant] mode = sync: the master's SYNC paces the plant, so source = can only "
                                          "(source is %s)", lindy_plant_src_name(c->source));
    if (c->nfaults < 0 || c->nfaults > LINDY_FAULT_MAX) return lindy_cfg_fail(err, errsz, "[fault.N]: bad fault count");
    const lindy_robot_params_t *p = lindy_params_find(c->robot);
    for (int i = 0; i < c->nfaults; i++) {
        int key;
        const lindy_fault_spec_t *f = &c->faults[i];
        if (lindy_fault_check(f, &key, err, errsz) != 0) return -1;
        if (f->target > p->nleg)
            return lindy_cfg_fail(err, errsz, "[fault.%d] target = %d: robot '%s' has %d drives and legs", f->number,
                                  f->target, c->robot, p->nleg);
    }
    if (LINDY_WITH_FREE_ROTATION && p->free_rotation) return free_rotation_refused(c, err, errsz);
    return 0;
}

//---------------------------------------------------------------- INI text

/* Where each [fault.N] section and its keys are in the text: the whole-section
 * rules are checked after the last key of a section has been read, at the
 * line of the key at fault. */
typedef struct {
    int number, header;             /* N and the line of its header */
    int key[LINDY_FAULT_NKEYS];     /* line of each key, 0 when absent */
} fault_lines_t;

typedef struct {
    lindy_plant_config_t *c;
    fault_lines_t f[LINDY_FAULT_MAX];
    int n;
    fault_lines_t *cur;             /* the fault section being read; NULL outside one */
    lindy_traj_lines_t traj;
    int in_traj;                    /* reading the [trajectory] section */
} load_t;

/* A section header, judged here so that an empty unknown or surplus section is refused too
 * (the reader has refused a repeated one). */
static int on_section(void *user, const char *sec, int line, char *err, size_t errsz)
{
    load_t *x = user;
    x->cur = NULL;
    x->in_traj = !strcmp(sec, "trajectory");
    if (x->in_traj) x->traj.header = line;
    const int fn = lindy_fault_section_number(sec);
    if (fn < 0) return lindy_cfg_fail(err, errsz, "[%s]: %s", sec, LINDY_FAULT_SECTION_HELP);
    if (fn == 0) {
        if (lindy_plant_config_section_known(sec)) return 0;
        return lindy_cfg_fail(err, errsz, "[%s]: unknown section (" KNOWN_SECTIONS ")", sec);
    }
    if (x->n >= LINDY_FAULT_MAX) return lindy_cfg_fail(err, errsz, "[%s]: more than %d fault sections", sec, LINDY_FAULT_MAX);
    x->cur = &x->f[x->n++];
    memset(x->cur, 0, sizeof *x->cur);
    x->cur->number = fn;
    x->cur->header = line;
    return 0;
}

static int on_key(void *user, const char *sec, const char *key, const char *value, int line, char *err, size_t errsz)
{
    load_t *x = user;
    if (x->in_traj) lindy_traj_lines_note(&x->traj, key, line);
    if (x->cur) {
        const int k = lindy_fault_key_index(key);
        if (k >= 0) x->cur->key[k] = line;
    }
    return lindy_plant_config_set(x->c, sec, key, value, err, errsz) < 0 ? -1 : 0;
}

/* The planner's verdict on the text's [trajectory], at the line of the key its reason names
 * ("size_m: must be > 0"), else at the section's header. */
static int check_traj_section(const lindy_plant_config_t *c, const load_t *x, const char *name, char *err, size_t errsz)
{
    const char *why = traj_refused(c);
    if (!why) return 0;
    const int line = lindy_traj_lines_find(&x->traj, why);
    if (line > 0) return lindy_cfg_fail(err, errsz, "%s:%d: [trajectory]: %s", name, line, why);
    return lindy_cfg_fail(err, errsz, "%s: [trajectory] (defaults): %s", name, why);
}

/* The whole-section rules of every [fault.N] of the text, at the line of the key at fault;
 * each section's header line is kept with it for the checks that come later (lindy-run's). */
static int check_fault_sections(lindy_plant_config_t *c, const load_t *x, const char *name, char *err, size_t errsz)
{
    for (int i = 0; i < x->n; i++) {
        const fault_lines_t *l = &x->f[i];
        lindy_fault_spec_t *f = lindy_fault_find(c->faults, c->nfaults, l->number);
        lindy_fault_spec_t empty;
        lindy_fault_spec_init(&empty, l->number);
        char msg[448];
        int key;
        if (lindy_fault_check(f ? f : &empty, &key, msg, sizeof msg) != 0) {
            const int line = key >= 0 && l->key[key] ? l->key[key] : l->header;
            return lindy_cfg_fail(err, errsz, "%s:%d: %s", name, line, msg);
        }
        f->line = l->header;
    }
    return 0;
}

int lindy_plant_config_load_string(lindy_plant_config_t *c, const char *text, const char *name, char *err, size_t errsz)
{
    static const lindy_ini_handler_t h = { on_section, on_key };
    load_t x;
    memset(&x, 0, sizeof x);
    x.c = c;
    if (lindy_ini_parse(text, name, &h, &x, err, errsz)) return -1;
    if (check_fault_sections(c, &x, name, err, errsz)) return -1;
    return check_traj_section(c, &x, name, err, errsz);
}

int lindy_plant_config_load_file(lindy_plant_config_t *c, const char *path, char *err, size_t errsz)
{
    char *buf = malloc(LINDY_CFG_FILE_MAX + 2);
    if (!buf) return lindy_cfg_fail(err, errsz, "%s: out of memory", path);
    int rc = lindy_cfg_read_file(path, buf, err, errsz);
    if (rc == 0) rc = lindy_plant_config_load_string(c, buf, path, err, errsz);
    free(buf);
    return rc;
}

//---------------------------------------------------------------- command line

/* Long options that override a key; the index in this table is getopt's.
 * --traj NAME has no key: it replaces the whole [trajectory] by the thesis
 * motion of that name (traj_source.h), as the option has always meant. */
static const struct {
    const char *opt, *section, *key;
} g_overrides[] = {
    { "robot", "scenario", "robot" },      { "duration", "scenario", "duration_s" }, { "seed", "scenario", "seed" },
    { "traj", NULL, NULL },                { "mass-frac", "noise", "mass_frac" },   { "geometry-m", "noise", "geometry_m" },
    { "mode", "plant", "mode" },           { "source", "plant", "source" },         { "lcm-url", "plant", "lcm_url" },
    { "log", "plant", "log" },             { "ack-timeout", "plant", "ack_timeout_s" },
    { "camera", "camera", "enabled" },     { "bus", "plant", "can_bus" },            { "can-bus", "plant", "can_bus" },
};
#define NOVR (int)(sizeof g_overrides / sizeof g_overrides[0])

static void build_longopts(struct option *lo)
{
    for (int i = 0; i < NOVR; i++) lo[i] = (struct option){ g_overrides[i].opt, required_argument, 0, 0 };
    lo[NOVR + 0] = (struct option){ "config", required_argument, 0, 'c' };
    lo[NOVR + 1] = (struct option){ "quiet", no_argument, 0, 'q' };
    lo[NOVR + 2] = (struct option){ "help", no_argument, 0, 'h' };
    lo[NOVR + 3] = (struct option){ "rt-prio", required_argument, 0, 'P' };
    lo[NOVR + 4] = (struct option){ "cpu", required_argument, 0, 'C' };
    lo[NOVR + 5] = (struct option){ "version", no_argument, 0, 'V' };
    lo[NOVR + 6] = (struct option){ "set", required_argument, 0, 'S' };
    lo[NOVR + 7] = (struct option){ 0, 0, 0, 0 };
}

/* Pass 0's file: --config's text (none: empty) with every --set applied (conf/conf_set.h), loaded. */
static int load_config(lindy_plant_config_t *c, const char *path, const char *const *sets, int nsets, char *err, size_t errsz)
{
    static char buf[LINDY_CFG_FILE_MAX + 2];
    char name[300];
    if (!path && nsets == 0) return 0;
    if (lindy_cfg_read_with_sets(path, sets, nsets, buf, name, sizeof name, err, errsz)) return -1;
    return lindy_plant_config_load_string(c, buf, name, err, errsz);
}

/* One getopt pass; pass 0 loads --config, pass 1 applies the overrides. */
static int args_pass(lindy_plant_config_t *c, int pass, int argc, char **argv, char *err, size_t errsz)
{
    struct option lo[NOVR + 8];
    build_longopts(lo);
    const char *path = NULL, *sets[LINDY_CFG_SET_MAX];
    int nsets = 0;
    optind = 0; /* GNU: full re-initialisation */
    opterr = 0;
    int ch, idx;
    while ((ch = getopt_long(argc, argv, ":c:qh", lo, &idx)) != -1) {
        if (ch == '?') return lindy_cfg_fail(err, errsz, "unknown option '%s'", argv[optind - 1]);
        if (ch == ':') return lindy_cfg_fail(err, errsz, "option '%s' needs a value", argv[optind - 1]);
        if (ch == 'h') return 1;
        if (ch == 'V') return 2;
        if (pass == 0 && ch == 'c') {
            path = optarg;
        } else if (pass == 0 && ch == 'S') {
            if (nsets == LINDY_CFG_SET_MAX) return lindy_cfg_fail(err, errsz, "more than %d --set options", LINDY_CFG_SET_MAX);
            sets[nsets++] = optarg;
        } else if (pass == 1 && ch == 'q') {
            c->quiet = 1;
        } else if (pass == 1 && (ch == 'P' || ch == 'C')) {
            char *end;
            errno = 0;
            const long v = strtol(optarg, &end, 10);
            const long hi = ch == 'P' ? 99 : 1023;
            if (end == optarg || *end || errno || v < 0 || v > hi)
                return lindy_cfg_fail(err, errsz, "--%s '%s': expected an integer in [0, %ld]", ch == 'P' ? "rt-prio" : "cpu",
                                      optarg, hi);
            if (ch == 'P') c->rt_prio = (int)v;
            else c->cpu = (int)v;
        } else if (pass == 1 && ch == 0 && !g_overrides[idx].section) {
            if (lindy_traj_thesis_spec(optarg, &c->traj) != 0)
                return lindy_cfg_fail(err, errsz,
                                      "--traj '%s': expected one of the thesis motions square | circle | halfcircle | hold "
                                      "(any [trajectory] type plays from a scenario file, --config)",
                                      optarg);
        } else if (pass == 1 && ch == 0) {
            char msg[448];
            const int rc = !strcmp(g_overrides[idx].opt, "duration")
                               ? set_num(c, &g_cli_duration, optarg, msg, sizeof msg)
                               : lindy_plant_config_set(c, g_overrides[idx].section, g_overrides[idx].key, optarg, msg, sizeof msg);
            if (rc != 0) return lindy_cfg_fail(err, errsz, "--%s: %s", g_overrides[idx].opt, msg);
        }
    }
    if (optind < argc) return lindy_cfg_fail(err, errsz, "unexpected argument '%s'", argv[optind]);
    return pass == 0 ? load_config(c, path, sets, nsets, err, errsz) : 0;
}

int lindy_plant_config_from_args(lindy_plant_config_t *c, int argc, char **argv, char *err, size_t errsz)
{
    for (int pass = 0; pass < 2; pass++) {
        int rc = args_pass(c, pass, argc, argv, err, errsz);
        if (rc != 0) return rc;
    }
    return lindy_plant_config_check(c, err, errsz);
}

void lindy_plant_config_usage(FILE *f, const char *prg)
{
    fprintf(f,
            "Usage: %s [options]\n"
            "The MuJoCo plant of the Quattro, the Delta, the 3-RRR, the Orthoglide or the five-bar: steps the\n"
            "mechanism per 2 ms control period and publishes the ground truth on LCM.\n\n"
            "  -c, --config FILE        scenario INI file (DESIGN 5; [plant] section: see sim/plant_config.h)\n"
            "      --set SECTION.KEY=VALUE  a key of the scenario changed (or added) before it is read; repeatable\n"
            "      --robot NAME         " PLANT_ROBOTS "\n"
            "      --mode MODE          lockstep (as fast as possible, every input awaited) | sync (source can: each\n"
            "                           period starts at the master's SYNC, nothing else is awaited) | realtime\n"
            "                           (paced to the plant's own wall clock)\n"
            "      --source SRC         lcm (tick/ack handshake) | playback (plays the [trajectory]) | stub (holds home)\n"
            "                           | can (CiA 402 drives; in lockstep each SYNC starts a period)\n"
            "      --traj NAME          the thesis motion square | circle | halfcircle | hold instead of the\n"
            "                           scenario's [trajectory] (see sim/traj_source.h)\n"
            "      --duration S         simulated seconds, (0, 86400] (default 3; a scenario's duration_s is at most 3600)\n"
            "      --seed N             seed of the plant perturbations (default 1)\n"
            "      --mass-frac F        masses and inertias off by up to F, [0, 0.99]\n"
            "      --geometry-m G       rod joint centres off by up to G metres, [0, 0.01]\n"
            "      --lcm-url URL        default " LINDY_LCM_URL_DEFAULT "\n"
            "      --log FILE           append each encoded ground-truth message (u32 LE length + bytes)\n"
            "      --ack-timeout S      lockstep wait for an ack (or a SYNC), wall seconds (default 5)\n"
            "      --bus SPEC           loopback[:GROUP:PORT] | socketcan:IF | auto (default; source can);\n"
            "                           --can-bus SPEC is the former spelling\n"
            "      --camera on|off      the emulated ROI camera on LINDY_ROI_REQUEST / LINDY_ROI_FRAME (default off)\n"
            "      --rt-prio N          SCHED_FIFO at priority N (1..99) before the run; 0 (default) none\n"
            "      --cpu N              pin to CPU N before the run (default: not pinned)\n"
            "  -q, --quiet              no start-up line\n"
            "  -h, --help\n"
            "      --version\n"
            "Exit status: 0 run completed (or stopped by SIGINT/SIGTERM), 1 bad usage or config, 2 runtime\n"
            "failure (plant error, ack or SYNC timeout, LCM or CAN failure).\n",
            prg);
}

const char *lindy_plant_mode_name(lindy_plant_mode_t m)
{
    return m == LINDY_PLANT_REALTIME ? "realtime" : m == LINDY_PLANT_SYNC ? "sync" : "lockstep";
}

const char *lindy_plant_src_name(lindy_plant_src_t s)
{
    return s == LINDY_PLANT_SRC_PLAYBACK ? "playback"
           : s == LINDY_PLANT_SRC_STUB   ? "stub"
           : s == LINDY_PLANT_SRC_CAN    ? "can"
                                         : "lcm";
}
