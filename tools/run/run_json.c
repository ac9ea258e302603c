/* JSON writing and checking for lindy-run; see run_json.h. */
#include "run_json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Length of the UTF-8 sequence at p (1..4), 0 when it is not a valid one. */
static int utf8_len(const unsigned char *p)
{
    const int n = p[0] >= 0xf0 && p[0] <= 0xf4 ? 4 : p[0] >= 0xe0 ? 3 : p[0] >= 0xc2 && p[0] < 0xe0 ? 2 : 0;
    for (int i = 1; i < n; i++)
        if ((p[i] & 0xc0) != 0x80) return 0;
    return n;
}

void lindy_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
        if (*p == '"' || *p == '\\') {
            fprintf(f, "\\%c", *p);
        } else if (*p < 0x20 || *p == 0x7f) {
            fprintf(f, "\\u%04x", *p);
        } else if (*p < 0x80) {
            fputc(*p, f);
        } else {
            /* a file name need not be UTF-8, JSON text must be: a byte that starts no valid
             * sequence becomes U+FFFD */
            const int n = utf8_len(p);
            if (n == 0) fputs("\\ufffd", f);
            else fwrite(p, 1, (size_t)n, f), p += n - 1;
        }
    }
    fputc('"', f);
}

void lindy_json_number(FILE *f, lindy_json_nonfinite_t *nf, const char *name, const char *fmt, double v)
{
    if (isfinite(v)) {
        fprintf(f, fmt, v);
        return;
    }
    fputs("null", f);
    if (!nf) return;
    const size_t need = strlen(name) + 1;
    if (nf->len + need < sizeof nf->names) {
        memcpy(nf->names + nf->len, name, need); /* NUL-separated */
        nf->len += need;
    }
    nf->n++;
}

void lindy_json_field(FILE *f, lindy_json_nonfinite_t *nf, int first, const char *name, const char *fmt, double v)
{
    const char *leaf = strrchr(name, '.');
    fprintf(f, "%s\"%s\": ", first ? "" : ", ", leaf ? leaf + 1 : name);
    lindy_json_number(f, nf, name, fmt, v);
}

void lindy_json_nonfinite_list(FILE *f, const lindy_json_nonfinite_t *nf)
{
    fputc('[', f);
    for (size_t i = 0; i < nf->len; i += strlen(nf->names + i) + 1) {
        if (i) fputs(", ", f);
        lindy_json_string(f, nf->names + i);
    }
    fputc(']', f);
}

//---------------------------------------------------------------- checking

#define MAX_DEPTH 64

static const char *ws(const char *p)
{
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') p++;
    return p;
}

static const char *str(const char *p)
{
    if (*p++ != '"') return NULL;
    for (; *p != '"'; p++) {
        if ((unsigned char)*p < 0x20) return NULL;
        if (*p != '\\') continue;
        p++;
        if (*p == 'u') {
            for (int i = 1; i <= 4; i++)
                if (!strchr("0123456789abcdefABCDEF", p[i]) || !p[i]) return NULL;
            p += 4;
        } else if (!*p || !strchr("\"\\/bfnrt", *p)) {
            return NULL;
        }
    }
    return p + 1;
}

static const char *digits(const char *p)
{
    if (*p < '0' || *p > '9') return NULL;
    while (*p >= '0' && *p <= '9') p++;
    return p;
}

static const char *num(const char *p)
{
    if (*p == '-') p++;
    if (*p == '0') p++;
    else if (!(p = digits(p))) return NULL;
    if (*p == '.' && !(p = digits(p + 1))) return NULL;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-') p++;
        if (!(p = digits(p))) return NULL;
    }
    return p;
}

static const char *value(const char *p, int depth);

static const char *members(const char *p, int depth, char close, int keyed)
{
    p = ws(p + 1);
    if (*p == close) return p + 1;
    for (;;) {
        if (keyed) {
            if (!(p = str(p))) return NULL;
            p = ws(p);
            if (*p++ != ':') return NULL;
        }
        if (!(p = value(p, depth + 1))) return NULL;
        p = ws(p);
        if (*p == close) return p + 1;
        if (*p++ != ',') return NULL;
        p = ws(p);
    }
}

