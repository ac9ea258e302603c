/* Tests of the plant's configuration (sim/plant_config.c): defaults, a good
 * scenario file, every kind of bad input with a message that names where it
 * is, the command-line overrides, the sections of other processes, and the
 * [fault.N] sections (sim/fault_spec.c): a table of every kind, bad values,
 * bad or repeated sections, and the rules over a whole section. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "lcm_link.h"
#include "plant_config.h"
#include "plant_config_test_util.h"
#include "traj_source.h"

static const char *const g_good =
    "[scenario]\n"
    "name = circle-2mps          ; free text\n"
    "robot = quattro\n"
    "duration_s = 1.5\n"
    "seed = 42\n"
    "\n"
    "[trajectory]                ; offsets from home\n"
    "type = circle\n"
    "size_m = 0.2\n"
    "planes = xy xz yz\n"
    "peak_speed_mps = 2.0\n"
    "\n"
    "[controller]\n"
    "space = lcs\n"
    "omega_radps = 60\n"
    "any_future_key = whatever\n"
    "\n"
    "[observer]\n"
    "window = 4\n"
    "\n"
    "[noise]\n"
    "image_px = 0.5\n"
    "geometry_m = 1e-4\n"
    "mass_frac = 0.1\n"
    "friction_frac = 0.2\n"
    "payload_kg = 0.5\n"
    "payload_izz_kgm2 = 0.001\n"
    "payload_com_z_m = -0.02\n"
    "calib_rot_deg = 1\n"
    "calib_pos_m = 0.005\n"
    "calib_focal_frac = 0.02\n"
    "calib_center_px = 10\n"
    "calib_k1 = 0.02\n"
    "\n"
    "[fault.1]\n"
    "kind = drive_fault\n"
    "at_s = 1.0\n"
    "\n"
    "[plant]\n"
    "dt_s = 0.0005\n"
    "mode = realtime\n"
    "source = playback\n"
    "lcm_url = udpm://239.255.76.67:7700?ttl=0\n"
    "log = /tmp/gt.log\n"
    "ack_timeout_s = 2\n";


static void test_defaults(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[256];
    lindy_plant_config_defaults(&c);
    assert_string_equal(c.robot, "quattro");
    assert_true(c.duration_s == 3.0);
    assert_int_equal(c.noise.seed, 1);
    assert_true(c.noise.mass_frac == 0 && c.noise.geometry_m == 0 && c.noise.payload_kg == 0);
    assert_int_equal(c.traj.type, LINDY_TRAJ_TYPE_CIRCLE); /* DESIGN section 5, as lindy-ctl */
    assert_true(c.traj.size_m == (lindy_real_t)0.2 && c.traj.nplane == 3);
    assert_true(c.dt_s == 0.00025);
    assert_int_equal(c.mode, LINDY_PLANT_LOCKSTEP);
    assert_int_equal(c.source, LINDY_PLANT_SRC_LCM);
    assert_string_equal(c.lcm_url, LINDY_LCM_URL_DEFAULT);
    assert_string_equal(c.log_path, "");
    assert_true(c.ack_timeout_s == 5.0);
    /* the end-effector sensor: 100 um, 0.01 deg (thesis 3.3.4.4), two frames of latency at 500 Hz */
    assert_true(c.ee_noise_m == 1e-4 && c.ee_noise_deg == 0.01 && c.ee_latency_s == 0.004);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
    char e2[256] = "";
    assert_int_equal(lindy_plant_config_load_string(&c, "[noise]\nee_latency_s = 0.02\n", "t.ini", e2, sizeof e2), 0);
    assert_true(c.ee_latency_s == 0.02);
}

static void test_good_file(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "", path[] = "/tmp/lindy_cfg_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, g_good, strlen(g_good)), (ssize_t)strlen(g_good));
    close(fd);
    lindy_plant_config_defaults(&c);
    int rc = lindy_plant_config_load_file(&c, path, err, sizeof err);
    unlink(path);
    if (rc) fail_msg("%s", err);
    assert_true(c.duration_s == 1.5);
    assert_int_equal(c.noise.seed, 42);
    assert_int_equal(c.traj.type, LINDY_TRAJ_TYPE_CIRCLE);
    assert_true(c.noise.geometry_m == 1e-4 && c.noise.mass_frac == 0.1 && c.noise.friction_frac == 0.2);
    assert_true(c.noise.payload_kg == 0.5 && c.noise.payload_izz == 0.001 && c.noise.payload_com_z == -0.02);
    assert_true(c.calib.rot_deg == 1 && c.calib.pos_m == 0.005 && c.calib.focal_frac == 0.02 && c.calib.center_px == 10 &&
                c.calib.k1 == 0.02);
    assert_true(c.dt_s == 0.0005);
    assert_int_equal(c.mode, LINDY_PLANT_REALTIME);
    assert_int_equal(c.source, LINDY_PLANT_SRC_PLAYBACK);
    assert_string_equal(c.lcm_url, "udpm://239.255.76.67:7700?ttl=0");
    assert_string_equal(c.log_path, "/tmp/gt.log");
    assert_true(c.ack_timeout_s == 2.0);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
}

