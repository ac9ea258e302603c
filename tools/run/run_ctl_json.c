/* The controller's own report as lindy-run reads it; see run_ctl_json.h. */
#include "run_ctl_json.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The controller's own record (faults with their reaction times), inserted verbatim. */
char *lindy_run_read_small(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) return NULL;
    static char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == ' ')) buf[--n] = 0;
    return buf;
}

/* The end of the string whose opening quote is at p (the character after its closing quote), NULL when unclosed. */
static const char *string_end(const char *p)
{
    for (p++; *p && *p != '"'; p++)
        if (*p == '\\' && p[1]) p++;
    return *p ? p + 1 : NULL;
}

/* The string at p without its quotes and escapes, into out (a \\u escape beyond ASCII as '?'). */
static const char *unescape(const char *p, const char *end, char *out, size_t outsz)
{
    size_t n = 0;
    for (p++; p < end - 1 && n + 1 < outsz; p++) {
        char c = *p;
        if (c == '\\' && p + 1 < end - 1) {
            c = *++p;
            if (c == 'n') c = '\n';
            else if (c == 't') c = '\t';
            else if (c == 'r') c = '\r';
            else if (c == 'b' || c == 'f') c = ' ';
            else if (c == 'u') {
                unsigned v = 0;
                for (int i = 0; i < 4 && p + 1 < end - 1; i++) {
                    const char h = *++p;
                    v = v * 16 + (unsigned)(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
                }
                c = v >= 0x20 && v < 0x7f ? (char)v : '?';
            }
        }
        out[n++] = c;
    }
    out[n] = 0;
    return out;
}

/* The JSON array, object or string value of "key" in text (the controller's own report), copied
 * into out: an array or object as its text, a string without its quotes and escapes. */
const char *lindy_run_json_value(const char *text, const char *key, char *out, size_t outsz, const char *dflt)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    const char *p = text ? strstr(text, pat) : NULL;
    if (!p || outsz == 0) return dflt;
    p += strlen(pat);
    const char *e = p;
    if (*p == '"') {
        if (!(e = string_end(p))) return dflt;
        return unescape(p, e, out, outsz);
    }
    if (*p != '[' && *p != '{') return dflt;
    /* brackets inside strings do not count */
    int depth = 0;
    for (; *e; e++) {
        if (*e == '"') {
            if (!(e = string_end(e))) return dflt;
            e--;
            continue;
        }
        if (*e == '[' || *e == '{') depth++;
        if ((*e == ']' || *e == '}') && --depth == 0) { e++; break; }
    }
    if (depth != 0) return dflt;
    const size_t n = (size_t)(e - p) < outsz - 1 ? (size_t)(e - p) : outsz - 1;
    memcpy(out, p, n);
    out[n] = 0;
    return out;
}

/* The number after "key": in text, or NAN. */
double lindy_run_json_number(const char *text, const char *key)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    const char *p = text ? strstr(text, pat) : NULL;
    if (!p) return NAN;
    char *end;
    const double v = strtod(p + strlen(pat), &end);
    return end == p + strlen(pat) ? NAN : v;
}

/* The controller's first recorded fault as one line: cause, time, cycle and state at the time. */
const char *lindy_run_first_fault(const char *dir)
{
    static char line[512];
    char path[1200], cause[160], kind[64];
    snprintf(path, sizeof path, "%s/ctl.json", dir);
    const char *ctl = lindy_run_read_small(path);
    const char *f = ctl ? strstr(ctl, "\"faults\": [{") : NULL;
    if (!f) {
        snprintf(line, sizeof line, "no fault recorded (%s)", ctl ? "ctl.json has none" : "no ctl.json");
        return line;
    }
    const double t = lindy_run_json_number(f, "t_s"), cycle = lindy_run_json_number(f, "cycle");
    snprintf(line, sizeof line, "%s: %s at t %.3f s, cycle %.0f", lindy_run_json_value(f, "kind", kind, sizeof kind, "?"),
             lindy_run_json_value(f, "cause", cause, sizeof cause, "?"), t, cycle);
    return line;
}

