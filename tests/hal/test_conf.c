/* Tests of hal/conf: which process owns which section, calibration files
 * written and read back exactly and refused when broken, and the [observer]
 * section's keys and checks. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "conf/conf_camera.h"
#include "conf/conf_observer.h"
#include "conf/conf_text.h"

static void test_owners(void **state)
{
    (void)state;
    const unsigned both = LINDY_CFG_OWNER_PLANT | LINDY_CFG_OWNER_CTL;
    assert_int_equal(lindy_cfg_section_owner("scenario"), both);
    assert_int_equal(lindy_cfg_section_owner("trajectory"), both);
    assert_int_equal(lindy_cfg_section_owner("noise"), LINDY_CFG_OWNER_PLANT);
    assert_int_equal(lindy_cfg_section_owner("camera"), LINDY_CFG_OWNER_PLANT);
    assert_int_equal(lindy_cfg_section_owner("fault.3"), LINDY_CFG_OWNER_PLANT);
    assert_int_equal(lindy_cfg_section_owner("observer"), LINDY_CFG_OWNER_CTL);
    assert_int_equal(lindy_cfg_section_owner("controller"), LINDY_CFG_OWNER_CTL);
    assert_int_equal(lindy_cfg_section_owner("Controller"), 0);
    assert_int_equal(lindy_cfg_section_owner("controllers"), 0);
    assert_int_equal(lindy_cfg_section_owner(""), 0);
    assert_int_equal(lindy_cfg_section_owner(NULL), 0);
}

static const char *tmp_path(void)
{
    static char p[64];
    snprintf(p, sizeof p, "/tmp/lindy-test-conf-%d.ini", (int)getpid());
    return p;
}

static void write_text(const char *text)
{
    FILE *f = fopen(tmp_path(), "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* A camera turned by an awkward angle, so every digit of the rotation matters. */
static lindy_camera_params_t odd_camera(void)
{
    lindy_camera_params_t c = { 640, 480, 501.25, 499.75, 319.5, 241.125, -0.0712345678901234, 0.0123456789012345,
                                { 0.0123, -0.0456, -0.0199999 }, { 0 } };
    const double a = 0.3141592653589793, ca = cos(a), sa = sin(a);
    const lindy_real_t r[9] = { ca, -sa, 0, -sa, -ca, 0, 0, 0, -1 };
    memcpy(c.rot, r, sizeof r);
    return c;
}

static void test_camera_round_trip(void **state)
{
    (void)state;
    const lindy_camera_params_t c = odd_camera();
    FILE *f = fopen(tmp_path(), "w");
    assert_non_null(f);
    assert_int_equal(lindy_conf_camera_write(f, &c, "test"), 0);
    fclose(f);
    lindy_camera_params_t r;
    char err[256] = "";
    assert_int_equal(lindy_conf_camera_load(&r, tmp_path(), err, sizeof err), 0);
    assert_int_equal(r.width_px, c.width_px);
    assert_int_equal(r.height_px, c.height_px);
    assert_true(r.fx == c.fx && r.fy == c.fy && r.cx == c.cx && r.cy == c.cy && r.k1 == c.k1 && r.k2 == c.k2);
    for (int i = 0; i < 3; i++) assert_true(r.pos_m[i] == c.pos_m[i]);
    for (int i = 0; i < 9; i++) assert_true(r.rot[i] == c.rot[i]);
    unlink(tmp_path());
}

static void refused(const char *text, const char *want)
{
    write_text(text);
    lindy_camera_params_t r;
    memset(&r, 0x5a, sizeof r);
    const lindy_camera_params_t before = r;
    char err[256] = "";
    assert_int_equal(lindy_conf_camera_load(&r, tmp_path(), err, sizeof err), -1);
    if (!strstr(err, want)) fail_msg("'%s' does not say '%s'", err, want);
    assert_memory_equal(&r, &before, sizeof r); /* nothing of a refused file is taken */
    unlink(tmp_path());
}

#define GOOD_HEAD "[camera]\nwidth_px = 1024\nheight_px = 1024\nfx = 512\nfy = 512\ncx = 511.5\ncy = 511.5\n"
#define GOOD_TAIL "k1 = 0\nk2 = 0\npos_m = 0 0 -0.02\n"
#define GOOD_ROT "rot_row1 = 1 0 0\nrot_row2 = 0 -1 0\nrot_row3 = 0 0 -1\n"

