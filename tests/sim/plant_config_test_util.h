/* The plant configuration's error checks, shared by the tests of its sections
 * (test_plant_config.c) and of the fault sections (test_faults_plant.c).
 * Include after <cmocka.h> and plant_config.h. */
#ifndef LINDY_TESTS_PLANT_CONFIG_TEST_UTIL_H
#define LINDY_TESTS_PLANT_CONFIG_TEST_UTIL_H

#include <string.h>

/* Loads text and expects an error whose message contains every given word (NULL: none). */
static void expect_load_error(const char *text, const char *w1, const char *w2, const char *w3)
{
    lindy_plant_config_t c;
    char err[512] = "";
    lindy_plant_config_defaults(&c);
    assert_int_equal(lindy_plant_config_load_string(&c, text, "t.ini", err, sizeof err), -1);
    const char *words[3] = { w1, w2, w3 };
    for (int i = 0; i < 3; i++)
        if (words[i] && !strstr(err, words[i])) fail_msg("message '%s' lacks '%s'", err, words[i]);
}

#endif
