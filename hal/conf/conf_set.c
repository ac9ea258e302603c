/* --set SECTION.KEY=VALUE on a scenario's text (conf_set.h). */
#include "conf_set.h"

#include <stdio.h>
#include <string.h>

#include "conf_ini.h"
#include "conf_text.h"

static int is_blank(char c) { return c == ' ' || c == '\t'; }

static int is_key_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

static int is_section_char(char c) { return (unsigned char)c > ' ' && c != 0x7f && c != '[' && c != ']'; }

/* Replaces buf[at, at + n) by the m bytes of s; -1 when the text would not fit in cap. */
static int splice(char *buf, size_t cap, size_t at, size_t n, const char *s, size_t m)
{
    const size_t len = strlen(buf);
    if (len - n + m + 1 > cap) return -1;
    memmove(buf + at + m, buf + at + n, len - at - n + 1);
    memcpy(buf + at, s, m);
    return 0;
}

/* The section name of a header line [p, end) (content as conf_ini reads it), or n = 0. */
static size_t header_name(const char *p, const char *end, const char **name)
{
    if (p >= end || *p != '[') return 0;
    const char *close = memchr(p, ']', (size_t)(end - p));
    if (!close) return 0;
    *name = p + 1;
    return (size_t)(close - p - 1);
}

/* Whether the key line [p, end) sets key (n characters): the key, then blanks or '='. */
static int sets_key(const char *p, const char *end, const char *key, size_t n)
{
    if ((size_t)(end - p) < n || memcmp(p, key, n)) return 0;
    const char *s = p + n;
    while (s < end && is_blank(*s)) s++;
    return s < end && *s == '=';
}

/* Appends the formatted text; -1 and buf unchanged when it does not fit. */
static int add(char *buf, size_t cap, const char *a, const char *b, const char *c, const char *d)
{
    if (!buf || !a || !b || !c || !d) return -1;
    const size_t n = strlen(buf);
    if (n >= cap) return -1;
    const int w = snprintf(buf + n, cap - n, "%s%s%s%s", a, b, c, d);
    if (w < 0 || (size_t)w >= cap - n) {
        buf[n] = 0;
        return -1;
    }
    return 0;
}

int lindy_cfg_text_add_section(char *buf, size_t cap, const char *section) { return add(buf, cap, "\n[", section, "]", "\n"); }

int lindy_cfg_text_add_key(char *buf, size_t cap, const char *key, const char *value)
{
    return add(buf, cap, key, " = ", value, "\n");
}

int lindy_cfg_read_with_sets(const char *path, const char *const *sets, int nsets, char *buf, char *name, size_t namesz, char *err,
                             size_t errsz)
{
    if (!buf || nsets < 0 || (nsets > 0 && !sets)) return lindy_cfg_fail(err, errsz, "no buffer");
    buf[0] = 0;
    if (path && lindy_cfg_read_file(path, buf, err, errsz)) return -1;
    for (int i = 0; i < nsets; i++)
        if (lindy_cfg_text_set(buf, LINDY_CFG_FILE_MAX + 1, sets[i], err, errsz)) return -1;
    if (name && namesz) snprintf(name, namesz, "%s%s", path ? path : "--set", path && nsets ? " (with --set)" : "");
    return 0;
}