static void test_missing_keys_keep_defaults(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[256];
    lindy_plant_config_defaults(&c);
    assert_int_equal(lindy_plant_config_load_string(&c, "[noise]\nmass_frac = 0.05\n", "t.ini", err, sizeof err), 0);
    assert_true(c.noise.mass_frac == 0.05);
    assert_true(c.duration_s == 3.0 && c.dt_s == 0.00025 && c.noise.seed == 1);
}

static void test_foreign_sections_skipped(void **state)
{
    (void)state;
    lindy_plant_config_t c, d;
    char err[256];
    lindy_plant_config_defaults(&c);
    d = c;
    assert_int_equal(lindy_plant_config_set(&c, "controller", "omega_radps", "not a number", err, sizeof err), 1);
    assert_int_equal(lindy_plant_config_set(&c, "observer", "window", "x", err, sizeof err), 1);
    assert_int_equal(memcmp(&c, &d, sizeof c), 0);
    const char *text = "[controller]\nspace = lcs\n[observer]\nfusion = encoders\n";
    assert_int_equal(lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err), 0);
    assert_int_equal(memcmp(&c, &d, sizeof c), 0);
}

static void test_unknown_section(void **state)
{
    (void)state;
    expect_load_error("[scenario]\nseed = 2\n[bogus]\nx = 1\n", "t.ini:3", "[bogus]", "unknown section");
    expect_load_error("[scenario]\n[empty_unknown]\n", "t.ini:2", "[empty_unknown]", "unknown section");
    expect_load_error("[fault.x]\nkind = can_drop\n", "t.ini:1", "[fault.x]", "positive integer");
    expect_load_error("[fault.0]\nkind = can_drop\n", "t.ini:1", "[fault.0]", "positive integer");
    expect_load_error("[faults]\nkind = can_drop\n", "t.ini:1", "[faults]", "unknown section");
}

static void test_unknown_key(void **state)
{
    (void)state;
    expect_load_error("[noise]\n\nmass_fra = 0.1\n", "t.ini:3", "[noise] mass_fra", "unknown key");
    expect_load_error("[plant]\nperiod_s = 0.001\n", "t.ini:2", "[plant] period_s", "known: dt_s");
}

static void test_bad_number(void **state)
{
    (void)state;
    expect_load_error("[scenario]\nduration_s = 1.5s\n", "t.ini:2", "[scenario] duration_s", "expected a number");
    expect_load_error("[noise]\ngeometry_m = nan\n", "[noise] geometry_m", "expected a number", NULL);
    expect_load_error("[scenario]\nseed = -3\n", "[scenario] seed", "integer", NULL);
    expect_load_error("[scenario]\nseed = 1.5\n", "[scenario] seed", "integer", NULL);
    expect_load_error("[trajectory]\nsize_m = big\n", "[trajectory] size_m", "expected a number", NULL);
    expect_load_error("[noise]\nimage_px = x\n", "[noise] image_px", "expected a number", NULL);
}

