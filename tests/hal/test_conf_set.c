/* Tests of --set on a scenario's text (hal/conf/conf_set.h): a key replaced in
 * its section only, a key added to its section, a section added, [fault.N],
 * CR LF lines, the text the INI reader then accepts, and every refusal. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "conf/conf_ini.h"
#include "conf/conf_set.h"

static char g_buf[4096];

static void set_ok(const char *text, const char *assignment, const char *want)
{
    char err[256] = "";
    snprintf(g_buf, sizeof g_buf, "%s", text);
    if (lindy_cfg_text_set(g_buf, sizeof g_buf, assignment, err, sizeof err)) fail_msg("%s: %s", assignment, err);
    assert_string_equal(g_buf, want);
    /* whatever --set makes, the strict reader takes */
    if (lindy_ini_parse(g_buf, "t.ini", NULL, NULL, err, sizeof err)) fail_msg("%s gave a text the reader refuses: %s", assignment, err);
}

static void set_refused(const char *assignment, const char *words)
{
    char err[256] = "";
    snprintf(g_buf, sizeof g_buf, "[noise]\nimage_px = 1\n");
    assert_int_equal(lindy_cfg_text_set(g_buf, sizeof g_buf, assignment, err, sizeof err), -1);
    if (!strstr(err, words)) fail_msg("--set '%s': '%s' does not say '%s'", assignment, err, words);
    assert_string_equal(g_buf, "[noise]\nimage_px = 1\n");
}

static void test_replace(void **state)
{
    (void)state;
    /* the key of the named section only; its comment goes with the old value */
    set_ok("[scenario]\nseed = 1\n[noise]\nseed_x = 2\nimage_px = 1 ; px\n", "noise.image_px=0.5",
           "[scenario]\nseed = 1\n[noise]\nseed_x = 2\nimage_px = 0.5\n");
    set_ok("[scenario]\nseed=1\n", "scenario.seed=7", "[scenario]\nseed = 7\n");
    /* a prefix of another key is not that key; a commented key is not a key */
    set_ok("[noise]\nimage_px_max = 3\n;image_px = 9\n", "noise.image_px=2", "[noise]\nimage_px = 2\nimage_px_max = 3\n;image_px = 9\n");
    /* CR LF kept */
    set_ok("[plant]\r\ndt_s = 0.00025\r\n", "plant.dt_s=0.0005", "[plant]\r\ndt_s = 0.0005\r\n");
    /* an empty value is a value */
    set_ok("[plant]\nlog = run.log\n", "plant.log=", "[plant]\nlog = \n");
}

static void test_add(void **state)
{
    (void)state;
    set_ok("[noise]\nimage_px = 1\n", "noise.calib_k1=0.02", "[noise]\ncalib_k1 = 0.02\nimage_px = 1\n");
    set_ok("[scenario]\nseed = 1\n", "camera.enabled=on", "[scenario]\nseed = 1\n[camera]\nenabled = on\n");
    /* no line break at the end of the text, after a key or after the header */
    set_ok("[scenario]\nseed = 1", "noise.image_px=1", "[scenario]\nseed = 1\n[noise]\nimage_px = 1\n");
    set_ok("[noise]", "noise.image_px=1", "[noise]\nimage_px = 1\n");
    /* an empty text gets the section */
    set_ok("", "scenario.duration_s=1", "[scenario]\nduration_s = 1\n");
}

static void test_fault_sections(void **state)
{
    (void)state;
    set_ok("[fault.1]\nkind = drive_fault\nat_s = 1\n", "fault.1.at_s=2.5", "[fault.1]\nkind = drive_fault\nat_s = 2.5\n");
    set_ok("[fault.1]\nkind = drive_fault\n", "fault.12.kind=occluder", "[fault.1]\nkind = drive_fault\n[fault.12]\nkind = occluder\n");
    /* a value with '#' and ';' not after a blank (a CAN frame, waypoints) */
    set_ok("[fault.2]\nkind = can_inject\n", "fault.2.frame=201#0F00;FF", "[fault.2]\nframe = 201#0F00;FF\nkind = can_inject\n");
}

static void test_refusals(void **state)
{
    (void)state;
    set_refused("noise.image_px", "expected SECTION.KEY=VALUE");
    set_refused("image_px=1", "expected SECTION.KEY=VALUE");
    set_refused(".image_px=1", "expected SECTION.KEY=VALUE");
    set_refused("noise.=1", "expected SECTION.KEY=VALUE");
    set_refused("no[ise.image_px=1", "is not a section name");
    set_refused("noise.image px=1", "is not a key name");
    set_refused("noise.image_px=1\n[plant]", "control character or line break");
    set_refused("noise.image_px=1 ; two", "would start a comment");
    set_refused("noise.image_px= 1", "blanks around the value");
    char big[80];
    memset(big, 'k', sizeof big - 1);
    big[sizeof big - 1] = 0;
    char a[200];
    snprintf(a, sizeof a, "noise.%s=1", big);
    set_refused(a, "longer than 63 characters");
    /* the text's room */
    char small[24] = "[noise]\nimage_px = 1\n", err[256];
    assert_int_equal(lindy_cfg_text_set(small, sizeof small, "noise.image_px=1000000", err, sizeof err), -1);
    assert_non_null(strstr(err, "longer than 23 bytes"));
    assert_string_equal(small, "[noise]\nimage_px = 1\n");
}

/* Composing a scenario: sections and keys appended, the text the reader takes, and a text left whole when a line
 * does not fit. */
static void test_compose(void **state)
{
    (void)state;
    char buf[64] = "", err[256];
    assert_int_equal(lindy_cfg_text_add_section(buf, sizeof buf, "noise"), 0);
    assert_int_equal(lindy_cfg_text_add_key(buf, sizeof buf, "image_px", "1"), 0);
    assert_int_equal(lindy_cfg_text_add_section(buf, sizeof buf, "fault.1"), 0);
    assert_int_equal(lindy_cfg_text_add_key(buf, sizeof buf, "kind", "occluder"), 0);
    assert_string_equal(buf, "\n[noise]\nimage_px = 1\n\n[fault.1]\nkind = occluder\n");
    if (lindy_ini_parse(buf, "t.ini", NULL, NULL, err, sizeof err)) fail_msg("%s", err);
    char before[64];
    memcpy(before, buf, sizeof before);
    assert_int_equal(lindy_cfg_text_add_key(buf, sizeof buf, "at_s", "0.12345678901234567890"), -1);
    assert_string_equal(buf, before);
    assert_int_equal(lindy_cfg_text_add_key(NULL, 8, "k", "v"), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replace),
        cmocka_unit_test(test_add),
        cmocka_unit_test(test_fault_sections),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_compose),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
