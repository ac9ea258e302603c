/* Calibration files (conf_camera.h). */
#include "conf/conf_camera.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_ini.h"
#include "conf/conf_text.h"

enum { K_W, K_H, K_FX, K_FY, K_CX, K_CY, K_K1, K_K2, K_POS, K_ROT1, K_ROT2, K_ROT3, NKEYS };
static const struct {
    const char *name;
    int n;          /* numbers on the line */
    double lo, hi;
    int lo_open;
} k_keys[NKEYS] = {
    { "width_px", 1, 1, 65536, 0 }, { "height_px", 1, 1, 65536, 0 }, { "fx", 1, 0, 1e6, 1 },
    { "fy", 1, 0, 1e6, 1 },         { "cx", 1, -1e6, 1e6, 0 },       { "cy", 1, -1e6, 1e6, 0 },
    { "k1", 1, -10, 10, 0 },        { "k2", 1, -10, 10, 0 },         { "pos_m", 3, -100, 100, 0 },
    { "rot_row1", 3, -1.000001, 1.000001, 0 }, { "rot_row2", 3, -1.000001, 1.000001, 0 },
    { "rot_row3", 3, -1.000001, 1.000001, 0 },
};

typedef struct {
    lindy_camera_params_t *cam;
    int seen[NKEYS];
} ctx_t;

/* n numbers separated by blanks, each in [lo, hi] (lo excluded when lo_open). */
static int numbers(const char *v, int n, double lo, double hi, int lo_open, double *out)
{
    const char *p = v;
    for (int i = 0; i < n; i++) {
        char *end;
        const double d = strtod(p, &end);
        if (end == p || !isfinite(d) || (lo_open ? !(d > lo) : !(d >= lo)) || d > hi) return -1;
        if (i + 1 < n && *end != ' ' && *end != '\t') return -1; /* "1-2" is not two numbers */
        out[i] = d;
        p = end;
    }
    while (*p == ' ' || *p == '\t') p++;
    return *p ? -1 : 0;
}

static int on_section(void *user, const char *sec, int line, char *err, size_t errsz)
{
    (void)user;
    (void)line;
    if (strcmp(sec, "camera")) return lindy_cfg_fail(err, errsz, "[%s]: unknown section (a calibration file has [camera] only)", sec);
    return 0;
}

static int on_key(void *user, const char *sec, const char *key, const char *v, int line, char *err, size_t errsz)
{
    ctx_t *x = user;
    (void)sec;
    (void)line;
    int k = 0;
    while (k < NKEYS && strcmp(key, k_keys[k].name)) k++;
    if (k == NKEYS)
        return lindy_cfg_fail(err, errsz,
                              "[camera] %s: unknown key (known: width_px, height_px, fx, fy, cx, cy, k1, k2, pos_m, rot_row1, "
                              "rot_row2, rot_row3)",
                              key);
    double d[3];
    if (numbers(v, k_keys[k].n, k_keys[k].lo, k_keys[k].hi, k_keys[k].lo_open, d) ||
        ((k == K_W || k == K_H) && d[0] != floor(d[0])))
        return lindy_cfg_fail(err, errsz, "[camera] %s = '%s': expected %d number%s in %s%g, %g]%s", key, v, k_keys[k].n,
                              k_keys[k].n > 1 ? "s" : "", k_keys[k].lo_open ? "(" : "[", k_keys[k].lo, k_keys[k].hi,
                              k == K_W || k == K_H ? ", an integer" : "");
    x->seen[k] = 1;
    lindy_camera_params_t *c = x->cam;
    switch (k) {
    case K_W: c->width_px = (int)d[0]; break;
    case K_H: c->height_px = (int)d[0]; break;
    case K_FX: c->fx = (lindy_real_t)d[0]; break;
    case K_FY: c->fy = (lindy_real_t)d[0]; break;
    case K_CX: c->cx = (lindy_real_t)d[0]; break;
    case K_CY: c->cy = (lindy_real_t)d[0]; break;
    case K_K1: c->k1 = (lindy_real_t)d[0]; break;
    case K_K2: c->k2 = (lindy_real_t)d[0]; break;
    case K_POS: for (int i = 0; i < 3; i++) c->pos_m[i] = (lindy_real_t)d[i]; break;
    default: for (int i = 0; i < 3; i++) c->rot[3 * (k - K_ROT1) + i] = (lindy_real_t)d[i]; break;
    }
    return 0;
}

/* R^T R = I within tol and det R > 0: a rotation, not a reflection or a typo. */
static int is_rotation(const lindy_real_t r[9], double tol)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++) s += (double)r[3 * k + i] * (double)r[3 * k + j];
            if (fabs(s - (i == j)) > tol) return 0;
        }
    const double det = (double)r[0] * ((double)r[4] * r[8] - (double)r[5] * r[7]) -
                       (double)r[1] * ((double)r[3] * r[8] - (double)r[5] * r[6]) +
                       (double)r[2] * ((double)r[3] * r[7] - (double)r[4] * r[6]);
    return det > 0;
}

int lindy_conf_camera_load(lindy_camera_params_t *cam, const char *path, char *err, size_t errsz)
{
    static char buf[LINDY_CFG_FILE_MAX + 2];
    if (!cam || !path) return lindy_cfg_fail(err, errsz, "calibration: no file");
    if (lindy_cfg_read_file(path, buf, err, errsz)) return -1;
    lindy_camera_params_t c;
    memset(&c, 0, sizeof c);
    ctx_t x;
    memset(&x, 0, sizeof x);
    x.cam = &c;
    static const lindy_ini_handler_t h = { on_section, on_key };
    if (lindy_ini_parse(buf, path, &h, &x, err, errsz)) return -1;
    for (int k = 0; k < NKEYS; k++)
        if (!x.seen[k]) return lindy_cfg_fail(err, errsz, "%s: [camera] %s: missing (every key is required)", path, k_keys[k].name);
    if (!is_rotation(c.rot, 1e-6))
        return lindy_cfg_fail(err, errsz, "%s: [camera] rot_row1..3: not a rotation (orthonormal within 1e-6, det +1)", path);
    *cam = c;
    return 0;
}

int lindy_conf_camera_write(FILE *f, const lindy_camera_params_t *c, const char *comment)
{
    if (!f || !c) return -1;
    if (comment) fprintf(f, "; %s\n", comment);
    fprintf(f, "[camera]\nwidth_px = %d\nheight_px = %d\n", c->width_px, c->height_px);
    fprintf(f, "fx = %.17g\nfy = %.17g\ncx = %.17g\ncy = %.17g\nk1 = %.17g\nk2 = %.17g\n", (double)c->fx, (double)c->fy,
            (double)c->cx, (double)c->cy, (double)c->k1, (double)c->k2);
    fprintf(f, "pos_m = %.17g %.17g %.17g\n", (double)c->pos_m[0], (double)c->pos_m[1], (double)c->pos_m[2]);
    for (int r = 0; r < 3; r++)
        fprintf(f, "rot_row%d = %.17g %.17g %.17g\n", r + 1, (double)c->rot[3 * r], (double)c->rot[3 * r + 1],
                (double)c->rot[3 * r + 2]);
    return ferror(f) ? -1 : 0;
}