static void test_out_of_range(void **state)
{
    (void)state;
    expect_load_error("[noise]\nmass_frac = 1.0\n", "t.ini:2", "[noise] mass_frac", "[0, 0.99]");
    expect_load_error("[scenario]\nduration_s = 0\n", "[scenario] duration_s", "(0, 3600]", NULL);
    expect_load_error("[scenario]\nduration_s = 86400\n", "t.ini:2", "[scenario] duration_s", "(0, 3600]");
    expect_load_error("[plant]\ndt_s = 0.01\n", "[plant] dt_s", "(0, 0.002]", NULL);
    expect_load_error("[plant]\nack_timeout_s = 0\n", "[plant] ack_timeout_s", "[0.001, 3600]", NULL);
    expect_load_error("[noise]\npayload_com_z_m = 0.6\n", "[noise] payload_com_z_m", "[-0.5, 0.5]", NULL);
    expect_load_error("[noise]\nee_latency_s = 0.021\n", "t.ini:2", "[noise] ee_latency_s", "[0, 0.02]");
    expect_load_error("[noise]\nee_latency_s = -0.001\n", "[noise] ee_latency_s", "[0, 0.02]", NULL);
    expect_load_error("[camera]\ntransfer_us = 2001\n", "t.ini:2", "[camera] transfer_us", "[0, 2000]");
    expect_load_error("[noise]\ncalib_focal_frac = 0.6\n", "t.ini:2", "[noise] calib_focal_frac", "[0, 0.5]");
    expect_load_error("[noise]\ncalib_center_px = -1\n", "t.ini:2", "[noise] calib_center_px", "[0, 1000]");
    expect_load_error("[noise]\ncalib_k1 = 1.5\n", "t.ini:2", "[noise] calib_k1", "[0, 1]");
    /* [trajectory]: the planner judges the keys together, at the line of the key it names */
    expect_load_error("[trajectory]\ntype = square\n\nsize_m = -0.1\n", "t.ini:4", "[trajectory]: size_m", NULL);
    expect_load_error("[trajectory]\ntype = waypoints\nwaypoints = 0 0 0 0\n", "t.ini:3", "waypoints: fewer than 2", NULL);
    expect_load_error("[trajectory]\ntype = square\nplanes = xy xz yz xy\n", "t.ini:3", "planes: at most 3", NULL);
    expect_load_error("[trajectory]\nrepeat = 0\n", "t.ini:2", "[trajectory] repeat", "[1, 1000]");
    expect_load_error("[trajectory]\nfreq_ratio = 1 2.5\n", "t.ini:2", "[trajectory] freq_ratio", NULL);
    expect_load_error("[trajectory]\nplanes = xy zz\n", "t.ini:2", "[trajectory] planes", "xy, xz, yz");
    expect_load_error("[trajectory]\noffset_m = 0 0\n", "t.ini:2", "[trajectory] offset_m", "three numbers");
    expect_load_error("[trajectory]\nspeed = 1\n", "t.ini:2", "[trajectory] speed: unknown key", "peak_speed_mps");
}

