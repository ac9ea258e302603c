/* lindy-ctl configuration; see ctl_config.h. */
#define _DEFAULT_SOURCE
#include "ctl_config.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "conf/conf_camera.h"
#include "conf/conf_params.h"
#include "conf/conf_ini.h"
#include "conf/conf_text.h"
#include "conf/conf_traj.h"
#include "cycle/cycle.h"
#include "kin/pose_se3.h"
#include "vision/rod.h"

static const char *const k_space[] = { "lcs", "bs", "es", "ee", "joint" };

/* The instant the torque of cycle k stands for, from the known delays (README, "Latency"):
 * its RPDOs latch at SYNC k + 1, one period T after the cycle instant t_k, the drive holds it
 * over that period (a hold of T acts, to second order, as the value at its middle: + T / 2),
 * and the motor torque follows the set-point through a first-order lag (sim/drive/), which
 * delays it by its time constant. So t_k + 1.5 T + tau_drive = t_k + 3.2 ms. The state the law
 * takes is predicted to that instant from each sensor's own sample instant (the encoders at
 * t_k, the observer's state at its newest exposure mid-time, the end-effector sample at its
 * stamp), so the sensors' lags need no lead of their own. */
double lindy_ctl_model_lead_s(void) { return 1.5e-6 * LINDY_PERIOD_US + LINDY_CTL_DRIVE_LAG_S; }

double lindy_ctl_lead_s(const lindy_ctl_config_t *c)
{
    if (c->lead_s >= 0) return c->lead_s;
    /* JOINT and EE extrapolate their sensors over the lead with rates of their own (the
     * encoders' second difference is the acceleration one period back; the end-effector
     * sensor's velocity, differenced from its samples, is carried over the filter's delay, the
     * sensor's latency and the lead with the commanded accelerations), and the extrapolation's
     * error goes through Kd: on the thesis circle their measured optima, 2.5 and 3.5 ms, beat
     * the model's 3.2 ms (72 against 273 um; 132 against 240 um, 4 ms latency, 6 samples), so
     * they keep them. */
    if (c->space == LINDY_SPACE_JOINT) return 0.0025;
    if (c->space == LINDY_SPACE_EE) return 0.0035;
    return lindy_ctl_model_lead_s();
}

double lindy_ctl_plan_max_s(double duration_s, double settle_s, double hold_s, double traj_s, const lindy_robot_params_t *p)
{
    double d2 = 0;
    for (int i = 0; i < 3; i++) d2 += ((double)p->work_max[i] - (double)p->work_min[i]) * ((double)p->work_max[i] - (double)p->work_min[i]);
    /* the cycle's approach: a cosine blend of length d over T peaks at pi^2 d / (2 T^2) */
    const double approach = fmax(LINDY_CTL_APPROACH_MIN_S, sqrt(M_PI * M_PI * sqrt(d2) / (2.0 * LINDY_CTL_APPROACH_ACCEL)));
    return fmax(duration_s, approach + settle_s + traj_s + hold_s);
}

double lindy_ctl_plan_min_s(double duration_s, double settle_s, double hold_s, double traj_s)
{
    return fmax(duration_s, LINDY_CTL_APPROACH_MIN_S + settle_s + traj_s + hold_s);
}

const char *lindy_space_name(lindy_space_t s)
{
    return (unsigned)s < sizeof k_space / sizeof k_space[0] ? k_space[s] : "?";
}

void lindy_ctl_config_defaults(lindy_ctl_config_t *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->robot, sizeof c->robot, "quattro");
    c->duration_s = 3.0;
    lindy_traj_spec_defaults(&c->traj);
    lindy_conf_observer_defaults(&c->ob);
    c->space = LINDY_SPACE_LCS;
    c->ee_window = LINDY_CYCLE_EE_WINDOW;
    /* the best measured: on measured edges ES is stopped in every case (README, Table 3.5) */
    c->es_edges = LINDY_CYCLE_ES_ESTIMATE;
    c->omega_radps = 60;
    c->zeta = 1.0;
    c->torque_frac = 1.0;
    c->settle_s = 0.2;
    c->hold_s = 0.2;
    c->lead_s = -1; /* by space: lindy_ctl_config_check() */
    c->track_err_max_m = 0.02;
    c->track_err_max_rad = 0.2;
    c->degraded_max_s = 0.2; /* lindy_sm_defaults()'s */
    c->lateness_allow_s = 0.001;
    c->lateness_budget_s = 0.025;
    /* the on-line payload estimate (core/cycle/cycle_payload.h): its defaults */
    lindy_cycle_pest_opts_t po;
    lindy_cycle_pest_defaults(&po);
    c->payload_est = po.on;
    c->payload_lambda = (double)po.est.lambda;
    c->payload_sigma_nm = (double)po.est.sigma_nm;
    c->payload_p0 = (double)po.est.p0;
    c->payload_p0_izz = (double)po.est.p0_izz;
    c->payload_gate_k = (double)po.est.gate_k;
    c->payload_reset_after = po.est.reset_after;
    c->payload_delay = (double)po.delay_periods;
    c->payload_instrument = po.instrument;
    c->payload_izz = po.use_izz;
    c->payload_qd_min = (double)po.qd_min;
}