int lindy_cfg_text_set(char *buf, size_t cap, const char *assignment, char *err, size_t errsz)
{
    if (!buf || !assignment) return lindy_cfg_fail(err, errsz, "--set: no text");
    const char *eq = strchr(assignment, '='), *dot = strchr(assignment, '.');
    /* [fault.N]: the section's own dot is not the separator */
    if (dot && !strncmp(assignment, "fault.", 6)) {
        const char *d = assignment + 6;
        while (*d >= '0' && *d <= '9') d++;
        if (d > assignment + 6 && *d == '.') dot = d;
    }
    if (!eq || !dot || dot > eq || dot == assignment || eq == dot + 1)
        return lindy_cfg_fail(err, errsz, "--set '%s': expected SECTION.KEY=VALUE (e.g. noise.image_px=1)", assignment);
    const size_t ns = (size_t)(dot - assignment), nk = (size_t)(eq - dot - 1);
    const char *sec = assignment, *key = dot + 1, *val = eq + 1;
    if (ns > LINDY_INI_NAME_MAX || nk > LINDY_INI_NAME_MAX)
        return lindy_cfg_fail(err, errsz, "--set '%s': a section or key name longer than %d characters", assignment, LINDY_INI_NAME_MAX);
    for (size_t i = 0; i < ns; i++)
        if (!is_section_char(sec[i])) return lindy_cfg_fail(err, errsz, "--set '%s': '%.*s' is not a section name", assignment, (int)ns, sec);
    for (size_t i = 0; i < nk; i++)
        if (!is_key_char(key[i])) return lindy_cfg_fail(err, errsz, "--set '%s': '%.*s' is not a key name", assignment, (int)nk, key);
    const size_t nv = strlen(val);
    if (nv > LINDY_INI_VALUE_MAX) return lindy_cfg_fail(err, errsz, "--set '%.*s': a value longer than %d characters", (int)(ns + nk + 1), sec, LINDY_INI_VALUE_MAX);
    for (size_t i = 0; i < nv; i++) {
        const unsigned char c = (unsigned char)val[i];
        if ((c < ' ' && c != '\t') || c == 0x7f)
            return lindy_cfg_fail(err, errsz, "--set '%.*s': a control character or line break in the value", (int)(ns + nk + 1), sec);
        if (c == ';' && i > 0 && is_blank(val[i - 1]))
            return lindy_cfg_fail(err, errsz, "--set '%.*s': ' ;' in the value would start a comment", (int)(ns + nk + 1), sec);
    }
    if (nv > 0 && (is_blank(val[0]) || is_blank(val[nv - 1])))
        return lindy_cfg_fail(err, errsz, "--set '%.*s': blanks around the value (a file drops them; quote nothing)", (int)(ns + nk + 1), sec);

    char line[2 * LINDY_INI_NAME_MAX + LINDY_INI_VALUE_MAX + 8];
    const size_t nl = (size_t)snprintf(line, sizeof line, "%.*s = %s", (int)nk, key, val);
    size_t header_end = (size_t)-1; /* just past the target section's header line */
    int in = 0;
    for (size_t at = 0; buf[at];) {
        const char *p = buf + at, *eol = strchr(p, '\n');
        const char *end = eol ? eol : p + strlen(p);
        const size_t next = eol ? (size_t)(eol + 1 - buf) : (size_t)(end - buf);
        const char *c_end = end > p && end[-1] == '\r' ? end - 1 : end;
        const char *name;
        const size_t n = header_name(p, c_end, &name);
        if (n) {
            in = n == ns && !memcmp(name, sec, ns);
            if (in) header_end = next;
        } else if (in && sets_key(p, c_end, key, nk)) {
            if (splice(buf, cap, at, (size_t)(c_end - p), line, nl)) goto too_long;
            return 0;
        }
        at = next;
    }
    if (header_end != (size_t)-1) {
        /* after a header that ends the text without a line break, the key needs one first */
        const int lf = header_end > 0 && buf[header_end - 1] != '\n';
        char ins[sizeof line + 2];
        const size_t ni = (size_t)snprintf(ins, sizeof ins, "%s%s\n", lf ? "\n" : "", line);
        if (splice(buf, cap, header_end, 0, ins, ni)) goto too_long;
        return 0;
    }
    const size_t len = strlen(buf);
    char add[sizeof line + LINDY_INI_NAME_MAX + 8];
    const size_t na = (size_t)snprintf(add, sizeof add, "%s[%.*s]\n%s\n", len > 0 && buf[len - 1] != '\n' ? "\n" : "", (int)ns, sec,
                                       line);
    if (splice(buf, cap, len, 0, add, na)) goto too_long;
    return 0;
too_long:
    return lindy_cfg_fail(err, errsz, "--set '%.*s': the scenario would be longer than %zu bytes", (int)(ns + nk + 1), sec,
                          cap - 1);
}