/* The keys of [trajectory] reach the spec the playback source plans. */
static void test_trajectory_keys(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    const char *text = "[trajectory]\ntype = lissajous\nsize_m = 0.1\nfreq_ratio = 3 2\nrotate_x_deg = 20\n"
                       "offset_m = 0.01 0 -0.02\ntheta_amp_rad = 0.2\nrepeat = 2\n[plant]\nsource = playback\n";
    if (lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(c.traj.type, LINDY_TRAJ_TYPE_LISSAJOUS);
    assert_true(c.traj.size_m == (lindy_real_t)0.1 && c.traj.rotate_x_deg == 20 && c.traj.theta_amp_rad == (lindy_real_t)0.2);
    assert_true(c.traj.freq_ratio[0] == 3 && c.traj.freq_ratio[1] == 2 && c.traj.repeat == 2);
    assert_true(c.traj.offset_m[0] == (lindy_real_t)0.01 && c.traj.offset_m[2] == (lindy_real_t)-0.02);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
    lindy_plant_config_defaults(&c);
    text = "[trajectory]\ntype = waypoints\nwaypoints = 0 0 0 0; 0.05 0 0 0.1;0 0.02 -0.01 0 ; a comment\n";
    if (lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(c.traj.nwaypoint, 3);
    assert_true(c.traj.waypoint[1][0] == (lindy_real_t)0.05 && c.traj.waypoint[1][3] == (lindy_real_t)0.1);
    assert_true(c.traj.waypoint[2][2] == (lindy_real_t)-0.01);
}

static void test_bad_enum(void **state)
{
    (void)state;
    expect_load_error("[plant]\nmode = fast\n", "[plant] mode", "lockstep | realtime | sync", NULL);
    expect_load_error("[plant]\nsource = drives\n", "[plant] source", "lcm | playback | stub | can", NULL);
    expect_load_error("[trajectory]\ntype = spiral\n", "[trajectory] type", "lissajous", NULL);
    expect_load_error("[scenario]\nrobot = hexa\n", "[scenario] robot", "quattro", NULL);
    expect_load_error("[plant]\nlcm_url =\n", "[plant] lcm_url", "non-empty", NULL);
}

/* sync: the master's SYNC paces the plant, which only the CAN source has */
static void test_sync_mode(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    if (lindy_plant_config_load_string(&c, "[plant]\nmode = sync\nsource = can\n", "t.ini", err, sizeof err))
        fail_msg("%s", err);
    assert_int_equal(c.mode, LINDY_PLANT_SYNC);
    assert_string_equal(lindy_plant_mode_name(c.mode), "sync");
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
    static const char *const others[] = { "lcm", "playback", "stub" };
    for (int i = 0; i < 3; i++) {
        char text[96];
        snprintf(text, sizeof text, "[plant]\nmode = sync\nsource = %s\n", others[i]);
        lindy_plant_config_defaults(&c);
        if (lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err)) fail_msg("%s", err);
        assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
        assert_non_null(strstr(err, "mode = sync"));
        assert_non_null(strstr(err, others[i]));
    }
}

static void test_syntax_error(void **state)
{
    (void)state;
    expect_load_error("[scenario]\nseed 3\n", "t.ini:2", "syntax", NULL);
    /* the reader's rules (hal/conf/conf_ini.h) hold for the plant's sections too */
    expect_load_error("[noise]\nmass_frac = 0.1\n  geometry_m = 0.001\n", "t.ini:3", "indented", NULL);
    expect_load_error("[noise]\nmass_frac = 0.1\nmass_frac = 0.2\n", "t.ini:3", "[noise] mass_frac: given twice", "line 2");
    expect_load_error("[noise]\n[plant]\n[noise]\n", "t.ini:3", "[noise]: section given twice (first at line 1)", NULL);
    expect_load_error("; nothing\n", "t.ini:1", "no section", NULL);
    char name[160];
    memset(name, 'n', 128);
    name[128] = 0;
    char text[400];
    snprintf(text, sizeof text, "[scenario]\nname = %s\n", name);
    expect_load_error(text, "t.ini:2", "[scenario] name: longer than 127", NULL);
    /* a long comment that ends like a key sets nothing */
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    memset(name, 'x', 150);
    name[150] = 0;
    snprintf(text, sizeof text, "[scenario]\n; %s%s duration_s = 5\n", name, name + 60);
    assert_true(strlen(text) > 250);
    if (lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err)) fail_msg("%s", err);
    assert_true(c.duration_s == 3.0);
}

/* A motion the robot cannot make is refused at load and by the check, whatever the source. */
static void test_trajectory_reach(void **state)
{
    (void)state;
    expect_load_error("[scenario]\nseed = 1\n[trajectory]\ntype = circle\nsize_m = 10\n", "t.ini:3",
                      "[trajectory]: leaves the workspace at t = ", "x not in [-0.17, 0.17]");
    expect_load_error("[trajectory]\ntype = waypoints\nwaypoints = 0 0 0 0; 0 0 -0.2 0\n", "t.ini:1", "leaves the workspace",
                      "z not in");
    expect_load_error("[trajectory]\ntype = hold\noffset_m = 0 0 0.2\n", "t.ini:1", "leaves the workspace at t = 0.000 s", NULL);
    /* nor one that outlasts the longest run a scenario may ask for */
    expect_load_error("[trajectory]\ntype = hold\nhold_s = 3600.5\n", "t.ini:1", "the motion lasts 3600.5 s", "longest run (3600 s)");
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    c.traj.theta_amp_rad = (lindy_real_t)0.9;
    c.traj.theta_speed_radps = 1000;
    c.traj.theta_accel_radps2 = 1e6;
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
    if (!strstr(err, "[trajectory]: leaves the workspace") || !strstr(err, "theta not in [-0.7, 0.7]")) fail_msg("%s", err);
}