typedef struct {
    const char *key;
    double lo, hi;
    int lo_open;
    size_t off;
} num_key_t;

#define NUM(k, lo, hi, open) { #k, lo, hi, open, offsetof(lindy_ctl_config_t, k) }
static const num_key_t g_num[] = {
    NUM(omega_radps, 0, 1000, 1),     NUM(zeta, 0, 10, 1),      NUM(torque_frac, 0, 1, 1),
    NUM(settle_s, 0, 10, 0),          NUM(hold_s, 0, 10, 0),    NUM(lead_s, 0, 0.01, 0),    NUM(track_err_max_m, 0, 1, 1),
    NUM(track_err_max_rad, 0, 10, 1), NUM(degraded_max_s, 0, 3600, 1),
    NUM(lateness_allow_s, 0, 0.002, 0), NUM(lateness_budget_s, 0, 1, 1),
    /* the payload estimate's, as lindy_pest_check_opts() and lindy_cycle_pest_check() take them */
    NUM(payload_lambda, 0.9, 1, 1),   NUM(payload_sigma_nm, 0, 100, 1), NUM(payload_p0, 0, 1e4, 1),
    NUM(payload_p0_izz, 0, 1, 1),
    NUM(payload_gate_k, 0, 1000, 0),  NUM(payload_delay, 0, LINDY_CYCLE_PEST_DELAY_MAX, 0),
    NUM(payload_qd_min, 0, LINDY_CYCLE_PEST_QD_MAX, 0),
};
#define NNUM (int)(sizeof g_num / sizeof g_num[0])

static int controller_key(lindy_ctl_config_t *c, const char *key, const char *v, char *err, size_t errsz)
{
    if (!strcmp(key, "space")) {
        for (int i = 0; i < (int)(sizeof k_space / sizeof k_space[0]); i++)
            if (!strcmp(v, k_space[i])) {
                c->space = (lindy_space_t)i;
                return 0;
            }
        return lindy_cfg_fail(err, errsz, "[controller] space = '%s': expected lcs, bs, es, ee or joint", v);
    }
    for (int i = 0; i < NNUM; i++) {
        if (strcmp(key, g_num[i].key)) continue;
        double d = 0;
        const int bad = lindy_cfg_number(v, &d) != 0;
        const int below = g_num[i].lo_open ? !(d > g_num[i].lo) : !(d >= g_num[i].lo);
        if (bad || below || d > g_num[i].hi)
            return lindy_cfg_fail(err, errsz, "[controller] %s = '%s': expected a number in %s%g, %g]", key, v,
                                  g_num[i].lo_open ? "(" : "[", g_num[i].lo, g_num[i].hi);
        *(double *)((char *)c + g_num[i].off) = d;
        return 0;
    }
    if (!strcmp(key, "ee_window")) {
        double d = 0;
        if (lindy_cfg_number(v, &d) != 0 || d != floor(d) || d < 2 || d > LINDY_EE_RATE_MAX)
            return lindy_cfg_fail(err, errsz, "[controller] ee_window = '%s': expected an integer in [2, %d]", v,
                                  LINDY_EE_RATE_MAX);
        c->ee_window = (int)d;
        return 0;
    }
    if (!strcmp(key, "payload_est")) {
        /* observe: estimated and reported, not used by the law (a diagnostic) */
        if (!strcmp(v, "off") || !strcmp(v, "on") || !strcmp(v, "observe")) {
            c->payload_est = !strcmp(v, "on") ? 1 : !strcmp(v, "observe") ? 2 : 0;
            return 0;
        }
        return lindy_cfg_fail(err, errsz, "[controller] payload_est = '%s': expected off, on or observe", v);
    }
    if (!strcmp(key, "payload_izz")) {
        if (!strcmp(v, "off") || !strcmp(v, "on")) {
            c->payload_izz = !strcmp(v, "on");
            return 0;
        }
        return lindy_cfg_fail(err, errsz, "[controller] payload_izz = '%s': expected off or on (the law adds the estimated inertia's torque)", v);
    }
    if (!strcmp(key, "payload_columns")) {
        if (!strcmp(v, "reference") || !strcmp(v, "measured")) {
            c->payload_instrument = !strcmp(v, "reference");
            return 0;
        }
        return lindy_cfg_fail(err, errsz, "[controller] payload_columns = '%s': expected reference or measured", v);
    }
    if (!strcmp(key, "payload_reset_after")) {
        double d = 0;
        if (lindy_cfg_number(v, &d) != 0 || d != floor(d) || d < 1 || d > 100000)
            return lindy_cfg_fail(err, errsz, "[controller] payload_reset_after = '%s': expected an integer in [1, 100000] (cycles)", v);
        c->payload_reset_after = d;
        return 0;
    }
    if (!strcmp(key, "es_edges")) {
        if (!strcmp(v, "measured") || !strcmp(v, "estimate")) {
            c->es_edges = !strcmp(v, "estimate");
            return 0;
        }
        return lindy_cfg_fail(err, errsz, "[controller] es_edges = '%s': expected measured or estimate", v);
    }
    if (!strcmp(key, "ee_noise_m") || !strcmp(key, "ee_noise_deg"))
        return lindy_cfg_fail(err, errsz, "[controller] %s: the end-effector sensor is the plant's: set [noise] %s", key, key);
    return lindy_cfg_fail(err, errsz,
                          "[controller] %s: unknown key (known: space, es_edges, ee_window, omega_radps, zeta, torque_frac, settle_s, hold_s, lead_s, "
                          "track_err_max_m, track_err_max_rad, degraded_max_s, lateness_allow_s, lateness_budget_s, "
                          "payload_est, payload_lambda, payload_sigma_nm, payload_p0, payload_p0_izz, payload_gate_k, payload_reset_after, payload_delay, payload_qd_min, payload_columns, payload_izz)",
                          key);
}