static const char *value(const char *p, int depth)
{
    if (depth > MAX_DEPTH) return NULL;
    p = ws(p);
    switch (*p) {
    case '{': return members(p, depth, '}', 1);
    case '[': return members(p, depth, ']', 0);
    case '"': return str(p);
    case 't': return strncmp(p, "true", 4) ? NULL : p + 4;
    case 'f': return strncmp(p, "false", 5) ? NULL : p + 5;
    case 'n': return strncmp(p, "null", 4) ? NULL : p + 4;
    default: return num(p);
    }
}

int lindy_json_valid(const char *text)
{
    if (!text) return 0;
    const char *p = value(text, 0);
    return p && *ws(p) == 0;
}

//---------------------------------------------------------------- counts

void lindy_json_counts_add(lindy_json_counts_t *c, const char *channel, const char *reason, long long count)
{
    if (count == 0) return;
    for (int i = 0; i < c->n; i++)
        if (!strcmp(c->e[i].channel, channel) && !strcmp(c->e[i].reason, reason)) {
            c->e[i].count += count;
            return;
        }
    if (c->n == LINDY_JSON_COUNTS_MAX || strlen(channel) >= sizeof c->e[0].channel ||
        strlen(reason) >= sizeof c->e[0].reason) {
        c->dropped++;
        return;
    }
    snprintf(c->e[c->n].channel, sizeof c->e[0].channel, "%s", channel);
    snprintf(c->e[c->n].reason, sizeof c->e[0].reason, "%s", reason);
    c->e[c->n++].count = count;
}

/* A key of the records' own writers: letters, digits and '_' only, so no escapes to undo. */
static const char *name(const char *p, char *out, size_t outsz)
{
    if (*p++ != '"') return NULL;
    size_t n = 0;
    for (; *p != '"'; p++) {
        const int ok = (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') || *p == '_';
        if (!ok || n + 1 >= outsz) return NULL;
        out[n++] = *p;
    }
    out[n] = 0;
    return p + 1;
}

int lindy_json_counts_parse(lindy_json_counts_t *c, const char *text)
{
    if (!lindy_json_valid(text)) return -1;
    lindy_json_counts_t tmp = *c;
    const char *p = ws(text);
    if (*p != '{') return -1;
    p = ws(p + 1);
    while (*p != '}') {
        char ch[64], rs[64];
        if (!(p = name(p, ch, sizeof ch))) return -1;
        p = ws(ws(p) + 1); /* the ':' (the text is valid JSON) */
        if (*p != '{') return -1;
        p = ws(p + 1);
        while (*p != '}') {
            if (!(p = name(p, rs, sizeof rs))) return -1;
            p = ws(ws(p) + 1);
            char *end;
            const long long n = strtoll(p, &end, 10);
            if (end == p || n < 0) return -1;
            lindy_json_counts_add(&tmp, ch, rs, n);
            p = ws(end);
            if (*p == ',') p = ws(p + 1);
        }
        p = ws(p + 1);
        if (*p == ',') p = ws(p + 1);
    }
    *c = tmp;
    return 0;
}

long long lindy_json_counts_total(const lindy_json_counts_t *c)
{
    long long n = 0;
    for (int i = 0; i < c->n; i++) n += c->e[i].count;
    return n;
}

void lindy_json_counts_write(FILE *f, const lindy_json_counts_t *c)
{
    fputc('{', f);
    int nch = 0;
    for (int i = 0; i < c->n; i++) {
        int seen = 0;
        for (int j = 0; j < i && !seen; j++) seen = !strcmp(c->e[j].channel, c->e[i].channel);
        if (seen) continue;
        fprintf(f, "%s", nch++ ? ", " : "");
        lindy_json_string(f, c->e[i].channel);
        fputs(": {", f);
        int nr = 0;
        for (int j = i; j < c->n; j++) {
            if (strcmp(c->e[j].channel, c->e[i].channel)) continue;
            fprintf(f, "%s", nr++ ? ", " : "");
            lindy_json_string(f, c->e[j].reason);
            fprintf(f, ": %lld", c->e[j].count);
        }
        fputc('}', f);
    }
    fputc('}', f);
}