static void test_check(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[256] = "";
    lindy_plant_config_defaults(&c);
    /* every type plays from the playback source, and a spec the planner refuses is refused for any source */
    c.source = LINDY_PLANT_SRC_PLAYBACK;
    for (int ty = LINDY_TRAJ_TYPE_CIRCLE; ty <= LINDY_TRAJ_TYPE_HOLD; ty++) {
        c.traj.type = ty;
        c.traj.nwaypoint = ty == LINDY_TRAJ_TYPE_WAYPOINTS ? 2 : 0;
        c.traj.waypoint[1][0] = (lindy_real_t)0.05;
        if (lindy_plant_config_check(&c, err, sizeof err)) fail_msg("%s: %s", lindy_traj_type_name(ty), err);
    }
    c.source = LINDY_PLANT_SRC_LCM;
    c.traj.type = LINDY_TRAJ_TYPE_WAYPOINTS;
    c.traj.nwaypoint = 1;
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "[trajectory]: waypoints: fewer than 2"));
    lindy_plant_config_defaults(&c);
    c.dt_s = 0.0003;
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "[plant] dt_s"));
    lindy_plant_config_defaults(&c);
    snprintf(c.robot, sizeof c.robot, "delta");
    if (lindy_plant_config_check(&c, err, sizeof err)) fail_msg("delta: %s", err);
    snprintf(c.robot, sizeof c.robot, "scara");
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "quattro | delta"));
}

//---------------------------------------------------------------- [fault.N]

static const char *const g_faults =
    "[scenario]\n"                /* 1 */
    "seed = 3\n"
    "[fault.1]\n"                 /* 3 */
    "kind = drive_fault\n"
    "at_s = 0.8\n"
    "target = 2\n"
    "[fault.7]            ; numbers need not follow each other\n" /* 7 */
    "kind = can_drop\n"
    "at_s = 1\n"
    "duration_s = 0.5\n"
    "rate = 0.03\n"
    "[fault.2]\n"                 /* 12 */
    "at_s = 0.25              ; kind may come after the other keys\n"
    "duration_s = 0.1\n"
    "kind = bus_silence\n"
    "[fault.3]\n"
    "kind = camera_blackout\n"
    "at_s = 0.5\n"
    "[fault.4]\n"
    "kind = occlusion\n"
    "target = 0\n"
    "duration_s = 0.02\n"
    "[fault.5]\n"
    "kind = frame_corrupt\n"
    "[fault.6]\n"
    "kind = nan_torque\n"
    "target = 4\n"
    "at_s = 86400\n";