/* [scenario]: the keys the controller takes; seed is the plant's (its noise and faults). */
static int scenario_key(lindy_ctl_config_t *c, const char *key, const char *v, char *err, size_t errsz)
{
    if (!strcmp(key, "name")) {
        if (strlen(v) > LINDY_CFG_NAME_MAX)
            return lindy_cfg_fail(err, errsz, "[scenario] name: longer than %d characters", LINDY_CFG_NAME_MAX);
        snprintf(c->name, sizeof c->name, "%s", v);
        return 0;
    }
    if (!strcmp(key, "robot")) {
        if (!lindy_params_find(v) || strlen(v) >= sizeof c->robot)
            return lindy_cfg_fail(err, errsz, "[scenario] robot = '%s': expected quattro, delta, five_bar, three_rrr, orthoglide or gough_stewart", v);
        snprintf(c->robot, sizeof c->robot, "%s", v);
        return 0;
    }
    if (!strcmp(key, "duration_s")) {
        double d;
        if (lindy_cfg_number(v, &d) || !(d > 0) || d > LINDY_CFG_RUN_MAX_S)
            return lindy_cfg_fail(err, errsz, "[scenario] duration_s = '%s': expected a number in (0, %g] (the longest run)", v,
                                  LINDY_CFG_RUN_MAX_S);
        c->duration_s = d;
        return 0;
    }
    if (!strcmp(key, "seed")) return 0;
    return lindy_cfg_fail(err, errsz, "[scenario] %s: unknown key (known: name, robot, duration_s, seed)", key);
}

static int on_section(void *user, const char *sec, int line, char *err, size_t errsz)
{
    lindy_ctl_config_t *c = user;
    if (!lindy_cfg_section_owner(sec)) return lindy_cfg_fail(err, errsz, "[%s]: unknown section (known: " LINDY_CFG_SECTIONS ")", sec);
    if (!strcmp(sec, "trajectory")) c->traj_lines.header = line;
    return 0;
}

static int on_key(void *user, const char *sec, const char *key, const char *v, int line, char *err, size_t errsz)
{
    lindy_ctl_config_t *c = user;
    if (!(lindy_cfg_section_owner(sec) & LINDY_CFG_OWNER_CTL)) return 0; /* the plant's: not read here */
    if (!strcmp(sec, "scenario")) return scenario_key(c, key, v, err, errsz);
    if (!strcmp(sec, "trajectory")) {
        lindy_traj_lines_note(&c->traj_lines, key, line);
        return lindy_traj_config_set(&c->traj, key, v, err, errsz);
    }
    if (!strcmp(sec, "observer")) return lindy_conf_observer_set(&c->ob, key, v, err, errsz);
    return controller_key(c, key, v, err, errsz);
}

