/* Thesis test motions around home (see traj_source.h). */
#include "traj_source.h"

#include <string.h>

int lindy_traj_source_kind(const char *name)
{
    if (!name) return -1;
    if (!strcmp(name, "hold")) return LINDY_SRC_HOLD;
    if (!strcmp(name, "square")) return LINDY_SRC_SQUARE;
    if (!strcmp(name, "circle")) return LINDY_SRC_CIRCLE;
    if (!strcmp(name, "halfcircle")) return LINDY_SRC_HALFCIRCLE;
    return -1;
}

int lindy_traj_source_init(lindy_traj_source_t *s, lindy_src_kind_t kind, const double home[4], double hold_s)
{
    memset(s, 0, sizeof *s);
    s->kind = kind;
    memcpy(s->home, home, sizeof s->home);
    if (kind == LINDY_SRC_HOLD) {
        s->duration_s = hold_s;
        return LINDY_OK;
    }
    if (kind == LINDY_SRC_SQUARE) {
        const lindy_real_t centre[3] = { 0, 0, 0 };
        /* continuous acceleration: a step in acceleration would excite the
         * compliant loop closures and show as a transient no rigid model has */
        int rc = lindy_traj_square_shaped(&s->square, 0.08, 0.25, 1.0, 60.0, centre, LINDY_TRAJ_COSINE);
        s->duration_s = lindy_traj_path_duration(&s->square);
        return rc;
    }
    if (kind != LINDY_SRC_CIRCLE && kind != LINDY_SRC_HALFCIRCLE) return LINDY_ERR_ARG;
    lindy_traj_circle_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.kind = kind == LINDY_SRC_CIRCLE ? LINDY_TRAJ_CIRCLE_FULL : LINDY_TRAJ_CIRCLE_HALF;
    cfg.size_m = 0.2;
    cfg.nplane = 3;
    cfg.plane[0] = LINDY_TRAJ_PLANE_XY;
    cfg.plane[1] = LINDY_TRAJ_PLANE_XZ;
    cfg.plane[2] = LINDY_TRAJ_PLANE_YZ;
    cfg.peak_speed_mps = 2.0;
    cfg.peak_accel_mps2 = 4 * 9.81;
    cfg.repeat = 1;
    int rc = lindy_traj_circle_init(&s->circle, &cfg);
    s->duration_s = s->circle.t_end_s;
    return rc;
}

int lindy_traj_source_eval(const lindy_traj_source_t *s, double t, double x[4], double xd[4], double xdd[4])
{
    lindy_real_t p[4] = { 0, 0, 0, 0 }, v[4] = { 0, 0, 0, 0 }, a[4] = { 0, 0, 0, 0 };
    int rc = LINDY_OK;
    if (s->kind == LINDY_SRC_SQUARE) rc = lindy_traj_path_eval(p, v, a, &s->square, (lindy_real_t)t);
    else if (s->kind != LINDY_SRC_HOLD) rc = lindy_traj_circle_eval(p, v, a, &s->circle, (lindy_real_t)t);
    for (int j = 0; j < 4; j++) {
        x[j] = s->home[j] + p[j];
        xd[j] = v[j];
        xdd[j] = a[j];
    }
    return rc;
}