static void test_fault_sections(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    assert_int_equal(c.nfaults, 0);
    if (lindy_plant_config_load_string(&c, g_faults, "t.ini", err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
    assert_int_equal(c.nfaults, 7);
    static const int number[7] = { 1, 7, 2, 3, 4, 5, 6 };
    static const int kind[7] = { LINDY_FAULT_DRIVE_FAULT, LINDY_FAULT_CAN_DROP,     LINDY_FAULT_BUS_SILENCE,
                                 LINDY_FAULT_CAMERA_BLACKOUT, LINDY_FAULT_OCCLUSION, LINDY_FAULT_FRAME_CORRUPT,
                                 LINDY_FAULT_NAN_TORQUE };
    static const double at[7] = { 0.8, 1, 0.25, 0.5, 0, 0, 86400 }, dur[7] = { 0, 0.5, 0.1, 0, 0.02, 0, 0 };
    static const int target[7] = { 2, 0, 0, 0, 0, 0, 4 };
    static const double rate[7] = { 1, 0.03, 1, 1, 1, 1, 1 }; /* 1 when not given */
    for (int i = 0; i < 7; i++) {
        const lindy_fault_spec_t *f = &c.faults[i];
        assert_int_equal(f->number, number[i]);
        assert_int_equal(f->kind, kind[i]);
        assert_true(f->at_s == at[i] && f->duration_s == dur[i] && f->rate == rate[i]);
        assert_int_equal(f->target, target[i]);
        assert_ptr_equal(lindy_plant_config_fault(&c, number[i]), f);
    }
    assert_null(lindy_plant_config_fault(&c, 8));
    /* each section keeps its header's line, for the checks made after the load (lindy-run's) */
    static const int header[7] = { 3, 7, 12, 16, 19, 23, 25 };
    for (int i = 0; i < 7; i++) assert_int_equal(c.faults[i].line, header[i]);
    /* a fault that may start after the run is refused; one that starts before its end is not */
    assert_int_equal(lindy_fault_check_run(&c.faults[0], 0.81, err, sizeof err), 0);
    assert_int_equal(lindy_fault_check_run(&c.faults[0], 0.8, err, sizeof err), -1);
    if (!strstr(err, "[fault.1] at_s = 0.8: not within the run") || !strstr(err, "might never fire")) fail_msg("%s", err);
    assert_string_equal(lindy_fault_kind_name(LINDY_FAULT_FRAME_CORRUPT), "frame_corrupt");
    assert_string_equal(lindy_fault_kind_name(99), "?");
    /* the largest table */
    char text[2048];
    size_t n = 0;
    for (int i = 1; i <= LINDY_FAULT_MAX; i++) n += (size_t)snprintf(text + n, sizeof text - n, "[fault.%d]\nkind = occlusion\n", i);
    lindy_plant_config_defaults(&c);
    if (lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(c.nfaults, LINDY_FAULT_MAX);
}

static void test_fault_bad_values(void **state)
{
    (void)state;
    expect_load_error("[fault.1]\nkind = drive\n", "t.ini:2", "[fault.1] kind = 'drive'", "drive_fault | can_drop");
    expect_load_error("[fault.1]\nkind = can_drop\nat_s = -1\n", "t.ini:3", "[fault.1] at_s = '-1'", "[0, 86400]");
    expect_load_error("[fault.1]\nkind = can_drop\nat_s = soon\n", "t.ini:3", "[fault.1] at_s", "seconds");
    expect_load_error("[fault.1]\nkind = can_drop\nat_s = inf\n", "t.ini:3", "[fault.1] at_s", NULL);
    expect_load_error("[fault.2]\nkind = can_drop\nduration_s = -0.1\n", "t.ini:3", "[fault.2] duration_s", "[0, 86400]");
    expect_load_error("[fault.2]\nkind = can_drop\nduration_s = 1e6\n", "t.ini:3", "[fault.2] duration_s", NULL);
    expect_load_error("[fault.1]\nkind = can_drop\ntarget = 7\n", "t.ini:3", "[fault.1] target = '7'", "[0, 6]");
    expect_load_error("[fault.1]\nkind = can_drop\ntarget = 1.5\n", "t.ini:3", "[fault.1] target", "integer");
    expect_load_error("[fault.1]\nkind = can_drop\ntarget = -1\n", "t.ini:3", "[fault.1] target", NULL);
    expect_load_error("[fault.1]\nkind = can_drop\ntarget = 02\n", "t.ini:3", "[fault.1] target", NULL);
    expect_load_error("[fault.1]\nkind = can_drop\nrate = 1.01\n", "t.ini:3", "[fault.1] rate", "[0, 1]");
    expect_load_error("[fault.1]\nkind = can_drop\nrate = nan\n", "t.ini:3", "[fault.1] rate", "probability");
}

static void test_fault_bad_structure(void **state)
{
    (void)state;
    /* unknown key, key twice */
    expect_load_error("[fault.2]\nkind = can_drop\nwhen = 1\n", "t.ini:3", "[fault.2] when", "unknown key (known: kind");
    expect_load_error("[fault.1]\nkind = can_drop\nrate = 0.1\nrate = 0.2\n", "t.ini:4", "[fault.1] rate", "given twice");
    /* section numbers */
    expect_load_error("[scenario]\n[fault.-1]\n", "t.ini:2", "[fault.-1]", "positive integer");
    expect_load_error("[fault.01]\nkind = can_drop\n", "t.ini:1", "[fault.01]", "positive integer");
    expect_load_error("[fault.]\nkind = can_drop\n", "t.ini:1", "[fault.]", "positive integer");
    expect_load_error("[fault.1.5]\nkind = can_drop\n", "t.ini:1", "[fault.1.5]", "positive integer");
    expect_load_error("[fault.1000000]\nkind = can_drop\n", "t.ini:1", "[fault.1000000]", "positive integer");
    expect_load_error("\n[fault]\nkind = can_drop\n", "t.ini:2", "[fault]", "positive integer");
    /* duplicate sections, with keys or empty */
    expect_load_error("[fault.1]\nkind = can_drop\n[scenario]\nseed = 1\n[fault.1]\nat_s = 2\n", "t.ini:5", "[fault.1]",
                      "given twice (first at line 1)");
    expect_load_error("[fault.3]\n[fault.3]\nkind = occlusion\n", "t.ini:2", "[fault.3]", "given twice");
    /* seventeen sections */
    char text[2048];
    size_t n = 0;
    for (int i = 1; i <= LINDY_FAULT_MAX + 1; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "[fault.%d]\nkind = occlusion\n", i);
    expect_load_error(text, "t.ini:33", "[fault.17]", "more than 16");
}

static void test_fault_whole_section_rules(void **state)
{
    (void)state;
    /* kind missing: at the section's header */
    expect_load_error("[scenario]\nseed = 1\n[fault.4]\nat_s = 1\n[noise]\nmass_frac = 0\n", "t.ini:3",
                      "[fault.4]: kind missing", "drive_fault |");
    expect_load_error("[fault.4]\n", "t.ini:1", "[fault.4]: kind missing", NULL);
    /* keys that do not apply: at their own line, whatever the order */
    expect_load_error("[fault.1]\nat_s = 1\ntarget = 2\nkind = bus_silence\n", "t.ini:3",
                      "[fault.1] target: does not apply to bus_silence", "whole bus");
    expect_load_error("[fault.1]\nkind = camera_blackout\ntarget = 0\n", "t.ini:3", "target: does not apply", NULL);
    expect_load_error("[fault.1]\nkind = frame_corrupt\nrate = 0.1\ntarget = 1\n", "t.ini:4", "does not apply to frame_corrupt",
                      NULL);
    expect_load_error("[fault.1]\nkind = drive_fault\nrate = 0.5\n", "t.ini:3", "[fault.1] rate", "not to drive_fault");
    expect_load_error("[fault.1]\nkind = occlusion\nrate = 0.5\n", "t.ini:3", "not to occlusion", NULL);
    expect_load_error("[fault.1]\nkind = nan_torque\nrate = 0.5\n", "t.ini:3", "not to nan_torque", NULL);
    expect_load_error("[fault.2]\nkind = drive_fault\nat_s = 1\nduration_s = 0.1\n", "t.ini:4",
                      "[fault.2] duration_s = 0.1", "latches");
    /* the first section at fault is named */
    expect_load_error("[fault.1]\nkind = can_drop\n[fault.2]\nkind = occlusion\nrate = 0.1\n", "t.ini:5", "[fault.2]", NULL);
    /* what is accepted: drive_fault with duration 0, target 0 where it applies */
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    const char *ok = "[fault.1]\nkind = drive_fault\nduration_s = 0\ntarget = 0\n[fault.2]\nkind = can_drop\ntarget = 0\n";
    if (lindy_plant_config_load_string(&c, ok, "t.ini", err, sizeof err)) fail_msg("%s", err);
}

static void test_fault_set_and_check(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    assert_int_equal(lindy_plant_config_set(&c, "fault.12", "kind", "can_drop", err, sizeof err), 0);
    assert_int_equal(lindy_plant_config_set(&c, "fault.12", "rate", "0.2", err, sizeof err), 0);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
    assert_int_equal(c.nfaults, 1);
    assert_true(c.faults[0].rate == 0.2 && c.faults[0].number == 12);
    assert_int_equal(lindy_plant_config_set(&c, "fault.12", "rate", "0.3", err, sizeof err), -1);
    assert_non_null(strstr(err, "given twice"));
    assert_int_equal(lindy_plant_config_set(&c, "fault.0", "kind", "can_drop", err, sizeof err), -1);
    assert_non_null(strstr(err, "positive integer"));
    /* a section set key by key is checked whole by lindy_plant_config_check() */
    assert_int_equal(lindy_plant_config_set(&c, "fault.3", "at_s", "1", err, sizeof err), 0);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "[fault.3]: kind missing"));
    assert_int_equal(lindy_plant_config_set(&c, "fault.3", "kind", "bus_silence", err, sizeof err), 0);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), 0);
    assert_int_equal(lindy_plant_config_set(&c, "fault.3", "target", "1", err, sizeof err), 0);
    assert_int_equal(lindy_plant_config_check(&c, err, sizeof err), -1);
    assert_non_null(strstr(err, "[fault.3] target: does not apply to bus_silence"));
}

