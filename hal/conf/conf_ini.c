/* The strict INI reader (conf_ini.h). */
#include "conf/conf_ini.h"

#include <stdio.h>
#include <string.h>

#include "conf/conf_text.h"

/* A piece of the text: where it starts, its length, its line. */
typedef struct {
    const char *p;
    size_t n;
    int line;
} span_t;

typedef struct {
    const char *name;
    const lindy_ini_handler_t *h;
    void *user;
    span_t sec[LINDY_INI_MAX_SECTIONS];
    int nsec;
    span_t key[LINDY_INI_MAX_KEYS];     /* of the current section */
    int nkey;
    char section[LINDY_INI_NAME_MAX + 1];
    char k[LINDY_INI_NAME_MAX + 1];
    char value[LINDY_INI_VALUE_MAX + 1];
    char msg[1024];                     /* a callback's message, before its "name:line: " */
} reader_t;

static int is_blank(char c) { return c == ' ' || c == '\t'; }

static int is_key_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

static int is_section_char(char c) { return (unsigned char)c > ' ' && c != 0x7f && c != '[' && c != ']'; }

static int same(span_t a, const char *p, size_t n) { return a.n == n && !memcmp(a.p, p, n); }

/* The end of a line's content: before its inline comment (a ';' after a blank), without trailing blanks. */
static const char *content_end(const char *p, const char *end)
{
    for (const char *s = p; s < end; s++)
        if (*s == ';' && s > p && is_blank(s[-1])) {
            end = s;
            break;
        }
    while (end > p && is_blank(end[-1])) end--;
    return end;
}

static int fail_at(reader_t *r, int line, char *err, size_t errsz, const char *what)
{
    return lindy_cfg_fail(err, errsz, "%s:%d: %s", r->name, line, what);
}

/* A callback's verdict: 0, or -1 with its message at line. */
static int owner_said(reader_t *r, int rc, int line, char *err, size_t errsz)
{
    if (rc == 0) return 0;
    return fail_at(r, line, err, errsz, r->msg[0] ? r->msg : "refused by the section's owner");
}

static int on_header(reader_t *r, const char *p, const char *end, int line, char *err, size_t errsz)
{
    const char *close = memchr(p, ']', (size_t)(end - p));
    if (!close) return fail_at(r, line, err, errsz, "a section header needs its ']' ([name])");
    if (close + 1 != end) return fail_at(r, line, err, errsz, "text after the section header's ']' (only a ' ; comment' may follow)");
    const char *a = p + 1;
    const size_t n = (size_t)(close - a);
    if (n == 0) return fail_at(r, line, err, errsz, "[]: a section needs a name");
    if (n > LINDY_INI_NAME_MAX)
        return lindy_cfg_fail(err, errsz, "%s:%d: a section name longer than %d characters", r->name, line, LINDY_INI_NAME_MAX);
    for (size_t i = 0; i < n; i++)
        if (!is_section_char(a[i]))
            return lindy_cfg_fail(err, errsz, "%s:%d: [%.*s]: a section name has no blank, control character or '['", r->name,
                                  line, (int)n, a);
    for (int i = 0; i < r->nsec; i++)
        if (same(r->sec[i], a, n))
            return lindy_cfg_fail(err, errsz, "%s:%d: [%.*s]: section given twice (first at line %d)", r->name, line, (int)n, a,
                                  r->sec[i].line);
    if (r->nsec == LINDY_INI_MAX_SECTIONS)
        return lindy_cfg_fail(err, errsz, "%s:%d: more than %d sections", r->name, line, LINDY_INI_MAX_SECTIONS);
    r->sec[r->nsec++] = (span_t){ a, n, line };
    r->nkey = 0;
    memcpy(r->section, a, n);
    r->section[n] = 0;
    r->msg[0] = 0;
    return owner_said(r, r->h->section ? r->h->section(r->user, r->section, line, r->msg, sizeof r->msg) : 0, line, err, errsz);
}