static void test_camera_refused(void **state)
{
    (void)state;
    write_text(GOOD_HEAD GOOD_TAIL GOOD_ROT);
    lindy_camera_params_t r;
    char err[256] = "";
    assert_int_equal(lindy_conf_camera_load(&r, tmp_path(), err, sizeof err), 0);
    refused(GOOD_HEAD GOOD_TAIL "rot_row1 = 1 0 0\nrot_row2 = 0 -1 0\n", "rot_row3: missing");
    refused(GOOD_HEAD GOOD_TAIL "rot_row1 = 1 0 0\nrot_row2 = 0 1 0\nrot_row3 = 0 0 -1\n", "not a rotation");
    refused(GOOD_HEAD GOOD_TAIL "rot_row1 = 1 0 0\nrot_row2 = 0 -1 0\nrot_row3 = 0 0 -0.9\n", "not a rotation");
    refused(GOOD_HEAD GOOD_TAIL GOOD_ROT "fx = 500\n", "fx: given twice");
    refused(GOOD_HEAD GOOD_TAIL GOOD_ROT "focal = 3\n", "focal: unknown key");
    refused(GOOD_HEAD GOOD_TAIL GOOD_ROT "[plant]\ndt_s = 1\n", "[plant]: unknown section");
    refused(GOOD_HEAD GOOD_TAIL GOOD_ROT "[plant]\n", "[plant]: unknown section"); /* empty, refused all the same */
    refused(GOOD_HEAD GOOD_TAIL GOOD_ROT "[camera]\n", "section given twice (first at line 1)");
    refused(GOOD_HEAD "  k1 = 0\n", ":8: an indented line");
    refused("; no section\n", ":1: no section");
    refused("[camera]\npos_m = 1-2 3\n", "pos_m = '1-2 3'"); /* numbers apart by blanks */
    refused("[camera]\nwidth_px = 10.5\n", "width_px");
    refused("[camera]\nfx = 0\n", "fx = '0'");
    refused("[camera]\nfx = nan\n", "fx = 'nan'");
    refused("[camera]\npos_m = 1 2\n", "pos_m = '1 2'");
    refused("[camera]\npos_m = 1 2 3 4\n", "pos_m");
    char err2[256] = "";
    assert_int_equal(lindy_conf_camera_load(&r, "/nonexistent/calib.ini", err2, sizeof err2), -1);
    assert_non_null(strstr(err2, "cannot open"));
}

static void test_observer_keys(void **state)
{
    (void)state;
    lindy_conf_observer_t o;
    lindy_conf_observer_defaults(&o);
    char err[512] = "";
    /* the defaults are the measured best: encoders fused, 1.2 px */
    assert_int_equal(o.obs.fusion, 1);
    assert_true(o.obs.image_sigma_px == LINDY_R(1.2));
    assert_int_equal(lindy_conf_observer_check(&o, err, sizeof err), 0);
    assert_int_equal(lindy_conf_observer_set(&o, "fusion", "none", err, sizeof err), 0);
    assert_int_equal(o.obs.fusion, 0);
    assert_int_equal(lindy_conf_observer_set(&o, "roi_px", "40", err, sizeof err), 0);
    assert_int_equal(o.roi.roi_w, 40);
    assert_int_equal(o.roi.roi_h, 40);
    assert_int_equal(o.encoder_sigma_set, 0);
    assert_int_equal(lindy_conf_observer_set(&o, "encoder_sigma_rad", "1e-5", err, sizeof err), 0);
    assert_int_equal(o.encoder_sigma_set, 1);
    assert_int_equal(lindy_conf_observer_set(&o, "window", "2.5", err, sizeof err), -1);
    assert_non_null(strstr(err, "window"));
    assert_int_equal(lindy_conf_observer_set(&o, "fusion", "both", err, sizeof err), -1);
    assert_int_equal(lindy_conf_observer_set(&o, "windows", "2", err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown key"));
    /* an exposure longer than the cycle is refused where it is read; the check refuses it set otherwise */
    assert_int_equal(lindy_conf_observer_set(&o, "exposure_us", "1999", err, sizeof err), 0);
    assert_int_equal(lindy_conf_observer_check(&o, err, sizeof err), 0);
    assert_int_equal(lindy_conf_observer_set(&o, "exposure_us", "2000", err, sizeof err), -1);
    assert_non_null(strstr(err, "[observer] exposure_us = '2000': expected an integer in [1, 1999]"));
    o.exposure_us = 2500;
    assert_int_equal(lindy_conf_observer_check(&o, err, sizeof err), -1);
    assert_non_null(strstr(err, "shorter than the 2 ms cycle"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_owners),
        cmocka_unit_test(test_camera_round_trip),
        cmocka_unit_test(test_camera_refused),
        cmocka_unit_test(test_observer_keys),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