static int from_args(lindy_plant_config_t *c, char *err, size_t n, int argc, const char **argv)
{
    lindy_plant_config_defaults(c);
    return lindy_plant_config_from_args(c, argc, (char **)argv, err, n);
}

static void test_cli_overrides(void **state)
{
    (void)state;
    lindy_plant_config_t c;
    char err[512] = "", path[] = "/tmp/lindy_cfg_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char *file = "[scenario]\nseed = 5\nduration_s = 2\n[noise]\nmass_frac = 0.2\n[plant]\nsource = stub\n";
    assert_int_equal(write(fd, file, strlen(file)), (ssize_t)strlen(file));
    close(fd);
    /* the file applies first wherever --config stands; the options win */
    const char *argv[] = { "lindy-plant", "--seed", "8", "--mass-frac", "0.05", "--config", path, "--mode", "realtime",
                           "--source", "playback", "--traj", "square", "--duration", "0.5", "--geometry-m", "2e-5",
                           "--lcm-url", "udpm://239.255.76.67:7701?ttl=0", "--log", "/tmp/x.log", "--quiet" };
    int rc = from_args(&c, err, sizeof err, (int)(sizeof argv / sizeof argv[0]), argv);
    unlink(path);
    if (rc) fail_msg("%s", err);
    assert_int_equal(c.noise.seed, 8);
    assert_true(c.noise.mass_frac == 0.05 && c.noise.geometry_m == 2e-5);
    assert_true(c.duration_s == 0.5);
    assert_int_equal(c.mode, LINDY_PLANT_REALTIME);
    assert_int_equal(c.source, LINDY_PLANT_SRC_PLAYBACK);
    lindy_traj_spec_t thesis;
    assert_int_equal(lindy_traj_thesis_spec("square", &thesis), 0);
    assert_memory_equal(&c.traj, &thesis, sizeof thesis); /* --traj: the whole thesis motion */
    assert_true(c.traj.size_m == (lindy_real_t)0.08 && c.traj.nplane == 1 && c.traj.rotate_x_deg == 60);
    assert_string_equal(c.lcm_url, "udpm://239.255.76.67:7701?ttl=0");
    assert_string_equal(c.log_path, "/tmp/x.log");
    assert_int_equal(c.quiet, 1);
    /* the plant's own run may outlast the longest scenario (lindy-run adds the controller's boot) */
    const char *longer[] = { "lindy-plant", "--duration", "3602" };
    if (from_args(&c, err, sizeof err, 3, longer)) fail_msg("%s", err);
    assert_true(c.duration_s == 3602);
}