int lindy_ctl_config_load_string(lindy_ctl_config_t *c, const char *text, const char *name, char *err, size_t errsz)
{
    static const lindy_ini_handler_t h = { on_section, on_key };
    snprintf(c->path, sizeof c->path, "%s", name);
    return lindy_ini_parse(text, name, &h, c, err, errsz);
}

int lindy_ctl_config_load(lindy_ctl_config_t *c, const char *path, char *err, size_t errsz)
{
    static char buf[LINDY_CFG_FILE_MAX + 2];
    if (lindy_cfg_read_file(path, buf, err, errsz)) return -1;
    return lindy_ctl_config_load_string(c, buf, path, err, errsz);
}

int lindy_ctl_config_load_camera(lindy_ctl_config_t *c, const char *path, char *err, size_t errsz)
{
    if (lindy_conf_camera_load(&c->camera, path, err, errsz)) return -1;
    c->have_camera = 1;
    return 0;
}

int lindy_ctl_model_init(lindy_model_t *m, const lindy_robot_params_t *p, const char *params_path, char *err, size_t errsz)
{
    lindy_model_err_t me;
    if (lindy_model_init(m, p, &me) != LINDY_OK) return lindy_cfg_fail(err, errsz, "parameter set rejected: %s", me.what);
    if (!params_path) return 0;
    /* the file's values are read against the nominal model (its geometry, its layout of pi) */
    lindy_robot_params_t ident;
    lindy_regr_payload_t payload;
    if (lindy_conf_params_load(m, p->name, params_path, &ident, &payload, err, errsz)) return -1;
    char why[256];
    if (lindy_conf_params_model(m, &ident, &payload, why, sizeof why)) return lindy_cfg_fail(err, errsz, "%s: %s", params_path, why);
    return 0;
}

/* A [trajectory] verdict at its line: "file:line: [trajectory]: why", or "(defaults)" without the section. */
static int traj_fail(const lindy_ctl_config_t *c, int line, const char *why, char *err, size_t errsz)
{
    if (line > 0) return lindy_cfg_fail(err, errsz, "%s:%d: [trajectory]: %s", c->path, line, why);
    return lindy_cfg_fail(err, errsz, "%s: [trajectory] (defaults): %s", c->path, why);
}

#if LINDY_WITH_FREE_ROTATION
/* A platform that turns freely (the Gough-Stewart): what its cycle runs (core/cycle/cycle_se3.h),
 * and its SE(3) circle inside the workspace box (the angle turned from home against the box's
 * theta) and the legs' reach at every 2 ms of it, before the drives are enabled. */
static int check_free_rotation(const lindy_ctl_config_t *c, const lindy_robot_params_t *p, lindy_model_t *m, char *err,
                               size_t errsz)
{
    if (c->space != LINDY_SPACE_LCS)
        return lindy_cfg_fail(err, errsz, "[controller] space = %s: the %s (a platform that turns freely) runs lcs only",
                              lindy_space_name(c->space), c->robot);
    if (!c->ob.simultaneous)
        return lindy_cfg_fail(err, errsz, "[observer] acquisition = sequential: the %s's observer takes one window on every "
                              "piston each cycle; use acquisition = simultaneous", c->robot);
    if (c->payload_est)
        return lindy_cfg_fail(err, errsz, "[controller] payload_est: the regressor does not take the %s's free rotation; "
                              "use payload_est = off", c->robot);
    if (lindy_model_init(m, p, NULL) != LINDY_OK) return lindy_cfg_fail(err, errsz, "[scenario] robot = '%s': no model", c->robot);
    lindy_traj_se3_t tr;
    const double home[3] = { p->home[0], p->home[1], p->home[2] };
    const char *why = NULL;
    if (lindy_traj_se3_from_spec(&tr, &c->traj, home, &why) != 0) return traj_fail(c, c->traj_lines.header, why, err, errsz);
    static lindy_kin_t k;
    static const lindy_real_t eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    for (double t = 0; t <= tr.duration_s; t += 1e-6 * LINDY_PERIOD_US) {
        double e[3], rot[9], tw[6], twd[6];
        lindy_traj_se3_eval(&tr, t, e, rot, tw, twd);
        lindy_real_t er[3], rr[9];
        for (int j = 0; j < 3; j++) er[j] = (lindy_real_t)e[j];
        for (int j = 0; j < 9; j++) rr[j] = (lindy_real_t)rot[j];
        const double ang = (double)lindy_se3_rot_dist(rr, eye);
        int out = !(ang >= (double)p->work_min[3] && ang <= (double)p->work_max[3]);
        for (int j = 0; j < 3; j++) out |= !(e[j] >= (double)p->work_min[j] && e[j] <= (double)p->work_max[j]);
        char msg[256];
        if (out) {
            snprintf(msg, sizeof msg, "at t = %.3f s the circle is at E (%.4f, %.4f, %.4f) m turned %.4f rad, outside the "
                     "%s's workspace box", t, e[0], e[1], e[2], ang, c->robot);
            return traj_fail(c, c->traj_lines.header, msg, err, errsz);
        }
        if (lindy_kin_ikm_se3(m, er, rr, &k) != LINDY_OK) {
            snprintf(msg, sizeof msg, "at t = %.3f s the circle leaves the legs' reach", t);
            return traj_fail(c, c->traj_lines.header, msg, err, errsz);
        }
    }
    const double plan_s = lindy_ctl_plan_max_s(c->duration_s, c->settle_s, c->hold_s, tr.duration_s, p);
    if (!(plan_s <= LINDY_CFG_RUN_MAX_S)) {
        char msg[160];
        snprintf(msg, sizeof msg, "the run plan takes up to %.4g s, longer than the longest run, %g s", plan_s,
                 LINDY_CFG_RUN_MAX_S);
        return traj_fail(c, lindy_traj_lines_find(&c->traj_lines, "repeat:"), msg, err, errsz);
    }
    return lindy_conf_observer_check(&c->ob, err, errsz);
}
#endif

