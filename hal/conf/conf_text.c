/* Reading, ownership, error reports and numbers of the scenario-file parsers (conf_text.h). */
#include "conf/conf_text.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

unsigned lindy_cfg_section_owner(const char *section)
{
    static const struct {
        const char *name;
        unsigned owner;
    } k_sections[] = {
        { "scenario", LINDY_CFG_OWNER_PLANT | LINDY_CFG_OWNER_CTL },
        { "trajectory", LINDY_CFG_OWNER_PLANT | LINDY_CFG_OWNER_CTL },
        { "noise", LINDY_CFG_OWNER_PLANT },
        { "plant", LINDY_CFG_OWNER_PLANT },
        { "camera", LINDY_CFG_OWNER_PLANT },
        { "observer", LINDY_CFG_OWNER_CTL },
        { "controller", LINDY_CFG_OWNER_CTL },
    };
    if (!section) return 0;
    for (size_t i = 0; i < sizeof k_sections / sizeof k_sections[0]; i++)
        if (!strcmp(section, k_sections[i].name)) return k_sections[i].owner;
    /* [fault.N]: the number's syntax is the fault parser's (sim/fault_spec.h) */
    if (!strncmp(section, "fault.", 6)) return LINDY_CFG_OWNER_PLANT;
    return 0;
}

int lindy_cfg_read_file(const char *path, char *buf, char *err, size_t errsz)
{
    FILE *f = fopen(path, "rb");
    if (!f) return lindy_cfg_fail(err, errsz, "%s: cannot open: %s", path, strerror(errno));
    size_t n = fread(buf, 1, LINDY_CFG_FILE_MAX + 1, f);
    int rd_err = ferror(f);
    fclose(f);
    if (rd_err) return lindy_cfg_fail(err, errsz, "%s: read error", path);
    if (n > LINDY_CFG_FILE_MAX) return lindy_cfg_fail(err, errsz, "%s: larger than %d bytes", path, LINDY_CFG_FILE_MAX);
    if (memchr(buf, 0, n)) return lindy_cfg_fail(err, errsz, "%s: not a text file (NUL byte)", path);
    buf[n] = 0;
    return 0;
}

int lindy_cfg_fail(char *err, size_t errsz, const char *fmt, ...)
{
    if (err && errsz) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errsz, fmt, ap);
        va_end(ap);
    }
    return -1;
}

int lindy_cfg_number(const char *s, double *out)
{
    char *end;
    errno = 0;
    const double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) return -1;
    *out = v;
    return 0;
}