static void expect_args_error(const char *word, int argc, const char **argv)
{
    lindy_plant_config_t c;
    char err[512] = "";
    assert_int_equal(from_args(&c, err, sizeof err, argc, argv), -1);
    if (!strstr(err, word)) fail_msg("message '%s' lacks '%s'", err, word);
}

static void test_cli_errors(void **state)
{
    (void)state;
    const char *a1[] = { "p", "--bogus" }, *a2[] = { "p", "--mode", "bogus" }, *a3[] = { "p", "--duration", "-1" };
    const char *a4[] = { "p", "--mode" }, *a5[] = { "p", "stray" }, *a6[] = { "p", "--config", "/nonexistent.ini" };
    const char *a7[] = { "p", "--source", "playback", "--traj", "waypoints" }, *a8[] = { "p", "--seed", "x" };
    expect_args_error("unknown option '--bogus'", 2, a1);
    expect_args_error("--mode: [plant] mode = 'bogus'", 3, a2);
    expect_args_error("--duration: [scenario] duration_s = '-1'", 3, a3);
    const char *a9[] = { "p", "--duration", "86401" };
    expect_args_error("(0, 86400]", 3, a9);
    expect_args_error("needs a value", 2, a4);
    expect_args_error("unexpected argument 'stray'", 2, a5);
    expect_args_error("/nonexistent.ini: cannot open", 3, a6);
    expect_args_error("--traj 'waypoints': expected one of the thesis motions", 5, a7);
    expect_args_error("--seed", 3, a8);
    lindy_plant_config_t c;
    char err[64];
    const char *h[] = { "p", "--help" };
    assert_int_equal(from_args(&c, err, sizeof err, 2, h), 1);
    const char *v[] = { "p", "--version" };
    assert_int_equal(from_args(&c, err, sizeof err, 2, v), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),         cmocka_unit_test(test_good_file),
        cmocka_unit_test(test_missing_keys_keep_defaults), cmocka_unit_test(test_foreign_sections_skipped),
        cmocka_unit_test(test_unknown_section),  cmocka_unit_test(test_unknown_key),
        cmocka_unit_test(test_bad_number),       cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_trajectory_keys),  cmocka_unit_test(test_trajectory_reach),
        cmocka_unit_test(test_bad_enum),         cmocka_unit_test(test_sync_mode),
        cmocka_unit_test(test_syntax_error),
        cmocka_unit_test(test_check),            cmocka_unit_test(test_cli_overrides),
        cmocka_unit_test(test_cli_errors),       cmocka_unit_test(test_fault_sections),
        cmocka_unit_test(test_fault_bad_values), cmocka_unit_test(test_fault_bad_structure),
        cmocka_unit_test(test_fault_whole_section_rules), cmocka_unit_test(test_fault_set_and_check),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
