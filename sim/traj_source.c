/* The playback source's motion (see traj_source.h). */
#include "traj_source.h"

#include <string.h>

int lindy_traj_thesis_spec(const char *name, lindy_traj_spec_t *spec)
{
    if (!name || !spec) return -1;
    lindy_traj_spec_defaults(spec);
    /* The DESIGN defaults are the thesis circle (0.2 m, xy xz yz, 2 m/s, 39.24 m/s^2). */
    if (!strcmp(name, "circle")) return 0;
    if (!strcmp(name, "halfcircle")) {
        spec->type = LINDY_TRAJ_TYPE_HALFCIRCLE;
        return 0;
    }
    if (!strcmp(name, "square")) {
        spec->type = LINDY_TRAJ_TYPE_SQUARE;
        spec->size_m = LINDY_R(0.08);
        spec->nplane = 1;
        spec->plane[0] = LINDY_TRAJ_PLANE_XY;
        spec->rotate_x_deg = 60;
        spec->peak_speed_mps = LINDY_R(0.25);
        spec->peak_accel_mps2 = 1;
        return 0;
    }
    if (!strcmp(name, "hold")) {
        spec->type = LINDY_TRAJ_TYPE_HOLD;
        return 0;
    }
    return -1;
}

int lindy_traj_source_init(lindy_traj_source_t *s, const lindy_traj_spec_t *spec, const double home[4], const char **why)
{
    memset(s, 0, sizeof *s);
    const lindy_real_t h[4] = { (lindy_real_t)home[0], (lindy_real_t)home[1], (lindy_real_t)home[2], (lindy_real_t)home[3] };
    int rc = lindy_traj_init(&s->traj, spec, h, why);
    s->duration_s = (double)lindy_traj_duration(&s->traj);
    return rc;
}

int lindy_traj_source_eval(const lindy_traj_source_t *s, double t, double x[4], double xd[4], double xdd[4])
{
    lindy_real_t p[4], v[4], a[4];
    int rc = lindy_traj_eval(&s->traj, (lindy_real_t)t, p, v, a);
    for (int j = 0; j < 4; j++) {
        x[j] = (double)p[j];
        xd[j] = (double)v[j];
        xdd[j] = (double)a[j];
    }
    return rc;
}
