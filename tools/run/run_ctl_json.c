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

/* The JSON array, object or string value of "key" in text (the controller's own report), copied into out. */
const char *lindy_run_json_value(const char *text, const char *key, char *out, size_t outsz, const char *dflt)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    const char *p = text ? strstr(text, pat) : NULL;
    if (!p) return dflt;
    p += strlen(pat);
    const char *e = p;
    if (*p == '[' || *p == '{') {
        /* the writer puts no bracket inside its strings */
        int depth = 0;
        for (; *e; e++) {
            if (*e == '[' || *e == '{') depth++;
            if ((*e == ']' || *e == '}') && --depth == 0) { e++; break; }
        }
    } else if (*p == '"') {
        e = strchr(p + 1, '"');
        if (!e) return dflt;
        p++;
    } else return dflt;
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

