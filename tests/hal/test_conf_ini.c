/* Tests of the strict INI reader (hal/conf/conf_ini.h): every rule of its
 * contract, each with a text the rule accepts and one it refuses, the line
 * and the words of every refusal, and what the owner's callbacks are given. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "conf/conf_ini.h"

/* What the callbacks saw: one line per call, "S line section" or "K line section key=<value>". */
typedef struct {
    char log[8192];
    size_t len;
    int calls;
    int fail_at_call;       /* the call (from 1) that refuses, 0 none */
} seen_t;

static int note(seen_t *s, char *err, size_t errsz, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static int note(seen_t *s, char *err, size_t errsz, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    s->len += (size_t)vsnprintf(s->log + s->len, sizeof s->log - s->len, fmt, ap);
    va_end(ap);
    if (s->len >= sizeof s->log) s->len = sizeof s->log - 1;
    if (++s->calls == s->fail_at_call) {
        snprintf(err, errsz, "refused by the owner");
        return -1;
    }
    return 0;
}

static int on_section(void *user, const char *sec, int line, char *err, size_t errsz)
{
    return note(user, err, errsz, "S %d %s\n", line, sec);
}

static int on_key(void *user, const char *sec, const char *key, const char *value, int line, char *err, size_t errsz)
{
    return note(user, err, errsz, "K %d %s %s=<%s>\n", line, sec, key, value);
}

static const lindy_ini_handler_t g_h = { on_section, on_key };

/* Parses text; expects success and the callbacks' log. */
static void accepted(const char *text, const char *log)
{
    seen_t s;
    memset(&s, 0, sizeof s);
    char err[512] = "";
    if (lindy_ini_parse(text, "t.ini", &g_h, &s, err, sizeof err)) fail_msg("refused: %s", err);
    if (strcmp(s.log, log)) fail_msg("callbacks saw\n%s\nexpected\n%s", s.log, log);
}

/* Parses text; expects a refusal whose message contains where and what. */
static void refused(const char *text, const char *where, const char *what)
{
    seen_t s;
    memset(&s, 0, sizeof s);
    char err[512] = "";
    assert_int_equal(lindy_ini_parse(text, "t.ini", &g_h, &s, err, sizeof err), -1);
    if (!strstr(err, where)) fail_msg("message '%s' lacks '%s'", err, where);
    if (what && !strstr(err, what)) fail_msg("message '%s' lacks '%s'", err, what);
}

static void test_lines_and_values(void **state)
{
    (void)state;
    accepted("[scenario]\nname = x\n\n[trajectory]\ntype = circle\n",
             "S 1 scenario\nK 2 scenario name=<x>\nS 4 trajectory\nK 5 trajectory type=<circle>\n");
    /* blanks around '=' and the value dropped, blanks inside kept, '=' in the value kept, empty value */
    accepted("[a]\nk=v\nk2 \t=\t v w  \nk3 = b = c\nk4 =\nk5 = \n",
             "S 1 a\nK 2 a k=<v>\nK 3 a k2=<v w>\nK 4 a k3=<b = c>\nK 5 a k4=<>\nK 6 a k5=<>\n");
    /* the last line needs no line end; a blank-only line is blank */
    accepted("[a]\n \t \nk = 1", "S 1 a\nK 3 a k=<1>\n");
    /* names: '.', '-', '_' and digits; a section name may hold what its owner refuses */
    accepted("[fault.12]\nat_s = 1\n[fault.-1]\nkind_2-x = y\n", "S 1 fault.12\nK 2 fault.12 at_s=<1>\nS 3 fault.-1\nK 4 fault.-1 kind_2-x=<y>\n");
    /* one key in two sections is two keys */
    accepted("[a]\nk = 1\n[b]\nk = 2\n", "S 1 a\nK 2 a k=<1>\nS 3 b\nK 4 b k=<2>\n");
    /* no callbacks: the syntax is judged all the same */
    char err[256] = "";
    assert_int_equal(lindy_ini_parse("[a]\nk = 1\n", "t.ini", NULL, NULL, err, sizeof err), 0);
    assert_int_equal(lindy_ini_parse("[a]\n k = 1\n", "t.ini", NULL, NULL, err, sizeof err), -1);
}

static void test_comments(void **state)
{
    (void)state;
    /* ';' and '#' at the line's start; a commented-out section or key is nothing */
    accepted("; head\n# also\n[a]\n;[b]\n#k = 2\nk = 1\n", "S 3 a\nK 6 a k=<1>\n");
    /* inline: a ';' after a blank, on keys and headers; "= ;" leaves an empty value */
    accepted("[a]   ; the first\nk = 1   ; one\nj = ; none\n", "S 1 a\nK 2 a k=<1>\nK 3 a j=<>\n");
    /* a ';' after no blank is the value's (waypoints), and so is '#' anywhere after the start */
    accepted("[a]\nw = 0 0 0 0; 1 2 3 4;5 6 7 8 ; end\nn = a#b # c\n",
             "S 1 a\nK 2 a w=<0 0 0 0; 1 2 3 4;5 6 7 8>\nK 3 a n=<a#b # c>\n");
}

static void test_any_line_length(void **state)
{
    (void)state;
    /* a long comment is one comment: its tail is no key (inih split lines at 200 characters) */
    static char text[120000];
    char tail[300];
    memset(tail, 'x', 250);
    tail[250] = 0;
    snprintf(text, sizeof text, "[scenario]\n; %s duration_s = 5\nseed = 2\n", tail);
    accepted(text, "S 1 scenario\nK 3 scenario seed=<2>\n");
    /* and so is one of 100000 characters */
    size_t n = (size_t)snprintf(text, sizeof text, "[a]\n#");
    memset(text + n, 'y', 100000);
    snprintf(text + n + 100000, sizeof text - n - 100000, " k = 1\nj = 2\n");
    accepted(text, "S 1 a\nK 3 a j=<2>\n");
    /* a value one character longer than LINDY_INI_VALUE_MAX is refused, never cut */
    n = (size_t)snprintf(text, sizeof text, "[a]\nk = ");
    memset(text + n, '7', LINDY_INI_VALUE_MAX + 1);
    snprintf(text + n + LINDY_INI_VALUE_MAX + 1, sizeof text - n - LINDY_INI_VALUE_MAX - 1, "\n");
    refused(text, "t.ini:2", "[a] k: value longer than 4095");
}

/* The value's length alone, counted by a callback that keeps nothing. */
static int count_value(void *user, const char *sec, const char *key, const char *value, int line, char *err, size_t errsz)
{
    (void)sec, (void)key, (void)line, (void)err, (void)errsz;
    *(size_t *)user = strlen(value);
    return 0;
}

static void test_long_value_whole(void **state)
{
    (void)state;
    static char text[LINDY_INI_VALUE_MAX + 64];
    size_t n = (size_t)snprintf(text, sizeof text, "[a]\nk = ");
    memset(text + n, '7', LINDY_INI_VALUE_MAX);
    memcpy(text + n + LINDY_INI_VALUE_MAX, "   ; c\n", 8);
    size_t len = 0;
    char err[256] = "";
    const lindy_ini_handler_t h = { NULL, count_value };
    if (lindy_ini_parse(text, "t.ini", &h, &len, err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(len, LINDY_INI_VALUE_MAX);
}

static void test_indented_lines(void **state)
{
    (void)state;
    /* a continuation of the previous value elsewhere; here an error at its line */
    refused("[trajectory]\ntype = circle\n  size_m = 0.1\n", "t.ini:3", "indented");
    refused("[a]\nk = 1\n\tmore\n", "t.ini:3", "indented");
    refused("[a]\n  ; an indented comment too\n", "t.ini:2", "indented");
    refused(" [a]\n", "t.ini:1", "indented");
}

static void test_duplicates(void **state)
{
    (void)state;
    refused("[scenario]\nduration_s = 2\nseed = 3\nduration_s = 5\n", "t.ini:4",
            "[scenario] duration_s: given twice (first at line 2)");
    refused("[controller]\nspace = lcs\n[scenario]\nseed = 1\n[controller]\nzeta = 1\n", "t.ini:5",
            "[controller]: section given twice (first at line 1)");
    refused("[a]\n[a]\n", "t.ini:2", "given twice (first at line 1)");
    /* a key given twice is refused before its second value reaches the owner */
    seen_t s;
    memset(&s, 0, sizeof s);
    char err[256];
    assert_int_equal(lindy_ini_parse("[a]\nk = 1\nk = 2\n", "t.ini", &g_h, &s, err, sizeof err), -1);
    assert_string_equal(s.log, "S 1 a\nK 2 a k=<1>\n");
}

static void test_empty_and_orphans(void **state)
{
    (void)state;
    refused("", "t.ini:1", "no section");
    refused("; only\n\n# comments\n", "t.ini:1", "no section");
    refused("\r\n  \n", "t.ini:1", "no section");
    accepted("[a]\n", "S 1 a\n"); /* a section without keys is the owner's to judge */
    refused("duration_s = 5\n[scenario]\n", "t.ini:1", "before the first [section]");
}

static void test_line_ends_and_bytes(void **state)
{
    (void)state;
    /* CR LF as LF: no '\r' reaches a value, the lines count alike */
    accepted("[a]\r\nk = 1\r\n\r\n[b] ; c\r\nj = x y \r\n", "S 1 a\nK 2 a k=<1>\nS 4 b\nK 5 b j=<x y>\n");
    /* a UTF-8 byte-order mark before the first line */
    accepted("\xEF\xBB\xBF[a]\nk = 1\n", "S 1 a\nK 2 a k=<1>\n");
    accepted("[a]\nname = caf\xC3\xA9\t2\n", "S 1 a\nK 2 a name=<caf\xC3\xA9\t2>\n");
    refused("[a]\nk = 1\rj = 2\n", "t.ini:2", "carriage return");
    refused("[a]\rk = 1\n", "t.ini:1", "carriage return");
    refused("[a]\nk = 1\x1b[0m\n", "t.ini:2", "control character 0x1b");
    refused("[a]\nk = \x7f\n", "t.ini:2", "control character 0x7f");
    /* the text ends at its NUL (lindy_cfg_read_file() refuses files that hold one) */
    accepted("[a]\nk = 1\n\0[a]\n", "S 1 a\nK 2 a k=<1>\n");
}

static void test_headers(void **state)
{
    (void)state;
    refused("[scenario\nk = 1\n", "t.ini:1", "']'");
    refused("[]\n", "t.ini:1", "needs a name");
    refused("[a] b\n", "t.ini:1", "text after");
    refused("[a]]\n", "t.ini:1", "text after");
    refused("[fault 1]\n", "t.ini:1", "no blank");
    refused("[a[b]\n", "t.ini:1", "no blank");
    char text[128];
    snprintf(text, sizeof text, "[%064d]\n", 0);
    refused(text, "t.ini:1", "longer than 63");
    snprintf(text, sizeof text, "[%063d]\nk = 1\n", 0);
    seen_t s;
    memset(&s, 0, sizeof s);
    char err[256];
    assert_int_equal(lindy_ini_parse(text, "t.ini", &g_h, &s, err, sizeof err), 0);
}

static void test_keys(void **state)
{
    (void)state;
    refused("[a]\nseed 3\n", "t.ini:2", "syntax error");
    refused("[a]\n= 3\n", "t.ini:2", "a key is");
    refused("[a]\nmass frac = 3\n", "t.ini:2", "'mass frac'");
    refused("[a]\nk: 3\n", "t.ini:2", "syntax error"); /* one separator: '=' */
    refused("[a]\nk/x = 3\n", "t.ini:2", "a key is");
    char text[128];
    snprintf(text, sizeof text, "[a]\n%064d = 1\n", 0);
    refused(text, "t.ini:2", "longer than 63");
}

static void test_limits(void **state)
{
    (void)state;
    static char text[16384];
    size_t n = 0;
    for (int i = 0; i < LINDY_INI_MAX_SECTIONS; i++) n += (size_t)snprintf(text + n, sizeof text - n, "[s%d]\n", i);
    char err[256] = "";
    assert_int_equal(lindy_ini_parse(text, "t.ini", NULL, NULL, err, sizeof err), 0);
    snprintf(text + n, sizeof text - n, "[s%d]\n", LINDY_INI_MAX_SECTIONS);
    refused(text, "t.ini:65", "more than 64 sections");
    n = (size_t)snprintf(text, sizeof text, "[a]\n");
    for (int i = 0; i < LINDY_INI_MAX_KEYS; i++) n += (size_t)snprintf(text + n, sizeof text - n, "k%d = 1\n", i);
    assert_int_equal(lindy_ini_parse(text, "t.ini", NULL, NULL, err, sizeof err), 0);
    snprintf(text + n, sizeof text - n, "k%d = 1\n", LINDY_INI_MAX_KEYS);
    refused(text, "t.ini:66", "more than 64 keys");
}

static void test_owner_refusals(void **state)
{
    (void)state;
    /* the owner's message at the line of its call, and nothing read after it */
    seen_t s;
    memset(&s, 0, sizeof s);
    s.fail_at_call = 3;
    char err[256] = "";
    assert_int_equal(lindy_ini_parse("[a]\nk = 1\n\n[b]\nj = 2\n", "dir/x.ini", &g_h, &s, err, sizeof err), -1);
    assert_string_equal(err, "dir/x.ini:4: refused by the owner");
    assert_int_equal(s.calls, 3);
    memset(&s, 0, sizeof s);
    s.fail_at_call = 2;
    assert_int_equal(lindy_ini_parse("[a]\nk = 1\n[a]\n", "x.ini", &g_h, &s, err, sizeof err), -1);
    assert_string_equal(err, "x.ini:2: refused by the owner");
    /* a NULL text or name */
    assert_int_equal(lindy_ini_parse(NULL, "x.ini", &g_h, &s, err, sizeof err), -1);
    assert_int_equal(lindy_ini_parse("k = 1\n", NULL, NULL, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, ":1:"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lines_and_values),  cmocka_unit_test(test_comments),
        cmocka_unit_test(test_any_line_length),   cmocka_unit_test(test_long_value_whole),
        cmocka_unit_test(test_indented_lines),    cmocka_unit_test(test_duplicates),
        cmocka_unit_test(test_empty_and_orphans), cmocka_unit_test(test_line_ends_and_bytes),
        cmocka_unit_test(test_headers),           cmocka_unit_test(test_keys),
        cmocka_unit_test(test_limits),            cmocka_unit_test(test_owner_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