int lindy_ctl_config_check(const lindy_ctl_config_t *c, char *err, size_t errsz)
{
    static lindy_traj_t t;     /* large; the configuration is read before the cycle starts */
    static lindy_model_t m;
    const lindy_robot_params_t *p = lindy_params_find(c->robot);
    if (!p) return lindy_cfg_fail(err, errsz, "[scenario] robot = '%s': unknown", c->robot);
#if LINDY_WITH_FREE_ROTATION
    if (p->free_rotation) return check_free_rotation(c, p, &m, err, errsz);
#endif
    const char *why = NULL;
    if (lindy_traj_init(&t, &c->traj, p->home, &why) != LINDY_OK)
        return traj_fail(c, lindy_traj_lines_find(&c->traj_lines, why), why ? why : "cannot be planned", err, errsz);
    if (lindy_model_init(&m, p, NULL) != LINDY_OK) return lindy_cfg_fail(err, errsz, "[scenario] robot = '%s': no model", c->robot);
    if (m.npose != LINDY_NPOSE)
        return lindy_cfg_fail(err, errsz, "[scenario] robot = '%s': it moves in %d of the pose's 4 coordinates, and the observer "
                              "and the control laws need all four (its models: lindy-model-demo)", c->robot, m.npose);
    char msg[448];
    /* where the motion goes: refused here, before the drives are enabled, rather than by the
     * safety monitor's workspace stop in the middle of the run */
    if (lindy_traj_config_check_motion(&t, &m, msg, sizeof msg))
        return traj_fail(c, c->traj_lines.header, msg, err, errsz);
    const double traj_s = (double)lindy_traj_duration(&t);
    const double plan_s = lindy_ctl_plan_max_s(c->duration_s, c->settle_s, c->hold_s, traj_s, p);
    if (!(plan_s <= LINDY_CFG_RUN_MAX_S)) {
        snprintf(msg, sizeof msg, "the run plan takes up to %.4g s (the motion %.4g s, with the approach, settle_s and hold_s), "
                 "longer than the longest run, %g s", plan_s, traj_s, LINDY_CFG_RUN_MAX_S);
        return traj_fail(c, lindy_traj_lines_find(&c->traj_lines, "repeat:"), msg, err, errsz);
    }
    int rodless = -1;
    for (int i = 0; i < m.nleg && rodless < 0; i++)
        if (lindy_rod_count(&m, i) == 0) rodless = i;
    if (rodless >= 0) {
        /* what the camera cannot see: the legs without rods (vision/rod.h) move the tool angle only */
        if (c->space == LINDY_SPACE_BS || c->space == LINDY_SPACE_ES)
            return lindy_cfg_fail(err, errsz, "[controller] space = %s: not defined for the %s (leg %d has no rods to see, "
                                  "so the directions and edges miss the tool angle): use lcs, ee or joint",
                                  lindy_space_name(c->space), c->robot, rodless + 1);
        if (!c->ob.obs.fusion)
            return lindy_cfg_fail(err, errsz, "[observer] fusion = none: the %s's tool angle is seen only by the encoder of "
                                  "leg %d (it has no rods to see): use fusion = encoders", c->robot, rodless + 1);
    }
    return lindy_conf_observer_check(&c->ob, err, errsz);
}