static int on_key(reader_t *r, const char *p, const char *end, int line, char *err, size_t errsz)
{
    const char *eq = memchr(p, '=', (size_t)(end - p));
    if (!eq) return fail_at(r, line, err, errsz, "syntax error: expected [section], key = value or a comment");
    const char *ke = eq;
    while (ke > p && is_blank(ke[-1])) ke--;
    const size_t n = (size_t)(ke - p);
    if (n == 0) return fail_at(r, line, err, errsz, "'= ...' without a key: a key is letters, digits, '_', '.' or '-'");
    for (size_t i = 0; i < n; i++)
        if (!is_key_char(p[i]))
            return lindy_cfg_fail(err, errsz, "%s:%d: '%.*s': a key is letters, digits, '_', '.' or '-' (no blank)", r->name,
                                  line, (int)n, p);
    if (n > LINDY_INI_NAME_MAX)
        return lindy_cfg_fail(err, errsz, "%s:%d: a key longer than %d characters", r->name, line, LINDY_INI_NAME_MAX);
    if (r->nsec == 0)
        return lindy_cfg_fail(err, errsz, "%s:%d: %.*s: a key before the first [section]", r->name, line, (int)n, p);
    for (int i = 0; i < r->nkey; i++)
        if (same(r->key[i], p, n))
            return lindy_cfg_fail(err, errsz, "%s:%d: [%s] %.*s: given twice (first at line %d)", r->name, line, r->section,
                                  (int)n, p, r->key[i].line);
    if (r->nkey == LINDY_INI_MAX_KEYS)
        return lindy_cfg_fail(err, errsz, "%s:%d: [%s]: more than %d keys", r->name, line, r->section, LINDY_INI_MAX_KEYS);
    r->key[r->nkey++] = (span_t){ p, n, line };
    const char *v = eq + 1;
    while (v < end && is_blank(*v)) v++;
    const size_t vn = (size_t)(end - v);
    if (vn > LINDY_INI_VALUE_MAX)
        return lindy_cfg_fail(err, errsz, "%s:%d: [%s] %.*s: value longer than %d characters", r->name, line, r->section, (int)n,
                              p, LINDY_INI_VALUE_MAX);
    memcpy(r->k, p, n);
    r->k[n] = 0;
    memcpy(r->value, v, vn);
    r->value[vn] = 0;
    r->msg[0] = 0;
    return owner_said(r, r->h->key ? r->h->key(r->user, r->section, r->k, r->value, line, r->msg, sizeof r->msg) : 0, line, err,
                      errsz);
}

/* One line's bytes are text: no control character but a tab, and a CR only as the line's end. */
static int check_bytes(reader_t *r, const char *p, const char *end, int line, char *err, size_t errsz)
{
    for (const char *s = p; s < end; s++) {
        const unsigned char c = (unsigned char)*s;
        if (c == '\r' && s + 1 == end) continue;
        if (c == '\r') return fail_at(r, line, err, errsz, "a carriage return inside a line (line ends are LF or CR LF)");
        if ((c < ' ' && c != '\t') || c == 0x7f)
            return lindy_cfg_fail(err, errsz, "%s:%d: control character 0x%02x (a text file has none but tabs)", r->name, line, c);
    }
    return 0;
}

static int on_line(reader_t *r, const char *p, const char *end, int line, char *err, size_t errsz)
{
    if (check_bytes(r, p, end, line, err, errsz)) return -1;
    if (end > p && end[-1] == '\r') end--;
    const char *s = p;
    while (s < end && is_blank(*s)) s++;
    if (s == end || *p == ';' || *p == '#') return 0;
    if (s > p)
        return fail_at(r, line, err, errsz,
                       "an indented line (a line starts at its first character: no continuation lines, no indented keys)");
    /* the line's content: without its inline comment and the blanks around */
    end = content_end(p, end);
    if (*p == '[') return on_header(r, p, end, line, err, errsz);
    return on_key(r, p, end, line, err, errsz);
}

int lindy_ini_parse(const char *text, const char *name, const lindy_ini_handler_t *h, void *user, char *err, size_t errsz)
{
    static const lindy_ini_handler_t none = { NULL, NULL };
    reader_t r;
    r.name = name ? name : "(text)";
    r.h = h ? h : &none;
    r.user = user;
    r.nsec = r.nkey = 0;
    if (!text) return lindy_cfg_fail(err, errsz, "%s: no text", r.name);
    const char *p = text;
    if (!strncmp(p, "\xEF\xBB\xBF", 3)) p += 3;
    int line = 1;
    while (*p) {
        const char *eol = strchr(p, '\n');
        const char *end = eol ? eol : p + strlen(p);
        if (on_line(&r, p, end, line, err, errsz)) return -1;
        if (!eol) break;
        p = eol + 1;
        line++;
    }
    if (r.nsec == 0)
        return lindy_cfg_fail(err, errsz, "%s:1: no section: the file is empty or holds only comments (a scenario says what it runs)",
                              r.name);
    return 0;
}
